//! The wgpu real-time renderer of crepuscular: atmospheric single scattering with exact
//! volumetric shadows (Biri, Arquès & Michelin, WSCG 2006), in HDR float targets.
//!
//! Modules:
//! * [`context`]: instance/adapter/device with a forced-backend option and a clear error when
//!   no adapter exists.
pub mod context;
pub use context::{ContextError, ContextOptions, GpuContext, test_context};
