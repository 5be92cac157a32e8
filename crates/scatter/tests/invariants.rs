//! Invariants of Γ and the sum of differences (docs/math.md §5, §9), and bad input.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scatter::accuracy::visible_grid;
use scatter::quadrature::integrate;
use scatter::{
    DVec3, Method, Phase, ScatterError, Segment, gamma, gamma_gl16_f32, gamma_segment, try_gamma,
};

#[test]
fn every_phase_function_integrates_to_one() {
    for p in Phase::study_set().into_iter().chain([
        Phase::HenyeyGreenstein { g: -0.8 },
        Phase::HenyeyGreenstein { g: 0.99 },
    ]) {
        // 2π ∫ p(μ) dμ with breakpoints near the forward peak.
        let (v, _) = integrate(|mu| p.eval(mu), &[-1.0, 0.0, 0.9, 0.99, 0.999, 1.0], 1e-12);
        let total = 2.0 * std::f64::consts::PI * v;
        assert!((total - 1.0).abs() <= 1e-6, "{p}: {total}");
    }
}

#[test]
fn empty_segment_is_zero_and_gamma_grows_with_length() {
    let (o, w, s) = (DVec3::ZERO, DVec3::X, DVec3::new(3.0, 0.5, 0.0));
    for m in Method::ALL {
        for p in Phase::study_set() {
            assert_eq!(gamma(m, &p, 0.3, o, w, 2.0, 2.0, s), 0.0, "{m} {p}");
        }
    }
    // Monotonicity holds for the evaluators whose error is below the growth of Γ over one step
    // of L (0.25 here, ≥ 1e−3 relative): quadrature, exact, log-GL and GL-16. GL-8 (8% error
    // for HG 0.9 near the light) and Taylor-4 (a polynomial fit) can decrease, as their node
    // sets move with L.
    for m in [
        Method::Quadrature,
        Method::Exact,
        Method::LogGl16x2,
        Method::LogGl16x2F32,
        Method::Gl16,
        Method::Gl16F32,
    ] {
        for p in Phase::study_set() {
            let mut prev = 0.0;
            for k in 1..=40 {
                let l = 0.25 * k as f64;
                let g = gamma(m, &p, 0.3, o, w, 0.0, l, s);
                // Non-decreasing up to rounding of the f32 evaluators (1e−6 relative).
                assert!(g >= prev * (1.0 - 1e-6), "{m} {p} L={l}: {g} < {prev}");
                prev = g;
            }
        }
    }
}

#[test]
fn isotropic_no_extinction_limit_is_exact() {
    // kt → 0: Γ = (θ_P − θ_O)/(4π h) exactly (docs/math.md §3).
    let mut rng = Pcg64::seed_from_u64(3);
    for _ in 0..200 {
        let d = rng.random_range(-50.0..50.0);
        let h = 10f64.powf(rng.random_range(-2.0..2.0));
        let l = 10f64.powf(rng.random_range(-2.0..3.0));
        // θ_P − θ_O as the angle between the two light rays, without cancellation.
        let expected = (h * l).atan2(h * h - d * (l - d)) / (4.0 * std::f64::consts::PI * h);
        let seg = Segment::from_dh(0.0, d, h, 0.0, l);
        for m in [
            Method::Exact,
            Method::Quadrature,
            Method::Gl16,
            Method::LogGl16x2,
        ] {
            let g = gamma_segment(m, &Phase::Isotropic, &seg);
            // Exact and quadrature to rounding (1e−12); GL with kt = 0 integrates a constant
            // kernel in θ exactly (1e−12); log-GL integrates its Jacobian only to its
            // measured ~1e−9 (bound 1e−7).
            let tol = if m == Method::LogGl16x2 { 1e-7 } else { 1e-12 };
            assert!(
                (g - expected).abs() <= tol * expected,
                "{m} d={d} h={h} l={l}: {g} vs {expected}"
            );
        }
    }
}

#[test]
fn f32_output_is_finite_at_extremes() {
    // docs/math.md §9: h = 1e−6, L = 1e−6, |d| = 1e4 in f32.
    for p in Phase::study_set() {
        for (kt, h, d, l) in [
            (2.0f32, 1e-6f32, 0.0f32, 1e3f32),
            (1e-3, 1e-6, 1e4, 1e-6),
            (1.0, 1e-4, -1e4, 1e4),
            (2.0, 100.0, 100.0, 1e-6),
            (1e-3, 1e-6, -1e-6, 1e-6),
            (0.5, 1e-6, 1e4, 2e4),
        ] {
            let o = glam::Vec3::ZERO;
            let w = glam::Vec3::X;
            let s = glam::Vec3::new(d, h, 0.0);
            for m in [Method::Gl8F32, Method::Gl16F32, Method::LogGl16x2F32] {
                let g = scatter::gamma_f32(m, &p, kt, o, w, 0.0, l, s);
                assert!(g.is_finite() && g >= 0.0, "{m} {p} {kt} {h} {d} {l}: {g}");
            }
            let g = gamma_gl16_f32(&p, kt, o, w, 0.0, l, s);
            assert!(g.is_finite() && g >= 0.0);
        }
    }
}

#[test]
fn ray_through_the_light_is_finite() {
    let s = DVec3::new(5.0, 0.0, 0.0);
    for m in Method::ALL {
        let g = gamma(
            m,
            &Phase::Rayleigh,
            0.1,
            DVec3::ZERO,
            DVec3::X,
            0.0,
            10.0,
            s,
        );
        assert!(g.is_finite() && g > 0.0, "{m}: {g}");
    }
}

#[test]
fn sum_of_differences_matches_lit_segments() {
    // docs/math.md §5/§9: |Σ s_k Γ(O→X_k) − Γ_lit| ≤ 3e−3 Γ(O→P) on random shadow splits, with
    // Γ_lit integrated directly on the lit sub-segments by quadrature.
    let grid = visible_grid(11);
    let mut rng = Pcg64::seed_from_u64(5);
    for m in [
        Method::Gl16F32,
        Method::Gl16,
        Method::LogGl16x2,
        Method::Exact,
    ] {
        for p in [
            Phase::Isotropic,
            Phase::HenyeyGreenstein { g: 0.7 },
            Phase::MurkyMie,
        ] {
            for _ in 0..300 {
                let c = grid[rng.random_range(0..grid.len())];
                let (o, w, s) = (c.origin(), c.dir(), c.light());
                let k = rng.random_range(1..6) * 2;
                let mut xs: Vec<f64> = (0..k).map(|_| rng.random_range(0.0..c.l)).collect();
                xs.sort_by(f64::total_cmp);
                // Lit intervals [x_0, x_1], [x_2, x_3], …
                let mut by_diff = 0.0;
                let mut lit = 0.0;
                for pair in xs.chunks(2) {
                    by_diff += gamma(m, &p, c.kt, o, w, 0.0, pair[1], s)
                        - gamma(m, &p, c.kt, o, w, 0.0, pair[0], s);
                    lit += gamma(Method::Quadrature, &p, c.kt, o, w, pair[0], pair[1], s);
                }
                let total = gamma(Method::Quadrature, &p, c.kt, o, w, 0.0, c.l, s);
                assert!(
                    (by_diff - lit).abs() <= 3e-3 * total,
                    "{m} {p} {c:?} {xs:?}: {by_diff} vs {lit} (total {total})"
                );
            }
        }
    }
}

#[test]
fn sub_segments_add_up() {
    // Γ(O→P) = Γ(O→X) + Γ(X→P) for every evaluator that integrates segments directly.
    let (o, w, s) = (DVec3::ZERO, DVec3::X, DVec3::new(4.0, 0.3, 0.0));
    for m in [Method::Quadrature, Method::Exact, Method::LogGl16x2] {
        for p in Phase::study_set() {
            let whole = gamma(m, &p, 0.2, o, w, 0.0, 9.0, s);
            let parts = gamma(m, &p, 0.2, o, w, 0.0, 3.7, s) + gamma(m, &p, 0.2, o, w, 3.7, 9.0, s);
            // Quadrature/exact to ~1e−11; log-GL to its ~1e−5 budget on each part.
            let tol = if m == Method::LogGl16x2 { 2e-5 } else { 1e-10 };
            assert!(
                (whole - parts).abs() <= tol * whole,
                "{m} {p}: {whole} vs {parts}"
            );
        }
    }
}

#[test]
fn bad_arguments_are_named_errors() {
    let (o, w, s) = (DVec3::ZERO, DVec3::X, DVec3::Y);
    let p = Phase::Isotropic;
    let m = Method::Gl16;
    let cases: Vec<(Result<f64, ScatterError>, &str)> = vec![
        (try_gamma(m, &p, -1.0, o, w, 0.0, 1.0, s), "kt"),
        (try_gamma(m, &p, f64::NAN, o, w, 0.0, 1.0, s), "kt"),
        (try_gamma(m, &p, 0.1, o, w * 2.0, 0.0, 1.0, s), "dir"),
        (try_gamma(m, &p, 0.1, o, w, 2.0, 1.0, s), "segment"),
        (try_gamma(m, &p, 0.1, o, w, -1.0, 1.0, s), "segment"),
        (
            try_gamma(m, &p, 0.1, DVec3::splat(f64::INFINITY), w, 0.0, 1.0, s),
            "origin",
        ),
        (
            try_gamma(m, &p, 0.1, o, w, 0.0, 1.0, DVec3::splat(f64::NAN)),
            "light",
        ),
        (
            try_gamma(
                m,
                &Phase::HenyeyGreenstein { g: 1.2 },
                0.1,
                o,
                w,
                0.0,
                1.0,
                s,
            ),
            "asymmetry g",
        ),
    ];
    for (r, needle) in cases {
        let msg = r.unwrap_err().to_string();
        assert!(msg.contains(needle), "{msg:?} should name {needle}");
    }
    assert!(try_gamma(m, &p, 0.1, o, w, 0.0, 1.0, s).unwrap() > 0.0);
}
