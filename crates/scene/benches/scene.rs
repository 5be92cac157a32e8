//! Cost of loading built-in scenes and of evaluating frames (`Scene::frame`), the per-frame
//! work every renderer pays before drawing: sampling tracks, transforming animated meshes,
//! placing spot cones.
//!
//! `cargo bench -p crepuscular-scene`

// criterion_group! defines a public function without documentation.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("scene");
    g.sample_size(20);
    for name in ["complex", "two-pens"] {
        g.bench_function(format!("load/{name}"), |b| {
            b.iter(|| black_box(scene::builtin::load(name).unwrap()))
        });
    }
    // complex: 109 670 static triangles (shared, not copied), one moving light.
    // two-pens: 34 840 triangles, 34 816 of them in 8 animated objects transformed per frame.
    // many-planes: 98 static objects, a light moving and changing colour.
    for name in ["complex", "two-pens", "many-planes"] {
        let s = scene::builtin::load(name).unwrap();
        let mut t = 0.0;
        g.bench_function(format!("frame/{name}"), |b| {
            b.iter(|| {
                t += 0.01;
                black_box(s.frame(t))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
