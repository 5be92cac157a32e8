//! Gauss–Legendre evaluation of J in the cancellation-free φ-form (docs/math.md §7a), in f64 and
//! f32, and the paper's degree-4 Taylor evaluator (docs/math.md §4).
//!
//! φ-form: with the segment geometry of [`crate::Segment`], the N nodes are
//! φ_k = φ_b + Δ(1 + x_k)/2, δ_k = φ_a − φ_k = Δ(1 − x_k)/2 and ψ_k = ψ_a + δ_k = π − φ_k, and
//!
//! J ≈ (Δ/2) Σ_k w_k p(w_k, w̄_k) exp(−u sin(δ_k/2) / (sin(φ_k/2) sin(φ_a/2))),
//! w_k = sin²(φ_k/2) = (1 + cos α_k)/2, w̄_k = sin²(ψ_k/2) = (1 − cos α_k)/2,
//!
//! because cot(φ_k/2) − cot(φ_a/2) = sin(δ_k/2)/(sin(φ_k/2) sin(φ_a/2)). No quantity is a
//! difference of nearly equal numbers, so f32 loses only rounding (docs/math.md §7a: ≤ 2e−5
//! against f64 even with the plain HG denominator, which this form improves). Per node: three sines (two without HG), one division, one
//! exponential.
//!
//! Taylor-4: Λ_u(θ) = p(π/2 + θ) e^{−u t(θ)} ≈ Σ_{i≤4} c_i(u) θ^i with
//! c = (phase series of [`crate::Phase::taylor4_series`]) ∗ (e^{−u} P_i(u) of
//! [`crate::TAYLOR4_EXP_T`]), and Γ = e^{−kt d}/h Σ c_i (θ_b^{i+1} − θ_a^{i+1})/(i+1): the
//! paper's constant-time formula (its eq. 2), errors included.

use glam::Vec3;

use crate::constants::{
    GL8_NODES, GL8_WEIGHTS, GL16_NODES, GL16_WEIGHTS, TAYLOR4_EXP_T, taylor4_polys,
};
use crate::{Phase, Segment, SegmentF32};

macro_rules! gl_phi {
    ($fname:ident, $seg:ty, $t:ty, $eval:ident) => {
        /// J of the segment by N-point Gauss–Legendre in the φ-form (`nodes`, `weights` on
        /// [−1, 1]).
        #[inline]
        pub fn $fname(seg: &$seg, phase: &Phase, nodes: &[f64], weights: &[f64]) -> $t {
            if seg.delta.is_nan() || seg.delta <= 0.0 {
                return 0.0;
            }
            let half = 0.5 * seg.delta;
            let k = seg.u / seg.sin_half_phi_a;
            let hg = matches!(phase, Phase::HenyeyGreenstein { .. });
            let mut sum: $t = 0.0;
            for (&x, &wt) in nodes.iter().zip(weights) {
                let (x, wt) = (x as $t, wt as $t);
                let dk = half * (1.0 - x);
                let phik = seg.phi_b + half * (1.0 + x);
                let s = (0.5 * phik).sin();
                let w = s * s;
                let w_bar = if hg {
                    let c = (0.5 * (seg.psi_a + dk)).sin();
                    c * c
                } else {
                    1.0 - w
                };
                let expo = k * (0.5 * dk).sin() / s;
                sum += wt * phase.$eval(w, w_bar) * (-expo).exp();
            }
            half * sum
        }
    };
}

gl_phi!(j_gl_phi, Segment, f64, eval_w);
gl_phi!(j_gl_phi_f32, SegmentF32, f32, eval_w_f32);

/// Γ of the segment by 16-point Gauss–Legendre in the φ-form, entirely in f32: the per-pixel
/// evaluator (the GPU runs the same arithmetic). `dir` must be unit length; x_a ≤ x_b are
/// distances from `origin`; the light has unit intensity and the result is per unit scattering
/// coefficient (multiply by σs·I).
#[inline]
pub fn gamma_gl16_f32(
    phase: &Phase,
    kt: f32,
    origin: Vec3,
    dir: Vec3,
    x_a: f32,
    x_b: f32,
    light: Vec3,
) -> f32 {
    let seg = SegmentF32::new(kt, origin, dir, x_a, x_b, light);
    seg.prefactor() * j_gl_phi_f32(&seg, phase, &GL16_NODES, &GL16_WEIGHTS)
}

/// [`gamma_gl16_f32`] with 8 nodes (the budget evaluator).
#[inline]
pub fn gamma_gl8_f32(
    phase: &Phase,
    kt: f32,
    origin: Vec3,
    dir: Vec3,
    x_a: f32,
    x_b: f32,
    light: Vec3,
) -> f32 {
    let seg = SegmentF32::new(kt, origin, dir, x_a, x_b, light);
    seg.prefactor() * j_gl_phi_f32(&seg, phase, &GL8_NODES, &GL8_WEIGHTS)
}

/// The paper's degree-4 coefficients c_0..c_4(u) of Λ_u(θ) = Σ c_i θ^i, without the common
/// factor e^{−u}.
pub fn taylor4_coefficients(phase: &Phase, u: f64) -> [f64; 5] {
    let b = phase.taylor4_series();
    let a = taylor4_polys(&TAYLOR4_EXP_T, u);
    let mut c = [0.0; 5];
    for i in 0..5 {
        for j in 0..=i {
            c[i] += b[j] * a[i - j];
        }
    }
    c
}

/// Γ of the segment by the paper's Taylor-4 formula.
pub fn gamma_taylor4(seg: &Segment, phase: &Phase) -> f64 {
    let c = taylor4_coefficients(phase, seg.u);
    let (ta, tb) = (seg.theta_a, seg.theta_b);
    let mut sum = 0.0;
    let (mut pa, mut pb) = (ta, tb);
    for (i, ci) in c.iter().enumerate() {
        sum += ci * (pb - pa) / (i as f64 + 1.0);
        pa *= ta;
        pb *= tb;
    }
    (-seg.kt * seg.d - seg.u).exp() / seg.h * sum
}
