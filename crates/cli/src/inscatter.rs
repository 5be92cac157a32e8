//! `crepuscular inscatter`: evaluate the in-scattered radiance along one segment O→P of a view
//! ray, from flags, or for a batch of JSON lines on stdin (`--batch`, or when no flags are given).
//!
//! A query is `{"o":[x,y,z], "p":[x,y,z], "light":[x,y,z], "intensity":I, "kt":k,
//! "albedo":a, "phase":"hg:0.7", "method":"gl16-f32"}` and its answer one line `{"value":v}`
//! or `{"error":"…"}`, where v = albedo·kt·I·∫₀^{|OP|} p(cos α) e^{−kt(r+x)}/r² dx in an unbounded
//! medium (X = O + xω, ω = (P − O)/|OP|, r = |X − S|, cos α = ((X − S)/r)·(−ω)). Every field
//! is required; unknown fields, malformed lines and invalid values are reported on that line
//! and processing continues.

use std::io::{BufRead, Write};

use anyhow::Context;
use scatter::{DVec3, Method, Phase, try_gamma};
use serde::Deserialize;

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

/// One query line.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Query {
    o: [f64; 3],
    p: [f64; 3],
    light: [f64; 3],
    intensity: f64,
    kt: f64,
    albedo: f64,
    phase: String,
    method: String,
}

/// The radiance of one query, or a message naming what is wrong.
fn evaluate(q: &Query) -> Result<f64, String> {
    let method = Method::parse(&q.method).map_err(|e| format!("method: {e}"))?;
    let phase = Phase::parse(&q.phase).map_err(|e| format!("phase: {e}"))?;
    if !(q.intensity.is_finite() && q.intensity >= 0.0) {
        return Err(format!(
            "intensity = {} is invalid: it must be finite and >= 0",
            q.intensity
        ));
    }
    if !(0.0..=1.0).contains(&q.albedo) {
        return Err(format!(
            "albedo = {} is invalid: it must be within [0, 1]",
            q.albedo
        ));
    }
    let (o, p, s) = (
        DVec3::from_array(q.o),
        DVec3::from_array(q.p),
        DVec3::from_array(q.light),
    );
    for (name, v) in [("o", o), ("p", p), ("light", s)] {
        if !v.is_finite() {
            return Err(format!("{name} = {v} is invalid: it must be finite"));
        }
    }
    let op = p - o;
    let l = op.length();
    if !l.is_finite() {
        return Err(format!(
            "|p - o| = {l} overflows: coordinates are too large"
        ));
    }
    if l == 0.0 {
        // An empty segment scatters nothing; still check the medium.
        if !(q.kt.is_finite() && q.kt >= 0.0) {
            return Err(format!(
                "kt = {} is invalid: it must be finite and >= 0",
                q.kt
            ));
        }
        return Ok(0.0);
    }
    let dir = op / l;
    let g = try_gamma(method, &phase, q.kt, o, dir, 0.0, l, s).map_err(|e| e.to_string())?;
    let value = q.albedo * q.kt * q.intensity * g;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!(
            "the result is not finite ({value}): inputs are out of the representable range"
        ))
    }
}

fn answer(line: &str) -> String {
    let result = serde_json::from_str::<Query>(line)
        .map_err(|e| format!("malformed query: {e}"))
        .and_then(|q| evaluate(&q));
    match result {
        Ok(v) => serde_json::json!({ "value": v }).to_string(),
        Err(e) => serde_json::json!({ "error": e }).to_string(),
    }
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
        for line in stdin.lock().lines() {
            let line = line.context("reading stdin")?;
            if line.trim().is_empty() {
                continue;
            }
            writeln!(out, "{}", answer(&line)).context("writing stdout")?;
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
            println!("{}", serde_json::json!({ "value": v }));
            Ok(())
        }
        Err(e) => {
            println!("{}", serde_json::json!({ "error": e }));
            anyhow::bail!(e)
        }
    }
}
