//! Stages 1–2 of the GPU renderer on the CPU (`FrameGeometry::build`: silhouettes, shadow
//! planes, caps and the per-mode vertex arrays or surface records) for the `complex` built-in
//! scene, whose light moves every frame, at 800 × 600, in each shadow mode. Each iteration builds
//! the next of 120 frames of its animation (1/30 s apart, evaluated beforehand), with one
//! geometry cache kept across iterations as the renderer keeps it, on one thread; the recycled
//! arrays are handed back as the renderer does after its upload.
//!
//! Run: `cargo bench -p crepuscular-gpu --bench frame_geometry`. It also prints the stage 1 and
//! stage 2 times that `bench`'s stage table reports for them, as the mean, the median and the
//! tenth percentile over every iteration (on a shared machine the median is the steadier
//! figure).

// criterion_group! defines a public function without documentation.
#![allow(missing_docs)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use gpu::ShadowMode;
use gpu::frame_data::{FrameGeometry, GeometryCache};
use gpu::gamma::GpuMethod;

fn bench(c: &mut Criterion) {
    let scene = scene::builtin::load("complex").expect("built-in scene");
    let frames: Vec<scene::Frame> = (0..120).map(|k| scene.frame(f64::from(k) / 30.0)).collect();
    let casters: Vec<_> = frames[0]
        .objects
        .iter()
        .filter(|o| o.casts_shadow)
        .collect();
    let triangles: usize = casters.iter().map(|o| o.mesh.triangles.len()).sum();
    println!(
        "complex: {triangles} caster triangles in {} casters, {} lights",
        casters.len(),
        frames[0].lights.len()
    );
    interleaved(&frames);
    let mut group = c.benchmark_group("frame_geometry_complex_800x600");
    group.sample_size(30);
    for mode in [ShadowMode::Exact, ShadowMode::Paper, ShadowMode::Compute] {
        let mut cache = GeometryCache::default();
        let mut k = 0usize;
        let (mut s1, mut s2) = (Vec::new(), Vec::new());
        group.bench_function(mode.name(), |b| {
            b.iter(|| {
                k = (k + 1) % frames.len();
                let g =
                    FrameGeometry::build(&frames[k], 800, 600, GpuMethod::Gl16, mode, &mut cache)
                        .expect("complex builds");
                s1.push(g.cpu.silhouettes);
                s2.push(g.cpu.planes);
                let planes: usize = g.per_light.iter().map(|l| l.planes).sum();
                black_box(planes);
                cache.recycle(g);
            })
        });
        let both: Vec<f64> = s1.iter().zip(&s2).map(|(a, b)| a + b).collect();
        println!(
            "{}: ms per frame over {} frames, mean / median / p10: stage 1 (silhouettes) {}, \
             stage 2 (planes) {}, stages 1-2 {}",
            mode.name(),
            s1.len(),
            summary(s1),
            summary(s2),
            summary(both),
        );
    }
    group.finish();
}

/// The three modes' stage times measured frame by frame in turn, each mode with its own cache,
/// so that the machine's drift (up to 2× within minutes here) falls on every mode alike and
/// their ratios hold; 600 rounds of one frame per mode, printed as `summary` does.
fn interleaved(frames: &[scene::Frame]) {
    let modes = [ShadowMode::Exact, ShadowMode::Paper, ShadowMode::Compute];
    let mut caches: Vec<GeometryCache> = modes.iter().map(|_| GeometryCache::default()).collect();
    let mut times = vec![(Vec::new(), Vec::new()); modes.len()];
    for k in 0..600 + frames.len() {
        for (m, &mode) in modes.iter().enumerate() {
            let frame = &frames[k % frames.len()];
            let g = FrameGeometry::build(frame, 800, 600, GpuMethod::Gl16, mode, &mut caches[m])
                .expect("complex builds");
            // The first pass over the animation fills the caches and settles the arrays.
            if k >= frames.len() {
                times[m].0.push(g.cpu.silhouettes);
                times[m].1.push(g.cpu.planes);
            }
            black_box(g.per_light.len());
            caches[m].recycle(g);
        }
    }
    for (mode, (s1, s2)) in modes.iter().zip(times) {
        let both: Vec<f64> = s1.iter().zip(&s2).map(|(a, b)| a + b).collect();
        println!(
            "interleaved {}: ms per frame over {} frames, mean / median / p10: stage 1 {}, \
             stage 2 {}, stages 1-2 {}",
            mode.name(),
            s1.len(),
            summary(s1),
            summary(s2),
            summary(both),
        );
    }
}

/// "mean / median / p10" of per-frame seconds, in milliseconds.
fn summary(mut v: Vec<f64>) -> String {
    if v.is_empty() {
        return "-".into();
    }
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    format!(
        "{:.3} / {:.3} / {:.3}",
        1e3 * mean,
        1e3 * at(0.5),
        1e3 * at(0.1)
    )
}

criterion_group!(benches, bench);
criterion_main!(benches);
