//! A scene with a known closed form: a point light in a global medium, no occluders, the camera
//! looking at a wall. Per pixel, with P the wall point seen (found here by a ray–plane
//! intersection, independently of the renderers' BVH):
//!
//! L = f_BlinnPhong · I e^{−kt r}/r² · e^{−kt |OP|} + σs I Γ(O→P) + A (1 − e^{−kt |OP|}),
//!
//! with Γ from `scatter`'s `exact` evaluator (the E1 closed form for the isotropic phase,
//! docs/math.md §7c). Both renderers must match it per pixel.

mod common;

use crepuscular_cpu::World;
use glam::DVec3;
use scatter::{Method, Phase};

const SCENE: &str = r#"
[scene]
name = "closed-form wall"

[camera]
position = [0.0, 1.0, 5.0]
look_at = [0.0, 1.0, 0.0]
fov_y = 50.0
resolution = [64, 48]

[medium]
kt = [0.10, 0.15, 0.22]
albedo = [0.9, 0.8, 0.7]
phase = "isotropic"
ambient = [0.02, 0.03, 0.04]

[[lights]]
name = "point"
position = [0.8, 1.6, 2.0]
intensity = [20.0, 18.0, 16.0]

[[objects]]
name = "wall"
box = { size = [30.0, 30.0, 0.2] }
translation = [0.0, 1.0, -0.1]
material = { diffuse = [0.6, 0.5, 0.4], specular = [0.3, 0.3, 0.3], shininess = 20.0 }
"#;

const W: usize = 64;
const H: usize = 48;

fn closed_form(frame: &scene::Frame) -> Vec<[f64; 3]> {
    let medium = frame.medium.as_ref().unwrap();
    let (kt, sigma_s, ambient) = (medium.kt(), medium.sigma_s(), medium.ambient());
    let light = &frame.lights[0];
    let (s, intensity) = (light.position, light.intensity.to_array());
    let material = frame.objects[0].material;
    let mut out = Vec::new();
    for y in 0..H {
        for x in 0..W {
            let ray = frame
                .camera
                .primary_ray(x as u32, y as u32, W as u32, H as u32);
            let (o, w) = (ray.origin, ray.direction);
            // The wall's front face is the plane z = 0, normal +Z.
            let t = -o.z / w.z;
            let p = o + t * w;
            let to_light = s - p;
            let r = to_light.length();
            let f = material.reflect(DVec3::Z, to_light / r, -w);
            let px: [f64; 3] = std::array::from_fn(|c| {
                let surface = f[c] * intensity[c] * (-kt[c] * r).exp() / (r * r);
                let gamma =
                    scatter::gamma(Method::Exact, &Phase::Isotropic, kt[c], o, w, 0.0, t, s);
                surface * (-kt[c] * t).exp()
                    + sigma_s[c] * intensity[c] * gamma
                    + ambient[c] * (1.0 - (-kt[c] * t).exp())
            });
            out.push(px);
        }
    }
    out
}

#[test]
fn both_renderers_match_the_closed_form_per_pixel() {
    let scene = scene::Scene::from_toml_str(SCENE, "closed-form.toml").unwrap();
    let frame = scene.frame(0.0);
    let world = World::new(&frame);
    let truth = closed_form(&frame);
    let analytic = common::analytic(&world, W, H);
    let reference = common::reference(&world, W, H, 256);
    let (mut worst_a, mut worst_r) = (0.0f64, 0.0f64);
    let (mut err2, mut var, mut norm2) = (0.0f64, 0.0f64, 0.0f64);
    for (i, t) in truth.iter().enumerate() {
        for (c, &tc) in t.iter().enumerate() {
            let a = analytic.rgb[i][c] as f64;
            let r = reference.image.rgb[i][c] as f64;
            worst_a = worst_a.max((a - tc).abs() / tc);
            worst_r = worst_r.max((r - tc).abs() / tc);
            err2 += (r - tc).powi(2);
            var += (reference.std_error.rgb[i][c] as f64).powi(2);
            norm2 += tc * tc;
        }
    }
    println!(
        "analytic: max relative error {worst_a:.2e}; reference: max relative error \
         {worst_r:.2e}, relative RMSE {:.2e}, estimated noise {:.2e}",
        (err2 / norm2).sqrt(),
        (var / norm2).sqrt()
    );
    // gl16's relative error on Γ is ≤ 8.3e−4 for the isotropic phase over the visible domain
    // (docs/math.md §8), surfaces and fog are exact: 3e−3 per pixel is the issue's bound.
    assert!(worst_a <= 3e-3, "analytic max relative error {worst_a}");
    // The reference is unbiased: its error against the truth must be of the size of its own
    // noise estimate (a factor 2 allows the estimate's own sampling error over 9k values) ...
    assert!(
        (err2 / norm2).sqrt() <= 2.0 * (var / norm2).sqrt() + 1e-7,
        "reference error exceeds its noise estimate"
    );
    // ... and with no shadows the stratified θ-integrand is smooth, so every pixel is close:
    // 2e−3 is 3× the measured worst pixel (5.9e−4 at 256 spp) and well below a model error (a
    // wrong transmittance, phase normalisation or 1/r² is ≥ 1e−2 here).
    assert!(worst_r <= 2e-3, "reference max relative error {worst_r}");
}
