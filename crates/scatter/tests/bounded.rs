//! Bounded convex media (docs/math.md §6): exact in-medium light paths, agreement with the
//! unbounded evaluator when the medium encloses everything, and the paper's constant-R error.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scatter::{ConvexShape, DVec3, Method, Phase, RModel, ScatterError, gamma, gamma_bounded};

fn shapes() -> Vec<ConvexShape> {
    vec![
        ConvexShape::aabb(DVec3::new(-1.0, -0.5, -2.0), DVec3::new(1.5, 1.0, 0.5)).unwrap(),
        ConvexShape::sphere(DVec3::new(0.2, -0.1, 0.3), 1.3).unwrap(),
        // Regular octahedron |x| + |y| + |z| ≤ 1.5, tilted normals unnormalised.
        ConvexShape::polyhedron(
            &[-1.0f64, 1.0]
                .iter()
                .flat_map(|&a| {
                    [-1.0f64, 1.0].iter().flat_map(move |&b| {
                        [-1.0f64, 1.0]
                            .iter()
                            .map(move |&c| (DVec3::new(a, b, c), 1.5))
                    })
                })
                .collect::<Vec<_>>(),
        )
        .unwrap(),
    ]
}

#[test]
fn in_medium_path_lengths_match_brute_force() {
    let mut rng = Pcg64::seed_from_u64(9);
    for shape in shapes() {
        for _ in 0..200 {
            let mut p = || {
                DVec3::new(
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-3.0..3.0),
                )
            };
            let (a, b) = (p(), p());
            let exact = shape.segment_length_inside(a, b);
            // Midpoint rule on 20 000 samples of the indicator: the error is at most one
            // sample per boundary crossing (two for a convex shape), 2/20 000 of |ab|.
            let n = 20_000;
            let inside = (0..n)
                .filter(|&i| shape.contains(a.lerp(b, (i as f64 + 0.5) / n as f64)))
                .count();
            let brute = inside as f64 / n as f64 * (b - a).length();
            assert!(
                (exact - brute).abs() <= 2.0 / n as f64 * (b - a).length() + 1e-12,
                "{shape:?} {a} {b}: {exact} vs {brute}"
            );
        }
    }
}

#[test]
fn enclosing_medium_matches_the_unbounded_evaluator() {
    // A medium containing the camera, the light and the whole segment: r_M = r and
    // x_entry = 0, so Γ_M = Γ.
    let big = [
        ConvexShape::aabb(DVec3::splat(-100.0), DVec3::splat(100.0)).unwrap(),
        ConvexShape::sphere(DVec3::ZERO, 100.0).unwrap(),
    ];
    let (o, w, s) = (
        DVec3::new(0.5, 0.2, 0.0),
        DVec3::new(0.6, 0.8, 0.0),
        DVec3::new(3.0, 2.0, 1.0),
    );
    for shape in &big {
        for p in Phase::study_set() {
            for m in [Method::Gl16, Method::Quadrature, Method::LogGl16x2] {
                let g = gamma(m, &p, 0.4, o, w, 0.5, 7.0, s);
                let gb = gamma_bounded(m, &p, 0.4, o, w, 0.5, 7.0, s, shape, 0.0, RModel::Exact)
                    .unwrap();
                // Same nodes, the exponent computed as kt(r + x) directly instead of through the
                // φ-form: agreement to rounding of the geometry (1e−12).
                assert!((g - gb).abs() <= 1e-12 * g, "{m} {p}: {g} vs {gb}");
            }
        }
    }
}

#[test]
fn gl_bounded_agrees_with_bounded_quadrature() {
    // Light outside a unit sphere, rays through it: GL-16 vs adaptive quadrature, both with
    // exact in-medium paths. r_M has kinks only where the light path is tangent, so GL-16
    // keeps its unbounded budget (≤ 3e−3).
    let sphere = ConvexShape::sphere(DVec3::ZERO, 1.0).unwrap();
    let s = DVec3::new(0.0, 2.5, 0.0);
    let mut rng = Pcg64::seed_from_u64(4);
    for _ in 0..100 {
        let o = DVec3::new(
            -3.0,
            rng.random_range(-0.9..0.9),
            rng.random_range(-0.9..0.9),
        );
        let w = (DVec3::new(
            0.0,
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
        ) - o)
            .normalize();
        let Some((t0, t1)) = sphere.ray_interval(o, w) else {
            continue;
        };
        for p in [Phase::Isotropic, Phase::HenyeyGreenstein { g: 0.7 }] {
            let q = gamma_bounded(
                Method::Quadrature,
                &p,
                0.5,
                o,
                w,
                t0,
                t1,
                s,
                &sphere,
                t0,
                RModel::Exact,
            )
            .unwrap();
            let g = gamma_bounded(
                Method::Gl16,
                &p,
                0.5,
                o,
                w,
                t0,
                t1,
                s,
                &sphere,
                t0,
                RModel::Exact,
            )
            .unwrap();
            assert!((g - q).abs() <= 3e-3 * q, "{p}: {g} vs {q}");
        }
    }
}

#[test]
fn constant_r_error_is_reported_and_grows_with_kt() {
    // docs/math.md §6: unit sphere, light outside at distance 2.5, R = 0.916 (the volume mean of
    // the in-medium light path r_M(X) = |[X, S] ∩ M| for this light, as tabulated there), 250
    // rays. The paper's model is only good for optically thin media.
    let sphere = ConvexShape::sphere(DVec3::ZERO, 1.0).unwrap();
    let s = DVec3::new(0.0, 2.5, 0.0);
    let mut rng = Pcg64::seed_from_u64(6);
    let mut medians = vec![];
    for kt in [0.05, 0.25, 0.5, 1.0] {
        let mut errs = vec![];
        while errs.len() < 250 {
            let o = DVec3::new(
                rng.random_range(-4.0..4.0),
                rng.random_range(-4.0..4.0),
                -4.0,
            );
            let w = (DVec3::new(
                rng.random_range(-0.7..0.7),
                rng.random_range(-0.7..0.7),
                rng.random_range(-0.7..0.7),
            ) - o)
                .normalize();
            let Some((t0, t1)) = sphere.ray_interval(o, w) else {
                continue;
            };
            let p = Phase::Isotropic;
            let exact = gamma_bounded(
                Method::Quadrature,
                &p,
                kt,
                o,
                w,
                t0,
                t1,
                s,
                &sphere,
                t0,
                RModel::Exact,
            )
            .unwrap();
            let approx = gamma_bounded(
                Method::Quadrature,
                &p,
                kt,
                o,
                w,
                t0,
                t1,
                s,
                &sphere,
                t0,
                RModel::ConstantR(0.916),
            )
            .unwrap();
            errs.push((approx - exact).abs() / exact);
        }
        errs.sort_by(f64::total_cmp);
        let median = errs[errs.len() / 2];
        println!(
            "constant-R (R = 0.916) kt = {kt}: median {median:.3e}, max {:.3e}",
            errs[errs.len() - 1]
        );
        medians.push(median);
    }
    // docs/math.md §6 lists medians of 2.1%, 10.5%, 20%, 37%: the same growth, and the thinnest
    // medium within a few percent.
    assert!(medians.windows(2).all(|w| w[1] > w[0]), "{medians:?}");
    assert!(medians[0] < 0.05 && medians[3] > 0.15, "{medians:?}");
}

#[test]
fn taylor4_needs_constant_r_and_bad_bounded_input_is_an_error() {
    let shape = ConvexShape::sphere(DVec3::ZERO, 1.0).unwrap();
    let (o, w, s) = (
        DVec3::new(-3.0, 0.0, 0.0),
        DVec3::X,
        DVec3::new(0.0, 2.0, 0.0),
    );
    let r = gamma_bounded(
        Method::Taylor4,
        &Phase::Isotropic,
        0.1,
        o,
        w,
        2.0,
        4.0,
        s,
        &shape,
        2.0,
        RModel::Exact,
    );
    assert!(matches!(r, Err(ScatterError::Unsupported { .. })));
    // With constant R the paper's bounded formula is available and close to quadrature for a
    // thin medium (the Taylor error itself stays below 10% on this central ray).
    let t = gamma_bounded(
        Method::Taylor4,
        &Phase::Isotropic,
        0.1,
        o,
        w,
        2.0,
        4.0,
        s,
        &shape,
        2.0,
        RModel::ConstantR(1.0),
    )
    .unwrap();
    let q = gamma_bounded(
        Method::Quadrature,
        &Phase::Isotropic,
        0.1,
        o,
        w,
        2.0,
        4.0,
        s,
        &shape,
        2.0,
        RModel::ConstantR(1.0),
    )
    .unwrap();
    assert!((t - q).abs() < 0.1 * q, "{t} vs {q}");
    let e = gamma_bounded(
        Method::Gl16,
        &Phase::Isotropic,
        0.1,
        o,
        w,
        2.0,
        4.0,
        s,
        &shape,
        -1.0,
        RModel::Exact,
    );
    assert!(e.unwrap_err().to_string().contains("x_entry"));
    let e = gamma_bounded(
        Method::Gl16,
        &Phase::Isotropic,
        0.1,
        o,
        w,
        2.0,
        4.0,
        s,
        &shape,
        2.0,
        RModel::ConstantR(f64::NAN),
    );
    assert!(e.unwrap_err().to_string().contains("R ="));
}
