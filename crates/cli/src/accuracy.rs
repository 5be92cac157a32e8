//! `crepuscular accuracy`: relative error of every in-scattering evaluator against adaptive
//! quadrature, per phase function, over the seeded visible grid of MATH.md §8
//! (`scatter::accuracy::visible_grid`: 10 kt × 11 h × 9 d × 11 L jittered within their cells,
//! restricted to kt·|OS| ≤ 5), plus single-thread nanoseconds per Γ evaluation.
//!
//! Output: a table (max / p99 / median relative error, ns/eval), or with `--json` a JSON array
//! of `{"method","phase","max","p99","median","ns"}`. The reference itself (`quadrature`) is
//! timed but has no error row.

use std::hint::black_box;
use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;
use scatter::accuracy::{GridCase, error_stats, relative_error, visible_grid};
use scatter::{Method, Phase, gamma};

/// Arguments of `accuracy`.
#[derive(clap::Args)]
pub struct Args {
    /// Print a JSON array instead of the table.
    #[arg(long)]
    json: bool,
    /// Seed of the grid jitter.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

/// One row of the report.
#[derive(serde::Serialize)]
struct Row {
    method: &'static str,
    phase: String,
    max: f64,
    p99: f64,
    median: f64,
    ns: f64,
}

fn eval(m: Method, p: &Phase, c: &GridCase) -> f64 {
    gamma(m, p, c.kt, c.origin(), c.dir(), 0.0, c.l, c.light())
}

/// Single-thread ns per evaluation over (a subsample of) the grid.
fn time_ns(m: Method, p: &Phase, grid: &[GridCase]) -> f64 {
    let step = match m {
        Method::Quadrature | Method::Exact => 8,
        _ => 1,
    };
    let cases: Vec<&GridCase> = grid.iter().step_by(step).collect();
    let reps = if step == 1 { 3 } else { 1 };
    let start = Instant::now();
    let mut acc = 0.0;
    for _ in 0..reps {
        for c in &cases {
            acc += eval(m, p, black_box(c));
        }
    }
    black_box(acc);
    start.elapsed().as_nanos() as f64 / (reps * cases.len()) as f64
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let grid = visible_grid(args.seed);
    let mut rows = Vec::new();
    let mut reference_ns = Vec::new();
    for phase in Phase::study_set() {
        let truth: Vec<f64> = grid
            .par_iter()
            .map(|c| eval(Method::Quadrature, &phase, c))
            .collect();
        reference_ns.push((phase.name(), time_ns(Method::Quadrature, &phase, &grid)));
        for m in Method::ALL {
            if m == Method::Quadrature {
                continue;
            }
            let mut errs: Vec<f64> = grid
                .par_iter()
                .zip(&truth)
                .map(|(c, &t)| relative_error(eval(m, &phase, c), t))
                .collect();
            let s = error_stats(&mut errs);
            rows.push(Row {
                method: m.name(),
                phase: phase.name(),
                max: s.max,
                p99: s.p99,
                median: s.median,
                ns: time_ns(m, &phase, &grid),
            });
        }
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&rows).context("serialising the report")?
        );
        return Ok(());
    }
    println!(
        "Relative error of Γ(O→P) against adaptive quadrature on the visible grid \
         (seed {}, {} cases, kt·|OS| ≤ 5); ns = single-thread time per evaluation.\n",
        args.seed,
        grid.len()
    );
    println!(
        "{:<16} {:<10} {:>10} {:>10} {:>10} {:>9}",
        "method", "phase", "max", "p99", "median", "ns/eval"
    );
    for r in &rows {
        println!(
            "{:<16} {:<10} {:>10.2e} {:>10.2e} {:>10.2e} {:>9.1}",
            r.method, r.phase, r.max, r.p99, r.median, r.ns
        );
    }
    println!("\nreference (quadrature) ns/eval:");
    for (p, ns) in reference_ns {
        println!("  {p:<10} {ns:>10.0}");
    }
    println!(
        "\nBeyond the paper: `log-gl16x2` (2 × 16 Gauss–Legendre nodes in log-pole variables, \
         truncated at optical depth 30 from the segment start, split at the foot T; see \
         scatter::logpole) targets ≤ 1e-4 for all seven phase functions at about twice the cost \
         of gl16. Tried on this grid (max error, f64): log-pole without the forward shift \
         1.7e-4 (HG 0.9) / 2.9e-4 (murky); shifting the beyond side too 2.8e-2 (iso); \
         2 × 12 nodes 2.0e-4; 4 × 8 nodes 3.4e-4; plain GL-32 2.8e-4 (MATH.md)."
    );
    Ok(())
}
