//! `crepuscular accuracy`: relative error of every in-scattering evaluator against adaptive
//! quadrature, per phase function, over the seeded visible grid of docs/math.md §8
//! (`scatter::accuracy::visible_grid`: 10 kt × 11 h × 9 d × 11 L jittered within their cells,
//! restricted to kt·|OS| ≤ 5), plus single-thread nanoseconds per Γ evaluation.
//!
//! Output: a table (max / p99 / median relative error, ns/eval), or with `--json` a JSON array
//! of `{"method","phase","max","p99","median","ns"}`. The reference itself (`quadrature`) is
//! timed but has no error row. `--plot FILE.png` draws, for every evaluator, each grid case's
//! relative error (the largest over the seven phase functions) against u = kt·h on log-log
//! axes, with plotters' bitmap backend; labels use a TrueType font found at run time
//! (DejaVu Sans or Liberation Sans in the usual Linux places), and without one the plot is
//! drawn unlabeled with a warning.

use std::hint::black_box;
use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;
use scatter::accuracy::{
    GridCase, HeightCase, error_stats, height_grid, relative_error, visible_grid,
};
use scatter::height::{gamma_height, gamma_height_f32, sun_height};
use scatter::quadrature::{gamma_height_x_domain, sun_height_x_domain};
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
    /// Also draw relative error against u = kt·h (log-log, one colour per evaluator) to this PNG.
    #[arg(long)]
    plot: Option<std::path::PathBuf>,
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

/// One table of the text report: a header line, then a line per row.
fn print_rows<'a>(rows: impl Iterator<Item = &'a Row>) {
    out!(
        "{:<16} {:<10} {:>10} {:>10} {:>10} {:>9}",
        "method",
        "phase",
        "max",
        "p99",
        "median",
        "ns/eval"
    );
    for r in rows {
        out!(
            "{:<16} {:<10} {:>10.2e} {:>10.2e} {:>10.2e} {:>9.1}",
            r.method,
            r.phase,
            r.max,
            r.p99,
            r.median,
            r.ns
        );
    }
}

fn eval(m: Method, p: &Phase, c: &GridCase) -> f64 {
    gamma(m, p, c.kt, c.origin(), c.dir(), 0.0, c.l, c.light())
}

/// Single-thread ns per evaluation over (a subsample of) the grid: the fastest of several
/// passes, which is the least disturbed by other processes on a shared machine.
fn time_ns(m: Method, p: &Phase, grid: &[GridCase]) -> f64 {
    let step = match m {
        Method::Quadrature | Method::Exact => 8,
        _ => 1,
    };
    let cases: Vec<&GridCase> = grid.iter().step_by(step).collect();
    let passes = if step == 1 { 5 } else { 2 };
    let mut best = f64::INFINITY;
    for _ in 0..passes {
        let start = Instant::now();
        let mut acc = 0.0;
        for c in &cases {
            acc += eval(m, p, black_box(c));
        }
        black_box(acc);
        best = best.min(start.elapsed().as_nanos() as f64 / cases.len() as f64);
    }
    best
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(path) = &args.plot {
        crate::io::require_format(path, cpu::image::FileFormat::Png, "--plot")?;
    }
    let grid = visible_grid(args.seed);
    let mut rows = Vec::new();
    let mut reference_ns = Vec::new();
    let methods: Vec<Method> = Method::ALL
        .into_iter()
        .filter(|&m| m != Method::Quadrature)
        .collect();
    // Largest error over the phase functions, per method and grid case (for the plot).
    let mut worst = vec![vec![0.0f64; grid.len()]; methods.len()];
    for phase in Phase::study_set() {
        let truth: Vec<f64> = grid
            .par_iter()
            .map(|c| eval(Method::Quadrature, &phase, c))
            .collect();
        reference_ns.push((phase.name(), time_ns(Method::Quadrature, &phase, &grid)));
        for (mi, &m) in methods.iter().enumerate() {
            let mut errs: Vec<f64> = grid
                .par_iter()
                .zip(&truth)
                .map(|(c, &t)| relative_error(eval(m, &phase, c), t))
                .collect();
            for (w, &e) in worst[mi].iter_mut().zip(&errs) {
                *w = w.max(e);
            }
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
    if let Some(path) = &args.plot {
        plot(path, &grid, &methods, &worst)?;
    }
    let height = height_rows(args.seed);
    let height_cases = height.1;
    rows.extend(height.0);
    if args.json {
        out!(
            "{}",
            serde_json::to_string(&rows).context("serialising the report")?
        );
        return Ok(());
    }
    out!(
        "Relative error of Γ(O→P) against adaptive quadrature on the visible grid \
         (seed {}, {} cases, kt·|OS| ≤ 5); ns = single-thread time per evaluation.\n",
        args.seed,
        grid.len()
    );
    print_rows(rows.iter().filter(|r| !r.method.starts_with("height")));
    out!(
        "\n`exact` evaluates Henyey-Greenstein by adaptive quadrature (no closed form), so its \
         hg rows compare the reference with itself; for the other phases it falls back to \
         quadrature only where the recurrence's error bound exceeds 1e-9."
    );
    out!(
        "\nHeight fog (docs/math.md §12): relative error against adaptive quadrature in x on the \
         height grid (seed {}, {} cases: grazing to vertical rays, H from 0.1 to 100, optical \
         depth to the light ≤ 5); the sun's row uses each case's view ray with a sun 20° above \
         the horizon behind the light ({} cases with optical depth to the sun ≤ 5).",
        args.seed,
        height_cases.0,
        height_cases.1
    );
    print_rows(rows.iter().filter(|r| r.method.starts_with("height")));
    out!("\nreference (quadrature) ns/eval:");
    for (p, ns) in reference_ns {
        out!("  {p:<10} {ns:>10.0}");
    }
    out!(
        "\nBeyond the paper: `log-gl16x2` (2 × 16 Gauss–Legendre nodes in log-pole variables, \
         truncated at optical depth 30 from the segment start, split at the foot T; see \
         scatter::logpole) reaches ≤ 1.1e-5 for all seven phase functions (goal 1e-4), at about \
         3× the CPU time of gl16 (an expm1 and a sin_cos per node), 2–2.5× in GPU SFU slots. \
         Tried on this grid (max error, f64): log-pole without the forward shift 1.7e-4 (HG 0.9) \
         / 2.9e-4 (murky); shifting the beyond side too 2.8e-2 (iso); 2 × 14 nodes 5.3e-5 \
         (7/8 of the cost); 2 × 12 nodes 2.0e-4; 4 × 8 nodes 3.4e-4; plain GL-32 2.8e-4 \
         (docs/math.md §8, §10)."
    );
    Ok(())
}

/// The sun of a height case: 20° above the horizon, from behind the case's light as seen from
/// the camera (so the grid holds forward and backward scattering alike).
fn case_sun(c: &HeightCase) -> glam::DVec3 {
    let v = c.light() - c.origin();
    let flat = glam::DVec3::new(v.x, 0.0, v.z).normalize_or(glam::DVec3::X);
    let e = 20f64.to_radians();
    (flat * e.cos() + glam::DVec3::Y * e.sin()).normalize()
}

/// The height-fog rows: `height-gl16` (f64) and `height-gl16-f32` (the GPU's arithmetic) per
/// phase function of the study set, and `height-sun-gl16`, with the numbers of grid cases (point
/// light, sun).
fn height_rows(seed: u64) -> (Vec<Row>, (usize, usize)) {
    let grid = height_grid(seed);
    let mut rows = Vec::new();
    let time = |f: &dyn Fn(&HeightCase) -> f64| {
        let cases: Vec<&HeightCase> = grid.iter().step_by(16).collect();
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let start = Instant::now();
            let mut acc = 0.0;
            for c in &cases {
                acc += f(black_box(c));
            }
            black_box(acc);
            best = best.min(start.elapsed().as_nanos() as f64 / cases.len() as f64);
        }
        best
    };
    for phase in Phase::study_set() {
        let truth: Vec<f64> = grid
            .par_iter()
            .map(|c| {
                gamma_height_x_domain(
                    &phase,
                    c.kt,
                    &c.fog(),
                    c.origin(),
                    c.dir(),
                    0.0,
                    c.l,
                    c.light(),
                )
            })
            .collect();
        let f64_eval = |c: &HeightCase| {
            gamma_height(
                &phase,
                c.kt,
                &c.fog(),
                c.origin(),
                c.dir(),
                0.0,
                c.l,
                c.light(),
            )
        };
        let f32_eval = |c: &HeightCase| {
            f64::from(gamma_height_f32(
                &phase,
                c.kt as f32,
                0.0,
                c.scale as f32,
                c.origin().as_vec3(),
                c.dir().as_vec3(),
                0.0,
                c.l as f32,
                c.light().as_vec3(),
            ))
        };
        for (name, eval) in [
            (
                "height-gl16",
                &f64_eval as &(dyn Fn(&HeightCase) -> f64 + Sync),
            ),
            ("height-gl16-f32", &f32_eval),
        ] {
            let mut errs: Vec<f64> = grid
                .par_iter()
                .zip(&truth)
                .map(|(c, &t)| relative_error(eval(c), t))
                .collect();
            let s = error_stats(&mut errs);
            rows.push(Row {
                method: name,
                phase: phase.name(),
                max: s.max,
                p99: s.p99,
                median: s.median,
                ns: time(eval),
            });
        }
    }
    let sun_eval =
        |c: &HeightCase| sun_height(c.kt, &c.fog(), c.origin(), c.dir(), 0.0, c.l, case_sun(c));
    // Visible cases only, as for the point light: optical depth ≤ 5 from the camera to the sun.
    let sun_visible = |c: &&HeightCase| {
        let t = case_sun(c);
        c.kt * c.fog().density(c.origin()) * c.scale / t.y <= 5.0
    };
    let sun_cases = grid.iter().filter(sun_visible).count();
    let mut errs: Vec<f64> = grid
        .par_iter()
        .filter(sun_visible)
        .map(|c| {
            let truth =
                sun_height_x_domain(c.kt, &c.fog(), c.origin(), c.dir(), 0.0, c.l, case_sun(c));
            relative_error(sun_eval(c), truth)
        })
        .collect();
    let s = error_stats(&mut errs);
    rows.push(Row {
        method: "height-sun-gl16",
        phase: "any".to_string(),
        max: s.max,
        p99: s.p99,
        median: s.median,
        ns: time(&sun_eval),
    });
    (rows, (grid.len(), sun_cases))
}

/// TrueType fonts tried for plot labels, in order.
const FONT_CANDIDATES: [&str; 4] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
];

/// Registers the first font found as plotters' "sans-serif"; false when none is usable.
fn register_font() -> bool {
    for path in FONT_CANDIDATES {
        if let Ok(bytes) = std::fs::read(path) {
            // plotters keeps fonts for the whole process; the report draws once.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            if plotters::style::register_font(
                "sans-serif",
                plotters::style::FontStyle::Normal,
                bytes,
            )
            .is_ok()
            {
                return true;
            }
        }
    }
    false
}

fn plot(
    path: &std::path::Path,
    grid: &[GridCase],
    methods: &[Method],
    worst: &[Vec<f64>],
) -> anyhow::Result<()> {
    use plotters::prelude::*;
    const W: u32 = 1200;
    const H: u32 = 800;
    // Errors below 1e−17 (exact agreement) are drawn on the floor of the axis.
    const FLOOR: f64 = 1e-17;
    let labeled = register_font();
    if !labeled {
        eprintln!(
            "warning: no TrueType font found (tried {}); drawing the plot without labels",
            FONT_CANDIDATES.join(", ")
        );
    }
    let u_min = grid.iter().map(GridCase::u).fold(f64::INFINITY, f64::min);
    let u_max = grid.iter().map(GridCase::u).fold(0.0, f64::max);
    let e_max = worst.iter().flatten().copied().fold(FLOOR, f64::max);
    let mut buf = vec![0u8; (W * H * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, H)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        let mut builder = ChartBuilder::on(&root);
        builder
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(70);
        if labeled {
            builder.caption(
                "Relative error of Γ vs u = kt·h (max over 7 phase functions)",
                ("sans-serif", 24),
            );
        }
        let mut chart = builder
            .build_cartesian_2d(
                (u_min * 0.8..u_max * 1.25).log_scale(),
                (FLOOR..e_max * 10.0).log_scale(),
            )
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        let mut mesh = chart.configure_mesh();
        if labeled {
            mesh.x_desc("u = kt·h")
                .y_desc("relative error vs quadrature")
                .x_label_formatter(&|v| format!("{v:.0e}"))
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .label_style(("sans-serif", 16));
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw().map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        for (mi, m) in methods.iter().enumerate() {
            let color = Palette99::pick(mi).to_rgba();
            let series = chart
                .draw_series(
                    grid.iter()
                        .zip(&worst[mi])
                        .map(|(c, &e)| Circle::new((c.u(), e.max(FLOOR)), 1, color.filled())),
                )
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
            if labeled {
                series
                    .label(m.name())
                    .legend(move |(x, y)| Circle::new((x, y), 4, color.filled()));
            }
        }
        if labeled {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 16))
                .position(SeriesLabelPosition::LowerRight)
                .draw()
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        }
        root.present().map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    }
    image::RgbImage::from_raw(W, H, buf)
        .context("plot buffer has the wrong size")?
        .save(path)
        .with_context(|| format!("writing {}", path.display()))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}
