//! ns per Γ evaluation for each evaluator and phase function (criterion), over a fixed sample
//! of 256 cases of the visible grid (so every evaluator sees the same mix of geometries).
//! `cargo bench -p crepuscular-scatter`

// criterion_group! defines a public function without documentation.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use scatter::accuracy::visible_grid;
use scatter::{Method, Phase, gamma};
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let cases: Vec<_> = visible_grid(1).into_iter().step_by(32).take(256).collect();
    let mut group = c.benchmark_group("gamma");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_millis(600))
        .throughput(Throughput::Elements(cases.len() as u64));
    for phase in Phase::study_set() {
        for m in Method::ALL {
            group.bench_function(format!("{}/{}", m.name(), phase.name()), |b| {
                b.iter(|| {
                    let mut acc = 0.0;
                    for cs in &cases {
                        acc += gamma(
                            m,
                            &phase,
                            cs.kt,
                            cs.origin(),
                            cs.dir(),
                            0.0,
                            cs.l,
                            cs.light(),
                        );
                    }
                    black_box(acc)
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
