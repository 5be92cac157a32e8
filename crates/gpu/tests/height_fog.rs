//! Exponential height fog on the GPU (docs/math.md §12): every shadow mode against the analytic
//! CPU renderer on the scenes of the CPU's height-fog tests (`testdata/height-*.toml`: a point
//! light in ground fog seen at grazing angles, the camera above a dense thin fog with a low sun
//! and a lamp) and the `valley-fog` built-in scene (a terrain, trees, a low sun and a lantern),
//! at 256 × 192, each within 1% relative RMSE; the compute mode's walks must be consistent.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

mod common;

use gpu::{RenderOptions, Renderer, ShadowMode};

const W: u32 = 256;
const H: u32 = 192;

const SCENES: [(&str, &str); 2] = [
    (
        "height-point-light",
        include_str!("../../../testdata/height-point-light.toml"),
    ),
    (
        "height-camera-above",
        include_str!("../../../testdata/height-camera-above.toml"),
    ),
];

#[test]
fn height_fog_matches_the_analytic_cpu_renderer_in_every_mode() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let mut frames: Vec<(String, scene::Frame)> = SCENES
        .iter()
        .map(|(name, toml)| {
            let scene = scene::Scene::from_toml_str(toml, format!("{name}.toml")).expect("parses");
            (name.to_string(), scene.frame(0.0))
        })
        .collect();
    let valley = scene::builtin::load("valley-fog").expect("built-in scene loads");
    frames.push(("valley-fog".to_string(), valley.frame(0.0)));
    let only = std::env::var("CREPUSCULAR_SCENE").ok();
    // One renderer for every scene and mode: lavapipe compiles each pipeline once.
    let mut renderer = Renderer::new(&context);
    let mut failures = Vec::new();
    for (name, frame) in &frames {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        assert!(
            frame.medium.as_ref().is_some_and(|m| !m.is_homogeneous()),
            "{name}: the global medium is a height fog"
        );
        let t = std::time::Instant::now();
        let expected = common::cpu_image(frame, W, H);
        eprintln!("{name}: CPU {:.1?}", t.elapsed());
        for mode in [ShadowMode::Exact, ShadowMode::Compute, ShadowMode::Paper] {
            let options = RenderOptions {
                shadow_mode: mode,
                ..RenderOptions::default()
            };
            let t = std::time::Instant::now();
            let (actual, stats) = common::gpu_image(&context, &mut renderer, frame, W, H, &options);
            let gpu_time = t.elapsed();
            let label = format!("{name}-{}", mode.name());
            // 1%, the bound of the built-in scenes, for the same reason: rasterization and
            // ray casting differ only in pixels straddling an edge, and f32 rounding (the
            // height-fog evaluator's own error is ≤ 6e-4 relative, tests/height_gamma.rs).
            let e = common::relative_rmse(&label, &actual, &expected, 0.01);
            eprintln!(
                "{label}: relative RMSE {e:.2e} ({} planes, {} inconsistent walks, {} \
                 overflowed; GPU {gpu_time:.1?} with pipeline compilation)",
                stats.shadow_planes, stats.inconsistent_walks, stats.pixel_overflow
            );
            if e.is_nan() || e > 0.01 {
                failures.push(format!("{label}: relative RMSE {e}"));
            }
            if mode == ShadowMode::Compute
                && (stats.inconsistent_walks > W * H / 10_000 || stats.pixel_overflow > 0)
            {
                failures.push(format!(
                    "{label}: {} inconsistent and {} overflowed walks",
                    stats.inconsistent_walks, stats.pixel_overflow
                ));
            }
            assert!(stats.shadow_planes > 0, "{label}: no shadow planes");
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
