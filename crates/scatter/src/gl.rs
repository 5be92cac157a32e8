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

macro_rules! phi_rule {
    ($node:ident, $rule:ident, $seg:ty, $t:ty, $eval:ident) => {
        /// One node of the φ-form Gauss–Legendre rule on a segment (docs/math.md §7a): the
        /// angles φ = φ_b + Δ(1 + x)/2, δ = φ_a − φ = Δ(1 − x)/2 and ψ = π − φ = ψ_a + δ
        /// (from ψ_a, accurate at the forward peak), sin(φ/2), and the phase function's
        /// arguments w = sin²(φ/2) and w̄: sin²(ψ/2) for Henyey–Greenstein, whose denominator
        /// needs it at the forward peak, 1 − w for the other phases.
        #[derive(Clone, Copy, Debug)]
        pub struct $node {
            /// φ at the node.
            pub phi: $t,
            /// ψ = π − φ at the node, from ψ_a.
            pub psi: $t,
            /// δ = φ_a − φ at the node.
            pub delta: $t,
            /// sin(φ/2).
            pub sin_half_phi: $t,
            /// w = sin²(φ/2) = (1 + cos α)/2.
            pub w: $t,
            /// w̄ = (1 − cos α)/2.
            pub w_bar: $t,
        }

        impl $node {
            /// The node's distance along the ray, x = d + h cot φ, with cos φ and sin φ taken
            /// from ψ above π/2, where φ near π carries the absolute rounding of its type.
            #[inline]
            pub fn x(&self, seg: &$seg) -> $t {
                Self::x_at(seg, self.phi, self.psi)
            }

            /// x = d + h cot φ at any φ of the segment, ψ = π − φ (the integrand in φ of the
            /// adaptive rules).
            #[inline]
            pub fn x_at(seg: &$seg, phi: $t, psi: $t) -> $t {
                let (sin_phi, cos_phi) = if phi > 0.5 * (std::f64::consts::PI as $t) {
                    (psi.sin(), -psi.cos())
                } else {
                    (phi.sin(), phi.cos())
                };
                seg.d + seg.h * cos_phi / sin_phi
            }
        }

        /// The φ-form rule on the segment (`nodes`, `weights` on [−1, 1]):
        /// (Δ/2) Σ_k w_k p(w_k, w̄_k) T_k, per channel, with `transmittance` giving T_k at each
        /// node (the closed-form exponential of the homogeneous medium, or a medium's optical
        /// depths, density and emission). 0 for an empty or NaN segment.
        #[inline]
        pub fn $rule<const N: usize>(
            seg: &$seg,
            phase: &Phase,
            nodes: &[f64],
            weights: &[f64],
            mut transmittance: impl FnMut(&$node) -> [$t; N],
        ) -> [$t; N] {
            let mut sum = [0.0; N];
            if !(seg.delta > 0.0) {
                return sum;
            }
            let half = 0.5 * seg.delta;
            let hg = matches!(phase, Phase::HenyeyGreenstein { .. });
            for (&x, &wt) in nodes.iter().zip(weights) {
                let (x, wt) = (x as $t, wt as $t);
                let delta = half * (1.0 - x);
                let phi = seg.phi_b + half * (1.0 + x);
                let psi = seg.psi_a + delta;
                let sin_half_phi = (0.5 * phi).sin();
                let w = sin_half_phi * sin_half_phi;
                let w_bar = if hg {
                    let c = (0.5 * psi).sin();
                    c * c
                } else {
                    1.0 - w
                };
                let node = $node {
                    phi,
                    psi,
                    delta,
                    sin_half_phi,
                    w,
                    w_bar,
                };
                let wp = wt * phase.$eval(w, w_bar);
                let t = transmittance(&node);
                for (s, t) in sum.iter_mut().zip(t) {
                    *s += wp * t;
                }
            }
            sum.map(|s| half * s)
        }
    };
}

phi_rule!(PhiNode, phi_rule, Segment, f64, eval_w);
phi_rule!(PhiNodeF32, phi_rule_f32, SegmentF32, f32, eval_w_f32);

/// J of the segment by N-point Gauss–Legendre in the φ-form (`nodes`, `weights` on [−1, 1]):
/// [`phi_rule`] with the homogeneous medium's T_k = exp(−k sin(δ_k/2)/sin(φ_k/2)),
/// k = u/sin(φ_a/2).
#[inline]
pub fn j_gl_phi(seg: &Segment, phase: &Phase, nodes: &[f64], weights: &[f64]) -> f64 {
    let k = seg.u / seg.sin_half_phi_a;
    let [j] = phi_rule(seg, phase, nodes, weights, |n| {
        [(-(k * (0.5 * n.delta).sin() / n.sin_half_phi)).exp()]
    });
    j
}

/// [`j_gl_phi`] in f32 (the GPU's `gl_node`).
#[inline]
pub fn j_gl_phi_f32(seg: &SegmentF32, phase: &Phase, nodes: &[f64], weights: &[f64]) -> f32 {
    let k = seg.u / seg.sin_half_phi_a;
    let [j] = phi_rule_f32(seg, phase, nodes, weights, |n| {
        [(-(k * (0.5 * n.delta).sin() / n.sin_half_phi)).exp()]
    });
    j
}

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
