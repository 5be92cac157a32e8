//! Shadow volumes of a directional light (the sun, `LightSource::Directional`): the shadow
//! planes extruded along t to the point at infinity (t, 0) and the front caps bound exactly the
//! points whose ray toward the light crosses the caster.
//!
//! For random suns, closed casters and segments [x, y]: the count at x plus the signed
//! crossings of the segment with the planes (both `plane_crossings` and the camera-prepared
//! `CameraFlip`) and with the front caps equals the count at y, and a point's count is non-zero
//! exactly when a brute-force shadow ray toward −t hits the mesh.

mod common;
use common::plane_crossings;
use geometry::shadow::{CameraFlip, triangle_crossing};
use geometry::{Caster, LightSource, Mesh, ShadowPlane, primitives, shadow_planes};
use glam::{DVec3, Mat4, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

fn random_unit(rng: &mut Pcg64) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}

fn casters() -> Vec<(&'static str, Caster)> {
    let place = |m: Mesh, t: Vec3| Caster::new(&m, Mat4::from_translation(t)).expect("valid");
    vec![
        (
            "sphere",
            place(primitives::uv_sphere(0.8, 24, 12).unwrap(), Vec3::ZERO),
        ),
        (
            "torus",
            place(
                primitives::torus(0.9, 0.3, 32, 16).unwrap(),
                Vec3::new(0.1, 0.0, 0.0),
            ),
        ),
        (
            "box",
            place(
                primitives::cuboid(Vec3::new(1.2, 0.4, 0.9)).unwrap(),
                Vec3::ZERO,
            ),
        ),
    ]
}

/// Whether the ray from x toward `toward` hits any triangle of the mesh (brute force, f64).
fn ray_hits(mesh: &Mesh, x: DVec3, toward: DVec3) -> bool {
    mesh.triangles.iter().any(|t| {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize].as_dvec3());
        let (e1, e2) = (b - a, c - a);
        let p = toward.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-14 {
            return false;
        }
        let s = x - a;
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let v = toward.dot(q) / det;
        let d = e2.dot(q) / det;
        u >= 0.0 && v >= 0.0 && u + v <= 1.0 && d > 0.0
    })
}

#[test]
fn sun_shadow_volumes_are_exact() {
    let mut rng = Pcg64::seed_from_u64(11);
    let (mut segments, mut mismatches, mut shadowed, mut points, mut ray_mismatch) =
        (0usize, 0usize, 0usize, 0usize, 0usize);
    for (name, caster) in casters() {
        for _ in 0..12 {
            let t = random_unit(&mut rng);
            let light = LightSource::Directional(t);
            let sil = caster.silhouette(light);
            assert_eq!(sil.open_loops(), 0, "{name}: open silhouette loop");
            assert!(!sil.edges.is_empty(), "{name}: no silhouette");
            let mut planes: Vec<ShadowPlane> = Vec::new();
            shadow_planes(&caster, &sil, 0, &mut planes);
            for p in &planes {
                // The plane contains the extrusion direction, and its normal is a unit vector.
                assert!(p.normal.dot(t).abs() < 1e-9, "{name}: plane not along t");
                assert!((p.normal.length() - 1.0).abs() < 1e-12);
                assert_eq!(p.quad()[2], p.quad()[3], "{name}: one far vertex");
                assert_eq!(p.quad()[2].w, 0.0);
            }
            let mesh = caster.world_mesh();
            let caps: Vec<[DVec3; 3]> = sil
                .facing
                .iter()
                .enumerate()
                .filter(|(_, f)| **f)
                .map(|(i, _)| mesh.triangles[i].map(|v| mesh.positions[v as usize].as_dvec3()))
                .collect();
            for _ in 0..300 {
                let x = 2.5 * random_unit(&mut rng) * rng.random::<f64>().sqrt();
                let y = 2.5 * random_unit(&mut rng) * rng.random::<f64>().sqrt();
                let (cx, cy) = (caster.shadow_count(x, light), caster.shadow_count(y, light));
                // A closed caster: in its shadow exactly when the shadow ray hits it.
                for (p, c) in [(x, cx), (y, cy)] {
                    points += 1;
                    shadowed += usize::from(c > 0);
                    if (c > 0) != ray_hits(mesh, p, -t) {
                        ray_mismatch += 1;
                    }
                }
                let d = y - x;
                let mut crossings = Vec::new();
                plane_crossings(&planes, x, d, 0.0, 1.0, &mut crossings);
                let mut walk = i64::from(cx);
                for c in &crossings {
                    walk += if c.entering { 1 } else { -1 };
                }
                // The same planes prepared for rays from x.
                let mut prepared = i64::from(cx);
                for p in &planes {
                    if let Some((s, sign)) = CameraFlip::from_plane(p, x).crossing(d)
                        && s < 1.0
                    {
                        prepared += i64::from(sign);
                    }
                }
                for cap in &caps {
                    if let Some((s, along)) = triangle_crossing(x, *cap, x, d)
                        && s > 0.0
                        && s < 1.0
                    {
                        let sign = if along { -1 } else { 1 };
                        walk += sign;
                        prepared += sign;
                    }
                }
                segments += 1;
                if walk != i64::from(cy) || prepared != i64::from(cy) {
                    mismatches += 1;
                }
            }
        }
    }
    println!(
        "{segments} segments, {mismatches} walk mismatches; {points} points, {shadowed} \
         shadowed, {ray_mismatch} against the shadow ray"
    );
    // Random segments and points meet an edge line within rounding with probability ~1e-12;
    // allow one in 10 000 as the point-light test does.
    assert!(
        mismatches * 10_000 <= segments,
        "{mismatches} of {segments}"
    );
    assert!(
        ray_mismatch * 10_000 <= points,
        "{ray_mismatch} of {points}"
    );
    // Both answers are common, or the test would check nothing.
    assert!(shadowed * 10 > points && (points - shadowed) * 10 > points);
}
