//! Ray queries against triangles through a bounding volume hierarchy.
//!
//! The hierarchy is `obvhs`'s compressed wide BVH (CWBVH, Ylitie et al. 2017), built with its
//! PLOC builder (Meister & Bittner 2018). It was chosen over the `bvh` crate by a measurement
//! on this project's 2-core machine: 110k triangles (30 bunnies), 300k random rays, closest
//! hit — `obvhs` 1.1 µs per ray (build 100 ms), `bvh` 0.12 14.7 µs per ray (build 85 ms; its
//! iterator yields every box the ray enters, with no early exit on the closest hit).
//!
//! Traversal runs in f32 (the library's node format); every ray–triangle test is Möller–Trumbore
//! (1997) in f64 on the mesh's f32 positions, two-sided, with t in the closed range asked
//! for. A [`TriangleBvh`] is immutable after construction and `Sync`: share one `&TriangleBvh`
//! across rayon threads.

use glam::{DVec3, Vec3, Vec3A};
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};

use crate::mesh::{Mesh, MeshDataError};

/// The closest intersection of a ray with the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit point `origin + t·direction`, in units of `direction`.
    pub t: f64,
    /// Index of the triangle hit.
    pub triangle: u32,
    /// Barycentric weights (u, v) of the triangle's second and third corners: the hit point is
    /// (1 − u − v)·a + u·b + v·c.
    pub barycentrics: [f64; 2],
    /// Unit geometric normal of the front face, normalize((b − a) × (c − a)), whichever side
    /// the ray came from.
    pub normal: DVec3,
}

/// A BVH over a mesh's triangles (see the module doc).
pub struct TriangleBvh {
    bvh: CwBvh,
    corners: Vec<[Vec3; 3]>,
}

impl std::fmt::Debug for TriangleBvh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TriangleBvh")
            .field("triangles", &self.corners.len())
            .field("nodes", &self.bvh.nodes.len())
            .finish()
    }
}

/// Two-sided Möller–Trumbore in f64: (t, u, v) when the ray meets the triangle at
/// t in [t_min, t_max].
#[inline]
fn intersect(
    [a, b, c]: [Vec3; 3],
    o: DVec3,
    d: DVec3,
    t_min: f64,
    t_max: f64,
) -> Option<(f64, f64, f64)> {
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    let e1 = b - a;
    let e2 = c - a;
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t >= t_min && t <= t_max).then_some((t, u, v))
}

fn to_ray(origin: DVec3, direction: DVec3, t_min: f64, t_max: f64) -> Option<Ray> {
    if !(origin.is_finite() && direction.is_finite()) || direction == DVec3::ZERO {
        return None;
    }
    if t_min.is_nan() || t_max.is_nan() || t_max < t_min {
        return None;
    }
    // Widen the f32 traversal range by a little so that f32 rounding never culls a hit the f64
    // test accepts; the exact range is enforced by the f64 triangle test.
    let lo = (t_min as f32).next_down();
    let hi = (t_max as f32).next_up();
    Some(Ray::new(
        Vec3A::from(origin.as_vec3()),
        Vec3A::from(direction.as_vec3()),
        lo,
        hi,
    ))
}

impl TriangleBvh {
    /// Builds the hierarchy over every triangle of `mesh` (after [`Mesh::check`]).
    pub fn new(mesh: &Mesh) -> Result<TriangleBvh, MeshDataError> {
        mesh.check()?;
        let corners: Vec<[Vec3; 3]> = (0..mesh.triangles.len()).map(|t| mesh.corners(t)).collect();
        let tris: Vec<obvhs::triangle::Triangle> = corners
            .iter()
            .map(|&[a, b, c]| obvhs::triangle::Triangle {
                v0: a.into(),
                v1: b.into(),
                v2: c.into(),
            })
            .collect();
        let mut build_time = std::time::Duration::ZERO;
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
            &tris,
            obvhs::BvhBuildParams::medium_build(),
            &mut build_time,
        );
        Ok(TriangleBvh { bvh, corners })
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.corners.len()
    }

    /// The closest hit with `t_min ≤ t ≤ t_max`, or `None` (also for a zero or non-finite
    /// direction or origin).
    pub fn closest_hit(
        &self,
        origin: DVec3,
        direction: DVec3,
        t_min: f64,
        t_max: f64,
    ) -> Option<Hit> {
        let ray = to_ray(origin, direction, t_min, t_max)?;
        let mut best: Option<(f64, u32, f64, f64)> = None;
        let mut hit = RayHit::none();
        self.bvh.ray_traverse(ray, &mut hit, |_, id| {
            let triangle = self.bvh.primitive_indices[id];
            let limit = best.map_or(t_max, |b| b.0);
            match intersect(
                self.corners[triangle as usize],
                origin,
                direction,
                t_min,
                limit,
            ) {
                Some((t, u, v)) => {
                    if best.is_none_or(|b| t < b.0) {
                        best = Some((t, triangle, u, v));
                    }
                    (t as f32).next_up()
                }
                None => f32::INFINITY,
            }
        });
        best.map(|(t, triangle, u, v)| {
            let [a, b, c] = self.corners[triangle as usize].map(|p| p.as_dvec3());
            Hit {
                t,
                triangle,
                barycentrics: [u, v],
                normal: (b - a).cross(c - a).normalize_or_zero(),
            }
        })
    }

    /// True when the ray meets any triangle with `t_min ≤ t ≤ t_max` (a shadow ray).
    pub fn any_hit(&self, origin: DVec3, direction: DVec3, t_min: f64, t_max: f64) -> bool {
        self.any_hit_filtered(origin, direction, t_min, t_max, |_| true)
    }

    /// Like [`TriangleBvh::any_hit`], counting only triangles that `accept` (given the
    /// triangle index) returns true for, e.g. to ignore a surface's own triangle.
    pub fn any_hit_filtered(
        &self,
        origin: DVec3,
        direction: DVec3,
        t_min: f64,
        t_max: f64,
        mut accept: impl FnMut(u32) -> bool,
    ) -> bool {
        let Some(ray) = to_ray(origin, direction, t_min, t_max) else {
            return false;
        };
        let miss = self.bvh.ray_traverse_miss(ray, |_, id| {
            let triangle = self.bvh.primitive_indices[id];
            match intersect(
                self.corners[triangle as usize],
                origin,
                direction,
                t_min,
                t_max,
            ) {
                // Any value below the ray's t_max tells the traversal to stop.
                Some(_) if accept(triangle) => f32::NEG_INFINITY,
                _ => f32::INFINITY,
            }
        });
        !miss
    }

    /// Calls `visit(triangle, t)` for every hit with `t_min ≤ t ≤ t_max`, in no particular order.
    pub fn all_hits(
        &self,
        origin: DVec3,
        direction: DVec3,
        t_min: f64,
        t_max: f64,
        mut visit: impl FnMut(u32, f64),
    ) {
        let Some(ray) = to_ray(origin, direction, t_min, t_max) else {
            return;
        };
        self.bvh.ray_traverse_anyhit(ray, |_, id| {
            let triangle = self.bvh.primitive_indices[id];
            if let Some((t, _, _)) = intersect(
                self.corners[triangle as usize],
                origin,
                direction,
                t_min,
                t_max,
            ) {
                visit(triangle, t);
            }
        });
    }
}
