//! In-scattering from a directional light (the sun) along a view ray's lit sub-segments, for
//! the analytic renderer.
//!
//! A directional light of irradiance E whose light travels along the unit vector t reaches
//! every point X from the same direction, so the phase angle is the same along a whole view
//! ray: cos α = t·(−ω) (α = 0 is forward scattering, looking into the sun). Over a lit
//! sub-segment [a, b] of a media piece owned by a medium of extinction kt and scattering σs,
//! with τ_f the optical depth from the camera to the piece's start x_a, the in-scattered
//! radiance is
//!
//!   L = σs · p(cos α) · E · ∫_a^b e^{−τ_f − kt (x − x_a)} · e^{−τ_sun(X(x))} dx,
//!
//! where τ_sun(X) is the optical depth of the path from X toward the sun. By the convention of
//! docs/scene-format.md, a homogeneous global medium does not attenuate that path; bounded
//! media and a global height fog do, exactly.
//! * **No bounded medium on the sun's paths** (the usual case: one global fog): τ_sun = 0 and
//!   the integral is the closed form e^{−τ_f − kt (a − x_a)} (1 − e^{−kt (b − a)}) / kt, also for
//!   b = ∞ (a ray that hits nothing). Whether a bounded medium can lie on the paths is decided
//!   conservatively, by its bounding sphere against the half-strip {X(x) − λt : x ∈ [a, b],
//!   λ ≥ 0} that the paths sweep (polyhedral media always count).
//! * **Otherwise**: τ_sun(X(x)) is piecewise linear in x for boxes and polyhedra (it changes
//!   slope where the path starts to leave through another face) and piecewise smooth for
//!   spheres, so the integral is taken by 16-node Gauss–Legendre, each half refined again
//!   until two levels agree to 10⁻⁹ relative (at most 10 levels), with the exact τ_sun of
//!   [`crate::media::MediaField::sun_optical_depth`] at every node. A piece longer than 50
//!   optical depths of its slowest decaying channel (an infinite one included) is cut there
//!   first: its tail weighs below e^{−50}.
//! * **Height fog** (docs/math.md §12): in a height-fog piece σs and kt carry the density
//!   ρ(X), so the integrand is ρ e^{−τ_f − τ(X(x_a), X) − τ_sun}, with the fog's closed-form
//!   column in τ, and a global height fog attenuates every sun path (its column toward the sun
//!   is finite). Where the global fog is the only medium on the sun's paths, the integral has
//!   the closed form of [`scatter::height::sun_height_closed`] (d(τ + τ_sun)/dx is a constant
//!   times ρ); otherwise the adaptive rule, on the parts of
//!   [`scatter::height::plan`] (the tail and density cuts, and parts over which ln ρ and τ
//!   change by at most 4), each refined as above.

use glam::DVec3;

use crate::media::{MediumId, Piece};
use crate::world::World;

/// Relative agreement of two refinement levels at which adaptive Gauss–Legendre stops.
const REFINE_TOLERANCE: f64 = 1e-9;
/// Refinement levels at most (2¹⁰ sub-intervals of 16 nodes on the worst sub-segment).
const MAX_LEVELS: u32 = 10;
/// e^{−50} ≈ 2e−22: the tail of an infinite piece beyond 50 optical depths.
const TAIL_DEPTHS: f64 = 50.0;

/// Adds to `out` the sun's in-scattering over the lit sub-segments `lit` (ascending, in ray
/// distance) of the view ray `o + x·w` with media `pieces` (each with the optical depth from
/// the camera to its start), for a directional light travelling along `t` with irradiance
/// `irradiance` (W/m²).
#[allow(clippy::too_many_arguments)]
pub(crate) fn add_inscattering(
    world: &World,
    pieces: &[(Piece, [f64; 3])],
    lit: &[(f64, f64)],
    o: DVec3,
    w: DVec3,
    t: DVec3,
    irradiance: [f64; 3],
    out: &mut [f64; 3],
) {
    // p(cos α) with cos α = −t·w, from w = (1 + cos α)/2 = |w − t|²/4 and
    // w̄ = (1 − cos α)/2 = |w + t|²/4, which keep the forward peak precise.
    let (fw, bw) = (
        (w - t).length_squared() * 0.25,
        (w + t).length_squared() * 0.25,
    );
    // A global height fog attenuates every sun path (docs/math.md §12).
    let global_fog = world
        .media
        .global
        .as_ref()
        .is_some_and(|g| !g.is_homogeneous());
    for (piece, tau_front) in pieces {
        let Some(medium) = world.media.medium(piece.medium) else {
            continue;
        };
        let (kt, sigma_s) = (medium.kt(), medium.sigma_s());
        if sigma_s == [0.0; 3] {
            continue;
        }
        let p = medium.phase().eval_w(fw, bw);
        for &(a, b) in lit {
            let (a, b) = (a.max(piece.x_a), b.min(piece.x_b));
            if !(b > a) {
                continue;
            }
            let xa = o + a * w;
            let touched = piece.medium != MediumId::Global || {
                let xb = if b.is_finite() { o + b * w } else { xa };
                sun_paths_meet_bounded(world, xa, xb, b.is_infinite().then_some(w), -t)
            };
            let g = if touched {
                adaptive(world, o, w, -t, piece, tau_front, medium, a, b)
            } else if global_fog {
                fog_closed_form(world, o, w, -t, piece, tau_front, medium, a, b)
            } else {
                closed_form(piece, tau_front, kt, a, b)
            };
            for c in 0..3 {
                if sigma_s[c] > 0.0 {
                    out[c] += sigma_s[c] * p * irradiance[c] * g[c];
                }
            }
        }
    }
}

/// ∫_a^b e^{−τ_f − kt (x − x_a)} dx per channel (b may be ∞; then kt > 0 is required for a
/// finite value and the channel's σs is 0 otherwise).
fn closed_form(piece: &Piece, tau_front: &[f64; 3], kt: [f64; 3], a: f64, b: f64) -> [f64; 3] {
    std::array::from_fn(|c| {
        let front = (-(tau_front[c] + kt[c] * (a - piece.x_a))).exp();
        let len = b - a;
        let span = if kt[c] > 0.0 {
            if len.is_infinite() {
                1.0 / kt[c]
            } else {
                -(-kt[c] * len).exp_m1() / kt[c]
            }
        } else {
            len
        };
        front * span
    })
}

/// The closed form of a global height fog with nothing else on the sun's paths
/// ([`scatter::height::sun_height_closed`], docs/math.md §12), per channel.
#[allow(clippy::too_many_arguments)]
fn fog_closed_form(
    world: &World,
    o: DVec3,
    w: DVec3,
    toward: DVec3,
    piece: &Piece,
    tau_front: &[f64; 3],
    medium: &scatter::Medium,
    a: f64,
    b: f64,
) -> [f64; 3] {
    let start = o + piece.x_a * w;
    let xa = o + a * w;
    let tau_in = medium.optical_depth(start, w, a - piece.x_a);
    let tau_sun = world.media.sun_optical_depth(xa, toward);
    let column = medium.column(xa, w, b - a);
    let kt = medium.kt();
    std::array::from_fn(|c| {
        let ln_t_a = -(tau_front[c] + tau_in[c] + tau_sun[c]);
        scatter::height::sun_height_closed(kt[c], ln_t_a, column, w.y, toward.y)
    })
}

/// The integral with the exact τ_sun at every node, and the density ρ at every node in a
/// height fog (module doc).
#[allow(clippy::too_many_arguments)]
fn adaptive(
    world: &World,
    o: DVec3,
    w: DVec3,
    toward: DVec3,
    piece: &Piece,
    tau_front: &[f64; 3],
    medium: &scatter::Medium,
    a: f64,
    b: f64,
) -> [f64; 3] {
    // Beyond 50 optical depths of the slowest decaying channel (the least positive kt) the
    // tail weighs below e^{−50}: cut there, finite or infinite piece alike. A channel with
    // kt = 0 has σs = 0 and is not needed.
    let (kmin, kmax) = crate::analytic::extinction_range(medium);
    if !kmin.is_finite() {
        return [0.0; 3];
    }
    let start = o + piece.x_a * w;
    let f = |x: f64| -> [f64; 3] {
        let point = o + x * w;
        let tau_sun = world.media.sun_optical_depth(point, toward);
        let tau_in = medium.optical_depth(start, w, x - piece.x_a);
        let ln_rho = medium.log_density(point);
        std::array::from_fn(|c| (ln_rho - (tau_front[c] + tau_in[c] + tau_sun[c])).exp())
    };
    let integrate = |a: f64, b: f64| {
        let whole = gl16(&f, a, b);
        refine(&f, a, b, whole, MAX_LEVELS)
    };
    match medium.height_fog() {
        None => integrate(a, b.min(a + TAIL_DEPTHS / kmin)),
        // The same cut in the fog's column, the density window, and parts over which ln ρ and
        // τ change by at most 4 (docs/math.md §12), each refined as above.
        Some(fog) => {
            let mut out = [0.0; 3];
            for (pa, pb) in scatter::height::plan(fog, kmin, kmax, o, w, a, b, None).iter() {
                let v = integrate(pa, pb);
                for c in 0..3 {
                    out[c] += v[c];
                }
            }
            out
        }
    }
}

fn refine(f: &impl Fn(f64) -> [f64; 3], a: f64, b: f64, whole: [f64; 3], levels: u32) -> [f64; 3] {
    let m = 0.5 * (a + b);
    let (left, right) = (gl16(f, a, m), gl16(f, m, b));
    let halves: [f64; 3] = std::array::from_fn(|c| left[c] + right[c]);
    let scale = halves.iter().copied().fold(0.0, f64::max);
    let agree = (0..3).all(|c| (halves[c] - whole[c]).abs() <= REFINE_TOLERANCE * scale);
    if agree || levels == 0 || !(m > a && b > m) {
        return halves;
    }
    let (l, r) = (
        refine(f, a, m, left, levels - 1),
        refine(f, m, b, right, levels - 1),
    );
    std::array::from_fn(|c| l[c] + r[c])
}

/// 16-node Gauss–Legendre over [a, b], per channel.
fn gl16(f: &impl Fn(f64) -> [f64; 3], a: f64, b: f64) -> [f64; 3] {
    let (half, mid) = (0.5 * (b - a), 0.5 * (a + b));
    let mut out = [0.0; 3];
    for (&xn, &wt) in scatter::constants::GL16_NODES
        .iter()
        .zip(&scatter::constants::GL16_WEIGHTS)
    {
        let v = f(mid + half * xn);
        for c in 0..3 {
            out[c] += wt * v[c];
        }
    }
    out.map(|v| v * half)
}

/// Whether a bounded medium may lie on the sun's paths from the view segment [xa, xb] (or the
/// ray from xa along `ray_dir` when given): its bounding sphere against the half-strip swept
/// from the segment toward the sun (`toward`, unit). Polyhedra always count.
fn sun_paths_meet_bounded(
    world: &World,
    xa: DVec3,
    xb: DVec3,
    ray_dir: Option<DVec3>,
    toward: DVec3,
) -> bool {
    world.media.bounded.iter().any(|m| {
        let Some((c, r)) = m.shape.bounding_sphere() else {
            return true;
        };
        let reach = r * (1.0 + 1e-9) + 1e-9;
        match ray_dir {
            // An infinite view ray sweeps a quarter plane: project the sphere's centre onto
            // the plane of the ray and the sun direction, and clamp to the quadrant.
            Some(d) => quadrant_distance(xa, d, toward, c) <= reach,
            None => strip_distance(xa, xb, toward, c) <= reach,
        }
    })
}

/// Distance from `c` to {xa + u (xb − xa) + λ·toward : u ∈ [0, 1], λ ≥ 0}.
fn strip_distance(xa: DVec3, xb: DVec3, toward: DVec3, c: DVec3) -> f64 {
    let e = xb - xa;
    // Candidates: the three boundary pieces (the segment and the two rays), and the interior
    // minimum when it lies inside the strip. The region is convex, so the least is exact.
    let ray = |p: DVec3| {
        let l = (c - p).dot(toward).max(0.0);
        (c - (p + l * toward)).length()
    };
    let seg = {
        let l2 = e.length_squared();
        let u = if l2 > 0.0 {
            ((c - xa).dot(e) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (c - (xa + u * e)).length()
    };
    let mut best = seg.min(ray(xa)).min(ray(xb));
    // Interior: solve the 2×2 normal equations of c ≈ xa + u e + λ toward.
    let (ee, et, tt) = (e.dot(e), e.dot(toward), toward.dot(toward));
    let det = ee * tt - et * et;
    if det > 1e-12 * ee * tt {
        let r = c - xa;
        let (re, rt) = (r.dot(e), r.dot(toward));
        let u = (re * tt - rt * et) / det;
        let l = (rt * ee - re * et) / det;
        if (0.0..=1.0).contains(&u) && l >= 0.0 {
            best = best.min((r - u * e - l * toward).length());
        }
    }
    best
}

/// Distance from `c` to {xa + u·d + λ·toward : u ≥ 0, λ ≥ 0}.
fn quadrant_distance(xa: DVec3, d: DVec3, toward: DVec3, c: DVec3) -> f64 {
    let r = c - xa;
    let ray = |p: DVec3, dir: DVec3| {
        let l = (c - p).dot(dir).max(0.0);
        (c - (p + l * dir)).length()
    };
    let mut best = ray(xa, d).min(ray(xa, toward));
    let (dd, dt, tt) = (d.dot(d), d.dot(toward), toward.dot(toward));
    let det = dd * tt - dt * dt;
    if det > 1e-12 * dd * tt {
        let (rd, rt) = (r.dot(d), r.dot(toward));
        let u = (rd * tt - rt * dt) / det;
        let l = (rt * dd - rd * dt) / det;
        if u >= 0.0 && l >= 0.0 {
            best = best.min((r - u * d - l * toward).length());
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strip_distance_matches_a_dense_search() {
        // The closed-form distance to the half-strip against a brute-force search over a fine
        // grid of the strip's parameters: the grid's spacing bounds the search's own error.
        let (xa, xb, toward) = (
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(2.0, 0.5, 0.0),
            DVec3::new(0.0, 1.0, 0.3).normalize(),
        );
        for c in [
            DVec3::new(1.0, 3.0, 0.2),
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(3.0, 1.0, 2.0),
            DVec3::new(1.0, 0.2, -1.0),
        ] {
            let exact = strip_distance(xa, xb, toward, c);
            let mut best = f64::INFINITY;
            for i in 0..=400 {
                for j in 0..=800 {
                    let p = xa + (i as f64 / 400.0) * (xb - xa) + (j as f64 / 100.0) * toward;
                    best = best.min((c - p).length());
                }
            }
            assert!(exact <= best + 1e-12, "{c}: {exact} > {best}");
            assert!(best - exact < 0.02, "{c}: {exact} vs {best}");
        }
    }
}
