//! The wgpu real-time renderer of crepuscular: atmospheric single scattering with exact
//! volumetric shadows (Biri, Arquès & Michelin, WSCG 2006), in HDR float targets.
//!
//! Modules:
//! * [`context`]: instance/adapter/device with a forced-backend option and a clear error when
//!   no adapter exists.
//! * [`gamma`]: Γ in WGSL (`gl16`, `gl8`, `taylor4`, bounded `gl16`) with constants generated
//!   from crepuscular-scatter, and a compute pass evaluating it for a batch of segments.
//! * [`frame_data`]: the GPU twins of the frame (camera, media, lights, materials) and the CPU
//!   stages 1–2 (silhouettes, shadow planes, caps, paper order and meshing).
//! * [`renderer`]: the per-frame pipeline (stages 3–5), exact and paper shadow modes, timings.
//! * [`target`]: HDR float targets (`Rgba32Float` where blendable, else `Rgba16Float`), the
//!   add/subtract blend states, linear readback.
//! * [`tonemap`]: the display transform (exposure, ACES/Reinhard/clamp, sRGB) as a GPU pass.
pub mod context;
pub mod frame_data;
pub mod gamma;
pub mod renderer;
pub mod shaders;
pub mod target;
pub mod tonemap;
pub use context::{ContextError, ContextOptions, GpuContext, test_context};
pub use renderer::{FrameStats, RenderError, RenderOptions, Renderer, ShadowMode, StageTime};
pub use target::{BLEND_ADD, BLEND_SUBTRACT, HdrFormat, HdrTarget, ReadbackError};
pub use tonemap::ToneMapPass;
/// The wgpu this crate is built on (for callers that pass wgpu types such as `Backends`).
pub use wgpu;
