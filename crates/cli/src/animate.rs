//! `crepuscular animate SCENE -o frames/shaft-####.png`: renders a frame sequence of a scene's
//! animation, one image per frame, with any of the renderers `render` offers.
//!
//! Frame `i` is the scene at time `start + i / fps`. By default the sequence covers the scene's
//! `duration` as `round(duration · fps)` frames, the interval [start, start + duration): a
//! looping scene's sequence then loops without a repeated frame. The run of `#` in the output's
//! file name is replaced by the frame number, zero-padded to the run's length (or more, when the
//! sequence needs more digits). Frames are written as they are drawn, so an interrupted run
//! keeps what it finished.
//!
//! The renderer is opened once: the GPU renderer keeps its pipelines, buffers and the
//! silhouettes of objects that did not move from frame to frame.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};

use crate::io::{image_size, load_scene, write_image};
use crate::render::{FrameRenderer, Settings};

/// Arguments of `animate`.
#[derive(clap::Args)]
pub struct Args {
    /// A built-in scene name (see `crepuscular scenes`) or a scene file (.toml, .gltf, .glb).
    pub scene: String,
    /// Output pattern, .png (tone-mapped) or .exr (linear HDR); a run of `#` in the file name
    /// is the frame number, e.g. frames/shaft-####.png.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Frames per second of scene time.
    #[arg(long, default_value_t = 24.0)]
    pub fps: f64,
    /// Number of frames (default: the scene's duration times --fps).
    #[arg(long)]
    pub frames: Option<usize>,
    /// Scene time of the first frame, seconds.
    #[arg(long, default_value_t = 0.0)]
    pub start: f64,
    #[command(flatten)]
    pub settings: Settings,
}

/// The most frames one run writes: an hour at 240 fps.
const MAX_FRAMES: usize = 864_000;

/// An output path with a numbered run of `#` in its file name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FramePattern {
    dir: PathBuf,
    prefix: String,
    digits: usize,
    suffix: String,
}

impl FramePattern {
    /// Splits `path` at the last run of `#` in its file name; `frames` sets the least number
    /// of digits that numbers every frame.
    pub fn parse(path: &Path, frames: usize) -> anyhow::Result<FramePattern> {
        let name = path
            .file_name()
            .with_context(|| format!("output '{}' has no file name", path.display()))?
            .to_str()
            .with_context(|| format!("output '{}': the file name is not UTF-8", path.display()))?;
        let Some(last) = name.rfind('#') else {
            bail!(
                "output '{}' has no run of '#' for the frame number (e.g. frames/shaft-####.png)",
                path.display()
            );
        };
        let first = name[..last].trim_end_matches('#').len();
        let needed = frames.saturating_sub(1).max(1).ilog10() as usize + 1;
        let pattern = FramePattern {
            dir: path.parent().map(Path::to_path_buf).unwrap_or_default(),
            prefix: name[..first].to_string(),
            digits: (last + 1 - first).max(needed),
            suffix: name[last + 1..].to_string(),
        };
        if pattern.suffix.contains('#') || pattern.prefix.contains('#') {
            bail!(
                "output '{}' has more than one run of '#'; use one for the frame number",
                path.display()
            );
        }
        // The format comes from the extension; check it before any frame is drawn.
        cpu::image::FileFormat::from_path(&pattern.path(0))?;
        Ok(pattern)
    }

    /// The path of frame `index`.
    pub fn path(&self, index: usize) -> PathBuf {
        self.dir.join(format!(
            "{}{:0width$}{}",
            self.prefix,
            index,
            self.suffix,
            width = self.digits
        ))
    }
}

/// The number of frames: `--frames`, or the scene's duration at `fps`.
fn frame_count(
    frames: Option<usize>,
    fps: f64,
    duration: f64,
    scene: &str,
) -> anyhow::Result<usize> {
    match frames {
        Some(n) if n == 0 || n > MAX_FRAMES => {
            bail!("--frames {n} must be between 1 and {MAX_FRAMES}")
        }
        Some(n) => Ok(n),
        None if duration > 0.0 => {
            let n = (duration * fps).round().max(1.0);
            if n > MAX_FRAMES as f64 {
                bail!(
                    "scene '{scene}' lasts {duration} s, {n} frames at {fps} fps, more than \
                     {MAX_FRAMES}; give --frames N or a lower --fps"
                );
            }
            Ok(n as usize)
        }
        None => bail!(
            "scene '{scene}' does not move (its duration is 0 s); give --frames N to render N \
             frames of it anyway"
        ),
    }
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if !(args.fps.is_finite() && args.fps > 0.0) {
        bail!("--fps {} must be a positive number", args.fps);
    }
    if !args.start.is_finite() {
        bail!("--start {} is not a finite number of seconds", args.start);
    }
    args.settings.check()?;
    let scene = load_scene(&args.scene)?;
    let frames = frame_count(args.frames, args.fps, scene.duration, &args.scene)?;
    let pattern = FramePattern::parse(&args.output, frames)?;
    let time_of = |i: usize| args.start + i as f64 / args.fps;
    let (w, h) = image_size(args.settings.size, &scene.frame(args.start))?;
    let mut renderer = FrameRenderer::open(&args.settings)?;
    if !pattern.dir.as_os_str().is_empty() {
        std::fs::create_dir_all(&pattern.dir)
            .with_context(|| format!("cannot create '{}'", pattern.dir.display()))?;
    }

    let bar = ProgressBar::new(frames as u64);
    bar.set_style(ProgressStyle::with_template(
        "{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} frames, ETA {eta}",
    )?);
    bar.set_message(format!("{} {w}x{h}", scene.name));
    renderer.bar = Some(bar.clone());
    let t0 = Instant::now();
    for i in 0..frames {
        let frame = scene.frame(time_of(i));
        let image = renderer
            .draw(&frame, w, h)
            .with_context(|| format!("frame {i} (t = {:.3} s)", time_of(i)))?;
        let path = pattern.path(i);
        write_image(&path, &image, &frame.tone_mapping)
            .with_context(|| format!("cannot write '{}'", path.display()))?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    let seconds = t0.elapsed().as_secs_f64();
    eprintln!(
        "wrote {frames} frame{} {} … {} ({w}x{h}, t = {:.3} … {:.3} s at {} fps) with {} in \
         {:.1} s ({:.1} ms per frame)",
        if frames == 1 { "" } else { "s" },
        pattern.path(0).display(),
        pattern.path(frames - 1).display(),
        time_of(0),
        time_of(frames - 1),
        args.fps,
        renderer.describe(),
        seconds,
        seconds * 1e3 / frames as f64
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_last_run_of_hashes_is_the_zero_padded_frame_number() {
        let p = FramePattern::parse(Path::new("out/shaft-####.png"), 48).unwrap();
        assert_eq!(p.path(0), Path::new("out/shaft-0000.png"));
        assert_eq!(p.path(47), Path::new("out/shaft-0047.png"));
        let p = FramePattern::parse(Path::new("f#.exr"), 3).unwrap();
        assert_eq!(p.path(2), Path::new("f2.exr"));
    }

    #[test]
    fn a_short_run_widens_to_number_every_frame() {
        let p = FramePattern::parse(Path::new("f-#.png"), 120).unwrap();
        assert_eq!(p.path(7), Path::new("f-007.png"));
        assert_eq!(p.path(119), Path::new("f-119.png"));
        let p = FramePattern::parse(Path::new("f-##.png"), 100).unwrap();
        assert_eq!(p.path(99), Path::new("f-99.png"));
    }

    #[test]
    fn patterns_without_one_run_or_with_an_unknown_format_are_refused() {
        let err = |p: &str| {
            FramePattern::parse(Path::new(p), 10)
                .unwrap_err()
                .to_string()
        };
        assert!(err("frames/shaft.png").contains("no run of '#'"));
        assert!(err("a#b#.png").contains("more than one run"));
        assert!(
            err("frames/f-##.jpg").contains("jpg"),
            "{}",
            err("f-##.jpg")
        );
        // A '#' in a directory name is not the frame number.
        assert!(err("run#1/shaft.png").contains("no run of '#'"));
    }

    #[test]
    fn the_default_length_is_the_duration_at_the_frame_rate() {
        assert_eq!(frame_count(None, 24.0, 6.0, "s").unwrap(), 144);
        assert_eq!(frame_count(None, 24.0, 0.01, "s").unwrap(), 1);
        assert_eq!(frame_count(Some(5), 24.0, 0.0, "s").unwrap(), 5);
        let still = frame_count(None, 24.0, 0.0, "sphere-spot").unwrap_err();
        assert!(still.to_string().contains("does not move"), "{still}");
        assert!(frame_count(Some(0), 24.0, 6.0, "s").is_err());
        let long = frame_count(None, 240.0, 1e6, "s").unwrap_err().to_string();
        assert!(long.contains("lasts") && long.contains("--fps"), "{long}");
    }
}
