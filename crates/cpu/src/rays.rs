//! Ray queries against the triangles of several meshes: closest hit, any hit, and the count of
//! light-facing triangles crossed (the shadow count of [`crate::analytic`]).
//!
//! A thin layer over `geometry::TriangleBvh` (an `obvhs` CWBVH with f64 triangle tests): the
//! meshes are merged into one, and each triangle remembers which mesh (owner) it came from.

use std::sync::Arc;

use geometry::{Mesh, TriangleBvh};
use glam::DVec3;

/// Triangles of several meshes in one BVH; [`Triangles::owner`] says which mesh a triangle
/// came from.
#[derive(Debug)]
pub struct Triangles {
    bvh: TriangleBvh,
    mesh: Mesh,
    /// First triangle index of each owner's block, and the owner tag.
    blocks: Vec<(u32, u32)>,
}

impl Triangles {
    /// A BVH over every triangle of the meshes, each tagged with its owner. `Ok(None)` when
    /// there are no triangles; an error when the hierarchy cannot be built (a malformed mesh,
    /// which the scene loader refuses, or a tree obvhs cannot traverse).
    pub fn new(meshes: &[(Arc<Mesh>, u32)]) -> Result<Option<Triangles>, geometry::MeshDataError> {
        let mut mesh = Mesh::default();
        let mut blocks = Vec::new();
        for (m, owner) in meshes {
            if m.triangles.is_empty() {
                continue;
            }
            blocks.push((mesh.triangles.len() as u32, *owner));
            mesh.append(m);
        }
        if mesh.triangles.is_empty() {
            return Ok(None);
        }
        let bvh = TriangleBvh::new(&mesh)?;
        Ok(Some(Triangles { bvh, mesh, blocks }))
    }

    /// The closest hit (t, triangle) with tmin ≤ t ≤ tmax of the ray `o + t·d`.
    pub fn closest(&self, o: DVec3, d: DVec3, tmin: f64, tmax: f64) -> Option<(f64, u32)> {
        let tmin = if tmin > 0.0 { tmin } else { 1e-12 };
        self.bvh
            .closest_hit(o, d, tmin, tmax)
            .map(|h| (h.t, h.triangle))
    }

    /// Whether any triangle is hit with tmin ≤ t ≤ tmax.
    pub fn occluded(&self, o: DVec3, d: DVec3, tmin: f64, tmax: f64) -> bool {
        self.bvh.any_hit(o, d, tmin, tmax)
    }

    /// The number of triangles that the ray `o + t·d` crosses with 0 < t < tmax (tmax may be
    /// ∞) and for which `counts(owner, facing)` holds, `facing` telling whether `light` (a point
    /// light or the direction toward a light at infinity) lies on the triangle's front side.
    pub fn count_where(
        &self,
        o: DVec3,
        d: DVec3,
        tmax: f64,
        light: impl Into<geometry::LightSource>,
        counts: impl Fn(u32, bool) -> bool,
    ) -> u32 {
        let light = light.into();
        let mut count = 0;
        self.bvh.all_hits(o, d, 0.0, tmax, |tri, t| {
            if t > 0.0 && t < tmax {
                let [a, b, c] = self.mesh.corners(tri as usize).map(|p| p.as_dvec3());
                let facing = (b - a).cross(c - a).dot(light.toward(a)) > 0.0;
                if counts(self.owner(tri), facing) {
                    count += 1;
                }
            }
        });
        count
    }

    /// Unit geometric normal (counter-clockwise front) of triangle `t`.
    pub fn normal(&self, t: u32) -> DVec3 {
        self.mesh
            .triangle_normal_f64(t as usize)
            .normalize_or_zero()
    }

    /// The owner tag of triangle `t`.
    pub fn owner(&self, t: u32) -> u32 {
        let i = self.blocks.partition_point(|&(first, _)| first <= t);
        self.blocks[i - 1].1
    }
}
