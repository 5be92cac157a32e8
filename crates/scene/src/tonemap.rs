//! Exposure, tone mapping and the sRGB transfer function: HDR radiance → 8-bit display values.
//!
//! Every renderer writes linear HDR radiance (never clamped) and uses these functions, so that
//! a PNG from the reference, the analytic CPU and the GPU renderer of the same scene can be
//! compared. For a linear RGB value c:
//!
//! 1. exposure: c' = c · 2^exposure (exposure in photographic stops, default 0);
//! 2. tone map, per channel, to display-linear [0, 1]:
//!    * `aces` (default): Narkowicz's 2015 fit of the ACES filmic curve,
//!      f(x) = x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14), clamped to [0, 1];
//!    * `reinhard`: f(x) = x / (1 + x) (Reinhard et al. 2002, eq. 3, per channel);
//!    * `clamp`: f(x) = min(x, 1), i.e. no tone mapping (what the paper's 8-bit framebuffer did);
//! 3. sRGB encode (IEC 61966-2-1): 12.92 x for x ≤ 0.0031308, else 1.055 x^(1/2.4) − 0.055;
//! 4. quantize: round(255 · v).
//!
//! NaN and negative inputs map to 0 (black), +∞ to white: a broken pixel must not abort
//! writing an image, and shows as black or white where it occurs.
//!
//! References: K. Narkowicz, "ACES Filmic Tone Mapping Curve" (2015); E. Reinhard et al.,
//! "Photographic Tone Reproduction for Digital Images", SIGGRAPH 2002; IEC 61966-2-1:1999.

use serde::Deserialize;

/// A tone-mapping operator. Scene files spell it `"aces"`, `"reinhard"`, `"clamp"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ToneMap {
    /// Narkowicz's ACES filmic fit. The default.
    #[default]
    Aces,
    /// x / (1 + x) per channel.
    Reinhard,
    /// min(x, 1): no tone mapping.
    Clamp,
}

impl ToneMap {
    /// Maps one exposed linear channel value to display-linear [0, 1].
    pub fn apply(self, x: f32) -> f32 {
        // NaN and x <= 0 are black.
        if x.is_nan() || x <= 0.0 {
            return 0.0;
        }
        let y = match self {
            ToneMap::Aces => {
                if x.is_infinite() {
                    return 1.0;
                }
                (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)
            }
            ToneMap::Reinhard => {
                if x.is_infinite() {
                    return 1.0;
                }
                x / (1.0 + x)
            }
            ToneMap::Clamp => x,
        };
        y.clamp(0.0, 1.0)
    }
}

/// The display transform of a scene: exposure then tone mapping then sRGB.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ToneMapping {
    /// Exposure, photographic stops: radiance is multiplied by 2^exposure. Default 0.
    pub exposure: f64,
    /// The tone-mapping operator. Default [`ToneMap::Aces`].
    pub operator: ToneMap,
}

impl ToneMapping {
    /// The factor 2^exposure.
    pub fn scale(&self) -> f32 {
        (2.0f64).powf(self.exposure) as f32
    }

    /// Linear HDR RGB → display-linear RGB in [0, 1] (exposure and tone map, no sRGB).
    pub fn map(&self, rgb: [f32; 3]) -> [f32; 3] {
        let s = self.scale();
        rgb.map(|c| self.operator.apply(c * s))
    }

    /// Linear HDR RGB → sRGB-encoded values in [0, 1].
    pub fn encode(&self, rgb: [f32; 3]) -> [f32; 3] {
        self.map(rgb).map(srgb_encode)
    }

    /// Linear HDR RGB → 8-bit sRGB.
    pub fn encode_u8(&self, rgb: [f32; 3]) -> [u8; 3] {
        self.encode(rgb).map(quantize_u8)
    }
}

/// The sRGB transfer function (IEC 61966-2-1) of a display-linear value; input clamped to [0, 1].
pub fn srgb_encode(x: f32) -> f32 {
    let x = if x > 0.0 { x.min(1.0) } else { 0.0 };
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse sRGB transfer function; input clamped to [0, 1].
pub fn srgb_decode(v: f32) -> f32 {
    let v = if v > 0.0 { v.min(1.0) } else { 0.0 };
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// round(255 v) of a value in [0, 1] (clamped).
pub fn quantize_u8(v: f32) -> u8 {
    let v = if v > 0.0 { v.min(1.0) } else { 0.0 };
    (v * 255.0 + 0.5) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_are_monotone_and_bounded() {
        for op in [ToneMap::Aces, ToneMap::Reinhard, ToneMap::Clamp] {
            let mut prev = 0.0;
            for i in 1..2000 {
                let x = i as f32 * 0.01;
                let y = op.apply(x);
                assert!((0.0..=1.0).contains(&y), "{op:?}({x}) = {y}");
                assert!(y >= prev, "{op:?} not monotone at {x}");
                prev = y;
            }
            assert_eq!(op.apply(f32::NAN), 0.0);
            assert_eq!(op.apply(-3.0), 0.0);
            assert_eq!(op.apply(f32::INFINITY), 1.0);
        }
    }

    #[test]
    fn known_values() {
        // Reinhard: 1 → 1/2 exactly in binary floating point.
        assert_eq!(ToneMap::Reinhard.apply(1.0), 0.5);
        // ACES fit at 1: (2.51 + 0.03) / (2.43 + 0.59 + 0.14) = 2.54 / 3.16; f32 rounding ≤ 1e-6.
        assert!((ToneMap::Aces.apply(1.0) - 2.54 / 3.16).abs() < 1e-6);
        assert_eq!(ToneMap::Clamp.apply(0.25), 0.25);
        assert_eq!(ToneMap::Clamp.apply(7.0), 1.0);
    }

    #[test]
    fn srgb_round_trips_and_matches_reference_points() {
        // sRGB(0.5) = 0.7353569 (IEC 61966-2-1 formula evaluated in f64); f32 pow error ≤ 1e-6.
        assert!((srgb_encode(0.5) - 0.735_356_9).abs() < 1e-6);
        assert_eq!(srgb_encode(0.0), 0.0);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-6);
        for i in 0..=100 {
            let x = i as f32 / 100.0;
            // Round trip through two f32 pow calls: relative error a few ulp, 1e-5 absolute.
            assert!((srgb_decode(srgb_encode(x)) - x).abs() < 1e-5);
        }
    }

    #[test]
    fn exposure_doubles_per_stop() {
        let tm = ToneMapping {
            exposure: 1.0,
            operator: ToneMap::Clamp,
        };
        assert_eq!(tm.map([0.25, 0.1, 2.0]), [0.5, 0.2, 1.0]);
        let tm = ToneMapping {
            exposure: -2.0,
            operator: ToneMap::Clamp,
        };
        assert_eq!(tm.encode_u8([4.0, 0.0, f32::NAN]), [255, 0, 0]);
        assert_eq!(quantize_u8(0.5), 128);
    }
}
