//! The real-time renderer: the per-frame pipeline of docs/architecture.md §5 for every light, in
//! HDR float targets, with per-stage GPU timings.
//!
//! Stages (numbered as the paper's Table 1 and docs/architecture.md §5):
//! 1. **silhouettes** (CPU, `geometry`, cached per light and caster; CPU clock);
//! 2. **shadow planes** (CPU: planes, caps, flip surfaces, the compute mode's
//!    surface records and camera counts, or the paper order; CPU clock);
//! 3. **scene** (GPU): depth pre-pass into a G-buffer (the visible point P and its distance along
//!    the pixel's primary ray, the viewer-facing geometric normal, the material), ambient fog,
//!    and per light the z-fail stencil shadow volumes (side quads and front caps with the depth
//!    test, back caps at infinity without it, so the count is right with the camera inside a
//!    volume and for background pixels), then Blinn–Phong where the stencil is 0, attenuated on
//!    the light and view paths by the exact optical depth;
//! 4. **Γ on lit surfaces** (GPU): where the stencil is 0, Γ(O→P) summed over the view ray's
//!    media pieces (P at 10⁶(1 + |OS|) for background pixels);
//! 5. **shadow planes** (GPU), in one of three [`ShadowMode`]s:
//!    * `exact`: every flip-surface crossing in front of P is appended to a per-pixel linked
//!      list (node pool + atomic counter); a resolve pass sorts each pixel's crossings and walks
//!      the count from P's stencil state toward the camera, adding +Γ(O→X) where a lit segment
//!      ends and −Γ(O→X) where one starts — exact in 3D, order-independent;
//!    * `paper`: the surfaces drawn back to front in the paper's order with its stencil rule
//!      (§5.1.5), additive on front faces, subtractive on back faces (float target: nothing
//!      clamps). Γ is evaluated **per fragment**, at the pixel ray's exact crossing with the
//!      plane, so the paper's order and stencil rule are the mode's only approximations, which
//!      is what the mode is kept to measure (why not per vertex: docs/architecture.md §8);
//!    * `compute`: after the depth pre-pass everything is compute ([`crate::planes_compute`]):
//!      the flip surfaces are binned into screen tiles, and one pass per pixel intersects its
//!      tile's surfaces, sorts the crossings and walks the count from the camera's exact count
//!      to P; the count at P decides the surface shadow (no stencil volumes), Γ is evaluated at
//!      lit↔shadowed transitions only, and the pass adds the fog and the surface light too
//!      (stages 3–4 of the other modes are folded into it and timed as stage 5).
//!
//! The radiance is crates/cpu's model (its crate documentation), so the GPU and the analytic
//! CPU renderer agree per pixel; Γ is the WGSL φ-form Gauss–Legendre of `gamma.wgsl` with the
//! exact optical depth through the media field at every node. In an exponential height fog
//! (docs/math.md §12; any medium, global or bounded) optical depths are the fog's closed-form
//! columns, in-scattering is integrated on the parts of the height plan (`fog_plan`, the f32
//! twin of `scatter::height::plan`) in every shadow mode, and a global height fog attenuates
//! the sun's path (the sun's in-scattering then has a closed form where the fog is the only
//! medium).
//!
//! The renderer does not assume headless: [`Renderer::render_frame`] renders a frame into its HDR
//! target and [`crate::ToneMapPass`] maps that to any surface; [`Renderer::render`] also reads
//! the linear radiance back.

use std::time::Instant;

use scene::Frame;

use crate::buffers::StreamBuffer;
use crate::frame_data::{
    CpuStageTimes, FLIP_ATTRIBUTES, FlipVertex, FrameError, FrameGeometry, GeometryCache,
    LightUniform, OBJECT_ATTRIBUTES, ObjectVertex, POSITION_ATTRIBUTES,
};
use crate::gamma::GpuMethod;
use crate::march::{MarchOptions, MarchOptionsError, MarchPass};
use crate::planes_compute::ComputePass;
use crate::target::{BLEND_ADD, HdrFormat, HdrTarget, ReadbackError, read_buffer, read_words};
use crate::{GpuContext, gamma};

/// How the shadow planes of stage 5 are rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ShadowMode {
    /// Per-pixel crossing lists, sorted and walked: exact (default).
    #[default]
    Exact,
    /// The paper's back-to-front order and stencil rule, Γ per fragment.
    Paper,
    /// Tile-binned flip surfaces and a per-pixel walk in compute shaders: no rasterized
    /// shadow plane, no stencil, no per-pixel list ([`crate::planes_compute`]).
    Compute,
    /// The engines' baseline: shadow maps and a ray march with a shadow-map lookup per step
    /// ([`crate::march`], [`RenderOptions::march`]). Approximate: its error falls with the
    /// steps and the map size; no shadow plane is built.
    March,
}

impl ShadowMode {
    /// `exact`, `paper`, `compute` or `march`.
    pub fn name(self) -> &'static str {
        match self {
            ShadowMode::Exact => "exact",
            ShadowMode::Paper => "paper",
            ShadowMode::Compute => "compute",
            ShadowMode::March => "march",
        }
    }

    /// Every mode, in the viewer's M-key order.
    pub const ALL: [ShadowMode; 4] = [
        ShadowMode::Exact,
        ShadowMode::Paper,
        ShadowMode::Compute,
        ShadowMode::March,
    ];

    /// Whether the mode builds shadow planes (stages 1–2); march mode uses shadow maps.
    pub fn uses_planes(self) -> bool {
        self != ShadowMode::March
    }

    /// The next mode in [`ShadowMode::ALL`] (the viewer's M key).
    pub fn next(self) -> ShadowMode {
        let i = ShadowMode::ALL.iter().position(|&m| m == self).unwrap_or(0);
        ShadowMode::ALL[(i + 1) % ShadowMode::ALL.len()]
    }

    /// Parses `exact`, `paper`, `compute` or `march`.
    pub fn parse(name: &str) -> Result<ShadowMode, RenderError> {
        match name.trim().to_ascii_lowercase().as_str() {
            "exact" => Ok(ShadowMode::Exact),
            "paper" => Ok(ShadowMode::Paper),
            "compute" => Ok(ShadowMode::Compute),
            "march" => Ok(ShadowMode::March),
            _ => Err(RenderError::UnknownShadowMode {
                name: name.trim().to_string(),
            }),
        }
    }
}

/// Options of a render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Stage-5 mode. Default [`ShadowMode::Exact`].
    pub shadow_mode: ShadowMode,
    /// Γ evaluator: [`GpuMethod::Gl16`] (default), [`GpuMethod::Gl8`], or the paper's
    /// [`GpuMethod::Taylor4`] (used where its assumptions hold: light paths through one
    /// homogeneous medium, with the paper's constant R in bounded media; Gauss–Legendre 16
    /// with exact light paths elsewhere, height-fog pieces included, as in crates/cpu).
    pub method: GpuMethod,
    /// Crossing-list pool size in nodes per pixel (exact mode), default 8; the pool grows by
    /// itself when a frame overflows it.
    pub nodes_per_pixel: u32,
    /// Collect [`FrameStats::work`] (hardware-independent work counters per pixel; costs a
    /// readback of a few bytes per pixel). Default off.
    pub work: bool,
    /// March mode's steps, shadow-map size and PCF.
    pub march: MarchOptions,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            shadow_mode: ShadowMode::Exact,
            method: GpuMethod::Gl16,
            nodes_per_pixel: 8,
            work: false,
            march: MarchOptions::default(),
        }
    }
}

/// Why a render failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The frame holds something the GPU renderer cannot draw.
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// Reading results back failed.
    #[error(transparent)]
    Readback(#[from] ReadbackError),
    /// `--shadow-mode` is none of `exact`, `paper`, `compute`, `march`.
    #[error("unknown shadow mode '{name}' (expected exact, paper, compute or march)")]
    UnknownShadowMode {
        /// The rejected name.
        name: String,
    },
    /// March mode's options do not fit the device or the frame.
    #[error(transparent)]
    March(#[from] MarchOptionsError),
    /// A zero-sized image.
    #[error("image size {width}×{height} has a zero side")]
    BadSize {
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
    },
    /// An Rgba32Float target asked of a device that cannot blend it.
    #[error(
        "Rgba32Float radiance targets need the FLOAT32_BLENDABLE feature, which this device \
         was not created with; use Rgba16Float"
    )]
    Unblendable,
    /// An image larger than one of the device's limits allows.
    #[error("image size {width}×{height} is too large for this device: {what} exceeds its {limit}")]
    TooLarge {
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
        /// What does not fit, with its size.
        what: String,
        /// The limit, with its value.
        limit: String,
    },
}

/// One timed stage of a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct StageTime {
    /// The paper's stage number (1–5).
    pub stage: u32,
    /// Its name.
    pub name: &'static str,
    /// Milliseconds.
    pub ms: f64,
    /// Which clock measured it: "cpu" or "gpu".
    pub clock: &'static str,
}

/// What a frame did.
#[derive(Clone, Debug, Default)]
pub struct FrameStats {
    /// Stage times (stages 1–2 on the CPU clock, 3–5 from GPU timestamps when the adapter
    /// has them; otherwise stages 3–5 are absent).
    pub stages: Vec<StageTime>,
    /// Shadow planes over all lights.
    pub shadow_planes: usize,
    /// Flip surfaces (shadow planes and front caps of undrawn casters) over all lights.
    pub flip_surfaces: usize,
    /// Crossing-list nodes written (exact mode).
    pub list_nodes: u32,
    /// Crossings dropped because the node pool was full (the frame was re-rendered with a
    /// larger pool when this happened in [`Renderer::render`]).
    pub list_overflow: u32,
    /// Pixels with more crossings than the resolve holds (64).
    pub pixel_overflow: u32,
    /// Pixel walks whose count went negative (crossings and stencil disagreeing at P).
    pub inconsistent_walks: u32,
    /// Wall-clock time of the whole frame, CPU stages to GPU completion, milliseconds.
    pub frame_ms: f64,
    /// Compute mode: (tile, flip surface) pairs the binning listed.
    pub tile_pairs: u32,
    /// Every timed GPU pass (empty without timestamp queries).
    pub pass_times: Vec<PassTime>,
    /// What each GPU pass of the frame used, in order.
    pub passes: Vec<PassRecord>,
    /// The frame's work counters, with [`RenderOptions::work`].
    pub work: Option<crate::WorkCounters>,
}

/// One timed GPU pass.
#[derive(Clone, Debug, PartialEq)]
pub struct PassTime {
    /// The paper's stage (3–5) it belongs to.
    pub stage: u32,
    /// The pass's label.
    pub label: &'static str,
    /// Milliseconds (GPU timestamps).
    pub ms: f64,
}

/// What one GPU pass of a frame used: enough to check what a mode does not use (compute
/// mode: no stencil, no crossing lists).
#[derive(Clone, Debug, PartialEq)]
pub struct PassRecord {
    /// The pass's label.
    pub label: &'static str,
    /// A compute pass (else a render pass).
    pub compute: bool,
    /// A depth attachment.
    pub depth: bool,
    /// A stencil aspect that the pass clears, writes or tests.
    pub stencil: bool,
    /// The labels of the buffers and storage textures it binds beyond the world and G-buffer
    /// groups.
    pub resources: Vec<&'static str>,
}

impl PassRecord {
    fn render(label: &'static str, depth: bool, stencil: bool) -> PassRecord {
        PassRecord {
            label,
            compute: false,
            depth,
            stencil,
            resources: Vec::new(),
        }
    }
}

const STAGE_NAMES: [&str; 5] = [
    "silhouettes",
    "shadow planes",
    "scene",
    "lit surfaces",
    "shadow-plane contributions",
];

/// Stencil state of the z-fail shadow-volume faces drawn with the depth test (side quads and
/// front caps): back faces increment and front faces decrement where the depth test fails
/// (the face is behind the visible point).
const STENCIL_ZFAIL: wgpu::StencilState = wgpu::StencilState {
    front: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Always,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::DecrementWrap,
        pass_op: wgpu::StencilOperation::Keep,
    },
    back: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Always,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::IncrementWrap,
        pass_op: wgpu::StencilOperation::Keep,
    },
    read_mask: 0xff,
    write_mask: 0xff,
};

/// Stencil state of the back caps at infinity, drawn with depth compare `Always`: they lie
/// behind every surface, so they always count as failing the depth test.
const STENCIL_DARK_CAP: wgpu::StencilState = wgpu::StencilState {
    front: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Always,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::DecrementWrap,
    },
    back: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Always,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::IncrementWrap,
    },
    read_mask: 0xff,
    write_mask: 0xff,
};

/// Stencil test "count = 0" (lit), no writes: reference 0.
const STENCIL_LIT: wgpu::StencilState = wgpu::StencilState {
    front: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Equal,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::Keep,
    },
    back: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Equal,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::Keep,
    },
    read_mask: 0xff,
    write_mask: 0,
};

/// The paper's stencil rule (§5.1.5), reference 1, surfaces drawn back to front: a
/// front-facing plane (entering shadow away from the camera) contributes where the count behind
/// it is 1 and a back-facing plane where it is 0 (1 > 0, `Greater`); whether or not its test
/// passed, a front face then decrements the count and a back face increments it, so the
/// stencil follows the shadow count toward the camera. Only surfaces in front of the visible
/// point may count: a fragment failing the stencil test never reaches the depth test (the
/// problem the paper describes in §5.1.5), so `fs_paper` discards hidden fragments itself and
/// the fixed-function depth test is off.
const STENCIL_PAPER: wgpu::StencilState = wgpu::StencilState {
    front: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Equal,
        fail_op: wgpu::StencilOperation::DecrementWrap,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::DecrementWrap,
    },
    back: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Greater,
        fail_op: wgpu::StencilOperation::IncrementWrap,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::IncrementWrap,
    },
    read_mask: 0xff,
    write_mask: 0xff,
};

/// Reversed-Z (depth = near / distance, 0 at infinity): "in front of" is `Greater`, strictly, so
/// a caster's front cap, which rasterizes to exactly its surface's depth, counts as behind it.
const DEPTH_IN_FRONT: wgpu::CompareFunction = wgpu::CompareFunction::Greater;

/// Largest number of timestamp queries per frame (2 per timed pass).
const MAX_QUERIES: u32 = 4096;

/// The complete WGSL of the renderer's scene module.
pub fn scene_wgsl() -> String {
    let mut s = gamma::library_wgsl();
    s.push('\n');
    s.push_str(include_str!("world.wgsl"));
    s.push('\n');
    s.push_str(include_str!("passes.wgsl"));
    s
}

/// The complete WGSL of the exact-mode module.
pub fn exact_wgsl() -> String {
    let mut s = scene_wgsl();
    s.push('\n');
    s.push_str(include_str!("planes_exact.wgsl"));
    s
}

/// The complete WGSL of the paper-mode module.
pub fn paper_wgsl() -> String {
    let mut s = scene_wgsl();
    s.push('\n');
    s.push_str(include_str!("planes_paper.wgsl"));
    s
}

/// Size-dependent GPU resources.
/// (Some fields only keep their GPU resources alive for the bind groups and views.)
struct Targets {
    width: u32,
    height: u32,
    hdr: HdrTarget,
    gbuffer_position: wgpu::Texture,
    gbuffer_normal: wgpu::Texture,
    _depth_stencil: wgpu::Texture,
    depth_view: wgpu::TextureView,
    _stencil_view: wgpu::TextureView,
    heads: wgpu::Buffer,
    _nodes: wgpu::Buffer,
    counters: wgpu::Buffer,
    /// Exact mode's work counters, 3 words per pixel ([`RenderOptions::work`]).
    pixel_work: wgpu::Buffer,
    capacity: u32,
    gbuffer_group: wgpu::BindGroup,
    append_group: wgpu::BindGroup,
    resolve_group: wgpu::BindGroup,
}

/// The renderer: pipelines and layouts, caches, and the targets of the last size.
pub struct Renderer {
    world_layout: wgpu::BindGroupLayout,
    gbuffer_layout: wgpu::BindGroupLayout,
    append_layout: wgpu::BindGroupLayout,
    resolve_layout: wgpu::BindGroupLayout,
    prepass: wgpu::RenderPipeline,
    fog: wgpu::RenderPipeline,
    volume: wgpu::RenderPipeline,
    dark_cap: wgpu::RenderPipeline,
    surface_light: wgpu::RenderPipeline,
    lit_gamma: wgpu::RenderPipeline,
    append: wgpu::RenderPipeline,
    resolve: wgpu::RenderPipeline,
    paper: wgpu::RenderPipeline,
    depth_format: wgpu::TextureFormat,
    hdr_format: HdrFormat,
    targets: Option<Targets>,
    cache: GeometryCache,
    queries: Option<(wgpu::QuerySet, wgpu::Buffer, wgpu::Buffer)>,
    timestamp_period: f32,
    nodes_per_pixel: u32,
    buffers: FrameBuffers,
    /// The compute mode's passes, built on its first frame.
    compute: Option<ComputePass>,
    /// The march mode's passes and shadow maps, built on its first frame.
    march: Option<MarchPass>,
}

/// The frame data buffers, kept across frames ([`crate::buffers`]).
struct FrameBuffers {
    frame: StreamBuffer,
    media: StreamBuffer,
    lights: StreamBuffer,
    materials: StreamBuffer,
    light_params: StreamBuffer,
    objects: StreamBuffer,
    /// The [`FrameGeometry::objects_generation`] whose triangles `objects` holds.
    objects_generation: Option<u64>,
    /// Per light: shadow volume, dark caps, flip surfaces, paper planes.
    per_light: Vec<[StreamBuffer; 4]>,
}

impl FrameBuffers {
    fn new() -> FrameBuffers {
        let storage = wgpu::BufferUsages::STORAGE;
        FrameBuffers {
            frame: StreamBuffer::new("frame uniform", wgpu::BufferUsages::UNIFORM),
            media: StreamBuffer::new("media", storage),
            lights: StreamBuffer::new("lights", storage),
            materials: StreamBuffer::new("materials", storage),
            light_params: StreamBuffer::new("per-light uniforms", wgpu::BufferUsages::UNIFORM),
            objects: StreamBuffer::new("object vertices", wgpu::BufferUsages::VERTEX),
            objects_generation: None,
            per_light: Vec::new(),
        }
    }

    /// Writes the frame's data, growing buffers where needed.
    fn upload(
        &mut self,
        context: &GpuContext,
        g: &FrameGeometry,
        frame_uniform: &crate::frame_data::FrameUniform,
    ) {
        let (device, queue) = (&context.device, &context.queue);
        self.frame
            .write(device, queue, bytemuck::bytes_of(frame_uniform));
        self.media
            .write(device, queue, bytemuck::cast_slice(&g.media));
        self.lights
            .write(device, queue, bytemuck::cast_slice(&g.lights));
        self.materials
            .write(device, queue, bytemuck::cast_slice(&g.materials));
        let light_count = g.lights.len().max(1);
        let mut light_bytes = vec![0u8; 256 * light_count];
        for i in 0..light_count {
            let u = LightUniform {
                index: i as u32,
                _pad: [0; 3],
            };
            light_bytes[256 * i..256 * i + 16].copy_from_slice(bytemuck::bytes_of(&u));
        }
        self.light_params.write(device, queue, &light_bytes);
        // Drawn triangles only when they changed (static scenes, or only lights moving).
        if self.objects_generation != Some(g.objects_generation) {
            self.objects
                .write(device, queue, bytemuck::cast_slice(&g.objects));
            self.objects_generation = Some(g.objects_generation);
        }
        while self.per_light.len() < g.per_light.len() {
            let vertex = wgpu::BufferUsages::VERTEX;
            self.per_light.push([
                StreamBuffer::new("shadow volume", vertex),
                StreamBuffer::new("dark caps", vertex),
                StreamBuffer::new("flip surfaces", vertex),
                StreamBuffer::new("paper planes", vertex),
            ]);
        }
        for (l, b) in g.per_light.iter().zip(&mut self.per_light) {
            b[0].write(device, queue, bytemuck::cast_slice(&l.volume));
            b[1].write(device, queue, bytemuck::cast_slice(&l.dark_caps));
            b[2].write(device, queue, bytemuck::cast_slice(&l.flips));
            b[3].write(device, queue, bytemuck::cast_slice(&l.paper));
        }
    }
}

fn uniform_entry(binding: u32, dynamic: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: None,
        },
        count: None,
    }
}

fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: if read_only {
            wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE
        } else {
            wgpu::ShaderStages::FRAGMENT
        },
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

fn texture_entry(binding: u32, sample_type: wgpu::TextureSampleType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

struct PipelineDesc<'a> {
    label: &'a str,
    module: &'a wgpu::ShaderModule,
    vs: &'a str,
    fs: Option<&'a str>,
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    targets: &'a [Option<wgpu::ColorTargetState>],
    depth_compare: wgpu::CompareFunction,
    depth_write: bool,
    stencil: wgpu::StencilState,
    layouts: &'a [&'a wgpu::BindGroupLayout],
}

impl Renderer {
    /// Compiles every pipeline on `context`, for the best radiance target it can blend
    /// ([`HdrFormat::best`]).
    pub fn new(context: &GpuContext) -> Renderer {
        Self::build(context, HdrFormat::best(context))
    }

    /// Compiles every pipeline on `context` for radiance targets of `format`; the pipelines
    /// are made for one format, so a renderer keeps it. Fails with
    /// [`RenderError::Unblendable`] for Rgba32Float on a device that cannot blend it.
    pub fn with_format(context: &GpuContext, format: HdrFormat) -> Result<Renderer, RenderError> {
        if format == HdrFormat::Rgba32Float && !context.float32_blendable {
            return Err(RenderError::Unblendable);
        }
        Ok(Self::build(context, format))
    }

    fn build(context: &GpuContext, hdr_format: HdrFormat) -> Renderer {
        let device = &context.device;
        let world_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("world bind group layout"),
            entries: &[
                uniform_entry(0, false),
                storage_entry(1, true),
                storage_entry(2, true),
                storage_entry(3, true),
                uniform_entry(4, true),
            ],
        });
        let float = wgpu::TextureSampleType::Float { filterable: false };
        let gbuffer_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gbuffer bind group layout"),
            entries: &[texture_entry(0, float), texture_entry(1, float)],
        });
        let append_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("crossing lists (append) bind group layout"),
            entries: &[
                storage_entry(0, false),
                storage_entry(1, false),
                storage_entry(2, false),
                texture_entry(4, wgpu::TextureSampleType::Depth),
                storage_entry(5, false),
            ],
        });
        let resolve_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("crossing lists (resolve) bind group layout"),
            entries: &[
                storage_entry(0, false),
                storage_entry(1, false),
                storage_entry(2, false),
                texture_entry(3, wgpu::TextureSampleType::Uint),
                storage_entry(5, false),
            ],
        });
        let depth_format = if device
            .features()
            .contains(wgpu::Features::DEPTH32FLOAT_STENCIL8)
        {
            wgpu::TextureFormat::Depth32FloatStencil8
        } else {
            wgpu::TextureFormat::Depth24PlusStencil8
        };
        let scene_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene passes (passes.wgsl)"),
            source: wgpu::ShaderSource::Wgsl(scene_wgsl().into()),
        });
        let exact_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("exact shadow planes (planes_exact.wgsl)"),
            source: wgpu::ShaderSource::Wgsl(exact_wgsl().into()),
        });
        let paper_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("paper shadow planes (planes_paper.wgsl)"),
            source: wgpu::ShaderSource::Wgsl(paper_wgsl().into()),
        });
        let object_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<ObjectVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &OBJECT_ATTRIBUTES,
        })];
        let position_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<[f32; 4]>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &POSITION_ATTRIBUTES,
        })];
        let flip_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<FlipVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &FLIP_ATTRIBUTES,
        })];
        let hdr = hdr_format.texture_format();
        let replace = [Some(wgpu::ColorTargetState {
            format: hdr,
            blend: None,
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let add = [Some(wgpu::ColorTargetState {
            format: hdr,
            blend: Some(BLEND_ADD),
            write_mask: wgpu::ColorWrites::ALL,
        })];
        let gbuffer_targets = [
            Some(wgpu::ColorTargetState {
                format: wgpu::TextureFormat::Rgba32Float,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            }),
            Some(wgpu::ColorTargetState {
                format: wgpu::TextureFormat::Rgba32Float,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            }),
        ];
        let none = wgpu::StencilState::default();
        let make = |d: PipelineDesc<'_>| -> wgpu::RenderPipeline {
            let layouts: Vec<Option<&wgpu::BindGroupLayout>> =
                d.layouts.iter().map(|l| Some(*l)).collect();
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(d.label),
                bind_group_layouts: &layouts,
                immediate_size: 0,
            });
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(d.label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: d.module,
                    entry_point: Some(d.vs),
                    compilation_options: Default::default(),
                    buffers: d.buffers,
                },
                fragment: d.fs.map(|fs| wgpu::FragmentState {
                    module: d.module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: d.targets,
                }),
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: depth_format,
                    depth_write_enabled: Some(d.depth_write),
                    depth_compare: Some(d.depth_compare),
                    stencil: d.stencil,
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                multiview_mask: None,
                cache: None,
            })
        };
        let prepass = make(PipelineDesc {
            label: "depth pre-pass / gbuffer",
            module: &scene_module,
            vs: "vs_object",
            fs: Some("fs_gbuffer"),
            buffers: &object_buffers,
            targets: &gbuffer_targets,
            depth_compare: DEPTH_IN_FRONT,
            depth_write: true,
            stencil: none.clone(),
            layouts: &[&world_layout],
        });
        let fog = make(PipelineDesc {
            label: "ambient fog",
            module: &scene_module,
            vs: "vs_fullscreen",
            fs: Some("fs_fog"),
            buffers: &[],
            targets: &replace,
            depth_compare: wgpu::CompareFunction::Always,
            depth_write: false,
            stencil: none.clone(),
            layouts: &[&world_layout, &gbuffer_layout],
        });
        let volume = make(PipelineDesc {
            label: "shadow volume z-fail (sides, front caps)",
            module: &scene_module,
            vs: "vs_volume",
            fs: None,
            buffers: &position_buffers,
            targets: &[],
            depth_compare: DEPTH_IN_FRONT,
            depth_write: false,
            stencil: STENCIL_ZFAIL,
            layouts: &[&world_layout],
        });
        let dark_cap = make(PipelineDesc {
            label: "shadow volume back caps at infinity",
            module: &scene_module,
            vs: "vs_volume",
            fs: None,
            buffers: &position_buffers,
            targets: &[],
            depth_compare: wgpu::CompareFunction::Always,
            depth_write: false,
            stencil: STENCIL_DARK_CAP,
            layouts: &[&world_layout],
        });
        let surface_light = make(PipelineDesc {
            label: "blinn-phong on lit surfaces",
            module: &scene_module,
            vs: "vs_fullscreen",
            fs: Some("fs_surface_light"),
            buffers: &[],
            targets: &add,
            depth_compare: wgpu::CompareFunction::Always,
            depth_write: false,
            stencil: STENCIL_LIT,
            layouts: &[&world_layout, &gbuffer_layout],
        });
        let lit_gamma = make(PipelineDesc {
            label: "gamma on lit surfaces",
            module: &scene_module,
            vs: "vs_fullscreen",
            fs: Some("fs_lit_gamma"),
            buffers: &[],
            targets: &add,
            depth_compare: wgpu::CompareFunction::Always,
            depth_write: false,
            stencil: STENCIL_LIT,
            layouts: &[&world_layout, &gbuffer_layout],
        });
        let append = make(PipelineDesc {
            label: "exact: append crossings",
            module: &exact_module,
            vs: "vs_flip",
            fs: Some("fs_append"),
            buffers: &flip_buffers,
            targets: &[],
            depth_compare: wgpu::CompareFunction::Always,
            depth_write: false,
            stencil: none.clone(),
            layouts: &[&world_layout, &gbuffer_layout, &append_layout],
        });
        // The resolve runs without a depth attachment (it samples the stencil), so it gets
        // its own pipeline without depth state.
        let resolve = {
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("exact: resolve"),
                bind_group_layouts: &[
                    Some(&world_layout),
                    Some(&gbuffer_layout),
                    Some(&resolve_layout),
                ],
                immediate_size: 0,
            });
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("exact: resolve"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &exact_module,
                    entry_point: Some("vs_fullscreen"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                fragment: Some(wgpu::FragmentState {
                    module: &exact_module,
                    entry_point: Some("fs_resolve"),
                    compilation_options: Default::default(),
                    targets: &add,
                }),
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                multiview_mask: None,
                cache: None,
            })
        };
        let paper = make(PipelineDesc {
            label: "paper: sorted shadow planes",
            module: &paper_module,
            vs: "vs_paper",
            fs: Some("fs_paper"),
            buffers: &flip_buffers,
            targets: &add,
            depth_compare: wgpu::CompareFunction::Always,
            depth_write: false,
            stencil: STENCIL_PAPER,
            layouts: &[&world_layout, &gbuffer_layout],
        });
        let queries = context.timestamps.then(|| {
            let set = device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("stage timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: MAX_QUERIES,
            });
            let resolve = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp resolve buffer"),
                size: u64::from(MAX_QUERIES) * 8,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let staging = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("timestamp staging buffer"),
                size: u64::from(MAX_QUERIES) * 8,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            (set, resolve, staging)
        });
        Renderer {
            world_layout,
            gbuffer_layout,
            append_layout,
            resolve_layout,
            prepass,
            fog,
            volume,
            dark_cap,
            surface_light,
            lit_gamma,
            append,
            resolve,
            paper,
            depth_format,
            hdr_format,
            targets: None,
            cache: GeometryCache::default(),
            queries,
            timestamp_period: context.queue.get_timestamp_period(),
            nodes_per_pixel: 0,
            buffers: FrameBuffers::new(),
            compute: None,
            march: None,
        }
    }

    /// Notes about things the renderer could not draw (casters it could not use).
    pub fn notes(&self) -> &[String] {
        &self.cache.notes
    }

    /// The HDR target of the last frame (for a tone-map pass to a window surface).
    pub fn hdr_target(&self) -> Option<&HdrTarget> {
        self.targets.as_ref().map(|t| &t.hdr)
    }

    fn ensure_targets(
        &mut self,
        context: &GpuContext,
        width: u32,
        height: u32,
        nodes_per_pixel: u32,
    ) {
        let fits = self.targets.as_ref().is_some_and(|t| {
            t.width == width && t.height == height && self.nodes_per_pixel >= nodes_per_pixel
        });
        if fits {
            return;
        }
        let device = &context.device;
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label: &str, format: wgpu::TextureFormat| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        };
        let hdr = HdrTarget::new(context, width, height, self.hdr_format);
        let gbuffer_position = texture(
            "gbuffer position+distance",
            wgpu::TextureFormat::Rgba32Float,
        );
        let gbuffer_normal = texture("gbuffer normal+material", wgpu::TextureFormat::Rgba32Float);
        let depth_stencil = texture("depth-stencil", self.depth_format);
        let depth_view = depth_stencil.create_view(&Default::default());
        let stencil_view = depth_stencil.create_view(&wgpu::TextureViewDescriptor {
            label: Some("stencil view"),
            aspect: wgpu::TextureAspect::StencilOnly,
            ..Default::default()
        });
        let pixels = u64::from(width) * u64::from(height);
        let limit = context.device.limits().max_storage_buffer_binding_size / 8;
        let capacity = (pixels * u64::from(nodes_per_pixel.max(1))).min(limit) as u32;
        let heads = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("crossing-list heads"),
            size: pixels * 4,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let nodes = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("crossing-list nodes"),
            size: u64::from(capacity.max(1)) * 8,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let counters = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("crossing-list counters"),
            size: 16,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let pixel_work = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("exact-mode work counters"),
            size: (pixels * 12).max(16),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let gp_view = gbuffer_position.create_view(&Default::default());
        let gn_view = gbuffer_normal.create_view(&Default::default());
        let gbuffer_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gbuffer bind group"),
            layout: &self.gbuffer_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&gp_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&gn_view),
                },
            ],
        });
        let list_entries = [
            wgpu::BindGroupEntry {
                binding: 0,
                resource: heads.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: nodes.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: counters.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: pixel_work.as_entire_binding(),
            },
        ];
        let depth_only = depth_stencil.create_view(&wgpu::TextureViewDescriptor {
            label: Some("depth-only view"),
            aspect: wgpu::TextureAspect::DepthOnly,
            ..Default::default()
        });
        let mut append_entries = list_entries.to_vec();
        append_entries.push(wgpu::BindGroupEntry {
            binding: 4,
            resource: wgpu::BindingResource::TextureView(&depth_only),
        });
        let append_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("crossing lists (append) bind group"),
            layout: &self.append_layout,
            entries: &append_entries,
        });
        let mut resolve_entries = list_entries.to_vec();
        resolve_entries.push(wgpu::BindGroupEntry {
            binding: 3,
            resource: wgpu::BindingResource::TextureView(&stencil_view),
        });
        let resolve_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("crossing lists (resolve) bind group"),
            layout: &self.resolve_layout,
            entries: &resolve_entries,
        });
        self.nodes_per_pixel = nodes_per_pixel;
        self.targets = Some(Targets {
            width,
            height,
            hdr,
            gbuffer_position,
            gbuffer_normal,
            _depth_stencil: depth_stencil,
            depth_view,
            _stencil_view: stencil_view,
            heads,
            _nodes: nodes,
            counters,
            pixel_work,
            capacity,
            gbuffer_group,
            append_group,
            resolve_group,
        });
    }

    /// Renders `frame` at `width` × `height` and reads the linear RGB radiance back (row 0 at
    /// the top). In exact mode a frame whose crossing lists overflowed is rendered again with
    /// a larger pool, and in compute mode one whose tile lists overflowed with larger lists,
    /// up to the adapter's buffer limit.
    pub fn render(
        &mut self,
        context: &GpuContext,
        frame: &Frame,
        width: u32,
        height: u32,
        options: &RenderOptions,
    ) -> Result<(Vec<[f32; 3]>, FrameStats), RenderError> {
        self.check_size(context, width, height, true)?;
        let mut opts = *options;
        loop {
            let stats = self.render_frame(context, frame, width, height, &opts)?;
            if opts.shadow_mode == ShadowMode::March {
                // No lists to overflow.
            } else if opts.shadow_mode == ShadowMode::Compute {
                // The tile lists were grown to the frame's need when they overflowed.
                if stats.list_overflow > 0
                    && self.compute.as_ref().is_some_and(|c| c.can_grow(context))
                {
                    continue;
                }
            } else if stats.list_overflow > 0
                && self.targets.as_ref().is_some_and(|t| {
                    u64::from(t.capacity) * 8
                        < context.device.limits().max_storage_buffer_binding_size / 2
                })
            {
                opts.nodes_per_pixel = opts.nodes_per_pixel.max(self.nodes_per_pixel) * 2;
                continue;
            }
            let hdr = &self
                .targets
                .as_ref()
                .expect("targets exist after a frame")
                .hdr;
            return Ok((hdr.read_rgb(context)?, stats));
        }
    }

    /// Renders one frame into the renderer's HDR target and waits for it (for benchmarks and
    /// windows; read the target with [`Renderer::hdr_target`]).
    pub fn render_frame(
        &mut self,
        context: &GpuContext,
        frame: &Frame,
        width: u32,
        height: u32,
        options: &RenderOptions,
    ) -> Result<FrameStats, RenderError> {
        let start = Instant::now();
        self.check_size(context, width, height, false)?;
        self.ensure_targets(context, width, height, options.nodes_per_pixel);
        let mode = options.shadow_mode;
        if mode == ShadowMode::Compute && self.compute.is_none() {
            self.compute = Some(ComputePass::new(
                context,
                &self.world_layout,
                &self.gbuffer_layout,
                self.hdr_format,
            ));
        }
        if mode == ShadowMode::March {
            options.march.check(&context.device.limits())?;
        }
        if mode == ShadowMode::March && self.march.is_none() {
            self.march = Some(MarchPass::new(
                context,
                &self.world_layout,
                &self.gbuffer_layout,
                self.hdr_format,
            ));
        }
        let geometry =
            FrameGeometry::build(frame, width, height, options.method, mode, &mut self.cache)?;
        let flip_surfaces: usize = geometry.per_light.iter().map(|l| l.flip_surfaces).sum();
        let mut stats = FrameStats {
            shadow_planes: geometry.per_light.iter().map(|l| l.planes).sum(),
            flip_surfaces,
            ..Default::default()
        };
        let submitted = self.encode_and_submit(context, &geometry, frame, options);
        let cpu_times = geometry.cpu;
        self.cache.recycle(geometry);
        let (timestamps, passes) = submitted?;
        stats.passes = passes;
        if mode == ShadowMode::March {
            // No lists and no walks: nothing to read back.
        } else if mode == ShadowMode::Compute {
            let compute = self.compute.as_mut().expect("built above");
            let c = compute.read_counters(context, width, height)?;
            stats.tile_pairs = c.pairs;
            stats.list_overflow = c.dropped;
            stats.pixel_overflow = c.overflowed;
            stats.inconsistent_walks = c.negative;
            if let Some(pp) = &c.per_pixel {
                let of = |k: usize| crate::Distribution::of(pp.iter().map(|p| p[k]));
                stats.work = Some(crate::WorkCounters {
                    mode,
                    flip_surfaces,
                    gamma_per_pixel: of(2),
                    tile_pairs: Some(u64::from(c.pairs)),
                    tested_per_pixel: Some(of(0)),
                    crossings_per_pixel: Some(of(1)),
                    overflowed_pixels: Some(c.overflowed),
                    fragments_per_pixel: None,
                    resolve_list: None,
                });
            }
        } else {
            let counters = self.read_counters(context)?;
            stats.list_nodes = counters[0];
            stats.list_overflow = counters[1];
            stats.pixel_overflow = counters[2];
            stats.inconsistent_walks = counters[3];
            if options.work && mode == ShadowMode::Exact {
                let t = self.targets.as_ref().expect("targets exist");
                let pixels = width as usize * height as usize;
                let words = read_words(context, &t.pixel_work, 3 * pixels)?;
                let of = |k: usize| crate::Distribution::of(words.chunks_exact(3).map(|p| p[k]));
                stats.work = Some(crate::WorkCounters {
                    mode,
                    flip_surfaces,
                    gamma_per_pixel: of(2),
                    tile_pairs: None,
                    tested_per_pixel: None,
                    crossings_per_pixel: None,
                    overflowed_pixels: None,
                    fragments_per_pixel: Some(of(0)),
                    resolve_list: Some(of(1)),
                });
            }
        }
        stats.pass_times = timestamps
            .iter()
            .map(|&(stage, label, ms)| PassTime { stage, label, ms })
            .collect();
        let timestamps = timestamps
            .into_iter()
            .map(|(stage, _, ms)| (stage, ms))
            .collect();
        stats.stages = stage_times(cpu_times, timestamps);
        stats.frame_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(stats)
    }

    /// Refuses an image the device cannot hold: a zero side, a side beyond the largest
    /// texture, crossing-list heads (one u32 per pixel, bound whole) beyond the largest
    /// storage binding and, with `readback`, a target whose copy (256-byte aligned rows) is
    /// beyond the largest buffer.
    fn check_size(
        &self,
        context: &GpuContext,
        width: u32,
        height: u32,
        readback: bool,
    ) -> Result<(), RenderError> {
        if width == 0 || height == 0 {
            return Err(RenderError::BadSize { width, height });
        }
        let limits = context.device.limits();
        let too_large = |what: String, limit: String| {
            Err(RenderError::TooLarge {
                width,
                height,
                what,
                limit,
            })
        };
        let row = (u64::from(width) * self.hdr_format.bytes_per_texel()).next_multiple_of(256);
        let copy = row * u64::from(height);
        if readback && copy > limits.max_buffer_size {
            return too_large(
                format!("the readback ({copy} bytes)"),
                format!("max_buffer_size ({})", limits.max_buffer_size),
            );
        }
        let max = limits.max_texture_dimension_2d;
        if width > max || height > max {
            return too_large(
                format!("the longer side ({} pixels)", width.max(height)),
                format!("max_texture_dimension_2d ({max})"),
            );
        }
        let heads = u64::from(width) * u64::from(height) * 4;
        if heads > limits.max_storage_buffer_binding_size {
            return too_large(
                format!("the crossing-list heads ({heads} bytes)"),
                format!(
                    "max_storage_buffer_binding_size ({})",
                    limits.max_storage_buffer_binding_size
                ),
            );
        }
        Ok(())
    }

    fn read_counters(&self, context: &GpuContext) -> Result<[u32; 4], RenderError> {
        let t = self.targets.as_ref().expect("targets exist");
        let v = read_words(context, &t.counters, 4)?;
        Ok([v[0], v[1], v[2], v[3]])
    }

    /// Records and submits the GPU work of a frame; returns (stage, label, ms) per timed pass
    /// and what each pass used.
    #[allow(clippy::type_complexity)]
    fn encode_and_submit(
        &mut self,
        context: &GpuContext,
        g: &FrameGeometry,
        frame: &Frame,
        options: &RenderOptions,
    ) -> Result<(Vec<(u32, &'static str, f64)>, Vec<PassRecord>), RenderError> {
        let (mode, collect_work) = (options.shadow_mode, options.work);
        let device = &context.device;
        let t = self.targets.as_ref().expect("targets exist");
        let mut frame_uniform = g.frame;
        frame_uniform.lists = [
            t.capacity,
            crate::border::MAX_PIXEL_CROSSINGS,
            u32::from(collect_work),
            0,
        ];
        self.buffers.upload(context, g, &frame_uniform);
        let buffers = &self.buffers;
        let world_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("world bind group"),
            layout: &self.world_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: buffers.frame.buffer().as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: buffers.media.buffer().as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: buffers.lights.buffer().as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: buffers.materials.buffer().as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: buffers.light_params.buffer(),
                        offset: 0,
                        size: wgpu::BufferSize::new(16),
                    }),
                },
            ],
        });
        let objects = buffers.objects.non_empty();
        let per_light: Vec<_> = buffers.per_light[..g.per_light.len()]
            .iter()
            .map(|b| {
                (
                    b[0].non_empty(),
                    b[1].non_empty(),
                    b[2].non_empty(),
                    b[3].non_empty(),
                )
            })
            .collect();

        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("frame encoder"),
        });
        encoder.clear_buffer(&t.counters, 0, None);
        if collect_work && mode == ShadowMode::Exact {
            encoder.clear_buffer(&t.pixel_work, 0, None);
        }
        let mut timer = PassTimer::new(self.queries.as_ref().map(|q| &q.0));
        let mut log = Vec::new();
        let compute = mode == ShadowMode::Compute;
        // Modes without stencil volumes.
        let no_stencil = compute || mode == ShadowMode::March;
        let hdr_view = &t.hdr.view;
        let gp_view = t.gbuffer_position.create_view(&Default::default());
        let gn_view = t.gbuffer_normal.create_view(&Default::default());

        // Stage 3: depth pre-pass into the G-buffer.
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("depth pre-pass"),
                color_attachments: &[
                    Some(wgpu::RenderPassColorAttachment {
                        view: &gp_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color {
                                r: 0.0,
                                g: 0.0,
                                b: 0.0,
                                a: -1.0,
                            }),
                            store: wgpu::StoreOp::Store,
                        },
                    }),
                    Some(wgpu::RenderPassColorAttachment {
                        view: &gn_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                            store: wgpu::StoreOp::Store,
                        },
                    }),
                ],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    // The compute mode has no stencil volumes: its stencil aspect is untouched.
                    stencil_ops: (!no_stencil).then_some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0),
                        store: wgpu::StoreOp::Store,
                    }),
                }),
                timestamp_writes: timer.next(3, "depth pre-pass").as_ref().map(|w| w.writes()),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if let Some(buffer) = objects {
                pass.set_pipeline(&self.prepass);
                pass.set_bind_group(0, &world_group, &[0]);
                pass.set_vertex_buffer(0, buffer.slice(..));
                pass.draw(0..g.objects.len() as u32, 0..1);
            }
            log.push(PassRecord::render("depth pre-pass", true, !no_stencil));
        }

        if let (ShadowMode::March, Some(pass)) = (mode, self.march.as_mut()) {
            // Stage 5 (with the fog and stages 3–4 folded in): shadow maps, then the march.
            pass.encode_maps(
                context,
                &mut encoder,
                |label| timer.next(5, label).map(|w| w.writes()),
                frame,
                &options.march,
            )?;
            log.push(PassRecord {
                label: "march: shadow maps",
                compute: false,
                depth: true,
                stencil: false,
                resources: vec![crate::march::RESOURCES[3]],
            });
            let timed = timer
                .next(5, "march: ray march")
                .map(|w| w.compute_writes());
            pass.encode_march(
                context,
                &mut encoder,
                timed,
                &world_group,
                &t.gbuffer_group,
                &t.hdr.view,
                g.frame.up[3] as u32,
                g.frame.forward[3] as u32,
                options.march.pcf,
            );
            log.push(PassRecord {
                label: "march: ray march",
                compute: true,
                depth: false,
                stencil: false,
                resources: crate::march::RESOURCES.to_vec(),
            });
            return self.finish(context, encoder, timer, log);
        }

        if let (true, Some(pass)) = (compute, self.compute.as_mut()) {
            // Stage 5 (with the fog and stages 3–4 folded in): compute.
            pass.encode(
                context,
                &mut encoder,
                |label| timer.next(5, label).map(|w| w.compute_writes()),
                &world_group,
                &t.gbuffer_group,
                &t.hdr.view,
                g,
                collect_work,
            );
            for label in ["compute: bin flip surfaces", "compute: shade"] {
                log.push(PassRecord {
                    label,
                    compute: true,
                    depth: false,
                    stencil: false,
                    resources: crate::planes_compute::RESOURCES.to_vec(),
                });
            }
            return self.finish(context, encoder, timer, log);
        }

        // Stage 3: ambient fog (clears the radiance target).
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ambient fog"),
                color_attachments: &[Some(color_attachment(
                    hdr_view,
                    wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                ))],
                depth_stencil_attachment: Some(read_only_depth(&t.depth_view)),
                timestamp_writes: timer.next(3, "ambient fog").as_ref().map(|w| w.writes()),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            log.push(PassRecord::render("ambient fog", true, false));
            pass.set_pipeline(&self.fog);
            pass.set_bind_group(0, &world_group, &[0]);
            pass.set_bind_group(1, &t.gbuffer_group, &[]);
            pass.draw(0..3, 0..1);
        }

        for (li, &(volume, dark_caps, flips, paper)) in per_light.iter().enumerate() {
            let offset = [(256 * li) as u32];
            let lg = &g.per_light[li];
            // Stage 3: stencil shadow volumes (z-fail).
            {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("shadow volumes"),
                    color_attachments: &[],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &t.depth_view,
                        depth_ops: None,
                        stencil_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(0),
                            store: wgpu::StoreOp::Store,
                        }),
                    }),
                    timestamp_writes: timer.next(3, "shadow volumes").as_ref().map(|w| w.writes()),
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                log.push(PassRecord::render("shadow volumes", true, true));
                pass.set_bind_group(0, &world_group, &offset);
                if let Some(buffer) = volume {
                    pass.set_pipeline(&self.volume);
                    pass.set_vertex_buffer(0, buffer.slice(..));
                    pass.draw(0..lg.volume.len() as u32, 0..1);
                }
                if let Some(buffer) = dark_caps {
                    pass.set_pipeline(&self.dark_cap);
                    pass.set_vertex_buffer(0, buffer.slice(..));
                    pass.draw(0..lg.dark_caps.len() as u32, 0..1);
                }
            }
            // Stage 3: Blinn–Phong where lit.
            self.fullscreen_lit_pass(
                &mut encoder,
                &mut timer,
                3,
                "blinn-phong",
                &self.surface_light,
                hdr_view,
                t,
                &world_group,
                &offset,
            );
            log.push(PassRecord::render("blinn-phong", true, true));
            // Stage 4: Γ(O→P) where lit.
            self.fullscreen_lit_pass(
                &mut encoder,
                &mut timer,
                4,
                "gamma on lit surfaces",
                &self.lit_gamma,
                hdr_view,
                t,
                &world_group,
                &offset,
            );
            log.push(PassRecord::render("gamma on lit surfaces", true, true));
            // Stage 5: shadow planes.
            match mode {
                // Drawn by the compute or march passes above.
                ShadowMode::Compute | ShadowMode::March => {}
                ShadowMode::Exact => {
                    encoder.clear_buffer(&t.heads, 0, None);
                    {
                        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                            label: Some("exact: append crossings"),
                            color_attachments: &[],
                            depth_stencil_attachment: Some(read_only_depth(&t.depth_view)),
                            timestamp_writes: timer
                                .next(5, "exact: append crossings")
                                .as_ref()
                                .map(|w| w.writes()),
                            occlusion_query_set: None,
                            multiview_mask: None,
                        });
                        log.push(PassRecord {
                            resources: vec![
                                "crossing-list heads",
                                "crossing-list nodes",
                                "crossing-list counters",
                            ],
                            ..PassRecord::render("exact: append crossings", true, false)
                        });
                        if let Some(buffer) = flips {
                            pass.set_pipeline(&self.append);
                            pass.set_bind_group(0, &world_group, &offset);
                            pass.set_bind_group(1, &t.gbuffer_group, &[]);
                            pass.set_bind_group(2, &t.append_group, &[]);
                            pass.set_vertex_buffer(0, buffer.slice(..));
                            pass.draw(0..lg.flips.len() as u32, 0..1);
                        }
                    }
                    {
                        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                            label: Some("exact: resolve"),
                            color_attachments: &[Some(color_attachment(
                                hdr_view,
                                wgpu::LoadOp::Load,
                            ))],
                            depth_stencil_attachment: None,
                            timestamp_writes: timer
                                .next(5, "exact: resolve")
                                .as_ref()
                                .map(|w| w.writes()),
                            occlusion_query_set: None,
                            multiview_mask: None,
                        });
                        log.push(PassRecord {
                            resources: vec![
                                "crossing-list heads",
                                "crossing-list nodes",
                                "crossing-list counters",
                                "stencil view",
                            ],
                            ..PassRecord::render("exact: resolve", false, true)
                        });
                        // Counting work, every pixel's stage-4 Γ is counted here too.
                        if flips.is_some() || collect_work {
                            pass.set_pipeline(&self.resolve);
                            pass.set_bind_group(0, &world_group, &offset);
                            pass.set_bind_group(1, &t.gbuffer_group, &[]);
                            pass.set_bind_group(2, &t.resolve_group, &[]);
                            pass.draw(0..3, 0..1);
                        }
                    }
                }
                ShadowMode::Paper => {
                    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                        label: Some("paper: sorted shadow planes"),
                        color_attachments: &[Some(color_attachment(hdr_view, wgpu::LoadOp::Load))],
                        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                            view: &t.depth_view,
                            depth_ops: None,
                            stencil_ops: Some(wgpu::Operations {
                                load: wgpu::LoadOp::Load,
                                store: wgpu::StoreOp::Store,
                            }),
                        }),
                        timestamp_writes: timer
                            .next(5, "paper: sorted shadow planes")
                            .as_ref()
                            .map(|w| w.writes()),
                        occlusion_query_set: None,
                        multiview_mask: None,
                    });
                    log.push(PassRecord::render(
                        "paper: sorted shadow planes",
                        true,
                        true,
                    ));
                    if let Some(buffer) = paper {
                        pass.set_bind_group(0, &world_group, &offset);
                        pass.set_bind_group(1, &t.gbuffer_group, &[]);
                        pass.set_stencil_reference(1);
                        pass.set_vertex_buffer(0, buffer.slice(..));
                        pass.set_pipeline(&self.paper);
                        pass.draw(0..lg.paper.len() as u32, 0..1);
                    }
                }
            }
        }
        self.finish(context, encoder, timer, log)
    }

    /// Resolves the timestamps, submits the frame and waits for it.
    #[allow(clippy::type_complexity)]
    fn finish(
        &self,
        context: &GpuContext,
        mut encoder: wgpu::CommandEncoder,
        timer: PassTimer<'_>,
        log: Vec<PassRecord>,
    ) -> Result<(Vec<(u32, &'static str, f64)>, Vec<PassRecord>), RenderError> {
        let used = timer.used();
        if let (Some((set, resolve, staging)), true) = (&self.queries, used > 0) {
            encoder.resolve_query_set(set, 0..used, resolve, 0);
            encoder.copy_buffer_to_buffer(resolve, 0, staging, 0, u64::from(used) * 8);
        }
        context.queue.submit([encoder.finish()]);
        let mut out = Vec::new();
        if let (Some((_, _, staging)), true) = (&self.queries, used > 0) {
            let bytes = read_buffer(context, staging)?;
            let ticks: &[u64] = bytemuck::cast_slice(&bytes);
            for (i, &(stage, label)) in timer.stages.iter().enumerate() {
                let (a, b) = (ticks[2 * i], ticks[2 * i + 1]);
                let ns = b.saturating_sub(a) as f64 * f64::from(self.timestamp_period);
                out.push((stage, label, ns * 1e-6));
            }
        } else {
            context.wait_idle();
        }
        Ok((out, log))
    }

    #[allow(clippy::too_many_arguments)]
    fn fullscreen_lit_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        timer: &mut PassTimer<'_>,
        stage: u32,
        label: &'static str,
        pipeline: &wgpu::RenderPipeline,
        hdr_view: &wgpu::TextureView,
        t: &Targets,
        world_group: &wgpu::BindGroup,
        offset: &[u32],
    ) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(color_attachment(hdr_view, wgpu::LoadOp::Load))],
            depth_stencil_attachment: Some(read_only_depth(&t.depth_view)),
            timestamp_writes: timer.next(stage, label).as_ref().map(|w| w.writes()),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, world_group, offset);
        pass.set_bind_group(1, &t.gbuffer_group, &[]);
        pass.set_stencil_reference(0);
        pass.draw(0..3, 0..1);
    }
}

fn color_attachment<'a>(
    view: &'a wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPassColorAttachment<'a> {
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        },
    }
}

fn read_only_depth(view: &wgpu::TextureView) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: None,
        stencil_ops: None,
    }
}

/// Hands out timestamp-query pairs, one per timed pass, and remembers each pass's stage.
struct PassTimer<'a> {
    set: Option<&'a wgpu::QuerySet>,
    stages: Vec<(u32, &'static str)>,
}

struct PassWrites<'a> {
    set: &'a wgpu::QuerySet,
    index: u32,
}

impl<'a> PassWrites<'a> {
    fn writes(&self) -> wgpu::RenderPassTimestampWrites<'a> {
        wgpu::RenderPassTimestampWrites {
            query_set: self.set,
            beginning_of_pass_write_index: Some(self.index),
            end_of_pass_write_index: Some(self.index + 1),
        }
    }

    fn compute_writes(&self) -> wgpu::ComputePassTimestampWrites<'a> {
        wgpu::ComputePassTimestampWrites {
            query_set: self.set,
            beginning_of_pass_write_index: Some(self.index),
            end_of_pass_write_index: Some(self.index + 1),
        }
    }
}

impl<'a> PassTimer<'a> {
    fn new(set: Option<&'a wgpu::QuerySet>) -> Self {
        PassTimer {
            set,
            stages: Vec::new(),
        }
    }

    fn next(&mut self, stage: u32, label: &'static str) -> Option<PassWrites<'a>> {
        let set = self.set?;
        let index = 2 * self.stages.len() as u32;
        if index + 2 > MAX_QUERIES {
            return None;
        }
        self.stages.push((stage, label));
        Some(PassWrites { set, index })
    }

    fn used(&self) -> u32 {
        2 * self.stages.len() as u32
    }
}

/// Stage times of a frame: CPU stages 1–2, then the GPU passes summed per stage.
fn stage_times(cpu: CpuStageTimes, gpu: Vec<(u32, f64)>) -> Vec<StageTime> {
    let mut out = vec![
        StageTime {
            stage: 1,
            name: STAGE_NAMES[0],
            ms: cpu.silhouettes * 1e3,
            clock: "cpu",
        },
        StageTime {
            stage: 2,
            name: STAGE_NAMES[1],
            ms: cpu.planes * 1e3,
            clock: "cpu",
        },
    ];
    if !gpu.is_empty() {
        for stage in 3..=5u32 {
            let ms = gpu
                .iter()
                .filter(|(s, _)| *s == stage)
                .map(|(_, ms)| ms)
                .sum();
            out.push(StageTime {
                stage,
                name: STAGE_NAMES[stage as usize - 1],
                ms,
                clock: "gpu",
            });
        }
    }
    out
}
