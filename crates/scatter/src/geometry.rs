//! Per-segment geometry of a view ray relative to a point light (docs/math.md §1, §3, §7a).
//!
//! For the ray X(x) = O + xω and the light S: d = (S − O)·ω, h = |(S − O) × ω| (clamped to
//! [`crate::H_MIN`]), and for the segment [x_a, x_b] the φ-angles φ = atan2(h, x − d) ∈ (0, π)
//! between ω and SX, their complements ψ = π − φ computed directly (accurate at the forward
//! peak), the segment's angular width Δ = φ_a − φ_b computed without cancellation, and
//! t_a = tan(π/4 + θ_a/2) = cot(φ_a/2) in the cancellation-free form of the two signs of
//! x_a − d. With these, Γ(A→B) = e^{−kt(x_a + r_a)} / h · J, where
//! J = ∫_{φ_b}^{φ_a} p(−cos φ) e^{−u(cot(φ/2) − t_a)} dφ is O(1) (docs/math.md §3, eq. (2b),
//! from any start point A, so that lit sub-segments integrate directly).

use glam::{DVec3, Vec3};

use crate::H_MIN;

macro_rules! segment_geometry {
    ($name:ident, $t:ty, $v:ty, $hmin:expr) => {
        /// Geometry of one segment [x_a, x_b] of a view ray against a point light.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name {
            /// Extinction kt per scene unit.
            pub kt: $t,
            /// Signed distance from the camera O to T, the foot of the perpendicular from S.
            pub d: $t,
            /// Distance from S to the view line, clamped to ≥ H_MIN.
            pub h: $t,
            /// Segment start, distance from O.
            pub x_a: $t,
            /// Segment end, distance from O.
            pub x_b: $t,
            /// Optical distance u = kt·h.
            pub u: $t,
            /// φ at the segment start.
            pub phi_a: $t,
            /// φ at the segment end.
            pub phi_b: $t,
            /// ψ = π − φ at the segment start.
            pub psi_a: $t,
            /// ψ = π − φ at the segment end.
            pub psi_b: $t,
            /// Δ = φ_a − φ_b ≥ 0.
            pub delta: $t,
            /// θ_a = atan((x_a − d)/h), computed directly (accurate near 0).
            pub theta_a: $t,
            /// θ_b = atan((x_b − d)/h).
            pub theta_b: $t,
            /// t_a = cot(φ_a/2).
            pub t_a: $t,
            /// sin(φ_a/2).
            pub sin_half_phi_a: $t,
            /// |SA|, light-path length at the segment start.
            pub r_a: $t,
        }

        impl $name {
            /// Geometry of [x_a, x_b] on the ray `origin + x·dir` (|dir| = 1) for a light at
            /// `light`. Inputs are not validated (see [`crate::try_gamma`]).
            #[inline]
            pub fn new(kt: $t, origin: $v, dir: $v, x_a: $t, x_b: $t, light: $v) -> Self {
                let v = light - origin;
                let d = v.dot(dir);
                let h = v.cross(dir).length().max($hmin);
                Self::from_dh(kt, d, h, x_a, x_b)
            }

            /// Geometry from the scalars d, h (h is clamped to ≥ H_MIN).
            #[inline]
            pub fn from_dh(kt: $t, d: $t, h: $t, x_a: $t, x_b: $t) -> Self {
                let h = h.max($hmin);
                let (ea, eb) = (x_a - d, x_b - d);
                let phi_a = h.atan2(ea);
                let phi_b = h.atan2(eb);
                let psi_a = h.atan2(-ea);
                let delta = (h * (x_b - x_a)).atan2(h * h + ea * eb).max(0.0);
                let r_a = ea.hypot(h);
                let t_a = if ea >= 0.0 {
                    (ea + r_a) / h
                } else {
                    h / (r_a - ea)
                };
                Self {
                    kt,
                    d,
                    h,
                    x_a,
                    x_b,
                    u: kt * h,
                    phi_a,
                    phi_b,
                    psi_a,
                    psi_b: h.atan2(-eb),
                    delta,
                    theta_a: ea.atan2(h),
                    theta_b: eb.atan2(h),
                    t_a,
                    sin_half_phi_a: (0.5 * phi_a).sin(),
                    r_a,
                }
            }

            /// ln of the prefactor e^{−kt(x_a + r_a)}/h of Γ = prefactor · J.
            #[inline]
            pub fn ln_prefactor(&self) -> $t {
                -self.kt * (self.x_a + self.r_a) - self.h.ln()
            }

            /// The prefactor e^{−kt(x_a + r_a)}/h of Γ = prefactor · J.
            #[inline]
            pub fn prefactor(&self) -> $t {
                (-self.kt * (self.x_a + self.r_a)).exp() / self.h
            }
        }
    };
}

segment_geometry!(Segment, f64, DVec3, H_MIN);
segment_geometry!(SegmentF32, f32, Vec3, H_MIN as f32);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometry_matches_definitions() {
        let o = DVec3::new(1.0, 2.0, 3.0);
        let w = DVec3::new(1.0, 2.0, -2.0) / 3.0;
        // S = O + 4ω + 3n with n ⊥ ω: d = 4, h = 3.
        let n = DVec3::new(2.0, -1.0, 0.0) / 5f64.sqrt();
        let s = o + 4.0 * w + 3.0 * n;
        let g = Segment::new(0.5, o, w, 1.0, 9.0, s);
        // Closed-form values computed from 3-4-5 triangles; 1e−14 allows the rounding of the
        // cross product and atan2.
        assert!((g.d - 4.0).abs() < 1e-14 && (g.h - 3.0).abs() < 1e-14);
        assert!((g.r_a - 18f64.sqrt()).abs() < 1e-14);
        assert!((g.phi_a - 3f64.atan2(-3.0)).abs() < 1e-14);
        assert!((g.phi_b - 3f64.atan2(5.0)).abs() < 1e-14);
        assert!((g.delta - (g.phi_a - g.phi_b)).abs() < 1e-14);
        assert!((g.psi_a + g.phi_a - std::f64::consts::PI).abs() < 1e-14);
        assert!((g.t_a - 1.0 / (0.5 * g.phi_a).tan()).abs() < 1e-14);
        // x + r = d + h t (docs/math.md §3).
        assert!((1.0 + g.r_a - (g.d + g.h * g.t_a)).abs() < 1e-13);
    }

    #[test]
    fn h_is_clamped_on_rays_through_the_light() {
        let g = Segment::new(1.0, DVec3::ZERO, DVec3::X, 0.0, 2.0, DVec3::X);
        assert_eq!(g.h, H_MIN);
        assert!(g.prefactor().is_finite() && g.t_a.is_finite() && g.delta.is_finite());
    }
}
