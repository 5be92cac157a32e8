//! Prints max / p99 / median relative error of every evaluator against adaptive quadrature on
//! the visible grid (a quick study tool; the CLI's `accuracy` is the full report).
//! `cargo run --release -p crepuscular-scatter --example explore [seed]`

use rayon::prelude::*;
use scatter::accuracy::{error_stats, relative_error, visible_grid};
use scatter::{Method, Phase, gamma_segment};

fn main() {
    let arg = std::env::args().nth(1).unwrap_or_default();
    let grid = if arg == "lattice" {
        scatter::accuracy::lattice()
            .into_iter()
            .filter(|c| c.is_visible())
            .collect()
    } else {
        visible_grid(arg.parse().unwrap_or(1))
    };
    println!("{} cases", grid.len());
    for phase in Phase::study_set() {
        let t0 = std::time::Instant::now();
        let truth: Vec<f64> = grid
            .par_iter()
            .map(|c| gamma_segment(Method::Quadrature, &phase, &c.segment()))
            .collect();
        let tq = t0.elapsed();
        for m in Method::ALL {
            if m == Method::Quadrature {
                continue;
            }
            let mut errs: Vec<f64> = grid
                .par_iter()
                .zip(&truth)
                .map(|(c, &t)| relative_error(gamma_segment(m, &phase, &c.segment()), t))
                .collect();
            let worst = errs
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map(|(i, _)| grid[i]);
            let s = error_stats(&mut errs);
            println!(
                "{:10} {:12} max {:9.2e} p99 {:9.2e} med {:9.2e}  worst {:?}",
                phase.name(),
                m.name(),
                s.max,
                s.p99,
                s.median,
                worst.unwrap()
            );
        }
        let closed = grid
            .iter()
            .filter(|c| {
                let s = c.segment();
                scatter::exact::j_closed_form(&s, &phase)
                    .is_some_and(|(j, e)| e <= scatter::exact::EXACT_MAX_REL_ERR_BOUND * j.abs())
            })
            .count();
        println!(
            "  (quadrature truth {:?}; exact used its closed form on {closed} of {} cases)",
            tq,
            grid.len()
        );
    }
}
