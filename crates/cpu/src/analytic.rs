//! The analytic CPU renderer: the paper's method (Biri, Arquès & Michelin 2006, §5) evaluated
//! exactly per pixel — no rasterization, no sampling.
//!
//! Per frame and light: the silhouettes of the light's casters and their shadow planes
//! (`geometry`), plus the front caps of casters that are not drawn (a spot's open cone), are
//! collected once as flip surfaces ([`crate::flips`]) and binned into screen tiles.
//!
//! Per pixel and light:
//! 1. the view ray's crossings with the tile's flip surfaces in front of the visible point P,
//!    sorted along the ray, each +1 (entering shadow) or −1 (leaving);
//! 2. the shadow count at the ray's far end from an exact test — the number of light-facing
//!    caster triangles crossed by [X, S] (a BVH query, as the GPU's stencil shadow volumes
//!    would give), which is also the number of shadow volumes containing X, so "shadow in
//!    shadow" and a camera inside a shadow volume need no special case. X is a point **of the
//!    view ray** just in front of P, X = X(x_c) with x_c = L − 10⁻⁹ (1 + |O|∞ + L)
//!    ([`ShadowWalk::x_count`]), and only crossings with x < x_c are walked, so the end count
//!    and the crossings describe the same ray (why a point off the ray would not do:
//!    docs/architecture.md §8). For a ray that hits nothing, the count of its point at
//!    infinity (light-facing caster triangles crossed by the ray from S parallel to ω);
//! 3. the count walked back toward the camera, flipping at each crossing; the lit sub-segments
//!    are those with count 0. The walk must arrive at the camera's own exact count; walks that
//!    do not (or that pass below 0, where the count is clamped) are counted in
//!    [`AnalyticStats::inconsistent_walks`];
//! 4. in-scattering Σ over lit sub-segments, per media piece ([`crate::media`]):
//!    * [`LitIntegration::Direct`] (default): Γ integrated directly over each lit sub-segment,
//!      which keeps the evaluator's relative accuracy per sub-segment (docs/math.md §5);
//!    * [`LitIntegration::Differences`]: the paper's sum of differences Σ s_k Γ(x_entry → X_k).
//!
//! **Soft spots** (`soft_edge` > 0; the emission model of the crate documentation): the
//! light emits I · f(w) with f = `scene::FrameSpot::falloff`, 1 inside the inner cone
//! (cos = `cos_inner`), 0 outside the outer cone (cos = `cos_half_angle`), a smoothstep on the
//! cosine between. Each lit sub-segment [a, b] of a piece is split at the view line's
//! crossings with the two circular cones (`scene::FrameSpot::cone_crossings`: roots of a
//! quadratic measured from the line's closest point to S, front nappe only), and each sub-piece
//! is sorted by the direction from S to its midpoint:
//! * inside the inner cone (midpoint cosine ≥ `cos_inner`): f = 1, the evaluator above, in
//!   either [`LitIntegration`] mode (with `Differences`, Γ(x_a → hi) − Γ(x_a → lo) from the
//!   piece's start x_a, which counts the band only in both terms, so it cancels);
//! * outside the outer cone (midpoint cosine < `cos_half_angle`): nothing — these are the
//!   slivers between the circular cone and the polygonal cone mesh that V_S follows;
//! * in the band: Gauss–Legendre in the φ-form (16 nodes; 8 for `gl8`/`gl8-f32`) with f at
//!   every node and the exact optical depths of the general case below, for every mode,
//!   evaluator and [`BoundedModel`] (the band is integrated directly, never by
//!   differences, and with exact light paths even under `ConstantR`).
//!
//! f is smooth within each sub-piece (the smoothstep is a polynomial of the cosine, and the
//! cosine is smooth along the ray), so the band keeps GL's accuracy. The surface term is
//! multiplied by f(P) ([`World::surface_radiance`]). Hard spots (`soft_edge` = 0) are not
//! split: their boundary is the cone mesh alone.
//!
//! Γ comes from `scatter` with the selected [`scatter::Method`] (`gl16` by default, `taylor4`
//! for the paper's fidelity):
//! * a global-medium piece whose light paths meet no bounded medium: `scatter::gamma`, times
//!   the view transmittance from the camera to the piece;
//! * a bounded-medium piece, with no global medium and no other bounded medium on its light
//!   paths: `scatter::gamma_bounded` with the exact in-medium light path at every node
//!   ([`BoundedModel::Exact`], default) or the paper's constant R ([`BoundedModel::ConstantR`];
//!   `taylor4` always uses it, its only bounded form);
//! * otherwise (light paths through several media): Gauss–Legendre in the φ-form (16 nodes; 8
//!   for `gl8`) with the exact optical depth of the light path through every medium at every
//!   node.
//!
//! * a height-fog piece (docs/math.md §12), whatever the other media: the general case's
//!   Gauss–Legendre with the density ρ at every node, on the parts of
//!   [`scatter::height::plan`] (16 nodes each; 8 for `gl8`), for every evaluator (the paper
//!   has no height fog, so `taylor4` takes this path too).
//!
//! "Meets" is decided conservatively: a medium's bounding sphere against the triangle swept by
//! the light paths (S, X(x_a), X(x_b)); polyhedral media always count as met.
//!
//! **Directional lights** (the sun, light travelling along t; `crate::sun`): the same walk
//! (steps 1–3, with the count at a miss's far end 0), then per lit sub-segment the closed form
//! of a constant phase angle and no light-path attenuation where no bounded medium can lie on
//! the sun's paths, else Gauss–Legendre refined adaptively with the exact optical depth toward
//! the sun at every node. [`LitIntegration`] and [`BoundedModel`] do not apply (both are
//! exact forms already).
//!
//! A ray that hits nothing is integrated up to x_far = 10⁶ (1 + |OS|) from the camera; the
//! neglected tail is about |OS| / x_far ≤ 10⁻⁶ of the ray's in-scattering for kt = 0 and
//! vanishes for kt > 0.

use glam::DVec3;
use rayon::prelude::*;
use scatter::{Method, RModel};

use crate::flips::{Bins, CameraFlip, ScreenFrame};
use crate::image::Image;
use crate::media::{MediumId, Piece};
use crate::world::{PixelRay, SurfaceHit, World};

/// How lit sub-segments are integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LitIntegration {
    /// Γ over each lit sub-segment directly (default).
    #[default]
    Direct,
    /// The paper's sum of differences of Γ from the piece's start.
    Differences,
}

/// The light path's length inside a bounded medium.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BoundedModel {
    /// Exact at every quadrature node (default).
    #[default]
    Exact,
    /// The paper's constant R per medium and light: the mean of r_M over the medium's volume
    /// (for a box or a sphere; for a polyhedron, r_M at the middle of each ray's segment).
    ConstantR,
}

/// Options of the analytic renderer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalyticOptions {
    /// The Γ evaluator. Default `gl16`.
    pub method: Method,
    /// Lit sub-segment integration. Default direct.
    pub lit: LitIntegration,
    /// Bounded-medium light path model. Default exact.
    pub bounded: BoundedModel,
    /// Screen tile size for binning flip surfaces, pixels. Default 16.
    pub tile: usize,
}

impl Default for AnalyticOptions {
    fn default() -> Self {
        AnalyticOptions {
            method: Method::Gl16,
            lit: LitIntegration::Direct,
            bounded: BoundedModel::Exact,
            tile: 16,
        }
    }
}

/// Per-light data prepared once per frame.
struct LightPrep {
    bins: Bins,
    /// The exact shadow count of the camera position: where every walk must arrive.
    camera_count: u32,
    /// Per bounded medium: the constant R of [`BoundedModel::ConstantR`] (None: per ray).
    constant_r: Vec<Option<f64>>,
}

/// Statistics of one analytic render.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AnalyticStats {
    /// Flip surfaces (shadow planes and undrawn caps) over all lights.
    pub flip_surfaces: usize,
    /// (tile, surface) pairs after binning, over all lights.
    pub bin_entries: usize,
    /// Pixel-light walks performed (pixels whose ray meets a medium, times lights).
    pub walks: usize,
    /// Pixel-light walks whose count, walked back from the far end, did not arrive at the
    /// camera's exact count ([`World::shadow_count`] at O) or passed below 0 on the way (where
    /// it is clamped to 0): the crossings and the exact end count disagree. Exact arithmetic
    /// gives none; in f64 it takes a ray within rounding of a shadow plane's edge line (through
    /// a silhouette vertex or along a silhouette edge) or of a caster's edge.
    pub inconsistent_walks: usize,
}

impl AnalyticStats {
    /// A one-line note on inconsistent walks for a user, or `None` when there were none.
    pub fn note(&self) -> Option<String> {
        (self.inconsistent_walks > 0).then(|| {
            format!(
                "{} of {} pixel-light walks ({:.1} per million) did not arrive at the camera's \
                 exact shadow count (rays within f64 rounding of a shadow-plane or caster edge); \
                 their counts were clamped at 0",
                self.inconsistent_walks,
                self.walks,
                1e6 * self.inconsistent_walks as f64 / self.walks.max(1) as f64
            )
        })
    }
}

/// Relative distance, in units of 1 + |O|∞ + L, by which the walk's count point stands in
/// front of the visible point on the view ray. Any point of [O, P) is exact in exact
/// arithmetic; the back-off only has to clear the rounding of the hit distance L and of
/// O + xω (a few 10⁻¹⁶ of the same scale, divided by the cosine of the ray's incidence), so
/// 10⁻⁹ holds down to incidences within 10⁻⁶ of grazing, while the sliver (x_c, L) it takes
/// out of the walk is 10⁻⁹ of the ray.
const COUNT_BACKOFF: f64 = 1e-9;

/// The shadow count along one view ray for one light, ready to walk (steps 1–3 of the module
/// doc).
#[derive(Clone, Debug, Default)]
pub struct ShadowWalk {
    /// Crossings (x, s) of the ray with the flip surfaces, 0 < x < [`ShadowWalk::x_count`],
    /// ascending; s = +1 where the ray enters a shadow volume (walking away from the camera),
    /// −1 where it leaves one.
    pub crossings: Vec<(f64, i32)>,
    /// Distance along the ray of the point whose count is known exactly: just in front of the
    /// visible point (see the module doc), or ∞ for a ray that hits nothing.
    pub x_count: f64,
    /// The exact shadow count at that point (at the ray's point at infinity for a miss).
    pub end_count: u32,
}

impl ShadowWalk {
    /// The count the walk arrives at by the camera, end_count − Σ s (not clamped). It equals
    /// the camera's exact count when the crossings and the end count agree.
    pub fn camera_count(&self) -> i64 {
        i64::from(self.end_count) - self.crossings.iter().map(|c| i64::from(c.1)).sum::<i64>()
    }
}

/// Steps 1–2 of the module doc for light `light` and the view ray `o + x·w` (|w| = 1) whose
/// first drawn surface is `hit`: the crossings with `flips` (prepared for rays from `o`, e.g.
/// a pixel's [`Bins::at`] list) and the exact count at the ray's far end, into `out`.
pub fn shadow_walk(
    world: &World,
    light: usize,
    flips: &[CameraFlip],
    o: DVec3,
    w: DVec3,
    hit: Option<&SurfaceHit>,
    out: &mut ShadowWalk,
) {
    match hit {
        Some(h) => {
            let back = (COUNT_BACKOFF * (1.0 + o.abs().max_element() + h.t)).min(0.5 * h.t);
            out.x_count = h.t - back;
            out.end_count = world.shadow_count(light, o + out.x_count * w);
        }
        None => {
            out.x_count = f64::INFINITY;
            out.end_count = world.shadow_count_at_infinity(light, w);
        }
    }
    out.crossings.clear();
    for flip in flips {
        if let Some((xc, sign)) = flip.crossing(w)
            && xc < out.x_count
        {
            out.crossings.push((xc, sign));
        }
    }
    out.crossings.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
}

/// Renders `world` at `width` × `height` with the analytic method (an empty size gives an
/// empty image).
pub fn render(
    world: &World,
    width: usize,
    height: usize,
    options: &AnalyticOptions,
) -> (Image, AnalyticStats) {
    render_with_progress(world, width, height, options, &|_| {})
}

/// [`render`], calling `progress(rows_done)` from the worker threads as rows finish (for a
/// progress bar on long renders).
pub fn render_with_progress(
    world: &World,
    width: usize,
    height: usize,
    options: &AnalyticOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> (Image, AnalyticStats) {
    let done = std::sync::atomic::AtomicUsize::new(0);
    let mut stats = AnalyticStats::default();
    if width == 0 || height == 0 {
        return (Image::new(width, height), stats);
    }
    let screen = ScreenFrame::new(&world.camera, width, height);
    let preps: Vec<LightPrep> = (0..world.lights.len())
        .map(|li| {
            let flips = world.flip_surfaces(li);
            stats.flip_surfaces += flips.len();
            let bins = Bins::new(&screen, &flips, options.tile);
            stats.bin_entries += bins.entries();
            let camera_count = world.shadow_count(li, screen.origin);
            let light = &world.lights[li];
            let constant_r = world
                .media
                .bounded
                .iter()
                .map(|b| match light.source {
                    geometry::LightSource::Point(s) => b.shape.mean_light_path(s),
                    geometry::LightSource::Directional(_) => None,
                })
                .collect();
            LightPrep {
                bins,
                camera_count,
                constant_r,
            }
        })
        .collect();
    let rows: Vec<(Vec<[f32; 3]>, WalkTally)> = (0..height)
        .into_par_iter()
        .map(|y| {
            let mut scratch = Scratch::default();
            let mut tally = WalkTally::default();
            let row = (0..width)
                .map(|x| {
                    let l = pixel(
                        world,
                        &preps,
                        x,
                        y,
                        width,
                        height,
                        options,
                        &mut scratch,
                        &mut tally,
                    );
                    l.map(|v| v as f32)
                })
                .collect();
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            (row, tally)
        })
        .collect();
    let mut image = Image::new(width, height);
    for (y, (row, tally)) in rows.into_iter().enumerate() {
        image.rgb[y * width..(y + 1) * width].copy_from_slice(&row);
        stats.walks += tally.walks;
        stats.inconsistent_walks += tally.inconsistent;
    }
    (image, stats)
}

#[derive(Default)]
struct Scratch {
    walk: ShadowWalk,
    lit: Vec<(f64, f64)>,
    /// A soft spot's cone crossings along the view ray (inner and outer cones), ascending.
    cuts: Vec<f64>,
}

/// Walks done and walks found inconsistent, per row.
#[derive(Default)]
struct WalkTally {
    walks: usize,
    inconsistent: usize,
}

#[allow(clippy::too_many_arguments)]
fn pixel(
    world: &World,
    preps: &[LightPrep],
    x: usize,
    y: usize,
    width: usize,
    height: usize,
    options: &AnalyticOptions,
    scratch: &mut Scratch,
    tally: &mut WalkTally,
) -> [f64; 3] {
    let PixelRay {
        origin: o,
        dir: w,
        hit,
        x_end,
        pieces,
        base: mut l,
    } = world.pixel_ray(x, y, width, height);
    if pieces.is_empty() {
        return l;
    }
    for (li, light) in world.lights.iter().enumerate() {
        let s = light.position;
        let prep = &preps[li];
        // 1–2. crossings in front of the count point, and the exact count there.
        let walk = &mut scratch.walk;
        shadow_walk(world, li, prep.bins.at(x, y), o, w, hit.as_ref(), walk);
        // 3. walk back to the camera: lit intervals.
        // A miss: far enough that the neglected tail of a point light's in-scattering is
        // below 10⁻⁶ (module doc); the sun's closed form integrates to infinity itself.
        let x_far = if hit.is_some() {
            x_end
        } else if light.source.is_directional() {
            f64::INFINITY
        } else {
            1e6 * (1.0 + (s - o).length())
        };
        let lit = &mut scratch.lit;
        lit.clear();
        let mut count = i64::from(walk.end_count);
        let mut upper = x_far;
        let mut negative = false;
        for &(xc, sign) in walk.crossings.iter().rev() {
            if count == 0 && upper > xc {
                lit.push((xc, upper));
            }
            count -= i64::from(sign);
            if count < 0 {
                count = 0;
                negative = true;
            }
            upper = xc;
        }
        if count == 0 && upper > 0.0 {
            lit.push((0.0, upper));
        }
        tally.walks += 1;
        if negative || walk.camera_count() != i64::from(prep.camera_count) {
            tally.inconsistent += 1;
        }
        if lit.is_empty() {
            continue;
        }
        lit.reverse();
        if let geometry::LightSource::Directional(t) = light.source {
            crate::sun::add_inscattering(world, &pieces, lit, o, w, t, light.intensity, &mut l);
            continue;
        }
        // A soft spot: where the view line crosses its inner and outer circular cones.
        let cuts = &mut scratch.cuts;
        cuts.clear();
        if let Some(spot) = &light.soft_spot {
            for cos in [spot.cos_inner, spot.cos_half_angle] {
                cuts.extend_from_slice(spot.cone_crossings(s, cos, o, w).as_slice());
            }
            cuts.sort_unstable_by(f64::total_cmp);
        }
        // 4. Γ over the lit parts of each piece.
        for (piece, tau_front) in &pieces {
            let Some(medium) = world.media.medium(piece.medium) else {
                continue;
            };
            let (pa, pb) = (piece.x_a, piece.x_b.min(x_far));
            if !(pb > pa) {
                continue;
            }
            let ctx = PieceCtx {
                world,
                o,
                w,
                s,
                piece: Piece {
                    x_a: pa,
                    x_b: pb,
                    medium: piece.medium,
                },
                tau_front: *tau_front,
                kind: classify(world, piece.medium, s, o + pa * w, o + pb * w),
                method: options.method,
                bounded: options.bounded,
                constant_r: match piece.medium {
                    MediumId::Bounded(i) => prep.constant_r[i],
                    MediumId::Global => None,
                },
            };
            let sigma_s = medium.sigma_s();
            let mut g = [0.0; 3];
            for &(a, b) in lit.iter() {
                let (a, b) = (a.max(pa), b.min(pb));
                if !(b > a) {
                    continue;
                }
                let Some(spot) = &light.soft_spot else {
                    ctx.add_lit(options.lit, a, b, &mut g);
                    continue;
                };
                // 4'. A soft spot: split [a, b] at the cone crossings and sort each sub-piece
                // by its midpoint's direction from S.
                let mut lo = a;
                for hi in cuts.iter().copied().filter(|&x| x > a && x < b).chain([b]) {
                    if hi > lo {
                        let mid = o + 0.5 * (lo + hi) * w;
                        let cos_mid = (mid - s).normalize_or_zero().dot(spot.direction);
                        if cos_mid >= spot.cos_inner {
                            ctx.add_lit(options.lit, lo, hi, &mut g);
                        } else if cos_mid >= spot.cos_half_angle {
                            let v = ctx.gl_phi(lo, hi, Some(spot));
                            for c in 0..3 {
                                g[c] += v[c];
                            }
                        }
                    }
                    lo = hi;
                }
            }
            for c in 0..3 {
                l[c] += sigma_s[c] * light.intensity[c] * g[c];
            }
        }
    }
    l
}

/// Which evaluation a piece needs for one light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// Homogeneous light paths in the global medium: `scatter::gamma`.
    Global,
    /// Light paths only through this bounded medium (and clear space): `gamma_bounded`.
    Bounded,
    /// Light paths through several media: per-node exact optical depth.
    General,
}

fn classify(world: &World, id: MediumId, s: DVec3, xa: DVec3, xb: DVec3) -> Kind {
    let media = &world.media;
    let touched = |skip: Option<usize>| {
        media.bounded.iter().enumerate().any(|(i, b)| {
            Some(i) != skip
                && b.shape.bounding_sphere().is_none_or(|(c, r)| {
                    geometry::triangle_point_distance([s, xa, xb], c) <= r * (1.0 + 1e-9) + 1e-9
                })
        })
    };
    match id {
        _ if media.medium(id).is_some_and(|m| !m.is_homogeneous()) => Kind::General,
        MediumId::Global => {
            if touched(None) {
                Kind::General
            } else {
                Kind::Global
            }
        }
        MediumId::Bounded(i) => {
            let global_matters = media.global.as_ref().is_some_and(|g| g.kt() != [0.0; 3]);
            if global_matters || touched(Some(i)) {
                Kind::General
            } else {
                Kind::Bounded
            }
        }
    }
}

struct PieceCtx<'a> {
    world: &'a World,
    o: DVec3,
    w: DVec3,
    s: DVec3,
    piece: Piece,
    tau_front: [f64; 3],
    kind: Kind,
    method: Method,
    bounded: BoundedModel,
    constant_r: Option<f64>,
}

impl PieceCtx<'_> {
    /// Adds the lit sub-segment [a, b] (full emission) to `g` the way `lit` says: Γ over
    /// [a, b] directly, or the difference Γ(x_a → b) − Γ(x_a → a) from the piece's start.
    fn add_lit(&self, lit: LitIntegration, a: f64, b: f64, g: &mut [f64; 3]) {
        match lit {
            LitIntegration::Direct => {
                let v = self.gamma(a, b);
                for c in 0..3 {
                    g[c] += v[c];
                }
            }
            LitIntegration::Differences => {
                let x_a = self.piece.x_a;
                let (gb, ga) = (self.gamma(x_a, b), self.gamma(x_a, a));
                for c in 0..3 {
                    g[c] += gb[c] - ga[c];
                }
            }
        }
    }

    /// ∫_a^b p V... without σs I: per channel, with the view transmittance from the camera.
    fn gamma(&self, a: f64, b: f64) -> [f64; 3] {
        let medium = self
            .world
            .media
            .medium(self.piece.medium)
            .expect("pieces carry a medium");
        let (kt, phase) = (medium.kt(), medium.phase());
        let mut out = [0.0; 3];
        match self.kind {
            Kind::Global => {
                let mut g = 0.0;
                for c in 0..3 {
                    // Same extinction as the previous channel: same Γ, its own factor (kept
                    // per channel: a ratio of two factors is NaN when both vanish).
                    if c == 0 || kt[c] != kt[c - 1] {
                        g = scatter::gamma(
                            self.method,
                            &phase,
                            kt[c],
                            self.o,
                            self.w,
                            a,
                            b,
                            self.s,
                        );
                    }
                    out[c] = g * (-(self.tau_front[c] - kt[c] * self.piece.x_a)).exp();
                }
            }
            Kind::Bounded => {
                let MediumId::Bounded(i) = self.piece.medium else {
                    unreachable!("bounded pieces have bounded media")
                };
                let shape = &self.world.media.bounded[i].shape;
                let paper =
                    self.method == Method::Taylor4 || self.bounded == BoundedModel::ConstantR;
                let r_model = if paper {
                    RModel::ConstantR(self.constant_r.unwrap_or_else(|| {
                        let mid = self.o + 0.5 * (a + b) * self.w;
                        shape.segment_length_inside(mid, self.s)
                    }))
                } else {
                    RModel::Exact
                };
                let mut g = 0.0;
                for c in 0..3 {
                    if c > 0 && kt[c] == kt[c - 1] {
                        out[c] = g * (-self.tau_front[c]).exp();
                        continue;
                    }
                    g = scatter::gamma_bounded(
                        self.method,
                        &phase,
                        kt[c],
                        self.o,
                        self.w,
                        a,
                        b,
                        self.s,
                        shape,
                        self.piece.x_a,
                        r_model,
                    )
                    .unwrap_or(f64::NAN);
                    out[c] = g * (-self.tau_front[c]).exp();
                }
            }
            Kind::General => return self.gl_phi(a, b, None),
        }
        out
    }

    /// Gauss–Legendre in the φ-form over [a, b] (16 nodes; 8 for `gl8` and `gl8-f32`) with the
    /// exact optical depth of the light path through every medium at every node, times the
    /// emission factor of `spot` at every node when given (a soft spot's band), per channel,
    /// with the view transmittance from the camera; without σs I. In a height fog, the density
    /// ρ multiplies every node and [a, b] is first cut into the parts of
    /// [`scatter::height::plan`] (docs/math.md §12), one rule on each.
    fn gl_phi(&self, a: f64, b: f64, spot: Option<&scene::FrameSpot>) -> [f64; 3] {
        let medium = self
            .world
            .media
            .medium(self.piece.medium)
            .expect("pieces carry a medium");
        let (nodes, weights): (&[f64], &[f64]) =
            if matches!(self.method, Method::Gl8 | Method::Gl8F32) {
                (
                    &scatter::constants::GL8_NODES,
                    &scatter::constants::GL8_WEIGHTS,
                )
            } else {
                (
                    &scatter::constants::GL16_NODES,
                    &scatter::constants::GL16_WEIGHTS,
                )
            };
        let start = self.o + self.piece.x_a * self.w;
        let integrand = |x: f64, point: DVec3| -> [f64; 3] {
            let emission = spot.map_or(1.0, |sp| sp.falloff((point - self.s).normalize_or_zero()));
            if !(emission > 0.0) {
                return [0.0; 3];
            }
            let ln_rho = medium.log_density(point);
            let tau_s = self.world.media.optical_depth(point, self.s);
            let tau_in = medium.optical_depth(start, self.w, x - self.piece.x_a);
            std::array::from_fn(|c| {
                emission * (ln_rho - (tau_s[c] + self.tau_front[c] + tau_in[c])).exp()
            })
        };
        let phase = medium.phase();
        match medium.height_fog() {
            None => scatter::height::gl_phi_parts(
                nodes,
                weights,
                &phase,
                self.o,
                self.w,
                self.s,
                std::iter::once((a, b)),
                integrand,
            ),
            Some(fog) => {
                let (kt_min, kt_max) = extinction_range(medium);
                let v = self.s - self.o;
                let foot = (v.dot(self.w), v.cross(self.w).length().max(scatter::H_MIN));
                let parts =
                    scatter::height::plan(fog, kt_min, kt_max, self.o, self.w, a, b, Some(foot));
                scatter::height::gl_phi_parts(
                    nodes,
                    weights,
                    &phase,
                    self.o,
                    self.w,
                    self.s,
                    parts.iter(),
                    integrand,
                )
            }
        }
    }
}

/// The least positive extinction among the channels that scatter, and the largest extinction,
/// of a medium (the tail cut and the part sizes of [`scatter::height::plan`]); (∞, 0) when no
/// channel scatters.
pub(crate) fn extinction_range(medium: &scatter::Medium) -> (f64, f64) {
    let (kt, sigma_s) = (medium.kt(), medium.sigma_s());
    let kt_min = (0..3)
        .filter(|&c| sigma_s[c] > 0.0 && kt[c] > 0.0)
        .map(|c| kt[c])
        .fold(f64::INFINITY, f64::min);
    (kt_min, kt.iter().copied().fold(0.0, f64::max))
}
