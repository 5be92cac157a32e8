//! `crepuscular`: the command-line front end of the renderer.
//!
//! Each subcommand lives in its own module with a clap `Args` struct and a `run` function.

use clap::{Parser, Subcommand};

mod accuracy;
mod inscatter;
mod mesh_info;

/// Atmospheric single scattering with exact volumetric shadows
/// (Biri, Arquès & Michelin, WSCG 2006, and beyond).
#[derive(Parser)]
#[command(name = "crepuscular", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Relative error of every in-scattering evaluator against adaptive quadrature.
    Accuracy(accuracy::Args),
    /// Evaluate the in-scattered light along one segment, or a batch of JSON lines from stdin.
    Inscatter(inscatter::Args),
    /// Topology of a mesh file, and its silhouette for a light.
    MeshInfo(mesh_info::Args),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Accuracy(args) => accuracy::run(args),
        Command::Inscatter(args) => inscatter::run(args),
        Command::MeshInfo(args) => mesh_info::run(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
