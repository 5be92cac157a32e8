//! Shadow planes and caps from silhouettes; ordering, facing, culling, meshing, and the
//! crossings of a ray with a set of shadow planes.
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
//! **Culling** (§5.2): [`ShadowPlane::can_cut`] is an exact separating-axis test between the
//! semi-infinite quad and an axis-aligned box (face normals of both, and the cross products of
//! the box axes with the quad's edge directions AB, A − S, B − S; the projection of the quad is
//! unbounded on the side its far directions point to); a plane is culled only when the box
//! lies entirely outside it. Checked against an exact clipping oracle on 20 000 random cases.
//!
//! **Meshed planes** (§5.1.5): [`ShadowPlane::meshed`] subdivides the quad along the light
//! direction, with rows at distances from S growing geometrically (finer near the light, where
//! the 1/r² falloff varies fastest), optionally ending with a row at infinity (w = 0). The
//! silhouette edge itself is not subdivided, as the paper advises.
//!
//! **Crossings** ([`plane_crossings`]): all crossings of a ray O + tD, t in [t_min, t_max], with
//! the quads, sorted by t, each entering shadow (the ray runs against the plane normal) or
//! leaving it. Evaluated in f64 relative to S with signed-volume (Plücker) edge tests; the test
//! on the ray line S → A is one expression shared, with opposite signs, by the two planes that
//! meet there, so a ray through a silhouette vertex's line is counted on exactly one of them
//! (watertight), except when it lies exactly on that line.

use glam::{DVec3, Vec3, Vec4};

use crate::light::LightSource;

use crate::mesh::Aabb;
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

/// How a ray crosses a shadow plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// Ray parameter of the crossing point O + tD.
    pub t: f64,
    /// Index of the plane in the slice given to [`plane_crossings`].
    pub plane: u32,
    /// True when the ray enters shadow here (it runs against the plane normal).
    pub entering: bool,
}

/// A shadow plane subdivided for per-vertex evaluation (see [`ShadowPlane::meshed`]).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshedPlane {
    /// Vertices in homogeneous world coordinates: rows of two, (A_i, B_i), from the edge
    /// outward; the last row has w = 0 when extended to infinity.
    pub vertices: Vec<Vec4>,
    /// Triangles, counter-clockwise seen from the lit side, as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// The shadow planes of one caster's silhouette, appended to `out`, tagged with `caster_id`.
pub fn shadow_planes(
    caster: &Caster,
    silhouette: &Silhouette,
    caster_id: u32,
    out: &mut Vec<ShadowPlane>,
) {
    let light = silhouette.light;
    out.reserve(silhouette.edges.len());
    for e in &silhouette.edges {
        let [ia, ib] = e.vertices;
        let (a, b) = (caster.position(ia), caster.position(ib));
        let n = plane_normal(light, a, b);
        let len = n.length();
        // A silhouette edge has a triangle that strictly faces S, so S is off the edge's line
        // and n ≠ 0 in exact arithmetic; f64 underflow is the only way to get zero here.
        if len > 0.0 && len.is_finite() {
            out.push(ShadowPlane {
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

/// Sorts planes back to front for a camera at `camera` (ascending [`ShadowPlane::order_key`]).
pub fn sort_back_to_front(planes: &mut [ShadowPlane], camera: DVec3) {
    planes.sort_by(|p, q| p.order_key(camera).total_cmp(&q.order_key(camera)));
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

    /// True when a camera at `camera` sees the plane's front face (the camera is on the lit
    /// side of the plane's supporting plane).
    pub fn faces_camera(&self, camera: DVec3) -> bool {
        let on_plane = self.light.point().unwrap_or(self.a);
        self.normal.dot(camera - on_plane) > 0.0
    }

    /// False only when the quad cannot meet the box (exact separating-axis test; see the
    /// module doc).
    pub fn can_cut(&self, bounds: &Aabb) -> bool {
        if bounds.is_empty() {
            return false;
        }
        let c = bounds.center().as_dvec3();
        let h = bounds.half_extents().as_dvec3();
        // Work relative to the box centre.
        let a = self.a - c;
        let b = self.b - c;
        let da = self.light.away(self.a);
        let db = self.light.away(self.b);
        let ab = self.b - self.a;
        // Projection of the quad on `axis`: [min(A, B), max(A, B)] widened to ±∞ where a far
        // direction A − S or B − S has a component along it. Components below 1e−12 of
        // |direction|·|axis| are rounding of an exact zero (axes built perpendicular to a
        // direction) and count as zero; a true component that small would only reach the box
        // some 1e12 edge lengths away.
        let (la, lb) = (da.length(), db.length());
        let separated = |axis: DVec3, in_plane: bool| -> bool {
            let len = axis.length();
            if len == 0.0 {
                return false;
            }
            let r = h.x * axis.x.abs() + h.y * axis.y.abs() + h.z * axis.z.abs();
            let (pa, pb) = (a.dot(axis), b.dot(axis));
            let zero = |k: f64, l: f64| in_plane || k.abs() <= 1e-12 * l * len;
            let ka = if zero(da.dot(axis), la) {
                0.0
            } else {
                da.dot(axis)
            };
            let kb = if zero(db.dot(axis), lb) {
                0.0
            } else {
                db.dot(axis)
            };
            let mut lo = pa.min(pb);
            let mut hi = pa.max(pb);
            if ka > 0.0 || kb > 0.0 {
                hi = f64::INFINITY;
            }
            if ka < 0.0 || kb < 0.0 {
                lo = f64::NEG_INFINITY;
            }
            lo > r || hi < -r
        };
        // The quad lies in its plane: its projection on the normal is the point A·n. (For a
        // directional light da = db = t, so the normal is taken from the edge instead.)
        let normal = if self.light.is_directional() {
            ab.cross(da)
        } else {
            da.cross(db)
        };
        if separated(normal, true) {
            return false;
        }
        for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
            if separated(axis, false)
                || separated(axis.cross(ab), false)
                || separated(axis.cross(da), false)
                || separated(axis.cross(db), false)
            {
                return false;
            }
        }
        true
    }

    /// The quad subdivided along the light direction into `rows` bands: row i of vertices lies
    /// at parameter k_i = ratio^i − 1 beyond the edge (A + k_i (A − S), B + k_i (B − S)), with
    /// `ratio` chosen so the last finite row reaches `far` times the edge's distance from S;
    /// with `to_infinity`, a final row at infinity (w = 0) closes the plane. `rows` ≥ 1 and
    /// `far` > 1; out-of-range values are clamped to those bounds.
    pub fn meshed(&self, rows: u32, far: f64, to_infinity: bool) -> MeshedPlane {
        let rows = rows.max(1);
        let far = if far.is_finite() && far > 1.0 {
            far
        } else {
            2.0
        };
        let ratio = far.powf(1.0 / rows as f64);
        let mut vertices = Vec::with_capacity(2 * rows as usize + 4);
        let mut scale = 1.0;
        match self.light {
            LightSource::Point(s) => {
                let (sa, sb) = (self.a - s, self.b - s);
                for _ in 0..=rows {
                    vertices.push((s + scale * sa).as_vec3().extend(1.0));
                    vertices.push((s + scale * sb).as_vec3().extend(1.0));
                    scale *= ratio;
                }
            }
            LightSource::Directional(t) => {
                // Rows A + (ratio^i − 1) L t: the edge length L is the distance scale, as
                // there is no S to measure from.
                let step = (self.b - self.a).length() * t;
                for _ in 0..=rows {
                    vertices.push((self.a + (scale - 1.0) * step).as_vec3().extend(1.0));
                    vertices.push((self.b + (scale - 1.0) * step).as_vec3().extend(1.0));
                    scale *= ratio;
                }
            }
        }
        let (sa, sb) = (self.light.away(self.a), self.light.away(self.b));
        if to_infinity {
            vertices.push(sa.as_vec3().extend(0.0));
            vertices.push(sb.as_vec3().extend(0.0));
        }
        let bands = vertices.len() as u32 / 2 - 1;
        let mut triangles = Vec::with_capacity(2 * bands as usize);
        for i in 0..bands {
            let (a0, b0, a1, b1) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
            // Same winding as `quad`: B, A, A', B' is counter-clockwise seen from the lit side.
            triangles.push([b0, a0, a1]);
            triangles.push([b0, a1, b1]);
        }
        MeshedPlane {
            vertices,
            triangles,
        }
    }
}

/// Signed volume (p × q)·r.
#[inline]
fn triple(p: DVec3, q: DVec3, r: DVec3) -> f64 {
    p.cross(q).dot(r)
}

/// All crossings of the ray `origin + t·direction`, `t_min ≤ t ≤ t_max`, with the planes'
/// semi-infinite quads, sorted by t (ties by plane index), written to `out` (cleared first).
/// `direction` need not be unit length; t is in units of it.
pub fn plane_crossings(
    planes: &[ShadowPlane],
    origin: DVec3,
    direction: DVec3,
    t_min: f64,
    t_max: f64,
    out: &mut Vec<Crossing>,
) {
    out.clear();
    for (i, p) in planes.iter().enumerate() {
        if let Some((t, entering)) = crossing(p, origin, direction)
            && t >= t_min
            && t <= t_max
        {
            out.push(Crossing {
                t,
                plane: i as u32,
                entering,
            });
        }
    }
    out.sort_by(|x, y| x.t.total_cmp(&y.t).then(x.plane.cmp(&y.plane)));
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
    // negated as its α term; one of the two tests is strict, so a ray through the line S → A
    // is counted on exactly one of them.
    let sigma = nd.signum();
    let beta = sigma * u.dot(m);
    let alpha = sigma * -(v.dot(m));
    let far = sigma * (d.dot(n) + (v - u).dot(m));
    if !(beta > 0.0 && alpha >= 0.0 && far <= 0.0) {
        return None;
    }
    let t = -n.dot(o) / nd;
    Some((t, nd < 0.0))
}

/// The crossing (t, along_normal) of the ray `origin + t·direction` with the triangle
/// (p0, p1, p2) (counter-clockwise about its normal), or `None`; along_normal is true when the
/// ray runs along the triangle's normal. Uses the same Plücker edge tests as [`crossing`],
/// relative to `light`, so the edge A → B of a front-cap triangle and of its shadow plane are
/// the same expression. A ray exactly on an edge line may be counted by both triangles that
/// share it (a measure-zero event for generic rays).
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
    let edge = |p: DVec3, q: DVec3| d.dot(p.cross(q)) + (q - p).dot(m);
    let n = (p1 - p0).cross(p2 - p0);
    let nd = n.dot(d);
    if nd == 0.0 || !nd.is_finite() {
        return None;
    }
    let sigma = nd.signum();
    let inside =
        sigma * edge(p0, p1) >= 0.0 && sigma * edge(p1, p2) >= 0.0 && sigma * edge(p2, p0) >= 0.0;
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
/// (u·((O − S) × d) = d·(u × (O − S)), …), so each costs one dot product. Two surfaces sharing
/// an edge line evaluate the same vector, negated, so the test stays watertight: a ray through
/// the line S → A shared by two neighbouring planes is counted on exactly one of them. The
/// analytic CPU renderer tests its pixels with it in f64, and the GPU's compute mode with its
/// vectors rounded to f32 (rounding is symmetric, so shared edges stay exactly negated).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraFlip {
    /// Normal n (unnormalised; lit side for quads, front side for triangles).
    n: DVec3,
    /// n·(S − O) for quads, n·(P0 − O) for triangles: x = this / (n·d).
    n_dot: f64,
    /// Edge vectors e_k: edge k's predicate is e_k·d.
    e: [DVec3; 3],
    /// A quad (predicates on the lines S→A, B→S, A→B) or a triangle (its three edges).
    quad: bool,
}

impl CameraFlip {
    /// The shadow plane `plane` prepared for rays from `o`.
    ///
    /// For a directional light (t), the limits of the point light's vectors scaled by w → 0
    /// (crate::light), relative to O: n = t × (B − A), e₀ = (A − O) × t (the line A + λt),
    /// e₁ = t × (B − O) (the line B + λt, run toward B), and e₂ = (A − O) × (B − O) − n, so
    /// that n·d + e₂·d is the edge line's Plücker product with the ray, as for a point light;
    /// x = n·(A − O) / (n·d).
    pub fn from_plane(plane: &ShadowPlane, o: DVec3) -> CameraFlip {
        let s = match plane.light {
            LightSource::Point(s) => s,
            LightSource::Directional(t) => {
                let (ao, bo) = (plane.a - o, plane.b - o);
                let n = t.cross(plane.b - plane.a);
                return CameraFlip {
                    n,
                    n_dot: n.dot(ao),
                    e: [ao.cross(t), t.cross(bo), ao.cross(bo) - n],
                    quad: true,
                };
            }
        };
        let (u, v, oo) = (plane.a - s, plane.b - s, o - s);
        let n = u.cross(v);
        CameraFlip {
            n,
            n_dot: -n.dot(oo),
            e: [u.cross(oo), -v.cross(oo), (v - u).cross(oo)],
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
    /// nd = n·d ≠ 0 and the crossing direction's sign σ.
    #[inline]
    fn inside(&self, d: DVec3, nd: f64) -> bool {
        let sigma = nd.signum();
        let (a, b) = (sigma * self.e[0].dot(d), sigma * self.e[1].dot(d));
        if self.quad {
            a > 0.0 && b >= 0.0 && sigma * (nd + self.e[2].dot(d)) <= 0.0
        } else {
            a >= 0.0 && b >= 0.0 && sigma * self.e[2].dot(d) >= 0.0
        }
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
