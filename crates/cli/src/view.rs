//! `crepuscular view SCENE`: an interactive window showing a scene with the GPU renderer (or
//! the analytic CPU renderer: `--renderer cpu`, and the default when the only GPU adapter is a
//! software rasterizer or there is none; [`cpu_view`]), its animation running in real time.
//!
//! Each redraw advances the scene time (real time, pausable; a fixed 1/30 s per frame with
//! `--frames`), evaluates `Scene::frame(t)`, replaces its camera by the viewer's (the scene's
//! own until the mouse or WASD takes over) and its exposure by the viewer's, renders it with
//! [`gpu::Renderer::render_frame`] into the renderer's HDR target, tone-maps that target into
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
//! The window-independent parts (camera controller, key and mouse mapping, clocks, the state
//! the keys change) are the submodules, tested without a window.

mod clock;
mod cpu_view;
mod input;
mod orbit;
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
use input::{CONTROLS, action_for_key, movement_for_key, wheel_lines};
use state::{Effect, ViewState, screenshot_path};

/// Stage-5 mode (`--shadow-mode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    /// Per-pixel crossing lists, sorted and walked (exact).
    Exact,
    /// The paper's sorted planes and stencil rule.
    Paper,
    /// Tile-binned flip surfaces and a per-pixel walk in compute shaders.
    Compute,
}

/// Which renderer draws the window (`--renderer`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ViewRenderer {
    /// The wgpu renderer, presenting through a GPU surface.
    Gpu,
    /// The analytic CPU renderer, drawn into the window without a GPU.
    Cpu,
}

/// Γ evaluator (`--evaluator`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Evaluator {
    /// 16-node Gauss–Legendre.
    Gl16,
    /// 8-node Gauss–Legendre.
    Gl8,
    /// The paper's degree-4 Taylor formula (where its assumptions hold; gl16 elsewhere).
    Taylor4,
}

/// Arguments of `view`.
#[derive(clap::Args)]
pub struct Args {
    /// A built-in scene name (see `crepuscular scenes`) or a scene file (.toml, .gltf, .glb).
    pub scene: String,
    /// Window size WxH in physical pixels (default: the scene's resolution).
    #[arg(long, value_parser = crate::render::parse_size)]
    pub size: Option<(usize, usize)>,
    /// Shadow-plane mode at start (M toggles it).
    #[arg(long, value_enum, default_value_t = Mode::Exact)]
    pub shadow_mode: Mode,
    /// In-scattering evaluator at start (E cycles gl16, gl8, taylor4).
    #[arg(long, value_enum, default_value_t = Evaluator::Gl16)]
    pub evaluator: Evaluator,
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
    let mut state = ViewState::new(
        scene,
        args.time,
        match args.shadow_mode {
            Mode::Exact => ShadowMode::Exact,
            Mode::Paper => ShadowMode::Paper,
            Mode::Compute => ShadowMode::Compute,
        },
        match args.evaluator {
            Evaluator::Gl16 => GpuMethod::Gl16,
            Evaluator::Gl8 => GpuMethod::Gl8,
            Evaluator::Taylor4 => GpuMethod::Taylor4,
        },
    );
    state.time.paused = args.paused;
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
    let mut app = App {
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
                println!("{CONTROLS}");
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
        eprintln!(
            "view: {} on {}, surface {format:?} {}x{}",
            self.state.scene.name,
            context.adapter_description(),
            config.width,
            config.height
        );
        if self.args.frames.is_none() {
            println!("{CONTROLS}");
        }
        self.window = Some(window);
        self.gpu = Some(Gpu {
            surface,
            config,
            context,
            renderer,
            tonemap,
            device_error,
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
        let gpu = self.gpu.as_mut().expect("gpu opened before redraw");
        let presentable = inner.width > 0 && inner.height > 0 && !self.occluded;
        if presentable && (gpu.config.width, gpu.config.height) != (inner.width, inner.height) {
            gpu.config.width = inner.width;
            gpu.config.height = inner.height;
            gpu.surface.configure(&gpu.context.device, &gpu.config);
        }
        if !presentable && !fixed_steps {
            return Ok(false);
        }
        let (width, height) = (gpu.config.width, gpu.config.height);
        let frame = self.state.frame(width, height);
        let stats = loop {
            let stats = gpu
                .renderer
                .render_frame(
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
            let max_binding = gpu.context.device.limits().max_storage_buffer_binding_size;
            let pixels = u64::from(width) * u64::from(height);
            if !self
                .state
                .grow_node_pool(stats.list_overflow, pixels, max_binding)
            {
                break stats;
            }
        };
        if stats.pixel_overflow > 0 && !self.warned_pixel_overflow {
            self.warned_pixel_overflow = true;
            eprintln!(
                "note: {} pixels had more shadow-plane crossings than the resolve holds",
                stats.pixel_overflow
            );
        }
        if presentable {
            present(gpu, window, &frame.tone_mapping)?;
        }
        if let Some(message) = self.device_error() {
            bail!("{message}");
        }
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
        crate::render::write_image(path, &image, &last.tone_mapping)?;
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
        match self.state.apply(action) {
            Effect::None => self.update_title(),
            Effect::Quit => event_loop.exit(),
            Effect::Help => println!("{CONTROLS}"),
            Effect::PrintCamera => {
                let (w, h) = self.window_size();
                let camera = self.state.frame(w, h).camera;
                let whose = if self.state.camera.is_free() {
                    "the viewer's"
                } else {
                    "the scene's"
                };
                println!(
                    "# {whose} camera at t = {:.3} s\n{}",
                    self.state.time.time,
                    orbit::camera_toml(&camera)
                );
            }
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

/// Tone-maps the renderer's HDR target into the next surface texture and presents it,
/// re-configuring or re-creating the surface when the window system asks.
fn present(
    gpu: &mut Gpu,
    window: &Arc<Window>,
    tone_mapping: &scene::ToneMapping,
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
    let hdr = gpu
        .renderer
        .hdr_target()
        .ok_or_else(|| anyhow!("the renderer has no HDR target after a frame"))?;
    let view = texture
        .texture
        .create_view(&wgpu::TextureViewDescriptor::default());
    let mut encoder = gpu
        .context
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("view tonemap to surface"),
        });
    gpu.tonemap
        .encode(&gpu.context, &mut encoder, tone_mapping, &hdr.view, &view);
    gpu.context.queue.submit([encoder.finish()]);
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
            WindowEvent::KeyboardInput { event, .. } => self.key(event_loop, &event),
            WindowEvent::MouseInput { state, button, .. } => {
                self.state
                    .drag
                    .button(button, state == ElementState::Pressed, self.shift);
            }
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
            None => self.state.needs_redraw(),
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
