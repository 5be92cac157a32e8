//! Phase functions p(cos α), normalised so that ∫ p dΩ = 1 over the sphere.
//!
//! The scattering angle α is measured between the light's direction of travel (from the light S
//! to the scattering point X) and the direction toward the camera, so `cos α = 1` is forward
//! scattering (docs/math.md §1). The five phase functions of the paper's setting
//! (Biri, Arquès & Michelin 2006, annex; docs/math.md §4):
//!
//! | name | p(μ), μ = cos α |
//! |---|---|
//! | isotropic | 1 / 4π |
//! | Rayleigh | 3 (1 + μ²) / 16π |
//! | Henyey–Greenstein(g) | (1 − g²) / (4π (1 + g² − 2gμ)^{3/2}) |
//! | hazy Mie | (1 + 9 ((1 + μ)/2)^8) / 8π |
//! | murky Mie | 33 (1 + 50 ((1 + μ)/2)^32) / 332π |
//!
//! The hazy and murky normalisations follow from ∫₋₁¹ ((1+μ)/2)^n dμ = 2/(n+1) (docs/math.md §4);
//! the hazy/murky lobes are those of Nishita et al. as used by the paper.
//!
//! Besides `eval(μ)`, the evaluators use a cancellation-free form in terms of the half angle of
//! φ = angle between the view direction ω and SX (docs/math.md §7a): with
//! w = (1 + μ)/2 = sin²(φ/2) and w̄ = (1 − μ)/2 = cos²(φ/2), the HG denominator is written
//! (1 − g)² + 4g w̄, which stays accurate at the forward peak (w̄ → 0).

use std::f64::consts::PI;

use crate::ScatterError;

/// A phase function (normalised: ∫ p dΩ = 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Phase {
    /// p = 1/4π.
    Isotropic,
    /// p = 3(1 + cos²α)/16π (molecules).
    Rayleigh,
    /// Henyey–Greenstein with asymmetry `g` (−1 < g < 1; g > 0 scatters forward).
    /// Construct it with [`Phase::henyey_greenstein`] to have `g` checked.
    HenyeyGreenstein {
        /// Mean cosine of the scattering angle, dimensionless, −1 < g < 1.
        g: f64,
    },
    /// Hazy Mie lobe: (1 + 9((1 + cos α)/2)^8)/8π.
    HazyMie,
    /// Murky Mie lobe: 33(1 + 50((1 + cos α)/2)^32)/332π.
    MurkyMie,
}

const INV_4PI: f64 = 1.0 / (4.0 * PI);
const RAYLEIGH_K: f64 = 3.0 / (16.0 * PI);
const HAZY_K: f64 = 1.0 / (8.0 * PI);
const MURKY_K: f64 = 33.0 / (332.0 * PI);

impl Phase {
    /// Henyey–Greenstein with asymmetry `g`; `|g| >= 1` or NaN is an error naming `g`.
    pub fn henyey_greenstein(g: f64) -> Result<Phase, ScatterError> {
        if g.is_finite() && g.abs() < 1.0 {
            Ok(Phase::HenyeyGreenstein { g })
        } else {
            Err(ScatterError::InvalidAsymmetry { g })
        }
    }

    /// Checks the parameters of a phase function built directly from the enum.
    pub fn validate(&self) -> Result<(), ScatterError> {
        match *self {
            Phase::HenyeyGreenstein { g } => Phase::henyey_greenstein(g).map(|_| ()),
            _ => Ok(()),
        }
    }

    /// Parses `"isotropic"`, `"rayleigh"`, `"hg:G"` (−1 < G < 1), `"hazy"` or `"murky"`
    /// (surrounding whitespace and ASCII case are ignored).
    pub fn parse(name: &str) -> Result<Phase, ScatterError> {
        let trimmed = name.trim();
        let lower = trimmed.to_ascii_lowercase();
        match lower.as_str() {
            "isotropic" => return Ok(Phase::Isotropic),
            "rayleigh" => return Ok(Phase::Rayleigh),
            "hazy" => return Ok(Phase::HazyMie),
            "murky" => return Ok(Phase::MurkyMie),
            _ => {}
        }
        if let Some(rest) = lower.strip_prefix("hg:") {
            let g: f64 = rest
                .trim()
                .parse()
                .map_err(|_| ScatterError::MalformedAsymmetry {
                    name: trimmed.to_string(),
                })?;
            return Phase::henyey_greenstein(g);
        }
        Err(ScatterError::UnknownPhase {
            name: trimmed.to_string(),
        })
    }

    /// The name [`Phase::parse`] reads back: `"isotropic"`, `"rayleigh"`, `"hg:0.7"`, `"hazy"`,
    /// `"murky"` (the shortest decimal that round-trips `g`).
    pub fn name(&self) -> String {
        match *self {
            Phase::Isotropic => "isotropic".into(),
            Phase::Rayleigh => "rayleigh".into(),
            Phase::HenyeyGreenstein { g } => format!("hg:{g}"),
            Phase::HazyMie => "hazy".into(),
            Phase::MurkyMie => "murky".into(),
        }
    }

    /// The seven phase functions of the accuracy study (docs/math.md §8): isotropic, Rayleigh,
    /// HG 0.3, 0.7, 0.9, hazy, murky.
    pub fn study_set() -> [Phase; 7] {
        [
            Phase::Isotropic,
            Phase::Rayleigh,
            Phase::HenyeyGreenstein { g: 0.3 },
            Phase::HenyeyGreenstein { g: 0.7 },
            Phase::HenyeyGreenstein { g: 0.9 },
            Phase::HazyMie,
            Phase::MurkyMie,
        ]
    }

    /// p(cos α) per steradian; `cos_alpha = 1` is forward scattering. Values outside [−1, 1]
    /// are clamped.
    pub fn eval(&self, cos_alpha: f64) -> f64 {
        let mu = cos_alpha.clamp(-1.0, 1.0);
        self.eval_w(0.5 * (1.0 + mu), 0.5 * (1.0 - mu))
    }

    /// p in terms of w = (1 + cos α)/2 and w̄ = (1 − cos α)/2 (both in [0, 1], w + w̄ = 1),
    /// computed separately by the caller so the forward peak (w̄ → 0) keeps full precision.
    #[inline]
    pub fn eval_w(&self, w: f64, w_bar: f64) -> f64 {
        match *self {
            Phase::Isotropic => INV_4PI,
            Phase::Rayleigh => {
                let mu = w - w_bar;
                RAYLEIGH_K * (1.0 + mu * mu)
            }
            Phase::HenyeyGreenstein { g } => {
                let a = 1.0 - g;
                let den = a * a + 4.0 * g * w_bar;
                INV_4PI * (1.0 - g * g) / (den * den.sqrt())
            }
            Phase::HazyMie => {
                let w2 = w * w;
                let w4 = w2 * w2;
                HAZY_K * (1.0 + 9.0 * w4 * w4)
            }
            Phase::MurkyMie => {
                let w2 = w * w;
                let w4 = w2 * w2;
                let w8 = w4 * w4;
                let w16 = w8 * w8;
                MURKY_K * (1.0 + 50.0 * w16 * w16)
            }
        }
    }

    /// [`Phase::eval`] in single precision.
    pub fn eval_f32(&self, cos_alpha: f32) -> f32 {
        let mu = cos_alpha.clamp(-1.0, 1.0);
        self.eval_w_f32(0.5 * (1.0 + mu), 0.5 * (1.0 - mu))
    }

    /// [`Phase::eval_w`] in single precision.
    #[inline]
    pub fn eval_w_f32(&self, w: f32, w_bar: f32) -> f32 {
        const INV_4PI_F: f32 = INV_4PI as f32;
        match *self {
            Phase::Isotropic => INV_4PI_F,
            Phase::Rayleigh => {
                let mu = w - w_bar;
                RAYLEIGH_K as f32 * (1.0 + mu * mu)
            }
            Phase::HenyeyGreenstein { g } => {
                let g = g as f32;
                let a = 1.0 - g;
                let den = a * a + 4.0 * g * w_bar;
                INV_4PI_F * (1.0 - g * g) / (den * den.sqrt())
            }
            Phase::HazyMie => {
                let w2 = w * w;
                let w4 = w2 * w2;
                HAZY_K as f32 * (1.0 + 9.0 * w4 * w4)
            }
            Phase::MurkyMie => {
                let w2 = w * w;
                let w4 = w2 * w2;
                let w8 = w4 * w4;
                let w16 = w8 * w8;
                MURKY_K as f32 * (1.0 + 50.0 * w16 * w16)
            }
        }
    }

    /// The largest value of p over the sphere (used to bound quadrature tails).
    pub fn max_value(&self) -> f64 {
        match *self {
            Phase::HenyeyGreenstein { g } => self.eval(g.signum()),
            Phase::Isotropic => INV_4PI,
            _ => self.eval(1.0).max(self.eval(-1.0)),
        }
    }

    /// Taylor coefficients b_0..b_4 of θ ↦ p(cos α(θ)) about θ = 0, where cos α = −sin θ
    /// (θ is the angle at the light from the foot T of the perpendicular, docs/math.md §3):
    /// p(π/2 + θ) = Σ b_i θ^i + O(θ⁵). These are the phase factors of the paper's degree-4
    /// expansion (docs/math.md §4); they are exact series products, not fits.
    pub fn taylor4_series(&self) -> [f64; 5] {
        // μ(θ) = −sin θ, w = (1 + μ)/2.
        let sin = Series([0.0, 1.0, 0.0, -1.0 / 6.0, 0.0]);
        let mu = sin.scale(-1.0);
        match *self {
            Phase::Isotropic => Series::constant(INV_4PI).0,
            Phase::Rayleigh => mu.mul(&mu).add_constant(1.0).scale(RAYLEIGH_K).0,
            Phase::HenyeyGreenstein { g } => {
                // (1 + g² − 2gμ)^{−3/2} = A^{−3/2} (1 + ε/A)^{−3/2}, ε = −2gμ.
                let a = 1.0 + g * g;
                let eps = mu.scale(-2.0 * g / a);
                let pow = eps.binomial_pow(-1.5);
                pow.scale(INV_4PI * (1.0 - g * g) / (a * a.sqrt())).0
            }
            Phase::HazyMie => {
                let w = mu.add_constant(1.0).scale(0.5);
                w.powi(8).scale(9.0).add_constant(1.0).scale(HAZY_K).0
            }
            Phase::MurkyMie => {
                let w = mu.add_constant(1.0).scale(0.5);
                w.powi(32).scale(50.0).add_constant(1.0).scale(MURKY_K).0
            }
        }
    }
}

impl std::fmt::Display for Phase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

impl std::str::FromStr for Phase {
    type Err = ScatterError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Phase::parse(s)
    }
}

/// A power series in θ truncated after degree 4 (the paper's expansion order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Series(pub [f64; 5]);

impl Series {
    pub(crate) fn constant(c: f64) -> Series {
        Series([c, 0.0, 0.0, 0.0, 0.0])
    }
    pub(crate) fn scale(&self, s: f64) -> Series {
        Series(self.0.map(|c| c * s))
    }
    pub(crate) fn add_constant(&self, c: f64) -> Series {
        let mut out = self.0;
        out[0] += c;
        Series(out)
    }
    pub(crate) fn mul(&self, other: &Series) -> Series {
        let mut out = [0.0; 5];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in other.0.iter().enumerate().take(5 - i) {
                out[i + j] += a * b;
            }
        }
        Series(out)
    }
    pub(crate) fn powi(&self, n: u32) -> Series {
        let mut out = Series::constant(1.0);
        for _ in 0..n {
            out = out.mul(self);
        }
        out
    }
    /// (1 + s)^e for a series s with zero constant term.
    pub(crate) fn binomial_pow(&self, e: f64) -> Series {
        debug_assert!(self.0[0] == 0.0);
        let mut out = Series::constant(1.0);
        let mut term = Series::constant(1.0);
        let mut coef = 1.0;
        for k in 1..5 {
            term = term.mul(self);
            coef *= (e - (k as f64 - 1.0)) / k as f64;
            for i in 0..5 {
                out.0[i] += coef * term.0[i];
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_name_round_trip() {
        for p in Phase::study_set() {
            assert_eq!(Phase::parse(&p.name()).unwrap(), p);
        }
        assert_eq!(
            Phase::parse(" HG:-0.25 ").unwrap(),
            Phase::HenyeyGreenstein { g: -0.25 }
        );
    }

    #[test]
    fn bad_names_and_parameters_are_errors() {
        assert!(matches!(
            Phase::parse("hg:1"),
            Err(ScatterError::InvalidAsymmetry { g }) if g == 1.0
        ));
        assert!(matches!(
            Phase::parse("hg:-1.5"),
            Err(ScatterError::InvalidAsymmetry { .. })
        ));
        assert!(matches!(
            Phase::parse("hg:NaN"),
            Err(ScatterError::InvalidAsymmetry { .. })
        ));
        assert!(matches!(
            Phase::parse("hg:abc"),
            Err(ScatterError::MalformedAsymmetry { .. })
        ));
        assert!(matches!(
            Phase::parse("mie"),
            Err(ScatterError::UnknownPhase { .. })
        ));
        let msg = Phase::henyey_greenstein(f64::NAN).unwrap_err().to_string();
        assert!(msg.contains("asymmetry g"), "{msg}");
    }

    #[test]
    fn f32_matches_f64() {
        for p in Phase::study_set() {
            for i in 0..=200 {
                let mu = -1.0 + i as f64 / 100.0;
                let a = p.eval(mu);
                let b = p.eval_f32(mu as f32) as f64;
                // f32 rounding of μ amplified by the steepest lobe (HG 0.9: d ln p/dμ ≤ 3g/(1−g)² ≈ 270)
                // plus a few ulps of arithmetic: 270 × 6e−8 ≈ 2e−5.
                assert!((a - b).abs() <= 2e-5 * a, "{p} mu={mu}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn taylor_series_matches_function_to_fifth_order() {
        for p in Phase::study_set().into_iter().chain([
            Phase::HenyeyGreenstein { g: -0.6 },
            Phase::HenyeyGreenstein { g: 0.0 },
        ]) {
            let b = p.taylor4_series();
            let err = |th: f64| {
                let poly = b.iter().rev().fold(0.0, |acc, c| acc * th + c);
                (p.eval(-th.sin()) - poly).abs()
            };
            // A truncated series leaves an O(θ⁵) remainder: halving θ must divide the error by
            // about 2⁵ = 32 (we accept > 20 to allow the θ⁶ term) unless it is already at
            // rounding level (1e−15 of p).
            for th in [2e-2, -2e-2] {
                let (e1, e2) = (err(th), err(th / 2.0));
                let floor = 1e-15 * p.max_value();
                assert!(
                    e2 <= floor || e1 / e2 > 20.0,
                    "{p}: err({th}) = {e1}, err({}) = {e2}",
                    th / 2.0
                );
            }
        }
    }

    #[test]
    fn hg_series_matches_math_md_closed_forms() {
        // docs/math.md §4 lists the HG coefficients (times 1/4π) in closed form.
        for g in [0.3f64, 0.7, 0.9, -0.4] {
            let a = 1.0 + g * g;
            let expected = [
                (1.0 - g * g) / a.powf(1.5),
                -3.0 * g * (1.0 - g * g) / a.powf(2.5),
                15.0 * g * g * (1.0 - g * g) / (2.0 * a.powf(3.5)),
                g * (1.0 - g * g) * (g.powi(4) - 33.0 * g * g + 1.0) / (2.0 * a.powf(4.5)),
                -5.0 * g * g * (1.0 - g * g) * (4.0 * g.powi(4) - 55.0 * g * g + 4.0)
                    / (8.0 * a.powf(5.5)),
            ];
            let got = Phase::HenyeyGreenstein { g }.taylor4_series();
            for i in 0..5 {
                // Both are a handful of flops from the same inputs: agreement to 1e−13 of the
                // leading coefficient.
                assert!(
                    (got[i] * 4.0 * PI - expected[i]).abs() <= 1e-13 * expected[0].abs(),
                    "g={g} i={i}: {} vs {}",
                    got[i] * 4.0 * PI,
                    expected[i]
                );
            }
        }
        // Hazy, times 8π: 265/256, −9/32, 63/64, −123/64, 273/128 (docs/math.md §4).
        let hazy = Phase::HazyMie.taylor4_series();
        let expected = [
            265.0 / 256.0,
            -9.0 / 32.0,
            63.0 / 64.0,
            -123.0 / 64.0,
            273.0 / 128.0,
        ];
        for i in 0..5 {
            // Exact rationals computed in floating point: a few ulps.
            assert!(
                (hazy[i] * 8.0 * PI - expected[i]).abs() < 1e-13,
                "hazy i={i}"
            );
        }
    }
}
