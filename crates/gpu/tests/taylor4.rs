//! The paper's Taylor-4 evaluator in the GPU renderer against its CPU twin.
//!
//! With `taylor4`, both renderers use the degree-4 expansion where its assumptions hold (a
//! global-medium piece whose light paths meet no bounded medium; a bounded-medium piece alone
//! on its light paths, with the paper's constant R) and Gauss–Legendre 16 with exact light
//! paths elsewhere. The GPU sums Γ(O → X_k) with signs, the CPU renderer's
//! `LitIntegration::Differences`, so that is the oracle here: the two then evaluate the same
//! expansion over the same segments, in f32 and f64.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

mod common;

use gpu::gamma::GpuMethod;
use gpu::{RenderOptions, Renderer};

const W: u32 = 256;
const H: u32 = 192;

fn cpu_taylor4(frame: &scene::Frame) -> cpu::Image {
    let world = cpu::World::new(frame);
    let options = cpu::AnalyticOptions {
        method: scatter::Method::Taylor4,
        lit: cpu::LitIntegration::Differences,
        ..cpu::AnalyticOptions::default()
    };
    cpu::analytic::render(&world, W as usize, H as usize, &options).0
}

#[test]
fn gpu_taylor4_matches_the_cpu_taylor4_and_differs_from_gl16_where_the_paper_is_wrong() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let mut renderer = Renderer::new(&context);
    let taylor4 = RenderOptions {
        method: GpuMethod::Taylor4,
        ..RenderOptions::default()
    };
    let mut failures = Vec::new();
    // sphere-spot: isotropic global fog; three-media: bounded media (boxes and a sphere) with
    // constant R; bunny-fog: forward-scattering fog, where Taylor-4 is far from the truth.
    for name in ["sphere-spot", "three-media", "bunny-fog"] {
        let frame = scene::builtin::load(name)
            .expect("built-in scene")
            .frame(0.0);
        let expected = cpu_taylor4(&frame);
        let (actual, _) = common::gpu_image(&context, &mut renderer, &frame, W, H, &taylor4);
        let e = common::relative_rmse(&format!("{name}-taylor4"), &actual, &expected, 0.01);
        let (gl16, _) = common::gpu_image(
            &context,
            &mut renderer,
            &frame,
            W,
            H,
            &RenderOptions::default(),
        );
        let d = common::relative_rmse(&format!("{name}-taylor4-vs-gl16"), &actual, &gl16, 1e9);
        eprintln!("{name}: gpu taylor4 vs cpu taylor4 {e:.2e}; gpu taylor4 vs gpu gl16 {d:.2e}");
        // Same expansion on both sides; the differences are rasterized-vs-ray-cast edge pixels
        // and f32 rounding, as for gl16 (tests/scenes.rs), so the same 1% bound.
        if e.is_nan() || e > 0.01 {
            failures.push(format!("{name}: {e:.4}"));
        }
        // Forward scattering (HG g = 0.3) puts Taylor-4 several percent off on bunny-fog
        // (docs/math.md §8): the GPU image must sit much closer to the CPU Taylor-4 image than to
        // the GPU gl16 one. A GPU path that still ran gl16 would invert the ratio (gl16 agrees
        // with the CPU within 2.6e-3 there, tests/scenes.rs).
        if name == "bunny-fog" && (d.is_nan() || d <= 5.0 * e) {
            failures.push(format!(
                "{name}: taylor4 is {d:.4} from gl16, not 5x its {e:.4} from the CPU taylor4"
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
