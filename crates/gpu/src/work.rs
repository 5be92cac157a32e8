//! Hardware-independent work counters of a frame ([`crate::RenderOptions::work`]): what a
//! frame asked of the GPU, counted rather than timed, so that it predicts the cost on any GPU
//! and is the same on every run of the same scene, size, time and mode.

use crate::ShadowMode;

/// Mean, 99th percentile and largest value of a per-pixel count over the image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Distribution {
    /// Mean over the pixels.
    pub mean: f64,
    /// 99th percentile (the smallest value that at least 99% of the pixels do not exceed).
    pub p99: u32,
    /// Largest value.
    pub max: u32,
}

impl Distribution {
    /// The distribution of `values` (all zero when empty).
    pub fn of(values: impl IntoIterator<Item = u32>) -> Distribution {
        let mut v: Vec<u32> = values.into_iter().collect();
        if v.is_empty() {
            return Distribution::default();
        }
        v.sort_unstable();
        let n = v.len();
        let sum: u64 = v.iter().map(|&x| u64::from(x)).sum();
        // Nearest-rank percentile: the ⌈0.99 n⌉-th smallest value.
        let rank = (99 * n).div_ceil(100).max(1);
        Distribution {
            mean: sum as f64 / n as f64,
            p99: v[rank - 1],
            max: v[n - 1],
        }
    }

    /// The distribution of column `k` of per-pixel rows of counters.
    pub(crate) fn of_column<const N: usize>(rows: &[[u32; N]], k: usize) -> Distribution {
        Distribution::of(rows.iter().map(|row| row[k]))
    }
}

/// The work of one frame. Per-pixel figures are sums over the frame's lights.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkCounters {
    /// The mode that drew the frame.
    pub mode: ShadowMode,
    /// Flip surfaces (shadow planes, and front caps of undrawn casters) over all lights.
    pub flip_surfaces: usize,
    /// Γ(O → X) evaluations per pixel.
    pub gamma_per_pixel: Distribution,
    /// Compute mode: (tile, surface) pairs the binning listed.
    pub tile_pairs: Option<u64>,
    /// Compute mode: surfaces whose crossing each pixel's ray was tested against.
    pub tested_per_pixel: Option<Distribution>,
    /// Compute mode: crossings in front of the visible point per pixel.
    pub crossings_per_pixel: Option<Distribution>,
    /// Compute mode: pixel-light walks with more crossings than the 64 kept.
    pub overflowed_pixels: Option<u32>,
    /// Exact and paper modes: flip-surface fragments rasterized per pixel.
    pub fragments_per_pixel: Option<Distribution>,
    /// Exact mode: crossing-list lengths the resolve sorted per pixel.
    pub resolve_list: Option<Distribution>,
    /// March mode: samples taken per pixel (over all lights; a sample is one point of the
    /// march with its light-path optical depth). March mode evaluates no Γ: its
    /// `gamma_per_pixel` is 0.
    pub samples_per_pixel: Option<Distribution>,
    /// March mode: shadow-map lookups per pixel (each one tap, or one 2 × 2 PCF tap: four
    /// texels), at the march's samples and at the visible surface.
    pub map_lookups_per_pixel: Option<Distribution>,
    /// March mode: what the frame's shadow maps drew.
    pub shadow_maps: Option<crate::MapWork>,
}

impl WorkCounters {
    /// The figures every mode has; the mode's own are set by the caller.
    pub(crate) fn common(
        mode: ShadowMode,
        flip_surfaces: usize,
        gamma_per_pixel: Distribution,
    ) -> WorkCounters {
        WorkCounters {
            mode,
            flip_surfaces,
            gamma_per_pixel,
            tile_pairs: None,
            tested_per_pixel: None,
            crossings_per_pixel: None,
            overflowed_pixels: None,
            fragments_per_pixel: None,
            resolve_list: None,
            samples_per_pixel: None,
            map_lookups_per_pixel: None,
            shadow_maps: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distribution_mean_percentile_and_max() {
        let d = Distribution::of((1..=200).rev());
        assert_eq!(d.max, 200);
        assert_eq!(d.p99, 198);
        assert!((d.mean - 100.5).abs() < 1e-12);
        assert_eq!(Distribution::of([]), Distribution::default());
        assert_eq!(Distribution::of([7]).p99, 7);
    }
}
