//! Silhouettes plus shadow planes for one point light over a 107k-triangle scene of several
//! casters: the Stanford bunny (3 674 triangles), three UV spheres 128 × 64 (16 128 each),
//! three tori 128 × 64 (16 384 each) and 23 pens with 64 sides (256 each): 107 098 triangles
//! in 30 casters. Each iteration computes every caster's silhouette (light-facing test, edge
//! classification; loops are linked only when asked) and its shadow planes, for a light that
//! changes every iteration (so nothing is cached), on one thread.
//!
//! Run: `cargo bench -p crepuscular-geometry --bench silhouettes`.

// criterion_group! defines a public function without documentation.
#![allow(missing_docs)]

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use geometry::{Caster, Mesh, ShadowPlane, Silhouette, primitives, shadow_planes};
use glam::{DVec3, Mat4, Vec3};

fn scene() -> Vec<Caster> {
    let bunny_path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/bunny.obj");
    let bunny = geometry::load_obj(&bunny_path).expect("assets/bunny.obj");
    let mut parts: Vec<(Mesh, Mat4)> = vec![(bunny, Mat4::IDENTITY)];
    for i in 0..3 {
        let x = 4.0 * (i as f32 - 1.0);
        parts.push((
            primitives::uv_sphere(1.0, 128, 64).unwrap(),
            Mat4::from_translation(Vec3::new(x, 4.0, 0.0)),
        ));
        parts.push((
            primitives::torus(1.2, 0.4, 128, 64).unwrap(),
            Mat4::from_translation(Vec3::new(x, -4.0, 0.5)) * Mat4::from_rotation_x(0.6),
        ));
    }
    for i in 0..23 {
        let angle = i as f32 * std::f32::consts::TAU / 23.0;
        parts.push((
            primitives::pen(0.1, 1.5, 0.3, 64).unwrap(),
            Mat4::from_translation(Vec3::new(7.0 * angle.cos(), 7.0 * angle.sin(), -1.0))
                * Mat4::from_rotation_y(0.3 * angle),
        ));
    }
    parts
        .iter()
        .map(|(m, x)| Caster::new_closed(m, *x).expect("closed caster"))
        .collect()
}

fn bench(c: &mut Criterion) {
    let casters = scene();
    let triangles: usize = casters.iter().map(|c| c.world_mesh().triangles.len()).sum();
    assert_eq!(triangles, 107_098);
    let mut silhouettes = vec![Silhouette::default(); casters.len()];
    let mut planes: Vec<ShadowPlane> = Vec::new();
    let mut k = 0u32;
    let mut group = c.benchmark_group("silhouettes_and_shadow_planes");
    group.sample_size(60);
    group.bench_function("107k_triangles_30_casters_one_light", |b| {
        b.iter(|| {
            // A light circling above the scene, a new position every iteration.
            k = k.wrapping_add(1);
            let a = k as f64 * 0.01;
            let light = DVec3::new(12.0 * a.cos(), 12.0 * a.sin(), 9.0);
            planes.clear();
            for (id, (caster, s)) in casters.iter().zip(silhouettes.iter_mut()).enumerate() {
                caster.silhouette_into(light, s);
                shadow_planes(caster, s, id as u32, &mut planes);
            }
            black_box(planes.len())
        })
    });
    group.finish();
    // Report the size of the output once, for the README.
    let light = DVec3::new(12.0, 0.0, 9.0);
    planes.clear();
    let mut loops = 0;
    for (id, (caster, s)) in casters.iter().zip(silhouettes.iter_mut()).enumerate() {
        caster.silhouette_into(light, s);
        loops += s.loops().len();
        shadow_planes(caster, s, id as u32, &mut planes);
    }
    println!(
        "{triangles} triangles, {} casters: {} shadow planes, {loops} loops for light {light}",
        casters.len(),
        planes.len()
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
