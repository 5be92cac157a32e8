//! Tiny meshes drawn in ASCII, with their exact adjacency, silhouettes and loops.

use geometry::{
    Caster, EdgeKind, Mesh, NO_TWIN, SilhouetteEdge, Topology, TopologyError, shadow_planes,
};
use glam::{DVec3, Mat4, Vec3};

/// The unit corner tetrahedron, outward counter-clockwise faces:
///
/// ```text
///        3 (0,0,1)
///        |\
///        | \          t0 = [0 2 1]  z = 0 face, normal −Z
///        |  \         t1 = [0 1 3]  y = 0 face, normal −Y
///        0---2 (0,1,0) t2 = [0 3 2]  x = 0 face, normal −X
///       /             t3 = [1 2 3]  slanted face, normal (1,1,1)
///      1 (1,0,0)
/// ```
fn tetrahedron() -> Mesh {
    Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    }
}

/// A unit square of two triangles in z = 0, normal +Z, open along its four sides:
///
/// ```text
///   3 ---- 2
///   |    / |     t0 = [0 1 2]
///   |  /   |     t1 = [0 2 3]
///   0 ---- 1
/// ```
fn square() -> Mesh {
    Mesh {
        positions: vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

#[test]
fn tetrahedron_adjacency_is_exact() {
    let mesh = tetrahedron();
    let topo = Topology::new(&mesh).unwrap();
    // Half-edge 3t + k runs triangle t's corner k → k+1:
    //  t0: h0 0→2, h1 2→1, h2 1→0    t1: h3 0→1, h4 1→3,  h5 3→0
    //  t2: h6 0→3, h7 3→2, h8 2→0    t3: h9 1→2, h10 2→3, h11 3→1
    assert_eq!(topo.twin, vec![8, 9, 3, 2, 11, 6, 5, 10, 0, 1, 7, 4]);
    assert_eq!(topo.edges.len(), 6);
    assert!(topo.edges.iter().all(|e| e.kind == EdgeKind::Manifold));
    assert!(topo.boundary_half_edges.is_empty());
    assert_eq!(topo.components.len(), 1);
    let c = &topo.components[0];
    assert_eq!((c.vertices, c.edges, c.triangles), (4, 6, 4));
    assert_eq!(c.euler_characteristic, 2);
    assert_eq!(c.genus, Some(0));
    assert!(c.closed && topo.is_closed());
    topo.validate(&mesh, true).unwrap();
}

#[test]
fn tetrahedron_silhouette_for_one_and_two_facing_triangles() {
    let mesh = tetrahedron();
    let caster = Caster::new_closed(&mesh, Mat4::IDENTITY).unwrap();

    // Light far along (1,1,1): only t3 faces it; the silhouette is t3's boundary.
    let s = caster.silhouette(DVec3::splat(2.0));
    assert_eq!(s.facing, vec![false, false, false, true]);
    let mut edges: Vec<[u32; 2]> = s.edges.iter().map(|e| e.vertices).collect();
    edges.sort();
    assert_eq!(edges, vec![[1, 2], [2, 3], [3, 1]]);
    assert_eq!(s.loops().len(), 1);
    assert!(s.loops()[0].closed);
    assert_eq!(s.loops()[0].edges.len(), 3);

    // Light at (2,2,−1): t0 (normal −Z) and t3 face it. The silhouette is the boundary of
    // {t0, t3}, i.e. the loop 0 → 2 → 3 → 1 → 0 (edge 1–2 between them is not in it).
    let s = caster.silhouette(DVec3::new(2.0, 2.0, -1.0));
    assert_eq!(s.facing, vec![true, false, false, true]);
    // Edges come in the topology's sorted order: (0,1) (0,2) (1,3) (2,3).
    assert_eq!(
        s.edges,
        vec![
            SilhouetteEdge {
                vertices: [1, 0],
                front_triangle: 0,
                back_triangle: 1
            },
            SilhouetteEdge {
                vertices: [0, 2],
                front_triangle: 0,
                back_triangle: 2
            },
            SilhouetteEdge {
                vertices: [3, 1],
                front_triangle: 3,
                back_triangle: 1
            },
            SilhouetteEdge {
                vertices: [2, 3],
                front_triangle: 3,
                back_triangle: 2
            },
        ]
    );
    assert_eq!(s.loops().len(), 1);
    assert_eq!(s.loops()[0].edges, vec![0, 1, 3, 2]);
    assert!(s.loops()[0].closed);

    // Each plane's normal points away from its front triangle's third corner (the shadowed
    // side holds the triangle).
    let mut planes = Vec::new();
    shadow_planes(&caster, &s, 7, &mut planes);
    assert_eq!(planes.len(), 4);
    for (p, e) in planes.iter().zip(&s.edges) {
        let tri = mesh.triangles[e.front_triangle as usize];
        let third = *tri.iter().find(|v| !e.vertices.contains(v)).unwrap();
        let c = mesh.positions[third as usize].as_dvec3();
        assert!(p.normal.dot(c - sp(p)) < 0.0);
        assert_eq!(p.caster, 7);
        assert!((p.normal.length() - 1.0).abs() < 1e-12); // unit up to f64 rounding
    }
}

#[test]
fn mirrored_caster_keeps_orientation() {
    // Mirroring x keeps every geometric relation; the silhouette must be the mirror image
    // with the same orientation rule (normal away from the front triangle).
    let mesh = tetrahedron();
    let mirror = Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    let caster = Caster::new_closed(&mesh, mirror).unwrap();
    let light = DVec3::new(-2.0, 2.0, -1.0);
    let s = caster.silhouette(light);
    assert_eq!(s.facing, vec![true, false, false, true]);
    let mut planes = Vec::new();
    shadow_planes(&caster, &s, 0, &mut planes);
    let world = caster.world_mesh();
    for (p, e) in planes.iter().zip(&s.edges) {
        let tri = world.triangles[e.front_triangle as usize];
        // World winding: the front triangle runs the edge a → b.
        let k = tri.iter().position(|&v| v == e.vertices[0]).unwrap();
        assert_eq!(tri[(k + 1) % 3], e.vertices[1]);
        let third = tri[(k + 2) % 3];
        assert!(
            p.normal
                .dot(world.positions[third as usize].as_dvec3() - light)
                < 0.0
        );
    }
    assert!(s.loops().iter().all(|l| l.closed));
}

#[test]
fn open_square_boundary_rule() {
    let mesh = square();
    let topo = Topology::new(&mesh).unwrap();
    // Only the diagonal 0–2 is shared: h2 (t0, 2→0) and h3 (t1, 0→2).
    assert_eq!(topo.twin, vec![NO_TWIN, NO_TWIN, 3, 2, NO_TWIN, NO_TWIN]);
    assert_eq!(topo.boundary_half_edges.len(), 4);
    let c = &topo.components[0];
    assert_eq!((c.boundary_edges, c.boundary_loops), (4, 1));
    assert_eq!(c.euler_characteristic, 1);
    assert_eq!(c.genus, Some(0)); // a disc
    assert!(!c.closed);
    assert!(matches!(
        topo.validate(&mesh, true),
        Err(TopologyError::OpenBoundary { count: 4, .. })
    ));
    topo.validate(&mesh, false).unwrap();

    let caster = Caster::new(&mesh, Mat4::IDENTITY).unwrap();
    // Light above: both triangles face it, the four boundary edges are the silhouette, one
    // closed loop running counter-clockwise seen from above.
    let s = caster.silhouette(DVec3::new(0.3, 0.4, 2.0));
    let mut edges: Vec<[u32; 2]> = s.edges.iter().map(|e| e.vertices).collect();
    edges.sort();
    assert_eq!(edges, vec![[0, 1], [1, 2], [2, 3], [3, 0]]);
    assert!(s.edges.iter().all(|e| e.back_triangle == NO_TWIN));
    assert_eq!(s.loops().len(), 1);
    assert!(s.loops()[0].closed);
    // Light below sees only back faces: no silhouette, no shadow (the documented rule).
    let s = caster.silhouette(DVec3::new(0.3, 0.4, -2.0));
    assert!(s.edges.is_empty() && s.loops().is_empty());
}

#[test]
fn problems_are_named() {
    // Three triangles on the edge 0–1 (a "book" of three pages):
    //
    //        2   3   4
    //         \  |  /
    //          0---1  (all three use 0–1)
    let book = Mesh {
        positions: vec![
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(0.5, 1.0, 0.0),
            Vec3::new(0.5, 0.0, 1.0),
            Vec3::new(0.5, -1.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    };
    let topo = Topology::new(&book).unwrap();
    assert_eq!(topo.non_manifold_edges.len(), 1);
    assert_eq!(topo.components[0].genus, None);
    match topo.validate(&book, false) {
        Err(TopologyError::NonManifoldEdge {
            edge, triangles, ..
        }) => {
            assert_eq!(edge, (0, 1));
            assert_eq!(triangles, vec![0, 1, 2]);
        }
        other => panic!("expected a non-manifold edge, got {other:?}"),
    }

    // Two triangles running 0 → 1 the same way:
    //
    //   2
    //   | \
    //   0--1      t0 = [0 1 2], t1 = [0 1 3] (should be [1 0 3])
    //   | /
    //   3
    let flipped = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, -Vec3::Y],
        triangles: vec![[0, 1, 2], [0, 1, 3]],
    };
    let topo = Topology::new(&flipped).unwrap();
    assert_eq!(topo.inconsistent_edges.len(), 1);
    let err = topo.validate(&flipped, false).unwrap_err();
    assert_eq!(
        err,
        TopologyError::InconsistentOrientation {
            edge: (0, 1),
            triangle_a: 0,
            triangle_b: 1,
            count: 1
        }
    );
    assert!(err.to_string().contains("triangles 0 and 1"));

    // A triangle with a repeated index, and one with zero area.
    let degenerate = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(2.0, 0.0, 0.0)],
        triangles: vec![[0, 1, 2], [0, 0, 1], [0, 1, 3]],
    };
    let topo = Topology::new(&degenerate).unwrap();
    assert_eq!(topo.degenerate_triangles, vec![1, 2]);
    assert!(matches!(
        topo.validate(&degenerate, false),
        Err(TopologyError::DegenerateTriangle {
            triangle: 1,
            vertices: [0, 0, 1],
            count: 2
        })
    ));

    // A bow tie: two triangles touching only at vertex 0.
    //
    //   1         3
    //   | \     / |
    //   |   0     |
    //   | /     \ |
    //   2         4
    let bow_tie = Mesh {
        positions: vec![
            Vec3::ZERO,
            Vec3::new(-1.0, 1.0, 0.0),
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 4, 3]],
    };
    let topo = Topology::new(&bow_tie).unwrap();
    assert_eq!(topo.non_manifold_vertices, vec![0]);
    assert_eq!(topo.components.len(), 1); // connected through the shared vertex
    assert_eq!(topo.components[0].genus, None);
    assert!(matches!(
        topo.check_manifold_vertices(&bow_tie),
        Err(TopologyError::NonManifoldVertex {
            vertex: 0,
            fans: 2,
            ..
        })
    ));
    // Silhouettes are built from edges, so a bow tie still makes a valid caster.
    let caster = Caster::new(&bow_tie, Mat4::IDENTITY).unwrap();
    let s = caster.silhouette(DVec3::new(0.0, 0.0, 1.0));
    assert_eq!(s.edges.len(), 6);
    assert!(s.loops().iter().all(|l| l.closed));

    // Out-of-range index is a data error, not a panic.
    let bad = Mesh {
        positions: vec![Vec3::ZERO],
        triangles: vec![[0, 1, 2]],
    };
    assert!(Topology::new(&bad).is_err());
    assert!(Caster::new(&bad, Mat4::IDENTITY).is_err());
}

#[test]
fn uv_sphere_on_axis_has_one_loop_of_segments_edges() {
    // The paper's Fig. 7: a 32-edge silhouette. A light on the axis sees one latitude circle.
    for (segments, rings) in [(32, 16), (32, 15), (12, 7)] {
        let mesh = geometry::primitives::uv_sphere(1.0, segments, rings).unwrap();
        let caster = Caster::new_closed(&mesh, Mat4::IDENTITY).unwrap();
        for z in [1.5, 3.0, 40.0, -2.5] {
            let s = caster.silhouette(DVec3::new(0.0, 0.0, z));
            assert_eq!(
                s.edges.len(),
                segments as usize,
                "s={segments} k={rings} z={z}"
            );
            assert_eq!(s.loops().len(), 1);
            assert!(s.loops()[0].closed);
        }
    }
}

/// The point light of a shadow plane (these tests use point lights only).
fn sp(p: impl std::borrow::Borrow<geometry::ShadowPlane>) -> glam::DVec3 {
    p.borrow().light.point().expect("a point light")
}
