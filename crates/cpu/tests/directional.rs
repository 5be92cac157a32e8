//! Directional lights (the sun) in the CPU renderers: the analytic renderer against a
//! hand-derived closed form, and against the reference renderer on the configurations the
//! method must get right for a light at infinity — shadow in shadow, the camera inside a sun
//! shadow volume, a sun through a bounded medium (`window-sun` is in builtin_scenes.rs). Each
//! test first checks that its scene really is the configuration it names.

mod common;

use crepuscular_cpu as cpu;
use glam::DVec3;

use cpu::World;

const W: usize = 120;
const H: usize = 90;
/// Reference noise target: a third of the 1% tolerance.
const NOISE: f64 = 3e-3;

fn compare(name: &str, world: &World, tm: &scene::ToneMapping) {
    let reference = common::reference_to_noise(world, W, H, 256, NOISE);
    let actual = common::analytic(world, W, H);
    // 1%: the project's renderer-agreement figure (docs/architecture.md §6).
    common::assert_close(name, &actual, &reference, 1e-2, tm);
    assert!(
        reference.relative_noise <= NOISE,
        "{name}: reference too noisy"
    );
    // Not a dark picture: the sun's in-scattering is a visible part of it.
    let mean: f64 = actual.rgb.iter().map(|p| f64::from(p[1])).sum::<f64>() / (W * H) as f64;
    assert!(mean > 1e-3, "{name}: mean radiance {mean}");
}

fn world(toml: &str) -> (World, scene::Frame) {
    let scene = scene::Scene::from_toml_str(toml, "test.toml").unwrap();
    let frame = scene.frame(0.0);
    (World::new(&frame), frame)
}

/// Henyey–Greenstein, per steradian.
fn hg(g: f64, cos: f64) -> f64 {
    (1.0 - g * g) / (4.0 * std::f64::consts::PI * (1.0 + g * g - 2.0 * g * cos).powf(1.5))
}

#[test]
fn sun_through_a_bounded_slab_matches_the_closed_form() {
    // A slab of medium 0 < y < 1, far wider than the paths that matter, and a camera below it
    // looking up through it at the sky: no surface, no caster, no global medium. Inside the
    // slab the view path's optical depth is kt (x − x_a) and the sun's is kt (1 − y)/(−t_y),
    // both linear in x, so the pixel's radiance is
    //   σs p(−t·ω) E ∫_{x_a}^{x_b} e^{α + β x} dx = σs p E e^α (e^{β x_b} − e^{β x_a}) / β.
    let (world, _) = world(
        r#"
[camera]
position = [0.0, -1.0, 0.0]
look_at = [0.0, 0.2, -1.5]
fov_y = 50.0
resolution = [9, 7]
[[media]]
name = "slab"
kt = [0.3, 0.6, 1.2]
albedo = [0.9, 0.8, 0.7]
phase = "hg"
g = 0.6
box = { min = [-1000.0, 0.0, -1000.0], max = [1000.0, 1.0, 1000.0] }
[[lights]]
name = "sun"
type = "directional"
direction = [0.3, -1.0, 0.5]
irradiance = [4.0, 5.0, 6.0]
"#,
    );
    let t = DVec3::new(0.3, -1.0, 0.5).normalize();
    let (e, kt, albedo) = ([4.0, 5.0, 6.0], [0.3, 0.6, 1.2], [0.9, 0.8, 0.7]);
    let (w, h) = (9, 7);
    let image = common::analytic(&world, w, h);
    let mut checked = 0;
    for y in 0..h {
        for x in 0..w {
            let ray = world
                .camera
                .primary_ray(x as u32, y as u32, w as u32, h as u32);
            let (o, d) = (ray.origin, ray.direction);
            assert!(d.y > 0.0, "pixel ({x}, {y}) does not look up");
            let (xa, xb) = (-o.y / d.y, (1.0 - o.y) / d.y);
            let p = hg(0.6, -t.dot(d));
            for c in 0..3 {
                // Exponent −kt (x − x_a) − kt (1 − o_y − x d_y)/(−t_y) = α + β x.
                let k = kt[c];
                let alpha = k * xa - k * (1.0 - o.y) / -t.y;
                let beta = -k + k * d.y / -t.y;
                let integral = alpha.exp() * ((beta * xb).exp() - (beta * xa).exp()) / beta;
                let expected = albedo[c] * k * p * e[c] * integral;
                let got = f64::from(image.get(x, y)[c]);
                // 1e-5: the f32 image (6e-8) and the evaluator's relative accuracy on this
                // linear exponent (far below), with margin.
                assert!(
                    (got - expected).abs() <= 1e-5 * expected,
                    "pixel ({x}, {y}) channel {c}: {got} against {expected}"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, w * h * 3);
}

#[test]
fn sun_in_global_fog_matches_the_closed_form() {
    // A global medium (which does not attenuate the sun, by the documented convention) and a
    // camera looking at the sky: the pixel is σs p E (1/kt), the integral of e^{−kt x} to ∞.
    let (world, _) = world(
        r#"
[camera]
position = [0.0, 1.0, 0.0]
look_at = [1.0, 1.2, -1.0]
fov_y = 40.0
resolution = [5, 4]
[medium]
kt = [0.05, 0.1, 0.2]
albedo = [1.0, 0.5, 0.25]
phase = "hg"
g = -0.3
[[lights]]
type = "directional"
direction = [-1.0, -0.4, 0.2]
irradiance = [2.0, 2.0, 2.0]
"#,
    );
    let t = DVec3::new(-1.0, -0.4, 0.2).normalize();
    let image = common::analytic(&world, 5, 4);
    for y in 0..4 {
        for x in 0..5 {
            let ray = world.camera.primary_ray(x, y, 5, 4);
            let p = hg(-0.3, -t.dot(ray.direction));
            for (c, (kt, albedo)) in [(0.05, 1.0), (0.1, 0.5), (0.2, 0.25)].iter().enumerate() {
                let expected = albedo * kt * p * 2.0 / kt;
                let got = f64::from(image.get(x as usize, y as usize)[c]);
                assert!(
                    (got - expected).abs() <= 1e-6 * expected,
                    "pixel ({x}, {y}) channel {c}: {got} against {expected}"
                );
            }
        }
    }
}

#[test]
fn sun_shadow_in_shadow() {
    // Two slabs, the upper one offset so that part of its sun shadow falls inside the lower
    // one's: points below both lie in two shadow volumes.
    let (world, frame) = world(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../testdata/sun-shadow-in-shadow.toml"
    )));
    let mut max_count = 0;
    for y in (0..H).step_by(3) {
        for x in (0..W).step_by(3) {
            let ray = world
                .camera
                .primary_ray(x as u32, y as u32, W as u32, H as u32);
            if let Some(hit) = world.closest_hit(ray.origin, ray.direction) {
                max_count = max_count.max(world.shadow_count(0, hit.point + 1e-4 * hit.normal));
            }
        }
    }
    assert!(
        max_count >= 2,
        "no visible point is in two sun shadow volumes"
    );
    compare("sun-shadow-in-shadow", &world, &frame.tone_mapping);
}

#[test]
fn camera_inside_a_sun_shadow_volume() {
    // A roof above the camera: the ray from the camera toward the sun crosses it, so every
    // walk starts from a count of 1, while the camera looks out at sunlit fog and floor.
    let (world, frame) = world(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../testdata/sun-camera-in-shadow.toml"
    )));
    assert_eq!(world.shadow_count(0, world.camera.position()), 1);
    compare("sun-camera-in-shadow", &world, &frame.tone_mapping);
}

#[test]
fn sun_through_a_bounded_medium_with_a_caster() {
    // A box of fog in clear air under an oblique sun, a slab above it casting a shadow through
    // it, and a sphere of denser fog on the sun's path into the box: every sun path into the
    // box's lower part crosses the sphere first, so the light path's optical depth changes
    // slope along the view rays (the adaptive, exact-depth path of the analytic renderer).
    let (world, frame) = world(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../testdata/sun-bounded-medium.toml"
    )));
    compare("sun-bounded-medium", &world, &frame.tone_mapping);
}

#[test]
fn window_sun_is_the_configuration_it_names() {
    // The built-in scene (checked against the reference in builtin_scenes.rs): a sun, the
    // camera in the room's shadow, and light shafts through the window, i.e. rays with lit
    // sub-segments between shadowed ones.
    let scene = scene::builtin::load("window-sun").unwrap();
    let frame = scene.frame(0.0);
    assert!(frame.lights.iter().any(|l| l.is_directional()));
    let world = World::new(&frame);
    assert!(world.shadow_count(0, world.camera.position()) >= 1);
    let image = common::analytic(&world, W, H);
    let lit = image.rgb.iter().filter(|p| p[1] > 0.05).count();
    assert!(
        lit > W * H / 20 && lit < W * H * 3 / 4,
        "{lit} of {} pixels are lit",
        W * H
    );
}

#[test]
fn a_channel_without_extinction_does_not_cut_the_others_short() {
    // Global fog whose blue channel neither absorbs nor scatters, a sun overhead, the camera
    // looking at the sky. A ball of (almost) clear medium on the sun's paths sends the pixels
    // from the closed form to the quadrature; the two must agree: the quadrature's cut of the
    // infinite piece follows the slowest decaying channel that scatters (red, kt = 0.01), not
    // the fastest.
    let scene = |ball: &str| {
        format!(
            r#"
[camera]
position = [0.0, 1.0, 0.0]
look_at = [1.0, 1.3, 0.0]
fov_y = 30.0
resolution = [6, 4]
[medium]
kt = [0.01, 0.5, 0.0]
albedo = [1.0, 1.0, 1.0]
[[lights]]
type = "directional"
direction = [0.0, -1.0, 0.0]
irradiance = [1.0, 1.0, 1.0]
{ball}
"#
        )
    };
    let (plain, _) = world(&scene(""));
    let (with_ball, _) = world(&scene(
        "[[media]]\nkt = [1e-9, 1e-9, 1e-9]\nsphere = { center = [30.0, 60.0, 0.0], radius = 40.0 }",
    ));
    let (a, b) = (
        common::analytic(&plain, 6, 4),
        common::analytic(&with_ball, 6, 4),
    );
    for (p, q) in a.rgb.iter().zip(&b.rgb) {
        assert!(p[0] > 0.0 && p[1] > 0.0 && p[2] == 0.0, "{p:?}");
        for c in 0..2 {
            // 1e-6: the ball's own extinction (1e-9 over < 100 m) and the quadrature's 1e-9.
            let rel = (f64::from(q[c]) - f64::from(p[c])).abs() / f64::from(p[c]);
            assert!(rel < 1e-6, "channel {c}: {} against {}", q[c], p[c]);
        }
    }
}
