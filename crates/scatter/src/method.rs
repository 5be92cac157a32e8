//! The names of the in-scattering evaluators Γ.
//!
//! | name | what | precision |
//! |---|---|---|
//! | `taylor4` | the paper's degree-4 Taylor expansion about θ = 0 with the annex coefficients (docs/math.md §4) | f64 |
//! | `gl8`, `gl16` | Gauss–Legendre with 8 / 16 nodes in the cancellation-free φ-form (docs/math.md §7a) | f64 |
//! | `gl8-f32`, `gl16-f32` | the same in single precision (what the GPU runs) | f32 |
//! | `exact` | E1 closed form (docs/math.md §7c) where it is stable, adaptive quadrature elsewhere | f64 |
//! | `quadrature` | globally adaptive Gauss–Kronrod (ground truth, ~1e−12 relative) | f64 |
//! | `log-gl16x2` | beyond the paper: 2 × 16 Gauss–Legendre nodes in log-pole variables, ≤ 1e−5 (see [`crate::logpole`]) | f64 |
//! | `log-gl16x2-f32` | the same in single precision | f32 |

use crate::ScatterError;

/// An in-scattering evaluator, selectable by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// The paper's degree-4 Taylor polynomial about θ = 0 (f64).
    Taylor4,
    /// 8-node Gauss–Legendre, φ-form, f64.
    Gl8,
    /// 16-node Gauss–Legendre, φ-form, f64.
    Gl16,
    /// 8-node Gauss–Legendre, φ-form, f32.
    Gl8F32,
    /// 16-node Gauss–Legendre, φ-form, f32 (the GPU evaluator).
    Gl16F32,
    /// Closed form with the exponential integral E1 (isotropic, Rayleigh, hazy, murky) where the
    /// recurrence is stable; adaptive quadrature otherwise (always for Henyey–Greenstein).
    Exact,
    /// Globally adaptive Gauss–Kronrod quadrature (the ground truth).
    Quadrature,
    /// Beyond the paper: 2 × 16 Gauss–Legendre nodes in log-pole variables, f64.
    LogGl16x2,
    /// [`Method::LogGl16x2`] in f32.
    LogGl16x2F32,
}

impl Method {
    /// Every evaluator, in report order.
    pub const ALL: [Method; 9] = [
        Method::Taylor4,
        Method::Gl8,
        Method::Gl16,
        Method::Gl8F32,
        Method::Gl16F32,
        Method::Exact,
        Method::Quadrature,
        Method::LogGl16x2,
        Method::LogGl16x2F32,
    ];

    /// The evaluator's name, as [`Method::parse`] reads it.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Taylor4 => "taylor4",
            Method::Gl8 => "gl8",
            Method::Gl16 => "gl16",
            Method::Gl8F32 => "gl8-f32",
            Method::Gl16F32 => "gl16-f32",
            Method::Exact => "exact",
            Method::Quadrature => "quadrature",
            Method::LogGl16x2 => "log-gl16x2",
            Method::LogGl16x2F32 => "log-gl16x2-f32",
        }
    }

    /// Parses a name of [`Method::ALL`] (ASCII case and surrounding whitespace ignored).
    pub fn parse(name: &str) -> Result<Method, ScatterError> {
        let lower = name.trim().to_ascii_lowercase();
        Method::ALL
            .into_iter()
            .find(|m| m.name() == lower)
            .ok_or_else(|| ScatterError::UnknownMethod {
                name: name.trim().to_string(),
                expected: Method::ALL.map(|m| m.name()).join(", "),
            })
    }

    /// Whether the evaluator computes in single precision.
    pub fn is_f32(&self) -> bool {
        matches!(
            self,
            Method::Gl8F32 | Method::Gl16F32 | Method::LogGl16x2F32
        )
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Method {
    type Err = ScatterError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Method::parse(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_is_an_error() {
        for m in Method::ALL {
            assert_eq!(Method::parse(m.name()).unwrap(), m);
        }
        let err = Method::parse("gl12").unwrap_err().to_string();
        assert!(err.contains("gl12") && err.contains("gl16-f32"), "{err}");
    }
}
