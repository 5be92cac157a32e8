//! Half-edge topology of a triangle mesh, its analysis, and validation.
//!
//! **Half-edges.** Half-edge `h = 3t + k` runs from corner `k` to corner `(k + 1) % 3` of
//! triangle `t`; its triangle is `h / 3`. [`Topology::twin`] holds, for each half-edge, the
//! half-edge running the other way along the same edge in the neighbouring triangle, or
//! [`NO_TWIN`] when there is no single such neighbour: on a boundary edge, on an edge shared by
//! more than two triangles (non-manifold), on an edge whose two triangles run it the same way
//! (inconsistent orientation), and on the edges of triangles that repeat a vertex index.
//!
//! **Analysis never requires validity.** [`Topology::new`] accepts any mesh with in-range
//! indices and finite positions, and records what it finds: boundary edges, non-manifold edges,
//! inconsistently oriented edges, degenerate triangles, non-manifold vertices (several fans of
//! triangles meeting at one vertex), connected components (triangles sharing a vertex), and per
//! component the Euler characteristic χ = V − E + F, the number b of boundary loops, and the
//! genus g = (2 − χ − b) / 2 where it is defined (an orientable, manifold component).
//! [`Topology::validate`] is the separate step that turns the first problem into a
//! [`TopologyError`] (and [`Topology::check_manifold_vertices`] the strict vertex test).
//!
//! Edges are grouped by sorting the half-edges on their undirected vertex pair, O(n log n).

use crate::mesh::{Mesh, MeshDataError};

/// The "no twin" sentinel of [`Topology::twin`] (and of other u32 index arrays of the crate).
pub const NO_TWIN: u32 = u32::MAX;

/// How an undirected edge is used by the mesh's triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeKind {
    /// Two triangles that run it in opposite directions (the healthy case).
    Manifold,
    /// One triangle only (an open boundary).
    Boundary,
    /// Two triangles that run it in the same direction.
    Inconsistent,
    /// More than two triangles.
    NonManifold,
}

/// An undirected edge of the mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edge {
    /// Its two vertices, in the direction of `half_edge`.
    pub vertices: [u32; 2],
    /// The first of its half-edges (in triangle order).
    pub half_edge: u32,
    /// How many half-edges (triangle sides) lie on it.
    pub uses: u32,
    /// Its classification.
    pub kind: EdgeKind,
}

/// Summary of one connected component (triangles connected through shared vertices).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Component {
    /// Number of triangles.
    pub triangles: u32,
    /// Number of distinct vertices its triangles use.
    pub vertices: u32,
    /// Number of distinct undirected edges.
    pub edges: u32,
    /// Number of boundary edges.
    pub boundary_edges: u32,
    /// Number of boundary loops (closed chains of boundary edges), where they link up.
    pub boundary_loops: u32,
    /// Number of non-manifold edges.
    pub non_manifold_edges: u32,
    /// Euler characteristic V − E + F.
    pub euler_characteristic: i64,
    /// Genus (number of handles), `None` when the component is not an orientable 2-manifold
    /// (with or without boundary): non-manifold edges or vertices, inconsistent orientation,
    /// or degenerate triangles.
    pub genus: Option<u32>,
    /// True when the component has no boundary edge and is a 2-manifold (no non-manifold edge
    /// or vertex, consistent orientation, no degenerate triangle).
    pub closed: bool,
}

/// The half-edge structure and topological analysis of a mesh (see the module doc).
#[derive(Clone, Debug)]
pub struct Topology {
    /// Number of vertices of the mesh.
    pub vertex_count: u32,
    /// Number of triangles of the mesh.
    pub triangle_count: u32,
    /// Twin of each half-edge `3t + k`, or [`NO_TWIN`].
    pub twin: Vec<u32>,
    /// Every undirected edge once.
    pub edges: Vec<Edge>,
    /// Half-edges of boundary edges.
    pub boundary_half_edges: Vec<u32>,
    /// Indices into `edges` of the edges used by more than two triangles.
    pub non_manifold_edges: Vec<u32>,
    /// Indices into `edges` of the edges whose two triangles run them the same way.
    pub inconsistent_edges: Vec<u32>,
    /// Triangles that repeat a vertex index or have exactly zero area (f64 cross product).
    pub degenerate_triangles: Vec<u32>,
    /// Vertices where more than one fan of triangles meets (edge-connected around the vertex).
    pub non_manifold_vertices: Vec<u32>,
    /// Vertices no triangle uses.
    pub unreferenced_vertices: u32,
    /// Component index of each triangle.
    pub triangle_component: Vec<u32>,
    /// The connected components, in order of their first triangle.
    pub components: Vec<Component>,
}

/// The first problem found by [`Topology::validate`]. Each names the offending elements.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TopologyError {
    /// The mesh's indices or numbers are bad.
    #[error(transparent)]
    Data(#[from] MeshDataError),
    /// A triangle repeats a vertex index or has zero area, so it has no facing.
    #[error(
        "triangle {triangle} (vertices {vertices:?}) is degenerate ({count} degenerate triangles in all)"
    )]
    DegenerateTriangle {
        /// The triangle.
        triangle: u32,
        /// Its vertex indices.
        vertices: [u32; 3],
        /// Number of degenerate triangles in the mesh.
        count: usize,
    },
    /// An edge is shared by more than two triangles.
    #[error("edge {edge:?} is shared by {} triangles {triangles:?} ({count} non-manifold edges in all)", .triangles.len())]
    NonManifoldEdge {
        /// The edge's vertices.
        edge: (u32, u32),
        /// The triangles that use it.
        triangles: Vec<u32>,
        /// Number of non-manifold edges in the mesh.
        count: usize,
    },
    /// Two triangles run their shared edge in the same direction (one of them is flipped).
    #[error(
        "triangles {triangle_a} and {triangle_b} run their shared edge {edge:?} the same way (inconsistent orientation; {count} such edges in all)"
    )]
    InconsistentOrientation {
        /// The edge's vertices.
        edge: (u32, u32),
        /// One triangle.
        triangle_a: u32,
        /// The other.
        triangle_b: u32,
        /// Number of inconsistent edges in the mesh.
        count: usize,
    },
    /// Several fans of triangles meet at one vertex (a "bow tie").
    #[error(
        "vertex {vertex} joins {fans} separate fans of triangles ({count} non-manifold vertices in all)"
    )]
    NonManifoldVertex {
        /// The vertex.
        vertex: u32,
        /// Number of fans meeting there.
        fans: u32,
        /// Number of non-manifold vertices in the mesh.
        count: usize,
    },
    /// A closed mesh was required, but an edge has a single triangle.
    #[error(
        "edge {edge:?} of triangle {triangle} is an open boundary, but a closed mesh is required ({count} boundary edges in all)"
    )]
    OpenBoundary {
        /// The edge's vertices, as its triangle runs it.
        edge: (u32, u32),
        /// Its one triangle.
        triangle: u32,
        /// Number of boundary edges in the mesh.
        count: usize,
    },
}

/// Minimal union-find with path halving.
struct UnionFind(Vec<u32>);

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind((0..n as u32).collect())
    }
    fn find(&mut self, mut x: u32) -> u32 {
        while self.0[x as usize] != x {
            let parent = self.0[self.0[x as usize] as usize];
            self.0[x as usize] = parent;
            x = parent;
        }
        x
    }
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            // Keep the smaller index as root so components come out in first-triangle order.
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.0[hi as usize] = lo;
        }
    }
}

/// Start and end vertex of half-edge `h`.
#[inline]
fn half_edge_vertices(triangles: &[[u32; 3]], h: u32) -> [u32; 2] {
    let (t, k) = ((h / 3) as usize, (h % 3) as usize);
    [triangles[t][k], triangles[t][(k + 1) % 3]]
}

impl Topology {
    /// Builds the half-edge structure and analyses the mesh (see the module doc). Fails only
    /// when the mesh has out-of-range indices, non-finite positions or no triangles.
    pub fn new(mesh: &Mesh) -> Result<Topology, MeshDataError> {
        mesh.check()?;
        let tris = &mesh.triangles;
        let nt = tris.len();
        let nv = mesh.positions.len();

        let mut degenerate_triangles = Vec::new();
        let mut index_degenerate = vec![false; nt];
        for (t, &[a, b, c]) in tris.iter().enumerate() {
            if a == b || b == c || c == a {
                index_degenerate[t] = true;
                degenerate_triangles.push(t as u32);
            } else if mesh.triangle_normal_f64(t) == glam::DVec3::ZERO {
                degenerate_triangles.push(t as u32);
            }
        }

        // Group half-edges by undirected vertex pair.
        let mut keyed: Vec<(u64, u32)> = Vec::with_capacity(3 * nt);
        for (t, _) in index_degenerate
            .iter()
            .enumerate()
            .filter(|(_, bad)| !**bad)
        {
            for k in 0..3 {
                let h = (3 * t + k) as u32;
                let [u, v] = half_edge_vertices(tris, h);
                let key = ((u.min(v) as u64) << 32) | u.max(v) as u64;
                keyed.push((key, h));
            }
        }
        keyed.sort_unstable();

        let mut twin = vec![NO_TWIN; 3 * nt];
        let mut edges = Vec::with_capacity(keyed.len() / 2 + 1);
        let mut boundary_half_edges = Vec::new();
        let mut non_manifold_edges = Vec::new();
        let mut inconsistent_edges = Vec::new();
        let mut start = 0;
        while start < keyed.len() {
            let mut end = start + 1;
            while end < keyed.len() && keyed[end].0 == keyed[start].0 {
                end += 1;
            }
            let group = &keyed[start..end];
            let first = group[0].1;
            let kind = match group.len() {
                1 => {
                    boundary_half_edges.push(first);
                    EdgeKind::Boundary
                }
                2 => {
                    let (h0, h1) = (group[0].1, group[1].1);
                    let [a0, _] = half_edge_vertices(tris, h0);
                    let [a1, _] = half_edge_vertices(tris, h1);
                    if a0 != a1 {
                        twin[h0 as usize] = h1;
                        twin[h1 as usize] = h0;
                        EdgeKind::Manifold
                    } else {
                        inconsistent_edges.push(edges.len() as u32);
                        EdgeKind::Inconsistent
                    }
                }
                _ => {
                    non_manifold_edges.push(edges.len() as u32);
                    EdgeKind::NonManifold
                }
            };
            edges.push(Edge {
                vertices: half_edge_vertices(tris, first),
                half_edge: first,
                uses: group.len() as u32,
                kind,
            });
            start = end;
        }

        // Fans around each vertex: union the corners of two triangles that share an edge with
        // exactly two uses (manifold or inconsistent), at both of the edge's vertices.
        let corner_of = |t: u32, v: u32| -> u32 {
            let k = tris[t as usize].iter().position(|&x| x == v).unwrap_or(0);
            3 * t + k as u32
        };
        let mut fans = UnionFind::new(3 * nt);
        for e in &edges {
            if e.uses != 2 {
                continue;
            }
            let i = keyed.partition_point(|&(k, _)| {
                k < ((e.vertices[0].min(e.vertices[1]) as u64) << 32
                    | e.vertices[0].max(e.vertices[1]) as u64)
            });
            let (t0, t1) = (keyed[i].1 / 3, keyed[i + 1].1 / 3);
            for v in e.vertices {
                fans.union(corner_of(t0, v), corner_of(t1, v));
            }
        }
        let mut fan_roots: Vec<(u32, u32)> = Vec::with_capacity(3 * nt); // (vertex, root corner)
        let mut referenced = vec![false; nv];
        for (t, tri) in tris.iter().enumerate() {
            for (k, &v) in tri.iter().enumerate() {
                referenced[v as usize] = true;
                if !index_degenerate[t] {
                    fan_roots.push((v, fans.find((3 * t + k) as u32)));
                }
            }
        }
        fan_roots.sort_unstable();
        fan_roots.dedup();
        let mut non_manifold_vertices = Vec::new();
        let mut fan_count = vec![0u32; nv];
        for &(v, _) in &fan_roots {
            fan_count[v as usize] += 1;
        }
        for (v, &n) in fan_count.iter().enumerate() {
            if n > 1 {
                non_manifold_vertices.push(v as u32);
            }
        }
        let unreferenced_vertices = referenced.iter().filter(|&&r| !r).count() as u32;

        // Components: triangles that share a vertex.
        let mut by_vertex = UnionFind::new(nt);
        let mut first_triangle = vec![NO_TWIN; nv];
        for (t, tri) in tris.iter().enumerate() {
            for &v in tri {
                let f = &mut first_triangle[v as usize];
                if *f == NO_TWIN {
                    *f = t as u32;
                } else {
                    by_vertex.union(*f, t as u32);
                }
            }
        }
        let mut root_component = vec![NO_TWIN; nt];
        let mut triangle_component = vec![0u32; nt];
        let mut components: Vec<Component> = Vec::new();
        for (t, component) in triangle_component.iter_mut().enumerate() {
            let root = by_vertex.find(t as u32) as usize;
            if root_component[root] == NO_TWIN {
                root_component[root] = components.len() as u32;
                components.push(Component {
                    triangles: 0,
                    vertices: 0,
                    edges: 0,
                    boundary_edges: 0,
                    boundary_loops: 0,
                    non_manifold_edges: 0,
                    euler_characteristic: 0,
                    genus: None,
                    closed: false,
                });
            }
            *component = root_component[root];
            components[root_component[root] as usize].triangles += 1;
        }
        for &t in &first_triangle {
            if t != NO_TWIN {
                components[triangle_component[t as usize] as usize].vertices += 1;
            }
        }
        let mut broken = vec![false; components.len()];
        for e in &edges {
            let c = triangle_component[(e.half_edge / 3) as usize] as usize;
            components[c].edges += 1;
            match e.kind {
                EdgeKind::Boundary => components[c].boundary_edges += 1,
                EdgeKind::NonManifold => {
                    components[c].non_manifold_edges += 1;
                    broken[c] = true;
                }
                EdgeKind::Inconsistent => broken[c] = true,
                EdgeKind::Manifold => {}
            }
        }
        // A repeated index breaks the surface; a zero-area triangle with three distinct
        // vertices is topologically sound (validation reports it separately).
        for (t, &bad) in index_degenerate.iter().enumerate() {
            if bad {
                broken[triangle_component[t] as usize] = true;
            }
        }
        for &v in &non_manifold_vertices {
            broken[triangle_component[first_triangle[v as usize] as usize] as usize] = true;
        }

        // Boundary loops: follow boundary half-edges head to tail.
        let mut out_start: Vec<u32> = vec![NO_TWIN; nv];
        let mut out_next: Vec<u32> = vec![NO_TWIN; boundary_half_edges.len()];
        for (i, &h) in boundary_half_edges.iter().enumerate() {
            let [u, _] = half_edge_vertices(tris, h);
            out_next[i] = out_start[u as usize];
            out_start[u as usize] = i as u32;
        }
        let mut used = vec![false; boundary_half_edges.len()];
        for i in 0..boundary_half_edges.len() {
            if used[i] {
                continue;
            }
            let c = triangle_component[(boundary_half_edges[i] / 3) as usize] as usize;
            let origin = half_edge_vertices(tris, boundary_half_edges[i])[0];
            let mut current = i;
            let mut closes = false;
            loop {
                used[current] = true;
                let [_, head] = half_edge_vertices(tris, boundary_half_edges[current]);
                if head == origin {
                    closes = true;
                    break;
                }
                // Take an unused boundary half-edge leaving `head`.
                let mut j = out_start[head as usize];
                while j != NO_TWIN && used[j as usize] {
                    j = out_next[j as usize];
                }
                if j == NO_TWIN {
                    break;
                }
                current = j as usize;
            }
            if closes {
                components[c].boundary_loops += 1;
            } else {
                broken[c] = true;
            }
        }

        for (c, comp) in components.iter_mut().enumerate() {
            comp.euler_characteristic =
                comp.vertices as i64 - comp.edges as i64 + comp.triangles as i64;
            let twice_genus = 2 - comp.euler_characteristic - comp.boundary_loops as i64;
            comp.genus = if !broken[c] && twice_genus >= 0 && twice_genus % 2 == 0 {
                Some((twice_genus / 2) as u32)
            } else {
                None
            };
            comp.closed = !broken[c] && comp.boundary_edges == 0;
        }

        Ok(Topology {
            vertex_count: nv as u32,
            triangle_count: nt as u32,
            twin,
            edges,
            boundary_half_edges,
            non_manifold_edges,
            inconsistent_edges,
            degenerate_triangles,
            non_manifold_vertices,
            unreferenced_vertices,
            triangle_component,
            components,
        })
    }

    /// True when every component is closed (see [`Component::closed`]).
    pub fn is_closed(&self) -> bool {
        self.components.iter().all(|c| c.closed)
    }

    /// The triangles using the undirected edge `edges[e]`.
    pub fn edge_triangles(&self, mesh: &Mesh, e: u32) -> Vec<u32> {
        let [u, v] = self.edges[e as usize].vertices;
        (0..mesh.triangles.len() as u32)
            .filter(|&t| {
                let tri = mesh.triangles[t as usize];
                tri.contains(&u) && tri.contains(&v)
            })
            .collect()
    }

    /// Checks what a shadow caster needs: no degenerate triangle, every edge shared by at most
    /// two triangles, consistent winding across every shared edge; with `require_closed`, also
    /// no open boundary. Returns the first problem, in this order: degenerate triangle,
    /// non-manifold edge, inconsistent orientation, open boundary. Vertices where separate fans
    /// meet are allowed (silhouettes are built from edges); see
    /// [`Topology::check_manifold_vertices`] for the strict test. `mesh` must be the mesh this
    /// topology was built from.
    pub fn validate(&self, mesh: &Mesh, require_closed: bool) -> Result<(), TopologyError> {
        if let Some(&t) = self.degenerate_triangles.first() {
            return Err(TopologyError::DegenerateTriangle {
                triangle: t,
                vertices: mesh.triangles[t as usize],
                count: self.degenerate_triangles.len(),
            });
        }
        if let Some(&e) = self.non_manifold_edges.first() {
            let [u, v] = self.edges[e as usize].vertices;
            return Err(TopologyError::NonManifoldEdge {
                edge: (u, v),
                triangles: self.edge_triangles(mesh, e),
                count: self.non_manifold_edges.len(),
            });
        }
        if let Some(&e) = self.inconsistent_edges.first() {
            let [u, v] = self.edges[e as usize].vertices;
            let triangles = self.edge_triangles(mesh, e);
            return Err(TopologyError::InconsistentOrientation {
                edge: (u, v),
                triangle_a: triangles[0],
                triangle_b: triangles[triangles.len() - 1],
                count: self.inconsistent_edges.len(),
            });
        }
        if require_closed && let Some(&h) = self.boundary_half_edges.first() {
            let [u, v] = half_edge_vertices(&mesh.triangles, h);
            return Err(TopologyError::OpenBoundary {
                edge: (u, v),
                triangle: h / 3,
                count: self.boundary_half_edges.len(),
            });
        }
        Ok(())
    }

    /// The strict 2-manifold vertex test: fails with [`TopologyError::NonManifoldVertex`] on
    /// the first vertex where more than one fan of triangles meets.
    pub fn check_manifold_vertices(&self, mesh: &Mesh) -> Result<(), TopologyError> {
        if let Some(&v) = self.non_manifold_vertices.first() {
            return Err(TopologyError::NonManifoldVertex {
                vertex: v,
                fans: self.fans_at(mesh, v),
                count: self.non_manifold_vertices.len(),
            });
        }
        Ok(())
    }

    /// Number of edge-connected fans of triangles around vertex `v`.
    fn fans_at(&self, mesh: &Mesh, v: u32) -> u32 {
        let corners: Vec<u32> = (0..mesh.triangles.len() as u32)
            .filter(|&t| mesh.triangles[t as usize].contains(&v))
            .collect();
        let mut uf = UnionFind::new(corners.len());
        for (i, &t) in corners.iter().enumerate() {
            let tri = mesh.triangles[t as usize];
            for k in 0..3u32 {
                let tw = self.twin[(3 * t + k) as usize];
                let incident = tri[k as usize] == v || tri[((k + 1) % 3) as usize] == v;
                if tw == NO_TWIN || !incident {
                    continue;
                }
                if let Some(j) = corners.iter().position(|&c| c == tw / 3) {
                    uf.union(i as u32, j as u32);
                }
            }
        }
        let mut roots: Vec<u32> = (0..corners.len() as u32).map(|i| uf.find(i)).collect();
        roots.sort_unstable();
        roots.dedup();
        roots.len() as u32
    }

    /// Start and end vertex of half-edge `h` of `mesh`.
    pub fn half_edge_vertices(mesh: &Mesh, h: u32) -> [u32; 2] {
        half_edge_vertices(&mesh.triangles, h)
    }
}
