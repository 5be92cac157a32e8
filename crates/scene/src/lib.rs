//! Scene model (work in progress).
pub mod animation;
pub mod camera;
pub mod error;
pub(crate) mod span;
pub mod tonemap;
