//! Shadow casters and their silhouettes as seen from a point light or a directional one.
//!
//! A [`Caster`] is a validated mesh (edge-manifold, consistently oriented, no degenerate
//! triangle; closed or open) placed in the world by a `world_from_object` matrix, with what
//! the per-light work needs precomputed: each triangle's plane (f64) and the edge table (the
//! two triangles of every edge, or one for a boundary edge). Moving a caster
//! ([`Caster::set_world_from_object`]) only re-transforms positions and planes.
//!
//! **Silhouette** ([`Caster::silhouette`]) for a point light S (Biri et al. 2006, §5.1.1):
//! a triangle faces the light when S lies strictly on the front side of its plane (f64 test
//! `n·S > n·a`, n = (b − a) × (c − a)). A silhouette edge is
//! * an edge between a light-facing and a non-light-facing triangle, or
//! * a boundary edge (open meshes) whose one triangle faces the light.
//!
//! For a directional light (the sun, [`LightSource::Directional`], light travelling along t) a
//! triangle faces the light when −t points to its front side, n·(−t) > 0: the homogeneous form
//! n·ℓ > d·w of both tests ([`LightSource::above`]). Everything below holds for both kinds.
//!
//! Each edge is oriented a → b as its light-facing triangle runs it (counter-clockwise seen
//! from S). Then the shadow plane through S, a and b has normal (a − S) × (b − S), which
//! points away from that triangle, toward the unshadowed side. The edges are the boundary of
//! the set F of light-facing triangles, so with this orientation every vertex has as many
//! silhouette edges leaving as arriving, and the edges link head to tail into closed loops;
//! a chain that cannot close is reported with `closed: false` (it cannot happen on a valid
//! caster, closed or open, but the walk does not assume it).
//!
//! **Open meshes.** With the boundary rule above, the shadow volume of a caster is exactly the
//! union of the shadow frusta of its light-facing triangles: a point is in shadow when the
//! segment from it to the light crosses a light-facing triangle. For a closed mesh (light
//! outside it) this is exact, since any segment that crosses the surface crosses a light-facing
//! triangle. For an open mesh it is exact where the light sees the front side of the surface;
//! where the light sees only the back side of an open surface (looking into a teapot through
//! its opening, or at the inside of a one-sided sheet), that volume misses the shadow, which
//! the volume of the back faces holds (next paragraph).
//!
//! **Both sides** ([`ShadowSides`], [`Caster::shadow_sides`]). The shadow volume of the back
//! faces is the front-face volume of the [`Caster::reversed`] caster. An open caster casts both
//! volumes, their counts summed, which is exact for any light. A closed caster around the light
//! (a convex one has no light-facing triangle, so no silhouette) shadows everything outside it:
//! that is the back faces' volume alone, whose count is 1 at infinity. The renderers use the reversed
//! caster in place of the caster, or beside it.
//!
//! **Cache.** [`SilhouetteCache`] keeps one silhouette per key (a caster seen from a light, as
//! the caller names it) and recomputes it only when
//! the caster's [`Caster::version`] changed (it moved or was rebuilt) or the light moved (any
//! change of its position's bits), as in the paper's §5.1 step 1.
//!
//! **Clusters.** A caster of at least [`CLUSTER_MIN_TRIANGLES`] triangles is cut, once, into
//! clusters of edge-connected triangles whose normals lie within 14° of the first one's (at
//! most [`CLUSTER_MAX_TRIANGLES`] each). Per cluster it keeps, in world space, a centre c, the
//! mean unit normal a, the spread Δ = max |n̂ − a| and the range [g₋, g₊] of n̂·c − d̂ over its
//! triangles (n̂·X = d̂ their unit planes). For every triangle of the cluster the signed distance
//! of S from its plane is n̂·S − d̂ = a·(S − c) + (n̂ − a)·(S − c) + (n̂·c − d̂), so it lies in
//! [a·(S − c) − Δ|S − c| + g₋, a·(S − c) + Δ|S − c| + g₊]. Where that interval is clear of 0 by
//! 10⁻⁹ (|S| + |c| + the cluster's radius), far above the f64 rounding of both forms, every
//! triangle of the cluster takes the per-triangle test's answer without being tested, and no edge
//! inside the cluster is a silhouette edge. Only the clusters near the terminator are tested
//! triangle by triangle, and only their inner edges and the edges between two clusters not
//! decided alike are classified. The facing flags and the set of silhouette edges are exactly
//! those of the per-triangle test; the edges come out cluster by cluster.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};

use glam::{DVec3, Mat4};

use crate::light::LightSource;
use crate::mesh::{Aabb, Mesh};
use crate::topology::{EdgeKind, NO_TWIN, Topology, TopologyError};

static NEXT_VERSION: AtomicU64 = AtomicU64::new(1);

fn next_version() -> u64 {
    NEXT_VERSION.fetch_add(1, Ordering::Relaxed)
}

/// A shadow caster: a validated mesh placed in the world (see the module doc).
#[derive(Clone, Debug)]
pub struct Caster {
    object: Mesh,
    world: Mesh,
    /// Bounds of `world`, kept with it (the per-light tests read them every frame).
    bounds: Aabb,
    world_from_object: Mat4,
    flipped: bool,
    /// Per triangle, (n, n·a) of the world plane in f64, n = (b − a) × (c − a) in object
    /// winding (negated when `flipped`, so that `n·S > d` always means "faces S"), in the
    /// order of `cluster_triangles` (each cluster's planes contiguous): triangle t's is
    /// `planes[slot[t]]`.
    planes: Vec<[f64; 4]>,
    /// Per triangle, its place in `cluster_triangles` and `planes`.
    slot: Vec<u32>,
    /// Per edge, its two triangles (second `NO_TWIN` for a boundary edge); the first
    /// `manifold_edges` entries are the edges with two triangles, then the boundary edges.
    edge_triangles: Vec<[u32; 2]>,
    manifold_edges: usize,
    /// Per edge, its vertices a → b as the first triangle runs it in object winding.
    edge_vertices: Vec<[u32; 2]>,
    /// The triangle clusters (module doc); the manifold edges are ordered by them: each
    /// cluster's inner edges in its `edges` range, then the edges between two clusters
    /// (`pairs`).
    clusters: Vec<Cluster>,
    /// The triangles of every cluster, cluster by cluster.
    cluster_triangles: Vec<u32>,
    /// Per cluster, its world-space bound (recomputed when the caster moves).
    cluster_bounds: Vec<ClusterBound>,
    /// The edges between clusters, after every cluster's inner edges, grouped by the two
    /// clusters they join.
    pairs: Vec<ClusterPair>,
    closed: bool,
    boundary_edges: usize,
    version: u64,
}

/// Casters with fewer triangles are tested triangle by triangle (one cluster, never skipped).
pub const CLUSTER_MIN_TRIANGLES: usize = 256;
/// The most triangles of one cluster.
pub const CLUSTER_MAX_TRIANGLES: usize = 64;
/// A triangle joins a cluster when its unit normal's dot product with the cluster's first
/// triangle's is at least this (cos 14°). On complex (110 k triangles, light at t = 0) this
/// leaves 17 k triangles and 34 k edges to test, of 110 k and 165 k, in 9 704 clusters; cos 18°
/// left 22 k and 42 k (7 694 clusters), cos 25° 42 k and 72 k (4 643).
const CLUSTER_COS: f64 = 0.97;

/// Triangles whose light-facing test is decided together (module doc).
#[derive(Clone, Debug)]
struct Cluster {
    /// Its triangles: `cluster_triangles[triangles[0]..triangles[1]]`.
    triangles: [u32; 2],
    /// Its inner manifold edges (both triangles in the cluster), a range of the edge table.
    edges: [u32; 2],
}

/// The edges between two clusters, a range of the edge table.
#[derive(Clone, Copy, Debug)]
struct ClusterPair {
    clusters: [u32; 2],
    edges: [u32; 2],
}

/// A cluster's world-space bound on the signed distances of a light from its triangles'
/// planes (module doc).
#[derive(Clone, Copy, Debug)]
struct ClusterBound {
    centre: DVec3,
    /// The mean unit normal a.
    axis: DVec3,
    /// Δ = max |n̂ − a|; infinite for a cluster that is never decided as a whole.
    spread: f64,
    /// The least and largest n̂·c − d̂.
    offset: [f64; 2],
    /// The radius about c of a ball holding the cluster's triangles; infinite for a cluster
    /// that is never decided as a whole.
    radius: f64,
    /// |c| plus the radius: the scale of the rounding margins.
    scale: f64,
}

impl ClusterBound {
    const NEVER: ClusterBound = ClusterBound {
        centre: DVec3::ZERO,
        axis: DVec3::ZERO,
        spread: f64::INFINITY,
        offset: [0.0; 2],
        radius: f64::INFINITY,
        scale: 0.0,
    };

    /// Whether the segment `x + s·d`, s ∈ [0, `s_max`] (∞ for a ray), may meet the cluster's
    /// ball: false only where it misses it by 10⁻⁹ of the magnitudes involved, far above
    /// rounding, so that no triangle of the cluster can cross it.
    #[inline]
    fn may_meet(&self, x: DVec3, d: DVec3, s_max: f64) -> bool {
        let dd = d.length_squared();
        let s = if dd > 0.0 {
            ((self.centre - x).dot(d) / dd).clamp(0.0, s_max)
        } else {
            0.0
        };
        let step = s * d;
        let gap = (x + step - self.centre).length();
        let reach = self.radius + 1e-9 * (x.length() + step.length() + self.scale);
        gap.partial_cmp(&reach) != Some(std::cmp::Ordering::Greater)
    }

    /// `Some(facing)` when every triangle of the cluster gives the per-triangle test's answer
    /// `facing` for `light`, beyond rounding; `None` when they must be tested one by one (also
    /// for non-finite input, where every comparison is false).
    #[inline]
    fn decide(&self, light: LightSource) -> Option<bool> {
        let (base, reach, margin) = match light {
            LightSource::Point(s) => {
                let v = s - self.centre;
                (
                    self.axis.dot(v),
                    self.spread * v.length(),
                    1e-9 * (s.length() + self.scale),
                )
            }
            // Facing: −n·t > 0; −n̂·t lies within Δ|t| of −a·t.
            LightSource::Directional(t) => {
                let l = t.length();
                (-self.axis.dot(t), self.spread * l, 1e-9 * l)
            }
        };
        let (lo, hi) = match light {
            LightSource::Point(_) => (base - reach + self.offset[0], base + reach + self.offset[1]),
            LightSource::Directional(_) => (base - reach, base + reach),
        };
        if lo > margin {
            Some(true)
        } else if hi < -margin {
            Some(false)
        } else {
            None
        }
    }
}

/// One silhouette edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SilhouetteEdge {
    /// Vertex indices a → b, as the light-facing triangle runs the edge (world winding).
    pub vertices: [u32; 2],
    /// The light-facing triangle.
    pub front_triangle: u32,
    /// The other triangle, or [`NO_TWIN`] for a boundary edge.
    pub back_triangle: u32,
}

/// Silhouette edges linked head to tail.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SilhouetteLoop {
    /// Indices into [`Silhouette::edges`], in order: each edge's b is the next edge's a.
    pub edges: Vec<u32>,
    /// True when the last edge ends where the first begins.
    pub closed: bool,
}

/// The silhouette of one caster for one light position.
#[derive(Clone, Debug, Default)]
pub struct Silhouette {
    /// The light it was computed for.
    pub light: LightSource,
    /// Per triangle, whether it faces the light (the front cap of the shadow volume).
    pub facing: Vec<bool>,
    /// The silhouette edges.
    pub edges: Vec<SilhouetteEdge>,
    /// Per cluster of the caster, how the last computation decided it (kept for its
    /// allocation).
    decided: Vec<Option<bool>>,
}

impl Silhouette {
    /// The edges linked head to tail into loops (module doc), linked when asked: the
    /// renderers use the edges alone. O(edges + the largest vertex index).
    pub fn loops(&self) -> Vec<SilhouetteLoop> {
        let vertices = self
            .edges
            .iter()
            .map(|e| e.vertices[0].max(e.vertices[1]) as usize + 1)
            .max()
            .unwrap_or(0);
        link_loops(&self.edges, vertices)
    }

    /// Number of loops that do not close.
    pub fn open_loops(&self) -> usize {
        self.loops().iter().filter(|l| !l.closed).count()
    }
}

/// Which triangles of a caster bound its shadow for one light ([`Caster::shadow_sides`]).
///
/// A point X is in a caster's shadow when the segment from X to the light crosses the caster's
/// surface. With the light-facing triangles F and the others B, let c_F(X) and c_B(X) count
/// the crossings of each kind; the shadow is c_F + c_B > 0. Each count is a shadow volume of
/// its own: the union of the frusta behind its triangles, bounded by the shadow planes of its
/// silhouette edges, which are the same F|B edges for both (with the same shadowed side) plus
/// each set's own boundary edges, and by its triangles as caps. The volume of B is the
/// volume of F of the caster with its winding reversed ([`Caster::reversed`]). For a closed
/// outward mesh the winding numbers w satisfy w(S) − w(X) = c_B − c_F, so
/// * with the light outside (w(S) = 0), c_B = c_F − w(X) ≤ c_F: c_F alone is exact ([`Front`]);
/// * with the light inside (w(S) = 1), c_B = c_F + 1 outside the mesh: c_B alone is exact
///   ([`Back`]); it is 1 at infinity, where c_F is 0, so c_F draws no shadow at all.
///
/// For an open mesh neither count alone is exact in general: it needs both ([`Both`]).
///
/// [`Front`]: ShadowSides::Front
/// [`Back`]: ShadowSides::Back
/// [`Both`]: ShadowSides::Both
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShadowSides {
    /// The light-facing triangles (the paper's case): the light is outside a closed caster.
    #[default]
    Front,
    /// The triangles facing away from the light: a closed caster around it. Its shadow is
    /// everything outside the caster.
    Back,
    /// Both sets, each with its own shadow volume, the counts summed: an open caster (the
    /// open teapot, a one-sided sheet), for any light.
    Both,
}

impl ShadowSides {
    /// Whether the light-facing triangles' shadow volume is counted.
    pub fn front(self) -> bool {
        matches!(self, ShadowSides::Front | ShadowSides::Both)
    }

    /// Whether the shadow volume of the triangles facing away is counted.
    pub fn back(self) -> bool {
        matches!(self, ShadowSides::Back | ShadowSides::Both)
    }

    /// Whether a crossed triangle that does (`facing`) or does not face the light counts.
    pub fn counts(self, facing: bool) -> bool {
        if facing { self.front() } else { self.back() }
    }
}

impl Caster {
    /// A caster from an object-space mesh and its placement. The mesh must be an edge-manifold,
    /// consistently oriented mesh without degenerate triangles (see [`Topology::validate`]);
    /// open boundaries are allowed (see the module doc for how they cast shadows).
    pub fn new(mesh: &Mesh, world_from_object: Mat4) -> Result<Caster, TopologyError> {
        let topology = Topology::new(mesh)?;
        topology.validate(mesh, false)?;
        Ok(Caster::from_valid(mesh, &topology, world_from_object))
    }

    /// Like [`Caster::new`], but also refuses open boundaries
    /// ([`TopologyError::OpenBoundary`]).
    pub fn new_closed(mesh: &Mesh, world_from_object: Mat4) -> Result<Caster, TopologyError> {
        let topology = Topology::new(mesh)?;
        topology.validate(mesh, true)?;
        Ok(Caster::from_valid(mesh, &topology, world_from_object))
    }

    fn from_valid(mesh: &Mesh, topology: &Topology, world_from_object: Mat4) -> Caster {
        let mut edge_triangles = Vec::with_capacity(topology.edges.len());
        let mut edge_vertices = Vec::with_capacity(topology.edges.len());
        let (mut boundary_triangles, mut boundary_vertices) = (Vec::new(), Vec::new());
        for e in &topology.edges {
            let h = e.half_edge;
            if e.kind == EdgeKind::Manifold {
                edge_triangles.push([h / 3, topology.twin[h as usize] / 3]);
                edge_vertices.push(e.vertices);
            } else {
                boundary_triangles.push([h / 3, NO_TWIN]);
                boundary_vertices.push(e.vertices);
            }
        }
        let manifold_edges = edge_triangles.len();
        let (clusters, cluster_triangles, pairs) =
            build_clusters(mesh, topology, &mut edge_triangles, &mut edge_vertices);
        edge_triangles.append(&mut boundary_triangles);
        edge_vertices.append(&mut boundary_vertices);
        let mut slot = vec![0u32; cluster_triangles.len()];
        for (k, &t) in cluster_triangles.iter().enumerate() {
            slot[t as usize] = k as u32;
        }
        let mut caster = Caster {
            object: mesh.clone(),
            world: Mesh::default(),
            bounds: Aabb::default(),
            world_from_object,
            flipped: false,
            planes: Vec::new(),
            slot,
            edge_triangles,
            edge_vertices,
            clusters,
            cluster_triangles,
            cluster_bounds: Vec::new(),
            pairs,
            manifold_edges,
            closed: topology.boundary_half_edges.is_empty(),
            boundary_edges: topology.boundary_half_edges.len(),
            version: 0,
        };
        caster.set_world_from_object(world_from_object);
        caster
    }

    /// Moves the caster: re-transforms positions and triangle planes (O(n), no topology work)
    /// and takes a new [`Caster::version`].
    pub fn set_world_from_object(&mut self, world_from_object: Mat4) {
        self.world_from_object = world_from_object;
        self.world = self.object.transformed(&world_from_object);
        self.bounds = self.world.bounds();
        self.flipped = world_from_object.determinant() < 0.0;
        self.planes.clear();
        self.planes.reserve(self.object.triangles.len());
        for &t in &self.cluster_triangles {
            let [a, b, c] = self.object.triangles[t as usize];
            let p = |i: u32| self.world.positions[i as usize].as_dvec3();
            let (pa, pb, pc) = (p(a), p(b), p(c));
            let mut n = (pb - pa).cross(pc - pa);
            if self.flipped {
                n = -n;
            }
            self.planes.push([n.x, n.y, n.z, n.dot(pa)]);
        }
        self.cluster_bounds = self
            .clusters
            .iter()
            .map(|c| self.cluster_bound(c))
            .collect();
        self.version = next_version();
    }

    /// The world-space bound of a cluster (module doc), from the triangle planes.
    fn cluster_bound(&self, cluster: &Cluster) -> ClusterBound {
        if self.clusters.len() == 1 && self.planes.len() < CLUSTER_MIN_TRIANGLES {
            return ClusterBound::NEVER;
        }
        let range = cluster.triangles[0] as usize..cluster.triangles[1] as usize;
        let triangles = &self.cluster_triangles[range.clone()];
        // The unit planes (n̂, d̂) of the cluster's triangles, in `triangles` order.
        let unit: Vec<(DVec3, f64)> = self.planes[range]
            .iter()
            .map(|&[x, y, z, d]| {
                let n = DVec3::new(x, y, z);
                let len = n.length();
                (n / len, d / len)
            })
            .collect();
        let corners = |t: u32| self.world.triangles[t as usize].map(|i| self.position(i));
        let (mut sum, mut centre) = (DVec3::ZERO, DVec3::ZERO);
        for (&t, &(n, _)) in triangles.iter().zip(&unit) {
            sum += n;
            let [a, b, c] = corners(t);
            centre += (a + b + c) / 3.0;
        }
        centre /= triangles.len() as f64;
        let axis = sum.normalize_or_zero();
        let (mut spread, mut lo, mut hi, mut radius) = (0.0f64, f64::MAX, f64::MIN, 0.0f64);
        for (&t, &(n, d)) in triangles.iter().zip(&unit) {
            spread = spread.max((n - axis).length());
            let g = n.dot(centre) - d;
            lo = lo.min(g);
            hi = hi.max(g);
            for p in corners(t) {
                radius = radius.max((p - centre).length());
            }
        }
        if axis == DVec3::ZERO || !(spread.is_finite() && lo.is_finite() && hi.is_finite()) {
            return ClusterBound::NEVER;
        }
        ClusterBound {
            centre,
            axis,
            spread,
            offset: [lo, hi],
            radius,
            scale: centre.length() + radius,
        }
    }

    /// The mesh in world coordinates, world winding (counter-clockwise = outward).
    pub fn world_mesh(&self) -> &Mesh {
        &self.world
    }

    /// The mesh in object coordinates.
    pub fn object_mesh(&self) -> &Mesh {
        &self.object
    }

    /// The placement matrix.
    pub fn world_from_object(&self) -> Mat4 {
        self.world_from_object
    }

    /// A number that changes whenever the caster is built or moved (unique per process).
    pub fn version(&self) -> u64 {
        self.version
    }

    /// Whether this caster is closed and `light` is inside it with every triangle facing
    /// away (an outward-oriented closed mesh around the light). Its shadow is then everything
    /// outside the mesh, a region that shadow planes extruded from a silhouette cannot bound:
    /// there is no light-facing triangle, so no silhouette, caps or planes.
    pub fn encloses(&self, light: DVec3) -> bool {
        self.closed
            && !self.planes.is_empty()
            && self
                .planes
                .iter()
                .all(|&[x, y, z, d]| x * light.x + y * light.y + z * light.z <= d)
    }

    /// The generalised winding number of the caster's surface around `p`
    /// ([`Mesh::winding_number`] of its world mesh): 1 inside and 0 outside a closed outward
    /// mesh; between them for an open one, e.g. about 1.01 for a light inside the open teapot's
    /// body (the handle and spout pierce it). O(triangles).
    pub fn winding_number(&self, p: DVec3) -> f64 {
        self.world.winding_number(p)
    }

    /// For an open caster (one with boundary edges), its winding number around `light` when
    /// that is above one half: the mesh mostly surrounds the light (a light inside the open
    /// teapot), a shadow that planes from its rim cannot bound. `None` for closed casters
    /// (see [`Caster::encloses`]) and for lights it does not surround.
    pub fn surrounds(&self, light: DVec3) -> Option<f64> {
        // A point the surface winds around more than half lies inside its convex hull, so
        // inside its bounds: the O(n) sum runs only for lights there.
        if self.closed || !self.bounds_contain(light) {
            return None;
        }
        let w = self.winding_number(light);
        (w.abs() > 0.5).then_some(w)
    }

    /// Which of its triangles bound this caster's shadow for `light` ([`ShadowSides`]):
    /// [`ShadowSides::Both`] for an open caster, whatever the light (a segment may cross only
    /// back faces: through an opening, or a one-sided sheet lit from behind);
    /// [`ShadowSides::Back`] for a closed caster around a point light (winding number above
    /// one half); otherwise [`ShadowSides::Front`]. O(triangles) for a point light inside a
    /// closed caster's bounds, O(1) otherwise.
    pub fn shadow_sides(&self, light: impl Into<LightSource>) -> ShadowSides {
        if !self.closed {
            return ShadowSides::Both;
        }
        let LightSource::Point(s) = light.into() else {
            return ShadowSides::Front;
        };
        if self.bounds_contain(s) && !self.planes.is_empty() && self.winding_number(s) > 0.5 {
            ShadowSides::Back
        } else {
            ShadowSides::Front
        }
    }

    /// The same caster with every triangle's winding reversed (its front and back sides
    /// swapped), at the same placement: the triangles facing away from a light face it in the
    /// reversed caster, so its silhouettes, shadow planes, caps and
    /// [`Caster::shadow_count`] are those of the shadow volume of the back faces
    /// ([`ShadowSides`]).
    pub fn reversed(&self) -> Result<Caster, TopologyError> {
        let mesh = Mesh {
            positions: self.object.positions.clone(),
            triangles: self
                .object
                .triangles
                .iter()
                .map(|&[a, b, c]| [a, c, b])
                .collect(),
        };
        Caster::new(&mesh, self.world_from_object)
    }

    /// Whether the f64 point `p` lies in the caster's world bounds (closed box).
    fn bounds_contain(&self, p: DVec3) -> bool {
        let b = self.bounds;
        (0..3).all(|k| p[k] >= f64::from(b.min[k]) && p[k] <= f64::from(b.max[k]))
    }

    /// True when the mesh has no boundary edge.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// Number of boundary edges.
    pub fn boundary_edges(&self) -> usize {
        self.boundary_edges
    }

    /// Number of undirected edges.
    pub fn edge_count(&self) -> usize {
        self.edge_triangles.len()
    }

    /// World-space bounds.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// World position of vertex `v` in f64.
    #[inline]
    pub fn position(&self, v: u32) -> DVec3 {
        self.world.positions[v as usize].as_dvec3()
    }

    /// The shadow count of the point `x` from this caster for a light at `light`: the number
    /// of its light-facing triangles that the segment from `x` to the light crosses (strictly
    /// between, up to 10⁻⁹ of the segment short of the light), i.e. the number of times `x`
    /// lies in this caster's shadow volume. The GPU's compute mode starts every pixel's walk
    /// from this count at the camera. O(triangles) when the segment meets the caster's
    /// bounds (only the triangles of the clusters whose ball it meets are tested), O(1)
    /// otherwise.
    ///
    /// For a directional light the segment is the ray from `x` toward the light, −t, to
    /// infinity.
    pub fn shadow_count(&self, x: DVec3, light: impl Into<LightSource>) -> u32 {
        let light = light.into();
        let d = light.toward(x);
        // The ray's reference point for the edge predicates: the light itself, or `x` for a
        // light at infinity.
        let (reference, tmax) = match light {
            LightSource::Point(s) => (s, 1.0 - 1e-9),
            LightSource::Directional(_) => (x, f64::INFINITY),
        };
        if !segment_meets_box(x, d, tmax.max(1.0), &self.bounds()) {
            return 0;
        }
        let mut count = 0;
        // Only the clusters whose ball the segment may meet hold triangles it can cross.
        for (cluster, bound) in self.clusters.iter().zip(&self.cluster_bounds) {
            if !bound.may_meet(x, d, tmax.max(1.0)) {
                continue;
            }
            let (start, end) = (cluster.triangles[0] as usize, cluster.triangles[1] as usize);
            let planes = &self.planes[start..end];
            for (&t, &plane) in self.cluster_triangles[start..end].iter().zip(planes) {
                if !light.above(plane) {
                    continue;
                }
                let tri = self.world.triangles[t as usize];
                let p = tri.map(|i| self.world.positions[i as usize].as_dvec3());
                if let Some((s, _)) = crate::shadow::triangle_crossing(reference, p, x, d)
                    && s > 0.0
                    && s < tmax
                {
                    count += 1;
                }
            }
        }
        count
    }

    /// Whether triangle `t` faces the light (strictly).
    #[inline]
    pub fn faces(&self, t: u32, light: impl Into<LightSource>) -> bool {
        light
            .into()
            .above(self.planes[self.slot[t as usize] as usize])
    }

    /// The silhouette for a light: a point light's position (world units) or a
    /// [`LightSource`]; see the module doc.
    pub fn silhouette(&self, light: impl Into<LightSource>) -> Silhouette {
        let mut out = Silhouette::default();
        self.silhouette_into(light, &mut out);
        out
    }

    /// [`Caster::silhouette`] into an existing value, reusing its allocations.
    pub fn silhouette_into(&self, light: impl Into<LightSource>, out: &mut Silhouette) {
        let light = light.into();
        out.light = light;
        out.facing.clear();
        out.facing.resize(self.planes.len(), false);
        // Local vectors: pushing into a field of `out` while reading another makes the
        // compiler reload the facing slice on every edge.
        let mut edges = std::mem::take(&mut out.edges);
        edges.clear();
        let facing: &mut [bool] = &mut out.facing;
        let flipped = self.flipped;
        let emit = |edges: &mut Vec<SilhouetteEdge>, e: usize, f0: bool, t0: u32, t1: u32| {
            let [a, b] = self.edge_vertices[e];
            // Object winding: t0 runs a → b, t1 runs b → a. A mirroring placement reverses both.
            let (front, back) = if f0 { (t0, t1) } else { (t1, t0) };
            let vertices = if f0 != flipped { [a, b] } else { [b, a] };
            edges.push(SilhouetteEdge {
                vertices,
                front_triangle: front,
                back_triangle: back,
            });
        };
        let classify = |edges: &mut Vec<SilhouetteEdge>, facing: &[bool], range: [usize; 2]| {
            for (e, &[t0, t1]) in self.edge_triangles[range[0]..range[1]].iter().enumerate() {
                let f0 = facing[t0 as usize];
                if f0 != facing[t1 as usize] {
                    emit(edges, range[0] + e, f0, t0, t1);
                }
            }
        };
        // Clusters decided as a whole keep their flags (false, or all true) and have no
        // silhouette edge inside; the others are tested triangle by triangle
        // (`LightSource::above`, the per-triangle test of `Caster::faces`).
        let mut decided = std::mem::take(&mut out.decided);
        decided.clear();
        for (cluster, bound) in self.clusters.iter().zip(&self.cluster_bounds) {
            let [start, end] = cluster.triangles;
            let (start, end) = (start as usize, end as usize);
            let triangles = &self.cluster_triangles[start..end];
            let decision = bound.decide(light);
            decided.push(decision);
            match decision {
                Some(true) => triangles.iter().for_each(|&t| facing[t as usize] = true),
                Some(false) => {}
                None => {
                    for (&t, &plane) in triangles.iter().zip(&self.planes[start..end]) {
                        facing[t as usize] = light.above(plane);
                    }
                    let [e0, e1] = cluster.edges;
                    classify(&mut edges, facing, [e0 as usize, e1 as usize]);
                }
            }
        }
        // Between two clusters decided alike no edge is a silhouette edge.
        for pair in &self.pairs {
            let [a, b] = pair.clusters;
            let da = decided[a as usize];
            if da.is_none() || da != decided[b as usize] {
                let [e0, e1] = pair.edges;
                classify(&mut edges, facing, [e0 as usize, e1 as usize]);
            }
        }
        out.decided = decided;
        let boundary = &self.edge_triangles[self.manifold_edges..];
        for (i, &[t0, _]) in boundary.iter().enumerate() {
            if facing[t0 as usize] {
                emit(&mut edges, self.manifold_edges + i, true, t0, NO_TWIN);
            }
        }
        out.edges = edges;
    }
}

/// Cuts a validated mesh into clusters (module doc) and reorders the manifold edges
/// (`triangles`, `vertices`: the edge table without its boundary edges) so that each cluster's
/// inner edges are one range, in cluster order, followed by the edges between clusters, each
/// group in its old order. Returns the clusters, their triangles cluster by cluster, and the
/// pairs of clusters with their edges. A mesh below [`CLUSTER_MIN_TRIANGLES`] is one cluster
/// holding every triangle and edge in order.
fn build_clusters(
    mesh: &Mesh,
    topology: &Topology,
    triangles: &mut Vec<[u32; 2]>,
    vertices: &mut Vec<[u32; 2]>,
) -> (Vec<Cluster>, Vec<u32>, Vec<ClusterPair>) {
    let count = mesh.triangles.len();
    if count < CLUSTER_MIN_TRIANGLES {
        let cluster = Cluster {
            triangles: [0, count as u32],
            edges: [0, triangles.len() as u32],
        };
        return (vec![cluster], (0..count as u32).collect(), Vec::new());
    }
    let normals: Vec<DVec3> = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize].as_dvec3());
            (b - a).cross(c - a).normalize_or_zero()
        })
        .collect();
    // Region growing in triangle order: breadth first across edges from each unclustered
    // triangle, taking neighbours whose normal is near the seed's.
    let mut of = vec![u32::MAX; count];
    let mut order: Vec<u32> = Vec::with_capacity(count);
    let mut ranges: Vec<[u32; 2]> = Vec::new();
    for seed in 0..count {
        if of[seed] != u32::MAX {
            continue;
        }
        let id = ranges.len() as u32;
        let start = order.len();
        of[seed] = id;
        order.push(seed as u32);
        let axis = normals[seed];
        let mut head = start;
        while head < order.len() && order.len() - start < CLUSTER_MAX_TRIANGLES {
            let t = order[head] as usize;
            head += 1;
            for k in 0..3 {
                let h = topology.twin[3 * t + k];
                if h == NO_TWIN {
                    continue;
                }
                let u = (h / 3) as usize;
                if of[u] == u32::MAX
                    && order.len() - start < CLUSTER_MAX_TRIANGLES
                    && normals[u].dot(axis) >= CLUSTER_COS
                {
                    of[u] = id;
                    order.push(u as u32);
                }
            }
        }
        ranges.push([start as u32, order.len() as u32]);
    }
    // One stable sort of the edges: each cluster's inner edges, cluster by cluster, then the
    // edges between clusters grouped by their two clusters; each group in its old order.
    let cross = ranges.len() as u32;
    let key = |&[t0, t1]: &[u32; 2]| {
        let (a, b) = (of[t0 as usize], of[t1 as usize]);
        if a == b {
            (a, [0, 0])
        } else {
            (cross, [a.min(b), a.max(b)])
        }
    };
    let mut by_key: Vec<u32> = (0..triangles.len() as u32).collect();
    by_key.sort_by_key(|&e| key(&triangles[e as usize]));
    *triangles = by_key.iter().map(|&e| triangles[e as usize]).collect();
    *vertices = by_key.iter().map(|&e| vertices[e as usize]).collect();
    let mut clusters: Vec<Cluster> = ranges
        .iter()
        .map(|&r| Cluster {
            triangles: r,
            edges: [0, 0],
        })
        .collect();
    let mut pairs: Vec<ClusterPair> = Vec::new();
    for (e, edge) in triangles.iter().enumerate() {
        let e = e as u32;
        match key(edge) {
            (k, _) if k < cross => {
                let c = &mut clusters[k as usize];
                if c.edges[1] == 0 {
                    c.edges[0] = e;
                }
                c.edges[1] = e + 1;
            }
            (_, pair) => match pairs.last_mut() {
                Some(p) if p.clusters == pair => p.edges[1] = e + 1,
                _ => pairs.push(ClusterPair {
                    clusters: pair,
                    edges: [e, e + 1],
                }),
            },
        }
    }
    (clusters, order, pairs)
}

/// Links oriented edges head to tail (see the module doc).
fn link_loops(edges: &[SilhouetteEdge], vertex_count: usize) -> Vec<SilhouetteLoop> {
    // Per vertex, a stack of the edges leaving it (lazily skipping used ones).
    let mut first_out = vec![NO_TWIN; vertex_count];
    let mut next_out = vec![NO_TWIN; edges.len()];
    let mut has_in = vec![false; vertex_count];
    // Push in reverse so that each vertex's stack pops edges in index order.
    for (i, e) in edges.iter().enumerate().rev() {
        let a = e.vertices[0] as usize;
        next_out[i] = first_out[a];
        first_out[a] = i as u32;
        has_in[e.vertices[1] as usize] = true;
    }
    let mut used = vec![false; edges.len()];
    let mut pop_unused = |v: u32, used: &[bool]| -> u32 {
        let mut e = first_out[v as usize];
        while e != NO_TWIN && used[e as usize] {
            e = next_out[e as usize];
        }
        first_out[v as usize] = if e == NO_TWIN {
            NO_TWIN
        } else {
            next_out[e as usize]
        };
        e
    };
    let mut loops = Vec::new();
    // Chains that cannot close start where an edge leaves a vertex no edge enters; walk those
    // first so each open chain is reported whole.
    let starts = (0..edges.len())
        .filter(|&i| !has_in[edges[i].vertices[0] as usize])
        .chain(0..edges.len())
        .collect::<Vec<_>>();
    for start in starts {
        if used[start] {
            continue;
        }
        used[start] = true;
        let origin = edges[start].vertices[0];
        let mut chain = vec![start as u32];
        let mut current = start;
        let closed = loop {
            let head = edges[current].vertices[1];
            if head == origin {
                break true;
            }
            let next = pop_unused(head, &used);
            if next == NO_TWIN {
                break false;
            }
            used[next as usize] = true;
            chain.push(next);
            current = next as usize;
        };
        loops.push(SilhouetteLoop {
            edges: chain,
            closed,
        });
    }
    loops
}

/// Silhouettes kept per caster key, recomputed only when the caster or the light moved. The
/// key is the caller's, a small copyable name of one caster seen from one light (the GPU
/// renderer's names the caster, the light and which side of the caster it is).
#[derive(Debug)]
pub struct SilhouetteCache<K = u64> {
    entries: HashMap<K, CacheEntry>,
    recomputed: u64,
}

impl<K> Default for SilhouetteCache<K> {
    fn default() -> Self {
        SilhouetteCache {
            entries: HashMap::new(),
            recomputed: 0,
        }
    }
}

#[derive(Debug)]
struct CacheEntry {
    version: u64,
    light_bits: [u64; 4],
    silhouette: Silhouette,
}

impl<K: std::hash::Hash + Eq + Copy> SilhouetteCache<K> {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The silhouette of the caster with key `caster_id` for `light`, recomputed only when the
    /// caster's version or the light (its position, or its direction) differs from the cached
    /// one.
    pub fn get(
        &mut self,
        caster_id: K,
        caster: &Caster,
        light: impl Into<LightSource>,
    ) -> &Silhouette {
        let light = light.into();
        let light_bits = light.bits();
        let entry = self.entries.entry(caster_id).or_insert_with(|| CacheEntry {
            version: 0,
            light_bits: [u64::MAX; 4],
            silhouette: Silhouette::default(),
        });
        if entry.version != caster.version() || entry.light_bits != light_bits {
            caster.silhouette_into(light, &mut entry.silhouette);
            entry.version = caster.version();
            entry.light_bits = light_bits;
            self.recomputed += 1;
        }
        &entry.silhouette
    }

    /// The silhouette last computed for `caster_id` by [`SilhouetteCache::get`], without
    /// checking it against a caster or light.
    pub fn cached(&self, caster_id: K) -> Option<&Silhouette> {
        self.entries.get(&caster_id).map(|e| &e.silhouette)
    }

    /// How many silhouettes were computed since the cache was made.
    pub fn recomputed(&self) -> u64 {
        self.recomputed
    }

    /// Forgets the casters whose key `keep` rejects.
    pub fn retain(&mut self, mut keep: impl FnMut(K) -> bool) {
        self.entries.retain(|&id, _| keep(id));
    }
}

/// Whether the segment `o + s·d`, s ∈ [0, `s_max`] (∞ for a ray), meets the box (slab test,
/// f64, with the box grown by 10⁻⁶ of its size for the rounding of its f32 corners).
fn segment_meets_box(o: DVec3, d: DVec3, s_max: f64, b: &crate::mesh::Aabb) -> bool {
    if b.is_empty() {
        return false;
    }
    let (min, max) = (b.min.as_dvec3(), b.max.as_dvec3());
    let pad = 1e-6 * (max - min).max_element().max(1.0);
    let (mut lo, mut hi) = (0.0f64, s_max);
    for k in 0..3 {
        let (a, b0, b1) = (o[k], min[k] - pad, max[k] + pad);
        if d[k] == 0.0 {
            if a < b0 || a > b1 {
                return false;
            }
            continue;
        }
        let (t0, t1) = ((b0 - a) / d[k], (b1 - a) / d[k]);
        lo = lo.max(t0.min(t1));
        hi = hi.min(t0.max(t1));
        if lo > hi {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives;
    use glam::Vec3;

    /// How many of the caster's clusters `light` decides as a whole, and whether each such
    /// decision is every one of its triangles' own per-triangle f64 answer.
    fn decided(caster: &Caster, light: LightSource) -> usize {
        let mut count = 0;
        for (cluster, bound) in caster.clusters.iter().zip(&caster.cluster_bounds) {
            let Some(all) = bound.decide(light) else {
                continue;
            };
            count += 1;
            let [start, end] = cluster.triangles;
            for &t in &caster.cluster_triangles[start as usize..end as usize] {
                assert_eq!(caster.faces(t, light), all, "triangle {t} for {light:?}");
            }
        }
        count
    }

    #[test]
    fn clusters_cover_every_triangle_and_edge_once() {
        let mesh = primitives::torus(1.2, 0.4, 48, 24).unwrap();
        let caster = Caster::new(&mesh, Mat4::IDENTITY).unwrap();
        let mut seen = vec![0u32; mesh.triangles.len()];
        for &t in &caster.cluster_triangles {
            seen[t as usize] += 1;
        }
        assert!(seen.iter().all(|&n| n == 1));
        assert!(caster.clusters.len() > 1);
        assert!(caster.clusters.iter().all(|c| {
            let n = (c.triangles[1] - c.triangles[0]) as usize;
            (1..=CLUSTER_MAX_TRIANGLES).contains(&n)
        }));
        // Inner edges have both triangles in their cluster, the rest lie between two.
        let mut cluster_of = vec![0usize; mesh.triangles.len()];
        for (k, c) in caster.clusters.iter().enumerate() {
            for &t in &caster.cluster_triangles[c.triangles[0] as usize..c.triangles[1] as usize] {
                cluster_of[t as usize] = k;
            }
        }
        for (k, c) in caster.clusters.iter().enumerate() {
            for e in c.edges[0]..c.edges[1] {
                let [t0, t1] = caster.edge_triangles[e as usize];
                assert_eq!((cluster_of[t0 as usize], cluster_of[t1 as usize]), (k, k));
            }
        }
        // The pairs cover the edges between clusters, in order, each edge joining its pair.
        let inner: u32 = caster
            .clusters
            .iter()
            .map(|c| c.edges[1] - c.edges[0])
            .sum();
        let mut next = inner;
        for pair in &caster.pairs {
            assert_eq!(pair.edges[0], next);
            assert!(pair.edges[1] > pair.edges[0] && pair.clusters[0] < pair.clusters[1]);
            for e in pair.edges[0]..pair.edges[1] {
                let [t0, t1] = caster.edge_triangles[e as usize];
                let (a, b) = (cluster_of[t0 as usize], cluster_of[t1 as usize]);
                assert_eq!([a.min(b), a.max(b)], pair.clusters.map(|c| c as usize));
            }
            next = pair.edges[1];
        }
        assert_eq!(next as usize, caster.manifold_edges);
        assert_eq!(caster.manifold_edges, caster.edge_count());
    }

    #[test]
    fn most_clusters_are_decided_as_a_whole_and_rightly() {
        // A UV sphere moved and turned, lights far and near, point and directional: most
        // clusters are decided without their triangles (what makes the test fast), and every
        // decision is each triangle's own answer.
        let mesh = primitives::uv_sphere(1.0, 64, 32).unwrap();
        let place = Mat4::from_translation(Vec3::new(0.5, -0.3, 2.0)) * Mat4::from_rotation_y(0.7);
        let caster = Caster::new(&mesh, place).unwrap();
        let clusters = caster.clusters.len();
        assert!(clusters >= mesh.triangles.len() / CLUSTER_MAX_TRIANGLES);
        let lights = [
            LightSource::Point(DVec3::new(30.0, 20.0, -10.0)),
            LightSource::Point(DVec3::new(0.5, 1.2, 2.3)),
            LightSource::Directional(DVec3::new(0.3, -1.0, 0.2).normalize()),
        ];
        for light in lights {
            let n = decided(&caster, light);
            assert!(2 * n > clusters, "{n} of {clusters} decided for {light:?}");
        }
        // A light on the surface decides the clusters around it triangle by triangle.
        let on = LightSource::Point(caster.position(0));
        assert!(decided(&caster, on) < clusters);
    }

    #[test]
    fn the_shadow_count_skips_only_clusters_the_segment_misses() {
        // Against every light-facing triangle tested, on a torus (whose segments cross it up
        // to 4 times), from points around and inside it, point and directional lights.
        let mesh = primitives::torus(1.2, 0.4, 48, 24).unwrap();
        let caster = Caster::new(&mesh, Mat4::from_rotation_x(0.4)).unwrap();
        let all = |x: DVec3, light: LightSource| {
            let (reference, tmax) = match light {
                LightSource::Point(s) => (s, 1.0 - 1e-9),
                LightSource::Directional(_) => (x, f64::INFINITY),
            };
            let d = light.toward(x);
            (0..mesh.triangles.len() as u32)
                .filter(|&t| caster.faces(t, light))
                .filter(|&t| {
                    let p = caster.world_mesh().triangles[t as usize].map(|i| caster.position(i));
                    crate::shadow::triangle_crossing(reference, p, x, d)
                        .is_some_and(|(s, _)| s > 0.0 && s < tmax)
                })
                .count() as u32
        };
        let mut crossed = 0;
        for k in 0..300 {
            let a = f64::from(k) * 0.37;
            let x = DVec3::new(2.5 * a.cos(), 0.9 * (1.7 * a).sin(), 2.5 * (0.3 * a).sin());
            let light = if k % 3 == 0 {
                LightSource::Directional(DVec3::new(a.sin(), -1.0, 0.3 * a.cos()).normalize())
            } else {
                LightSource::Point(DVec3::new(-2.0 * a.sin(), 1.5, 2.0 * (0.5 * a).cos()))
            };
            let expected = all(x, light);
            assert_eq!(caster.shadow_count(x, light), expected, "{x} {light:?}");
            crossed += u32::from(expected > 0);
        }
        assert!(crossed > 30, "too few shadowed points ({crossed})");
    }

    #[test]
    fn small_casters_are_one_cluster_never_decided() {
        let mesh = primitives::cuboid(Vec3::new(0.5, 1.0, 0.25)).unwrap();
        let caster = Caster::new(&mesh, Mat4::IDENTITY).unwrap();
        assert_eq!(caster.clusters.len(), 1);
        assert!(caster.pairs.is_empty());
        assert_eq!(decided(&caster, LightSource::Point(DVec3::splat(100.0))), 0);
    }
}
