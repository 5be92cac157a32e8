//! Milliseconds per frame of the analytic CPU renderer for every built-in scene at 800 × 600,
//! on all cores (rayon's global pool): `render` (silhouettes, shadow planes, binning and the
//! per-pixel walk) and `prepare` (the frame's BVHs and casters, rebuilt when objects move).
//!
//! `cargo bench -p crepuscular-cpu --bench analytic`

// criterion_group! defines a public function without documentation.
#![allow(missing_docs)]

use crepuscular_cpu::{AnalyticOptions, World};
use criterion::{Criterion, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("analytic-800x600");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(8));
    for &name in scene::builtin::names() {
        let frame = scene::builtin::load(name).unwrap().frame(0.0);
        group.bench_function(format!("{name}/prepare"), |b| b.iter(|| World::new(&frame)));
        let world = World::new(&frame);
        let options = AnalyticOptions::default();
        group.bench_function(format!("{name}/render"), |b| {
            b.iter(|| crepuscular_cpu::analytic::render(&world, 800, 600, &options))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
