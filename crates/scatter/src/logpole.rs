//! `log-gl16x2`: a beyond-the-paper evaluator with max relative error ≤ 1e−5 on the visible
//! grid for all seven phase functions, at 32 nodes (twice as many as `gl16`).
//!
//! Why plain Gauss–Legendre stalls at ≈ 1/N² (docs/math.md §8): the kernel of J has features much
//! narrower than the interval next to its two poles at θ = ±π/2 — the backward boundary layer
//! e^{−2u/φ} of width ≈ 2u near φ = 0 when the ray runs far beyond the light, and the forward
//! peak of width ≈ 1 − g near ψ = π − φ = 0 when the ray starts far before it — and e^{−u(t−t_a)}
//! decays on a scale 1/u from the start. Equally spaced (in θ) nodes resolve none of them.
//!
//! The scheme: (1) truncate the segment where the optical depth from its start reaches
//! u(t − t_a) = 30 (the rest weighs < e^{−30} ≈ 1e−13 times the phase-function range);
//! (2) split at θ = 0 (the foot T); (3) on the part beyond T integrate in s = ln φ, on the part
//! before T in σ = ln(ψ + ε), ε = 0.3 × the forward-lobe width (1 − g for HG with g > 0, 0.25
//! murky, 0.7 hazy, 0 otherwise; backward HG lobes get the mirror shift on the beyond side);
//! a segment lying on one side only is cut into two panels at the midpoint of the log
//! variable. Each panel gets 16 Gauss–Legendre nodes. In the log variables every feature above
//! becomes a smooth O(1)-wide switch (e^{−2u e^{−s}}, a Lorentzian in e^σ, …) and the Jacobian
//! φ (or ψ + ε) vanishes where the kernel is flat, so 16 nodes per side reach ~1e−6.
//!
//! Max relative error on `visible_grid(1)` against adaptive quadrature, f64: isotropic
//! 3.3e−10, Rayleigh 2.3e−7, HG 0.3 1.6e−7, HG 0.7 4.5e−6, HG 0.9 5.8e−6, hazy 1.0e−5, murky
//! 1.1e−8 (`cargo run --release -p crepuscular-scatter --example logpole` reproduces it; the
//! variants of the scheme that were tried are tabulated in docs/math.md §10).
//!
//! Cost, measured with `cargo bench -p crepuscular-scatter` on the shared 2-core CI machine
//! (noisy): 3.1× `gl16` in f64 and 3.5× `gl16-f32` in f32 for isotropic, 2.6× / 3.5× for
//! HG 0.9 — more than the "about twice" aimed at, because each node needs an expm1 and a
//! sin_cos where the plain φ-form needs two sines. In GPU terms (SFU issue slots per node: 5
//! against 4, or 5 for HG) the ratio is 2.0–2.5×.
//!
//! Cost per node: one expm1 (node map), one sin_cos (w, w̄ and t = cot(φ/2) = cos/sin), one
//! division and the exponential of −u(t − t_a). Unlike the plain φ-form, t − t_a is a
//! difference here; the truncation bounds u·t ≤ u·t_a + 30, so its absolute rounding error,
//! ε·u·t, stays far below the method's error for any segment that is not already
//! extinguished (measured f32 vs f64: ≤ 1e−5 on the grid).
//!
//! Precision: each side's node map is anchored at its panel's lower end y₀ (y = ψ before T,
//! y = φ beyond): y = y₀ + (y₀ + ε)·expm1(τ), τ ∈ [0, W], W = ln1p(extent/(y₀ + ε)), with the
//! extents (Δ, π/2 − ψ_a, and the truncation's 2·atan((t_cut − t_a)/(t_a t_cut + 1))) computed
//! without cancellation. This keeps short segments exact in f32, where a direct difference
//! of logarithms would lose them entirely.

use crate::constants::{GL16_NODES, GL16_WEIGHTS};
use crate::{Phase, Segment, SegmentF32};

/// Optical depth from the segment start at which the integration is truncated.
pub const LOG_GL_TAU_CUT: f64 = 30.0;
/// Log-variable shift as a fraction of the forward (or backward) lobe width.
pub const LOG_GL_SHIFT: f64 = 0.3;

/// (ε_forward, ε_backward) shifts of the log variables for a phase function.
fn shifts(phase: &Phase) -> (f64, f64) {
    match *phase {
        Phase::HenyeyGreenstein { g } if g > 0.0 => (LOG_GL_SHIFT * (1.0 - g), 0.0),
        Phase::HenyeyGreenstein { g } if g < 0.0 => (0.0, LOG_GL_SHIFT * (1.0 + g)),
        Phase::HenyeyGreenstein { .. } => (LOG_GL_SHIFT, 0.0),
        Phase::MurkyMie => (LOG_GL_SHIFT * 0.25, 0.0),
        Phase::HazyMie => (LOG_GL_SHIFT * 0.7, 0.0),
        Phase::Isotropic | Phase::Rayleigh => (0.0, 0.0),
    }
}

macro_rules! log_gl {
    ($fname:ident, $t:ty, $seg:ty, $pi:expr) => {
        /// The scheme with an arbitrary kernel `f(sin(φ/2), cos(φ/2), δ = φ_a − φ, φ)`; `cut`
        /// enables the optical-depth truncation (valid for the unbounded kernel only).
        fn $fname(seg: &$seg, phase: &Phase, cut: bool, f: impl Fn($t, $t, $t, $t) -> $t) -> $t {
            if seg.delta.is_nan() || seg.delta <= 0.0 {
                return 0.0;
            }
            let (ef, eb) = shifts(phase);
            let (ef, eb) = (ef as $t, eb as $t);
            // Effective range [lo, φ_a], extent ext = φ_a − lo, and the beyond-side gap
            // π/2 − lo, each from an accurate formula (never a difference of nearby angles).
            let quarter: $t = 0.5 * $pi;
            let hi = seg.phi_a;
            let (mut lo, mut ext, mut gap_b) = (seg.phi_b, seg.delta, seg.theta_b);
            if cut && seg.u > 0.0 {
                let dt = LOG_GL_TAU_CUT as $t / seg.u;
                let t_cut = seg.t_a + dt;
                let ext_cut = 2.0 * dt.atan2(seg.t_a * t_cut + 1.0);
                if ext_cut < ext {
                    ext = ext_cut;
                    lo = 2.0 * (1.0 as $t).atan2(t_cut);
                    gap_b = (t_cut * t_cut - 1.0).atan2(2.0 * t_cut);
                }
            }
            if ext.is_nan() || ext <= 0.0 {
                return 0.0;
            }
            // Panel of the `before` side (y = ψ from base ψ_a) over τ ∈ [ta, tb].
            let before = |ta: $t, tb: $t| -> $t {
                let base = seg.psi_a + ef;
                let half = 0.5 * (tb - ta);
                let mut sum: $t = 0.0;
                for (&x, &wt) in GL16_NODES.iter().zip(&GL16_WEIGHTS) {
                    let tau = ta + half * (1.0 + x as $t);
                    let delta = base * tau.exp_m1();
                    let psi = seg.psi_a + delta;
                    let (c, s) = (0.5 * psi).sin_cos();
                    // dψ/dτ = base·e^τ = base + δ.
                    let jac = base + delta;
                    sum += wt as $t * jac * f(s, c, delta, $pi - psi);
                }
                half * sum
            };
            // Panel of the `beyond` side (y = φ from base φ₀ = lo, top at φ_top).
            let beyond = |top_gap: $t, ta: $t, tb: $t| -> $t {
                // top_gap = φ_a − lo.
                let base = lo + eb;
                let half = 0.5 * (tb - ta);
                let mut sum: $t = 0.0;
                for (&x, &wt) in GL16_NODES.iter().zip(&GL16_WEIGHTS) {
                    let tau = ta + half * (1.0 + x as $t);
                    let rise = base * tau.exp_m1();
                    let phi = lo + rise;
                    let delta = (top_gap - rise).max(0.0);
                    let (s, c) = (0.5 * phi).sin_cos();
                    let jac = base + rise;
                    sum += wt as $t * jac * f(s, c, delta, phi);
                }
                half * sum
            };
            if lo < quarter && hi > quarter {
                let wb = (gap_b / (lo + eb)).ln_1p();
                let wf = ((-seg.theta_a) / (seg.psi_a + ef)).ln_1p();
                beyond(ext, 0.0, wb) + before(0.0, wf)
            } else if hi <= quarter {
                let wb = (ext / (lo + eb)).ln_1p();
                beyond(ext, 0.0, 0.5 * wb) + beyond(ext, 0.5 * wb, wb)
            } else {
                let wf = (ext / (seg.psi_a + ef)).ln_1p();
                before(0.0, 0.5 * wf) + before(0.5 * wf, wf)
            }
        }
    };
}

log_gl!(log_gl16x2_with, f64, Segment, std::f64::consts::PI);
log_gl!(log_gl16x2_with_f32, f32, SegmentF32, std::f32::consts::PI);

/// J of the segment by the `log-gl16x2` scheme (module docs), f64.
pub fn j_log_gl16x2(seg: &Segment, phase: &Phase) -> f64 {
    log_gl16x2_with(seg, phase, true, |s, c, _, _| {
        phase.eval_w(s * s, c * c) * (-seg.u * (c / s - seg.t_a)).exp()
    })
}

/// J of the segment by the `log-gl16x2` scheme, entirely in f32.
pub fn j_log_gl16x2_f32(seg: &SegmentF32, phase: &Phase) -> f32 {
    log_gl16x2_with_f32(seg, phase, true, |s, c, _, _| {
        phase.eval_w_f32(s * s, c * c) * (-seg.u * (c / s - seg.t_a)).exp()
    })
}

/// The `log-gl16x2` nodes applied to a bounded-medium kernel `f(φ)` (no truncation, since
/// the in-medium attenuation may be far smaller than the unbounded one).
pub(crate) fn bounded_log_gl16x2(seg: &Segment, phase: &Phase, f: impl Fn(f64) -> f64) -> f64 {
    log_gl16x2_with(seg, phase, false, |_, _, _, phi| f(phi))
}
