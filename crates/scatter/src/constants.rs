//! Numerical constants shared by the CPU evaluators and the GPU shaders: Gauss–Legendre nodes
//! and weights, the paper's Taylor-4 coefficient polynomials, and the h clamp.
//!
//! The constants are defined once, here; [`wgsl_constants`] prints them as WGSL `const`
//! declarations so a shader can include the exact same numbers (the GPU crate generates its
//! WGSL prelude from it, and tests compare the two evaluators).
//!
//! Gauss–Legendre nodes are the roots of the Legendre polynomial P_N on [−1, 1], ascending, with
//! weights w_k = 2 / ((1 − x_k²) P_N'(x_k)²) (Abramowitz & Stegun 25.4.29), computed to 50
//! digits by Newton's method and rounded to f64. The Gauss–Kronrod 7/15 pair is QUADPACK's
//! (Piessens et al. 1983).

/// Smallest distance h from the light to the view line, scene units (1e−6). Γ ∝ 1/h diverges
/// on rays through a point source; every evaluator replaces h by max(h, H_MIN), which amounts to
/// giving the source a radius of H_MIN. Choose scene units so that this is below the size of
/// anything that matters.
pub const H_MIN: f64 = 1e-6;

/// 8-point Gauss–Legendre nodes on [−1, 1], ascending.
pub const GL8_NODES: [f64; 8] = [
    -0.9602898564975363,
    -0.7966664774136267,
    -0.525532409916329,
    -0.1834346424956498,
    0.1834346424956498,
    0.525532409916329,
    0.7966664774136267,
    0.9602898564975363,
];

/// 8-point Gauss–Legendre weights (sum 2), in the order of [`GL8_NODES`].
pub const GL8_WEIGHTS: [f64; 8] = [
    0.10122853629037626,
    0.22238103445337448,
    0.31370664587788727,
    0.362683783378362,
    0.362683783378362,
    0.31370664587788727,
    0.22238103445337448,
    0.10122853629037626,
];

/// 16-point Gauss–Legendre nodes on [−1, 1], ascending.
pub const GL16_NODES: [f64; 16] = [
    -0.9894009349916499,
    -0.9445750230732326,
    -0.8656312023878318,
    -0.755404408355003,
    -0.6178762444026438,
    -0.45801677765722737,
    -0.2816035507792589,
    -0.09501250983763744,
    0.09501250983763744,
    0.2816035507792589,
    0.45801677765722737,
    0.6178762444026438,
    0.755404408355003,
    0.8656312023878318,
    0.9445750230732326,
    0.9894009349916499,
];

/// 16-point Gauss–Legendre weights (sum 2), in the order of [`GL16_NODES`].
pub const GL16_WEIGHTS: [f64; 16] = [
    0.027152459411754096,
    0.062253523938647894,
    0.09515851168249279,
    0.12462897125553388,
    0.14959598881657674,
    0.16915651939500254,
    0.18260341504492358,
    0.1894506104550685,
    0.1894506104550685,
    0.18260341504492358,
    0.16915651939500254,
    0.14959598881657674,
    0.12462897125553388,
    0.09515851168249279,
    0.062253523938647894,
    0.027152459411754096,
];

/// Kronrod-15 abscissae on [0, 1] (QUADPACK `qk15`): odd entries 1, 3, 5 are the Gauss-7
/// abscissae, the last is 0.
#[allow(clippy::excessive_precision)] // QUADPACK's published digits, kept as quoted.
pub(crate) const GK15_X: [f64; 8] = [
    0.991455371120812639206854697526329,
    0.949107912342758524526189684047851,
    0.864864423359769072789712788640926,
    0.741531185599394439863864773280788,
    0.586087235467691130294144845693013,
    0.405845151377397166906606412076961,
    0.207784955007898467600689403773245,
    0.0,
];

/// Kronrod-15 weights for [`GK15_X`].
#[allow(clippy::excessive_precision)] // QUADPACK's published digits, kept as quoted.
pub(crate) const GK15_WK: [f64; 8] = [
    0.022935322010529224963732008058970,
    0.063092092629978553290700663189204,
    0.104790010322250183839876322541518,
    0.140653259715525918745189590510238,
    0.169004726639267902826583426598550,
    0.190350578064785409913256402421014,
    0.204432940075298892414161999234649,
    0.209482141084727828012999174891714,
];

/// Gauss-7 weights for the abscissae `GK15_X[1], GK15_X[3], GK15_X[5], GK15_X[7]`.
#[allow(clippy::excessive_precision)] // QUADPACK's published digits, kept as quoted.
pub(crate) const G7_W: [f64; 4] = [
    0.129484966168869693270611432679082,
    0.279705391489276667901467771423780,
    0.381830050505118944950369775488975,
    0.417959183673469387755102040816327,
];

/// The paper's degree-4 expansion (docs/math.md §4): e^{−u t(θ)} = e^{−u} Σ_i P_i(u) θ^i + O(θ⁵),
/// t(θ) = tan(π/4 + θ/2). Row i holds the coefficients of the polynomial P_i in u, lowest power
/// first: P_0 = 1, P_1 = −u, P_2 = u(u−1)/2, P_3 = −u(u−1)(u−2)/6, P_4 = u(u³−6u²+11u−5)/24.
pub const TAYLOR4_EXP_T: [[f64; 5]; 5] = [
    [1.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, -1.0, 0.0, 0.0, 0.0],
    [0.0, -0.5, 0.5, 0.0, 0.0],
    [0.0, -1.0 / 3.0, 0.5, -1.0 / 6.0, 0.0],
    [0.0, -5.0 / 24.0, 11.0 / 24.0, -0.25, 1.0 / 24.0],
];

/// The bounded-medium variant (docs/math.md §6, the paper's constant-R model):
/// e^{−u tan θ} = Σ_i Q_i(u) θ^i + O(θ⁵), Q_0 = 1, Q_1 = −u, Q_2 = u²/2, Q_3 = −(u/3 + u³/6),
/// Q_4 = u²/3 + u⁴/24; rows as in [`TAYLOR4_EXP_T`].
pub const TAYLOR4_EXP_TAN: [[f64; 5]; 5] = [
    [1.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, -1.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.5, 0.0, 0.0],
    [0.0, -1.0 / 3.0, 0.0, -1.0 / 6.0, 0.0],
    [0.0, 0.0, 1.0 / 3.0, 0.0, 1.0 / 24.0],
];

/// Evaluates the five polynomials of a Taylor table at u.
pub fn taylor4_polys(table: &[[f64; 5]; 5], u: f64) -> [f64; 5] {
    table.map(|row| row.iter().rev().fold(0.0, |acc, c| acc * u + c))
}

fn wgsl_array(name: &str, doc: &str, values: &[f64]) -> String {
    let body: Vec<String> = values.iter().map(|v| format!("{:?}", *v as f32)).collect();
    format!(
        "// {doc}\nconst {name} = array<f32, {}>({});\n",
        values.len(),
        body.join(", ")
    )
}

/// WGSL `const` declarations of the constants above, generated from the Rust values (f32):
/// `H_MIN`, `GL8_NODES`, `GL8_WEIGHTS`, `GL16_NODES`, `GL16_WEIGHTS`, `TAYLOR4_EXP_T` and
/// `TAYLOR4_EXP_TAN` (each flattened row-major as `array<f32, 25>`, row i = P_i's coefficients,
/// lowest power first).
pub fn wgsl_constants() -> String {
    let mut s = String::from(
        "// Generated by crepuscular-scatter's wgsl_constants(); do not edit by hand.\n",
    );
    s += &format!(
        "// Smallest light-to-view-line distance h (scene units).\nconst H_MIN: f32 = {:?};\n",
        H_MIN as f32
    );
    s += &wgsl_array("GL8_NODES", "Gauss-Legendre 8 nodes on [-1, 1]", &GL8_NODES);
    s += &wgsl_array("GL8_WEIGHTS", "Gauss-Legendre 8 weights", &GL8_WEIGHTS);
    s += &wgsl_array(
        "GL16_NODES",
        "Gauss-Legendre 16 nodes on [-1, 1]",
        &GL16_NODES,
    );
    s += &wgsl_array("GL16_WEIGHTS", "Gauss-Legendre 16 weights", &GL16_WEIGHTS);
    let flat = |t: &[[f64; 5]; 5]| t.iter().flatten().copied().collect::<Vec<_>>();
    s += &wgsl_array(
        "TAYLOR4_EXP_T",
        "exp(-u t(theta)) = exp(-u) sum_i P_i(u) theta^i; row i = P_i coefficients, lowest power first",
        &flat(&TAYLOR4_EXP_T),
    );
    s += &wgsl_array(
        "TAYLOR4_EXP_TAN",
        "exp(-u tan(theta)) = sum_i Q_i(u) theta^i; row i = Q_i coefficients, lowest power first",
        &flat(&TAYLOR4_EXP_TAN),
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫_{-1}^{1} x^k dx.
    fn moment(k: u32) -> f64 {
        if k % 2 == 1 {
            0.0
        } else {
            2.0 / (k as f64 + 1.0)
        }
    }

    #[test]
    fn gauss_legendre_rules_are_exact_to_degree_2n_minus_1() {
        for (nodes, weights) in [
            (&GL8_NODES[..], &GL8_WEIGHTS[..]),
            (&GL16_NODES[..], &GL16_WEIGHTS[..]),
        ] {
            let n = nodes.len() as u32;
            for k in 0..2 * n {
                let q: f64 = nodes
                    .iter()
                    .zip(weights)
                    .map(|(x, w)| w * x.powi(k as i32))
                    .sum();
                // Exact in exact arithmetic; f64 rounding of 16-digit constants leaves ~1e−15.
                assert!((q - moment(k)).abs() < 2e-15, "n={n} k={k}: {q}");
            }
            // Degree 2n is not integrated exactly: the constants really are an n-point rule.
            let q: f64 = nodes
                .iter()
                .zip(weights)
                .map(|(x, w)| w * x.powi(2 * n as i32))
                .sum();
            assert!((q - moment(2 * n)).abs() > 1e-10);
        }
    }

    #[test]
    fn kronrod_15_is_exact_to_degree_22_and_gauss_7_to_13() {
        let kq = |k: i32| -> f64 {
            (0..8)
                .map(|i| {
                    let x = GK15_X[i];
                    let w = GK15_WK[i];
                    if x == 0.0 {
                        w * if k == 0 { 1.0 } else { 0.0 }
                    } else {
                        w * (x.powi(k) + (-x).powi(k))
                    }
                })
                .sum()
        };
        let gq = |k: i32| -> f64 {
            (0..4)
                .map(|j| {
                    let x = GK15_X[2 * j + 1];
                    let w = G7_W[j];
                    if x == 0.0 {
                        w * if k == 0 { 1.0 } else { 0.0 }
                    } else {
                        w * (x.powi(k) + (-x).powi(k))
                    }
                })
                .sum()
        };
        for k in 0..=22 {
            // 33-digit constants rounded to f64: error at rounding level.
            assert!((kq(k) - moment(k as u32)).abs() < 2e-15, "K15 k={k}");
        }
        for k in 0..=13 {
            assert!((gq(k) - moment(k as u32)).abs() < 2e-15, "G7 k={k}");
        }
    }

    #[test]
    fn taylor_table_matches_the_expansion() {
        // Compare Σ P_i(u) θ^i e^{−u} with e^{−u t(θ)} at small θ: the remainder is O(θ⁵), so
        // halving θ must divide the error by ≈ 32 (accept > 20 for the θ⁶ term).
        for u in [0.0, 0.3, 3.0] {
            for (table, f) in [
                (
                    &TAYLOR4_EXP_T,
                    (|u: f64, th: f64| {
                        (-u * (std::f64::consts::FRAC_PI_4 + th / 2.0).tan()).exp() * u.exp()
                    }) as fn(f64, f64) -> f64,
                ),
                (&TAYLOR4_EXP_TAN, |u: f64, th: f64| (-u * th.tan()).exp()),
            ] {
                let p = taylor4_polys(table, u);
                let err = |th: f64| {
                    let poly = p.iter().rev().fold(0.0, |acc, c| acc * th + c);
                    (f(u, th) - poly).abs()
                };
                let (e1, e2) = (err(0.02), err(0.01));
                assert!(e2 < 1e-15 || e1 / e2 > 20.0, "u={u}: {e1} {e2}");
            }
        }
    }

    #[test]
    fn wgsl_has_every_constant_with_its_length() {
        let s = wgsl_constants();
        for (name, n) in [
            ("GL8_NODES", 8),
            ("GL8_WEIGHTS", 8),
            ("GL16_NODES", 16),
            ("GL16_WEIGHTS", 16),
            ("TAYLOR4_EXP_T", 25),
            ("TAYLOR4_EXP_TAN", 25),
        ] {
            let line = s
                .lines()
                .find(|l| l.starts_with(&format!("const {name} ")))
                .unwrap_or_else(|| panic!("{name} missing"));
            assert!(line.contains(&format!("array<f32, {n}>")), "{line}");
            let inner = line.split_once(">(").unwrap().1.trim_end_matches(");");
            assert_eq!(inner.split(", ").count(), n, "{line}");
            for v in inner.split(", ") {
                v.parse::<f32>().unwrap();
            }
        }
        assert!(s.contains("const H_MIN: f32 = 1e-6;"));
    }
}
