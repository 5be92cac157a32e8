//! Error budget of every evaluator on the seeded visible grid (docs/math.md §8, §9), against
//! adaptive quadrature. Truth is computed once per phase function for the whole file.

use std::sync::OnceLock;

use rayon::prelude::*;
use scatter::accuracy::{ErrorStats, GridCase, error_stats, relative_error, visible_grid};
use scatter::exact::j_closed_form;
use scatter::quadrature::gamma_x_domain;
use scatter::{Method, Phase, gamma_segment};

const SEED: u64 = 1;

fn grid() -> &'static [GridCase] {
    static G: OnceLock<Vec<GridCase>> = OnceLock::new();
    G.get_or_init(|| visible_grid(SEED))
}

/// Γ by quadrature, per phase of `Phase::study_set()`, per grid case.
fn truth() -> &'static [Vec<f64>] {
    static T: OnceLock<Vec<Vec<f64>>> = OnceLock::new();
    T.get_or_init(|| {
        Phase::study_set()
            .iter()
            .map(|p| {
                grid()
                    .par_iter()
                    .map(|c| gamma_segment(Method::Quadrature, p, &c.segment()))
                    .collect()
            })
            .collect()
    })
}

fn stats(method: Method, phase_index: usize) -> ErrorStats {
    let phase = Phase::study_set()[phase_index];
    let t = &truth()[phase_index];
    let mut errs: Vec<f64> = grid()
        .par_iter()
        .zip(t)
        .map(|(c, &t)| relative_error(gamma_segment(method, &phase, &c.segment()), t))
        .collect();
    error_stats(&mut errs)
}

#[test]
fn grid_is_the_visible_subset_of_math_md() {
    assert!(grid().len() > 7_800);
    assert!(truth().iter().flatten().all(|v| v.is_finite() && *v > 0.0));
}

#[test]
fn exact_closed_form_agrees_with_quadrature() {
    // The raw closed form, with no fallback, on every case: the E1 difference loses digits on
    // tiny segments (measured 3e−7 at worst for L = 0.009 at |d| = 300), which is why `exact`
    // checks its error bound; the p99 shows it is otherwise at rounding level.
    for (i, phase) in [(0, Phase::Isotropic), (1, Phase::Rayleigh)] {
        let mut errs: Vec<f64> = grid()
            .par_iter()
            .zip(&truth()[i])
            .map(|(c, &t)| {
                let seg = c.segment();
                let (j, _) = j_closed_form(&seg, &phase).unwrap();
                relative_error(seg.prefactor() * j, t)
            })
            .collect();
        let s = error_stats(&mut errs);
        // 1e−6: the worst tiny-segment cancellation above with a factor 3 of margin;
        // p99 1e−9: cases away from that corner.
        assert!(s.max <= 1e-6 && s.p99 <= 1e-9, "{phase}: {s:?}");
    }
    // Where the first-order error bound accepts the closed form, it must be right.
    for (i, phase) in [
        (0, Phase::Isotropic),
        (1, Phase::Rayleigh),
        (5, Phase::HazyMie),
        (6, Phase::MurkyMie),
    ] {
        let mut used = 0usize;
        for (c, &t) in grid().iter().zip(&truth()[i]) {
            let seg = c.segment();
            let (j, e) = j_closed_form(&seg, &phase).unwrap();
            if e <= scatter::exact::EXACT_MAX_REL_ERR_BOUND * j.abs() {
                used += 1;
                let err = relative_error(seg.prefactor() * j, t);
                // The bound is 1e−9; the truth's own error is ≤ 1e−11: 1e−8 leaves margin for the
                // bound being first-order.
                assert!(err <= 1e-8, "{phase} {c:?}: {err}");
            }
        }
        // The closed form must actually be in use on most of the visible grid.
        assert!(
            used * 10 > grid().len() * 9,
            "{phase}: closed form on {used} cases"
        );
    }
    // docs/math.md §9's reference self-check (≤ 1e−7 against quadrature) for `exact` as a method,
    // with its fallbacks, on all seven phase functions.
    for i in 0..7 {
        let s = stats(Method::Exact, i);
        assert!(s.max <= 1e-7, "exact {}: {s:?}", Phase::study_set()[i]);
    }
}

#[test]
fn x_domain_integral_agrees_with_theta_form() {
    // Eq. (1) integrated directly in x, with no change of variables, against the φ-form
    // quadrature (docs/math.md §9: ≤ 1e−8), on every 16th case for time.
    for (i, phase) in Phase::study_set().iter().enumerate() {
        let worst = grid()
            .par_iter()
            .zip(&truth()[i])
            .step_by(16)
            .map(|(c, &t)| relative_error(gamma_x_domain(phase, c.kt, c.d, c.h, 0.0, c.l), t))
            .reduce(|| 0.0, f64::max);
        assert!(worst <= 1e-8, "{phase}: {worst}");
    }
}

#[test]
fn gl16_f32_meets_the_gpu_error_budget() {
    // docs/math.md §9: max ≤ 3e−3, p99 ≤ 3e−3, median ≤ 1e−6 for every phase function
    // (measured there 2.2e−3 / 2.1e−3 / 1.7e−7).
    for i in 0..7 {
        let s = stats(Method::Gl16F32, i);
        let p = Phase::study_set()[i];
        assert!(
            s.max <= 3e-3 && s.p99 <= 3e-3 && s.median <= 1e-6,
            "{p}: {s:?}"
        );
    }
}

#[test]
fn gl8_meets_its_budget_except_strong_forward_scattering() {
    // docs/math.md §9: GL-8 φ-form, g ≤ 0.7 or non-HG: max ≤ 6e−3.
    for i in [0, 1, 2, 3, 5, 6] {
        let s = stats(Method::Gl8F32, i);
        assert!(s.max <= 6e-3, "{}: {s:?}", Phase::study_set()[i]);
    }
}

#[test]
fn log_gl16x2_beats_1e_minus_4_everywhere() {
    // The beyond-paper goal: ≤ 1e−4 for all seven phase functions (measured ≤ 1.1e−5 in f64
    // and in f32; see the logpole module docs).
    for m in [Method::LogGl16x2, Method::LogGl16x2F32] {
        for i in 0..7 {
            let s = stats(m, i);
            assert!(s.max <= 1e-4, "{m} {}: {s:?}", Phase::study_set()[i]);
        }
    }
}

#[test]
fn f32_agrees_with_f64_of_the_same_evaluator() {
    // docs/math.md §9: ≤ 5e−5 (measured 2.2e−5 for HG 0.9 in the plain form; the HG w̄ form removes
    // most of it).
    for (m32, m64) in [
        (Method::Gl16F32, Method::Gl16),
        (Method::Gl8F32, Method::Gl8),
        (Method::LogGl16x2F32, Method::LogGl16x2),
    ] {
        for phase in Phase::study_set() {
            let worst = grid()
                .par_iter()
                .map(|c| {
                    let s = c.segment();
                    relative_error(
                        gamma_segment(m32, &phase, &s),
                        gamma_segment(m64, &phase, &s),
                    )
                })
                .reduce(|| 0.0, f64::max);
            assert!(worst <= 5e-5, "{m32} vs {m64}, {phase}: {worst}");
        }
    }
}

#[test]
fn taylor4_reproduces_the_papers_error_pattern() {
    // Not a budget: the paper's evaluator is faithful, errors included (docs/math.md §8): good for
    // isotropic central segments (median below 1%), wrong by ~100% for HG 0.9.
    let iso = stats(Method::Taylor4, 0);
    let hg09 = stats(Method::Taylor4, 4);
    assert!(iso.median < 1e-2, "{iso:?}");
    assert!(hg09.median > 0.5, "{hg09:?}");
}
