//! The compute mode beyond image agreement (tests/scenes.rs and tests/special_cases.rs hold it
//! to the CPU renderer): what its passes use, its work counters, and its walks along rays that
//! pass exactly through lines shared by neighbouring shadow planes.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

mod common;

use gpu::{RenderOptions, Renderer, ShadowMode};

fn options(mode: ShadowMode, work: bool) -> RenderOptions {
    RenderOptions {
        shadow_mode: mode,
        work,
        ..RenderOptions::default()
    }
}

#[test]
fn compute_mode_uses_no_stencil_and_no_per_pixel_lists() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let mut renderer = Renderer::new(&context);
    let frame = scene::builtin::load("sphere-spot").unwrap().frame(0.0);
    let list = |r: &gpu::PassRecord| r.resources.iter().any(|n| n.contains("crossing-list"));
    // The record is made where the passes are encoded: the exact mode's shows its stencil
    // volumes and crossing lists, so the check below could see them.
    let (_, exact) = common::gpu_image(
        &context,
        &mut renderer,
        &frame,
        64,
        48,
        &options(ShadowMode::Exact, false),
    );
    assert!(exact.passes.iter().any(|p| p.stencil));
    assert!(exact.passes.iter().any(list));
    let (_, stats) = common::gpu_image(
        &context,
        &mut renderer,
        &frame,
        64,
        48,
        &options(ShadowMode::Compute, false),
    );
    let labels: Vec<&str> = stats.passes.iter().map(|p| p.label).collect();
    assert_eq!(
        labels,
        [
            "depth pre-pass",
            "compute: bin flip surfaces",
            "compute: shade"
        ],
        "{:#?}",
        stats.passes
    );
    for p in &stats.passes {
        assert!(!p.stencil, "{} uses the stencil", p.label);
        assert!(!list(p), "{} binds a crossing list", p.label);
        assert!(
            p.resources.iter().all(|r| !r.contains("stencil")),
            "{}: {:?}",
            p.label,
            p.resources
        );
    }
    // Everything after the depth pre-pass is compute.
    assert!(stats.passes[1..].iter().all(|p| p.compute && !p.depth));
}

#[test]
fn work_counters_match_a_hand_count_and_repeat() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("crepuscular-quad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let frame = common::quad_frame(&dir);
    let mut renderer = Renderer::new(&context);
    let run = |renderer: &mut Renderer| {
        let (_, stats) = renderer
            .render(&context, &frame, 4, 4, &options(ShadowMode::Compute, true))
            .expect("render");
        stats.work.expect("work counters were asked for")
    };
    let work = run(&mut renderer);
    // By hand: the quad's four boundary edges face the light, so four shadow planes. The 4 × 4
    // image is one 16-pixel tile; the near- and far-edge planes cross it, the side planes lie
    // outside the view frustum (x ≥ 3 where the frustum, guard band included, reaches |x| <
    // 1.7), so 2 tile-plane pairs and 2 planes tested per pixel. Every ray crosses both: 2
    // crossings, and 2 lit intervals (camera → near plane, far plane → the background's far
    // end), so 2 Γ evaluations per pixel.
    let exact = |v: u32| gpu::Distribution {
        mean: f64::from(v),
        p99: v,
        max: v,
    };
    assert_eq!(work.flip_surfaces, 4);
    assert_eq!(work.tile_pairs, Some(2));
    assert_eq!(work.tested_per_pixel, Some(exact(2)));
    assert_eq!(work.crossings_per_pixel, Some(exact(2)));
    assert_eq!(work.gamma_per_pixel, exact(2));
    assert_eq!(work.overflowed_pixels, Some(0));
    // The exact mode on the same frame: each pixel is covered by one triangle of each of the
    // two crossed planes (2 fragments, a list of 2), and evaluates Γ(O → P) in stage 4 (the
    // background is lit at infinity) plus Γ at both transitions in the resolve: 3.
    let (_, exact_stats) = renderer
        .render(&context, &frame, 4, 4, &options(ShadowMode::Exact, true))
        .expect("render");
    let exact_work = exact_stats.work.expect("exact-mode work counters");
    assert_eq!(exact_work.flip_surfaces, 4);
    assert_eq!(exact_work.fragments_per_pixel, Some(exact(2)));
    assert_eq!(exact_work.resolve_list, Some(exact(2)));
    assert_eq!(exact_work.gamma_per_pixel, exact(3));
    assert_eq!(exact_work.tile_pairs, None);
    // The paper mode rasterizes the same two triangles per pixel, and evaluates Γ in stage 4
    // and at both crossings in front of the background's far end (its shader evaluates Γ at
    // every fragment it does not discard, whatever the stencil test then decides): 3.
    let (_, paper_stats) = renderer
        .render(&context, &frame, 4, 4, &options(ShadowMode::Paper, true))
        .expect("render");
    let paper_work = paper_stats.work.expect("paper-mode work counters");
    assert_eq!(paper_work.mode, ShadowMode::Paper);
    assert_eq!(paper_work.flip_surfaces, 4);
    assert_eq!(paper_work.fragments_per_pixel, Some(exact(2)));
    assert_eq!(paper_work.gamma_per_pixel, exact(3));
    assert_eq!(paper_work.resolve_list, None);
    // The same frame counts the same work, here and on a built-in scene with thousands of
    // planes, after other frames in between.
    assert_eq!(run(&mut renderer), work);
    let pens = scene::builtin::load("two-pens").unwrap().frame(0.25);
    let count = |renderer: &mut Renderer| {
        let (_, stats) = renderer
            .render(&context, &pens, 64, 48, &options(ShadowMode::Compute, true))
            .expect("render");
        stats.work.expect("work counters")
    };
    let first = count(&mut renderer);
    let _ = run(&mut renderer);
    assert_eq!(count(&mut renderer), first);
    assert!(first.tile_pairs.unwrap() > 1000, "{first:?}");
    // The paper and exact modes draw the same flip triangles (in another order), so they
    // rasterize the same fragments; the paper mode's counts repeat too.
    let counted = |renderer: &mut Renderer, mode| {
        let (_, stats) = renderer
            .render(&context, &pens, 64, 48, &options(mode, true))
            .expect("render");
        stats.work.expect("work counters")
    };
    let paper = counted(&mut renderer, ShadowMode::Paper);
    let exact_pens = counted(&mut renderer, ShadowMode::Exact);
    assert_eq!(paper.fragments_per_pixel, exact_pens.fragments_per_pixel);
    assert!(paper.fragments_per_pixel.unwrap().mean > 1.0, "{paper:?}");
    assert_eq!(counted(&mut renderer, ShadowMode::Paper), paper);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn rays_through_shared_plane_edges_are_counted_once() {
    // An axis-aligned box on the view axis, the light on the axis beyond it, seen head-on
    // through a square image of even size by a camera inside the box's shadow volume (count
    // 1). The box's light-facing face is its front, so its four shadow planes meet on the
    // lines from the light through the face's corners; those lines lie in the planes x = ±y
    // through the camera, which hold the pixel rays of the image's diagonals (their x and y
    // components are equal in f32 too, so an edge predicate of a corner line is exactly 0
    // there). Every diagonal ray that passes the box leaves the volume through a corner line:
    // counted by both planes that meet there, the walk goes below 0 (caught by the counter);
    // by neither, the backdrop behind the light stays dark.
    //
    // The box's front face is a fan of four triangles about an off-centre vertex, so that no
    // triangle edge lies along a diagonal or the view axis: with the usual two-triangle face
    // the exact counts of crossed light-facing triangles (the camera's, and the CPU oracle's at
    // its end points) would meet that shared edge and count it twice.
    let Some(context) = gpu::test_context() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("crepuscular-head-on-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("box.obj");
    std::fs::write(
        &obj,
        "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n\
         v 0.3 -0.1 1\n\
         f 9 5 6\nf 9 6 7\nf 9 7 8\nf 9 8 5\nf 1 4 3\nf 1 3 2\nf 2 3 7\nf 2 7 6\n\
         f 1 5 8\nf 1 8 4\nf 4 8 7\nf 4 7 3\nf 1 2 6\nf 1 6 5\n",
    )
    .unwrap();
    let toml = r#"
[camera]
position = [0.0, 0.0, -12.0]
look_at = [0.0, 0.0, 0.0]
fov_y = 36.0

[medium]
kt = [0.08, 0.08, 0.08]
albedo = [1.0, 1.0, 1.0]
phase = "isotropic"

[[lights]]
name = "lamp"
position = [0.0, 0.0, 6.0]
intensity = [80.0, 80.0, 80.0]

[[objects]]
name = "box"
mesh = "BOX"

[[objects]]
name = "wall"
box = { size = [60.0, 60.0, 0.2] }
translation = [0.0, 0.0, 12.0]
"#;
    let toml = toml.replace("BOX", &obj.display().to_string());
    let frame = scene::Scene::from_toml_str(&toml, "head-on.toml")
        .unwrap()
        .frame(0.0);
    let world = cpu::World::new(&frame);
    assert_eq!(world.shadow_count(0, frame.camera.position()), 1);
    let (w, h) = (128, 128);
    let expected = common::cpu_image(&frame, w, h);
    let mut renderer = Renderer::new(&context);
    let (actual, stats) = common::gpu_image(
        &context,
        &mut renderer,
        &frame,
        w,
        h,
        &options(ShadowMode::Compute, false),
    );
    assert_eq!(stats.inconsistent_walks, 0);
    assert_eq!(stats.pixel_overflow, 0);
    let e = common::relative_rmse("head-on-boxes-compute", &actual, &expected, 0.01);
    eprintln!("head-on boxes: compute against cpu relative RMSE {e:.2e}");
    assert!(e <= 0.01, "{e}");
    // Pixel by pixel on the diagonals: a crossing counted twice or dropped turns a lit ray
    // dark or a dark one lit, far more than f32 rounding (bound 2% of the pixel's value, or
    // 1e-4 of the image's brightest where the value is small).
    let peak = expected.rgb.iter().map(|p| p[0]).fold(0.0f32, f32::max);
    for i in 0..w as usize {
        for j in [i, w as usize - 1 - i] {
            let k = j * w as usize + i;
            let (a, b) = (actual.rgb[k][0], expected.rgb[k][0]);
            assert!(
                (a - b).abs() <= 0.02 * b.abs() + 1e-4 * peak,
                "pixel ({i}, {j}): gpu {a} cpu {b}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tiles_skip_surfaces_behind_their_visible_points() {
    // A box caster with the light between it and a wall that fills the view and casts no
    // shadow: the box's shadow volume lies beyond the wall, so every tile's farthest visible
    // point (on the wall, 5 away) is nearer than any crossing of its rays with the box's
    // shadow planes (beyond 14), and the binning lists none. Without the wall the same
    // surfaces are listed, and with it the image is the exact mode's.
    let Some(context) = gpu::test_context() else {
        return;
    };
    let toml = |wall: bool| {
        let mut s = String::from(
            r#"
[camera]
position = [0.0, 0.0, 10.0]
look_at = [0.0, 0.0, 0.0]
fov_y = 40.0
resolution = [32, 32]

[medium]
kt = [0.05, 0.05, 0.05]
albedo = [1.0, 1.0, 1.0]
phase = "isotropic"

[[lights]]
name = "lamp"
position = [0.0, 0.0, 0.0]
intensity = [50.0, 50.0, 50.0]

[[objects]]
name = "caster"
box = { size = [1.0, 1.0, 1.0] }
translation = [0.3, 0.2, -5.0]
"#,
        );
        if wall {
            s.push_str(
                r#"
[[objects]]
name = "wall"
box = { size = [40.0, 40.0, 0.2] }
translation = [0.0, 0.0, 5.0]
casts_shadow = false
"#,
            );
        }
        scene::Scene::from_toml_str(&s, "culling.toml")
            .expect("culling scene parses")
            .frame(0.0)
    };
    let mut renderer = Renderer::new(&context);
    let work = |renderer: &mut Renderer, frame: &scene::Frame, mode| {
        let (image, stats) =
            common::gpu_image(&context, renderer, frame, 32, 32, &options(mode, true));
        (image, stats.work.expect("work counters"))
    };
    let (_, open) = work(&mut renderer, &toml(false), ShadowMode::Compute);
    assert!(open.flip_surfaces >= 4, "{open:?}");
    assert!(open.tile_pairs.unwrap() > 0, "{open:?}");
    let walled = toml(true);
    let (image, culled) = work(&mut renderer, &walled, ShadowMode::Compute);
    assert_eq!(culled.flip_surfaces, open.flip_surfaces);
    assert_eq!(culled.tile_pairs, Some(0), "{culled:?}");
    assert_eq!(culled.tested_per_pixel.unwrap().max, 0);
    let (exact, _) = work(&mut renderer, &walled, ShadowMode::Exact);
    // Lit fog in front of the wall, so the comparison sees light. Each pixel is one lit
    // interval from O to P in both modes, evaluated by the same Γ code: they agree to f32
    // rounding (below 1e-5 on the special-case scenes), 1e-4 allows for it.
    assert!(exact.rgb.iter().map(|p| p[0] + p[1] + p[2]).sum::<f32>() > 0.0);
    let error = common::relative_rmse("culling-wall", &image, &exact, 1e-4);
    assert!(error < 1e-4, "compute against exact: {error}");
}
