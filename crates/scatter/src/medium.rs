//! A participating medium: RGB extinction `kt`, RGB `albedo`, a phase function and the paper's
//! constant ambient term for multiple scattering; homogeneous (the paper's), or an exponential
//! height fog whose density scales `kt` and σs ([`crate::height`]).
//!
//! In the paper's model (Biri, Arquès & Michelin 2006, eq. 1; docs/math.md §2) the radiance
//! reaching the camera along a view ray is the attenuated surface radiance, plus single
//! scattering from each light, σs ∫ p e^{−kt(r + x)} I / r² dx with σs = albedo · kt, plus a
//! constant ambient radiance standing in for multiple scattering. All three coefficients are per RGB channel.

use glam::DVec3;

use crate::height::HeightFog;
use crate::{Phase, ScatterError};

/// A medium, validated when constructed (homogeneous unless [`Medium::with_height_fog`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Medium {
    kt: [f64; 3],
    albedo: [f64; 3],
    phase: Phase,
    ambient: [f64; 3],
    height: Option<HeightFog>,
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
            height: None,
        })
    }

    /// This medium as an exponential height fog: `kt` and σs become the values at the fog's base
    /// height, scaled everywhere by its density ρ(X) ([`crate::height`]).
    pub fn with_height_fog(mut self, fog: HeightFog) -> Medium {
        self.height = Some(fog);
        self
    }

    /// The height-fog profile, or `None` for a homogeneous medium.
    pub fn height_fog(&self) -> Option<&HeightFog> {
        self.height.as_ref()
    }

    /// Whether the medium's density is the same everywhere.
    pub fn is_homogeneous(&self) -> bool {
        self.height.is_none()
    }

    /// ln of the density factor ρ at `p` (0 for a homogeneous medium).
    #[inline]
    pub fn log_density(&self, p: DVec3) -> f64 {
        self.height.map_or(0.0, |h| h.log_density(p))
    }

    /// The column ∫_0^len ρ(p + s·dir) ds (`len` for a homogeneous medium) of the ray from `p`
    /// along the unit `dir`; `len` may be +∞.
    #[inline]
    pub fn column(&self, p: DVec3, dir: DVec3, len: f64) -> f64 {
        match &self.height {
            None => len.max(0.0),
            Some(h) => h.column(p, dir.y, len),
        }
    }

    /// The distance along the ray from `p` (unit `dir`) at which [`Medium::column`] reaches
    /// `c` ≥ 0 (`c` itself for a homogeneous medium), or `None` if it never does.
    #[inline]
    pub fn distance_to_column(&self, p: DVec3, dir: DVec3, c: f64) -> Option<f64> {
        match &self.height {
            None => Some(c.max(0.0)),
            Some(h) => h.distance_to_column(p, dir.y, c),
        }
    }

    /// The optical depth per channel of the ray from `p` along the unit `dir` over `len` (may be
    /// +∞): kt · [`Medium::column`], with 0 for a channel of kt = 0 (not 0 · ∞).
    #[inline]
    pub fn optical_depth(&self, p: DVec3, dir: DVec3, len: f64) -> [f64; 3] {
        let c = self.column(p, dir, len);
        self.kt.map(|k| if k > 0.0 { k * c } else { 0.0 })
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
