//! The configurations the paper's stencil strategy does not handle by itself, GPU (exact and
//! compute modes) against the analytic CPU renderer, each within 1% relative RMSE:
//! * the camera inside a shadow volume (under a slab, looking out at the lit floor);
//! * the camera inside a bounded medium (a fog box around it, clear air outside);
//! * a light inside a bounded medium;
//! * overlapping shadow volumes from two casters and two lights (shadow in shadow, per light);
//! * an open mesh (the Utah teapot, 96 boundary edges) as a caster, whose back faces the
//!   light sees through an opening;
//! * a light inside a closed caster (drawn, and invisible) and inside the open teapot
//!   (`testdata/light-inside-*.toml`), where the casters' back faces bound the shadow
//!   (geometry::ShadowSides); the paper mode is reported, not held.
//!
//! The compute mode's walks must also all be consistent (none going below 0) and within its
//! 64 crossings per pixel.
//!
//! The scenes are in testdata/, shared with crates/cpu/tests/special_cases.rs, which holds the
//! CPU renderer to the reference on each of them.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

mod common;

use gpu::{RenderOptions, Renderer, ShadowMode};

const W: u32 = 192;
const H: u32 = 144;

fn check(name: &str, frame: &scene::Frame) {
    check_modes(name, frame, &[ShadowMode::Exact, ShadowMode::Compute]);
}

/// Renders `frame` in the exact and compute modes; the modes in `held` must be within 1% of
/// the CPU renderer, the others are reported.
fn check_modes(name: &str, frame: &scene::Frame, held: &[ShadowMode]) {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let expected = common::cpu_image(frame, W, H);
    let mut renderer = Renderer::new(&context);
    for mode in [ShadowMode::Exact, ShadowMode::Compute] {
        let options = RenderOptions {
            shadow_mode: mode,
            ..RenderOptions::default()
        };
        let (actual, stats) = common::gpu_image(&context, &mut renderer, frame, W, H, &options);
        let label = format!("{name}-{}", mode.name());
        let e = common::relative_rmse(&label, &actual, &expected, 0.01);
        eprintln!(
            "{label}: relative RMSE {e:.5} ({} planes, {} crossings, {} inconsistent walks)",
            stats.shadow_planes, stats.list_nodes, stats.inconsistent_walks
        );
        if !held.contains(&mode) {
            continue;
        }
        // Same bound as the built-in scenes, for the same reason: only pixels straddling an
        // edge differ between rasterization and ray casting.
        assert!(e <= 0.01, "{label}: relative RMSE {e}");
        if mode == ShadowMode::Compute {
            assert_eq!(stats.inconsistent_walks, 0, "{label}: inconsistent walks");
            assert_eq!(stats.pixel_overflow, 0, "{label}: overflowed walks");
        }
    }
}

#[test]
fn camera_inside_a_shadow_volume() {
    // The camera sits under a roof, inside its shadow volume (count 1 at the camera), looking
    // out at the lit floor, a pillar and the shaft boundary.
    let frame = testdata_frame("camera-in-shadow.toml", |t| t);
    let world = cpu::World::new(&frame);
    assert_eq!(
        world.shadow_count(0, frame.camera.position()),
        1,
        "camera must be in shadow"
    );
    check("camera-in-shadow", &frame);
}

#[test]
fn camera_inside_a_bounded_medium() {
    // A fog ball around the camera and the occluder, clear air outside; the light is outside
    // the ball, so light paths enter it. Then a box of about its size in its place, as
    // crates/cpu/tests/special_cases.rs also checks against the reference.
    let ball = "sphere = { center = [0.0, 1.5, 2.5], radius = 3.2 }";
    let block = "box = { min = [-3.2, -1.7, -0.7], max = [3.2, 4.7, 5.7] }";
    for (name, shape) in [("camera-in-medium", ball), ("camera-in-box-medium", block)] {
        let frame = testdata_frame("camera-in-medium.toml", |t| {
            assert!(t.contains(ball));
            t.replace(ball, shape)
        });
        assert!(frame.medium.is_none());
        assert!(frame.media[0].shape.contains(frame.camera.position()));
        check(name, &frame);
    }
}

#[test]
fn overlapping_shadow_volumes_of_two_casters_and_two_lights() {
    let frame = testdata_frame("two-casters-two-lights.toml", |t| t);
    // For each light, the floor point behind the ball's centre lies in the shadow volumes of
    // both casters (count 2), and the two lights' shadows differ.
    let world = cpu::World::new(&frame);
    let centre = glam::DVec3::new(0.3, 1.6, 0.2);
    for (light, l) in frame.lights.iter().enumerate() {
        let s = l.position;
        let below = s + (centre - s) * (s.y / (s.y - centre.y));
        assert_eq!(
            world.shadow_count(light, below),
            2,
            "light {light} at {below}"
        );
    }
    check("two-casters-two-lights", &frame);
}

#[test]
fn light_inside_a_bounded_medium() {
    let frame = testdata_frame("light-in-medium.toml", |t| t);
    assert!(frame.media[0].shape.contains(frame.lights[0].position));
    assert!(!frame.media[0].shape.contains(frame.camera.position()));
    check("light-in-medium", &frame);
}

#[test]
fn an_open_mesh_casts_its_shadow() {
    // The Utah teapot as distributed: 96 boundary edges (lid and spout openings), so its
    // silhouettes include boundary edges and its shadow volume is bounded as
    // geometry::silhouette documents for open meshes.
    let frame = testdata_frame("open-teapot.toml", |t| t);
    assert!(frame.objects.iter().any(|o| o.name == "teapot"));
    // The floor under the teapot sees the lamp, through the gap between lid and rim, across the
    // base's inside only: a back face. With the light-facing triangles' volume alone both GPU
    // modes drew a lit ring there (relative RMSE 3.66e-2; the CPU renderer, whose surface
    // shadows are shadow rays, was right and the reference confirms it to 7.2e-4); the back
    // faces' volume (geometry::ShadowSides::Both) shadows it.
    check_modes(
        "open-teapot",
        &frame,
        &[ShadowMode::Exact, ShadowMode::Compute],
    );
}

/// A testdata scene, with `edit` applied to its text.
fn testdata_frame(file: &str, edit: impl Fn(String) -> String) -> scene::Frame {
    let path = format!("{}/../../testdata/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = edit(std::fs::read_to_string(&path).expect("testdata scene"));
    scene::Scene::from_toml_str(&text, &path)
        .expect("scene parses")
        .frame(0.0)
}

/// Renders `frame` in the paper mode and reports its relative RMSE against the CPU renderer
/// (the paper's stencil rule is not held to the light-inside cases).
fn report_paper(name: &str, frame: &scene::Frame) {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let expected = common::cpu_image(frame, W, H);
    let mut renderer = Renderer::new(&context);
    let options = RenderOptions {
        shadow_mode: ShadowMode::Paper,
        ..RenderOptions::default()
    };
    let (actual, _) = common::gpu_image(&context, &mut renderer, frame, W, H, &options);
    let label = format!("{name}-paper");
    let e = common::relative_rmse(&label, &actual, &expected, 0.01);
    eprintln!("{label}: relative RMSE {e:.5} (reported, not held)");
}

#[test]
fn a_light_inside_a_closed_caster() {
    for visible in [true, false] {
        let frame = testdata_frame("light-inside-closed-caster.toml", |t| {
            t.replace("visible = true", &format!("visible = {visible}"))
        });
        let name = if visible {
            "caged-light-drawn"
        } else {
            "caged-light-invisible"
        };
        check(name, &frame);
        report_paper(name, &frame);
    }
}

#[test]
fn a_light_inside_an_open_caster() {
    let frame = testdata_frame("light-inside-open-caster.toml", |t| t);
    check("open-teapot-light-inside", &frame);
    report_paper("open-teapot-light-inside", &frame);
}
