//! `Caster::silhouette_into` against brute force: its facing must be, bit for bit, the
//! per-triangle f64 plane test (`Caster::faces`), and its edges those a brute force over the
//! world mesh's edges finds: for closed and open meshes, a mirroring and a non-uniform
//! placement, and lights far, near, inside, and placed within 1e−9 of a triangle's plane, point
//! and directional. A faster silhouette (a patch of triangles decided at a time, an f32 test
//! with an exact fallback) must keep passing it.

use std::collections::HashMap;

use geometry::{Caster, LightSource, Mesh, primitives};
use glam::{DVec3, Mat4, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

fn asset(name: &str) -> Mesh {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name);
    geometry::load_obj(&path).unwrap()
}

/// The silhouette edges of `caster` for a light whose per-triangle facing is `facing`, by brute
/// force over the world mesh: (sorted vertex pair, light-facing triangle).
fn brute_force_edges(caster: &Caster, facing: &[bool]) -> Vec<([u32; 2], u32)> {
    let mesh = caster.world_mesh();
    let mut edges: HashMap<[u32; 2], Vec<u32>> = HashMap::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            edges
                .entry([a.min(b), a.max(b)])
                .or_default()
                .push(t as u32);
        }
    }
    let mut out = Vec::new();
    for (key, tris) in edges {
        match tris[..] {
            [t0, t1] if facing[t0 as usize] != facing[t1 as usize] => {
                out.push((key, if facing[t0 as usize] { t0 } else { t1 }));
            }
            [t0] if facing[t0 as usize] => out.push((key, t0)),
            _ => {}
        }
    }
    out.sort_unstable();
    out
}

fn check(name: &str, caster: &Caster, light: LightSource) {
    let sil = caster.silhouette(light);
    let expected: Vec<bool> = (0..sil.facing.len() as u32)
        .map(|t| caster.faces(t, light))
        .collect();
    assert_eq!(sil.facing, expected, "{name}: facing for {light:?}");
    let mut got: Vec<([u32; 2], u32)> = sil
        .edges
        .iter()
        .map(|e| {
            let [a, b] = e.vertices;
            ([a.min(b), a.max(b)], e.front_triangle)
        })
        .collect();
    got.sort_unstable();
    assert_eq!(
        got,
        brute_force_edges(caster, &expected),
        "{name}: edges for {light:?}"
    );
    assert_eq!(sil.open_loops(), 0, "{name}: open loops for {light:?}");
}

#[test]
fn silhouettes_are_the_per_triangle_plane_test_and_its_edges() {
    let casters: Vec<(&str, Caster)> = vec![
        (
            "uv sphere 64x32",
            Caster::new(
                &primitives::uv_sphere(1.0, 64, 32).unwrap(),
                Mat4::from_translation(Vec3::new(0.5, -0.3, 0.2)),
            )
            .unwrap(),
        ),
        (
            "torus, mirrored and stretched",
            Caster::new(
                &primitives::torus(1.2, 0.4, 48, 24).unwrap(),
                Mat4::from_scale(Vec3::new(-1.0, 2.0, 0.5)) * Mat4::from_rotation_x(0.6),
            )
            .unwrap(),
        ),
        (
            "bunny",
            Caster::new(&asset("bunny.obj"), Mat4::IDENTITY).unwrap(),
        ),
        (
            "open teapot",
            Caster::new(
                &asset("teapot-open.obj"),
                Mat4::from_scale(Vec3::splat(0.4)),
            )
            .unwrap(),
        ),
        (
            "box",
            Caster::new(
                &primitives::cuboid(Vec3::new(0.5, 1.0, 0.25)).unwrap(),
                Mat4::IDENTITY,
            )
            .unwrap(),
        ),
    ];
    let mut rng = Pcg64::seed_from_u64(17);
    let unit = |rng: &mut Pcg64| {
        loop {
            let v = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            if v.length() > 0.1 && v.length() <= 1.0 {
                return v.normalize();
            }
        }
    };
    for (name, caster) in &casters {
        let b = caster.bounds();
        let centre = 0.5 * (b.min + b.max).as_dvec3();
        let size = (b.max - b.min).as_dvec3().length();
        let mesh = caster.world_mesh();
        for i in 0..200 {
            let light = match i % 5 {
                // Far, near, inside the bounds.
                0 => LightSource::Point(centre + 50.0 * size * unit(&mut rng)),
                1 => LightSource::Point(centre + 0.6 * size * unit(&mut rng)),
                2 => LightSource::Point(centre + 0.2 * size * unit(&mut rng)),
                // Within 1e-9 of a triangle's plane, on either side.
                3 => {
                    let t = rng.random_range(0..mesh.triangles.len());
                    let [a, b, c] =
                        mesh.triangles[t].map(|v| mesh.positions[v as usize].as_dvec3());
                    let n = (b - a).cross(c - a).normalize();
                    let along = (b - a) * rng.random_range(-3.0..3.0)
                        + (c - a) * rng.random_range(-3.0..3.0);
                    let side = if rng.random_bool(0.5) { 1e-9 } else { -1e-9 };
                    LightSource::Point(a + along + side * n)
                }
                _ => LightSource::Directional(unit(&mut rng)),
            };
            check(name, caster, light);
        }
        // Directions in a triangle's plane.
        for t in (0..mesh.triangles.len()).step_by((mesh.triangles.len() / 20).max(1)) {
            let [a, b, _] = mesh.triangles[t].map(|v| mesh.positions[v as usize].as_dvec3());
            check(name, caster, LightSource::Directional((b - a).normalize()));
        }
    }
}
