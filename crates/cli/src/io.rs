//! What the subcommands share to read their options, scenes and images: image sizes, shadow
//! modes and evaluators (the same parsers in `render`, `animate`, `bench` and `view`), scenes
//! by name or path, image files by extension.

use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, bail};
use cpu::Image;

/// Set once a write to stdout has failed: nothing more is printed.
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

/// Writes one line to stdout, as `println!` does, except that a failed write does not panic. A
/// closed stdout (`crepuscular diff a.exr b.exr | head -3`, whose reader has gone) is the end of
/// the output: the command goes on with its work, the files it writes included, and prints
/// nothing more. Any other write error is reported once on stderr, with the same effect.
pub fn print_line(args: std::fmt::Arguments<'_>) {
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut stdout = std::io::stdout().lock();
    if let Err(e) = stdout
        .write_fmt(args)
        .and_then(|()| stdout.write_all(b"\n"))
    {
        STDOUT_CLOSED.store(true, Ordering::Relaxed);
        if !is_closed_stdout(&e) {
            eprintln!("error: writing stdout: {e}; printing nothing more");
        }
    }
}

/// Whether a write error is a closed stdout: the reader of a pipe has gone, which ends the output
/// rather than the command (see [`print_line`]).
pub fn is_closed_stdout(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::BrokenPipe
}

/// Parses "WxH".
pub fn parse_size(s: &str) -> Result<(usize, usize), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size '{s}' is not WxH (e.g. 800x600)"))?;
    let w: usize = w
        .trim()
        .parse()
        .map_err(|_| format!("width '{w}' is not a number"))?;
    let h: usize = h
        .trim()
        .parse()
        .map_err(|_| format!("height '{h}' is not a number"))?;
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!("size {w}x{h} must be between 1x1 and 16384x16384"));
    }
    Ok((w, h))
}

/// Loads a scene by name or path and evaluates the frame at `time`.
pub fn load_frame(scene_arg: &str, time: f64) -> anyhow::Result<(scene::Scene, scene::Frame)> {
    if !time.is_finite() {
        bail!("--time {time} is not a finite number of seconds");
    }
    let s = load_scene(scene_arg)?;
    let frame = s.frame(time);
    Ok((s, frame))
}

/// Loads a scene by built-in name or path, saying which on failure.
pub fn load_scene(scene_arg: &str) -> anyhow::Result<scene::Scene> {
    scene::load_with(scene_arg, crate::limits())
        .with_context(|| format!("cannot load scene '{scene_arg}'"))
}

/// The image size: `--size` or the scene camera's resolution, within the image budget.
pub fn image_size(
    size: Option<(usize, usize)>,
    frame: &scene::Frame,
) -> anyhow::Result<(usize, usize)> {
    let (w, h) = size.unwrap_or_else(|| {
        let [w, h] = frame.camera.resolution();
        (w as usize, h as usize)
    });
    crate::limits()
        .check_image(w as u64, h as u64)
        .with_context(|| format!("image size {w}x{h}"))?;
    Ok((w, h))
}

/// Writes an image: PNG tone-mapped with `tm`, EXR linear.
pub fn write_image(path: &Path, image: &Image, tm: &scene::ToneMapping) -> anyhow::Result<()> {
    match cpu::image::FileFormat::from_path(path)? {
        cpu::image::FileFormat::Exr => image.write_exr(path)?,
        cpu::image::FileFormat::Png => {
            let bytes = image.to_rgb8(|p| tm.encode_u8(p));
            cpu::image::write_png_srgb8(path, image.width, image.height, &bytes)?;
        }
    }
    Ok(())
}

/// Checks that `path`, given to `option`, names a file of `format` (by its extension), before
/// any work is done.
pub fn require_format(
    path: &Path,
    format: cpu::image::FileFormat,
    option: &str,
) -> anyhow::Result<()> {
    let found = cpu::image::FileFormat::from_path(path)?;
    if found != format {
        let ext = match format {
            cpu::image::FileFormat::Exr => ".exr",
            cpu::image::FileFormat::Png => ".png",
        };
        bail!("{option} '{}' must be a {ext} file", path.display());
    }
    Ok(())
}

/// Parses `--shadow-mode`: exact, paper, compute or march.
pub fn parse_shadow_mode(s: &str) -> Result<gpu::ShadowMode, String> {
    gpu::ShadowMode::parse(s).map_err(|e| e.to_string())
}

/// Parses `--evaluator` for any renderer: taylor4, gl8, gl16, gl8-f32, gl16-f32, exact,
/// quadrature.
pub fn parse_evaluator(s: &str) -> Result<scatter::Method, String> {
    scatter::Method::parse(s).map_err(|e| e.to_string())
}

/// Parses `--evaluator` for the GPU renderer: gl16, gl8 or taylor4 (the f32 names are the
/// same WGSL code).
pub fn parse_gpu_evaluator(s: &str) -> Result<gpu::gamma::GpuMethod, String> {
    let method = parse_evaluator(s)?;
    gpu_method_of(method)
        .ok_or_else(|| format!("{method}: the gpu renderer evaluates Γ with gl16, gl8 or taylor4"))
}

/// The GPU twin of a CPU evaluator, if the GPU renderer has one (the f32 names map to the same
/// WGSL code, which is f32 throughout).
pub fn gpu_method_of(method: scatter::Method) -> Option<gpu::gamma::GpuMethod> {
    match method {
        scatter::Method::Gl16 | scatter::Method::Gl16F32 => Some(gpu::gamma::GpuMethod::Gl16),
        scatter::Method::Gl8 | scatter::Method::Gl8F32 => Some(gpu::gamma::GpuMethod::Gl8),
        scatter::Method::Taylor4 => Some(gpu::gamma::GpuMethod::Taylor4),
        _ => None,
    }
}
