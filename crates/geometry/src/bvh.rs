//! Ray queries against triangles through a bounding volume hierarchy.
//!
//! The hierarchy is `obvhs`'s compressed wide BVH (CWBVH, Ylitie et al. 2017), converted by
//! obvhs from a binary tree built here with binned SAH (Wald 2007: 16 bins per axis, a median
//! split where SAH finds none or the tree grows deeper than 2 log₂ n + 8), O(n log n) with a
//! bounded depth; why this library: docs/architecture.md §8. obvhs's own PLOC builder was
//! replaced for issue 12 (see [`TriangleBvh::new`]).
//!
//! Traversal runs in f32 (the library's node format), on a ray that starts a little behind the
//! query origin (see `TraversalRay`: obvhs 0.3 skips boxes within 1e−4 of the traversal origin);
//! every ray–triangle test is Möller–Trumbore (1997) in f64 on the mesh's f32 positions,
//! two-sided, with t in the closed range asked for. A ray grazing a node box within f32
//! rounding of its boundary can still be culled, but triangle boxes are padded by 1e−5 of the
//! scene diagonal so that this needs a ray some 40 scene diagonals long. A [`TriangleBvh`] is immutable after construction and `Sync`: share one `&TriangleBvh`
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

/// A triangle's padded bounding box, the primitive the hierarchy is built over.
struct PaddedBox(obvhs::aabb::Aabb);

impl obvhs::Boundable for PaddedBox {
    fn aabb(&self) -> obvhs::aabb::Aabb {
        self.0
    }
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

/// The f32 traversal ray for an f64 query, and the map from query t to traversal t.
///
/// `obvhs` 0.3's CWBVH node test clamps its entry distance to 1e−4 (in units of the ray
/// direction) and ignores the ray's own t_min, so a box the query ray leaves within that
/// distance of its origin — a flat box around a triangle just in front of the origin, say —
/// would be skipped. The traversal ray therefore starts `BACKOFF` (plus a margin for the f32
/// rounding of the origin) behind the query origin, along the unit direction; the exact range
/// is enforced by the f64 triangle test on the original ray. Negative-zero direction
/// components are made positive (see below).
struct TraversalRay {
    ray: Ray,
    /// |direction| of the query: traversal t = query t · scale + offset.
    scale: f64,
    offset: f64,
}

/// Unit-direction distance the traversal ray starts behind the query origin; > 1e−4.
const BACKOFF: f64 = 1e-3;

fn to_ray(origin: DVec3, direction: DVec3, t_min: f64, t_max: f64) -> Option<TraversalRay> {
    if !(origin.is_finite() && direction.is_finite()) || direction == DVec3::ZERO {
        return None;
    }
    if t_min.is_nan() || t_max.is_nan() || t_max < t_min {
        return None;
    }
    let scale = direction.length();
    let unit = direction / scale;
    // The f32 origin is within 2⁻²³·|origin| of the f64 one in each axis.
    // A negative t_min (a query behind the origin) moves the traversal origin back further.
    let offset = BACKOFF + 1e-6 * origin.abs().max_element() + (-t_min * scale).max(0.0);
    let lo = ((t_min * scale + offset) as f32).next_down();
    let hi = ((t_max * scale + offset) as f32).next_up();
    Some(TraversalRay {
        ray: Ray::new(
            Vec3A::from((origin - offset * unit).as_vec3()),
            // + 0.0 turns −0.0 into +0.0: obvhs 0.3 takes the slab order from `d < 0` but the
            // inverse's sign from signum(d), which disagree on −0.0 and miss every box.
            Vec3A::from(unit.as_vec3() + Vec3::ZERO),
            lo,
            hi,
        ),
        scale,
        offset,
    })
}

impl TriangleBvh {
    /// Builds the hierarchy over every triangle of `mesh` (after [`Mesh::check`]).
    pub fn new(mesh: &Mesh) -> Result<TriangleBvh, MeshDataError> {
        mesh.check()?;
        let corners: Vec<[Vec3; 3]> = (0..mesh.triangles.len()).map(|t| mesh.corners(t)).collect();
        // Every triangle's box is padded by a small fraction of the scene's size, so that a ray
        // through a vertex or along an edge lying on a node's boundary is not culled by the f32
        // slab test's rounding (about 2.4e−7 of the distance travelled; the pad covers rays up
        // to ~40 scene diagonals long).
        let bounds = mesh.bounds();
        let pad = 1e-5 * (bounds.max - bounds.min).length().max(f32::MIN_POSITIVE)
            + 1e-6 * bounds.min.abs().max(bounds.max.abs()).max_element();
        let boxes: Vec<PaddedBox> = corners
            .iter()
            .map(|&[a, b, c]| {
                PaddedBox(obvhs::aabb::Aabb {
                    min: (a.min(b).min(c) - Vec3::splat(pad)).into(),
                    max: (a.max(b).max(c) + Vec3::splat(pad)).into(),
                })
            })
            .collect();
        // The obvhs boundary. The binary tree is built here (binned SAH, O(n log n), depth
        // bounded); obvhs 0.3.3 compresses it into its wide BVH. Its own PLOC builder was
        // measured super-linear on long thin triangles (a UV sphere of 8192 segments, 246k
        // triangles: 1.4 s, against 0.37 s at half the count) and made trees deeper than its
        // fixed 32-entry traversal stack at 16384 segments: debug builds asserted
        // (cwbvh/mod.rs:791), release builds would have skipped nodes (faststack.rs clamps
        // the stack index) and missed hits. The conversion still runs behind catch_unwind and
        // the depth is checked: an error, never a panic or a wrong image.
        let bvh2 = build_bvh2(&boxes);
        let built = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh(&bvh2, 3, true, false)
        }));
        let bvh = built.map_err(|payload| MeshDataError::Bvh {
            problem: format!(
                "the obvhs BVH conversion failed ({})",
                payload
                    .downcast_ref::<String>()
                    .map(String::as_str)
                    .or_else(|| payload.downcast_ref::<&str>().copied())
                    .unwrap_or("a panic without a message")
            ),
        })?;
        let depth = cwbvh_depth(&bvh);
        if depth >= OBVHS_STACK_DEPTH {
            return Err(MeshDataError::Bvh {
                problem: format!(
                    "the BVH is {depth} levels deep for {} triangles; the obvhs traversal holds {OBVHS_STACK_DEPTH}",
                    corners.len()
                ),
            });
        }
        Ok(TriangleBvh { bvh, corners })
    }

    /// Depth of the tree (the root at 0), which obvhs's traversal needs below
    /// [`OBVHS_STACK_DEPTH`].
    pub fn depth(&self) -> u32 {
        cwbvh_depth(&self.bvh)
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
        let traversal = to_ray(origin, direction, t_min, t_max)?;
        let mut best: Option<(f64, u32, f64, f64)> = None;
        let mut hit = RayHit::none();
        self.bvh.ray_traverse(traversal.ray, &mut hit, |_, id| {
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
                    // Prune with a traversal distance no shorter than the exact one.
                    ((t * traversal.scale + traversal.offset) as f32).next_up()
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
        let Some(traversal) = to_ray(origin, direction, t_min, t_max) else {
            return false;
        };
        let miss = self.bvh.ray_traverse_miss(traversal.ray, |_, id| {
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
        let Some(traversal) = to_ray(origin, direction, t_min, t_max) else {
            return;
        };
        self.bvh.ray_traverse_anyhit(traversal.ray, |_, id| {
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

/// Bins per axis of the SAH split search.
const SAH_BINS: usize = 16;

/// A binary BVH over `boxes` by binned SAH (one primitive per leaf; obvhs's conversion groups
/// up to 3 per wide leaf by its cost model). Children of a node sit at `first_index` and
/// `first_index + 1`, the root at 0, as obvhs's `Bvh2` expects. Each level partitions in
/// place, so the build is O(n log n); past depth 2 log₂ n + 8 every split is at the median,
/// so the depth stays below 3 log₂ n + 9 for any input.
fn build_bvh2(boxes: &[PaddedBox]) -> obvhs::bvh2::Bvh2 {
    use obvhs::aabb::Aabb;
    use obvhs::bvh2::node::Bvh2Node;
    let n = boxes.len();
    let centre: Vec<Vec3A> = boxes.iter().map(|b| b.0.center()).collect();
    let mut index: Vec<u32> = (0..n as u32).collect();
    let mut nodes = vec![Bvh2Node::default(); (2 * n).saturating_sub(1).max(1)];
    let mut next = 1usize;
    let median_after = 2 * (usize::BITS - n.max(1).leading_zeros()) as usize + 8;
    let mut stack = vec![(0usize, 0usize, n, 0usize)];
    while let Some((node, start, end, depth)) = stack.pop() {
        let mut bounds = Aabb::empty();
        let mut centres = Aabb::empty();
        for &i in &index[start..end] {
            bounds = bounds.union(&boxes[i as usize].0);
            centres.extend(centre[i as usize]);
        }
        if end - start == 1 {
            nodes[node] = Bvh2Node::new(bounds, 1, start as u32);
            continue;
        }
        let extent = centres.max - centres.min;
        let bin_of = |c: Vec3A, axis: usize| {
            let f = (c[axis] - centres.min[axis]) / extent[axis] * SAH_BINS as f32;
            (f.max(0.0) as usize).min(SAH_BINS - 1)
        };
        // The SAH split: the axis and bin boundary of least cost, area × count each side.
        let mut best: Option<(f32, usize, usize)> = None;
        if depth < median_after {
            for axis in 0..3 {
                if extent[axis].is_nan() || extent[axis] <= 0.0 {
                    continue;
                }
                let mut count = [0u32; SAH_BINS];
                let mut bin_box = [Aabb::empty(); SAH_BINS];
                for &i in &index[start..end] {
                    let b = bin_of(centre[i as usize], axis);
                    count[b] += 1;
                    bin_box[b] = bin_box[b].union(&boxes[i as usize].0);
                }
                let mut right_area = [0f32; SAH_BINS];
                let (mut acc, mut acc_count) = (Aabb::empty(), 0u32);
                let mut right_count = [0u32; SAH_BINS];
                for b in (1..SAH_BINS).rev() {
                    acc = acc.union(&bin_box[b]);
                    acc_count += count[b];
                    right_area[b] = acc.half_area();
                    right_count[b] = acc_count;
                }
                let (mut left, mut left_count) = (Aabb::empty(), 0u32);
                for split in 1..SAH_BINS {
                    left = left.union(&bin_box[split - 1]);
                    left_count += count[split - 1];
                    if left_count == 0 || right_count[split] == 0 {
                        continue;
                    }
                    let cost = left.half_area() * left_count as f32
                        + right_area[split] * right_count[split] as f32;
                    if cost.is_finite() && best.is_none_or(|(c, _, _)| cost < c) {
                        best = Some((cost, axis, split));
                    }
                }
            }
        }
        let mid = match best {
            Some((_, axis, split)) => {
                // Partition in place: bins below `split` to the left.
                let (mut a, mut b) = (start, end);
                while a < b {
                    if bin_of(centre[index[a] as usize], axis) < split {
                        a += 1;
                    } else {
                        b -= 1;
                        index.swap(a, b);
                    }
                }
                a
            }
            None => {
                // No SAH split (every centre equal, or the depth bound): halve at the median
                // of the widest centre axis.
                let axis = if extent.x >= extent.y && extent.x >= extent.z {
                    0
                } else if extent.y >= extent.z {
                    1
                } else {
                    2
                };
                let mid = start + (end - start) / 2;
                index[start..end].select_nth_unstable_by(mid - start, |&p, &q| {
                    centre[p as usize][axis].total_cmp(&centre[q as usize][axis])
                });
                mid
            }
        };
        let left = next;
        next += 2;
        nodes[node] = Bvh2Node::new(bounds, 0, left as u32);
        stack.push((left, start, mid, depth + 1));
        stack.push((left + 1, mid, end, depth + 1));
    }
    nodes.truncate(next);
    obvhs::bvh2::Bvh2 {
        nodes,
        primitive_indices: index,
        ..Default::default()
    }
}

/// The fixed traversal stack of obvhs 0.3's CWBVH (`TRAVERSAL_STACK_SIZE`, cwbvh/mod.rs): a
/// tree must be less deep than this for its traversal to visit every node.
pub const OBVHS_STACK_DEPTH: u32 = 32;

/// The depth of a CWBVH (the root at 0), as obvhs's own validation counts it.
fn cwbvh_depth(bvh: &CwBvh) -> u32 {
    let mut deepest = 0;
    let mut stack = vec![(0usize, 0u32)];
    while let Some((index, depth)) = stack.pop() {
        let Some(node) = bvh.nodes.get(index) else {
            continue;
        };
        deepest = deepest.max(depth);
        for child in 0..8 {
            if !node.is_child_empty(child) && !node.is_leaf(child) {
                stack.push((node.child_node_index(child) as usize, depth + 1));
            }
        }
    }
    deepest
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn assert_sync<T: Sync + Send>() {}

    /// Issue 12: a UV sphere of 16384 segments (491 520 long thin triangles) made obvhs's
    /// PLOC builder produce a tree deeper than its 32-entry traversal stack (a panic in
    /// debug builds, missed hits in release) after super-linear build time. The binned-SAH
    /// tree stays shallow, and rays through it hit the sphere where they should.
    #[test]
    fn long_thin_triangles_give_a_shallow_tree_that_finds_every_hit() {
        let ordinary = crate::primitives::uv_sphere(1.0, 64, 32).unwrap();
        let depth = TriangleBvh::new(&ordinary).unwrap().depth();
        assert!((2..OBVHS_STACK_DEPTH / 2).contains(&depth), "{depth}");
        let slivers = crate::primitives::uv_sphere(1.0, 16384, 16).unwrap();
        let t0 = std::time::Instant::now();
        let bvh = TriangleBvh::new(&slivers).unwrap();
        println!(
            "{} triangles: built in {:.3} s, depth {}",
            slivers.triangles.len(),
            t0.elapsed().as_secs_f64(),
            bvh.depth()
        );
        assert!(bvh.depth() < OBVHS_STACK_DEPTH, "{}", bvh.depth());
        // Rays from 3 units out towards the centre, on a spiral of directions: the sphere is
        // hit at t = 3 − r, r within the tessellation's sagitta of 1 (16 rings: 1 − cos(π/32)
        // ≈ 4.8e-3 at worst, plus the padding's f32 rounding).
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        for _ in 0..2000 {
            let d = loop {
                let v = DVec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
                    break v.normalize();
                }
            };
            let hit = bvh
                .closest_hit(3.0 * d, -d, 0.0, f64::INFINITY)
                .unwrap_or_else(|| panic!("the ray along {d} misses the sphere"));
            assert!((hit.t - 2.0).abs() <= 5e-3, "t = {} along {d}", hit.t);
        }
    }

    #[test]
    fn closest_and_any_hit_agree_with_brute_force() {
        assert_sync::<TriangleBvh>();
        let mut mesh = crate::primitives::torus(1.0, 0.4, 48, 24).unwrap();
        mesh.append(
            &crate::primitives::cuboid(Vec3::new(0.3, 0.3, 2.0))
                .unwrap()
                .transformed(&glam::Mat4::from_translation(Vec3::new(2.0, 0.0, 0.0))),
        );
        let bvh = TriangleBvh::new(&mesh).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
        let mut hits = 0;
        for _ in 0..3000 {
            let o = DVec3::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            );
            // Directions of very different lengths: t is in units of the direction.
            // Half the rays aim at a vertex; lengths differ: t is in units of the direction.
            let target = if rng.random::<bool>() {
                mesh.positions[rng.random_range(0..mesh.positions.len())].as_dvec3()
            } else {
                o + DVec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
            };
            let d = (target - o) * 10f64.powi(rng.random_range(-3..3));
            let t_max = rng.random_range(0.0..4.0) / d.length();
            let brute = (0..mesh.triangles.len())
                .filter_map(|t| {
                    intersect(mesh.corners(t), o, d, 0.0, t_max).map(|(tt, _, _)| (tt, t as u32))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            let hit = bvh.closest_hit(o, d, 0.0, t_max);
            // Same distance; the triangle may differ only on a tie (a ray through a vertex).
            assert_eq!(hit.map(|h| h.t), brute.map(|b| b.0));
            assert_eq!(bvh.any_hit(o, d, 0.0, t_max), brute.is_some());
            if let Some(h) = hit {
                hits += 1;
                let [a, b, c] = mesh.corners(h.triangle as usize).map(|p| p.as_dvec3());
                let [u, v] = h.barycentrics;
                let p = (1.0 - u - v) * a + u * b + v * c;
                // Two f64 evaluations of the same point; |p| ≤ 4, so 1e−12 is far above
                // their rounding (≈ 1e−15) and far below any geometric error.
                assert!((p - (o + h.t * d)).length() < 1e-12);
                assert!((h.normal.length() - 1.0).abs() < 1e-12);
                assert!(h.normal.dot((b - a).cross(c - a)) > 0.0);
            }
        }
        assert!(hits > 500, "{hits} hits: the test must exercise hits");
    }

    #[test]
    fn hits_right_in_front_of_the_origin_are_found() {
        // A flat triangle 1e−6 in front of the origin: obvhs alone skips boxes this close.
        let mesh = Mesh {
            positions: vec![
                Vec3::new(-1.0, -1.0, 0.0),
                Vec3::new(1.0, -1.0, 0.0),
                Vec3::Y,
            ],
            triangles: vec![[0, 1, 2]],
        };
        let bvh = TriangleBvh::new(&mesh).unwrap();
        let o = DVec3::new(0.0, 0.0, 1e-6);
        let hit = bvh.closest_hit(o, -DVec3::Z, 0.0, 1.0).unwrap();
        // t = 1e−6 up to the f32 → f64 conversion of nothing (all exact here).
        assert_eq!(hit.t, 1e-6);
        assert!(bvh.any_hit(o, -DVec3::Z * 5.0, 0.0, 1.0));
        assert!(!bvh.any_hit(o, DVec3::Z, 0.0, 1.0));
        // A range behind the origin.
        assert!(bvh.any_hit(o, DVec3::Z, -1.0, 0.0));
        assert!(!bvh.any_hit(o, -DVec3::Z, 0.0, 0.5e-6));
        assert!(bvh.any_hit_filtered(o, -DVec3::Z, 0.0, 1.0, |t| t == 0));
        assert!(!bvh.any_hit_filtered(o, -DVec3::Z, 0.0, 1.0, |t| t != 0));
        assert!(bvh.closest_hit(o, DVec3::ZERO, 0.0, 1.0).is_none());
        assert!(bvh.closest_hit(DVec3::NAN, DVec3::Z, 0.0, 1.0).is_none());
    }
}
