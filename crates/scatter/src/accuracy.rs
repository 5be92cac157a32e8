//! The accuracy study's parameter grid (docs/math.md §8) and error statistics, shared by the tests
//! and the CLI's `accuracy` report.
//!
//! The lattice is 10 kt (1e−3 … 2, log-spaced) × 11 h (1e−2 … 1e2, log) × 9 d (−100 … 100,
//! symmetric log: 0, ±0.1, ±1, ±10, ±100) × 11 L (1e−2 … 1e3, log) = 10 890 view segments O→P
//! with the camera at the segment start (x_a = 0, x_b = L), giving u = kt·h from 1e−5 to 200. The *visible* subset keeps the
//! cases with kt·|OS| ≤ 5 (|OS| = √(d² + h²)); outside it Γ ≤ e^{−5} × its glow scale and a
//! relative error is meaningless for images. On the lattice itself the visible subset has
//! 8 239 cases, as in docs/math.md §8 (this count is what fixes the d axis: a linear d axis
//! would give 6 523).
//!
//! [`visible_grid`] jitters every lattice point by a seeded uniform offset of up to half a cell
//! on each axis (in log space for kt, h, L and |d|; d = 0 moves by up to ±0.03), so that tests do not sit only on the lattice, and
//! keeps the visible cases. Each case is embedded canonically: O = 0, ω = +x, S = (d, h, 0), so
//! f32 evaluators see exactly representable geometry and the measured error is the evaluator's.

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::Segment;

/// One view segment of the grid (camera at the segment start).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridCase {
    /// Extinction per scene unit.
    pub kt: f64,
    /// Distance from the light to the view line, scene units.
    pub h: f64,
    /// Signed distance from the camera to the foot of the perpendicular, scene units.
    pub d: f64,
    /// Segment length |OP|, scene units.
    pub l: f64,
}

impl GridCase {
    /// Camera position O (the origin).
    pub fn origin(&self) -> DVec3 {
        DVec3::ZERO
    }
    /// View direction ω (+x).
    pub fn dir(&self) -> DVec3 {
        DVec3::X
    }
    /// Light position S = (d, h, 0).
    pub fn light(&self) -> DVec3 {
        DVec3::new(self.d, self.h, 0.0)
    }
    /// u = kt·h.
    pub fn u(&self) -> f64 {
        self.kt * self.h
    }
    /// Optical distance from the camera to the light, kt·|OS|.
    pub fn optical_distance_to_light(&self) -> f64 {
        self.kt * self.d.hypot(self.h)
    }
    /// Whether the case is in the visible subset kt·|OS| ≤ 5.
    pub fn is_visible(&self) -> bool {
        self.optical_distance_to_light() <= 5.0
    }
    /// The segment [0, L] of this case.
    pub fn segment(&self) -> Segment {
        Segment::from_dh(self.kt, self.d, self.h, 0.0, self.l)
    }
}

fn log_axis(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect()
}

/// The 10 × 11 × 9 × 11 lattice of docs/math.md §8 (all 10 890 cases, not only the visible ones).
pub fn lattice() -> Vec<GridCase> {
    let kts = log_axis(1e-3, 2.0, 10);
    let hs = log_axis(1e-2, 1e2, 11);
    let ds = [-100.0, -10.0, -1.0, -0.1, 0.0, 0.1, 1.0, 10.0, 100.0];
    let ls = log_axis(1e-2, 1e3, 11);
    let mut out = Vec::with_capacity(10_890);
    for &kt in &kts {
        for &h in &hs {
            for &d in &ds {
                for &l in &ls {
                    out.push(GridCase { kt, h, d, l });
                }
            }
        }
    }
    out
}

/// The visible subset (kt·|OS| ≤ 5) of the lattice jittered by up to half a cell per axis with
/// the seeded generator PCG-64 (`seed` picks the jitter; the same seed gives the same grid on
/// every machine). About 8 200 cases.
pub fn visible_grid(seed: u64) -> Vec<GridCase> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let step_kt = (2.0f64 / 1e-3).ln() / 9.0;
    let step_h = (1e4f64).ln() / 10.0;
    let step_l = (1e5f64).ln() / 10.0;
    lattice()
        .into_iter()
        .map(|c| {
            let mut j = |step: f64| rng.random_range(-0.5..0.5) * step;
            GridCase {
                kt: c.kt * j(step_kt).exp(),
                h: c.h * j(step_h).exp(),
                d: if c.d == 0.0 {
                    0.06 * j(1.0)
                } else {
                    c.d * j(std::f64::consts::LN_10).exp()
                },
                l: c.l * j(step_l).exp(),
            }
        })
        .filter(GridCase::is_visible)
        .collect()
}

/// One view segment of the height-fog grid (docs/math.md §12): a fog with base height 0, the
/// camera O at the segment start (x_a = 0, x_b = L), the view direction in the xy-plane at
/// the elevation `elevation` (radians), and the light at S = O + d ω + h n with n the unit
/// normal of ω in the xy-plane, turned by `roll` about ω.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightCase {
    /// Extinction at the base height, per scene unit.
    pub kt: f64,
    /// Scale height H.
    pub scale: f64,
    /// Camera height above the base.
    pub camera_y: f64,
    /// Elevation of the view direction, radians (−π/2 straight down … π/2 straight up).
    pub elevation: f64,
    /// Distance from S to the view line.
    pub h: f64,
    /// Signed distance from O to the foot of the perpendicular from S.
    pub d: f64,
    /// Roll of S about the view line, radians.
    pub roll: f64,
    /// Segment length.
    pub l: f64,
}

impl HeightCase {
    /// The fog profile.
    pub fn fog(&self) -> crate::HeightFog {
        crate::HeightFog::new(0.0, self.scale).expect("grid scale heights are positive")
    }
    /// Camera position O.
    pub fn origin(&self) -> DVec3 {
        DVec3::new(0.0, self.camera_y, 0.0)
    }
    /// View direction ω.
    pub fn dir(&self) -> DVec3 {
        DVec3::new(self.elevation.cos(), self.elevation.sin(), 0.0)
    }
    /// Light position S.
    pub fn light(&self) -> DVec3 {
        let w = self.dir();
        let n = DVec3::new(-w.y, w.x, 0.0);
        let n = n * self.roll.cos() + DVec3::Z * self.roll.sin();
        self.origin() + self.d * w + self.h * n
    }
    /// The optical depth from the camera to the light.
    pub fn optical_distance_to_light(&self) -> f64 {
        let (o, s) = (self.origin(), self.light());
        let v = s - o;
        let r = v.length();
        self.kt * self.fog().column(o, v.y / r, r)
    }
}

/// The height-fog grid of docs/math.md §12: 4 kt (0.01 … 2) × 7 scale heights (0.1 … 100) ×
/// 3 camera heights (−1, 0.5, 3) × 13 elevations (straight down, −60°, −20°, −5°, −1°, −0.1°,
/// level, and the same up) × 3 h (0.1, 1, 5) × 3 d (−2, 1, 6) × 2 rolls (0, 90°) × 3 L (1, 5, 20),
/// each jittered by a seeded uniform offset within its cell (as [`visible_grid`]), keeping the
/// *visible* cases: optical depth from the camera to the light ≤ 5 (beyond it Γ is below e^{−5}
/// of its glow scale, as in §8). Grazing (|elevation| ≤ 1°) and steep (≥ 60°) rays are both in.
pub fn height_grid(seed: u64) -> Vec<HeightCase> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let deg = std::f64::consts::PI / 180.0;
    let kts = [0.01, 0.1, 0.5, 2.0];
    let scales = [0.1, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0];
    let ys = [-1.0, 0.5, 3.0];
    let elevations = [
        -90.0, -60.0, -20.0, -5.0, -1.0, -0.1, 0.0, 0.1, 1.0, 5.0, 20.0, 60.0, 90.0,
    ];
    let mut out = Vec::new();
    for &kt in &kts {
        for &scale in &scales {
            for &camera_y in &ys {
                for &e in &elevations {
                    for h in [0.1, 1.0, 5.0] {
                        for d in [-2.0, 1.0, 6.0] {
                            for roll in [0.0, 90.0 * deg] {
                                for l in [1.0, 5.0, 20.0] {
                                    let mut j = |f: f64| 1.0 + f * rng.random_range(-0.5..0.5);
                                    let c = HeightCase {
                                        kt: kt * j(0.5),
                                        scale: scale * j(0.5),
                                        camera_y: camera_y * j(0.4),
                                        elevation: (e * deg * j(0.1))
                                            .clamp(-90.0 * deg, 90.0 * deg),
                                        h: h * j(0.5),
                                        d: d * j(0.5),
                                        roll: roll * j(0.2),
                                        l: l * j(0.5),
                                    };
                                    if c.optical_distance_to_light() <= 5.0 {
                                        out.push(c);
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    out
}

/// Max, 99th percentile and median of a set of relative errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorStats {
    /// Largest error (NaN if any error was NaN).
    pub max: f64,
    /// 99th percentile (nearest rank).
    pub p99: f64,
    /// Median (nearest rank).
    pub median: f64,
    /// Number of cases.
    pub count: usize,
}

/// Statistics of `errors` (sorted in place; NaN sorts last and makes `max` NaN).
pub fn error_stats(errors: &mut [f64]) -> ErrorStats {
    errors.sort_by(f64::total_cmp);
    let n = errors.len();
    if n == 0 {
        return ErrorStats {
            max: f64::NAN,
            p99: f64::NAN,
            median: f64::NAN,
            count: 0,
        };
    }
    let rank = |q: f64| errors[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
    ErrorStats {
        max: errors[n - 1],
        p99: rank(0.99),
        median: rank(0.5),
        count: n,
    }
}

/// |value − truth| / |truth| (0 when both are 0, infinite when only the truth is 0).
pub fn relative_error(value: f64, truth: f64) -> f64 {
    if value == truth {
        0.0
    } else {
        (value - truth).abs() / truth.abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_has_math_md_size_and_visible_count() {
        let l = lattice();
        assert_eq!(l.len(), 10_890);
        // docs/math.md §8: 8 239 visible cases on the lattice.
        assert_eq!(l.iter().filter(|c| c.is_visible()).count(), 8_239);
        let u_min = l.iter().map(GridCase::u).fold(f64::INFINITY, f64::min);
        let u_max = l.iter().map(GridCase::u).fold(0.0, f64::max);
        // u from 1e−5 to 200 (docs/math.md §8), up to the rounding of the log axes.
        assert!((u_min - 1e-5).abs() < 1e-18 && (u_max - 200.0).abs() < 1e-9);
    }

    #[test]
    fn visible_grid_is_seeded_and_visible() {
        let a = visible_grid(7);
        assert_eq!(a, visible_grid(7));
        assert_ne!(a, visible_grid(8));
        assert!(a.iter().all(GridCase::is_visible));
        // Jitter moves cases across the kt|OS| = 5 boundary both ways: the count stays within
        // a few percent of the lattice's 8 239.
        assert!((7_800..8_700).contains(&a.len()), "{}", a.len());
    }

    #[test]
    fn stats_use_nearest_rank() {
        let mut e: Vec<f64> = (1..=100).map(f64::from).collect();
        let s = error_stats(&mut e);
        assert_eq!((s.max, s.p99, s.median, s.count), (100.0, 99.0, 50.0, 100));
    }
}
