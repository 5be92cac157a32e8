//! Image differences: the metrics every renderer comparison in the project uses, and a
//! false-colour picture of where two images differ.
//!
//! For a test image A and a reference B of the same size, over all pixels i and channels c
//! (N = 3 × width × height values):
//!
//! * `rmse` = sqrt(Σ (a − b)² / N);
//! * `relative_rmse` = sqrt(Σ (a − b)² / Σ b²) — the project's accuracy figure
//!   (docs/architecture.md §6: ≤ 1% between renderers); it is 0 for identical images and
//!   infinite when B is black and A is not;
//! * `max_abs` = max |a − b|;
//! * `psnr` = 20 log10(peak / rmse) in dB, with `peak` the largest value of B (so it means
//!   the usual thing for a PNG, whose peak is about 1, and stays scale-free for HDR images);
//!   infinite when the images are equal.
//!
//! Non-finite pixel values (NaN, ±∞) are counted in `non_finite` and make every metric NaN,
//! so a broken image never passes a tolerance by accident.
//!
//! The false-colour image ([`false_colour`]) shows the signed luminance difference
//! Y(a) − Y(b) (Rec. 709 weights) per pixel: red where A is brighter, blue where it is darker,
//! black where they agree, with brightness sqrt(|ΔY| / scale) so that small errors stay
//! visible. `scale` is the largest |ΔY| in the image unless given.

use crate::image::{Image, ImageError};

/// The metrics of one comparison (see the module documentation for the definitions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffMetrics {
    /// Root mean square difference over all pixels and channels (units of the images).
    pub rmse: f64,
    /// sqrt(Σ(a−b)² / Σb²), B being the reference (dimensionless).
    pub relative_rmse: f64,
    /// Largest absolute difference of one channel of one pixel.
    pub max_abs: f64,
    /// Peak signal-to-noise ratio in dB, peak = the reference's largest value.
    pub psnr: f64,
    /// How many channel values of A or B were NaN or infinite.
    pub non_finite: usize,
}

/// Compares image `a` against the reference `b`.
pub fn compare(a: &Image, b: &Image) -> Result<DiffMetrics, ImageError> {
    check_same_size(a, b)?;
    let mut sum_sq = 0.0f64;
    let mut sum_b_sq = 0.0f64;
    let mut max_abs = 0.0f64;
    let mut peak = 0.0f64;
    let mut non_finite = 0usize;
    for (pa, pb) in a.rgb.iter().zip(&b.rgb) {
        for c in 0..3 {
            let (va, vb) = (pa[c] as f64, pb[c] as f64);
            if !va.is_finite() || !vb.is_finite() {
                non_finite += 1;
                continue;
            }
            let d = va - vb;
            sum_sq += d * d;
            sum_b_sq += vb * vb;
            max_abs = max_abs.max(d.abs());
            peak = peak.max(vb);
        }
    }
    let n = (3 * a.rgb.len()) as f64;
    let rmse = (sum_sq / n).sqrt();
    let relative_rmse = if sum_sq == 0.0 {
        0.0
    } else {
        (sum_sq / sum_b_sq).sqrt()
    };
    let psnr = 20.0 * (peak / rmse).log10();
    let m = DiffMetrics {
        rmse,
        relative_rmse,
        max_abs,
        psnr,
        non_finite,
    };
    Ok(if non_finite > 0 {
        DiffMetrics {
            rmse: f64::NAN,
            relative_rmse: f64::NAN,
            max_abs: f64::NAN,
            psnr: f64::NAN,
            non_finite,
        }
    } else {
        m
    })
}

fn check_same_size(a: &Image, b: &Image) -> Result<(), ImageError> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(ImageError::SizeMismatch {
            a_width: a.width,
            a_height: a.height,
            b_width: b.width,
            b_height: b.height,
        });
    }
    Ok(())
}

/// Rec. 709 / sRGB luminance of a linear RGB triple.
pub fn luminance(p: [f32; 3]) -> f64 {
    0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
}

/// A false-colour picture of Y(a) − Y(b): 8-bit RGB bytes, row-major, and the scale that maps
/// to full brightness (the largest |ΔY| unless `scale` is given). Red: A brighter; blue: A
/// darker; black: equal; non-finite pixels are drawn magenta.
pub fn false_colour(
    a: &Image,
    b: &Image,
    scale: Option<f64>,
) -> Result<(Vec<u8>, f64), ImageError> {
    check_same_size(a, b)?;
    let deltas: Vec<f64> = a
        .rgb
        .iter()
        .zip(&b.rgb)
        .map(|(&pa, &pb)| luminance(pa) - luminance(pb))
        .collect();
    let scale = scale.unwrap_or_else(|| {
        deltas
            .iter()
            .filter(|d| d.is_finite())
            .fold(0.0f64, |m, d| m.max(d.abs()))
    });
    let bytes = deltas
        .iter()
        .flat_map(|&d| {
            if !d.is_finite() {
                return [255, 0, 255];
            }
            let v = if scale > 0.0 {
                (d.abs() / scale).min(1.0).sqrt()
            } else {
                0.0
            };
            let level = (v * 255.0).round() as u8;
            // A light tint of the other channels keeps large errors readable as "hot".
            let tint = (v * v * 96.0).round() as u8;
            if d > 0.0 {
                [level, tint, tint]
            } else {
                [tint, tint, level]
            }
        })
        .collect();
    Ok((bytes, scale))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(values: &[[f32; 3]], width: usize) -> Image {
        Image::from_pixels(width, values.len() / width, values.to_vec()).unwrap()
    }

    #[test]
    fn metrics_match_hand_computation() {
        let b = image(&[[1.0, 2.0, 3.0], [0.0, 0.0, 4.0]], 2);
        let a = image(&[[1.0, 2.0, 3.5], [0.0, 1.0, 4.0]], 2);
        let m = compare(&a, &b).unwrap();
        // Σd² = 0.25 + 1 = 1.25 over 6 values; Σb² = 1 + 4 + 9 + 16 = 30; peak 4.
        // 1e-12: a handful of f64 operations on exact binary fractions.
        assert!((m.rmse - (1.25f64 / 6.0).sqrt()).abs() < 1e-12);
        assert!((m.relative_rmse - (1.25f64 / 30.0).sqrt()).abs() < 1e-12);
        assert_eq!(m.max_abs, 1.0);
        assert!((m.psnr - 20.0 * (4.0 / (1.25f64 / 6.0).sqrt()).log10()).abs() < 1e-9);
        assert_eq!(m.non_finite, 0);
    }

    #[test]
    fn identical_images_have_zero_error_and_infinite_psnr() {
        let b = image(&[[0.5, 0.25, 2.0]; 4], 2);
        let m = compare(&b, &b).unwrap();
        assert_eq!((m.rmse, m.relative_rmse, m.max_abs), (0.0, 0.0, 0.0));
        assert!(m.psnr.is_infinite() && m.psnr > 0.0);
    }

    #[test]
    fn nan_poisons_every_metric_and_size_mismatch_is_an_error() {
        let b = image(&[[0.5; 3]; 4], 2);
        let mut a = b.clone();
        a.rgb[3][1] = f32::NAN;
        let m = compare(&a, &b).unwrap();
        assert!(m.relative_rmse.is_nan() && m.rmse.is_nan());
        assert_eq!(m.non_finite, 1);
        let small = image(&[[0.5; 3]; 2], 2);
        assert!(matches!(
            compare(&small, &b),
            Err(ImageError::SizeMismatch { .. })
        ));
    }

    #[test]
    fn false_colour_signs_and_scales() {
        let b = image(&[[1.0; 3], [1.0; 3], [1.0; 3]], 3);
        let a = image(&[[2.0; 3], [0.75; 3], [1.0; 3]], 3);
        let (bytes, scale) = false_colour(&a, &b, None).unwrap();
        // ΔY = +1, −0.25, 0 (Rec. 709 weights sum to 1, up to f64 rounding).
        assert!((scale - 1.0).abs() < 1e-12);
        assert_eq!(&bytes[0..3], &[255, 96, 96]); // brighter: red, full scale
        assert_eq!(bytes[5], 128); // darker: blue, sqrt(0.25) = 0.5 of full
        assert!(bytes[3] < bytes[5]);
        assert_eq!(&bytes[6..9], &[0, 0, 0]); // equal: black
    }
}
