//! Spot lights with a soft edge (`soft_edge` > 0): the GPU renderer against the analytic CPU
//! renderer, which crates/cpu/tests/soft_spot.rs checks against the reference. Both split each
//! view ray at its crossings with the spot's inner and outer circular cones and integrate the
//! band with the emission factor at every Gauss–Legendre node; surfaces get the factor at P.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

mod common;

use gpu::{RenderOptions, Renderer, ShadowMode};

/// The largest size: at 192 × 144 one pixel on the sphere's rim (rasterized on the GPU,
/// ray-cast on the CPU) carried all of a 1.0% difference, for a hard spot as for a soft one.
const W: u32 = 256;
const H: u32 = 192;

/// A sphere under a spot light (cone 25°, soft edge `soft_edge`°) in HG fog over a floor
/// (`testdata/soft-spot.toml`, shared with the CPU test against the reference).
fn spot_frame(soft_edge: f64, camera: [f64; 3]) -> scene::Frame {
    let toml = include_str!("../../../testdata/soft-spot.toml")
        .replace("@SOFT_EDGE@", &format!("{soft_edge:?}"))
        .replace("@CAMERA@", &format!("{camera:?}"));
    scene::Scene::from_toml_str(&toml, "soft-spot.toml")
        .expect("scene parses")
        .frame(0.0)
}

#[test]
fn soft_spot_edges_match_the_cpu_renderer_in_both_shadow_modes() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let mut renderer = Renderer::new(&context);
    let side = [0.5, 2.0, 6.5];
    let mut failures = Vec::new();
    // Soft edge 10° of 25°, seen from the side; the whole cone soft (cos_inner = 1) with the
    // camera inside the beam.
    for (name, soft, camera) in [
        ("soft-10", 10.0, side),
        ("soft-all-inside", 25.0, [0.2, 1.2, 0.6]),
    ] {
        let frame = spot_frame(soft, camera);
        let expected = common::cpu_image(&frame, W, H);
        for mode in [ShadowMode::Exact, ShadowMode::Paper, ShadowMode::Compute] {
            let options = RenderOptions {
                shadow_mode: mode,
                ..RenderOptions::default()
            };
            let (actual, _) = common::gpu_image(&context, &mut renderer, &frame, W, H, &options);
            let label = format!("{name}-{}", mode.name());
            let e = common::relative_rmse(&label, &actual, &expected, 0.01);
            eprintln!("{label}: gpu vs cpu relative RMSE {e:.2e}");
            // One convex caster under a spot: the paper's order is exact here (as in
            // sphere-spot), so both modes get the built-in scenes' 1% bound (edge pixels and
            // f32 rounding).
            if e.is_nan() || e > 0.01 {
                failures.push(format!("{label}: {e:.4}"));
            }
        }
    }
    // The soft edge must change the GPU image, far beyond the 1% agreement above.
    let (soft, _) = common::gpu_image(
        &context,
        &mut renderer,
        &spot_frame(10.0, side),
        W,
        H,
        &RenderOptions::default(),
    );
    let (hard, _) = common::gpu_image(
        &context,
        &mut renderer,
        &spot_frame(0.0, side),
        W,
        H,
        &RenderOptions::default(),
    );
    let d = common::relative_rmse("soft-vs-hard", &soft, &hard, 1e9);
    eprintln!("soft vs hard: relative RMSE {d:.3}");
    if d.is_nan() || d < 0.05 {
        failures.push(format!("soft and hard spots differ by only {d:.4}"));
    }
    assert!(failures.is_empty(), "{failures:?}");
}
