//! The scattering core of crepuscular: phase functions, homogeneous media, convex bounded media
//! and the in-scattering evaluators Γ for a point light (Biri, Arquès & Michelin, "Real time
//! rendering of atmospheric scattering and volumetric shadows", WSCG 2006).
//!
//! Symbols follow the paper and docs/math.md §1: `kt` extinction per scene unit,
//! `albedo` Ω, σs = Ω·kt, `g` the Henyey–Greenstein asymmetry, `d` the signed distance from the
//! camera O to the foot T of the perpendicular from the light S onto the view line, `h` = |ST|,
//! `theta` θ the angle at S from ST, `phi` φ = π/2 − θ, `u` = kt·h.
//!
//! Entry points: [`gamma`] (any [`Method`] by name), [`try_gamma`] (checked), [`gamma_bounded`]
//! (convex media), and the per-pixel f32 fast path [`gamma_gl16_f32`]. Constants shared with the
//! GPU shaders are in [`constants`], with [`wgsl_constants`] to emit them as WGSL.
//!
//! No GPU, no I/O; everything is available in f64 and the per-pixel evaluators also in f32.

// `!(x > 0.0)` is this crate's idiom for "not a positive number, NaN included" (height.rs):
// the negated comparison is deliberate wherever it appears.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accuracy;
pub mod constants;
mod error;
pub mod exact;
mod gamma;
mod geometry;
pub mod gl;
pub mod height;
pub mod logpole;
mod medium;
mod method;
mod phase;
pub mod quadrature;
#[cfg(feature = "query")]
pub mod query;
mod shape;

pub use constants::{H_MIN, TAYLOR4_EXP_T, wgsl_constants};
pub use error::ScatterError;
pub use gamma::{
    RModel, check_gamma_args, gamma, gamma_bounded, gamma_f32, gamma_segment, j_segment, try_gamma,
};
pub use geometry::{Segment, SegmentF32};
pub use gl::{gamma_gl8_f32, gamma_gl16_f32};
pub use height::HeightFog;
pub use medium::Medium;
pub use method::Method;
pub use phase::Phase;
pub use shape::ConvexShape;

pub use glam::DVec3;
