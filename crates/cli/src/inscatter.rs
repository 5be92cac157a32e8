//! `crepuscular inscatter`: evaluate the in-scattered radiance along one segment O→P of a view
//! ray, from flags, or for a batch of JSON lines on stdin (`--batch`, or when no flags are given).
//!
//! The query and its answer are [`scatter::query`]'s. Unknown fields, malformed lines, lines
//! that are not UTF-8 and invalid values are reported on that line and processing continues.

use std::io::{BufRead, Write};

use anyhow::Context;
use scatter::query::{Query, answer_bytes, evaluate};

/// Arguments of `inscatter`.
#[derive(clap::Args)]
pub struct Args {
    /// Read JSON-line queries from stdin (the default when no other flag is given).
    #[arg(long)]
    batch: bool,
    /// Camera position O as x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    o: Option<[f64; 3]>,
    /// Visible point P as x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    p: Option<[f64; 3]>,
    /// Point light position S as x,y,z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    light: Option<[f64; 3]>,
    /// Light intensity I (W/sr), default 1.
    #[arg(long, allow_hyphen_values = true)]
    intensity: Option<f64>,
    /// Extinction kt per scene unit.
    #[arg(long, allow_hyphen_values = true)]
    kt: Option<f64>,
    /// Albedo in [0, 1], default 1.
    #[arg(long, allow_hyphen_values = true)]
    albedo: Option<f64>,
    /// Phase function: isotropic, rayleigh, hg:G, hazy, murky (default isotropic).
    #[arg(long)]
    phase: Option<String>,
    /// Evaluator: taylor4, gl8, gl16, gl8-f32, gl16-f32, exact, quadrature, log-gl16x2,
    /// log-gl16x2-f32 (default gl16-f32).
    #[arg(long)]
    method: Option<String>,
}

fn parse_vec3(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("expected x,y,z, got {s:?}"));
    }
    let mut v = [0.0; 3];
    for (i, part) in parts.iter().enumerate() {
        v[i] = part
            .trim()
            .parse()
            .map_err(|_| format!("component {i} of {s:?} is not a number"))?;
    }
    Ok(v)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let any_flag = args.o.is_some()
        || args.p.is_some()
        || args.light.is_some()
        || args.intensity.is_some()
        || args.kt.is_some()
        || args.albedo.is_some()
        || args.phase.is_some()
        || args.method.is_some();
    if args.batch || !any_flag {
        let stdin = std::io::stdin();
        let mut out = std::io::stdout().lock();
        // Lines are read as bytes: one line that is not UTF-8 is answered with an error
        // and the batch goes on.
        for line in stdin.lock().split(b'\n') {
            let mut line = line.context("reading stdin")?;
            if line.last() == Some(&b'\r') {
                line.pop();
            }
            if line.iter().all(u8::is_ascii_whitespace) {
                continue;
            }
            if let Err(e) = writeln!(out, "{}", answer_bytes(&line)) {
                // The reader has gone (`… | head`): the answers it wanted are out.
                if crate::io::is_closed_stdout(&e) {
                    return Ok(());
                }
                return Err(e).context("writing stdout");
            }
        }
        return Ok(());
    }
    let q = Query {
        o: args.o.context("--o is required (camera position x,y,z)")?,
        p: args.p.context("--p is required (visible point x,y,z)")?,
        light: args
            .light
            .context("--light is required (light position x,y,z)")?,
        intensity: args.intensity.unwrap_or(1.0),
        kt: args
            .kt
            .context("--kt is required (extinction per scene unit)")?,
        albedo: args.albedo.unwrap_or(1.0),
        phase: args.phase.unwrap_or_else(|| "isotropic".into()),
        method: args.method.unwrap_or_else(|| "gl16-f32".into()),
    };
    match evaluate(&q) {
        Ok(v) => {
            out!("{}", serde_json::json!({ "value": v }));
            Ok(())
        }
        Err(e) => {
            out!("{}", serde_json::json!({ "error": e }));
            anyhow::bail!(e)
        }
    }
}
