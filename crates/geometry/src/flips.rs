//! Stage 2 of the method, in one place: the surfaces across which a view ray changes its
//! shadow count for one light ("flip surfaces"), built from a caster's silhouette. The CPU
//! renderer (`crepuscular_cpu::World::flip_surfaces`) and the GPU frame data
//! (`crepuscular_gpu::FrameGeometry::build`) both call [`flip_surfaces`], and take from each
//! [`FlipSurface`] what their pass needs: its exact crossing with a ray, its form prepared for
//! rays from the camera ([`CameraFlip`]), its homogeneous polygon (for binning and
//! rasterising), its lit-side plane, and its place in the paper's back-to-front order.
//!
//! Two kinds, both oriented by a normal that points to the **lit** side:
//! * **shadow planes** ([`ShadowPlane`]): for a silhouette edge A → B of a caster seen from
//!   the light S, the semi-infinite quad {S + λ(P − S) : P ∈ [A, B], λ ≥ 1} (its far edge at
//!   infinity, w = 0); for a directional light travelling along t, {P + λt : P ∈ [A, B],
//!   λ ≥ 0}, a triangle whose far vertex is the single point at infinity (t, 0);
//! * **front caps of undrawn casters**: a light-facing triangle of a caster that is not drawn
//!   (a spot's open cone). A view ray may pass through it, and crossing it from the light's
//!   side enters shadow. A drawn caster's caps are not flip surfaces: a view ray stops at the
//!   first drawn surface, so it cannot cross one before its visible point.
//!
//! A crossing at distance x along the ray with ω·n < 0 goes from the lit to the shadowed side:
//! walking away from the camera the count increases there, walking toward it it decreases.

use glam::DVec3;

use crate::light::LightSource;
use crate::shadow::{self, CameraFlip, OrderRank, ShadowPlane};
use crate::silhouette::{Caster, Silhouette};

/// A surface whose crossing flips one light's shadow count (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlipSurface {
    /// A shadow plane: the semi-infinite quad behind a silhouette edge.
    Plane(ShadowPlane),
    /// A light-facing triangle of an undrawn caster, counter-clockwise about its normal (which
    /// faces the light).
    Cap {
        /// Corners, world units (the caster's f32 world positions, exactly).
        p: [DVec3; 3],
        /// The light it faces.
        light: LightSource,
    },
}

/// The flip surfaces of one caster for the light its silhouette was computed for, appended to
/// `out`: the shadow planes of every silhouette edge (tagged `caster_id`, see
/// [`shadow::shadow_planes`]), then, when the caster is not `drawn`, its light-facing triangles
/// in triangle order.
pub fn flip_surfaces(
    caster: &Caster,
    silhouette: &Silhouette,
    caster_id: u32,
    drawn: bool,
    out: &mut Vec<FlipSurface>,
) {
    out.reserve(silhouette.edges.len());
    shadow::shadow_planes_each(caster, silhouette, caster_id, |p| {
        out.push(FlipSurface::Plane(p))
    });
    if drawn {
        return;
    }
    let light = silhouette.light;
    let mesh = caster.world_mesh();
    for (t, &facing) in silhouette.facing.iter().enumerate() {
        if facing {
            let p = mesh.triangles[t].map(|i| mesh.positions[i as usize].as_dvec3());
            out.push(FlipSurface::Cap { p, light });
        }
    }
}

impl FlipSurface {
    /// Whether this is a shadow plane (else a cap triangle).
    pub fn is_plane(&self) -> bool {
        matches!(self, FlipSurface::Plane(_))
    }

    /// The light the surface belongs to.
    pub fn light(&self) -> LightSource {
        match *self {
            FlipSurface::Plane(p) => p.light,
            FlipSurface::Cap { light, .. } => light,
        }
    }

    /// The crossing distance x > 0 of the ray `o + x·w`, and +1 when it enters shadow (walking
    /// away from `o`) or −1 when it leaves; or `None`. The predicates are
    /// [`shadow::crossing`] and [`shadow::triangle_crossing`], watertight across surfaces that
    /// share an edge line.
    #[inline]
    pub fn crossing(&self, o: DVec3, w: DVec3) -> Option<(f64, i32)> {
        let (x, sign) = match self {
            FlipSurface::Plane(plane) => {
                let (x, entering) = shadow::crossing(plane, o, w)?;
                (x, if entering { 1 } else { -1 })
            }
            FlipSurface::Cap { p, light } => {
                // The front (the winding normal) faces the light: moving along the normal goes
                // from the shadowed back to the lit front, i.e. leaves shadow.
                let reference = light.point().unwrap_or(o);
                let (x, along_normal) = shadow::triangle_crossing(reference, *p, o, w)?;
                (x, if along_normal { -1 } else { 1 })
            }
        };
        (x > 0.0 && x.is_finite()).then_some((x, sign))
    }

    /// The surface prepared for rays from `o` ([`CameraFlip`]); a cap of a directional light
    /// takes its edge predicates relative to `o`.
    pub fn prepared(&self, o: DVec3) -> CameraFlip {
        match *self {
            FlipSurface::Plane(plane) => CameraFlip::from_plane(&plane, o),
            FlipSurface::Cap { p, light } => {
                CameraFlip::from_triangle(light.point().unwrap_or(o), p, o)
            }
        }
    }

    /// The surface as a convex homogeneous polygon, `corners` entries of `(xyz, w)`: w = 1 for
    /// points, w = 0 for directions (points at infinity). A point light's shadow plane is
    /// A, B, (B − S, 0), (A − S, 0); a directional light's is the triangle A, B, (t, 0); a
    /// cap is its three corners. Entries past `corners` repeat the last one.
    pub fn polygon(&self) -> ([(DVec3, f64); 4], usize) {
        match *self {
            FlipSurface::Plane(q) => {
                let (far_a, far_b) = (q.light.away(q.a), q.light.away(q.b));
                let corners = if q.light.is_directional() { 3 } else { 4 };
                (
                    [(q.a, 1.0), (q.b, 1.0), (far_b, 0.0), (far_a, 0.0)],
                    corners,
                )
            }
            FlipSurface::Cap { p, .. } => ([(p[0], 1.0), (p[1], 1.0), (p[2], 1.0), (p[2], 1.0)], 3),
        }
    }

    /// The surface's supporting plane as (unit normal toward the lit side, a point on it): a
    /// shadow plane's normal through S (through A for a directional light), a cap's winding
    /// normal through its first corner. `None` for a degenerate cap (zero or non-finite area).
    pub fn lit_side(&self) -> Option<(DVec3, DVec3)> {
        match *self {
            FlipSurface::Plane(q) => Some((q.normal, q.light.point().unwrap_or(q.a))),
            FlipSurface::Cap { p, .. } => {
                let n = (p[1] - p[0]).cross(p[2] - p[0]);
                let len = n.length();
                (len > 0.0 && len.is_finite()).then(|| (n / len, p[0]))
            }
        }
    }

    /// The paper's back-to-front order key for a camera at `camera` (§5.1.4,
    /// [`shadow::order_key`]): of a shadow plane's edge midpoint, of a cap's centroid. Draw in
    /// ascending order.
    pub fn order_key(&self, camera: DVec3) -> f64 {
        match *self {
            FlipSurface::Plane(q) => q.order_key(camera),
            FlipSurface::Cap { p, light } => {
                shadow::order_key(light, camera, (p[0] + p[1] + p[2]) / 3.0)
            }
        }
    }

    /// [`FlipSurface::order_key`]'s order without its square roots ([`OrderRank`], made for
    /// this surface's light and the camera): of a shadow plane's edge midpoint, of a cap's
    /// centroid. Draw in ascending order.
    #[inline]
    pub fn order_rank(&self, rank: &OrderRank) -> f64 {
        match self {
            FlipSurface::Plane(q) => q.order_rank(rank),
            FlipSurface::Cap { p, .. } => rank.of((p[0] + p[1] + p[2]) / 3.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives;
    use glam::Mat4;

    fn sphere_caster() -> Caster {
        let mesh = primitives::uv_sphere(1.0, 16, 8).unwrap();
        Caster::new(
            &mesh,
            Mat4::from_translation(glam::Vec3::new(0.0, 0.0, -4.0)),
        )
        .unwrap()
    }

    #[test]
    fn an_undrawn_caster_adds_its_light_facing_triangles_after_its_planes() {
        let caster = sphere_caster();
        let light = DVec3::new(0.3, 0.2, 2.0);
        let sil = caster.silhouette(light);
        let mut drawn = Vec::new();
        flip_surfaces(&caster, &sil, 5, true, &mut drawn);
        let mut undrawn = Vec::new();
        flip_surfaces(&caster, &sil, 5, false, &mut undrawn);
        let facing = sil.facing.iter().filter(|&&f| f).count();
        assert_eq!(drawn.len(), sil.edges.len());
        assert!(drawn.iter().all(FlipSurface::is_plane));
        assert_eq!(undrawn.len(), drawn.len() + facing);
        assert_eq!(&undrawn[..drawn.len()], &drawn[..]);
        assert!(undrawn[drawn.len()..].iter().all(|f| !f.is_plane()));
        // Every cap faces the light: its lit side is the light's side.
        for f in &undrawn[drawn.len()..] {
            let (n, p) = f.lit_side().unwrap();
            assert!(n.dot(light - p) > 0.0, "{f:?}");
        }
    }

    #[test]
    fn the_prepared_form_crosses_where_the_exact_predicate_does() {
        // Rays from a camera through the caster's shadow: both forms agree on every surface,
        // for a point light and for a directional one.
        let caster = sphere_caster();
        let o = DVec3::new(2.5, 0.4, 1.0);
        for light in [
            LightSource::Point(DVec3::new(0.3, 0.2, 2.0)),
            LightSource::Directional(DVec3::new(0.1, -0.2, -1.0).normalize()),
        ] {
            let sil = caster.silhouette(light);
            let mut flips = Vec::new();
            flip_surfaces(&caster, &sil, 0, false, &mut flips);
            let mut crossed = 0;
            for k in 0..400 {
                let a = k as f64 * 0.0157;
                let d = DVec3::new(-2.5 + 0.8 * a.cos(), -0.4 + 0.8 * (1.3 * a).sin(), -6.0)
                    .normalize();
                for f in &flips {
                    let exact = f.crossing(o, d);
                    let prepared = f.prepared(o).crossing(d);
                    assert_eq!(exact.map(|c| c.1), prepared.map(|c| c.1), "{f:?} {d}");
                    if let (Some(p), Some(q)) = (exact, prepared) {
                        // Two algebraically equal f64 forms: relative 1e-9 is far below any
                        // scale of the scene (units of 1).
                        assert!((p.0 - q.0).abs() <= 1e-9 * p.0.max(1.0));
                        crossed += 1;
                    }
                }
            }
            assert!(crossed > 100, "the rays miss the shadow ({crossed})");
        }
    }

    #[test]
    fn a_directional_plane_is_a_triangle_with_one_point_at_infinity() {
        let caster = sphere_caster();
        let t = DVec3::new(0.0, -1.0, -0.2).normalize();
        let sil = caster.silhouette(LightSource::Directional(t));
        let mut flips = Vec::new();
        flip_surfaces(&caster, &sil, 0, true, &mut flips);
        assert!(!flips.is_empty());
        for f in &flips {
            let (poly, n) = f.polygon();
            assert_eq!(n, 3);
            assert_eq!(poly[2], (t, 0.0));
            let (normal, on) = f.lit_side().unwrap();
            // The plane contains its edge and its direction to infinity.
            assert!(normal.dot(poly[0].0 - on).abs() < 1e-9);
            assert!(normal.dot(poly[1].0 - on).abs() < 1e-9);
            assert!(normal.dot(t).abs() < 1e-12);
        }
    }
}
