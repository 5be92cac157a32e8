//! The WGSL Γ evaluators agree with the Rust f32 evaluators of crepuscular-scatter on the
//! accuracy grid (docs/math.md §8, `scatter::accuracy::visible_grid`), evaluated in a compute shader.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

use glam::DVec3;
use gpu::gamma::{GammaBatch, GammaQuery, GpuMethod};
use scatter::accuracy::{GridCase, visible_grid};
use scatter::{Phase, Segment};

/// The seed of the jittered grid (any fixed seed; the same on every machine).
const SEED: u64 = 2006;

fn queries(grid: &[GridCase]) -> Vec<GammaQuery> {
    grid.iter()
        .map(|c| {
            GammaQuery::new(
                c.kt as f32,
                c.origin().as_vec3(),
                c.dir().as_vec3(),
                0.0,
                c.l as f32,
                c.light().as_vec3(),
            )
        })
        .collect()
}

#[test]
fn wgsl_gl16_and_gl8_agree_with_the_rust_f32_evaluators() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let grid = visible_grid(SEED);
    assert!(grid.len() > 8000, "grid has {} cases", grid.len());
    let batch = GammaBatch::new(&context);
    let qs = queries(&grid);
    for phase in Phase::study_set() {
        for method in [GpuMethod::Gl16, GpuMethod::Gl8] {
            let gpu = batch.evaluate(&context, method, &phase, &qs).unwrap();
            assert_eq!(gpu.len(), qs.len());
            let mut worst = (0.0f64, 0usize);
            for (i, (q, &g)) in qs.iter().zip(&gpu).enumerate() {
                let args = (
                    &phase,
                    q.kt,
                    q.origin.into(),
                    q.dir.into(),
                    q.x_a,
                    q.x_b,
                    q.light.into(),
                );
                let cpu = match method {
                    GpuMethod::Gl16 => scatter::gamma_gl16_f32(
                        args.0, args.1, args.2, args.3, args.4, args.5, args.6,
                    ),
                    _ => scatter::gamma_gl8_f32(
                        args.0, args.1, args.2, args.3, args.4, args.5, args.6,
                    ),
                };
                assert!(cpu.is_finite() && cpu > 0.0, "case {i}: cpu {cpu}");
                let rel = f64::from(((g - cpu) / cpu).abs());
                // NaN counts as the worst case.
                if rel.is_nan() || rel > worst.0 {
                    worst = (rel, i);
                }
            }
            eprintln!(
                "{} {}: max relative difference WGSL vs Rust f32 = {:.2e} (case {:?})",
                method.name(),
                phase.name(),
                worst.0,
                grid[worst.1]
            );
            // The same f32 arithmetic in the same order; what differs is the GPU's sin, atan2,
            // exp and sqrt (a few ulp each, ~1e−6 on the sum). The bound is 1e−5.
            assert!(
                worst.0 <= 1e-5,
                "{} {}: relative difference {:.3e} at {:?}",
                method.name(),
                phase.name(),
                worst.0,
                grid[worst.1]
            );
        }
    }
}

#[test]
fn wgsl_taylor4_agrees_with_the_rust_taylor4() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let grid = visible_grid(SEED);
    let batch = GammaBatch::new(&context);
    let qs = queries(&grid);
    for phase in Phase::study_set() {
        let gpu = batch
            .evaluate(&context, GpuMethod::Taylor4, &phase, &qs)
            .unwrap();
        let mut worst = 0.0f64;
        for (c, &g) in grid.iter().zip(&gpu) {
            let cpu = scatter::gamma(
                scatter::Method::Taylor4,
                &phase,
                c.kt,
                DVec3::ZERO,
                DVec3::X,
                0.0,
                c.l,
                c.light(),
            );
            // The Taylor formula is a signed sum of differences of powers of θ, so f32 loses
            // accuracy through cancellation; bound the difference by f32 rounding (2⁻²³ ≈ 1.2e−7,
            // times a few operations → 1e−5) of the absolute sum of the terms.
            let seg = Segment::from_dh(c.kt, c.d, c.h, 0.0, c.l);
            let coeffs = scatter::gl::taylor4_coefficients(&phase, seg.u);
            let (ta, tb) = (seg.theta_a, seg.theta_b);
            let scale: f64 = coeffs
                .iter()
                .enumerate()
                .map(|(i, ci)| {
                    let k = i as i32 + 1;
                    ci.abs() * (ta.abs().powi(k) + tb.abs().powi(k)) / k as f64
                })
                .sum::<f64>()
                * (-c.kt * c.d - seg.u).exp()
                / seg.h;
            let err = (g as f64 - cpu).abs() / scale;
            worst = worst.max(err);
        }
        eprintln!(
            "taylor4 {}: max |WGSL − Rust f64| / (absolute sum of terms) = {worst:.2e}",
            phase.name()
        );
        assert!(worst <= 1e-5, "taylor4 {}: {worst:.3e}", phase.name());
    }
}
