//! Exponential height fog in the CPU renderers (docs/math.md §12): the analytic renderer
//! against a hand-derived closed form, and against the reference renderer on the cases the
//! issue names — a point light in a caster-free region of the fog, and the camera above the fog
//! looking down (with a low sun and a lamp); `valley-fog` is in builtin_scenes.rs.

mod common;

use crepuscular_cpu as cpu;
use glam::DVec3;

use cpu::World;

const W: usize = 120;
const H: usize = 90;
/// Reference noise target: a third of the 1% tolerance.
const NOISE: f64 = 3e-3;

fn world(toml: &str) -> (World, scene::Frame) {
    let scene = scene::Scene::from_toml_str(toml, "test.toml").unwrap();
    let frame = scene.frame(0.0);
    (World::new(&frame), frame)
}

fn compare(name: &str, world: &World, tm: &scene::ToneMapping) {
    let reference = common::reference_to_noise(world, W, H, 256, NOISE);
    let actual = common::analytic(world, W, H);
    // 1%: the project's renderer-agreement figure (docs/architecture.md §6).
    common::assert_close(name, &actual, &reference, 1e-2, tm);
    assert!(
        reference.relative_noise <= NOISE,
        "{name}: reference too noisy"
    );
    let mean: f64 = actual.rgb.iter().map(|p| f64::from(p[1])).sum::<f64>() / (W * H) as f64;
    assert!(mean > 1e-3, "{name}: mean radiance {mean}");
}

/// Henyey–Greenstein, per steradian.
fn hg(g: f64, cos: f64) -> f64 {
    (1.0 - g * g) / (4.0 * std::f64::consts::PI * (1.0 + g * g - 2.0 * g * cos).powf(1.5))
}

#[test]
fn sun_in_a_global_height_fog_matches_the_closed_form() {
    // A global height fog (kt at y = 0, scale height H), a camera in it looking up at the sky,
    // a sun above the horizon. Along the view ray ρ(x) = ρ0 e^{−kx} (k = ω_y/H), the view
    // column is ρ0 (1 − e^{−kx})/k and the sun's column from X is ρ(x) H/t_up, so with q = ρ(x)
    // (dq = −k q dx) the in-scattering integral ∫ ρ e^{−kt C − kt ρ H/t_up} dx is
    //   e^{−kt ρ0/k} ∫_0^{ρ0} e^{β q} dq / k = e^{−kt ρ0/k} (e^{β ρ0} − 1)/(k β),
    // β = kt H (1/ω_y − 1/t_up): a closed form of the whole pixel.
    let (kt, albedo, e, scale, g) = ([0.3, 0.6, 1.1], [0.9, 0.8, 0.7], [4.0, 5.0, 6.0], 1.5, 0.4);
    let (world, _) = world(
        r#"
[camera]
position = [0.0, 0.3, 0.0]
look_at = [0.4, 1.0, -1.5]
fov_y = 40.0
resolution = [7, 5]
[medium]
kt = [0.3, 0.6, 1.1]
albedo = [0.9, 0.8, 0.7]
phase = "hg"
g = 0.4
height_fog = { base = 0.0, scale = 1.5 }
[[lights]]
type = "directional"
direction = [-0.2, -0.5, 0.9]
irradiance = [4.0, 5.0, 6.0]
"#,
    );
    let t = DVec3::new(-0.2, -0.5, 0.9).normalize();
    let t_up = -t.y;
    let (w, h) = (7, 5);
    let image = common::analytic(&world, w, h);
    for y in 0..h {
        for x in 0..w {
            let ray = world
                .camera
                .primary_ray(x as u32, y as u32, w as u32, h as u32);
            let (o, d) = (ray.origin, ray.direction);
            assert!(d.y > 0.05, "pixel ({x}, {y}) does not look up");
            let rho0 = (-o.y / scale).exp();
            let k = d.y / scale;
            let p = hg(g, -t.dot(d));
            for c in 0..3 {
                let beta = kt[c] * scale * (1.0 / d.y - 1.0 / t_up);
                let integral = (-kt[c] * rho0 / k).exp() * (beta * rho0).exp_m1() / (k * beta);
                let expected = albedo[c] * kt[c] * p * e[c] * integral;
                let got = f64::from(image.get(x, y)[c]);
                // 1e-6: the adaptive rule stops at 1e-9 relative; the density window cuts
                // e^{−30} of the column; the f32 image rounds at 6e-8.
                assert!(
                    (got - expected).abs() <= 1e-6 * expected,
                    "pixel ({x}, {y}) channel {c}: {got} against {expected}"
                );
            }
        }
    }
}

#[test]
fn point_light_in_a_caster_free_region_of_height_fog() {
    let (world, frame) = world(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../testdata/height-point-light.toml"
    )));
    // The configuration: a global height fog, and no caster between the light and the fog on
    // its left side (the scene file's caster-free region).
    assert!(
        world
            .media
            .global
            .as_ref()
            .is_some_and(|m| m.height_fog().is_some())
    );
    let light = world.lights[0].position;
    for i in 0..50 {
        let p = DVec3::new(-3.0 + 0.09 * f64::from(i), 0.05 + 0.04 * f64::from(i), -1.0);
        assert_eq!(world.shadow_count(0, p), 0, "{p} is shadowed from {light}");
    }
    compare("height-point-light", &world, &frame.tone_mapping);
}

#[test]
fn camera_above_the_height_fog_looking_down() {
    let (world, frame) = world(include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../testdata/height-camera-above.toml"
    )));
    // The configuration: the camera far above the fog's scale height, every ray looking down.
    let fog = *world
        .media
        .global
        .as_ref()
        .and_then(|m| m.height_fog())
        .unwrap();
    assert!(world.camera.position().y > 10.0 * fog.scale() + fog.base());
    for (x, y) in [(0, 0), (W - 1, 0), (0, H - 1), (W - 1, H - 1)] {
        let ray = world
            .camera
            .primary_ray(x as u32, y as u32, W as u32, H as u32);
        assert!(
            ray.direction.y < -0.3,
            "pixel ({x}, {y}) is not looking down"
        );
    }
    compare("height-camera-above", &world, &frame.tone_mapping);
}
