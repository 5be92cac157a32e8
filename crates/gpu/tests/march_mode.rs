//! March mode (`ShadowMode::March`, the engines' baseline of shadow maps and a ray march)
//! against the analytic CPU renderer, which crates/cpu/tests checks against the reference
//! renderer to about 1e-4, so it stands in for the reference here at a fraction of the time.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

mod common;

use gpu::{MarchOptions, RenderOptions, Renderer, ShadowMode};

const W: u32 = 160;
const H: u32 = 120;

fn march(steps: u32, map_size: u32) -> RenderOptions {
    RenderOptions {
        shadow_mode: ShadowMode::March,
        march: MarchOptions {
            steps,
            map_size,
            pcf: true,
        },
        ..RenderOptions::default()
    }
}

/// The error falls as the steps grow from 8 to 128, and at 128 steps with 2048² maps it is
/// within the bound below. Measured on lavapipe (Mesa 22.3.6), relative RMSE against the CPU
/// renderer at 160 × 120, steps 8 / 32 / 128: sphere-spot 7.1% / 1.7% / 0.74%, stacked-planes
/// 5.1% / 1.4% / 0.69%. What is left at 128 steps is not the march's: on sphere-spot 48% of it
/// is two pixels on the sphere's rim, which the GPU rasterizes onto the sphere and the CPU's ray
/// misses (every GPU mode has them), and 17% the pixel holding the lamp, where the in-scattering
/// peaks as 1/h.
#[test]
fn march_mode_converges_to_the_reference_as_the_steps_grow() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let mut renderer = Renderer::new(&context);
    let mut failures = Vec::new();
    for name in ["sphere-spot", "stacked-planes"] {
        let frame = scene::builtin::load(name).expect("built-in").frame(0.0);
        let expected = common::cpu_image(&frame, W, H);
        let mut errors = Vec::new();
        for steps in [8, 16, 32, 64, 128] {
            let options = march(steps, 2048);
            let (actual, stats) =
                common::gpu_image(&context, &mut renderer, &frame, W, H, &options);
            assert_eq!(stats.shadow_planes, 0, "march mode builds no shadow plane");
            let label = format!("{name}-march-{steps}");
            let e = common::relative_rmse(&label, &actual, &expected, 0.1);
            eprintln!("{label}: relative RMSE against the cpu renderer {e:.4}");
            errors.push((steps, e));
        }
        // Falls from each step count to the next one up. The jitter is a fixed pattern per
        // pixel, so the only noise between two counts is the pattern's alignment with the
        // shadows: 10% of slack covers it (the measured falls are 1.6× to 4× per step).
        for w in errors.windows(2) {
            let ((n0, e0), (n1, e1)) = (w[0], w[1]);
            if e1.is_nan() || e1 > 1.1 * e0 {
                failures.push(format!(
                    "{name}: {n1} steps {e1:.4} against {n0} steps {e0:.4}"
                ));
            }
        }
        let (first, last) = (errors[0].1, errors[errors.len() - 1].1);
        if last.is_nan() || last >= 0.5 * first {
            failures.push(format!("{name}: 128 steps {last:.4}, 8 steps {first:.4}"));
        }
        // Twice the measured 0.74% (rim pixels and the lamp's pixel move with the
        // rasterizer), within the 3%.
        if last.is_nan() || last > 0.015 {
            failures.push(format!("{name}: 128 steps, 2048² maps: {last:.4} > 0.015"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The shadow map's resolution is what limits the shadow edges: at 128 steps a 2048² map is no
/// worse than a 512² one on a scene whose shadows fill the frame.
#[test]
fn larger_shadow_maps_are_no_worse() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let mut renderer = Renderer::new(&context);
    let frame = scene::builtin::load("stacked-planes")
        .expect("built-in")
        .frame(0.0);
    let expected = common::cpu_image(&frame, W, H);
    let mut errors = Vec::new();
    for size in [512, 2048] {
        let (actual, _) =
            common::gpu_image(&context, &mut renderer, &frame, W, H, &march(128, size));
        let e = common::relative_rmse(&format!("maps-{size}"), &actual, &expected, 0.1);
        eprintln!("stacked-planes, 128 steps, {size}² maps: {e:.4}");
        errors.push(e);
    }
    assert!(errors[1] <= errors[0] * 1.02, "{errors:?}");
}

/// Where no shadow exists, march mode and the exact mode draw the same radiometry: a point
/// light (sphere-spot's spot turned into a point light), bounded media (three-media) and height
/// fog with a sun and a lantern (valley-fog), none of their objects casting. Bound 1%, the
/// issue's, at 64 steps. Measured at 160 × 120: sphere-spot 0.48%, three-media 0.07%,
/// valley-fog 0.29% with the sun's transmittance-warped steps (1.65% when they were equal
/// lengths out to 12 optical depths; 1.27% at 16 warped steps, 0.07% at 256).
#[test]
fn without_shadows_march_mode_matches_the_exact_mode() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let mut renderer = Renderer::new(&context);
    let mut failures = Vec::new();
    for (name, steps) in [("sphere-spot", 64), ("three-media", 64), ("valley-fog", 64)] {
        let mut frame = scene::builtin::load(name).expect("built-in").frame(0.0);
        for o in &mut frame.objects {
            o.casts_shadow = false;
        }
        for l in &mut frame.lights {
            // A hard spot's cone is a caster of the exact modes: turn it into a point light.
            if l.spot.as_ref().is_some_and(|s| !s.has_soft_edge()) {
                l.spot = None;
            }
        }
        let (exact, _) = common::gpu_image(
            &context,
            &mut renderer,
            &frame,
            W,
            H,
            &RenderOptions::default(),
        );
        let (marched, stats) =
            common::gpu_image(&context, &mut renderer, &frame, W, H, &march(steps, 1024));
        assert_eq!(stats.shadow_planes, 0);
        let e = common::relative_rmse(&format!("{name}-noshadow"), &marched, &exact, 0.01);
        eprintln!("{name} without shadows: march {steps} against exact {e:.4}");
        if e.is_nan() || e > 0.01 {
            failures.push(format!("{name}: {e:.4}"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A march-mode frame binds no stencil and no per-pixel list, and its options are checked.
#[test]
fn march_mode_uses_shadow_maps_only_and_checks_its_options() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let mut renderer = Renderer::new(&context);
    let frame = scene::builtin::load("sphere-spot")
        .expect("built-in")
        .frame(0.0);
    let (_, stats) = renderer
        .render(&context, &frame, 32, 24, &march(16, 256))
        .expect("render");
    assert!(!stats.passes.is_empty());
    for p in &stats.passes {
        assert!(!p.stencil, "{} uses the stencil", p.label);
        for r in &p.resources {
            assert!(
                !r.contains("crossing") && !r.contains("heads") && !r.contains("tile"),
                "{} binds {r}",
                p.label
            );
        }
    }
    for bad in [march(0, 256), march(16, 8), march(100_000, 256)] {
        let err = renderer
            .render(&context, &frame, 32, 24, &bad)
            .expect_err("bad march options");
        assert!(
            err.to_string().contains("march steps") || err.to_string().contains("shadow-map"),
            "{err}"
        );
    }
}

#[test]
fn march_work_counters_match_a_hand_count_and_repeat() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("crepuscular-march-quad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let frame = common::quad_frame(&dir);
    let mut renderer = Renderer::new(&context);
    let counted = |renderer: &mut Renderer, frame: &scene::Frame, w: u32, h: u32| {
        let options = RenderOptions {
            work: true,
            ..march(16, 64)
        };
        let (_, stats) = renderer
            .render(&context, frame, w, h, &options)
            .expect("render");
        stats.work.expect("work counters were asked for")
    };
    let work = counted(&mut renderer, &frame, 4, 4);
    // By hand: every pixel's ray runs through the global fog to the background, so the march
    // takes its 16 samples, each with one lookup in the point light's cube map (every direction
    // from the light falls inside one face); the background has no surface to look up. The
    // cube has 6 layers of 64² texels; only the −Y face draws the quad's 2 triangles, since
    // the quad lies 5 below the light and reaches 3 to each side, within 45° of straight down.
    let exact = |v: u32| gpu::Distribution {
        mean: f64::from(v),
        p99: v,
        max: v,
    };
    assert_eq!(work.mode, ShadowMode::March);
    assert_eq!(work.samples_per_pixel, Some(exact(16)));
    assert_eq!(work.map_lookups_per_pixel, Some(exact(16)));
    assert_eq!(
        work.shadow_maps,
        Some(gpu::MapWork {
            layers: 6,
            triangles: 2,
            texels: 6 * 64 * 64,
        })
    );
    assert_eq!(work.gamma_per_pixel, exact(0));
    assert_eq!(work.flip_surfaces, 0);
    assert_eq!(work.tile_pairs, None);
    // The same frame counts the same work, and so does a spot-lit scene with surfaces after
    // another frame in between: there a sample outside the cone makes no lookup, and a lit
    // surface makes one more.
    let spot = scene::builtin::load("sphere-spot").unwrap().frame(0.0);
    let first = counted(&mut renderer, &spot, 32, 24);
    assert_eq!(counted(&mut renderer, &frame, 4, 4), work);
    assert_eq!(counted(&mut renderer, &spot, 32, 24), first);
    let (samples, lookups) = (
        first.samples_per_pixel.unwrap(),
        first.map_lookups_per_pixel.unwrap(),
    );
    assert_eq!(samples.max, 16);
    assert!(samples.mean > 1.0 && lookups.mean > 1.0, "{first:?}");
    assert!(lookups.max <= samples.max + 1, "{first:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
