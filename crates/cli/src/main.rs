//! `crepuscular`: the command-line front end of the renderer.
//!
//! Each subcommand lives in its own module with a clap `Args` struct and a `run` function.

use clap::{Parser, Subcommand};

/// `println!` through [`io::print_line`]: a closed stdout ends the output, not the command.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::io::print_line(format_args!($($arg)*))
    };
}

mod accuracy;
mod animate;
mod bench;
mod compare;
mod diff;
mod inscatter;
mod io;
mod mesh_info;
mod reference;
mod render;
mod scenes;
mod view;

/// Atmospheric single scattering with exact volumetric shadows
/// (Biri, Arquès & Michelin, WSCG 2006, and beyond).
#[derive(Parser)]
#[command(name = "crepuscular", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Raise a resource budget, NAME=VALUE (repeatable; VALUE a number or 2^K): image-side,
    /// pixels, mesh-triangles, scene-triangles, medium-faces, nodes, samples. Defaults and
    /// reasons: docs/scene-format.md, "Ranges and budgets".
    #[arg(long = "limit", global = true, value_name = "NAME=VALUE")]
    limits: Vec<String>,
    /// Let glTF files read buffers outside their own folder (absolute paths, file:// URIs,
    /// `..` that leaves the folder). Off by default: a glTF file from elsewhere reads only its
    /// own folder.
    #[arg(long, global = true)]
    allow_outside_paths: bool,
}

static LIMITS: std::sync::OnceLock<scene::Limits> = std::sync::OnceLock::new();

/// The budgets of this run: the defaults, raised by `--limit` and `--allow-outside-paths`.
pub fn limits() -> &'static scene::Limits {
    LIMITS.get_or_init(scene::Limits::default)
}

#[derive(Subcommand)]
enum Command {
    /// Relative error of every in-scattering evaluator against adaptive quadrature.
    Accuracy(accuracy::Args),
    /// Evaluate the in-scattered light along one segment, or a batch of JSON lines from stdin.
    Inscatter(inscatter::Args),
    /// Topology of a mesh file, and its silhouette for a light.
    MeshInfo(mesh_info::Args),
    /// Render one frame of a scene to PNG (tone-mapped) or EXR (linear).
    Render(render::Args),
    /// Render a frame sequence of a scene's animation (numbered PNG or EXR files).
    Animate(animate::Args),
    /// Render the ground-truth reference image (slow), with its noise estimate.
    Reference(reference::Args),
    /// Compare an image against a reference: RMSE, relative RMSE, max abs, PSNR.
    Diff(diff::Args),
    /// List the built-in scenes.
    Scenes(scenes::Args),
    /// Frame rate and per-stage GPU timings (the paper's Tables 1 and 2).
    Bench(bench::Args),
    /// Interactive window: the scene animated in real time with the GPU renderer.
    ///
    /// Tab or F2 shows the panel (GPU renderer only): each medium's kt, albedo, phase function,
    /// g and ambient fog; each light's strength, colour, position, direction, cone and on/off;
    /// shadow mode, evaluator, exposure, tone mapper, time, speed, pause and the resolution
    /// scale; the field of view and "copy as scene-file TOML"; the five stages' times and a
    /// frame-time graph; "save scene as…". Changes are drawn from the next frame; a value the
    /// scene loader would refuse is refused with its message. H prints every key.
    View(view::Args),
}

/// Mesa's Vulkan device-select layer, an implicit layer of every Mesa install, asks the Wayland
/// display which GPU drives it. With no usable `XDG_RUNTIME_DIR` (a headless machine, a
/// container, `sudo`), libwayland then prints "error: XDG_RUNTIME_DIR is invalid or not set in
/// the environment." twice on a run that goes on to succeed. That probe cannot succeed without
/// the directory, so the layer is switched off by its documented variable, `NODEVICE_SELECT=1`,
/// unless the user set that or asked the layer for a device (`MESA_VK_DEVICE_SELECT`). wgpu
/// still picks the adapter by power preference; nothing else changes.
fn quiet_wayland_probe() {
    let var = |name: &str| std::env::var_os(name);
    let absolute = |name: &str| var(name).is_some_and(|v| v.to_string_lossy().starts_with('/'));
    let probe_fails = !absolute("XDG_RUNTIME_DIR")
        && var("WAYLAND_SOCKET").is_none()
        && !absolute("WAYLAND_DISPLAY");
    if probe_fails && var("NODEVICE_SELECT").is_none() && var("MESA_VK_DEVICE_SELECT").is_none() {
        // SAFETY: called first in `main`, before any thread exists, so no other code reads or
        // writes the environment concurrently.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

fn main() -> std::process::ExitCode {
    quiet_wayland_probe();
    let cli = Cli::parse();
    let mut limits = scene::Limits {
        allow_outside_paths: cli.allow_outside_paths,
        ..scene::Limits::default()
    };
    for assignment in &cli.limits {
        if let Err(e) = limits.set(assignment) {
            eprintln!("error: --limit {e}");
            return std::process::ExitCode::FAILURE;
        }
    }
    LIMITS.set(limits).expect("the budgets are set once, first");
    let result = match cli.command {
        Command::Accuracy(args) => accuracy::run(args),
        Command::Inscatter(args) => inscatter::run(args),
        Command::MeshInfo(args) => mesh_info::run(args),
        Command::Render(args) => render::run(args),
        Command::Animate(args) => animate::run(args),
        Command::Reference(args) => reference::run(args),
        Command::Diff(args) => diff::run(args),
        Command::Scenes(args) => scenes::run(args),
        Command::Bench(args) => bench::run(args),
        Command::View(args) => view::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            // The chain of causes, each once: some errors already quote their cause.
            let mut message = err.to_string();
            for cause in err.chain().skip(1) {
                let cause = cause.to_string();
                if !message.contains(&cause) {
                    message = format!("{message}: {cause}");
                }
            }
            eprintln!("error: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}
