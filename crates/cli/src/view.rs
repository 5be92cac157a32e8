//! `crepuscular view SCENE`: an interactive window showing a scene with the GPU renderer (or
//! the analytic CPU renderer: `--renderer cpu`, and the default when the only GPU adapter is a
//! software rasterizer or there is none; [`cpu_view`]), its animation running in real time.
//!
//! Each redraw advances the scene time (real time, pausable; a fixed 1/30 s per frame with
//! `--frames`), evaluates `Scene::frame(t)`, replaces its camera by the viewer's (the scene's
//! own until the mouse or WASD takes over) and its exposure by the viewer's, renders it with
//! [`gpu::Renderer::render_complete`] into the renderer's HDR target, tone-maps that target into
//! the window's surface texture with [`gpu::ToneMapPass`], and presents it. The window is made
//! with winit 0.30; the adapter is chosen to be able to present to it
//! ([`gpu::GpuContext::for_surface`]).
//!
//! Window events: a resize re-configures the surface (the renderer resizes its targets itself
//! when given the new size); a zero size (minimised) or an occluded window skips drawing; an
//! outdated or suboptimal surface is re-configured and a lost one re-created; a validation
//! error, a device error or a renderer error closes the window and ends `view` with the message.
//! With no display (no `DISPLAY`/`WAYLAND_DISPLAY`) or no adapter that can present, `view` fails
//! with a message naming which, before any window appears.
//!
//! `--screenshot FILE` saves the last presented frame on exit (and `P` saves one at any time):
//! the renderer's HDR target is read back and written by the same code as
//! `crepuscular render -o FILE` (tone-mapped sRGB PNG, or linear EXR), so a screenshot of a scene
//! at time t from the scene camera matches `render --time t` of it.
//!
//! The panel (Tab or F2, GPU renderer only; [`panel`]) is an egui pass drawn into the surface
//! texture after the tone map, in the surface's sRGB format; what it asks for is applied after
//! the frame, scene values through [`edit::apply`], which checks them with the scene loader.
//! Events it uses (a press or the wheel over it, keys while it has the keyboard) do not reach
//! the camera. When only the panel changed, the last HDR frame is presented again, not
//! rendered. `--screenshot-ui FILE` saves the window's image with the panel.
//!
//! The window-independent parts (camera controller, key and mouse mapping, clocks, the state
//! the keys change, the scene edits and the panel's model) are the submodules, tested without
//! a window.

mod blit;
mod clock;
mod cpu_view;
mod edit;
mod input;
mod orbit;
mod panel;
mod state;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use anyhow::{Context, anyhow, bail};
use gpu::gamma::GpuMethod;
use gpu::wgpu;
use gpu::{GpuContext, ShadowMode, ToneMapPass};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use clock::{FrameMeter, StageMeter, TIME_STEP_S, TitleInfo};
use edit::SceneSource;
use input::{CONTROLS, action_for_key, movement_for_key, wheel_lines};
use panel::{PanelModel, Request};
use state::{Effect, ViewState, screenshot_path};

/// Which renderer draws the window (`--renderer`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ViewRenderer {
    /// The wgpu renderer, presenting through a GPU surface.
    Gpu,
    /// The analytic CPU renderer, drawn into the window without a GPU.
    Cpu,
}

/// Arguments of `view`.
#[derive(clap::Args)]
pub struct Args {
    /// A built-in scene name (see `crepuscular scenes`) or a scene file (.toml, .gltf, .glb).
    pub scene: String,
    /// Window size WxH in physical pixels (default: the scene's resolution).
    #[arg(long, value_parser = crate::io::parse_size)]
    pub size: Option<(usize, usize)>,
    /// Shadow mode at start (M cycles exact, paper, compute, march).
    #[arg(long, default_value = "exact", value_parser = crate::io::parse_shadow_mode)]
    pub shadow_mode: ShadowMode,
    /// March mode's settings.
    #[command(flatten)]
    pub march: crate::render::MarchArgs,
    /// In-scattering evaluator at start (E cycles gl16, gl8, taylor4).
    #[arg(long, default_value = "gl16", value_parser = crate::io::parse_gpu_evaluator)]
    pub evaluator: GpuMethod,
    /// Scene time at start, seconds.
    #[arg(long, default_value_t = 0.0)]
    pub time: f64,
    /// Start with the time paused.
    #[arg(long)]
    pub paused: bool,
    /// Render this many frames (time advancing 1/30 s per frame), then exit: for tests and
    /// screenshots.
    #[arg(long)]
    pub frames: Option<u32>,
    /// Save the last presented frame here on exit (.png tone-mapped, .exr linear); P saves to
    /// it too.
    #[arg(long)]
    pub screenshot: Option<PathBuf>,
    /// Print mean stage times once a second.
    #[arg(long)]
    pub stats: bool,
    /// Present without waiting for the display's vertical blank (tearing allowed).
    #[arg(long)]
    pub no_vsync: bool,
    /// Renderer: gpu, or cpu (the analytic CPU renderer, no GPU needed). Default: gpu when a
    /// hardware GPU adapter exists, cpu when there is none or the only one is a software
    /// rasterizer (lavapipe, llvmpipe, SwiftShader), said in one line.
    #[arg(long, value_enum)]
    pub renderer: Option<ViewRenderer>,
    /// CPU renderer: while anything changes, draw coarse frames (1/4 of the size per axis),
    /// then one full frame when it stops.
    #[arg(long)]
    pub progressive: bool,
    /// GPU renderer: render frames at this fraction of the window's size per axis (1/8 to 1;
    /// the panel's resolution scale), stretched over the window.
    #[arg(long, default_value_t = 1.0)]
    pub resolution_scale: f64,
    /// Open the panel (Tab or F2 toggles it; GPU renderer only) at start.
    #[arg(long)]
    pub panel: bool,
    /// Save the last presented frame as the window shows it, the panel included, here on exit
    /// (.png, 8-bit sRGB, read back from the window's surface format; GPU renderer only).
    /// `--screenshot` never includes the panel.
    #[arg(long, value_name = "FILE.png")]
    pub screenshot_ui: Option<PathBuf>,
    /// Apply a panel edit KEY=VALUE before the first frame, through the panel's path (for
    /// tests; repeatable): `medium.kt=[0.2,0.2,0.2]`, `media[0].g=0.5`,
    /// `lights[0].colour=[1,0.5,0]`, `lights[0].intensity=[..]`, `render.exposure=1.5`,
    /// `camera.fov_y=40`, ...
    #[arg(long, hide = true, value_name = "KEY=VALUE")]
    pub apply: Vec<String>,
    /// After the last `--frames` frame, save the edited scene here ("save scene as…" of the
    /// panel; for tests).
    #[arg(long, hide = true, value_name = "FILE.toml")]
    pub save_as: Option<PathBuf>,
}

/// The renderer `view` uses when `--renderer` is not given (see [`Args::renderer`]), with the
/// note that says why when it is the CPU one.
fn default_renderer() -> (ViewRenderer, Option<String>) {
    match GpuContext::new(&gpu::ContextOptions::default()) {
        Ok(context) if context.info.device_type == wgpu::DeviceType::Cpu => (
            ViewRenderer::Cpu,
            Some(crate::render::software_adapter_note(&context.info.name)),
        ),
        Ok(_) => (ViewRenderer::Gpu, None),
        Err(err) => (
            ViewRenderer::Cpu,
            Some(format!("{err}; drawing with the analytic CPU renderer")),
        ),
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(path) = &args.screenshot {
        cpu::image::FileFormat::from_path(path)?;
    }
    if let Some(path) = &args.screenshot_ui
        && !path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        bail!(
            "--screenshot-ui {}: the window's image is 8-bit sRGB, written as .png only",
            path.display()
        );
    }
    if !args.time.is_finite() {
        bail!("--time {} is not a finite number of seconds", args.time);
    }
    if args.frames == Some(0) {
        bail!("--frames 0 renders nothing; give at least 1");
    }
    let scene = scene::load_with(&args.scene, crate::limits())
        .with_context(|| format!("cannot load scene '{}'", args.scene))?;
    for note in &scene.notes {
        eprintln!("note: {note}");
    }
    let size = match args.size {
        Some((w, h)) => (w as u32, h as u32),
        None => {
            let [w, h] = scene.camera.resolution();
            (w, h)
        }
    };
    let mut state = ViewState::new(scene, args.time, args.shadow_mode, args.evaluator);
    state.time.paused = args.paused;
    state.march = args.march.options()?;
    if !(args.resolution_scale.is_finite()
        && (state::MIN_SCALE..=1.0).contains(&args.resolution_scale))
    {
        bail!(
            "--resolution-scale {} is not within [{}, 1]",
            args.resolution_scale,
            state::MIN_SCALE
        );
    }
    state.set_resolution_scale(args.resolution_scale);
    let mut source = SceneSource::open(&args.scene);
    for spec in &args.apply {
        let edit = edit::parse_apply(spec).map_err(|e| anyhow!("--apply {spec}: {e}"))?;
        edit::apply(&mut state, source.as_mut().ok(), &edit)
            .map_err(|e| anyhow!("--apply {spec}: refused: {e}"))?;
    }
    let event_loop = EventLoop::new().map_err(|err| {
        anyhow!(
            "cannot open a window, no display: {} (view needs an X11 or Wayland display; on a \
             headless machine run it under xvfb-run, or use `crepuscular render` for images)",
            without_source_location(&err.to_string())
        )
    })?;
    event_loop.set_control_flow(ControlFlow::Wait);
    let renderer = match args.renderer {
        Some(r) => r,
        None => {
            let (r, note) = default_renderer();
            if let Some(note) = note {
                eprintln!("note: {note}");
            }
            r
        }
    };
    if renderer == ViewRenderer::Gpu && args.progressive {
        eprintln!("note: --progressive applies to the CPU renderer only");
    }
    let model = PanelModel::new(&state.scene.name);
    let mut app = App {
        panel_open: args.panel,
        panel_repaint: false,
        source,
        model,
        clock_origin: Instant::now(),
        renderer,
        cpu: None,
        state,
        size,
        args,
        window: None,
        gpu: None,
        error: None,
        meter: FrameMeter::new(0.5),
        stats_meter: StageMeter::default(),
        stats_since: Instant::now(),
        last_redraw: None,
        rate: None,
        frames_done: 0,
        render_ms_sum: 0.0,
        last_render_ms: 0.0,
        started: None,
        occluded: false,
        shift: false,
        last_frame: None,
        warned_pixel_overflow: false,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|err| anyhow!("the window's event loop failed: {err}"))?;
    if let Some(err) = app.error.take() {
        return Err(err);
    }
    if app.args.frames.is_some() {
        app.print_summary();
    }
    if let Some(path) = app.args.screenshot.clone() {
        app.save_screenshot(&path)?;
    }
    if let Some(path) = app.args.screenshot_ui.clone() {
        app.save_ui_screenshot(&path)?;
    }
    if let Some(path) = app.args.save_as.clone() {
        app.save_scene_as(&path)
            .map_err(|e| anyhow!("cannot save the scene as {}: {e}", path.display()))?;
    }
    Ok(())
}

/// The window's GPU: surface, context, renderer and tone-map pass.
struct Gpu {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    context: GpuContext,
    renderer: gpu::Renderer,
    tonemap: ToneMapPass,
    /// The first uncaptured device error or device loss, reported by wgpu's callbacks.
    device_error: Arc<Mutex<Option<String>>>,
    /// The panel's egui context, input state and renderer.
    egui: EguiGpu,
    /// Stretches a frame rendered below the window's size (the resolution scale) over it.
    blit: blit::Blit,
}

/// egui on the window's device: drawn into the surface texture after the tone map.
struct EguiGpu {
    ctx: egui::Context,
    winit: egui_winit::State,
    renderer: egui_wgpu::Renderer,
    /// The last panel drawn (for `--screenshot-ui`), with its screen.
    last: Option<(Vec<egui::ClippedPrimitive>, egui_wgpu::ScreenDescriptor)>,
}

/// The panel's draw data of one frame.
struct Overlay {
    primitives: Vec<egui::ClippedPrimitive>,
    textures: egui::TexturesDelta,
    screen: egui_wgpu::ScreenDescriptor,
}

/// What the last rendered frame was, for screenshots.
#[derive(Clone)]
struct LastFrame {
    width: u32,
    height: u32,
    time: f64,
    tone_mapping: scene::ToneMapping,
    settings: String,
}

struct App {
    /// Whether the panel is shown.
    panel_open: bool,
    /// The panel asked to be drawn again (hover, a click, an animation).
    panel_repaint: bool,
    /// The scene's editable TOML source, or why there is none.
    source: Result<SceneSource, String>,
    model: PanelModel,
    clock_origin: Instant,
    renderer: ViewRenderer,
    /// The window's CPU renderer, when it is the one.
    cpu: Option<cpu_view::CpuView>,
    state: ViewState,
    size: (u32, u32),
    args: Args,
    window: Option<Arc<Window>>,
    gpu: Option<Gpu>,
    error: Option<anyhow::Error>,
    meter: FrameMeter,
    stats_meter: StageMeter,
    stats_since: Instant,
    last_redraw: Option<Instant>,
    rate: Option<clock::Rate>,
    frames_done: u32,
    render_ms_sum: f64,
    last_render_ms: f64,
    started: Option<Instant>,
    occluded: bool,
    shift: bool,
    last_frame: Option<LastFrame>,
    warned_pixel_overflow: bool,
}

/// winit's OS errors read "os error at FILE:LINE: message"; the message is what a user needs.
fn without_source_location(message: &str) -> &str {
    match message.strip_prefix("os error at ") {
        Some(rest) => rest.split_once(": ").map_or(message, |(_, text)| text),
        None => message,
    }
}

/// The surface format to present in: 8-bit sRGB when offered (the hardware encodes, the tone
/// map writes display-linear values), else 8-bit UNORM (the tone map encodes sRGB itself), else
/// the surface's first.
fn pick_surface_format(formats: &[wgpu::TextureFormat]) -> Option<wgpu::TextureFormat> {
    use wgpu::TextureFormat as F;
    let preferred = [
        F::Bgra8UnormSrgb,
        F::Rgba8UnormSrgb,
        F::Bgra8Unorm,
        F::Rgba8Unorm,
    ];
    preferred
        .into_iter()
        .find(|f| formats.contains(f))
        .or_else(|| formats.first().copied())
}

/// The CPU evaluator of the viewer's GPU evaluator setting (E cycles gl16, gl8, taylor4).
fn cpu_method(method: GpuMethod) -> scatter::Method {
    match method {
        GpuMethod::Gl16 => scatter::Method::Gl16,
        GpuMethod::Gl8 => scatter::Method::Gl8,
        GpuMethod::Taylor4 => scatter::Method::Taylor4,
    }
}

impl App {
    /// Whether the CPU renderer's next frame would differ from its last: the time runs over
    /// an animated scene (a static scene's time changes nothing), keys are held, or something
    /// changed.
    fn cpu_changing(&self) -> bool {
        let t = &self.state.time;
        (!t.paused && t.duration > 0.0) || self.state.held.any() || self.state.needs_redraw_now()
    }

    /// The size frames are drawn at: the GPU surface's, or the window's.
    fn window_size(&self) -> (u32, u32) {
        if let Some(g) = self.gpu.as_ref() {
            return (g.config.width, g.config.height);
        }
        self.window.as_ref().map_or(self.size, |w| {
            let s = w.inner_size();
            (s.width, s.height)
        })
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, err: anyhow::Error) {
        if self.error.is_none() {
            self.error = Some(err);
        }
        event_loop.exit();
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let (w, h) = self.size;
        let attributes = Window::default_attributes()
            .with_title(format!("crepuscular view: {}", self.state.scene.name))
            .with_inner_size(PhysicalSize::new(w, h))
            .with_min_inner_size(PhysicalSize::new(w.min(64), h.min(48)));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|err| anyhow!("cannot open a window: {err}"))?,
        );
        if self.renderer == ViewRenderer::Cpu {
            self.cpu = Some(cpu_view::CpuView::new(&window)?);
            let size = window.inner_size();
            eprintln!(
                "view: {} on the analytic CPU renderer ({} threads), window {}x{}",
                self.state.scene.name,
                rayon::current_num_threads(),
                size.width,
                size.height
            );
            if self.args.frames.is_none() {
                out!("{CONTROLS}");
            }
            self.window = Some(window);
            return Ok(());
        }
        let options = gpu::ContextOptions::default();
        let instance = gpu::context::instance_for_display(
            &options,
            Box::new(event_loop.owned_display_handle()),
        );
        let surface = match instance.create_surface(Arc::clone(&window)) {
            Ok(surface) => surface,
            // No backend could make a surface: most often because there is no GPU driver at
            // all, which the adapter search says best.
            Err(err) => match GpuContext::new(&options) {
                Err(no_adapter) => return Err(anyhow!(no_adapter)),
                Ok(_) => bail!("cannot make a GPU surface for the window: {err}"),
            },
        };
        let context = GpuContext::for_surface(instance, &surface, &options)
            .context("cannot open a GPU that can draw into the window")?;
        let caps = surface.get_capabilities(&context.adapter);
        let format = pick_surface_format(&caps.formats).ok_or_else(|| {
            anyhow!(
                "GPU adapter {} offers no format for the window",
                context.adapter_description()
            )
        })?;
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            color_space: Default::default(),
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: if self.args.no_vsync {
                wgpu::PresentMode::AutoNoVsync
            } else {
                wgpu::PresentMode::AutoVsync
            },
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
        };
        if size.width > 0 && size.height > 0 {
            surface.configure(&context.device, &config);
        }
        let device_error = Arc::new(Mutex::new(None::<String>));
        let sink = Arc::clone(&device_error);
        context.device.on_uncaptured_error(Arc::new(move |err| {
            let mut slot = sink.lock().unwrap_or_else(|e| e.into_inner());
            slot.get_or_insert_with(|| format!("GPU error: {err}"));
        }));
        let sink = Arc::clone(&device_error);
        context
            .device
            .set_device_lost_callback(move |reason, message| {
                if reason != wgpu::DeviceLostReason::Destroyed {
                    let mut slot = sink.lock().unwrap_or_else(|e| e.into_inner());
                    slot.get_or_insert_with(|| format!("GPU device lost ({reason:?}): {message}"));
                }
            });
        let renderer = gpu::Renderer::new(&context);
        let tonemap = ToneMapPass::new(&context, format);
        let blit = blit::Blit::new(&context.device, format);
        let ctx = egui::Context::default();
        let egui = EguiGpu {
            winit: egui_winit::State::new(
                ctx.clone(),
                egui::ViewportId::ROOT,
                &window,
                Some(window.scale_factor() as f32),
                None,
                Some(context.device.limits().max_texture_dimension_2d as usize),
            ),
            ctx,
            renderer: egui_wgpu::Renderer::new(
                &context.device,
                format,
                egui_wgpu::RendererOptions::default(),
            ),
            last: None,
        };
        eprintln!(
            "view: {} on {}, surface {format:?} {}x{}",
            self.state.scene.name,
            context.adapter_description(),
            config.width,
            config.height
        );
        if self.args.frames.is_none() {
            out!("{CONTROLS}");
        }
        self.window = Some(window);
        self.gpu = Some(Gpu {
            surface,
            config,
            context,
            renderer,
            tonemap,
            device_error,
            egui,
            blit,
        });
        Ok(())
    }

    fn resize(&mut self, size: PhysicalSize<u32>) {
        // The CPU renderer sizes its buffer from the window at each frame.
        self.state.invalidate();
        let Some(gpu) = self.gpu.as_mut() else {
            return;
        };
        if size.width == 0 || size.height == 0 {
            return;
        }
        if gpu.config.width != size.width || gpu.config.height != size.height {
            gpu.config.width = size.width;
            gpu.config.height = size.height;
            gpu.surface.configure(&gpu.context.device, &gpu.config);
        }
        self.state.invalidate();
    }

    fn device_error(&self) -> Option<String> {
        let gpu = self.gpu.as_ref()?;
        gpu.device_error
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// Advances the clocks and draws one frame; `Ok(false)` when nothing was drawn.
    fn redraw(&mut self) -> anyhow::Result<bool> {
        let now = Instant::now();
        let fixed_steps = self.args.frames.is_some();
        let last_render_s = self.last_render_ms / 1e3;
        let seconds = match self.last_redraw {
            Some(last) if !fixed_steps => {
                clock::real_time_step((now - last).as_secs_f64(), last_render_s)
            }
            Some(_) => TIME_STEP_S,
            None => 0.0,
        };
        let wall = self
            .last_redraw
            .map_or(0.0, |last| (now - last).as_secs_f64());
        self.last_redraw = Some(now);
        // Whether the scene changes under the frame: coarse frames for `--progressive`.
        let changing = self.cpu_changing();
        self.state.tick(seconds);
        let window = self.window.as_ref().expect("window opened before redraw");
        let inner = window.inner_size();
        if let Some(view) = self.cpu.as_mut() {
            let (width, height) = (inner.width, inner.height);
            if width == 0 || height == 0 || (self.occluded && !fixed_steps) {
                if fixed_steps {
                    // Nothing to draw into, but `--frames` must still come to its end.
                    self.frames_done += 1;
                }
                return Ok(false);
            }
            let frame = self.state.frame(width, height);
            let coarse = self.args.progressive && changing && !fixed_steps;
            let ms = view
                .draw(&frame, width, height, cpu_method(self.state.method), coarse)
                .with_context(|| {
                    format!(
                        "rendering {} at t = {:.3} s",
                        self.state.scene.name, frame.time
                    )
                })?;
            self.state.drawn();
            self.last_frame = Some(LastFrame {
                width,
                height,
                time: frame.time,
                tone_mapping: frame.tone_mapping,
                settings: format!("cpu {}", self.state.method.name()),
            });
            self.frames_done += 1;
            self.render_ms_sum += ms;
            self.last_render_ms = ms;
            self.started.get_or_insert_with(Instant::now);
            if let Some(rate) = self.meter.record(ms, wall) {
                self.rate = Some(rate);
                self.update_title();
            }
            return Ok(true);
        }
        let (overlay, requests) = self.panel_pass();
        let window = self.window.as_ref().expect("window opened before redraw");
        let gpu = self.gpu.as_mut().expect("gpu opened before redraw");
        let presentable = inner.width > 0 && inner.height > 0 && !self.occluded;
        if presentable && (gpu.config.width, gpu.config.height) != (inner.width, inner.height) {
            gpu.config.width = inner.width;
            gpu.config.height = inner.height;
            gpu.surface.configure(&gpu.context.device, &gpu.config);
        }
        if !presentable && !fixed_steps {
            present(gpu, window, None, overlay)?;
            return Ok(false);
        }
        let (width, height) = self.state.render_size(gpu.config.width, gpu.config.height);
        // Only the panel changed: present the last frame's HDR target with the new panel.
        if !fixed_steps
            && !self.state.needs_redraw()
            && let Some(last) = self
                .last_frame
                .as_ref()
                .filter(|l| (l.width, l.height) == (width, height))
        {
            let tone_mapping = last.tone_mapping;
            present(gpu, window, presentable.then_some(&tone_mapping), overlay)?;
            self.apply_requests(requests);
            return Ok(false);
        }
        let frame = self.state.frame(width, height);
        let stats = gpu
            .renderer
            .render_complete(
                &gpu.context,
                &frame,
                width,
                height,
                &self.state.render_options(),
            )
            .with_context(|| {
                format!(
                    "rendering {} at t = {:.3} s",
                    self.state.scene.name, frame.time
                )
            })?;
        if stats.pixel_overflow > 0 && !self.warned_pixel_overflow {
            self.warned_pixel_overflow = true;
            eprintln!(
                "note: {} pixels had more shadow-plane crossings than the resolve holds",
                stats.pixel_overflow
            );
        }
        present(
            gpu,
            window,
            presentable.then_some(&frame.tone_mapping),
            overlay,
        )?;
        if let Some(message) = self.device_error() {
            bail!("{message}");
        }
        let now = self.clock_origin.elapsed().as_secs_f64();
        self.model.record(now, stats.frame_ms, Some(&stats));
        self.apply_requests(requests);
        self.state.drawn();
        self.last_frame = Some(LastFrame {
            width,
            height,
            time: frame.time,
            tone_mapping: frame.tone_mapping,
            settings: format!(
                "{} {}",
                self.state.shadow_mode.name(),
                self.state.method.name()
            ),
        });
        self.frames_done += 1;
        self.render_ms_sum += stats.frame_ms;
        self.last_render_ms = stats.frame_ms;
        // The end of the first frame starts the rate clock: frames 2..N fall after it.
        self.started.get_or_insert_with(Instant::now);
        // The title follows the rate, twice a second (and every key press, in `key`).
        if let Some(rate) = self.meter.record(stats.frame_ms, wall) {
            self.rate = Some(rate);
            self.update_title();
        }
        if self.args.stats {
            self.stats_meter.record(&stats);
            if self.stats_since.elapsed().as_secs_f64() >= 1.0 {
                self.stats_since = Instant::now();
                if let Some(line) = self.stats_meter.report() {
                    let fps = self
                        .rate
                        .map_or(String::from("--"), |r| format!("{:.1}", r.fps));
                    eprintln!("t = {:.2} s, {fps} fps: {line}", self.state.time.time);
                }
            }
        }
        Ok(true)
    }

    /// Runs the panel's egui pass (when it is open on the GPU renderer): its draw data and
    /// what the user asked for.
    fn panel_pass(&mut self) -> (Option<Overlay>, Vec<Request>) {
        let (Some(gpu), Some(window)) = (self.gpu.as_mut(), self.window.as_ref()) else {
            return (None, Vec::new());
        };
        if !self.panel_open {
            return (None, Vec::new());
        }
        let input = gpu.egui.winit.take_egui_input(window);
        let (state, model) = (&self.state, &mut self.model);
        let source = self.source.as_ref().map_err(String::as_str);
        let mut requests = Vec::new();
        let output = gpu.egui.ctx.run_ui(input, |ui| {
            requests = panel::ui(ui, state, source, model);
        });
        self.panel_repaint = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay.is_zero());
        gpu.egui
            .winit
            .handle_platform_output(window, output.platform_output);
        let primitives = gpu
            .egui
            .ctx
            .tessellate(output.shapes, output.pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [gpu.config.width, gpu.config.height],
            pixels_per_point: output.pixels_per_point,
        };
        let overlay = Overlay {
            primitives,
            textures: output.textures_delta,
            screen,
        };
        (Some(overlay), requests)
    }

    /// Applies the panel's requests; they are drawn from the next frame on.
    fn apply_requests(&mut self, requests: Vec<Request>) {
        for request in requests {
            self.state.invalidate();
            match request {
                Request::Edit(edit) => {
                    match edit::apply(&mut self.state, self.source.as_mut().ok(), &edit) {
                        Ok(()) => self.model.message = None,
                        Err(message) => self.model.message = Some((message, true)),
                    }
                }
                Request::ShadowMode(mode) => self.state.shadow_mode = mode,
                Request::Method(method) => self.state.method = method,
                Request::Paused(paused) => self.state.time.paused = paused,
                Request::Time(t) => self.state.time.set_time(t),
                Request::Scale(scale) => self.state.set_resolution_scale(scale),
                Request::Speed(speed) => {
                    if speed.is_finite() {
                        self.state.time.speed = speed;
                    }
                }
                Request::CopyCamera => {
                    let text = self.camera_text();
                    out!("{text}");
                    if let Some(gpu) = self.gpu.as_ref() {
                        gpu.egui.ctx.copy_text(text);
                    }
                    self.model.message = Some(("camera copied (and printed)".to_string(), false));
                }
                Request::SaveAs(path) => {
                    self.model.message = Some(match self.save_scene_as(&path) {
                        Ok(()) => (format!("saved {}", path.display()), false),
                        Err(e) => (format!("not saved: {e}"), true),
                    });
                }
            }
        }
        self.update_title();
    }

    /// The camera as a scene-file `[camera]` table, with a comment saying whose (the C key).
    fn camera_text(&self) -> String {
        let (w, h) = self.window_size();
        let camera = self.state.frame(w, h).camera;
        let whose = if self.state.camera.is_free() {
            "the viewer's"
        } else {
            "the scene's"
        };
        format!(
            "# {whose} camera at t = {:.3} s\n{}",
            self.state.time.time,
            orbit::camera_toml(&camera)
        )
    }

    /// "Save scene as…": the edited scene as a TOML file the loader reads back to the frame
    /// shown ([`SceneSource::saved_text`]).
    fn save_scene_as(&self, path: &std::path::Path) -> Result<(), String> {
        let source = self.source.as_ref().map_err(String::clone)?;
        if path.as_os_str().is_empty() {
            return Err("no file name given".into());
        }
        let (w, h) = self.window_size();
        let camera = self.state.frame(w, h).camera;
        let free = self.state.camera.is_free().then_some(&camera);
        let text = source.saved_text(self.state.exposure, self.state.lights_on(), free, path)?;
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        eprintln!("wrote {} (the edited scene)", path.display());
        Ok(())
    }

    /// `--screenshot-ui`: the last frame as the window shows it (tone-mapped, with the panel
    /// when open), drawn again into an offscreen texture of the surface's format and read back.
    fn save_ui_screenshot(&mut self, path: &std::path::Path) -> anyhow::Result<()> {
        let (Some(gpu), Some(last)) = (self.gpu.as_mut(), self.last_frame.as_ref()) else {
            bail!(
                "--screenshot-ui {}: needs the GPU renderer and a presented frame",
                path.display()
            );
        };
        let (width, height) = (gpu.config.width, gpu.config.height);
        let tone_mapping = last.tone_mapping;
        let format = gpu.config.format;
        let device = &gpu.context.device;
        let texture = gpu::pipeline::texture_2d(
            device,
            "view ui screenshot",
            width,
            height,
            format,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("view ui screenshot"),
        });
        encode_scene(gpu, &mut encoder, &tone_mapping, &view, (width, height))?;
        let mut uploads = Vec::new();
        if self.panel_open
            && let Some((primitives, screen)) = gpu.egui.last.take()
        {
            uploads = encode_panel(
                &gpu.context,
                &mut gpu.egui,
                &mut encoder,
                &view,
                &primitives,
                &screen,
            );
            gpu.egui.last = Some((primitives, screen));
        }
        let padded = (4 * width).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let staging = gpu.context.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("view ui screenshot staging"),
            size: u64::from(padded) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &staging,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: Some(height),
                },
            },
            texture.size(),
        );
        gpu.context
            .queue
            .submit(uploads.into_iter().chain([encoder.finish()]));
        let slice = staging.slice(..);
        let (sender, receiver) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |result| {
            let _ = sender.send(result);
        });
        gpu.context
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow!("reading the window's image back: {e}"))?;
        receiver
            .recv()
            .map_err(|e| anyhow!("reading the window's image back: {e}"))?
            .map_err(|e| anyhow!("reading the window's image back: {e}"))?;
        let bytes = slice
            .get_mapped_range()
            .map_err(|e| anyhow!("reading the window's image back: {e}"))?
            .to_vec();
        staging.unmap();
        let bgra = matches!(
            format,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
        );
        let mut rgb = Vec::with_capacity(3 * (width * height) as usize);
        for row in bytes.chunks_exact(padded as usize) {
            for px in row[..4 * width as usize].chunks_exact(4) {
                if bgra {
                    rgb.extend([px[2], px[1], px[0]]);
                } else {
                    rgb.extend([px[0], px[1], px[2]]);
                }
            }
        }
        image::save_buffer(path, &rgb, width, height, image::ExtendedColorType::Rgb8)
            .with_context(|| format!("writing {}", path.display()))?;
        let panel = match (self.panel_open, self.model.rect, gpu.egui.last.as_ref()) {
            (true, Some(rect), Some((_, screen))) => {
                let ppp = screen.pixels_per_point;
                format!(
                    "panel at x {:.0}..{:.0}, y {:.0}..{:.0} px",
                    rect.left() * ppp,
                    rect.right() * ppp,
                    rect.top() * ppp,
                    rect.bottom() * ppp
                )
            }
            _ => "no panel".to_string(),
        };
        eprintln!(
            "wrote {} ({width}x{height}, the window's image, {panel})",
            path.display()
        );
        Ok(())
    }

    fn update_title(&self) {
        let Some(window) = self.window.as_ref() else {
            return;
        };
        let text = clock::title(&TitleInfo {
            scene: &self.state.scene.name,
            rate: self.rate,
            time: &self.state.time,
            shadow_mode: if self.cpu.is_some() {
                "cpu"
            } else {
                self.state.shadow_mode.name()
            },
            evaluator: self.state.method.name(),
            exposure: self.state.exposure,
        });
        window.set_title(&text);
    }

    fn save_screenshot(&self, path: &std::path::Path) -> anyhow::Result<()> {
        let Some(last) = self.last_frame.as_ref() else {
            bail!(
                "no frame was presented, so there is no screenshot for {}",
                path.display()
            );
        };
        let image = if let Some(view) = self.cpu.as_ref() {
            // The last full-resolution frame (a coarse one is never saved), or this state's.
            match view.last_full.as_ref() {
                Some(image) if !view.owes_full => image.clone(),
                _ => {
                    let frame = self.state.frame(last.width, last.height);
                    let method = cpu_method(self.state.method);
                    cpu_view::render(&frame, last.width, last.height, method)?
                }
            }
        } else {
            let gpu = self
                .gpu
                .as_ref()
                .ok_or_else(|| anyhow!("no GPU was opened, so there is no screenshot"))?;
            let target = gpu
                .renderer
                .hdr_target()
                .ok_or_else(|| anyhow!("the renderer has no frame to save"))?;
            let rgb = target.read_rgb(&gpu.context)?;
            cpu::Image::from_pixels(last.width as usize, last.height as usize, rgb)?
        };
        crate::io::write_image(path, &image, &last.tone_mapping)?;
        eprintln!(
            "wrote {} ({}x{}, t = {:.3} s, {}, EV {:+.1})",
            path.display(),
            last.width,
            last.height,
            last.time,
            last.settings,
            last.tone_mapping.exposure
        );
        Ok(())
    }

    fn print_summary(&self) {
        let Some(started) = self.started else {
            return;
        };
        let (width, height, on) = match (self.gpu.as_ref(), self.last_frame.as_ref()) {
            (Some(gpu), _) => (
                gpu.config.width,
                gpu.config.height,
                gpu.context.adapter_description(),
            ),
            (None, Some(last)) => (
                last.width,
                last.height,
                "the analytic CPU renderer".to_string(),
            ),
            (None, None) => return,
        };
        let mean_ms = self.render_ms_sum / f64::from(self.frames_done.max(1));
        // The clock started when the first frame was done, so the wall time covers frames 2..N.
        let wall = started.elapsed().as_secs_f64();
        let fps = if self.frames_done > 1 && wall > 0.0 {
            format!("{:.2} fps", f64::from(self.frames_done - 1) / wall)
        } else {
            "one frame, no rate".to_string()
        };
        eprintln!(
            "view: {} frames of {} at {width}x{height} on {on}: {fps}, mean render {mean_ms:.1} ms",
            self.frames_done, self.state.scene.name,
        );
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, event: &winit::event::KeyEvent) {
        let pressed = event.state == ElementState::Pressed;
        if let Some(movement) = movement_for_key(event.physical_key) {
            self.state.held.set(movement, pressed);
            return;
        }
        if !pressed {
            return;
        }
        let Some(action) = action_for_key(&event.logical_key, event.physical_key, event.repeat)
        else {
            return;
        };
        if action == input::Action::TogglePanel {
            if self.gpu.is_some() {
                self.panel_open = !self.panel_open;
                self.panel_repaint = true;
                self.state.invalidate();
            } else {
                out!(
                    "the panel needs the GPU renderer (view --renderer gpu); the CPU renderer's \
                     window is drawn without a GPU device, so it has none"
                );
            }
            return;
        }
        match self.state.apply(action) {
            Effect::None => self.update_title(),
            Effect::Quit => event_loop.exit(),
            Effect::Help => out!("{CONTROLS}"),
            Effect::PrintCamera => out!("{}", self.camera_text()),
            Effect::Screenshot => {
                let path = screenshot_path(
                    self.args.screenshot.as_deref(),
                    std::path::Path::new("."),
                    |p| p.exists(),
                );
                if let Err(err) = self.save_screenshot(&path) {
                    eprintln!("error: {err:#}");
                }
            }
        }
    }
}

/// Tone-maps with `tone_mapping` and presents (with the panel's `overlay` drawn over it); with
/// `None`, presents nothing but still applies the panel's texture changes, which egui hands
/// over once.
fn present(
    gpu: &mut Gpu,
    window: &Arc<Window>,
    tone_mapping: Option<&scene::ToneMapping>,
    overlay: Option<Overlay>,
) -> anyhow::Result<()> {
    if let Some(o) = overlay.as_ref() {
        for (id, deltas) in &o.textures.set {
            for delta in deltas {
                gpu.egui.renderer.update_texture(
                    &gpu.context.device,
                    &gpu.context.queue,
                    *id,
                    delta,
                );
            }
        }
    }
    let result = match tone_mapping {
        Some(tone_mapping) => present_frame(gpu, window, tone_mapping, overlay.as_ref()),
        None => Ok(()),
    };
    if let Some(mut o) = overlay {
        for id in &o.textures.free {
            gpu.egui.renderer.free_texture(id);
        }
        o.textures.clear();
        gpu.egui.last = Some((o.primitives, o.screen));
    }
    result
}

/// Tone-maps the renderer's HDR target into `target`, of `target_size`: directly when they
/// are the same size, else into an intermediate of the HDR target's size, stretched over
/// `target` (the resolution scale).
fn encode_scene(
    gpu: &mut Gpu,
    encoder: &mut wgpu::CommandEncoder,
    tone_mapping: &scene::ToneMapping,
    target: &wgpu::TextureView,
    target_size: (u32, u32),
) -> anyhow::Result<()> {
    let hdr = gpu
        .renderer
        .hdr_target()
        .ok_or_else(|| anyhow!("the renderer has no HDR target after a frame"))?;
    if (hdr.width, hdr.height) == target_size {
        gpu.tonemap
            .encode(&gpu.context, encoder, tone_mapping, &hdr.view, target);
        return Ok(());
    }
    let scaled = gpu
        .blit
        .intermediate(&gpu.context.device, (hdr.width, hdr.height));
    gpu.tonemap
        .encode(&gpu.context, encoder, tone_mapping, &hdr.view, &scaled);
    gpu.blit
        .encode(&gpu.context.device, encoder, &scaled, target);
    Ok(())
}

/// Draws the panel's `primitives` over `view` (after the tone map: `LoadOp::Load`) and
/// returns the command buffers egui-wgpu's uploads need submitted before `encoder`.
fn encode_panel(
    context: &GpuContext,
    egui: &mut EguiGpu,
    encoder: &mut wgpu::CommandEncoder,
    view: &wgpu::TextureView,
    primitives: &[egui::ClippedPrimitive],
    screen: &egui_wgpu::ScreenDescriptor,
) -> Vec<wgpu::CommandBuffer> {
    let uploads =
        egui.renderer
            .update_buffers(&context.device, &context.queue, encoder, primitives, screen);
    let mut pass = encoder
        .begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("view panel"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
        .forget_lifetime();
    egui.renderer.render(&mut pass, primitives, screen);
    drop(pass);
    uploads
}

/// Tone-maps the renderer's HDR target into the next surface texture, draws the panel over it
/// and presents it, re-configuring or re-creating the surface when the window system asks.
fn present_frame(
    gpu: &mut Gpu,
    window: &Arc<Window>,
    tone_mapping: &scene::ToneMapping,
    overlay: Option<&Overlay>,
) -> anyhow::Result<()> {
    let (texture, reconfigure) = match gpu.surface.get_current_texture() {
        wgpu::CurrentSurfaceTexture::Success(texture) => (texture, false),
        wgpu::CurrentSurfaceTexture::Suboptimal(texture) => (texture, true),
        // The window is hidden or the compositor is slow: skip this frame's presentation.
        wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
            return Ok(());
        }
        // The window changed under the surface: configure it again, present the next frame.
        wgpu::CurrentSurfaceTexture::Outdated => {
            gpu.surface.configure(&gpu.context.device, &gpu.config);
            return Ok(());
        }
        wgpu::CurrentSurfaceTexture::Lost => {
            gpu.surface = gpu
                .context
                .instance
                .create_surface(Arc::clone(window))
                .map_err(|err| {
                    anyhow!("the window's surface was lost and cannot be re-made: {err}")
                })?;
            gpu.surface.configure(&gpu.context.device, &gpu.config);
            return Ok(());
        }
        wgpu::CurrentSurfaceTexture::Validation => {
            bail!("the window's surface refused to give a texture (a wgpu validation error)")
        }
    };
    let view = texture
        .texture
        .create_view(&wgpu::TextureViewDescriptor::default());
    let mut encoder = gpu
        .context
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("view tonemap to surface"),
        });
    let size = (gpu.config.width, gpu.config.height);
    encode_scene(gpu, &mut encoder, tone_mapping, &view, size)?;
    let uploads = match overlay {
        Some(o) => encode_panel(
            &gpu.context,
            &mut gpu.egui,
            &mut encoder,
            &view,
            &o.primitives,
            &o.screen,
        ),
        None => Vec::new(),
    };
    gpu.context
        .queue
        .submit(uploads.into_iter().chain([encoder.finish()]));
    gpu.context.queue.present(texture);
    if reconfigure {
        gpu.surface.configure(&gpu.context.device, &gpu.config);
    }
    Ok(())
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        if let Err(err) = self.open(event_loop) {
            self.fail(event_loop, err);
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        // The open panel sees every event first; what it uses does not reach the camera.
        let mut panel_took = false;
        let mut panel_keys = false;
        if self.panel_open
            && let (Some(gpu), Some(window)) = (self.gpu.as_mut(), self.window.as_ref())
        {
            let response = gpu.egui.winit.on_window_event(window, &event);
            panel_took = response.consumed;
            panel_keys = gpu.egui.ctx.egui_wants_keyboard_input();
            if response.repaint {
                self.panel_repaint = true;
            }
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => self.resize(size),
            WindowEvent::Occluded(occluded) => {
                self.occluded = occluded;
                self.state.invalidate();
            }
            WindowEvent::Focused(false) => {
                self.state.held.clear();
                self.state.drag.cancel();
            }
            WindowEvent::CursorLeft { .. } => self.state.drag.cancel(),
            WindowEvent::ModifiersChanged(modifiers) => {
                self.shift = modifiers.state().shift_key();
            }
            // Keys go to a focused text field or value of the panel, not to the viewer.
            WindowEvent::KeyboardInput { event, .. } if !panel_keys => self.key(event_loop, &event),
            WindowEvent::MouseInput { state, button, .. } => {
                let pressed = state == ElementState::Pressed;
                // A press on the panel starts no drag; a release always ends one.
                if !(pressed && panel_took) {
                    self.state.drag.button(button, pressed, self.shift);
                }
            }
            WindowEvent::CursorMoved { position, .. } if panel_took => {
                self.state.drag.moved(position.x, position.y);
            }
            WindowEvent::MouseWheel { .. } if panel_took => {}
            WindowEvent::CursorMoved { position, .. } => {
                if let Some((kind, dx, dy)) = self.state.drag.moved(position.x, position.y) {
                    let height = self.window_size().1;
                    self.state.drag_moved(kind, dx, dy, height);
                }
            }
            WindowEvent::MouseWheel { delta, .. } => self.state.wheel(wheel_lines(delta)),
            WindowEvent::RedrawRequested => {
                if self.gpu.is_none() && self.cpu.is_none() {
                    return;
                }
                match self.redraw() {
                    Ok(_) => {
                        if self.args.frames.is_some_and(|n| self.frames_done >= n) {
                            event_loop.exit();
                        }
                    }
                    Err(err) => self.fail(event_loop, err),
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        let Some(window) = self.window.as_ref() else {
            return;
        };
        // The CPU renderer redraws only when something changed (a static scene is drawn once,
        // not at 100% CPU), and a coarse frame of `--progressive` is followed by a full one once
        // nothing changes; an occluded window waits for the event that uncovers it.
        let wanted = match self.cpu.as_ref() {
            Some(view) => !self.occluded && (self.cpu_changing() || view.owes_full),
            None => self.state.needs_redraw() || (self.panel_open && self.panel_repaint),
        };
        if self.args.frames.is_some() || wanted {
            window.request_redraw();
        } else {
            // Paused and unchanged: the next real-time step starts from the next change.
            self.last_redraw = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn os_error_messages_lose_the_source_location() {
        assert_eq!(
            without_source_location("os error at /x/winit/src/mod.rs:765: DISPLAY is not set."),
            "DISPLAY is not set."
        );
        assert_eq!(without_source_location("no backend"), "no backend");
    }

    #[test]
    fn surface_format_prefers_8_bit_srgb() {
        use wgpu::TextureFormat as F;
        assert_eq!(
            pick_surface_format(&[F::Rgba16Float, F::Bgra8Unorm, F::Bgra8UnormSrgb]),
            Some(F::Bgra8UnormSrgb)
        );
        assert_eq!(
            pick_surface_format(&[F::Rgba16Float, F::Rgba8Unorm]),
            Some(F::Rgba8Unorm)
        );
        assert_eq!(
            pick_surface_format(&[F::Rgb10a2Unorm]),
            Some(F::Rgb10a2Unorm)
        );
        assert_eq!(pick_surface_format(&[]), None);
    }
}
