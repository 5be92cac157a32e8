//! Convex polyhedra from meshes: the face planes of a closed convex mesh, or a typed reason why
//! the mesh is not one. A bounded medium given as a mesh file is stored as these planes
//! (`scatter::ConvexShape::polyhedron`), so its ray intervals are exact.

use glam::DVec3;

use crate::mesh::{Mesh, MeshDataError};
use crate::topology::{NO_TWIN, Topology, TopologyError};

/// Why a mesh is not the boundary of a convex body ([`convex_planes`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConvexError {
    /// No triangles at all.
    #[error("the mesh has no triangles")]
    Empty,
    /// Every triangle has zero area.
    #[error("every triangle of the mesh is degenerate")]
    Degenerate,
    /// The mesh's data cannot be analysed (an index out of range, a non-finite position).
    #[error(transparent)]
    Data(#[from] MeshDataError),
    /// Not one closed, consistently oriented surface.
    #[error("a convex medium mesh must be one closed, consistently oriented surface: {0}")]
    NotClosed(TopologyError),
    /// The faces point inward (or enclose nothing).
    #[error(
        "its triangles enclose a volume of {volume:.3e}: a convex medium mesh must be closed with outward (counter-clockwise) faces"
    )]
    Inward {
        /// The signed volume the triangles enclose.
        volume: f64,
    },
    /// The vertices' centroid is outside a face plane.
    #[error(
        "it is not convex: the centroid of its vertices lies outside the plane of triangle {triangle}"
    )]
    CentroidOutside {
        /// The triangle whose plane the centroid is outside.
        triangle: usize,
    },
    /// The surface does not wind once around its centroid.
    #[error(
        "it is not convex: it winds {winding:.2} times around the centroid of its vertices (once for a convex surface)"
    )]
    Winding {
        /// Its winding number about the centroid.
        winding: f64,
    },
    /// A triangle's neighbour across an edge bends outward.
    #[error(
        "it is not convex: vertex {vertex} lies {outside:.3e} outside the plane of triangle {triangle}, its neighbour across the edge {}-{} (tolerance {tolerance:.1e})",
        edge[0], edge[1]
    )]
    ConcaveEdge {
        /// The neighbour's far vertex.
        vertex: u32,
        /// How far outside the plane it lies.
        outside: f64,
        /// The triangle whose plane it is outside.
        triangle: usize,
        /// The shared edge's vertices.
        edge: [u32; 2],
        /// The tolerance it exceeded (1e-5 of the mesh's size).
        tolerance: f64,
    },
    /// A vertex lies outside a (merged) face plane.
    #[error(
        "it is not convex: vertex {vertex} lies {outside:.3e} outside face plane {plane} (tolerance {tolerance:.1e})"
    )]
    VertexOutside {
        /// The vertex.
        vertex: usize,
        /// How far outside the plane it lies.
        outside: f64,
        /// The index of the plane among the merged ones.
        plane: usize,
        /// The tolerance it exceeded (1e-5 of the mesh's size).
        tolerance: f64,
    },
    /// More distinct face planes than the caller's budget.
    #[error("the mesh has {planes} distinct face planes, more than the {max} allowed")]
    TooManyPlanes {
        /// Distinct planes found.
        planes: u64,
        /// The budget.
        max: u64,
    },
}

/// The planes (outward normal n, offset d; inside where n·x ≤ d) of a closed convex mesh, or
/// why it is not one, in O(n log n) for n triangles (the old all-vertices-against-all-planes
/// test was quadratic: 2.9 s at 40k faces, past 120 s at 1M).
///
/// The mesh is welded (positions equal as numbers become one vertex, so files that split
/// vertices at seams pass) and must then be a closed, consistently oriented surface. It is the
/// boundary of a convex body if and only if (1) its triangles enclose a positive volume
/// (outward faces), (2) its vertex centroid c lies strictly inside every face plane, (3) it
/// winds exactly once around c (the solid angles of its triangles seen from c add up to 4π),
/// and (4) every edge is convex: the far corner of each triangle lies inside its neighbour's
/// plane. (2) and (3) make the central projection onto a sphere around c a bijection, so the
/// surface is a star-shaped radial graph; a radial graph that is convex across every edge is
/// convex. Edges and the centroid test carry a tolerance of 1e-5 of the mesh's size (f32
/// positions carry a relative rounding of 6e-8; meshes from files are rarely better than 1e-6
/// flat). Coplanar neighbours (normals within 1e-6, offsets within the tolerance) share one
/// plane; more distinct planes than `max_planes` (the `medium-faces` budget) is an error. Where
/// planes × vertices is at most 5e7, every plane is also tested against every vertex, so that
/// the per-edge tolerance cannot add up over a shallow, finely tessellated dent.
pub fn convex_planes(mesh: &Mesh, max_planes: u64) -> Result<Vec<(DVec3, f64)>, ConvexError> {
    if mesh.triangles.is_empty() {
        return Err(ConvexError::Empty);
    }
    let mesh = mesh.weld_exact().without_degenerate_triangles();
    if mesh.triangles.is_empty() {
        return Err(ConvexError::Degenerate);
    }
    let topology = Topology::new(&mesh)?;
    topology
        .validate(&mesh, true)
        .map_err(ConvexError::NotClosed)?;
    let p: Vec<DVec3> = mesh.positions.iter().map(|v| v.as_dvec3()).collect();
    // Vertices no triangle uses take no part (a stray one must not widen the tolerance).
    let mut used = vec![false; p.len()];
    for t in &mesh.triangles {
        for &i in t {
            used[i as usize] = true;
        }
    }
    let (lo, hi) = p.iter().zip(&used).filter(|(_, u)| **u).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), (v, _)| (lo.min(*v), hi.max(*v)),
    );
    let size = (hi - lo).length().max(f64::MIN_POSITIVE);
    let tol = 1e-5 * size;
    let corners = |t: &[u32; 3]| (p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]);

    // (1) Outward faces.
    let volume: f64 = mesh
        .triangles
        .iter()
        .map(|t| {
            let (a, b, c) = corners(t);
            a.dot(b.cross(c)) / 6.0
        })
        .sum();
    if volume <= 0.0 {
        return Err(ConvexError::Inward { volume });
    }
    // Each triangle's plane; None for slivers too thin to give one.
    let planes: Vec<Option<(DVec3, f64)>> = mesh
        .triangles
        .iter()
        .map(|t| {
            let (a, b, c) = corners(t);
            let n = (b - a).cross(c - a);
            let len = n.length();
            (len > 1e-12 * size * size).then(|| {
                let n = n / len;
                (n, n.dot(a))
            })
        })
        .collect();

    // (2) and (3): the centroid is inside every plane and the surface winds once around it.
    let (sum, count) = p
        .iter()
        .zip(&used)
        .filter(|(_, u)| **u)
        .fold((DVec3::ZERO, 0.0), |(s, n), (v, _)| (s + *v, n + 1.0));
    let centre = sum / count;
    for (k, plane) in planes.iter().enumerate() {
        if let Some((n, d)) = plane
            && n.dot(centre) - d >= 0.0
        {
            return Err(ConvexError::CentroidOutside { triangle: k });
        }
    }
    let winding = mesh.winding_number(centre);
    if (winding - 1.0).abs() > 0.25 {
        return Err(ConvexError::Winding { winding });
    }

    // (4) Every edge convex, and coplanar neighbours merged (union-find over edges).
    let mut parent: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
    fn root(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    }
    for (h, &twin) in topology.twin.iter().enumerate() {
        let h = h as u32;
        if twin == NO_TWIN || twin < h {
            continue;
        }
        let (t, u) = ((h / 3) as usize, (twin / 3) as usize);
        let edge = Topology::half_edge_vertices(&mesh, h);
        for (a, b) in [(t, u), (u, t)] {
            let Some((n, d)) = planes[a] else { continue };
            let far = mesh.triangles[b]
                .iter()
                .copied()
                .find(|v| !edge.contains(v))
                .unwrap_or(edge[0]);
            let out = n.dot(p[far as usize]) - d;
            if out > tol {
                return Err(ConvexError::ConcaveEdge {
                    vertex: far,
                    outside: out,
                    triangle: a,
                    edge,
                    tolerance: tol,
                });
            }
        }
        if let (Some((n, d)), Some((m, e))) = (planes[t], planes[u])
            && (m - n).length() < 1e-6
            && (e - d).abs() < tol
        {
            let (rt, ru) = (root(&mut parent, t as u32), root(&mut parent, u as u32));
            parent[rt.max(ru) as usize] = rt.min(ru);
        }
    }
    let mut out = Vec::new();
    let mut emitted = vec![false; mesh.triangles.len()];
    for (k, plane) in planes.iter().enumerate() {
        let Some(plane) = plane else { continue };
        let r = root(&mut parent, k as u32) as usize;
        if !emitted[r] {
            emitted[r] = true;
            out.push(*plane);
        }
    }
    // The edge test's tolerance can add up over a finely tessellated, shallow dent. Where it
    // is affordable (up to 5e7 plane-vertex tests, milliseconds), every merged plane is also
    // tested against every vertex, the old global test; beyond that the local tests stand.
    let used_count = used.iter().filter(|u| **u).count();
    if (out.len() as u64) * (used_count as u64) <= 50_000_000 {
        for (k, &(n, d)) in out.iter().enumerate() {
            for (i, v) in p.iter().enumerate().filter(|(i, _)| used[*i]) {
                let outside = n.dot(*v) - d;
                if outside > tol {
                    return Err(ConvexError::VertexOutside {
                        vertex: i,
                        outside,
                        plane: k,
                        tolerance: tol,
                    });
                }
            }
        }
    }
    if out.len() as u64 > max_planes {
        return Err(ConvexError::TooManyPlanes {
            planes: out.len() as u64,
            max: max_planes,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives;

    #[test]
    fn a_box_has_six_planes_that_hold_its_corners() {
        let mesh = primitives::cuboid(glam::Vec3::new(1.0, 2.0, 0.5)).unwrap();
        let planes = convex_planes(&mesh, 100).unwrap();
        // Two triangles per face share one plane.
        assert_eq!(planes.len(), 6);
        for v in &mesh.positions {
            let v = v.as_dvec3();
            // Every corner is on three planes and inside the other three (f32 corners: 1e-6).
            let on = planes
                .iter()
                .filter(|(n, d)| (n.dot(v) - d).abs() < 1e-6)
                .count();
            assert_eq!(on, 3);
            assert!(planes.iter().all(|(n, d)| n.dot(v) - d < 1e-6));
        }
        assert_eq!(
            convex_planes(&mesh, 5),
            Err(ConvexError::TooManyPlanes { planes: 6, max: 5 })
        );
    }

    #[test]
    fn inward_open_and_dented_meshes_say_why() {
        let cube = primitives::cuboid(glam::Vec3::ONE).unwrap();
        let mut inward = cube.clone();
        for t in &mut inward.triangles {
            t.swap(1, 2);
        }
        assert!(matches!(
            convex_planes(&inward, 100),
            Err(ConvexError::Inward { .. })
        ));
        let mut open = cube.clone();
        open.triangles.pop();
        assert!(matches!(
            convex_planes(&open, 100),
            Err(ConvexError::NotClosed(_))
        ));
        // A torus is closed and outward but not convex.
        let torus = primitives::torus(1.0, 0.3, 16, 8).unwrap();
        let e = convex_planes(&torus, 1000).unwrap_err();
        assert!(e.to_string().contains("not convex"), "{e}");
        assert_eq!(
            convex_planes(&Mesh::default(), 100),
            Err(ConvexError::Empty)
        );
    }
}
