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
//! 5. **shadow planes** (GPU), in one of four [`ShadowMode`]s (`march`, the
//!    engines' baseline of shadow maps and a ray march, is [`crate::march`]):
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
//! Each stage's passes live in their own file beside their WGSL: [`crate::scene_pass`]
//! (stages 3–4), [`crate::planes_exact`], [`crate::planes_paper`], [`crate::planes_compute`]
//! and [`crate::march`] (stage 5); [`crate::timing`] times them, and [`crate::buffers`] and [`crate::target`] hold
//! the buffers and targets they share. This file holds the renderer's API (the errors are
//! in `error.rs`, the timing records in [`crate::timing`]) and `encode_and_submit`, which
//! reads as the list of stages.
//!
//! The renderer does not assume headless: [`Renderer::render_frame`] renders a frame into its HDR
//! target and [`crate::ToneMapPass`] maps that to any surface; [`Renderer::render`] also reads
//! the linear radiance back.

use std::time::Instant;

use scene::Frame;

use crate::buffers::{FrameBuffers, light_offset};
pub use crate::error::RenderError;
use crate::frame_data::{FrameGeometry, GeometryCache};
use crate::gamma::GpuMethod;
use crate::march::{MarchOptions, MarchPass};
use crate::planes_compute::ComputePass;
use crate::planes_exact::ExactPass;
use crate::planes_paper::PaperPass;
use crate::scene_pass::{ScenePass, Stream};
use crate::target::{FrameTargets, HdrFormat, HdrTarget};
use crate::timing::{
    FrameEncoder, PassRecord, PassTime, PassTimer, PassTiming, StageTime, Timestamps, stage_times,
    submit_and_wait,
};
use crate::{Distribution, GpuContext, WorkCounters};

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
    /// Crossing-list pool size in nodes per pixel (exact mode), default 8: the least the
    /// renderer allocates. After a frame that overflowed it the renderer doubles the pool for
    /// its next frames at that size ([`Renderer::render_complete`] renders that frame again).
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
    /// Crossings dropped because the node pool (exact mode) or the tile lists (compute mode)
    /// were full; [`Renderer::render_complete`] and [`Renderer::render`] render such a frame
    /// again with larger ones.
    pub list_overflow: u32,
    /// Pixels with more crossings than the resolve holds (64).
    pub pixel_overflow: u32,
    /// Pixel walks whose count went negative (exact mode: crossings and stencil disagreeing at
    /// P; compute mode: crossings and the camera's count disagreeing, except at raster edges).
    pub inconsistent_walks: u32,
    /// Compute mode: pixel walks whose count went negative at the shadow plane of a caster edge
    /// that the ray passes within 1/16 pixel of, where the depth pre-pass's coverage, not the
    /// exact geometry, decided whether the ray hits the caster (the count is clamped at 0,
    /// which is the raster's answer).
    pub raster_edge_walks: u32,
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

/// The renderer: the passes of every stage, caches, and the targets of the last size.
pub struct Renderer {
    scene: ScenePass,
    exact: ExactPass,
    paper: PaperPass,
    /// The compute mode's passes, built on its first frame.
    compute: Option<ComputePass>,
    /// The march mode's passes and shadow maps, built on its first frame.
    march: Option<MarchPass>,
    hdr_format: HdrFormat,
    targets: Option<FrameTargets>,
    cache: GeometryCache,
    buffers: FrameBuffers,
    timestamps: Option<Timestamps>,
    /// The exact mode's pool in nodes per pixel, as grown after frames of the present size
    /// that overflowed it (0: as the options ask).
    pool_nodes_per_pixel: u32,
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
        let scene = ScenePass::new(context, hdr_format);
        Renderer {
            exact: ExactPass::new(context, &scene, hdr_format),
            paper: PaperPass::new(context, &scene, hdr_format),
            scene,
            compute: None,
            march: None,
            hdr_format,
            targets: None,
            cache: GeometryCache::default(),
            buffers: FrameBuffers::new(),
            timestamps: Timestamps::new(context),
            pool_nodes_per_pixel: 0,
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

    /// Makes the targets for `width` × `height` unless the present ones are of that size.
    fn ensure_targets(&mut self, context: &GpuContext, width: u32, height: u32) {
        if self
            .targets
            .as_ref()
            .is_some_and(|t| t.width == width && t.height == height)
        {
            return;
        }
        // A pool grown for another size starts again from the options' size.
        self.exact.forget_lists();
        self.paper.forget_work();
        self.pool_nodes_per_pixel = 0;
        self.targets = Some(FrameTargets::new(
            context,
            width,
            height,
            self.hdr_format,
            self.scene.depth_format,
            &self.scene.gbuffer_layout,
        ));
    }

    /// Renders `frame` at `width` × `height` and reads the linear RGB radiance back (row 0 at
    /// the top), with [`Renderer::render_complete`].
    pub fn render(
        &mut self,
        context: &GpuContext,
        frame: &Frame,
        width: u32,
        height: u32,
        options: &RenderOptions,
    ) -> Result<(Vec<[f32; 3]>, FrameStats), RenderError> {
        self.check_size(context, width, height, true)?;
        let stats = self.render_complete(context, frame, width, height, options)?;
        let hdr = &self
            .targets
            .as_ref()
            .expect("targets exist after a frame")
            .hdr;
        Ok((hdr.read_rgb(context)?, stats))
    }

    /// Renders `frame` into the renderer's HDR target with every crossing: in exact mode a
    /// frame whose crossing lists overflowed is rendered again with twice the pool, and in
    /// compute mode one whose tile lists overflowed with lists of its need, while they fit
    /// the adapter's largest storage binding. The grown lists are kept for later frames.
    pub fn render_complete(
        &mut self,
        context: &GpuContext,
        frame: &Frame,
        width: u32,
        height: u32,
        options: &RenderOptions,
    ) -> Result<FrameStats, RenderError> {
        loop {
            let stats = self.render_frame(context, frame, width, height, options)?;
            let again = match options.shadow_mode {
                // No lists to overflow.
                ShadowMode::March | ShadowMode::Paper => false,
                // The tile lists were grown to the frame's need when they overflowed.
                ShadowMode::Compute => {
                    stats.list_overflow > 0
                        && self.compute.as_ref().is_some_and(|c| c.can_grow(context))
                }
                // The pool was grown past the frame's after the frame overflowed it.
                ShadowMode::Exact => {
                    stats.list_overflow > 0
                        && self.pool_nodes_per_pixel > self.exact.nodes_per_pixel()
                }
            };
            if !again {
                return Ok(stats);
            }
        }
    }

    /// Renders one frame into the renderer's HDR target and waits for it (for benchmarks and
    /// windows; read the target with [`Renderer::hdr_target`]). A frame whose exact-mode
    /// crossing lists or compute-mode tile lists overflowed ([`FrameStats::list_overflow`])
    /// lacks some crossings; the lists are grown for the next frame.
    pub fn render_frame(
        &mut self,
        context: &GpuContext,
        frame: &Frame,
        width: u32,
        height: u32,
        options: &RenderOptions,
    ) -> Result<FrameStats, RenderError> {
        let start = Instant::now();
        let mode = options.shadow_mode;
        self.check_size(context, width, height, false)?;
        if mode == ShadowMode::March {
            options.march.check(&context.device.limits())?;
        }
        self.ensure_targets(context, width, height);
        self.ensure_mode(context, options);
        // Stages 1–2 on the CPU.
        let geometry =
            FrameGeometry::build(frame, width, height, options.method, mode, &mut self.cache)?;
        let flip_surfaces: usize = geometry.per_light.iter().map(|l| l.flip_surfaces).sum();
        let mut stats = FrameStats {
            shadow_planes: geometry.per_light.iter().map(|l| l.planes).sum(),
            flip_surfaces,
            ..Default::default()
        };
        // Stages 3–5 on the GPU.
        let submitted = self.encode_and_submit(context, &geometry, frame, options);
        let cpu_times = geometry.cpu;
        self.cache.recycle(geometry);
        let (timings, passes) = submitted?;
        stats.passes = passes;
        self.read_counters(context, options, &mut stats)?;
        stats.pass_times = timings
            .iter()
            .map(|&(stage, label, ms)| PassTime { stage, label, ms })
            .collect();
        stats.stages = stage_times(cpu_times, &timings);
        stats.frame_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(stats)
    }

    /// Builds the compute or march passes on their mode's first frame, and the exact mode's
    /// lists for the targets.
    fn ensure_mode(&mut self, context: &GpuContext, options: &RenderOptions) {
        let (world, gbuffer) = (&self.scene.world_layout, &self.scene.gbuffer_layout);
        match options.shadow_mode {
            ShadowMode::Exact => {
                let targets = self.targets.as_ref().expect("ensure_targets runs first");
                let pool = options.nodes_per_pixel.max(self.pool_nodes_per_pixel);
                self.exact.ensure_lists(context, targets, pool);
            }
            ShadowMode::Paper => {}
            ShadowMode::Compute => {
                self.compute.get_or_insert_with(|| {
                    ComputePass::new(context, world, gbuffer, self.hdr_format)
                });
            }
            ShadowMode::March => {
                self.march.get_or_insert_with(|| {
                    MarchPass::new(context, world, gbuffer, self.hdr_format)
                });
            }
        }
    }

    /// Reads the frame's list counters and, with [`RenderOptions::work`], its work counters
    /// into `stats`; grows the exact mode's pool when the frame overflowed it.
    fn read_counters(
        &mut self,
        context: &GpuContext,
        options: &RenderOptions,
        stats: &mut FrameStats,
    ) -> Result<(), RenderError> {
        let mode = options.shadow_mode;
        match mode {
            // No lists and no walks: only the work counters.
            ShadowMode::March => {
                if options.work {
                    let pass = self.march.as_ref().expect("built before the frame");
                    let (rows, maps) = pass.read_work(context)?;
                    let of = |k| Distribution::of_column(&rows, k);
                    stats.work = Some(WorkCounters {
                        samples_per_pixel: Some(of(0)),
                        map_lookups_per_pixel: Some(of(1)),
                        shadow_maps: Some(maps),
                        ..WorkCounters::common(mode, stats.flip_surfaces, Distribution::default())
                    });
                }
            }
            ShadowMode::Paper => {
                if options.work {
                    let words = self.paper.read_work(context)?;
                    let of = |k| Distribution::of_column(&words, k);
                    stats.work = Some(WorkCounters {
                        fragments_per_pixel: Some(of(0)),
                        ..WorkCounters::common(mode, stats.flip_surfaces, of(1))
                    });
                }
            }
            ShadowMode::Compute => {
                let targets = self.targets.as_ref().expect("targets exist");
                let compute = self.compute.as_mut().expect("built before the frame");
                let c = compute.read_counters(context, targets.width, targets.height)?;
                stats.tile_pairs = c.pairs;
                stats.list_overflow = c.dropped;
                stats.pixel_overflow = c.overflowed;
                stats.inconsistent_walks = c.negative;
                stats.raster_edge_walks = c.raster_edge;
                if let Some(pp) = &c.per_pixel {
                    let of = |k| Distribution::of_column(pp, k);
                    stats.work = Some(WorkCounters {
                        tile_pairs: Some(u64::from(c.pairs)),
                        tested_per_pixel: Some(of(0)),
                        crossings_per_pixel: Some(of(1)),
                        overflowed_pixels: Some(c.overflowed),
                        ..WorkCounters::common(mode, stats.flip_surfaces, of(2))
                    });
                }
            }
            ShadowMode::Exact => {
                let c = self.exact.read_counters(context)?;
                stats.list_nodes = c.nodes;
                stats.list_overflow = c.dropped;
                stats.pixel_overflow = c.overflowed;
                stats.inconsistent_walks = c.negative;
                if c.dropped > 0 && self.exact.can_grow(context) {
                    self.pool_nodes_per_pixel = self.exact.nodes_per_pixel().max(1) * 2;
                }
                if options.work {
                    let words = self.exact.read_work(context)?;
                    let of = |k| Distribution::of_column(&words, k);
                    stats.work = Some(WorkCounters {
                        fragments_per_pixel: Some(of(0)),
                        resolve_list: Some(of(1)),
                        ..WorkCounters::common(mode, stats.flip_surfaces, of(2))
                    });
                }
            }
        }
        Ok(())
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

    /// Records and submits the GPU work of a frame (stages 3–5, in pass order); returns the
    /// timed passes and what each pass used.
    fn encode_and_submit(
        &mut self,
        context: &GpuContext,
        g: &FrameGeometry,
        frame: &Frame,
        options: &RenderOptions,
    ) -> Result<(Vec<PassTiming>, Vec<PassRecord>), RenderError> {
        let (mode, work) = (options.shadow_mode, options.work);
        let device = &context.device;
        let frame_uniform = g.frame.with_lists(self.exact.capacity(), work);
        self.buffers.upload(context, g, &frame_uniform);
        let world = self.buffers.world_group(device, &self.scene.world_layout);
        let t = self.targets.as_ref().expect("targets exist");
        fn stream(b: &crate::buffers::StreamBuffer, count: usize) -> Stream<'_> {
            b.non_empty().map(|buffer| (buffer, count as u32))
        }
        let mut f = FrameEncoder {
            encoder: device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame encoder"),
            }),
            timer: PassTimer::new(self.timestamps.as_ref()),
            log: Vec::new(),
            targets: t,
            world: &world,
        };
        if mode == ShadowMode::Exact {
            self.exact.begin_frame(&mut f.encoder, work);
        }
        if mode == ShadowMode::Paper && work {
            self.paper
                .begin_frame(context, &mut f.encoder, &self.scene, t);
        }

        // Stage 3: depth pre-pass into the G-buffer (the stencil aspect is cleared only for
        // the modes with stencil volumes).
        let stencil = matches!(mode, ShadowMode::Exact | ShadowMode::Paper);
        let objects = stream(&self.buffers.objects, g.objects.len());
        self.scene.encode_prepass(&mut f, objects, stencil);

        match mode {
            ShadowMode::March => {
                // Stage 5, with the fog and stages 3–4 folded in: shadow maps, then the march.
                let pass = self.march.as_mut().expect("built before the frame");
                let timer = &mut f.timer;
                pass.encode_maps(
                    context,
                    &mut f.encoder,
                    |label| timer.next(5, label).map(|w| w.writes()),
                    frame,
                    &options.march,
                    work,
                )?;
                f.log.push(PassRecord {
                    label: "march: shadow maps",
                    compute: false,
                    depth: true,
                    stencil: false,
                    resources: vec![crate::march::RESOURCES[3]],
                });
                let timed = f
                    .timer
                    .next(5, "march: ray march")
                    .map(|w| w.compute_writes());
                pass.encode_march(
                    context,
                    &mut f.encoder,
                    timed,
                    &world,
                    &t.gbuffer_group,
                    &t.hdr.view,
                    t.width,
                    t.height,
                    options.march.pcf,
                    work,
                );
                f.log.push(PassRecord::compute(
                    "march: ray march",
                    &crate::march::RESOURCES,
                ));
            }
            ShadowMode::Compute => {
                // Stage 5, with the fog and stages 3–4 folded in.
                let pass = self.compute.as_mut().expect("built before the frame");
                let timer = &mut f.timer;
                pass.encode(
                    context,
                    &mut f.encoder,
                    |label| timer.next(5, label).map(|w| w.compute_writes()),
                    &world,
                    &t.gbuffer_group,
                    &t.hdr.view,
                    g,
                    work,
                );
                for label in ["compute: bin flip surfaces", "compute: shade"] {
                    f.log.push(PassRecord::compute(
                        label,
                        &crate::planes_compute::RESOURCES,
                    ));
                }
            }
            ShadowMode::Exact | ShadowMode::Paper => {
                // Stage 3: ambient fog (clears the radiance target).
                self.scene.encode_fog(&mut f);
                for (li, (lg, b)) in g.per_light.iter().zip(&self.buffers.per_light).enumerate() {
                    let offset = light_offset(li);
                    // Stages 3–4: the light's stencil shadow volume, Blinn–Phong and Γ(O→P)
                    // where lit.
                    self.scene.encode_light(
                        &mut f,
                        &offset,
                        stream(&b.volume, lg.volume.len()),
                        stream(&b.dark_caps, lg.dark_caps.len()),
                    );
                    // Stage 5: the light's shadow planes.
                    if mode == ShadowMode::Exact {
                        let flips = stream(&b.flips, lg.flips.len());
                        self.exact.encode_light(&mut f, &offset, flips, work);
                    } else {
                        let planes = stream(&b.flips, lg.flips.len());
                        let order = stream(&b.paper, lg.paper.len());
                        self.paper
                            .encode_light(&mut f, &offset, planes, order, work);
                    }
                }
            }
        }
        let timings = submit_and_wait(context, self.timestamps.as_ref(), f.encoder, f.timer)?;
        Ok((timings, f.log))
    }
}
