//! `crepuscular bench SCENE [--size WxH] [--frames N] [--shadow-mode exact|paper|compute]
//! [--evaluator gl16|gl8|taylor4] [--json]` (or `--all`): frame rate and per-stage timings of the GPU renderer — the paper's Tables 1
//! and 2.
//!
//! Each measured frame advances the scene's time by 1/30 s (so moving lights, casters and media
//! recompute their silhouettes as they would in an animation), after two warm-up frames that
//! are not counted. A frame's time is wall-clock, from the start of stage 1 on the CPU to the
//! GPU's completion (the renderer waits for its timestamps, so frames do not overlap). Stages:
//! 1 silhouettes and 2 shadow planes run on the CPU and are timed on the CPU clock; 3 scene, 4
//! Γ on lit surfaces and 5 shadow-plane contributions are summed GPU timestamp intervals of
//! their passes. A stage's share is its time over the sum of the five (so the shares sum to 1;
//! the frame time also holds uploads and synchronisation, which no stage owns).

use anyhow::{Context, bail};
use gpu::{ContextOptions, GpuContext, RenderOptions, Renderer, ShadowMode};
use serde::Serialize;

/// Arguments of `bench`.
#[derive(clap::Args)]
pub struct Args {
    /// A built-in scene name or a scene file; omit with `--all`.
    pub scene: Option<String>,
    /// Bench every built-in scene.
    #[arg(long)]
    pub all: bool,
    /// Image size WxH in pixels (default: 800x600, the paper's).
    #[arg(long, value_parser = crate::io::parse_size)]
    pub size: Option<(usize, usize)>,
    /// Measured frames per scene.
    #[arg(long, default_value_t = 30)]
    pub frames: u32,
    /// Shadow mode: exact (per-pixel lists), paper (sorted planes, stencil rule), compute
    /// (tile-binned planes, per-pixel walk) or march (shadow maps and a ray march).
    #[arg(long, default_value = "exact", value_parser = crate::io::parse_shadow_mode)]
    pub shadow_mode: ShadowMode,
    /// March mode's settings.
    #[command(flatten)]
    pub march: crate::render::MarchArgs,
    /// Γ evaluator of the GPU renderer: gl16, gl8 or taylor4 (the paper's).
    #[arg(long, default_value = "gl16", value_parser = crate::io::parse_gpu_evaluator)]
    pub evaluator: gpu::gamma::GpuMethod,
    /// Print JSON (one object, or an array with --all) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Start time of the animation, seconds.
    #[arg(long, default_value_t = 0.0)]
    pub time: f64,
    /// Compare every mode's error against the reference renderer and its frame time, at the
    /// frame of `--time`: paper, exact, compute, and march at each of `--compare-steps` ×
    /// `--compare-maps`; prints time at equal error and error at equal time (`--frames` timed
    /// frames per setting).
    #[arg(long)]
    pub compare: bool,
    /// With --compare: the reference image (.exr, the scene's size) instead of rendering one
    /// (one scene only).
    #[arg(long)]
    pub reference: Option<std::path::PathBuf>,
    /// With --compare: samples per light per media piece of the reference renderer, when it
    /// renders the reference (cached under the target folder).
    #[arg(long, default_value_t = 256)]
    pub reference_spp: u32,
    /// With --compare, one scene: also write a strip picture (PNG): crops of march 16, march 64,
    /// the exact method and the reference, with false-colour differences under them.
    #[arg(long)]
    pub strip: Option<std::path::PathBuf>,
    /// With --strip: the crop X,Y,W,H in pixels (default: the centre half of each side).
    #[arg(long, value_parser = crate::compare::parse_crop)]
    pub strip_crop: Option<crate::compare::Crop>,
    /// With --compare: march steps to try.
    #[arg(long, value_delimiter = ',', default_values_t = [8u32, 16, 32, 64, 128])]
    pub compare_steps: Vec<u32>,
    /// With --compare: shadow-map sides to try.
    #[arg(long, value_delimiter = ',', default_values_t = [512u32, 1024, 2048])]
    pub compare_maps: Vec<u32>,
}

/// One stage of the report.
#[derive(Serialize, Debug, Clone)]
pub struct StageReport {
    /// Stage name.
    pub name: String,
    /// Mean milliseconds per frame.
    pub ms: f64,
    /// Share of the sum of the stages.
    pub share: f64,
    /// "cpu" or "gpu".
    pub clock: String,
}

/// The report of one scene.
#[derive(Serialize, Debug, Clone)]
pub struct BenchReport {
    /// Scene name.
    pub scene: String,
    /// Frames per second, 1000 / frame_ms_mean.
    pub fps: f64,
    /// Mean frame time, ms.
    pub frame_ms_mean: f64,
    /// 95th percentile frame time (nearest rank), ms.
    pub frame_ms_p95: f64,
    /// The adapter, as wgpu names it.
    pub adapter: String,
    /// The five stages.
    pub stages: Vec<StageReport>,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Measured frames.
    pub frames: u32,
    /// `exact`, `paper`, `compute` or `march`.
    pub shadow_mode: String,
    /// March mode's steps per light, shadow-map side and taps per lookup (march mode only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub march: Option<MarchReport>,
    /// The Γ evaluator: `gl16`, `gl8` or `taylor4`.
    pub evaluator: String,
    /// Shadow planes of the last frame, all lights.
    pub shadow_planes: usize,
    /// Triangles drawn.
    pub triangles: usize,
    /// Every timed GPU pass: mean milliseconds per frame, summed over the lights.
    pub passes: Vec<PassReport>,
    /// Pixel-light walks with more crossings than the per-pixel cap (exact: 64 in the
    /// resolve; compute: 64 kept), over the measured frames.
    pub pixel_overflow: u64,
    /// Pixel-light walks whose shadow count went below 0, over the measured frames (compute
    /// mode: except those of `raster_edge_walks`).
    pub inconsistent_walks: u64,
    /// Compute mode: pixel-light walks whose count went below 0 at the shadow plane of a caster
    /// edge the ray passes within 1/16 pixel of, where the depth pre-pass's coverage decided
    /// whether it hits the caster; over the measured frames (0 in the other modes).
    pub raster_edge_walks: u64,
    /// Hardware-independent work of the first frame (rendered once more with the counters
    /// on, after the timed frames).
    pub work: WorkReport,
}

/// March mode's settings in a report.
#[derive(Serialize, Debug, Clone, Copy)]
pub struct MarchReport {
    /// Steps per light along each view ray.
    pub steps: u32,
    /// Shadow-map side, texels.
    pub map_size: u32,
    /// Shadow-map taps per lookup: 1 or 4 (2×2 PCF).
    pub taps: u32,
}

/// One GPU pass of the report.
#[derive(Serialize, Debug, Clone)]
pub struct PassReport {
    /// The pass's label.
    pub label: String,
    /// The paper's stage (3–5).
    pub stage: u32,
    /// Mean milliseconds per frame.
    pub ms: f64,
}

/// A per-pixel count: mean, 99th percentile, largest.
#[derive(Serialize, Debug, Clone, Copy)]
pub struct DistributionReport {
    /// Mean over the pixels.
    pub mean: f64,
    /// 99th percentile (nearest rank).
    pub p99: u32,
    /// Largest.
    pub max: u32,
}

impl From<gpu::Distribution> for DistributionReport {
    fn from(d: gpu::Distribution) -> Self {
        DistributionReport {
            mean: d.mean,
            p99: d.p99,
            max: d.max,
        }
    }
}

/// The `work` object: counts, not times, so they predict the cost on any GPU. Keys of
/// another mode are null.
#[derive(Serialize, Debug, Clone)]
pub struct WorkReport {
    /// Flip surfaces (shadow planes and front caps of undrawn casters), all lights.
    pub flip_surfaces: usize,
    /// Γ evaluations per pixel.
    pub gamma_per_pixel: Option<DistributionReport>,
    /// Compute: (tile, surface) pairs of the binning.
    pub tile_plane_pairs: Option<u64>,
    /// Compute: surfaces tested per pixel.
    pub planes_tested_per_pixel: Option<DistributionReport>,
    /// Compute: crossings in front of the visible point per pixel.
    pub crossings_per_pixel: Option<DistributionReport>,
    /// Compute: pixel-light walks over the per-pixel cap.
    pub overflowed_pixels: Option<u32>,
    /// Exact and paper: shadow-plane fragments per pixel.
    pub plane_fragments_per_pixel: Option<DistributionReport>,
    /// Exact: resolve list lengths per pixel.
    pub resolve_list: Option<DistributionReport>,
    /// March: samples taken per pixel, all lights.
    pub march_samples_per_pixel: Option<DistributionReport>,
    /// March: shadow-map lookups per pixel (one tap or one 2 × 2 PCF tap each).
    pub shadow_map_lookups_per_pixel: Option<DistributionReport>,
    /// March: shadow-map layers drawn.
    pub shadow_map_layers: Option<u32>,
    /// March: caster triangles drawn into the shadow maps, over all layers.
    pub shadow_map_triangles: Option<u64>,
    /// March: depth texels of the shadow maps.
    pub shadow_map_texels: Option<u64>,
}

impl WorkReport {
    fn of(w: Option<&gpu::WorkCounters>, flip_surfaces: usize) -> WorkReport {
        WorkReport {
            flip_surfaces: w.map_or(flip_surfaces, |w| w.flip_surfaces),
            gamma_per_pixel: w.map(|w| w.gamma_per_pixel.into()),
            tile_plane_pairs: w.and_then(|w| w.tile_pairs),
            planes_tested_per_pixel: w.and_then(|w| w.tested_per_pixel.map(Into::into)),
            crossings_per_pixel: w.and_then(|w| w.crossings_per_pixel.map(Into::into)),
            overflowed_pixels: w.and_then(|w| w.overflowed_pixels),
            plane_fragments_per_pixel: w.and_then(|w| w.fragments_per_pixel.map(Into::into)),
            resolve_list: w.and_then(|w| w.resolve_list.map(Into::into)),
            march_samples_per_pixel: w.and_then(|w| w.samples_per_pixel.map(Into::into)),
            shadow_map_lookups_per_pixel: w.and_then(|w| w.map_lookups_per_pixel.map(Into::into)),
            shadow_map_layers: w.and_then(|w| w.shadow_maps.map(|m| m.layers)),
            shadow_map_triangles: w.and_then(|w| w.shadow_maps.map(|m| m.triangles)),
            shadow_map_texels: w.and_then(|w| w.shadow_maps.map(|m| m.texels)),
        }
    }
}

/// What to measure.
#[derive(Clone, Copy, Debug)]
pub struct BenchConfig {
    /// Image size, pixels.
    pub size: (u32, u32),
    /// Measured frames (after two warm-up frames).
    pub frames: u32,
    /// Stage-5 mode.
    pub mode: ShadowMode,
    /// Γ evaluator.
    pub method: gpu::gamma::GpuMethod,
    /// March mode's settings.
    pub march: gpu::MarchOptions,
    /// Time of the first frame, seconds.
    pub start: f64,
}

/// Benches one scene (already loaded) on an open context.
pub fn bench_scene(
    context: &GpuContext,
    renderer: &mut Renderer,
    name: &str,
    scene: &scene::Scene,
    config: BenchConfig,
) -> anyhow::Result<BenchReport> {
    let BenchConfig {
        size: (width, height),
        frames,
        mode,
        method,
        march,
        start,
    } = config;
    let options = RenderOptions {
        shadow_mode: mode,
        method,
        march,
        ..RenderOptions::default()
    };
    let dt = 1.0 / 30.0;
    let mut times = Vec::with_capacity(frames as usize);
    let mut stage_sums = [0.0f64; 5];
    let mut stage_clock = ["cpu"; 5];
    let mut have_gpu_stages = true;
    let mut planes = 0;
    let mut triangles = 0;
    let mut passes: Vec<PassReport> = Vec::new();
    let (mut pixel_overflow, mut inconsistent_walks, mut raster_edge_walks) = (0u64, 0u64, 0u64);
    for i in 0..frames + 2 {
        let t = start + f64::from(i) * dt;
        let frame = scene.frame(t);
        triangles = frame.triangle_count();
        let stats = renderer
            .render_frame(context, &frame, width, height, &options)
            .with_context(|| format!("rendering {name} at t = {t:.3} s"))?;
        if i < 2 {
            continue;
        }
        times.push(stats.frame_ms);
        planes = stats.shadow_planes;
        pixel_overflow += u64::from(stats.pixel_overflow);
        inconsistent_walks += u64::from(stats.inconsistent_walks);
        raster_edge_walks += u64::from(stats.raster_edge_walks);
        for p in &stats.pass_times {
            match passes.iter_mut().find(|q| q.label == p.label) {
                Some(q) => q.ms += p.ms,
                None => passes.push(PassReport {
                    label: p.label.to_string(),
                    stage: p.stage,
                    ms: p.ms,
                }),
            }
        }
        if stats.stages.len() < 5 {
            have_gpu_stages = false;
        }
        for s in &stats.stages {
            let k = s.stage as usize - 1;
            stage_sums[k] += s.ms;
            stage_clock[k] = s.clock;
        }
    }
    if !have_gpu_stages {
        bail!(
            "adapter '{}' has no timestamp queries inside encoders, so stages 3-5 cannot be timed",
            context.adapter_description()
        );
    }
    let n = f64::from(frames.max(1));
    for p in &mut passes {
        p.ms /= n;
    }
    // The work counters of the first measured frame's time, on a frame of its own.
    let counted = RenderOptions {
        work: true,
        ..options
    };
    let first = start + 2.0 * dt;
    let stats = renderer
        .render_frame(context, &scene.frame(first), width, height, &counted)
        .with_context(|| format!("counting the work of {name} at t = {first:.3} s"))?;
    let work = WorkReport::of(stats.work.as_ref(), stats.flip_surfaces);
    let mean = times.iter().sum::<f64>() / n;
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    let rank = ((0.95 * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    let p95 = sorted[rank - 1];
    let total: f64 = stage_sums.iter().sum();
    let names = [
        "silhouettes",
        "shadow planes",
        "scene",
        "lit surfaces",
        "shadow-plane contributions",
    ];
    let stages = (0..5)
        .map(|k| StageReport {
            name: names[k].to_string(),
            ms: stage_sums[k] / n,
            share: if total > 0.0 {
                stage_sums[k] / total
            } else {
                0.2
            },
            clock: stage_clock[k].to_string(),
        })
        .collect();
    Ok(BenchReport {
        scene: name.to_string(),
        fps: 1000.0 / mean,
        frame_ms_mean: mean,
        frame_ms_p95: p95,
        adapter: context.adapter_description(),
        stages,
        width,
        height,
        frames,
        shadow_mode: mode.name().to_string(),
        march: (mode == ShadowMode::March).then_some(MarchReport {
            steps: march.steps,
            map_size: march.map_size,
            taps: if march.pcf { 4 } else { 1 },
        }),
        evaluator: method.name().to_string(),
        shadow_planes: planes,
        triangles,
        passes,
        pixel_overflow,
        inconsistent_walks,
        raster_edge_walks,
        work,
    })
}

fn print_table(r: &BenchReport) {
    out!(
        "{}: {:.2} fps, frame {:.2} ms mean, {:.2} ms p95 ({}x{}, {} frames, {} mode, {}, \
         {} triangles, {} shadow planes) on {}",
        r.scene,
        r.fps,
        r.frame_ms_mean,
        r.frame_ms_p95,
        r.width,
        r.height,
        r.frames,
        r.shadow_mode,
        r.evaluator,
        r.triangles,
        r.shadow_planes,
        r.adapter
    );
    for (i, s) in r.stages.iter().enumerate() {
        out!(
            "  stage {} {:<28} {:>9.3} ms {:>6.1}%  ({} clock)",
            i + 1,
            s.name,
            s.ms,
            100.0 * s.share,
            s.clock
        );
        for p in r.passes.iter().filter(|p| p.stage as usize == i + 1) {
            out!("      {:<32} {:>9.3} ms", p.label, p.ms);
        }
    }
    let w = &r.work;
    let dist = |d: &Option<DistributionReport>| {
        d.map_or("-".to_string(), |d| {
            format!("{:.2} mean / {} p99 / {} max", d.mean, d.p99, d.max)
        })
    };
    out!(
        "  work: {} flip surfaces, Γ per pixel {}",
        w.flip_surfaces,
        dist(&w.gamma_per_pixel)
    );
    if let Some(pairs) = w.tile_plane_pairs {
        out!(
            "        {pairs} tile-plane pairs, planes tested per pixel {}, crossings per pixel \
             {}, {} overflowed",
            dist(&w.planes_tested_per_pixel),
            dist(&w.crossings_per_pixel),
            w.overflowed_pixels.unwrap_or(0)
        );
    }
    if w.plane_fragments_per_pixel.is_some() || w.resolve_list.is_some() {
        out!(
            "        plane fragments per pixel {}, resolve list {}",
            dist(&w.plane_fragments_per_pixel),
            dist(&w.resolve_list)
        );
    }
    if w.march_samples_per_pixel.is_some() {
        out!(
            "        march samples per pixel {}, shadow-map lookups per pixel {}; shadow maps: \
             layers {}, texels {}, caster triangles drawn {}",
            dist(&w.march_samples_per_pixel),
            dist(&w.shadow_map_lookups_per_pixel),
            w.shadow_map_layers.unwrap_or(0),
            w.shadow_map_texels.unwrap_or(0),
            w.shadow_map_triangles.unwrap_or(0)
        );
    }
    out!(
        "  walks: {} overflowed, {} inconsistent, {} at raster edges (over the measured frames)",
        r.pixel_overflow,
        r.inconsistent_walks,
        r.raster_edge_walks
    );
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let (mode, method) = (args.shadow_mode, args.evaluator);
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    if !args.time.is_finite() {
        bail!("--time {} is not a finite number of seconds", args.time);
    }
    let names: Vec<String> = match (&args.scene, args.all) {
        (Some(_), true) => bail!("give a scene or --all, not both"),
        (None, false) => bail!("give a scene (see `crepuscular scenes`) or --all"),
        (Some(s), false) => vec![s.clone()],
        (None, true) => scene::builtin::names()
            .iter()
            .map(|s| s.to_string())
            .collect(),
    };
    let (w, h) = args.size.unwrap_or((800, 600));
    if (args.reference.is_some() || args.strip.is_some()) && !args.compare {
        bail!("--reference and --strip are options of --compare");
    }
    if args.strip.is_some() && names.len() > 1 {
        bail!("--strip draws one scene: use it with one scene, not --all");
    }
    if let Some(path) = &args.strip {
        crate::io::require_format(path, cpu::image::FileFormat::Png, "--strip")?;
    }
    if args.compare && args.reference.is_some() && names.len() > 1 {
        bail!("--reference gives one scene's reference: use it with one scene, not --all");
    }
    let context = GpuContext::new(&ContextOptions::default())
        .context("`bench` measures the GPU renderer and needs a GPU adapter")?;
    let mut renderer = Renderer::new(&context);
    if args.compare {
        return run_compare(
            &args,
            &names,
            (w as u32, h as u32),
            method,
            &context,
            &mut renderer,
        );
    }
    let mut reports = Vec::new();
    for name in &names {
        let scene = scene::load_with(name, crate::limits())
            .with_context(|| format!("cannot load scene '{name}'"))?;
        let config = BenchConfig {
            size: (w as u32, h as u32),
            frames: args.frames,
            mode,
            method,
            march: args.march.options()?,
            start: args.time,
        };
        let report = bench_scene(&context, &mut renderer, &scene.name, &scene, config)?;
        if !args.json {
            print_table(&report);
        }
        reports.push(report);
    }
    for note in renderer.notes() {
        eprintln!("note: {note}");
    }
    if args.json {
        print_json(&reports, args.all)?;
    }
    Ok(())
}

/// Prints the reports as JSON: an array with `--all`, else the one scene's object.
fn print_json<T: serde::Serialize>(reports: &[T], all: bool) -> anyhow::Result<()> {
    let text = if all {
        serde_json::to_string_pretty(reports)?
    } else {
        serde_json::to_string_pretty(&reports[0])?
    };
    out!("{text}");
    Ok(())
}

/// `bench --compare`: one comparison per scene.
fn run_compare(
    args: &Args,
    names: &[String],
    size: (u32, u32),
    method: gpu::gamma::GpuMethod,
    context: &GpuContext,
    renderer: &mut Renderer,
) -> anyhow::Result<()> {
    let march = args.march.options()?;
    for &steps in &args.compare_steps {
        if steps == 0 || steps > gpu::march::MAX_STEPS {
            bail!(
                "--compare-steps {steps}: must be between 1 and {}",
                gpu::march::MAX_STEPS
            );
        }
    }
    for &m in &args.compare_maps {
        if m < gpu::march::MIN_MAP_SIZE {
            bail!(
                "--compare-maps {m}: must be at least {}",
                gpu::march::MIN_MAP_SIZE
            );
        }
    }
    if args.compare_steps.is_empty() || args.compare_maps.is_empty() {
        bail!("--compare-steps and --compare-maps need at least one value each");
    }
    if args.reference_spp == 0 || args.reference_spp > 1 << 20 {
        bail!(
            "--reference-spp {} must be between 1 and 1048576",
            args.reference_spp
        );
    }
    let config = crate::compare::CompareConfig {
        size,
        frames: args.frames,
        method,
        time: args.time,
        steps: args.compare_steps.clone(),
        maps: args.compare_maps.clone(),
        pcf: march.pcf,
    };
    let mut reports = Vec::new();
    for name in names {
        let scene = scene::load_with(name, crate::limits())
            .with_context(|| format!("cannot load scene '{name}'"))?;
        let frame = scene.frame(args.time);
        let (reference, source, noise) = match &args.reference {
            Some(path) => {
                let image = cpu::Image::read(path)
                    .with_context(|| format!("cannot read the reference {}", path.display()))?;
                (image, path.display().to_string(), None)
            }
            None => crate::compare::reference_image(
                &scene.name,
                &frame,
                size,
                args.time,
                args.reference_spp,
            )?,
        };
        let report = crate::compare::compare_scene(
            context,
            renderer,
            &scene.name,
            &frame,
            &config,
            &reference,
            source,
            noise,
        )?;
        if !args.json {
            crate::compare::print_table(&report);
        }
        if let Some(path) = &args.strip {
            crate::compare::write_strip(
                path,
                context,
                renderer,
                &frame,
                &config,
                &report,
                &reference,
                args.strip_crop,
            )?;
        }
        reports.push(report);
    }
    if args.json {
        print_json(&reports, args.all)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_an_adapter_render_falls_back_to_the_cpu_renderer() {
        // A backend set with no adapters: the same path as a machine without a GPU.
        let options = ContextOptions {
            backends: gpu::wgpu::Backends::empty(),
            ..ContextOptions::default()
        };
        assert!(crate::render::open_gpu_or_fallback(&options).is_none());
        let err = GpuContext::new(&options).unwrap_err();
        assert!(err.to_string().contains("no GPU adapter"), "{err}");
    }

    #[test]
    fn report_has_the_issue_fields_and_shares_sum_to_one() {
        let Some(context) = gpu::test_context() else {
            return;
        };
        let mut renderer = Renderer::new(&context);
        let scene = scene::builtin::load("stacked-planes").unwrap();
        let config = BenchConfig {
            size: (64, 48),
            frames: 2,
            mode: ShadowMode::Exact,
            method: gpu::gamma::GpuMethod::Gl16,
            march: gpu::MarchOptions::default(),
            start: 0.0,
        };
        let r = bench_scene(&context, &mut renderer, "stacked-planes", &scene, config).unwrap();
        assert!(r.fps > 0.0 && r.frame_ms_p95 >= r.frame_ms_mean * 0.5);
        assert_eq!(r.stages.len(), 5);
        let sum: f64 = r.stages.iter().map(|s| s.share).sum();
        // Shares are quotients of the same sum; only f64 rounding separates their sum from 1.
        assert!((sum - 1.0).abs() < 1e-9, "{sum}");
        let json: serde_json::Value = serde_json::to_value(&r).unwrap();
        for key in ["fps", "frame_ms_mean", "frame_ms_p95", "adapter", "stages"] {
            assert!(json.get(key).is_some(), "missing {key}");
        }
        for s in json["stages"].as_array().unwrap() {
            for key in ["name", "ms", "share"] {
                assert!(s.get(key).is_some(), "stage missing {key}");
            }
        }
    }
}
