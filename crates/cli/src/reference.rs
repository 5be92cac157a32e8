//! `crepuscular reference SCENE -o ref.exr`: the ground-truth reference renderer, with a
//! progress bar (rows, ETA) and an estimate of its own noise.
//!
//! `--spp N` is the number of samples of the in-scattering integral per light per media piece
//! of each view ray (one primary ray per pixel centre; no anti-aliasing, so the image compares
//! per pixel with the other renderers). `--target-noise X` starts at `--spp` and doubles it
//! until the estimated relative RMSE is at most X, printing each pass's time.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use cpu::{ReferenceOptions, ReferenceOutput, World};
use indicatif::{ProgressBar, ProgressStyle};

use crate::io::{image_size, load_frame, parse_size, write_image};

/// Arguments of `reference`.
#[derive(clap::Args)]
pub struct Args {
    /// A built-in scene name or a scene file.
    pub scene: String,
    /// Output image: .exr (linear, recommended) or .png (tone-mapped).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Samples per light per media piece of each view ray (even; odd is rounded up).
    #[arg(long, default_value_t = 256)]
    pub spp: u32,
    /// Image size WxH in pixels (default: the scene's resolution).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(usize, usize)>,
    /// Time of the frame, seconds.
    #[arg(long, default_value_t = 0.0)]
    pub time: f64,
    /// Seed of the sample streams.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Double the sample count until the estimated relative RMSE is at most this.
    #[arg(long)]
    pub target_noise: Option<f64>,
    /// Also write the per-pixel standard-error estimate to this .exr file.
    #[arg(long)]
    pub noise_out: Option<PathBuf>,
}

/// The sample count `--target-noise` doubles up to.
const MAX_TARGET_SPP: u32 = 1 << 19;

/// Renders with a progress bar on stderr.
pub fn render_with_progress(
    world: &World,
    w: usize,
    h: usize,
    options: &ReferenceOptions,
) -> anyhow::Result<ReferenceOutput> {
    if options.spp == 0 || options.spp > 1 << 20 {
        bail!("--spp {} must be between 1 and 1048576", options.spp);
    }
    crate::limits()
        .check_samples(options.spp.into(), (w * h) as u64)
        .with_context(|| format!("reference {w}x{h} at {} spp", options.spp))?;
    let bar = ProgressBar::new(h as u64);
    bar.set_style(ProgressStyle::with_template(
        "{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} rows, ETA {eta}",
    )?);
    bar.set_message(format!("reference {w}x{h}, {} spp", options.spp));
    let out = cpu::reference::render(world, w, h, options, &|_| bar.inc(1));
    bar.finish_and_clear();
    Ok(out)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    cpu::image::FileFormat::from_path(&args.output)?;
    if let Some(path) = &args.noise_out {
        crate::io::require_format(path, cpu::image::FileFormat::Exr, "--noise-out")?;
    }
    if let Some(t) = args.target_noise
        && !(t > 0.0 && t.is_finite())
    {
        bail!("--target-noise {t} must be a positive number");
    }
    let (_, frame) = load_frame(&args.scene, args.time)?;
    let (w, h) = image_size(args.size, &frame)?;
    let world = World::try_new(&frame).map_err(anyhow::Error::msg)?;
    for note in &world.notes {
        eprintln!("note: {note}");
    }
    let mut spp = args.spp;
    let start = Instant::now();
    let out = loop {
        let t0 = Instant::now();
        let out = render_with_progress(
            &world,
            w,
            h,
            &ReferenceOptions {
                spp,
                seed: args.seed,
            },
        )?;
        eprintln!(
            "{} spp: estimated relative RMSE {:.3e}, {:.2} s (total {:.2} s)",
            out.spp,
            out.relative_noise,
            t0.elapsed().as_secs_f64(),
            start.elapsed().as_secs_f64()
        );
        match args.target_noise {
            Some(t) if out.relative_noise > t && spp < MAX_TARGET_SPP => spp = out.spp * 2,
            Some(t) if out.relative_noise > t => {
                eprintln!(
                    "note: stopped at {} spp, the most --target-noise doubles to; the noise \
                     {:.3e} is still above {t:.3e}",
                    out.spp, out.relative_noise
                );
                break out;
            }
            _ => break out,
        }
    };
    write_image(&args.output, &out.image, &frame.tone_mapping)?;
    if let Some(path) = &args.noise_out {
        out.std_error.write_exr(path)?;
    }
    Ok(())
}
