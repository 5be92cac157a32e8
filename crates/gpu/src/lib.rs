//! The wgpu real-time renderer of crepuscular: atmospheric single scattering with exact
//! volumetric shadows (Biri, Arquès & Michelin, WSCG 2006), in HDR float targets.
//!
//! Modules:
//! * [`context`]: instance/adapter/device with a forced-backend option and a clear error when
//!   no adapter exists.
//! * [`target`]: HDR float targets (`Rgba32Float` where blendable, else `Rgba16Float`), the
//!   add/subtract blend states, linear readback.
//! * [`tonemap`]: the display transform (exposure, ACES/Reinhard/clamp, sRGB) as a GPU pass.
pub mod context;
pub mod shaders;
pub mod target;
pub mod tonemap;
pub use context::{ContextError, ContextOptions, GpuContext, test_context};
pub use target::{BLEND_ADD, BLEND_SUBTRACT, HdrFormat, HdrTarget, ReadbackError};
pub use tonemap::ToneMapPass;
