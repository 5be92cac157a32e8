//! One renderer kept across frames of different scenes, sizes and shadow modes draws each frame
//! as a fresh renderer does. The renderer keeps its targets, frame buffers, caster and
//! silhouette caches and the last frame's vertex arrays (refilled, not reallocated); anything
//! left over from an earlier frame would show here as a difference.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

use gpu::{RenderOptions, Renderer, ShadowMode};

#[test]
fn a_reused_renderer_draws_what_a_fresh_one_draws() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let frames = [
        ("two-pens", 0.0, 64, 48, ShadowMode::Exact),
        // Fewer casters and planes than the frame before, then more again.
        ("sphere-spot", 0.0, 64, 48, ShadowMode::Exact),
        ("two-pens", 0.5, 64, 48, ShadowMode::Paper),
        ("two-pens", 0.5, 48, 40, ShadowMode::Exact),
        ("sphere-spot", 0.0, 64, 48, ShadowMode::Paper),
    ];
    let mut kept = Renderer::new(&context);
    for (name, time, w, h, shadow_mode) in frames {
        let frame = scene::builtin::load(name).unwrap().frame(time);
        let options = RenderOptions {
            shadow_mode,
            ..Default::default()
        };
        let (reused, stats) = kept.render(&context, &frame, w, h, &options).unwrap();
        let (fresh, _) = Renderer::new(&context)
            .render(&context, &frame, w, h, &options)
            .unwrap();
        let a = cpu::Image::from_pixels(w as usize, h as usize, reused).unwrap();
        let b = cpu::Image::from_pixels(w as usize, h as usize, fresh).unwrap();
        let m = cpu::diff::compare(&a, &b).unwrap();
        // The same frame gives the same draws in the same order, so the same f32 sums; the
        // bound leaves room only for the order of ties among a pixel's crossings.
        assert!(
            m.relative_rmse <= 1e-6,
            "{name} t={time} {w}x{h} {shadow_mode:?}: reused against fresh {m:?}"
        );
        assert!(stats.shadow_planes > 0, "{name}: no shadow planes");
        assert!(a.rgb.iter().any(|p| p[1] > 0.01), "{name}: black frame");
    }
}
