//! `crepuscular diff A B`: compares image A against the reference B (EXR linear, or PNG
//! decoded to linear [0, 1]) and prints RMSE, relative RMSE (sqrt(Σ(a−b)²/Σb²) over all
//! pixels and channels), max abs and PSNR; `--out` writes a false-colour difference image
//! (red: A brighter, blue: A darker, brightness ∝ sqrt(|ΔY| / max |ΔY|)).
//!
//! FLIP is not reported: the one Rust crate that provides it (`nv-flip`, bindings to NVIDIA's
//! C++ implementation) covers only LDR-FLIP and needs a C++ toolchain at build time.

use std::path::PathBuf;

use cpu::Image;

/// Arguments of `diff`.
#[derive(clap::Args)]
pub struct Args {
    /// The image to test.
    pub a: PathBuf,
    /// The reference image.
    pub b: PathBuf,
    /// Write a false-colour difference image (.png).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print {"rmse", "relative_rmse", "max_abs", "psnr"} as JSON (a value that is not finite
    /// is null: psnr of equal images, relative_rmse and psnr against an all-zero reference).
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(out) = &args.out {
        crate::io::require_format(out, cpu::image::FileFormat::Png, "--out")?;
    }
    let a = Image::read(&args.a)?;
    let b = Image::read(&args.b)?;
    let format = |p: &std::path::Path| cpu::image::FileFormat::from_path(p).ok();
    if format(&args.a) != format(&args.b) {
        eprintln!(
            "warning: comparing a tone-mapped PNG with a linear EXR; the numbers mix display \
             and radiance values (compare two EXRs, or two PNGs)"
        );
    }
    let m = cpu::diff::compare(&a, &b)?;
    if m.non_finite > 0 {
        eprintln!(
            "warning: {} channel values are NaN or infinite",
            m.non_finite
        );
    }
    if let Some(out) = &args.out {
        let (bytes, scale) = cpu::diff::false_colour(&a, &b, None)?;
        cpu::image::write_png_srgb8(out, a.width, a.height, &bytes)?;
        eprintln!(
            "wrote {} (full brightness = |ΔY| {scale:.3e})",
            out.display()
        );
    }
    let num = |v: f64| {
        if v.is_finite() {
            serde_json::json!(v)
        } else {
            serde_json::Value::Null
        }
    };
    if args.json {
        let v = serde_json::json!({
            "rmse": num(m.rmse),
            "relative_rmse": num(m.relative_rmse),
            "max_abs": num(m.max_abs),
            "psnr": num(m.psnr),
        });
        out!("{v}");
    } else {
        out!("rmse           {:.6e}", m.rmse);
        out!("relative_rmse  {:.6e}", m.relative_rmse);
        out!("max_abs        {:.6e}", m.max_abs);
        out!("psnr           {:.2} dB", m.psnr);
    }
    Ok(())
}
