//! `crepuscular render SCENE -o OUT`: renders one frame of a scene (a built-in name or a scene
//! file) with the GPU renderer (default when a hardware GPU adapter exists; without one, or when
//! the only adapter is a software rasterizer such as lavapipe, `render` uses the analytic CPU
//! renderer and says so), the analytic CPU renderer, or the reference renderer.
//!
//! `OUT.png` is tone-mapped with the scene's exposure and operator (sRGB, 8 bit); `OUT.exr` is
//! linear HDR radiance (32-bit float).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::bail;
use cpu::{AnalyticOptions, BoundedModel, Image, LitIntegration, ReferenceOptions, World};

use crate::io::{
    gpu_method_of, image_size, load_frame, parse_evaluator, parse_shadow_mode, parse_size,
    write_image,
};

/// Which renderer draws the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Renderer {
    /// The analytic CPU renderer: the paper's method, exact per pixel.
    Cpu,
    /// The wgpu real-time renderer.
    Gpu,
    /// The ground-truth reference renderer (slow).
    Reference,
}

/// How lit sub-segments are integrated (analytic renderer).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Lit {
    /// Γ over each lit sub-segment directly.
    Direct,
    /// The paper's sum of differences.
    Differences,
}

/// Bounded media light paths (analytic renderer).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Bounded {
    /// Exact in-medium path at every node.
    Exact,
    /// The paper's constant R.
    ConstantR,
}

/// March mode's settings (`--shadow-mode march`), shared by `render`, `animate`, `bench` and
/// `view`.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct MarchArgs {
    /// Steps per light along each view ray (march mode).
    #[arg(long, default_value_t = gpu::MarchOptions::default().steps)]
    pub march_steps: u32,
    /// Side of each shadow map in texels (march mode; a point light has six).
    #[arg(long, default_value_t = gpu::MarchOptions::default().map_size)]
    pub shadow_map_size: u32,
    /// Shadow-map taps per lookup (march mode): 1 (nearest) or 4 (2x2 bilinear PCF).
    #[arg(long, default_value_t = 4)]
    pub march_taps: u32,
}

impl MarchArgs {
    /// The renderer's options; the device checks the map size against its limits.
    pub fn options(&self) -> anyhow::Result<gpu::MarchOptions> {
        if self.march_steps == 0 || self.march_steps > gpu::march::MAX_STEPS {
            bail!(
                "--march-steps {}: must be between 1 and {}",
                self.march_steps,
                gpu::march::MAX_STEPS
            );
        }
        if self.march_taps != 1 && self.march_taps != 4 {
            bail!(
                "--march-taps {}: must be 1 (one nearest tap) or 4 (2x2 PCF)",
                self.march_taps
            );
        }
        if self.shadow_map_size < gpu::march::MIN_MAP_SIZE {
            bail!(
                "--shadow-map-size {}: must be at least {} texels",
                self.shadow_map_size,
                gpu::march::MIN_MAP_SIZE
            );
        }
        Ok(gpu::MarchOptions {
            steps: self.march_steps,
            map_size: self.shadow_map_size,
            pcf: self.march_taps == 4,
        })
    }
}

/// How frames are drawn: the renderer and its options, shared by `render` and `animate`.
#[derive(clap::Args, Clone, Debug)]
pub struct Settings {
    /// Renderer (default: gpu when a hardware GPU adapter exists; cpu when there is none or the
    /// only one is a software rasterizer such as lavapipe).
    #[arg(long, value_enum)]
    pub renderer: Option<Renderer>,
    /// Shadow mode of the gpu renderer: exact (per-pixel lists), paper (the paper's sorted
    /// planes and stencil rule), compute (tile-binned planes and a per-pixel walk in compute
    /// shaders) or march (the engines' baseline: shadow maps and a ray march).
    #[arg(long, default_value = "exact", value_parser = parse_shadow_mode)]
    pub shadow_mode: gpu::ShadowMode,
    /// March mode's settings.
    #[command(flatten)]
    pub march: MarchArgs,
    /// Image size WxH in pixels (default: the scene's resolution).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(usize, usize)>,
    /// In-scattering evaluator: taylor4, gl8, gl16, gl8-f32, gl16-f32, exact, quadrature.
    #[arg(long, default_value = "gl16", value_parser = parse_evaluator)]
    pub evaluator: scatter::Method,
    /// Lit sub-segment integration (cpu renderer) [default: direct].
    #[arg(long, value_enum)]
    pub lit: Option<Lit>,
    /// Light paths in bounded media (cpu renderer) [default: exact].
    #[arg(long, value_enum)]
    pub bounded: Option<Bounded>,
    /// Samples per light per media piece of each ray (reference renderer) [default: 256].
    #[arg(long)]
    pub spp: Option<u32>,
    /// Screen tile size (pixels) for binning shadow planes (cpu renderer) [default: 16].
    #[arg(long)]
    pub tile: Option<usize>,
}

/// `--spp` when not given.
const DEFAULT_SPP: u32 = 256;
/// `--tile` when not given.
const DEFAULT_TILE: usize = 16;

impl Settings {
    /// The evaluator and the shadow mode, after checking the march options, `--tile` and
    /// `--spp`: the checks that need no scene, done before one is loaded.
    pub fn check(&self) -> anyhow::Result<(scatter::Method, gpu::ShadowMode)> {
        let (method, shadow_mode) = (self.evaluator, self.shadow_mode);
        self.march.options()?;
        if self.tile == Some(0) {
            bail!("--tile 0: the screen tile size must be at least 1 pixel");
        }
        if let Some(spp) = self.spp
            && (spp == 0 || spp > 1 << 20)
        {
            bail!("--spp {spp} must be between 1 and 1048576");
        }
        Ok((method, shadow_mode))
    }
}

/// Arguments of `render`.
#[derive(clap::Args)]
pub struct Args {
    /// A built-in scene name (see `crepuscular scenes`) or a scene file (.toml, .gltf, .glb).
    pub scene: String,
    /// Output image: .png (tone-mapped) or .exr (linear HDR).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Time of the frame, seconds.
    #[arg(long, default_value_t = 0.0)]
    pub time: f64,
    #[command(flatten)]
    pub settings: Settings,
    /// Print the time spent preparing and rendering.
    #[arg(long)]
    pub timings: bool,
}

/// Opens the GPU, or says on stderr why not and that the analytic CPU renderer is used instead.
pub fn open_gpu_or_fallback(options: &gpu::ContextOptions) -> Option<gpu::GpuContext> {
    match gpu::GpuContext::new(options) {
        Ok(context) => Some(context),
        Err(err) => {
            eprintln!("note: {err}");
            eprintln!("note: falling back to the analytic CPU renderer (--renderer cpu)");
            None
        }
    }
}

/// What `render`, `animate` and `view` say when the only GPU adapter is a software rasterizer
/// and they draw with the analytic CPU renderer instead.
pub fn software_adapter_note(adapter: &str) -> String {
    format!(
        "the only GPU adapter, {adapter}, is a software rasterizer: drawing with the analytic \
         CPU renderer, which is faster here (--renderer gpu uses the adapter anyway)"
    )
}

/// The renderer a [`Settings`] chose, opened once and kept for any number of frames (the GPU
/// renderer keeps its pipelines, buffers and silhouette cache from frame to frame).
pub struct FrameRenderer {
    drawer: Drawer,
    /// Print per-frame details: the reference's progress bar and noise, `--timings`.
    pub verbose: bool,
    /// Print each frame's preparation and render times.
    pub timings: bool,
    /// Where notes go while a progress bar is shown (`animate`), so that they do not tear it.
    pub bar: Option<indicatif::ProgressBar>,
    printed: std::collections::HashSet<String>,
    /// Milliseconds spent opening the renderer (for the GPU: device and pipelines).
    open_ms: f64,
}

enum Drawer {
    Gpu {
        context: Box<gpu::GpuContext>,
        renderer: Box<gpu::Renderer>,
        options: gpu::RenderOptions,
    },
    Cpu(AnalyticOptions),
    Reference(ReferenceOptions),
}

impl Drawer {
    fn name(&self) -> &'static str {
        match self {
            Drawer::Gpu { .. } => "the gpu renderer",
            Drawer::Cpu(_) => "the analytic CPU renderer",
            Drawer::Reference(_) => "the reference renderer",
        }
    }
}

impl FrameRenderer {
    /// Parses the evaluator and shadow mode, picks the renderer (with the fallbacks `render`
    /// documents, said on stderr) and opens the GPU if it is the one.
    pub fn open(settings: &Settings) -> anyhow::Result<FrameRenderer> {
        let t_open = Instant::now();
        let (method, shadow_mode) = settings.check()?;
        let gpu_method = gpu_method_of(method);
        let cpu = || {
            Drawer::Cpu(AnalyticOptions {
                method,
                lit: match settings.lit.unwrap_or(Lit::Direct) {
                    Lit::Direct => LitIntegration::Direct,
                    Lit::Differences => LitIntegration::Differences,
                },
                bounded: match settings.bounded.unwrap_or(Bounded::Exact) {
                    Bounded::Exact => BoundedModel::Exact,
                    Bounded::ConstantR => BoundedModel::ConstantR,
                },
                tile: settings.tile.unwrap_or(DEFAULT_TILE),
            })
        };
        let drawer = match settings.renderer {
            Some(Renderer::Cpu) => cpu(),
            Some(Renderer::Reference) => Drawer::Reference(ReferenceOptions {
                spp: settings.spp.unwrap_or(DEFAULT_SPP),
                seed: 0,
            }),
            Some(Renderer::Gpu) if gpu_method.is_none() => bail!(
                "the gpu renderer evaluates Γ with gl16, gl8 or taylor4, not {method}; use \
                 --renderer cpu for other evaluators"
            ),
            None if gpu_method.is_none() => {
                eprintln!(
                    "note: the gpu renderer has no {method} evaluator (gl16, gl8, taylor4); \
                     using the analytic CPU renderer"
                );
                cpu()
            }
            Some(Renderer::Gpu) | None => {
                match open_gpu_or_fallback(&gpu::ContextOptions::default()) {
                    // The best adapter is a software rasterizer (lavapipe, llvmpipe,
                    // SwiftShader): the analytic CPU renderer draws the built-in scenes 3 to 21
                    // times faster here (README), and it compiles no shaders.
                    Some(context)
                        if settings.renderer.is_none()
                            && context.info.device_type == gpu::wgpu::DeviceType::Cpu =>
                    {
                        eprintln!("note: {}", software_adapter_note(&context.info.name));
                        cpu()
                    }
                    Some(context) => Drawer::Gpu {
                        renderer: Box::new(gpu::Renderer::new(&context)),
                        context: Box::new(context),
                        options: gpu::RenderOptions {
                            shadow_mode,
                            method: gpu_method.expect("checked above"),
                            march: settings.march.options()?,
                            ..Default::default()
                        },
                    },
                    None => cpu(),
                }
            }
        };
        // Options of one renderer, given when another draws.
        let (on_cpu, on_reference) = (
            matches!(drawer, Drawer::Cpu(_)),
            matches!(drawer, Drawer::Reference(_)),
        );
        let unused: Vec<&str> = [
            ("--lit", settings.lit.is_some() && !on_cpu),
            ("--bounded", settings.bounded.is_some() && !on_cpu),
            ("--tile", settings.tile.is_some() && !on_cpu),
            ("--spp", settings.spp.is_some() && !on_reference),
        ]
        .into_iter()
        .filter_map(|(name, unused)| unused.then_some(name))
        .collect();
        if !unused.is_empty() {
            eprintln!("note: {} does not use {}", drawer.name(), unused.join(", "));
        }
        Ok(FrameRenderer {
            drawer,
            verbose: false,
            timings: false,
            bar: None,
            printed: Default::default(),
            open_ms: t_open.elapsed().as_secs_f64() * 1e3,
        })
    }

    /// Which renderer this is, for the closing message.
    pub fn describe(&self) -> String {
        match &self.drawer {
            Drawer::Gpu {
                context, options, ..
            } => format!(
                "{} ({}, shadow mode {})",
                self.drawer.name(),
                context.adapter_description(),
                options.shadow_mode.name()
            ),
            _ => self.drawer.name().to_string(),
        }
    }

    /// Draws `frame` at `w` × `h` and returns its linear radiance.
    pub fn draw(&mut self, frame: &scene::Frame, w: usize, h: usize) -> anyhow::Result<Image> {
        let FrameRenderer {
            drawer,
            verbose,
            timings,
            bar,
            printed,
            open_ms,
        } = self;
        // A single frame's long CPU render shows a bar (a sequence has its own).
        let show_progress = *verbose && bar.is_none();
        // Each note once, however many frames raise it.
        let mut say = |key: &str, note: String| {
            if printed.insert(key.to_string()) {
                let line = format!("note: {note}");
                match bar {
                    Some(bar) => bar.println(line),
                    None => eprintln!("{line}"),
                }
            }
        };
        let image = match drawer {
            Drawer::Gpu {
                context,
                renderer,
                options,
            } => {
                let t0 = Instant::now();
                let (rgb, stats) = renderer.render(context, frame, w as u32, h as u32, options)?;
                for note in renderer.notes() {
                    say(note, note.clone());
                }
                if stats.pixel_overflow > 0 {
                    say(
                        "pixel overflow",
                        format!(
                            "{} pixels had more shadow-plane crossings than the {} holds",
                            stats.pixel_overflow,
                            if options.shadow_mode == gpu::ShadowMode::Compute {
                                "walk (64)"
                            } else {
                                "resolve"
                            }
                        ),
                    );
                }
                if stats.inconsistent_walks > 0 && options.shadow_mode == gpu::ShadowMode::Compute {
                    say(
                        "inconsistent walks",
                        format!(
                            "{} pixel-light walks had their shadow count go below 0 (their \
                             crossings and start count disagree; the count was clamped)",
                            stats.inconsistent_walks
                        ),
                    );
                }
                if *timings {
                    eprintln!(
                        "gpu ({}), {} mode: {:.1} ms for the frame ({:.1} ms before it to open \
                         the device and create the pipelines), {} shadow planes, {}x{}, {} \
                         inconsistent walks, {} at raster edges",
                        context.adapter_description(),
                        options.shadow_mode.name(),
                        t0.elapsed().as_secs_f64() * 1e3,
                        open_ms,
                        stats.shadow_planes,
                        w,
                        h,
                        stats.inconsistent_walks,
                        stats.raster_edge_walks
                    );
                    for s in &stats.stages {
                        eprintln!(
                            "  stage {} {}: {:.3} ms ({} clock)",
                            s.stage, s.name, s.ms, s.clock
                        );
                    }
                }
                Image::from_pixels(w, h, rgb)?
            }
            Drawer::Cpu(options) => {
                let t0 = Instant::now();
                let world = World::try_new(frame).map_err(anyhow::Error::msg)?;
                let t1 = Instant::now();
                for note in &world.notes {
                    say(note, note.clone());
                }
                // A long render shows its progress, as `reference` does (a 20000² frame once
                // ran for minutes with no output at all). Frames of a sequence do not: animate
                // has its own bar.
                let (image, stats) = if show_progress && w * h >= 1 << 22 {
                    let bar = indicatif::ProgressBar::new(h as u64);
                    bar.set_style(indicatif::ProgressStyle::with_template(
                        "{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} rows, ETA {eta}",
                    )?);
                    bar.set_message(format!("analytic {w}x{h}"));
                    let out = cpu::analytic::render_with_progress(&world, w, h, options, &|n| {
                        bar.set_position(n as u64)
                    });
                    bar.finish_and_clear();
                    out
                } else {
                    cpu::analytic::render(&world, w, h, options)
                };
                let t2 = Instant::now();
                if let Some(note) = stats.note() {
                    say(&note, note.clone());
                }
                if *timings {
                    eprintln!(
                        "prepare {:.1} ms (BVHs, casters), render {:.1} ms ({} shadow planes and \
                         caps, {} tile entries), {}x{}, {} threads",
                        (t1 - t0).as_secs_f64() * 1e3,
                        (t2 - t1).as_secs_f64() * 1e3,
                        stats.flip_surfaces,
                        stats.bin_entries,
                        w,
                        h,
                        rayon::current_num_threads()
                    );
                }
                image
            }
            Drawer::Reference(options) => {
                let world = World::try_new(frame).map_err(anyhow::Error::msg)?;
                // Before the render, which may take long.
                for note in &world.notes {
                    say(note, note.clone());
                }
                if *verbose {
                    let out = crate::reference::render_with_progress(&world, w, h, options)?;
                    eprintln!(
                        "estimated relative RMSE (noise) {:.3e} at {} spp",
                        out.relative_noise, out.spp
                    );
                    out.image
                } else {
                    cpu::reference::render(&world, w, h, options, &|_| {}).image
                }
            }
        };
        Ok(image)
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    // Check the output name and the options before any work.
    cpu::image::FileFormat::from_path(&args.output)?;
    args.settings.check()?;
    let (_, frame) = load_frame(&args.scene, args.time)?;
    let (w, h) = image_size(args.settings.size, &frame)?;
    let mut renderer = FrameRenderer::open(&args.settings)?;
    renderer.verbose = true;
    renderer.timings = args.timings;
    let image = renderer.draw(&frame, w, h)?;
    write_image(&args.output, &image, &frame.tone_mapping)?;
    eprintln!(
        "wrote {} ({w}x{h}) with {}",
        args.output.display(),
        renderer.describe()
    );
    Ok(())
}
