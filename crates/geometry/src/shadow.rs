//! Shadow planes and caps from silhouettes, their back-to-front order, and the exact crossing
//! of a ray with a shadow plane or a cap triangle (the predicates of [`crate::flips`]).
//!
//! **Shadow plane** (Biri et al. 2006, §5.1.3; the geometry of stencil shadow volumes, Crow
//! 1977): for a silhouette edge a → b (oriented as in [`crate::silhouette`]) and the light S,
//! the semi-infinite quad with corners A, B, B + ∞(B − S), A + ∞(A − S). Its normal
//! n = (A − S) × (B − S) / |…| points to the unshadowed (lit) side. In homogeneous coordinates
//! the far corners are the directions (B − S, 0) and (A − S, 0); [`ShadowPlane::quad`] lists
//! the corners B, A, A∞, B∞, counter-clockwise seen from the lit side (front face = lit side).
//!
//! **Directional lights** ([`LightSource::Directional`], light travelling along the unit vector
//! t; see [`crate::light`]): the shadow plane of A → B is {P + λt : P ∈ [A, B], λ ≥ 0}, the
//! limit of the point light's quad as S goes to infinity along −t. Its far corners are one
//! point at infinity, (t, 0), so [`ShadowPlane::quad`] repeats it; its normal is
//! t × (B − A), again toward the lit side. Every formula below is the w → 0 limit of the point
//! light's, scaled by a positive factor, so the predicates keep their signs.
//!
//! **Caps** for a z-fail surface-shadow pass (Everitt & Kilgard 2002): the front cap is the
//! light-facing triangles as they are (front faces toward S, out of the volume); the back cap
//! is the same triangles projected to infinity from S, (p − S, 0), with reversed winding (front
//! faces away from S). For a closed mesh this is equivalent to the classic back cap made of the
//! non-light-facing triangles (they cover the same directions); for an open mesh only this
//! choice closes the volume bounded by the silhouette of [`crate::silhouette`]. A directional
//! light's back cap is the single point (t, 0): its planes already meet there, so it has no
//! back-cap triangles.
//!
//! **Order** (§5.1.4): the key of a plane for camera O is the cosine of the angle between
//! S → O and S → M, M the edge's midpoint. Along any view ray the points' angle from S → O
//! grows monotonically, so rendering by *ascending* key is back to front. For a directional
//! light, the limit of that order: minus the distance from O to M measured across t (along a
//! view ray that distance grows monotonically).
//!
//! **Crossings** ([`crossing`], [`triangle_crossing`], [`CameraFlip`]): where a ray O + tD
//! crosses a quad or a cap triangle, entering shadow (the ray runs against the plane normal) or
//! leaving it. Evaluated in f64 relative to S with signed-volume (Plücker) edge tests; the test
//! on the ray line S → A is one expression shared, with opposite signs, by the two planes that
//! meet there, so the two decide a ray beside the line consistently (watertight). A ray
//! exactly on an edge line is decided by [`edge_side`], the same for every surface that shares
//! the line, as if the ray were turned by an infinitesimal that is the same for every line; the
//! count it gives is the count of a ray beside the line.

use glam::{DVec3, Vec3, Vec4};

use crate::light::LightSource;
use crate::silhouette::{Caster, Silhouette};

/// One shadow plane (see the module doc). Positions are world units, f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowPlane {
    /// First edge endpoint A (the silhouette edge runs A → B).
    pub a: DVec3,
    /// Second edge endpoint B.
    pub b: DVec3,
    /// The light: S, or the direction t of a directional light.
    pub light: LightSource,
    /// Unit normal (A − S) × (B − S) / |…| (t × (B − A) / |…| for a directional light),
    /// pointing to the unshadowed side.
    pub normal: DVec3,
    /// Vertex indices of A and B in the caster's mesh.
    pub vertices: [u32; 2],
    /// The caster's id, as given to [`shadow_planes`].
    pub caster: u32,
}

/// The shadow planes of one caster's silhouette, appended to `out`, tagged with `caster_id`.
pub fn shadow_planes(
    caster: &Caster,
    silhouette: &Silhouette,
    caster_id: u32,
    out: &mut Vec<ShadowPlane>,
) {
    out.reserve(silhouette.edges.len());
    shadow_planes_each(caster, silhouette, caster_id, |p| out.push(p));
}

/// [`shadow_planes`] handed to `each` one plane at a time, in silhouette-edge order.
pub fn shadow_planes_each(
    caster: &Caster,
    silhouette: &Silhouette,
    caster_id: u32,
    mut each: impl FnMut(ShadowPlane),
) {
    let light = silhouette.light;
    for e in &silhouette.edges {
        let [ia, ib] = e.vertices;
        let (a, b) = (caster.position(ia), caster.position(ib));
        let n = plane_normal(light, a, b);
        let len = n.length();
        // A silhouette edge has a triangle that strictly faces S, so S is off the edge's line
        // and n ≠ 0 in exact arithmetic; f64 underflow is the only way to get zero here.
        if len > 0.0 && len.is_finite() {
            each(ShadowPlane {
                a,
                b,
                light,
                normal: n / len,
                vertices: [ia, ib],
                caster: caster_id,
            });
        }
    }
}

/// The front and back caps of one caster's shadow volume as homogeneous triangles (see the
/// module doc), appended to `front` and `back`.
pub fn shadow_caps(
    caster: &Caster,
    silhouette: &Silhouette,
    front: &mut Vec<[Vec4; 3]>,
    back: &mut Vec<[Vec4; 3]>,
) {
    shadow_caps_each(caster, silhouette, |f, b| {
        front.push(*f);
        if let Some(b) = b {
            back.push(*b);
        }
    });
}

/// [`shadow_caps`] handed to `each` one light-facing triangle at a time, in triangle order:
/// its front cap, and its back cap (`None` for a directional light, whose back cap is one
/// point at infinity), so that a caller writes them where it needs them without an
/// intermediate list.
pub fn shadow_caps_each(
    caster: &Caster,
    silhouette: &Silhouette,
    mut each: impl FnMut(&[Vec4; 3], Option<&[Vec4; 3]>),
) {
    let light = silhouette.light;
    let mesh = caster.world_mesh();
    for (t, &f) in silhouette.facing.iter().enumerate() {
        if !f {
            continue;
        }
        let [a, b, c] = mesh.triangles[t].map(|i| mesh.positions[i as usize]);
        let front = [a, b, c].map(|p| p.extend(1.0));
        match light {
            LightSource::Point(s) => {
                let far = |p: Vec3| (p.as_dvec3() - s).as_vec3().extend(0.0);
                each(&front, Some(&[far(a), far(c), far(b)]));
            }
            // A directional light's back cap is one point at infinity (module doc): none here.
            LightSource::Directional(_) => each(&front, None),
        }
    }
}

/// The unnormalised lit-side normal of the shadow plane of the edge a → b: (a − S) × (b − S),
/// or t × (b − a) for a directional light.
#[inline]
fn plane_normal(light: LightSource, a: DVec3, b: DVec3) -> DVec3 {
    match light {
        LightSource::Point(s) => (a - s).cross(b - s),
        LightSource::Directional(t) => t.cross(b - a),
    }
}

/// The paper's back-to-front order key of a point `m` of a flip surface (a shadow plane's edge
/// midpoint, a cap triangle's centroid) for a camera at `camera`: cos(S→O, S→M) (§5.1.4), 1
/// when either vector is zero; for a directional light along t, −|(M − O) × t|, the limit of
/// the cosine's order as S recedes along −t. Render in ascending order.
pub fn order_key(light: impl Into<LightSource>, camera: DVec3, m: DVec3) -> f64 {
    match light.into() {
        LightSource::Point(s) => {
            let so = camera - s;
            let sm = m - s;
            let denom = so.length() * sm.length();
            if denom > 0.0 { so.dot(sm) / denom } else { 1.0 }
        }
        LightSource::Directional(t) => -(m - camera).cross(t).length(),
    }
}

/// [`order_key`] prepared for one light and camera, for sorting: [`OrderRank::of`] is a
/// strictly increasing function of the key, computed without a square root, so ascending rank
/// is ascending key (the paper's back-to-front order). For a point light it is
/// cos·|cos|·|S→O|² = (so·sm)·|so·sm| / |sm|² (so = O − S, sm = M − S; |S→O|² where the key is
/// 1 by convention), for a directional light −|(M − O) × t|². Rounding can order two keys a
/// few ulps apart the other way; the keys of distinct planes lie much further apart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrderRank {
    light: LightSource,
    camera: DVec3,
    /// O − S for a point light.
    so: DVec3,
}

impl OrderRank {
    /// The rank of flip surfaces lit by `light` for a camera at `camera`.
    pub fn new(light: impl Into<LightSource>, camera: DVec3) -> OrderRank {
        let light = light.into();
        let so = match light {
            LightSource::Point(s) => camera - s,
            LightSource::Directional(_) => DVec3::ZERO,
        };
        OrderRank { light, camera, so }
    }

    /// The rank of the point `m` (a shadow plane's edge midpoint, a cap's centroid).
    #[inline]
    pub fn of(&self, m: DVec3) -> f64 {
        match self.light {
            LightSource::Point(s) => {
                let sm = m - s;
                let l2 = sm.length_squared();
                let d = self.so.dot(sm);
                // order_key's convention: a zero vector gives the key 1, the largest.
                if l2 > 0.0 && self.so != DVec3::ZERO {
                    d * d.abs() / l2
                } else {
                    self.so.length_squared()
                }
            }
            LightSource::Directional(t) => -(m - self.camera).cross(t).length_squared(),
        }
    }
}

impl ShadowPlane {
    /// The four corners B, A, A∞, B∞ in homogeneous coordinates (far corners with w = 0),
    /// counter-clockwise seen from the lit side (the side `normal` points to).
    /// For a directional light both far corners are (t, 0).
    pub fn quad(&self) -> [Vec4; 4] {
        let (a, b) = (self.a.as_vec3(), self.b.as_vec3());
        [
            b.extend(1.0),
            a.extend(1.0),
            self.light.away(self.a).as_vec3().extend(0.0),
            self.light.away(self.b).as_vec3().extend(0.0),
        ]
    }

    /// The paper's back-to-front order key for a camera at `camera`: cos(S→O, S→M), M the
    /// edge midpoint (§5.1.4); for a directional light, −|(M − O) × t| (module doc). Render
    /// in ascending order. [`order_key`] of the midpoint.
    pub fn order_key(&self, camera: DVec3) -> f64 {
        order_key(self.light, camera, 0.5 * (self.a + self.b))
    }

    /// [`OrderRank::of`] the edge midpoint: the order of [`ShadowPlane::order_key`] without
    /// its square roots (`rank` made for this plane's light).
    #[inline]
    pub fn order_rank(&self, rank: &OrderRank) -> f64 {
        rank.of(0.5 * (self.a + self.b))
    }
}

/// Signed volume (p × q)·r.
#[inline]
fn triple(p: DVec3, q: DVec3, r: DVec3) -> f64 {
    p.cross(q).dot(r)
}

/// [`edge_side`] for a product `p` computed in another form than e·d, with the line's vector
/// built only for a tie.
#[inline]
fn side_or_tie(p: f64, line: impl FnOnce() -> DVec3) -> f64 {
    if p != 0.0 { p } else { edge_side(line(), 0.0) }
}

/// The side of an edge line on which the ray passes: `p`, the Plücker product e·d of the
/// line's vector `e` with the ray direction, where it is not 0; where it is (the ray meets the
/// line), the sign of e's first non-zero coordinate (x, then y, then z). That is the sign of
/// e·(d + ε δ) for δ = (1, ε, ε²) and ε → 0⁺: the same infinitesimal turn of the ray for
/// every line, so the surfaces that share a line (holding e or −e) decide a ray on it as they
/// decide a ray just beside it: on the line's own test, two planes crossed from the same side
/// give opposite answers (one of them counts the ray), two crossed from opposite sides (they
/// fold back) the same answer. 0 only for e = 0 (a line through the ray's origin).
/// docs/math.md §5b.
#[inline]
pub fn edge_side(e: DVec3, p: f64) -> f64 {
    if p != 0.0 {
        p
    } else if e.x != 0.0 {
        e.x.signum()
    } else if e.y != 0.0 {
        e.y.signum()
    } else if e.z != 0.0 {
        e.z.signum()
    } else {
        0.0
    }
}

/// The crossing (t, entering) of the ray with one plane's quad, if any.
///
/// With S at the origin, u = A − S, v = B − S, n = u × v, o = O − S and m = o × D (the ray's
/// moment), the quad is {αu + βv : α ≥ 0, β ≥ 0, α + β ≥ 1}, and where the ray meets the
/// supporting plane,
/// * u·m = β (n·D) (Plücker product with the line S → A),
/// * −v·m = α (n·D) (line B → S),
/// * D·(u × v) + (v − u)·m = (1 − α − β)(n·D) (line A → B),
///
/// so the three signs decide the crossing without dividing, and t = −(n·o)/(n·D).
///
/// For a directional light the same three predicates are taken as the limit S → ∞ along −t
/// (see [`CameraFlip::from_plane`]), evaluated relative to O.
pub fn crossing(plane: &ShadowPlane, origin: DVec3, direction: DVec3) -> Option<(f64, bool)> {
    let s = match plane.light {
        LightSource::Point(s) => s,
        LightSource::Directional(_) => {
            let flip = CameraFlip::from_plane(plane, origin);
            let nd = flip.n.dot(direction);
            if nd == 0.0 || !nd.is_finite() {
                return None;
            }
            if !flip.inside(direction, nd) {
                return None;
            }
            return Some((flip.n_dot / nd, nd < 0.0));
        }
    };
    let u = plane.a - s;
    let v = plane.b - s;
    let o = origin - s;
    let d = direction;
    let n = u.cross(v);
    let nd = n.dot(d);
    if nd == 0.0 || !nd.is_finite() {
        return None;
    }
    let m = o.cross(d);
    // σ·(u·m) is β|n·D|. The neighbouring plane that ends at A evaluates the same expression
    // negated as its α term; a ray on the line S → A is decided by edge_side with the line's
    // vector (the prepared form's, CameraFlip::from_plane), so both planes decide it alike.
    let sigma = nd.signum();
    let beta = sigma * side_or_tie(u.dot(m), || u.cross(o));
    let alpha = sigma * side_or_tie(-(v.dot(m)), || -v.cross(o));
    let far = sigma * side_or_tie(d.dot(n) + (v - u).dot(m), || n + (v - u).cross(o));
    if !(beta > 0.0 && alpha > 0.0 && far < 0.0) {
        return None;
    }
    let t = -n.dot(o) / nd;
    Some((t, nd < 0.0))
}

/// The crossing (t, along_normal) of the ray `origin + t·direction` with the triangle
/// (p0, p1, p2) (counter-clockwise about its normal), or `None`; along_normal is true when the
/// ray runs along the triangle's normal. Uses the same Plücker edge tests as [`crossing`],
/// relative to `light`, so the edge A → B of a front-cap triangle and of its shadow plane are
/// the same expression; a ray exactly on an edge line is decided by [`edge_side`] as the
/// other surfaces on that line decide it.
pub fn triangle_crossing(
    light: DVec3,
    tri: [DVec3; 3],
    origin: DVec3,
    direction: DVec3,
) -> Option<(f64, bool)> {
    let [p0, p1, p2] = tri.map(|p| p - light);
    let o = origin - light;
    let d = direction;
    let m = o.cross(d);
    // Plücker product with the directed line p → q: (left-ness of the crossing point)·(N·D).
    let edge = |p: DVec3, q: DVec3| {
        side_or_tie(d.dot(p.cross(q)) + (q - p).dot(m), || {
            p.cross(q) + (q - p).cross(o)
        })
    };
    let n = (p1 - p0).cross(p2 - p0);
    let nd = n.dot(d);
    if nd == 0.0 || !nd.is_finite() {
        return None;
    }
    let sigma = nd.signum();
    let inside =
        sigma * edge(p0, p1) > 0.0 && sigma * edge(p1, p2) > 0.0 && sigma * edge(p2, p0) > 0.0;
    if !inside {
        return None;
    }
    let t = n.dot(p0 - o) / nd;
    Some((t, nd > 0.0))
}

/// Whether the direction `direction`, seen from `light`, passes through the triangle: the
/// direction-at-infinity test of the back cap (D = Σ λᵢ pᵢ with every λᵢ ≥ 0).
pub fn direction_in_cone(light: DVec3, tri: [DVec3; 3], direction: DVec3) -> bool {
    let [p0, p1, p2] = tri.map(|p| p - light);
    let orient = triple(p0, p1, p2);
    // (p × q)·D, the same expression as n·D of the shadow plane on the edge p → q.
    let (a, b, c) = (
        triple(p0, p1, direction),
        triple(p1, p2, direction),
        triple(p2, p0, direction),
    );
    if orient > 0.0 {
        a >= 0.0 && b >= 0.0 && c >= 0.0
    } else if orient < 0.0 {
        a <= 0.0 && b <= 0.0 && c <= 0.0
    } else {
        false
    }
}

/// A flip surface (a shadow plane's quad, or a light-facing cap triangle) prepared for rays
/// from one origin O (the camera): the signed-volume edge predicates of [`crossing`] and
/// [`triangle_crossing`] are linear in the ray direction d once O is fixed
/// (u·((O − S) × d) = d·(u × (O − S)), …), so each costs one dot product. Every surface on an
/// edge line holds the same vector for it, or that vector negated (a shadow plane's line A → B
/// is the cap triangle's edge A → B, computed by the same expression), and a ray on the line is
/// decided by [`edge_side`], so the test stays watertight (module doc). The analytic CPU
/// renderer tests its pixels with it in f64, and the GPU's compute mode with its vectors
/// rounded to f32 (rounding is symmetric, so shared lines stay exactly negated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraFlip {
    /// Normal n (unnormalised; lit side for quads, front side for triangles).
    n: DVec3,
    /// n·(S − O) for quads, n·(P0 − O) for triangles: x = this / (n·d).
    n_dot: f64,
    /// Edge line vectors e_k: edge k's predicate is e_k·d (for a quad, k = 2 is the line
    /// A → B: (A − O) × (B − O)).
    e: [DVec3; 3],
    /// A quad (predicates on the lines S→A, B→S, A→B) or a triangle (its three edges).
    quad: bool,
}

impl CameraFlip {
    /// The shadow plane `plane` prepared for rays from `o`.
    ///
    /// For a directional light (t), the limits of the point light's vectors scaled by w → 0
    /// (crate::light), relative to O: n = t × (B − A), e₀ = (A − O) × t (the line A + λt),
    /// e₁ = t × (B − O) (the line B + λt, run toward B), and e₂ = (A − O) × (B − O) (the line
    /// A → B, as for a point light); x = n·(A − O) / (n·d).
    pub fn from_plane(plane: &ShadowPlane, o: DVec3) -> CameraFlip {
        let s = match plane.light {
            LightSource::Point(s) => s,
            LightSource::Directional(t) => {
                let (ao, bo) = (plane.a - o, plane.b - o);
                let n = t.cross(plane.b - plane.a);
                return CameraFlip {
                    n,
                    n_dot: n.dot(ao),
                    e: [ao.cross(t), t.cross(bo), ao.cross(bo)],
                    quad: true,
                };
            }
        };
        let (u, v, oo) = (plane.a - s, plane.b - s, o - s);
        let n = u.cross(v);
        CameraFlip {
            n,
            n_dot: -n.dot(oo),
            // The line A → B as the cap triangle's edge (from_triangle) writes it.
            e: [u.cross(oo), -v.cross(oo), u.cross(v) + (v - u).cross(oo)],
            quad: true,
        }
    }

    /// The light-facing triangle `tri` (counter-clockwise about its normal, which faces
    /// `light`) prepared for rays from `o`.
    pub fn from_triangle(light: DVec3, tri: [DVec3; 3], o: DVec3) -> CameraFlip {
        let [p0, p1, p2] = tri.map(|q| q - light);
        let oo = o - light;
        let edge = |a: DVec3, b: DVec3| a.cross(b) + (b - a).cross(oo);
        let n = (p1 - p0).cross(p2 - p0);
        CameraFlip {
            n,
            n_dot: n.dot(p0 - oo),
            e: [edge(p0, p1), edge(p1, p2), edge(p2, p0)],
            quad: false,
        }
    }

    /// The crossing (x, s) of the ray `O + x·d` with the surface, x > 0: s = +1 where the ray
    /// enters shadow (walking away from O), −1 where it leaves; or `None`.
    #[inline]
    pub fn crossing(&self, d: DVec3) -> Option<(f64, i32)> {
        let nd = self.n.dot(d);
        if nd == 0.0 || !nd.is_finite() {
            return None;
        }
        let against = nd < 0.0;
        if !self.inside(d, nd) {
            return None;
        }
        let x = self.n_dot / nd;
        // Quads: entering shadow when running against the lit-side normal. Triangles (front
        // toward the light): running against the front normal enters shadow too.
        (x > 0.0 && x.is_finite()).then_some((x, if against { 1 } else { -1 }))
    }

    /// The edge predicates of `crossing` and `triangle_crossing` for the direction `d`, with
    /// nd = n·d ≠ 0 and the crossing direction's sign σ: inside the quad's wedge and beyond
    /// its line A → B, or inside the triangle's three edges. A ray on a line is decided by
    /// [`edge_side`].
    #[inline]
    fn inside(&self, d: DVec3, nd: f64) -> bool {
        let sigma = nd.signum();
        let side = |k: usize| sigma * edge_side(self.e[k], self.e[k].dot(d));
        let far = side(2);
        side(0) > 0.0 && side(1) > 0.0 && if self.quad { far < 0.0 } else { far > 0.0 }
    }

    /// The normal n (unnormalised) and the offset n_dot of the crossing distance
    /// x = n_dot / (n·d).
    pub fn plane(&self) -> (DVec3, f64) {
        (self.n, self.n_dot)
    }

    /// The three edge vectors whose dot products with d are the edge predicates.
    pub fn edges(&self) -> [DVec3; 3] {
        self.e
    }

    /// Whether this is a shadow plane's quad (else a cap triangle).
    pub fn is_quad(&self) -> bool {
        self.quad
    }
}
