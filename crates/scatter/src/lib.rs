//! The scattering core of crepuscular: phase functions, homogeneous media, convex bounded media
//! and the in-scattering evaluators Γ for a point light (Biri, Arquès & Michelin, "Real time
//! rendering of atmospheric scattering and volumetric shadows", WSCG 2006).
//!
//! Symbols follow the paper and the project's MATH.md: `kt` extinction per scene unit,
//! `albedo` Ω, σs = Ω·kt, `g` the Henyey–Greenstein asymmetry, `d` the signed distance from the
//! camera O to the foot T of the perpendicular from the light S onto the view line, `h` = |ST|,
//! `theta` θ the angle at S from ST, `phi` φ = π/2 − θ, `u` = kt·h.
//!
//! No GPU, no I/O; everything is available in f64 and the per-pixel evaluators also in f32.

mod error;
mod medium;
mod method;
mod phase;
mod shape;

pub use error::ScatterError;
pub use medium::Medium;
pub use method::Method;
pub use phase::Phase;
pub use shape::ConvexShape;

pub use glam::DVec3;
