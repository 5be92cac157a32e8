//! One renderer kept across frames of different scenes, sizes and shadow modes draws each frame
//! as a fresh renderer does. The renderer keeps its targets, frame buffers, caster and
//! silhouette caches, the last frame's vertex arrays (refilled, not reallocated) and, while no
//! drawn object moved, its uploaded drawn triangles; anything left over from an earlier frame
//! would show here as a difference.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

use gpu::{RenderOptions, Renderer, ShadowMode};

#[test]
fn a_reused_renderer_draws_what_a_fresh_one_draws() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    // Each scene is loaded once, so frames of one scene share its meshes as an animation's
    // do: the drawn triangles of a frame whose objects did not move are kept, not rebuilt.
    let scenes: std::collections::HashMap<&str, scene::Scene> = ["two-pens", "sphere-spot"]
        .into_iter()
        .map(|n| (n, scene::builtin::load(n).unwrap()))
        .collect();
    let hide_sphere = |f: &mut scene::Frame| f.objects[0].visible = false;
    let keep = |_: &mut scene::Frame| {};
    type Tweak<'a> = &'a dyn Fn(&mut scene::Frame);
    let frames: [(&str, f64, u32, u32, ShadowMode, Tweak); 7] = [
        ("two-pens", 0.0, 64, 48, ShadowMode::Exact, &keep),
        // Fewer casters and planes than the frame before, then more again.
        ("sphere-spot", 0.0, 64, 48, ShadowMode::Exact, &keep),
        // Nothing moved: the kept triangles are drawn.
        ("sphere-spot", 0.0, 64, 48, ShadowMode::Paper, &keep),
        // One object fewer drawn (it still casts its shadow).
        ("sphere-spot", 0.0, 64, 48, ShadowMode::Exact, &hide_sphere),
        ("two-pens", 0.5, 64, 48, ShadowMode::Paper, &keep),
        ("two-pens", 0.5, 48, 40, ShadowMode::Exact, &keep),
        ("sphere-spot", 0.0, 64, 48, ShadowMode::Paper, &keep),
    ];
    let mut kept = Renderer::new(&context);
    for (name, time, w, h, shadow_mode, tweak) in frames {
        let mut frame = scenes[name].frame(time);
        tweak(&mut frame);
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

/// A crossing-list pool of one node per pixel overflows on two-pens (several crossings per
/// pixel in the pens' shadows): `render` grows it and renders again until nothing is
/// dropped, and the grown pool is kept, so the next `render_frame` drops nothing either.
#[test]
fn an_overflowing_pool_grows_until_the_frame_is_whole() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let frame = scene::builtin::load("two-pens").unwrap().frame(0.0);
    let (w, h) = (64, 48);
    let small = RenderOptions {
        nodes_per_pixel: 1,
        ..Default::default()
    };
    let mut grown = Renderer::new(&context);
    let first = grown.render_frame(&context, &frame, w, h, &small).unwrap();
    assert!(
        first.list_overflow > 0,
        "one node per pixel must overflow on two-pens ({} nodes written)",
        first.list_nodes
    );
    let (image, stats) = grown.render(&context, &frame, w, h, &small).unwrap();
    assert_eq!(
        stats.list_overflow, 0,
        "render returned a frame that dropped crossings"
    );
    let again = grown.render_frame(&context, &frame, w, h, &small).unwrap();
    assert_eq!(again.list_overflow, 0, "the grown pool was not kept");
    let (roomy, _) = Renderer::new(&context)
        .render(&context, &frame, w, h, &RenderOptions::default())
        .unwrap();
    let a = cpu::Image::from_pixels(w as usize, h as usize, image).unwrap();
    let b = cpu::Image::from_pixels(w as usize, h as usize, roomy).unwrap();
    let m = cpu::diff::compare(&a, &b).unwrap();
    // Same crossings, same draws: only the order of ties among a pixel's crossings may differ.
    assert!(
        m.relative_rmse <= 1e-6,
        "grown pool against a roomy one: {m:?}"
    );
}
