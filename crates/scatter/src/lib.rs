//! Single scattering from point lights in homogeneous media (Biri, Arquès & Michelin 2006).
//!
//! See `../shared/design/MATH.md` for the derivations this crate implements.
