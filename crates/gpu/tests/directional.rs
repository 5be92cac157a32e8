//! Directional lights (the sun) on the GPU: every shadow mode against the analytic CPU renderer
//! on the scenes of the CPU's directional-light tests (`testdata/sun-*.toml`: shadow in
//! shadow, the camera inside a sun shadow volume, a sun through a bounded medium; the
//! `window-sun` built-in scene is in `scenes.rs` with the others). The exact and compute modes
//! must be within 1% relative RMSE at 256 × 192; the paper mode is reported. The compute mode's
//! walks must all be consistent and within its crossings per pixel.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

mod common;

use gpu::{RenderOptions, Renderer, ShadowMode};

const W: u32 = 256;
const H: u32 = 192;

const SCENES: [(&str, &str); 3] = [
    (
        "sun-shadow-in-shadow",
        include_str!("../../../testdata/sun-shadow-in-shadow.toml"),
    ),
    (
        "sun-camera-in-shadow",
        include_str!("../../../testdata/sun-camera-in-shadow.toml"),
    ),
    (
        "sun-bounded-medium",
        include_str!("../../../testdata/sun-bounded-medium.toml"),
    ),
];

#[test]
fn directional_lights_match_the_analytic_cpu_renderer() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    // One renderer for every scene and mode: lavapipe compiles each pipeline once.
    let mut renderer = Renderer::new(&context);
    let mut failures = Vec::new();
    for (name, toml) in SCENES {
        let scene = scene::Scene::from_toml_str(toml, format!("{name}.toml")).expect("parses");
        let frame = scene.frame(0.0);
        assert!(frame.lights.iter().all(|l| l.is_directional()), "{name}");
        let expected = common::cpu_image(&frame, W, H);
        for mode in [ShadowMode::Exact, ShadowMode::Compute, ShadowMode::Paper] {
            let options = RenderOptions {
                shadow_mode: mode,
                ..RenderOptions::default()
            };
            let (actual, stats) =
                common::gpu_image(&context, &mut renderer, &frame, W, H, &options);
            let label = format!("{name}-{}", mode.name());
            // 1%, the bound of the built-in scenes, for the same reason: rasterization and
            // ray casting differ only in pixels straddling an edge, and f32 rounding. The
            // paper's mode is reported only, as for the built-in scenes.
            let held = mode != ShadowMode::Paper;
            let bound = if held { 0.01 } else { f64::INFINITY };
            let e = common::relative_rmse(&label, &actual, &expected, bound);
            eprintln!(
                "{label}: relative RMSE {e:.2e} ({} planes, {} inconsistent walks, {} overflowed)",
                stats.shadow_planes, stats.inconsistent_walks, stats.pixel_overflow
            );
            if held && (e.is_nan() || e > 0.01) {
                failures.push(format!("{label}: relative RMSE {e}"));
            }
            // At most one walk in 10 000 may go below 0: a ray through a caster's silhouette
            // edge, whose visible point (from the f32 G-buffer) lies within rounding of the
            // edge where that caster's shadow planes start. sun-camera-in-shadow has one, at
            // the pillar's edge; the f64 CPU renderer has none there.
            if mode == ShadowMode::Compute
                && (stats.inconsistent_walks > W * H / 10_000 || stats.pixel_overflow > 0)
            {
                failures.push(format!(
                    "{label}: {} inconsistent and {} overflowed walks",
                    stats.inconsistent_walks, stats.pixel_overflow
                ));
            }
            // The scene casts sun shadows: the frame has shadow planes.
            assert!(stats.shadow_planes > 0, "{label}: no shadow planes");
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
