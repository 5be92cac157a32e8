//! A homogeneous participating medium: RGB extinction `kt`, RGB `albedo`, a phase function and
//! the paper's constant ambient term for multiple scattering.
//!
//! In the paper's model (Biri, Arquès & Michelin 2006, eq. 1; docs/math.md §2) the radiance
//! reaching the camera along a view ray is the attenuated surface radiance, plus single
//! scattering from each light, σs ∫ p e^{−kt(r + x)} I / r² dx with σs = albedo · kt, plus a
//! constant ambient radiance standing in for multiple scattering. All three coefficients are per RGB channel.

use crate::{Phase, ScatterError};

/// A homogeneous medium, validated when constructed.
#[derive(Clone, Debug, PartialEq)]
pub struct Medium {
    kt: [f64; 3],
    albedo: [f64; 3],
    phase: Phase,
    ambient: [f64; 3],
}

fn check(
    field: &'static str,
    values: [f64; 3],
    ok: impl Fn(f64) -> bool,
    requirement: &'static str,
) -> Result<(), ScatterError> {
    for (channel, &value) in values.iter().enumerate() {
        if !ok(value) {
            return Err(ScatterError::InvalidMedium {
                field,
                channel,
                value,
                requirement,
            });
        }
    }
    Ok(())
}

impl Medium {
    /// A medium with RGB extinction `kt` (per scene unit, finite, ≥ 0), RGB `albedo`
    /// (dimensionless, in [0, 1]), a phase function, and the RGB radiance `ambient` (≥ 0, finite)
    /// of the paper's constant multiple-scattering term. Any NaN, infinity, negative value,
    /// albedo above 1 or invalid phase parameter is an error naming the field and channel.
    pub fn new(
        kt: [f64; 3],
        albedo: [f64; 3],
        phase: Phase,
        ambient: [f64; 3],
    ) -> Result<Medium, ScatterError> {
        check("kt", kt, |v| v.is_finite() && v >= 0.0, "finite and >= 0")?;
        check(
            "albedo",
            albedo,
            |v| (0.0..=1.0).contains(&v),
            "within [0, 1]",
        )?;
        check(
            "ambient",
            ambient,
            |v| v.is_finite() && v >= 0.0,
            "finite and >= 0",
        )?;
        phase.validate()?;
        Ok(Medium {
            kt,
            albedo,
            phase,
            ambient,
        })
    }

    /// Extinction coefficient kt per scene unit, RGB.
    pub fn kt(&self) -> [f64; 3] {
        self.kt
    }

    /// Single-scattering albedo Ω = σs / kt, RGB, dimensionless.
    pub fn albedo(&self) -> [f64; 3] {
        self.albedo
    }

    /// The phase function.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Constant ambient radiance of the multiple-scattering term, RGB.
    pub fn ambient(&self) -> [f64; 3] {
        self.ambient
    }

    /// Scattering coefficient σs = albedo · kt per scene unit, RGB.
    pub fn sigma_s(&self) -> [f64; 3] {
        [0, 1, 2].map(|c| self.albedo[c] * self.kt[c])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valid_medium_reports_its_coefficients() {
        let m = Medium::new(
            [0.1, 0.2, 0.4],
            [0.5, 1.0, 0.25],
            Phase::Rayleigh,
            [0.01, 0.0, 0.02],
        )
        .unwrap();
        assert_eq!(m.kt(), [0.1, 0.2, 0.4]);
        assert_eq!(m.sigma_s(), [0.05, 0.2, 0.1]);
        assert_eq!(m.phase(), Phase::Rayleigh);
        assert_eq!(m.ambient(), [0.01, 0.0, 0.02]);
    }

    #[test]
    fn invalid_coefficients_name_the_field() {
        let ok = [0.1; 3];
        let cases: [(Result<Medium, ScatterError>, &str); 6] = [
            (
                Medium::new([0.1, -1.0, 0.1], ok, Phase::Isotropic, ok),
                "kt[1]",
            ),
            (
                Medium::new([f64::NAN, 0.1, 0.1], ok, Phase::Isotropic, ok),
                "kt[0]",
            ),
            (
                Medium::new([f64::INFINITY, 0.1, 0.1], ok, Phase::Isotropic, ok),
                "kt[0]",
            ),
            (
                Medium::new(ok, [0.1, 0.1, 1.5], Phase::Isotropic, ok),
                "albedo[2]",
            ),
            (
                Medium::new(ok, ok, Phase::Isotropic, [0.0, -0.1, 0.0]),
                "ambient[1]",
            ),
            (
                Medium::new(ok, ok, Phase::HenyeyGreenstein { g: 1.0 }, ok),
                "asymmetry g",
            ),
        ];
        for (result, needle) in cases {
            let msg = result.unwrap_err().to_string();
            assert!(msg.contains(needle), "{msg:?} should name {needle}");
        }
    }
}
