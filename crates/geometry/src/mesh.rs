//! Indexed triangle meshes and axis-aligned boxes.
//!
//! A [`Mesh`] is a list of positions (f32, world or object units) and a list of triangles, each
//! three indices into the positions. A triangle's front face is the one from which its corners
//! appear counter-clockwise (right-hand rule: the geometric normal `(b − a) × (c − a)` points
//! out of the front face); for a closed shadow caster the front faces point outward.
//!
//! Repairs are explicit: [`Mesh::weld_exact`] merges positions that are equal as numbers,
//! [`Mesh::without_degenerate_triangles`] drops triangles with a repeated index. Nothing here
//! welds or drops anything silently.

use std::collections::HashMap;

use glam::{DVec3, Mat4, Vec3};

/// The scene-scale range: every world coordinate the renderers see lies within
/// ±`MAX_COORDINATE` scene units, and every length (a size, a radius, a scale factor's
/// effect) within [[`MIN_LENGTH`], 2·`MAX_COORDINATE`].
///
/// Why these bounds: positions are f32 from here on (meshes, the BVH, the GPU). At 10⁶ an f32
/// coordinate has a spacing of 1/16 unit, so a scene further out has lost its shape already;
/// and the BVH builder (`obvhs`) computes surface areas in f32, which overflow to infinity for
/// extents above ~1.8·10¹⁹ and then index out of bounds inside the dependency (issue 12's P1
/// and P2). The scene loader refuses values outside the range with their location, before
/// anything reaches f32.
pub const MAX_COORDINATE: f64 = 1.0e6;

/// The bound on placed (world) coordinates: an input coordinate of up to [`MAX_COORDINATE`]
/// plus a mesh's reach of up to 2·[`MAX_COORDINATE`] (a scaled mesh, a spot's cone), with
/// room to spare. [`Mesh::check`] holds every mesh to it.
pub const MAX_WORLD_COORDINATE: f64 = 4.0e6;

/// The smallest size, radius or scale the scene loader accepts (see [`MAX_COORDINATE`]): f32
/// surface areas of smaller triangles underflow towards the subnormals.
pub const MIN_LENGTH: f64 = 1.0e-6;

/// An indexed triangle mesh. Front faces are counter-clockwise (see the module doc).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions, in the mesh's own units (world units once transformed). No default.
    pub positions: Vec<Vec3>,
    /// Triangles as indices into `positions`, counter-clockwise seen from the front (outward)
    /// side. No default.
    pub triangles: Vec<[u32; 3]>,
}

/// A problem with the numbers or indices of a mesh (see [`Mesh::check`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshDataError {
    /// A triangle refers to a vertex that does not exist.
    #[error(
        "triangle {triangle} refers to vertex {index}, but there are only {vertex_count} vertices"
    )]
    IndexOutOfRange {
        /// Index of the offending triangle.
        triangle: u32,
        /// The out-of-range vertex index it holds.
        index: u32,
        /// Number of vertices in the mesh.
        vertex_count: u32,
    },
    /// A vertex position has a NaN or infinite coordinate.
    #[error("vertex {vertex} has a non-finite position ({x}, {y}, {z})")]
    NonFinitePosition {
        /// Index of the offending vertex.
        vertex: u32,
        /// Its x coordinate.
        x: f32,
        /// Its y coordinate.
        y: f32,
        /// Its z coordinate.
        z: f32,
    },
    /// A vertex lies outside the scene-scale range (±[`MAX_COORDINATE`] for a mesh from a
    /// file, ±[`MAX_WORLD_COORDINATE`] for a placed one).
    #[error(
        "vertex {vertex} at ({x}, {y}, {z}) lies outside the scene-scale range: every coordinate must be within ±{limit:e} (rescale the mesh)"
    )]
    OutOfRange {
        /// The bound that was exceeded.
        limit: f64,
        /// Index of the offending vertex.
        vertex: u32,
        /// Its x coordinate.
        x: f32,
        /// Its y coordinate.
        y: f32,
        /// Its z coordinate.
        z: f32,
    },
    /// The mesh has no triangles.
    #[error("the mesh has no triangles")]
    Empty,
    /// The ray-query hierarchy ([`crate::TriangleBvh`]) cannot be built for this mesh.
    #[error("no ray-query hierarchy for this mesh: {problem}")]
    Bvh {
        /// What went wrong.
        problem: String,
    },
    /// More vertices or triangles than u32 indices can address.
    #[error("the mesh has {count} {what}, more than u32 indices can address")]
    TooLarge {
        /// "vertices" or "triangles".
        what: &'static str,
        /// How many there are.
        count: usize,
    },
}

impl Mesh {
    /// A mesh from positions and triangles, checked with [`Mesh::check`].
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Mesh, MeshDataError> {
        let mesh = Mesh {
            positions,
            triangles,
        };
        mesh.check()?;
        Ok(mesh)
    }

    /// Checks that the mesh has at least one triangle, that every index is in range and that
    /// every position is finite and within the world's bound ±[`MAX_WORLD_COORDINATE`] (the
    /// loaders hold meshes from files to ±[`MAX_COORDINATE`] with [`Mesh::check_within`]). Returns the first problem found.
    pub fn check(&self) -> Result<(), MeshDataError> {
        if self.positions.len() >= u32::MAX as usize {
            return Err(MeshDataError::TooLarge {
                what: "vertices",
                count: self.positions.len(),
            });
        }
        if self.triangles.len() >= (u32::MAX / 3) as usize {
            return Err(MeshDataError::TooLarge {
                what: "triangles",
                count: self.triangles.len(),
            });
        }
        if self.triangles.is_empty() {
            return Err(MeshDataError::Empty);
        }
        for (vertex, p) in self.positions.iter().enumerate() {
            if !p.is_finite() {
                return Err(MeshDataError::NonFinitePosition {
                    vertex: vertex as u32,
                    x: p.x,
                    y: p.y,
                    z: p.z,
                });
            }
            if p.abs().max_element() > MAX_WORLD_COORDINATE as f32 {
                return Err(MeshDataError::OutOfRange {
                    limit: MAX_WORLD_COORDINATE,
                    vertex: vertex as u32,
                    x: p.x,
                    y: p.y,
                    z: p.z,
                });
            }
        }
        let vertex_count = self.positions.len() as u32;
        for (triangle, tri) in self.triangles.iter().enumerate() {
            if let Some(&index) = tri.iter().find(|&&i| i >= vertex_count) {
                return Err(MeshDataError::IndexOutOfRange {
                    triangle: triangle as u32,
                    index,
                    vertex_count,
                });
            }
        }
        Ok(())
    }

    /// The generalised winding number of the surface around `p`: the solid angles of its
    /// triangles seen from `p`, summed and divided by 4π (Van Oosterom & Strackee 1983:
    /// tan(Ω/2) = a·(b×c) / (|a||b||c| + (a·b)|c| + (a·c)|b| + (b·c)|a|), a, b, c the corners
    /// relative to `p`). 1 inside and 0 outside a closed outward mesh, between them for an
    /// open one. In f64 on the f32 positions; O(triangles).
    pub fn winding_number(&self, p: DVec3) -> f64 {
        let mut sum = 0.0;
        for t in 0..self.triangles.len() {
            let [a, b, c] = self.corners(t).map(|v| v.as_dvec3() - p);
            let (la, lb, lc) = (a.length(), b.length(), c.length());
            let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
            sum += 2.0 * a.dot(b.cross(c)).atan2(den);
        }
        sum / (4.0 * std::f64::consts::PI)
    }

    /// Checks that every position lies within ±`limit` (after [`Mesh::check`]).
    pub fn check_within(&self, limit: f64) -> Result<(), MeshDataError> {
        for (vertex, p) in self.positions.iter().enumerate() {
            if p.is_nan() || f64::from(p.abs().max_element()) > limit {
                return Err(MeshDataError::OutOfRange {
                    limit,
                    vertex: vertex as u32,
                    x: p.x,
                    y: p.y,
                    z: p.z,
                });
            }
        }
        Ok(())
    }

    /// The three corner positions of triangle `t`. Panics if `t` or its indices are out of
    /// range (use [`Mesh::check`] first on untrusted meshes).
    #[inline]
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// The mesh with every position mapped by the affine matrix `m` (`world_from_object`).
    ///
    /// When `m` mirrors space (negative determinant) the winding of every triangle is reversed
    /// so that front faces stay outward (the glTF 2.0 rule for mirrored nodes).
    pub fn transformed(&self, m: &Mat4) -> Mesh {
        let positions = self
            .positions
            .iter()
            .map(|&p| m.transform_point3(p))
            .collect();
        let triangles = if m.determinant() < 0.0 {
            self.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect()
        } else {
            self.triangles.clone()
        };
        Mesh {
            positions,
            triangles,
        }
    }

    /// The mesh with positions that are equal as numbers merged into one vertex (an explicit
    /// repair for files that duplicate vertices at seams). `-0.0` and `0.0` count as equal.
    ///
    /// The first occurrence of each position keeps its place; later duplicates are removed and
    /// their triangles re-indexed. Triangles are kept as they are, even those that become
    /// degenerate (two corners on one vertex): drop them with
    /// [`Mesh::without_degenerate_triangles`] if wanted.
    pub fn weld_exact(&self) -> Mesh {
        let key = |p: Vec3| {
            // Adding 0.0 maps -0.0 to +0.0 and leaves every other value unchanged.
            let q = p + Vec3::ZERO;
            [q.x.to_bits(), q.y.to_bits(), q.z.to_bits()]
        };
        let mut first: HashMap<[u32; 3], u32> = HashMap::with_capacity(self.positions.len());
        let mut remap = Vec::with_capacity(self.positions.len());
        let mut positions = Vec::with_capacity(self.positions.len());
        for &p in &self.positions {
            let next = positions.len() as u32;
            let index = *first.entry(key(p)).or_insert(next);
            if index == next {
                positions.push(p);
            }
            remap.push(index);
        }
        let triangles = self
            .triangles
            .iter()
            .map(|t| t.map(|i| remap.get(i as usize).copied().unwrap_or(i)))
            .collect();
        Mesh {
            positions,
            triangles,
        }
    }

    /// The mesh without triangles that repeat a vertex index (an explicit repair).
    pub fn without_degenerate_triangles(&self) -> Mesh {
        Mesh {
            positions: self.positions.clone(),
            triangles: self
                .triangles
                .iter()
                .copied()
                .filter(|&[a, b, c]| a != b && b != c && c != a)
                .collect(),
        }
    }

    /// The smallest axis-aligned box holding every position ([`Aabb::EMPTY`] for no positions).
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.positions.iter().copied())
    }

    /// Appends `other`'s vertices and triangles (re-indexed) to this mesh.
    pub fn append(&mut self, other: &Mesh) {
        let offset = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.triangles
            .extend(other.triangles.iter().map(|t| t.map(|i| i + offset)));
    }

    /// Geometric normal of triangle `t`, `(b − a) × (c − a)`, unnormalised (its length is twice
    /// the area), computed in f64.
    pub fn triangle_normal_f64(&self, t: usize) -> DVec3 {
        let [a, b, c] = self.corners(t).map(|p| p.as_dvec3());
        (b - a).cross(c - a)
    }
}

/// An axis-aligned box, `min ≤ max` component-wise unless empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lowest corner, world units. Default: +∞ (empty box).
    pub min: Vec3,
    /// Highest corner, world units. Default: −∞ (empty box).
    pub max: Vec3,
}

impl Default for Aabb {
    fn default() -> Self {
        Aabb::EMPTY
    }
}

impl Aabb {
    /// The empty box: `min = +∞`, `max = −∞`; the identity of [`Aabb::union`].
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::INFINITY,
        max: Vec3::NEG_INFINITY,
    };

    /// The box with corners `min` and `max`.
    pub fn new(min: Vec3, max: Vec3) -> Aabb {
        Aabb { min, max }
    }

    /// The smallest box holding the points.
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Aabb {
        points.into_iter().fold(Aabb::EMPTY, |b, p| b.grown(p))
    }

    /// True when the box holds no point.
    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    /// The box grown to hold `p`.
    pub fn grown(&self, p: Vec3) -> Aabb {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// The smallest box holding both boxes.
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The box's centre.
    pub fn center(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// Half the box's size along each axis.
    pub fn half_extents(&self) -> Vec3 {
        0.5 * (self.max - self.min)
    }

    /// True when `p` lies in the closed box.
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// The eight corners, bit `i` of the index choosing `max` on axis `i`.
    pub fn corners(&self) -> [Vec3; 8] {
        std::array::from_fn(|i| {
            Vec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
    }
}

/// Distance from `p` to the triangle `t` (closest-point by Voronoi regions of the triangle,
/// Ericson, *Real-Time Collision Detection*, §5.1.5).
pub fn triangle_point_distance(t: [DVec3; 3], p: DVec3) -> f64 {
    let [a, b, c] = t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (p - (a + v * ab)).length();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (p - (a + w * ac)).length();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + w * (c - b))).length();
    }
    let den = va + vb + vc;
    if den == 0.0 || den.is_nan() {
        // Degenerate (collinear) triangle: nearest of its three edges.
        let seg = |u: DVec3, v: DVec3| {
            let d = v - u;
            let t = if d.length_squared() > 0.0 {
                ((p - u).dot(d) / d.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (u + t * d)).length()
        };
        return seg(a, b).min(seg(b, c)).min(seg(a, c));
    }
    let (v, w) = (vb / den, vc / den);
    (p - (a + v * ab + w * ac)).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_distance_is_right_in_every_voronoi_region() {
        let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let cases = [
            // Above the face: the height.
            (DVec3::new(0.25, 0.25, 2.0), 2.0),
            // Beyond each corner.
            (DVec3::new(-1.0, -1.0, 0.0), 2f64.sqrt()),
            (DVec3::new(2.0, 0.0, 0.0), 1.0),
            (DVec3::new(0.0, 3.0, 0.0), 2.0),
            // Beyond each edge: the distance to the edge's line.
            (DVec3::new(0.5, -1.0, 0.0), 1.0),
            (DVec3::new(-2.0, 0.5, 0.0), 2.0),
            (DVec3::new(1.0, 1.0, 0.0), 0.5f64.sqrt()),
            // In the triangle.
            (DVec3::new(0.2, 0.2, 0.0), 0.0),
        ];
        for (p, want) in cases {
            let got = triangle_point_distance(t, p);
            assert!((got - want).abs() < 1e-12, "{p}: {got} against {want}");
        }
        // A degenerate triangle (collinear corners) is its longest segment.
        let flat = [DVec3::ZERO, DVec3::X, 2.0 * DVec3::X];
        let got = triangle_point_distance(flat, DVec3::new(1.5, 1.0, 0.0));
        assert!((got - 1.0).abs() < 1e-12, "{got}");
    }

    #[test]
    fn weld_merges_equal_positions_and_keeps_first_order() {
        // Two triangles sharing the edge 0–2, stored with its corners duplicated
        // (3 repeats 0 with -0.0, 4 repeats 2 with -0.0):
        //
        //   0,3 ---- 1         y
        //    | \      (t0: 0 2 1)  ^
        //    |  \               |
        //   2,4 ---- 5         +--> x
        //        (t1: 3 4 5)
        let mesh = Mesh {
            positions: vec![
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(-0.0, 1.0, 0.0),
                Vec3::new(0.0, 0.0, -0.0),
                Vec3::new(1.0, 0.0, 0.0),
            ],
            triangles: vec![[0, 2, 1], [3, 4, 5]],
        };
        let welded = mesh.weld_exact();
        assert_eq!(welded.positions.len(), 4);
        assert_eq!(welded.triangles, vec![[0, 2, 1], [0, 2, 3]]);
        assert_eq!(welded.positions[3], Vec3::new(1.0, 0.0, 0.0));
    }

    #[test]
    fn mirrored_transform_keeps_winding_outward() {
        let mesh = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            triangles: vec![[0, 1, 2]],
        };
        let n0 = mesh.triangle_normal_f64(0);
        let mirrored = mesh.transformed(&Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0)));
        let n1 = mirrored.triangle_normal_f64(0);
        // The mirror maps the normal (0,0,1) to (0,0,1) as a pseudo-vector; the winding flip
        // must keep it so (a plain position map would give (0,0,-1)).
        assert_eq!(n0, DVec3::Z);
        assert_eq!(n1, DVec3::Z);
    }

    #[test]
    fn check_names_offending_index_and_vertex() {
        let mut mesh = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            triangles: vec![[0, 1, 2], [0, 1, 7]],
        };
        assert_eq!(
            mesh.check(),
            Err(MeshDataError::IndexOutOfRange {
                triangle: 1,
                index: 7,
                vertex_count: 3
            })
        );
        mesh.triangles.pop();
        mesh.positions[1].y = f32::NAN;
        assert!(matches!(
            mesh.check(),
            Err(MeshDataError::NonFinitePosition { vertex: 1, .. })
        ));
        mesh.triangles.clear();
        mesh.positions[1].y = 0.0;
        assert_eq!(mesh.check(), Err(MeshDataError::Empty));
    }

    #[test]
    fn append_reindexes_and_bounds_cover_both() {
        let mut a = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            triangles: vec![[0, 1, 2]],
        };
        let b = a.transformed(&Mat4::from_translation(Vec3::new(0.0, 0.0, 5.0)));
        a.append(&b);
        assert_eq!(a.triangles[1], [3, 4, 5]);
        let bounds = a.bounds();
        assert_eq!(bounds.min, Vec3::ZERO);
        assert_eq!(bounds.max, Vec3::new(1.0, 1.0, 5.0));
        assert!(Aabb::EMPTY.is_empty());
        assert!(!bounds.is_empty());
    }
}
