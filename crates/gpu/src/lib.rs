//! The wgpu real-time renderer of crepuscular: atmospheric single scattering with exact
//! volumetric shadows (Biri, Arquès & Michelin, WSCG 2006), in HDR float targets.
//!
//! ```no_run
//! let context = gpu::GpuContext::new(&gpu::ContextOptions::default())?; // or fall back to cpu
//! let frame = scene::builtin::load("sphere-spot")?.frame(0.0);
//! let mut renderer = gpu::Renderer::new(&context);
//! let (linear_rgb, stats) =
//!     renderer.render(&context, &frame, 800, 600, &gpu::RenderOptions::default())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The image is the radiance model of crates/cpu (its crate documentation), which the tests
//! hold the GPU to (relative RMSE ≤ 1% on every built-in scene). For a window, render with
//! [`Renderer::render_complete`] (or [`Renderer::render_frame`], one pass over the frame) and
//! draw [`Renderer::hdr_target`] to the surface with
//! [`ToneMapPass`].
//!
//! An engine that has its own device wraps it with [`GpuContext::from_device`]; the renderer
//! uses what that device was created with (wgpu's default features and limits are enough up
//! to about 5792 × 5792 pixels) and returns [`RenderError::TooLarge`] beyond its limits.
//!
//! Adapter notes: lavapipe (Mesa 22.3) crashes in `vkCmdBeginDebugUtilsLabelEXT` when a debug
//! group is pushed on an encoder that also writes timestamps, so the renderer labels its passes
//! and resources but pushes no encoder debug groups. Vulkan lets `atan2` be 4096 ulp off and
//! `sin` 2⁻¹¹ absolute; the Γ evaluators use their own (`gamma.wgsl`).
//!
//! Modules:
//! * [`context`]: instance/adapter/device with a forced-backend option and a clear error when
//!   no adapter exists.
//! * [`gamma`]: Γ in WGSL (`gl16`, `gl8`, `taylor4`, bounded `gl16`, height-fog `gl16`) with
//!   constants generated from crepuscular-scatter, and compute passes evaluating it for a batch
//!   of segments.
//! * [`frame_data`]: the GPU twins of the frame (camera, media, lights, materials) and the CPU
//!   stages 1–2 (silhouettes, shadow planes, caps, the paper's order).
//! * [`renderer`]: the public API and the per-frame list of stages.
//! * [`scene_pass`]: stages 3–4 (depth pre-pass, fog, stencil shadow volumes, surface light,
//!   Γ on lit surfaces) and the layouts of the world and G-buffer bind groups.
//! * [`planes_exact`], [`planes_paper`]: stage 5 in the exact mode (crossing lists and their
//!   resolve) and the paper's mode (sorted planes and its stencil rule).
//! * [`planes_compute`]: the compute mode's binning and per-pixel walk.
//! * [`march`]: the march mode, the engines' baseline: shadow maps and a ray march.
//! * [`work`]: hardware-independent work counters of a frame.
//! * [`target`]: HDR float targets (`Rgba32Float` where blendable, else `Rgba16Float`), the
//!   add/subtract blend states, linear readback.
//! * [`tonemap`]: the display transform (exposure, ACES/Reinhard/clamp, sRGB) as a GPU pass.
//! * [`shaders`]: every WGSL source as compiled, for validation.
//! * [`buffers`]: the frame-data buffers kept and rewritten across frames.
//! * [`timing`]: stage names, GPU timestamps per pass, what each pass used.
//! * [`pipeline`]: the descriptor helpers the passes share (public only those a caller needs
//!   for a full-screen pass of its own, such as the viewer's blit).

pub mod border;
pub mod buffers;
pub mod context;
mod error;
pub mod frame_data;
pub mod gamma;
pub mod march;
pub mod pipeline;
pub mod planes_compute;
pub mod planes_exact;
pub mod planes_paper;
pub mod renderer;
pub mod scene_pass;
pub mod shaders;
pub mod target;
pub mod timing;
pub mod tonemap;
pub mod work;
pub use context::{ContextError, ContextOptions, GpuContext, test_context};
pub use march::{MapWork, MarchOptions, MarchOptionsError};
pub use renderer::{FrameStats, RenderError, RenderOptions, Renderer, ShadowMode};
pub use target::{BLEND_ADD, BLEND_SUBTRACT, HdrFormat, HdrTarget, ReadbackError};
pub use timing::{PassRecord, PassTime, StageTime};
pub use tonemap::ToneMapPass;
/// The wgpu this crate is built on (for callers that pass wgpu types such as `Backends`).
pub use wgpu;
pub use work::{Distribution, WorkCounters};
