//! Silhouettes and shadow volumes on real and procedural meshes, against BVH shadow rays.
//!
//! **Counting rule.** A caster's shadow volume is bounded by its shadow planes, its front cap
//! (light-facing triangles) and its back cap (the same triangles projected to infinity). The
//! number of shadow volumes holding a point X is the winding number of the volume boundary
//! about X: cast a ray from X in a random direction D (not toward the light: a ray through S
//! would lie along every plane and test none of them) and add +1 for every boundary crossing
//! that leaves a volume (along the plane or cap normal, which points out of the volume), −1
//! for every crossing that enters, and +1 for every back-cap triangle whose cone from S holds
//! D (the ray leaves through the back cap at infinity). X is in shadow when the sum is > 0.
//! The truth is a BVH shadow ray from X to the light.
//!
//! Meshes are rescaled to fit [−1, 1]³ so that one absolute tolerance fits all.

mod common;
use common::plane_crossings;
use geometry::shadow::{direction_in_cone, triangle_crossing};
use geometry::{
    Caster, Mesh, ShadowPlane, Topology, TopologyError, TriangleBvh, primitives, shadow_planes,
};
use glam::{DVec3, Mat4, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// A mismatch is only forgiven for a point this close to a shadow plane or a mesh triangle:
/// there the f32 positions (ulp ≈ 6e−8 at unit scale) and the f32 BVH traversal can put the
/// point on either side, and the random-ray count and the shadow ray may legitimately differ.
const NEAR: f64 = 1e-5;

fn asset(name: &str) -> Mesh {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name);
    geometry::load_obj(&path).unwrap()
}

/// The mesh moved and scaled to fit [−1, 1]³.
fn normalized(mesh: &Mesh) -> Mesh {
    let b = mesh.bounds();
    let scale = 1.0 / b.half_extents().max_element();
    mesh.transformed(&(Mat4::from_scale(Vec3::splat(scale)) * Mat4::from_translation(-b.center())))
}

fn closed_meshes() -> Vec<(&'static str, Mesh)> {
    vec![
        ("bunny", normalized(&asset("bunny.obj"))),
        ("nut", normalized(&asset("nut.obj"))),
        ("ant", normalized(&asset("ant.obj"))),
        ("uv_sphere", primitives::uv_sphere(1.0, 32, 16).unwrap()),
        (
            "cuboid",
            primitives::cuboid(Vec3::new(1.0, 0.6, 0.3)).unwrap(),
        ),
        ("slab", primitives::slab(2.0, 1.5, 0.05).unwrap()),
        ("cylinder", primitives::cylinder(0.5, 1.0, 24).unwrap()),
        (
            "pen",
            normalized(&primitives::pen(0.2, 1.5, 0.4, 16).unwrap()),
        ),
        ("torus", primitives::torus(0.7, 0.3, 32, 16).unwrap()),
    ]
}

fn random_unit(rng: &mut Pcg64) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let l = v.length();
        if l > 1e-3 && l <= 1.0 {
            return v / l;
        }
    }
}

fn random_light(rng: &mut Pcg64) -> DVec3 {
    random_unit(rng) * rng.random_range(1.8..6.0)
}

#[test]
fn silhouettes_of_closed_meshes_for_random_lights() {
    let mut rng = Pcg64::seed_from_u64(7);
    for (name, mesh) in closed_meshes() {
        let topo = Topology::new(&mesh).unwrap();
        assert!(topo.is_closed(), "{name} should be closed");
        let caster = Caster::new_closed(&mesh, Mat4::IDENTITY).unwrap();
        // Edge → its two triangles, from the half-edge twins (independent of the caster).
        let mut edge_tris = std::collections::HashMap::new();
        for h in 0..topo.twin.len() as u32 {
            let [u, v] = Topology::half_edge_vertices(&mesh, h);
            edge_tris.insert((u, v), (h / 3, topo.twin[h as usize] / 3));
        }
        for _ in 0..200 {
            let light = random_light(&mut rng);
            let s = caster.silhouette(light);
            // Facing recomputed from the corners, not from the caster's plane table.
            let facing = |t: u32| {
                let a = mesh.corners(t as usize)[0].as_dvec3();
                mesh.triangle_normal_f64(t as usize).dot(light - a) > 0.0
            };
            let mut expected = 0;
            for (&(u, v), &(t0, t1)) in &edge_tris {
                if u < v && facing(t0) != facing(t1) {
                    expected += 1;
                }
            }
            assert_eq!(s.edges.len(), expected, "{name}: silhouette edge count");
            assert!(
                expected >= 3,
                "{name}: a closed mesh always has a silhouette"
            );
            for e in &s.edges {
                let [a, b] = e.vertices;
                let (t_ab, t_ba) = (edge_tris[&(a, b)].0, edge_tris[&(b, a)].0);
                // Exactly one light-facing neighbour, and it runs the edge a → b.
                assert!(facing(t_ab) && !facing(t_ba), "{name}: edge {a}→{b}");
                assert_eq!(e.front_triangle, t_ab);
                assert_eq!(e.back_triangle, t_ba);
            }
            let mut seen = vec![0u32; s.edges.len()];
            for l in &s.loops() {
                assert!(l.closed, "{name}: open loop on a closed mesh");
                for (i, &e) in l.edges.iter().enumerate() {
                    seen[e as usize] += 1;
                    let next = l.edges[(i + 1) % l.edges.len()];
                    assert_eq!(
                        s.edges[e as usize].vertices[1],
                        s.edges[next as usize].vertices[0]
                    );
                }
            }
            assert!(
                seen.iter().all(|&n| n == 1),
                "{name}: every edge in one loop"
            );
        }
    }
}

/// Distance from `x` to the triangle (a, b, c).
fn distance_to_triangle(x: DVec3, [a, b, c]: [DVec3; 3]) -> f64 {
    let n = (b - a).cross(c - a);
    let inside = [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(p, q)| (q - p).cross(x - p).dot(n) >= 0.0);
    if inside && n != DVec3::ZERO {
        return (x - a).dot(n).abs() / n.length();
    }
    [(a, b), (b, c), (c, a)]
        .iter()
        .map(|&(p, q)| distance_to_segment(x, p, q, false))
        .fold(f64::INFINITY, f64::min)
}

/// Distance from `x` to the segment p q, or to the ray from p through q when `ray`.
fn distance_to_segment(x: DVec3, p: DVec3, q: DVec3, ray: bool) -> f64 {
    let d = q - p;
    let mut k = (x - p).dot(d) / d.length_squared();
    k = if ray { k.max(0.0) } else { k.clamp(0.0, 1.0) };
    (x - (p + k * d)).length()
}

/// Distance from `x` to the semi-infinite quad of a shadow plane.
fn distance_to_plane(x: DVec3, p: &ShadowPlane) -> f64 {
    let (u, v) = (p.a - sp(p), p.b - sp(p));
    let n = u.cross(v);
    let w = x - sp(p);
    let y = w - w.dot(n) / n.length_squared() * n;
    let beta = u.cross(y).dot(n) / n.length_squared();
    let alpha = y.cross(v).dot(n) / n.length_squared();
    if alpha >= 0.0 && beta >= 0.0 && alpha + beta >= 1.0 {
        return w.dot(p.normal).abs();
    }
    distance_to_segment(x, p.a, p.b, false)
        .min(distance_to_segment(x, p.a, p.a + u, true))
        .min(distance_to_segment(x, p.b, p.b + v, true))
}

/// One light's shadow volumes over several casters.
struct Volumes {
    light: DVec3,
    planes: Vec<ShadowPlane>,
    front: Vec<[DVec3; 3]>,
    triangles: Vec<[DVec3; 3]>,
}

impl Volumes {
    fn new(casters: &[Caster], light: DVec3) -> Volumes {
        let mut planes = Vec::new();
        let mut front = Vec::new();
        let mut triangles = Vec::new();
        for (id, caster) in casters.iter().enumerate() {
            let s = caster.silhouette(light);
            shadow_planes(caster, &s, id as u32, &mut planes);
            let world = caster.world_mesh();
            for t in 0..world.triangles.len() {
                let tri = world.corners(t).map(|p| p.as_dvec3());
                triangles.push(tri);
                if s.facing[t] {
                    front.push(tri);
                }
            }
        }
        Volumes {
            light,
            planes,
            front,
            triangles,
        }
    }

    /// Winding number of the shadow-volume boundary about x (see the module doc).
    fn count(&self, x: DVec3, d: DVec3) -> i32 {
        let mut w = 0;
        for p in &self.planes {
            if let Some((t, entering)) = geometry::shadow::crossing(p, x, d)
                && t > 0.0
            {
                w += if entering { -1 } else { 1 };
            }
        }
        for &tri in &self.front {
            if let Some((t, along_normal)) = triangle_crossing(self.light, tri, x, d)
                && t > 0.0
            {
                w += if along_normal { 1 } else { -1 };
            }
            if direction_in_cone(self.light, tri, d) {
                w += 1;
            }
        }
        w
    }

    /// Distance from x to the nearest shadow plane or triangle.
    fn clearance(&self, x: DVec3) -> f64 {
        let planes = self
            .planes
            .iter()
            .map(|p| distance_to_plane(x, p))
            .fold(f64::INFINITY, f64::min);
        let tris = self
            .triangles
            .iter()
            .map(|&t| distance_to_triangle(x, t))
            .fold(f64::INFINITY, f64::min);
        planes.min(tris)
    }
}

/// Points around a world mesh: uniform in a box, behind the mesh from the light (where the
/// shadow boundary is), and just off the surface.
fn sample_point(rng: &mut Pcg64, mesh: &Mesh, light: DVec3) -> DVec3 {
    let t = rng.random_range(0..mesh.triangles.len());
    let [a, b, c] = mesh.corners(t).map(|p| p.as_dvec3());
    let (r1, r2): (f64, f64) = (rng.random(), rng.random());
    let s = r1.sqrt();
    let on_surface = a * (1.0 - s) + b * (s * (1.0 - r2)) + c * (s * r2);
    match rng.random_range(0..3) {
        0 => DVec3::new(
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
        ),
        1 => {
            light
                + (on_surface - light) * rng.random_range(1.0..3.0)
                + 0.05 * random_unit(rng) * rng.random::<f64>()
        }
        _ => on_surface + 0.03 * random_unit(rng) * rng.random::<f64>(),
    }
}

struct Tally {
    points: usize,
    shadowed: usize,
    mismatches: usize,
}

/// Classifies `n` points per light by shadow volume and by shadow ray; panics on a mismatch
/// farther than `NEAR` from every plane and triangle. `truth(x)` is the shadow-ray answer.
fn check(
    label: &str,
    volumes: &Volumes,
    world: &Mesh,
    n: usize,
    rng: &mut Pcg64,
    truth: impl Fn(DVec3) -> bool,
    tally: &mut Tally,
) {
    for _ in 0..n {
        let x = sample_point(rng, world, volumes.light);
        let d = random_unit(rng);
        let by_volume = volumes.count(x, d) > 0;
        let by_ray = truth(x);
        tally.points += 1;
        tally.shadowed += by_ray as usize;
        if by_volume != by_ray {
            let clearance = volumes.clearance(x);
            println!(
                "{label}: mismatch at {x:?} (light {:?}): volume says {by_volume}, ray says {by_ray}, {clearance:.2e} from the nearest plane or triangle",
                volumes.light
            );
            assert!(
                clearance < NEAR,
                "{label}: mismatch {clearance:e} away from every plane and triangle"
            );
            tally.mismatches += 1;
        }
    }
}

fn report(label: &str, tally: &Tally) {
    println!(
        "{label}: {} points, {} shadowed by the ray test, {} mismatches (all within {NEAR:e} of a plane or triangle)",
        tally.points, tally.shadowed, tally.mismatches
    );
    assert!(
        tally.mismatches as f64 <= 1e-4 * tally.points as f64,
        "{label}: agreement below 99.99%"
    );
    // Both answers must be common, or the test would check nothing.
    assert!(
        tally.shadowed * 10 > tally.points,
        "{label}: too few shadowed points"
    );
    assert!((tally.points - tally.shadowed) * 10 > tally.points);
}

#[test]
fn shadow_volumes_match_shadow_rays_on_closed_meshes() {
    let mut rng = Pcg64::seed_from_u64(2024);
    let mut total = Tally {
        points: 0,
        shadowed: 0,
        mismatches: 0,
    };
    for (name, mesh) in closed_meshes() {
        let caster = Caster::new_closed(&mesh, Mat4::IDENTITY).unwrap();
        let bvh = TriangleBvh::new(caster.world_mesh()).unwrap();
        for _ in 0..24 {
            let light = random_light(&mut rng);
            let volumes = Volumes::new(std::slice::from_ref(&caster), light);
            check(
                name,
                &volumes,
                caster.world_mesh(),
                500,
                &mut rng,
                |x| bvh.any_hit(x, light - x, 0.0, 1.0),
                &mut total,
            );
        }
    }
    report("closed meshes", &total);
    assert!(total.points >= 100_000);
}

#[test]
fn overlapping_volumes_of_several_casters_and_the_view_ray_walk() {
    // Bunny, sphere and torus placed so that their shadows overlap ("shadow in shadow").
    let parts = [
        (normalized(&asset("bunny.obj")), Mat4::IDENTITY),
        (
            primitives::uv_sphere(0.5, 24, 12).unwrap(),
            Mat4::from_translation(Vec3::new(1.2, 0.3, 0.8)),
        ),
        (
            primitives::torus(0.6, 0.2, 24, 12).unwrap(),
            Mat4::from_rotation_x(0.7) * Mat4::from_translation(Vec3::new(-1.0, -0.5, 0.3)),
        ),
    ];
    let casters: Vec<Caster> = parts
        .iter()
        .map(|(m, x)| Caster::new_closed(m, *x).unwrap())
        .collect();
    let mut world = Mesh::default();
    for c in &casters {
        world.append(c.world_mesh());
    }
    let bvh = TriangleBvh::new(&world).unwrap();
    let mut rng = Pcg64::seed_from_u64(99);
    let mut tally = Tally {
        points: 0,
        shadowed: 0,
        mismatches: 0,
    };
    let mut walk_checked = 0;
    let mut crossings = Vec::new();
    for _ in 0..20 {
        let light = random_light(&mut rng) * 1.3;
        let volumes = Volumes::new(&casters, light);
        check(
            "three casters",
            &volumes,
            &world,
            1000,
            &mut rng,
            |x| bvh.any_hit(x, light - x, 0.0, 1.0),
            &mut tally,
        );
        // The analytic renderer's walk: along a segment O → X that meets no surface, the
        // number of volumes holding the point changes by −1 at each crossing leaving shadow
        // and +1 at each entering one.
        let multiplicity = |x: DVec3| {
            let mut n = 0;
            bvh.all_hits(x, light - x, 0.0, 1.0, |_, _| n += 1);
            n
        };
        for _ in 0..500 {
            let o = sample_point(&mut rng, &world, light);
            let x = sample_point(&mut rng, &world, light);
            if bvh.any_hit(o, x - o, 0.0, 1.0) {
                continue;
            }
            plane_crossings(&volumes.planes, o, x - o, 0.0, 1.0, &mut crossings);
            assert!(
                crossings.windows(2).all(|w| w[0].t <= w[1].t),
                "sorted by t"
            );
            let delta: i32 = crossings
                .iter()
                .map(|c| if c.entering { 1 } else { -1 })
                .sum();
            // Multiplicity = front-facing triangles crossed toward the light: for closed casters
            // and a light outside them, ⌈crossings / 2⌉ (odd when the point is inside).
            let (mo, mx) = ((multiplicity(o) + 1) / 2, (multiplicity(x) + 1) / 2);
            if mx - mo != delta {
                let clearance = volumes.clearance(o).min(volumes.clearance(x));
                println!("walk mismatch O {o:?} X {x:?}: {clearance:.2e} from a plane or triangle");
                assert!(clearance < NEAR);
            }
            walk_checked += 1;
        }
    }
    report("three casters", &tally);
    assert!(walk_checked > 2000, "{walk_checked} walks");
}

/// Issue 12: a light inside the open teapot was drawn lit by the CPU and GPU renderers while
/// the reference is dark, with no note. `Caster::surrounds` finds it:
/// the teapot's winding number around a point in its body is near 1, outside near 0; closed
/// casters are left to `encloses`.
#[test]
fn an_open_caster_that_surrounds_the_light_is_found() {
    let mesh = normalized(&asset("teapot-open.obj"));
    let teapot = Caster::new(&mesh, Mat4::IDENTITY).unwrap();
    let b = teapot.bounds();
    let body = (b.min + b.max).as_dvec3() * 0.5;
    let w = teapot
        .surrounds(body)
        .expect("the body's centre is inside the teapot");
    // Not exactly 1: the lid opening lets some directions out, and the handle and spout pierce
    // the body (the teapot self-intersects), which adds a little.
    assert!(w > 0.8 && w < 1.2, "{w}");
    assert!(
        teapot
            .winding_number(body + DVec3::new(0.0, 10.0, 0.0))
            .abs()
            < 0.05
    );
    assert_eq!(teapot.surrounds(body + DVec3::new(0.0, 10.0, 0.0)), None);
    let sphere = primitives::uv_sphere(1.0, 16, 8).unwrap();
    let sphere = Caster::new(&sphere, Mat4::IDENTITY).unwrap();
    assert!((sphere.winding_number(DVec3::ZERO) - 1.0).abs() < 1e-9);
    assert_eq!(
        sphere.surrounds(DVec3::ZERO),
        None,
        "closed: encloses() says it"
    );
}

#[test]
fn open_teapot_behaves_as_documented() {
    let mesh = normalized(&asset("teapot-open.obj"));
    let topo = Topology::new(&mesh).unwrap();
    assert_eq!(topo.boundary_half_edges.len(), 96);
    // A use that needs a closed mesh is refused with the open-boundary error.
    match Caster::new_closed(&mesh, Mat4::IDENTITY) {
        Err(TopologyError::OpenBoundary { count, .. }) => assert_eq!(count, 96),
        other => panic!("expected OpenBoundary, got {other:?}"),
    }
    // As an open caster: the shadow is that of the light-facing triangles (module doc of
    // `silhouette`). Check exactly that, and count where it differs from the true shadow.
    let caster = Caster::new(&mesh, Mat4::IDENTITY).unwrap();
    let bvh = TriangleBvh::new(caster.world_mesh()).unwrap();
    let mut rng = Pcg64::seed_from_u64(5);
    let mut tally = Tally {
        points: 0,
        shadowed: 0,
        mismatches: 0,
    };
    let (mut truly_shadowed, mut missed) = (0usize, 0usize);
    for _ in 0..20 {
        let light = random_light(&mut rng);
        let s = caster.silhouette(light);
        assert!(
            s.loops().iter().all(|l| l.closed),
            "boundary of F always closes"
        );
        let volumes = Volumes::new(std::slice::from_ref(&caster), light);
        let facing = s.facing.clone();
        check(
            "teapot-open",
            &volumes,
            caster.world_mesh(),
            1000,
            &mut rng,
            |x| bvh.any_hit_filtered(x, light - x, 0.0, 1.0, |t| facing[t as usize]),
            &mut tally,
        );
        for _ in 0..1000 {
            let x = sample_point(&mut rng, caster.world_mesh(), light);
            let true_shadow = bvh.any_hit(x, light - x, 0.0, 1.0);
            let front_shadow = bvh.any_hit_filtered(x, light - x, 0.0, 1.0, |t| facing[t as usize]);
            truly_shadowed += true_shadow as usize;
            missed += (true_shadow && !front_shadow) as usize;
        }
    }
    report("teapot-open (front-facing rule)", &tally);
    println!(
        "teapot-open: of {truly_shadowed} truly shadowed points, {missed} are shadowed only by back-facing triangles (lit by the open-mesh rule)"
    );
    assert!(
        missed > 0,
        "the teapot's opening must show the documented limit"
    );
}

#[test]
fn open_cone_makes_a_spot_light() {
    // The paper's spot light: a point light inside an open cone (Biri et al. 2006, §6). The
    // light on the axis faces every triangle, so the rim is the silhouette, one closed loop,
    // and the volume is exactly the true shadow (every triangle faces the light).
    let segments = 32;
    let mesh = primitives::cone_open(0.5, 1.0, segments).unwrap();
    let caster = Caster::new(&mesh, Mat4::IDENTITY).unwrap();
    assert!(!caster.is_closed());
    assert_eq!(caster.boundary_edges(), segments as usize);
    let bvh = TriangleBvh::new(caster.world_mesh()).unwrap();
    let mut rng = Pcg64::seed_from_u64(31);
    let mut tally = Tally {
        points: 0,
        shadowed: 0,
        mismatches: 0,
    };
    for z in [0.02, 0.1, 0.4] {
        let light = DVec3::new(0.0, 0.0, z);
        let s = caster.silhouette(light);
        assert!(s.facing.iter().all(|&f| f));
        assert_eq!(s.edges.len(), segments as usize);
        assert_eq!(s.loops().len(), 1);
        assert!(s.loops()[0].closed);
        let volumes = Volumes::new(std::slice::from_ref(&caster), light);
        check(
            "cone_open",
            &volumes,
            caster.world_mesh(),
            4000,
            &mut rng,
            |x| bvh.any_hit(x, light - x, 0.0, 1.0),
            &mut tally,
        );
    }
    report("cone_open (spot light)", &tally);
}

/// A light inside a closed, outward-facing mesh sees no triangle's front: no silhouette, caps
/// or planes, so its front-face shadow volume is empty (`Caster::encloses`; the renderers use
/// the back faces' instead, next test). Outside the mesh, or with an open mesh, the test is false.
#[test]
fn a_closed_caster_encloses_only_lights_inside_it() {
    let sphere = primitives::uv_sphere(1.0, 16, 8).unwrap();
    let caster = Caster::new(&sphere, Mat4::from_translation(Vec3::new(2.0, 0.0, 0.0))).unwrap();
    let centre = DVec3::new(2.0, 0.0, 0.0);
    assert!(caster.encloses(centre));
    assert!(caster.encloses(centre + DVec3::new(0.3, -0.4, 0.2)));
    assert!(caster.silhouette(centre).edges.is_empty());
    assert!(!caster.encloses(DVec3::ZERO), "a light outside the sphere");
    assert!(
        !caster.encloses(centre + DVec3::new(0.0, 1.2, 0.0)),
        "just outside the pole"
    );
    let open = primitives::cone_open(0.5, 2.0, 16).unwrap();
    let open = Caster::new(&open, Mat4::IDENTITY).unwrap();
    assert!(
        !open.encloses(DVec3::new(0.0, 0.0, 0.5)),
        "an open mesh encloses nothing"
    );
}

/// A light inside a caster (docs/math.md §5a): `shadow_sides` says which triangles bound the
/// shadow, and the reversed caster's volume is the back faces': for a light inside a closed
/// sphere, the sphere's own count is 0 everywhere outside while the reversed one's is 1, exactly
/// the number of crossings, and its silhouette is empty too (every reversed face faces the
/// light: the cap is the whole mesh). The open teapot around a lamp counts both sides.
#[test]
fn a_light_inside_a_caster_is_shadowed_by_its_back_faces() {
    use geometry::ShadowSides;
    let sphere = primitives::uv_sphere(1.0, 16, 8).unwrap();
    let m = Mat4::from_translation(Vec3::new(2.0, 0.0, 0.0));
    let caster = Caster::new(&sphere, m).unwrap();
    let reversed = caster.reversed().unwrap();
    let centre = DVec3::new(2.0, 0.1, -0.2);
    assert_eq!(caster.shadow_sides(centre), ShadowSides::Back);
    assert_eq!(caster.shadow_sides(DVec3::ZERO), ShadowSides::Front);
    assert_eq!(
        caster.shadow_sides(DVec3::new(2.0, 1.05, 0.0)),
        ShadowSides::Front
    );
    assert_eq!(
        caster.shadow_sides(geometry::LightSource::Directional(DVec3::NEG_Y)),
        ShadowSides::Front
    );
    let facing = caster.silhouette(centre).facing;
    let reversed_facing = reversed.silhouette(centre).facing;
    assert!(facing.iter().all(|f| !f));
    assert!(reversed_facing.iter().all(|&f| f));
    assert!(reversed.silhouette(centre).edges.is_empty());
    for x in [
        // Off the sphere's symmetry planes: a segment along an edge line may count twice.
        DVec3::new(-3.0, 0.5, 1.0),
        DVec3::new(2.3, 5.0, 0.4),
        DVec3::new(4.0, -1.0, 3.0),
    ] {
        assert_eq!(caster.shadow_count(x, centre), 0, "{x}");
        assert_eq!(reversed.shadow_count(x, centre), 1, "{x}");
    }
    assert_eq!(
        reversed.shadow_count(centre + DVec3::new(0.3, 0.2, 0.1), centre),
        0
    );
    // Both casters draw the same triangles (reversed), at bit-identical positions.
    assert_eq!(
        caster.world_mesh().positions,
        reversed.world_mesh().positions
    );
    for (a, b) in caster
        .world_mesh()
        .triangles
        .iter()
        .zip(&reversed.world_mesh().triangles)
    {
        assert_eq!([a[0], a[2], a[1]], *b);
    }

    // An open caster counts both sides for every light: inside it, above it, the sun.
    let mesh = normalized(&asset("teapot-open.obj"));
    let teapot = Caster::new(&mesh, Mat4::IDENTITY).unwrap();
    let b = teapot.bounds();
    let body = (b.min + b.max).as_dvec3() * 0.5;
    assert_eq!(teapot.shadow_sides(body), ShadowSides::Both);
    assert_eq!(
        teapot.shadow_sides(body + DVec3::new(0.0, 10.0, 0.0)),
        ShadowSides::Both
    );
    assert_eq!(
        teapot.shadow_sides(geometry::LightSource::Directional(DVec3::NEG_Y)),
        ShadowSides::Both
    );
}

/// The point light of a shadow plane (these tests use point lights only).
fn sp(p: impl std::borrow::Borrow<geometry::ShadowPlane>) -> glam::DVec3 {
    p.borrow().light.point().expect("a point light")
}
