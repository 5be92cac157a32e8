//! Every built-in scene: the GPU renderer in exact mode against the analytic CPU renderer,
//! relative RMSE ≤ 1%; the compute mode ≤ 1% and no worse than the larger of 1.5× the exact
//! mode's figure and 1e-3, with every walk consistent; the paper mode's difference is reported.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

mod common;

use gpu::{RenderOptions, Renderer, ShadowMode};

/// The largest size. The GPU rasterizes what the CPU ray-casts, so the two differ in
/// the pixels that straddle an object or hard-shadow edge (a handful; in `complex` at 128 × 96
/// one pixel carried 96% of the squared difference); their share of the image falls with the
/// resolution, so the comparison uses the largest size the issue allows.
const W: u32 = 256;
const H: u32 = 192;

#[test]
fn builtin_scenes_exact_mode_match_the_analytic_cpu_renderer() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let mut renderer = Renderer::new(&context);
    let only = std::env::var("CREPUSCULAR_SCENE").ok();
    let mut failures = Vec::new();
    for name in scene::builtin::names() {
        if only.as_deref().is_some_and(|o| o != *name) {
            continue;
        }
        let scene = scene::builtin::load(name).expect("built-in scene loads");
        let frame = scene.frame(0.0);
        let t0 = std::time::Instant::now();
        let expected = common::cpu_image(&frame, W, H);
        let cpu_s = t0.elapsed().as_secs_f64();
        let mean = |im: &cpu::Image| {
            im.rgb
                .iter()
                .map(|p| f64::from(p[0] + p[1] + p[2]))
                .sum::<f64>()
                / im.rgb.len() as f64
        };
        let exact = RenderOptions::default();
        let (actual, stats) = common::gpu_image(&context, &mut renderer, &frame, W, H, &exact);
        // The bound: the GPU rasterizes what the CPU ray-casts, so they differ only in
        // pixels that straddle an edge and in f32 rounding.
        let e = common::relative_rmse(&format!("{name}-exact"), &actual, &expected, 0.01);
        let paper = RenderOptions {
            shadow_mode: ShadowMode::Paper,
            ..RenderOptions::default()
        };
        let (paper_image, _) = common::gpu_image(&context, &mut renderer, &frame, W, H, &paper);
        let compute = RenderOptions {
            shadow_mode: ShadowMode::Compute,
            ..RenderOptions::default()
        };
        let (compute_image, compute_stats) =
            common::gpu_image(&context, &mut renderer, &frame, W, H, &compute);
        // The compute mode ray-casts its crossings as the CPU renderer does (in f32) and
        // integrates lit intervals directly as it does; its bound is the issue's: within 1%,
        // and no worse than 1.5× the exact mode (or 1e-3, below which both are f32 rounding).
        let c_bound = 0.01f64.min((1.5 * e).max(1e-3));
        let c = common::relative_rmse(
            &format!("{name}-compute"),
            &compute_image,
            &expected,
            c_bound,
        );
        eprintln!(
            "{name}: compute relative RMSE {c:.5} (bound {c_bound:.5}; {} tile-plane pairs, {} \
             inconsistent walks, {} overflowed walks)",
            compute_stats.tile_pairs,
            compute_stats.inconsistent_walks,
            compute_stats.pixel_overflow
        );
        if c.is_nan() || c > c_bound {
            failures.push(format!("{name} compute mode: {c:.5} > {c_bound:.5}"));
        }
        if compute_stats.inconsistent_walks > 0 || compute_stats.pixel_overflow > 0 {
            failures.push(format!(
                "{name} compute mode: {} inconsistent and {} overflowed walks",
                compute_stats.inconsistent_walks, compute_stats.pixel_overflow
            ));
        }
        let p = common::relative_rmse(
            &format!("{name}-paper"),
            &paper_image,
            &expected,
            f64::INFINITY,
        );
        eprintln!(
            "{name}: exact relative RMSE {e:.5}, paper {p:.4} ({} planes, {} crossings, {} \
             negative walks, {} pixel overflows; mean radiance gpu {:.4e} cpu {:.4e}; cpu {cpu_s:.1} s)",
            stats.shadow_planes,
            stats.list_nodes,
            stats.inconsistent_walks,
            stats.pixel_overflow,
            mean(&actual),
            mean(&expected)
        );
        if let Ok(which) = std::env::var("CREPUSCULAR_WORST") {
            let actual = match which.as_str() {
                "paper" => &paper_image,
                "compute" => &compute_image,
                _ => &actual,
            };
            let mut errs: Vec<(f32, usize)> = actual
                .rgb
                .iter()
                .zip(&expected.rgb)
                .enumerate()
                .map(|(i, (a, b))| ((0..3).map(|c| (a[c] - b[c]).powi(2)).sum::<f32>(), i))
                .collect();
            errs.sort_by(|a, b| b.0.total_cmp(&a.0));
            let total: f32 = errs.iter().map(|e| e.0).sum();
            let world = cpu::World::new(&frame);
            for &(e, i) in errs.iter().take(8) {
                let (px, py) = ((i % W as usize) as u32, (i / W as usize) as u32);
                let ray = frame.camera.primary_ray(px, py, W, H);
                let hit = world.closest_hit(ray.origin, ray.direction).map(|h| h.t);
                let near: Vec<f32> = [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)]
                    .iter()
                    .map(|(dx, dy)| {
                        let (x, y) = ((px as i32 + dx) as usize, (py as i32 + dy) as usize);
                        expected.rgb[y * W as usize + x][0]
                    })
                    .collect();
                eprintln!("  cpu hit t {hit:?}, cpu neighbours (red) {near:?}");
                eprintln!(
                    "  pixel ({}, {}): share {:.3} gpu {:?} cpu {:?}",
                    i % W as usize,
                    i / W as usize,
                    e / total,
                    actual.rgb[i],
                    expected.rgb[i]
                );
            }
        }
        if std::env::var_os("CREPUSCULAR_WRITE").is_some() {
            common::relative_rmse(&format!("{name}-exact"), &actual, &expected, -1.0);
            common::relative_rmse(&format!("{name}-paper"), &paper_image, &expected, -1.0);
            common::relative_rmse(
                &format!("{name}-paper-vs-exact"),
                &paper_image,
                &actual,
                -1.0,
            );
        }
        if e.is_nan() || e > 0.01 {
            failures.push(format!("{name}: {e:.4}"));
        }
        // Where the paper's assumptions hold — one convex caster under a spot, so along every
        // view ray the per-edge order of §5.1.4 is the per-pixel order — paper mode is the exact
        // method and is held to the same bound. (Measured 1e−5; other scenes: 0.1–4%, printed.)
        if *name == "sphere-spot" && (p.is_nan() || p > 0.01) {
            failures.push(format!("{name} paper mode: {p:.4}"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
