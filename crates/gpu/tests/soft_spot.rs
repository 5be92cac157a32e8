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

/// A view ray that passes 2 mm from the light, seen from outside the cone (76° off its axis): its
/// stretch near S inside the cone carries most of the pixel's light (∫ dx/r² over it is about
/// Δφ / h). The crossings with the two cones were solved from the camera, 6.6 m away, where
/// b'² − AC cancels below f32's spacing: the outer cone's crossings were lost and the inner
/// cone's moved by half a millimetre (bunny-fog's pixel (359, 22) at 800 × 600, whose ray passes
/// 2.5 mm from its spot, lost all 233 of its light). They are now solved from the line's closest
/// point to S.
#[test]
fn a_ray_passing_millimetres_from_a_soft_spot_gets_its_light() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let mut renderer = Renderer::new(&context);
    let mut frame = spot_frame(10.0, [0.5, 3.0, 6.5]);
    // An odd size puts the image centre, the look-at point's projection, on a pixel centre.
    let (w, h) = (255u32, 191u32);
    let (px, py) = (w / 2, h / 2);
    let s = frame.lights[0].position;
    let spot = frame.lights[0].spot.clone().expect("a spot light");
    let eye = frame.camera.position();
    let to_s = (s - eye).normalize();
    // Offset toward the axis across the line of sight, so that the ray's closest point to S is
    // inside the cone while the camera is outside it.
    let across = (spot.direction - spot.direction.dot(to_s) * to_s).normalize();
    let miss = 2e-3;
    let camera = &frame.camera;
    frame.camera = scene::Camera::new(
        eye,
        s + miss * across,
        glam::DVec3::Y,
        camera.fov_y_deg(),
        [w, h],
        camera.near(),
        camera.far(),
    )
    .expect("camera");
    let ray = frame.camera.primary_ray(px, py, w, h);
    let along = (s - ray.origin).dot(ray.direction);
    let closest = ray.origin + along * ray.direction;
    let distance = (closest - s).length();
    assert!(
        (distance - miss).abs() < 1e-2 * miss,
        "the ray misses S by {distance} m"
    );
    assert_eq!(
        spot.falloff((eye - s).normalize()),
        0.0,
        "camera in the cone"
    );
    assert!(
        spot.falloff((closest - s).normalize()) > 0.0,
        "the ray's closest point to S is outside the cone"
    );
    let expected = common::cpu_image(&frame, w, h);
    let centre = expected.get(px as usize, py as usize);
    let neighbours: f32 = [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)]
        .iter()
        .map(|&(dx, dy)| expected.get((px as i32 + dx) as usize, (py as i32 + dy) as usize)[0])
        .sum::<f32>()
        / 4.0;
    eprintln!("cpu pixel {centre:?}, its four neighbours' mean red {neighbours}");
    // Measured: 140 against 1.9, a factor of 75.
    assert!(
        centre[0] > 5.0 * neighbours,
        "the light near S should dominate the pixel: {centre:?} vs {neighbours}"
    );
    let mut failures = Vec::new();
    for mode in [ShadowMode::Exact, ShadowMode::Paper, ShadowMode::Compute] {
        let options = RenderOptions {
            shadow_mode: mode,
            ..RenderOptions::default()
        };
        let (actual, _) = common::gpu_image(&context, &mut renderer, &frame, w, h, &options);
        let got = actual.get(px as usize, py as usize);
        eprintln!("{}: gpu pixel {got:?}, cpu {centre:?}", mode.name());
        // The near-S light goes as 1/h, and f32 resolves the 2 mm miss h to about
        // |OS| · 6e-8 / 2 mm ≈ 2e-4 (the GPU's own ray direction, the distance from S to the
        // line, the crossings); measured 1.2e-5. 1e-3 leaves a factor of 5 over the estimate.
        for c in 0..3 {
            let e = (f64::from(got[c]) - f64::from(centre[c])).abs() / f64::from(centre[c]);
            if e.is_nan() || e > 1e-3 {
                failures.push(format!(
                    "{} channel {c}: {got:?} vs {centre:?}",
                    mode.name()
                ));
                break;
            }
        }
        let label = format!("near-s-{}", mode.name());
        let e = common::relative_rmse(&label, &actual, &expected, 0.01);
        if e.is_nan() || e > 0.01 {
            failures.push(format!("{label}: image relative RMSE {e:.4}"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}
