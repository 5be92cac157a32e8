//! The WGSL height-fog evaluator `gamma_height_gl16` (gamma.wgsl: the f32 plan, the closed-form
//! columns and the φ-form nodes the renderer's height-fog pieces use) against its Rust f32 twin
//! `scatter::height::gamma_height_f32` and against the f64 reference
//! `scatter::quadrature::gamma_height_x_domain` on a subsample of the height grid
//! (docs/math.md §12, `scatter::accuracy::height_grid`), evaluated in a compute shader.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

use gpu::gamma::{GpuMethod, HeightBatch, HeightQuery};
use scatter::Phase;
use scatter::accuracy::{HeightCase, error_stats, height_grid, relative_error};
use scatter::height::gamma_height_f32;
use scatter::quadrature::gamma_height_x_domain;

/// The seed of the jittered grid (scatter's own height test uses 3; another seed here, so the
/// GPU is held on cases the bound was not measured on).
const SEED: u64 = 2012;

fn query(c: &HeightCase) -> HeightQuery {
    HeightQuery::new(
        c.kt as f32,
        0.0,
        c.scale as f32,
        c.origin().as_vec3(),
        c.dir().as_vec3(),
        0.0,
        c.l as f32,
        c.light().as_vec3(),
    )
}

#[test]
fn wgsl_gamma_height_agrees_with_its_f32_twin_and_the_f64_reference() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let grid: Vec<HeightCase> = height_grid(SEED).into_iter().step_by(7).collect();
    assert!(grid.len() > 5000, "grid has {} cases", grid.len());
    let qs: Vec<HeightQuery> = grid.iter().map(query).collect();
    let batch = HeightBatch::new(&context);
    let phases = [Phase::Isotropic, Phase::henyey_greenstein(0.7).unwrap()];
    let mut failures = Vec::new();
    for phase in &phases {
        let t = std::time::Instant::now();
        let gpu = batch
            .evaluate(&context, GpuMethod::Gl16, phase, &qs)
            .unwrap();
        eprintln!(
            "{}: {} GPU evaluations in {:.2?}",
            phase.name(),
            qs.len(),
            t.elapsed()
        );
        assert_eq!(gpu.len(), qs.len());
        let mut twin_diff = Vec::with_capacity(qs.len());
        let mut ref_err = Vec::with_capacity(qs.len());
        let mut twin_err = Vec::with_capacity(qs.len());
        let mut truths = Vec::with_capacity(qs.len());
        let mut worst_twin = (0.0f64, 0usize);
        let mut worst_ref = (0.0f64, 0usize);
        for (i, (c, &g)) in grid.iter().zip(&gpu).enumerate() {
            let q = &qs[i];
            let twin = gamma_height_f32(
                phase,
                q.kt,
                q.base,
                q.scale,
                q.origin.into(),
                q.dir.into(),
                q.x_a,
                q.x_b,
                q.light.into(),
            );
            let truth = gamma_height_x_domain(
                phase,
                c.kt,
                &c.fog(),
                c.origin(),
                c.dir(),
                0.0,
                c.l,
                c.light(),
            );
            assert!(
                truth.is_finite() && truth > 0.0,
                "case {i}: reference {truth}"
            );
            let d = relative_error(f64::from(g), f64::from(twin));
            let e = relative_error(f64::from(g), truth);
            // NaN counts as the worst case.
            if d.is_nan() || d > worst_twin.0 {
                worst_twin = (d, i);
            }
            if e.is_nan() || e > worst_ref.0 {
                worst_ref = (e, i);
            }
            twin_diff.push(d);
            ref_err.push(e);
            twin_err.push(relative_error(f64::from(twin), truth));
            truths.push(truth);
        }
        let (st, sr) = (error_stats(&mut twin_diff), error_stats(&mut ref_err));
        let stw = error_stats(&mut twin_err);
        eprintln!(
            "{}: WGSL vs Rust f32 twin {st:?} (worst {:?})\n{}: WGSL vs f64 reference {sr:?} \
             (worst {:?})\n{}: (Rust f32 twin vs f64 reference {stw:?})",
            phase.name(),
            grid[worst_twin.1],
            phase.name(),
            grid[worst_ref.1],
            phase.name(),
        );
        // The twin does the same f32 arithmetic in the same order at every node (median
        // difference 1–2e−7: a few ulps of the GPU's exp, log, sqrt): both go through the one
        // φ rule (scatter gl.rs `phi_rule_f32`, gamma.wgsl `phi_node`), cot φ above π/2 taken
        // from ψ in both. It differs by design in the plan, in f64 there and in f32 here:
        // breakpoints a few ulps apart move the nodes, which changes the result by the rule's
        // own error, ≲ 1e−5 where it is largest (measured: p99 2.0e−6, max 1.4e−5). Hence three
        // bounds: the median (the same arithmetic, a few ulps), the 99th percentile (moved
        // breakpoints, with room for a GPU whose transcendentals round otherwise), and the
        // maximum, the sum of the two evaluators' errors against the reference (each ≤ 6e−4
        // measured) rounded up.
        if st.max.is_nan() || st.median > 1e-6 || st.p99 > 1e-4 || st.max > 1e-3 {
            failures.push(format!("{}: WGSL vs twin {st:?}", phase.name()));
        }
        // The target for the GPU's evaluator: 3e−3 max relative error.
        if sr.max.is_nan() || sr.max > 3e-3 {
            failures.push(format!("{}: WGSL vs f64 reference {sr:?}", phase.name()));
        }
        // The 8-node form (the gl8 budget evaluator on height-fog pieces), reported.
        let gl8 = batch
            .evaluate(&context, GpuMethod::Gl8, phase, &qs)
            .unwrap();
        let mut e8: Vec<f64> = gl8
            .iter()
            .zip(&truths)
            .map(|(&g, &t)| relative_error(f64::from(g), t))
            .collect();
        eprintln!(
            "{}: WGSL 8-node form vs f64 reference {:?}",
            phase.name(),
            error_stats(&mut e8)
        );
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
