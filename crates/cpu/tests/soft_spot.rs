//! Spot lights with a soft edge: the analytic renderer against the reference renderer, the soft
//! edge's effect on the image, and the ray–cone crossings the analytic renderer splits at
//! (`scene::FrameSpot::cone_crossings`).

mod common;

use std::sync::OnceLock;

use crepuscular_cpu::diff::compare;
use crepuscular_cpu::{AnalyticOptions, LitIntegration, ReferenceOutput, World};
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

const W: usize = 160;
const H: usize = 120;
/// Reference noise target: a third of the 1% tolerance, so that the comparison measures the
/// analytic renderer and not the reference's noise.
const NOISE: f64 = 3e-3;

/// A sphere under a spot light (cone 25°, soft edge `soft_edge`°) in HG fog over a floor, seen
/// from the side so that the beam, its soft band and the floor's lit disc fill the frame
/// (`testdata/soft-spot.toml`, shared with the GPU test).
fn spot_scene(soft_edge: f64) -> String {
    include_str!("../../../testdata/soft-spot.toml")
        .replace("@SOFT_EDGE@", &format!("{soft_edge:?}"))
        .replace("@CAMERA@", "[0.5, 2.0, 6.5]")
}

fn world(toml: &str) -> (World, scene::Frame) {
    let scene = scene::Scene::from_toml_str(toml, "soft-spot.toml").unwrap();
    let frame = scene.frame(0.0);
    (World::new(&frame), frame)
}

/// The soft scene, its world and its reference image, rendered once for the tests that share
/// it.
fn soft() -> &'static (World, scene::Frame, ReferenceOutput) {
    static SOFT: OnceLock<(World, scene::Frame, ReferenceOutput)> = OnceLock::new();
    SOFT.get_or_init(|| {
        let (world, frame) = world(&spot_scene(10.0));
        let reference = common::reference_to_noise(&world, W, H, 256, NOISE);
        (world, frame, reference)
    })
}

fn check_against_reference(name: &str, options: &AnalyticOptions) -> f64 {
    let (world, frame, reference) = soft();
    let actual = crepuscular_cpu::analytic::render(world, W, H, options).0;
    if std::env::var_os("CPU_TEST_DUMP").is_some() {
        println!(
            "{}",
            common::write_failure(name, &actual, &reference.image, &frame.tone_mapping)
        );
    }
    assert!(
        reference.relative_noise <= NOISE,
        "{name}: reference noise {} too high for a 1% test",
        reference.relative_noise
    );
    // 1%: the project's renderer-agreement figure (docs/architecture.md §6).
    common::assert_close(name, &actual, reference, 1e-2, &frame.tone_mapping).relative_rmse
}

#[test]
fn soft_spot_analytic_matches_reference() {
    let (world, _, _) = soft();
    // The configuration: the light is a soft spot, and the frame shows its band (pixels whose
    // floor point gets a fraction strictly between 0 and 1 of the intensity).
    let light = &world.lights[0];
    let spot = light.soft_spot.as_ref().expect("soft spot");
    assert!(spot.cos_inner > spot.cos_half_angle);
    let mut band = 0;
    for y in (0..H).step_by(2) {
        for x in (0..W).step_by(2) {
            let ray = world
                .camera
                .primary_ray(x as u32, y as u32, W as u32, H as u32);
            if let Some(hit) = world.closest_hit(ray.origin, ray.direction) {
                let f = light.emission_toward(hit.point);
                if f > 0.0 && f < 1.0 {
                    band += 1;
                }
            }
        }
    }
    assert!(band > 200, "only {band} sampled pixels see the soft band");
    check_against_reference("soft-spot", &AnalyticOptions::default());
}

#[test]
fn soft_spot_sum_of_differences_matches_reference() {
    check_against_reference(
        "soft-spot-differences",
        &AnalyticOptions {
            lit: LitIntegration::Differences,
            ..Default::default()
        },
    );
}

#[test]
fn soft_spot_gl8_matches_reference() {
    check_against_reference(
        "soft-spot-gl8",
        &AnalyticOptions {
            method: scatter::Method::Gl8,
            ..Default::default()
        },
    );
}

#[test]
fn the_soft_edge_changes_the_image() {
    let (_, _, reference) = soft();
    let soft_rmse = check_against_reference("soft-spot-vs-hard", &AnalyticOptions::default());
    let (hard_world, _) = world(&spot_scene(0.0));
    assert!(hard_world.lights[0].soft_spot.is_none());
    let hard = common::analytic(&hard_world, W, H);
    let hard_rmse = compare(&hard, &reference.image).unwrap().relative_rmse;
    println!(
        "hard spot vs soft reference: relative RMSE {hard_rmse:.3e} (soft analytic {soft_rmse:.3e}, \
         reference noise {:.3e})",
        reference.relative_noise
    );
    // The soft edge takes up to all of the light out of a 10°-wide band of a 25° cone: the
    // difference is a large fraction of the image, far above the reference's noise and the
    // analytic renderer's own error. Factors of 10 keep the test meaningful (a renderer that
    // ignored the soft edge would fail it) without tuning it to this scene.
    assert!(
        hard_rmse > 10.0 * reference.relative_noise,
        "soft and hard spots differ by {hard_rmse}, noise {}",
        reference.relative_noise
    );
    assert!(
        hard_rmse > 10.0 * soft_rmse,
        "the hard image is nearly as close to the soft reference ({hard_rmse}) as the soft \
         one ({soft_rmse})"
    );
}

/// A soft spot whose band lies partly in a bounded medium (light paths through two media: the
/// general GL branch with f at every node) and partly in the global fog.
#[test]
fn soft_spot_through_a_bounded_medium_matches_reference() {
    let (world, frame) = world(
        r#"
[camera]
position = [4.0, 2.2, 5.5]
look_at = [0.0, 1.3, 0.0]
fov_y = 50.0
[medium]
kt = [0.08, 0.08, 0.08]
albedo = [1.0, 1.0, 1.0]
phase = "isotropic"
[[media]]
name = "smoke"
kt = [0.4, 0.3, 0.2]
albedo = [0.9, 0.9, 0.9]
phase = "rayleigh"
box = { min = [0.3, 0.0, -1.5], max = [2.0, 2.0, 1.5] }
[[lights]]
name = "spot"
type = "spot"
position = [0.0, 4.0, 0.0]
direction = [0.0, -1.0, 0.0]
cone_angle = 30.0
soft_edge = 18.0
cone_segments = 24
intensity = [80.0, 80.0, 80.0]
[[objects]]
name = "block"
box = { size = [0.5, 0.5, 0.5] }
translation = [-0.3, 2.6, 0.2]
[[objects]]
name = "floor"
box = { size = [12.0, 0.2, 12.0] }
translation = [0.0, -0.1, 0.0]
"#,
    );
    const W: usize = 120;
    const H: usize = 90;
    let reference = common::reference_to_noise(&world, W, H, 256, NOISE);
    let actual = common::analytic(&world, W, H);
    if std::env::var_os("CPU_TEST_DUMP").is_some() {
        println!(
            "{}",
            common::write_failure(
                "soft-spot-bounded",
                &actual,
                &reference.image,
                &frame.tone_mapping
            )
        );
    }
    assert!(reference.relative_noise <= NOISE, "reference too noisy");
    // 1%: the project's renderer-agreement figure (docs/architecture.md §6).
    common::assert_close(
        "soft-spot-bounded",
        &actual,
        &reference,
        1e-2,
        &frame.tone_mapping,
    );
}

/// The cosine of the angle between the unit axis `axis` and the direction from `apex` to `p`
/// (p is inside the solid cone of cosine c, front nappe, when this is ≥ c).
fn cone_cos(apex: DVec3, axis: DVec3, p: DVec3) -> f64 {
    (p - apex).normalize_or_zero().dot(axis)
}

fn random_unit(rng: &mut Pcg64Mcg) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let l = v.length();
        if l > 0.1 && l <= 1.0 {
            return v / l;
        }
    }
}

/// Random lines against random cones: every crossing lies on the cone's front nappe, the line
/// goes from inside to outside (or back) there, and — the solid cone being convex for
/// half-angles below 90° — the line is inside exactly between two crossings, or on one side of
/// a single one, and never meets the cone elsewhere.
#[test]
fn cone_crossings_bound_the_inside_of_the_cone() {
    let (world, _) = world(&spot_scene(10.0));
    let mut spot = world.lights[0].soft_spot.clone().unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    let (mut crossings, mut lines_with_two) = (0, 0);
    for trial in 0..2000 {
        let apex = DVec3::new(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
        );
        spot.direction = random_unit(&mut rng);
        let cos = rng.random_range(1f64..85.0).to_radians().cos();
        let origin = DVec3::new(
            rng.random_range(-5.0..5.0),
            rng.random_range(-5.0..5.0),
            rng.random_range(-5.0..5.0),
        );
        let dir = random_unit(&mut rng);
        let xs = spot.cone_crossings(apex, cos, origin, dir);
        let xs = xs.as_slice();
        let at = |x: f64| origin + x * dir;
        let inside = |x: f64| cone_cos(apex, spot.direction, at(x)) >= cos;
        for pair in xs.windows(2) {
            assert!(pair[0] <= pair[1], "trial {trial}: not ascending {xs:?}");
        }
        // A step that resolves the crossing, relative to the line's scale.
        let eps = 1e-6 * (1.0 + origin.length());
        for &x in xs {
            let v = at(x) - apex;
            assert!(v.dot(spot.direction) > 0.0, "trial {trial}: backward nappe");
            if v.length() < 1e-3 {
                continue; // At the apex the cosine is undefined.
            }
            // On the cone: the quadratic's rounding (coefficients of size |origin − apex|² ≤
            // 100, a few ulps each) over the factor 2·cos·|v|² ≥ 2·0.087·1e-6 bounds the
            // cosine's residual far below 1e-6.
            let c = cone_cos(apex, spot.direction, at(x));
            assert!(
                (c - cos).abs() < 1e-6,
                "trial {trial}: cos {c} vs {cos} at {x}"
            );
            crossings += 1;
        }
        // Skip near-tangent lines, whose two crossings nearly coincide (the inside between
        // them is thinner than the step).
        if xs.len() == 2 && xs[1] - xs[0] < 100.0 * eps {
            continue;
        }
        for &x in xs {
            if (at(x) - apex).length() < 1e-3 {
                continue;
            }
            assert_ne!(
                inside(x - eps),
                inside(x + eps),
                "trial {trial}: no change of side at {x} ({xs:?})"
            );
        }
        match xs {
            [a, b] => {
                lines_with_two += 1;
                assert!(
                    inside(0.5 * (a + b)),
                    "trial {trial}: outside between {xs:?}"
                );
                assert!(
                    !inside(a - eps) && !inside(b + eps),
                    "trial {trial}: {xs:?}"
                );
            }
            [a] => assert_ne!(inside(a - 1e3), inside(a + 1e3), "trial {trial}: {xs:?}"),
            _ => {}
        }
        // No crossing missed: the side is constant between consecutive crossings, sampled
        // along x ∈ [−30, 30] (the points within the step of a crossing are left out).
        let mut bounds = vec![f64::NEG_INFINITY];
        bounds.extend_from_slice(xs);
        bounds.push(f64::INFINITY);
        for iv in bounds.windows(2) {
            let (lo, hi) = (iv[0].max(-30.0) + eps, iv[1].min(30.0) - eps);
            if hi <= lo {
                continue;
            }
            let first = inside(lo);
            for k in 1..=64 {
                let x = lo + (hi - lo) * k as f64 / 64.0;
                if (at(x) - apex).length() < 1e-3 {
                    continue;
                }
                assert_eq!(
                    inside(x),
                    first,
                    "trial {trial}: side changes at {x} with no crossing ({xs:?})"
                );
            }
        }
    }
    // The random set must really exercise two-crossing lines and plenty of crossings.
    assert!(
        lines_with_two > 200,
        "only {lines_with_two} lines cross twice"
    );
    assert!(crossings > 1000, "only {crossings} crossings checked");
}

/// The emission factor the renderers apply: 0 at and beyond the outer cone, 1 within the
/// inner cone, monotone between; a hard spot and a point light emit 1 everywhere.
#[test]
fn emission_factor_of_soft_and_hard_spots() {
    let (soft_world, _) = world(&spot_scene(10.0));
    let light = &soft_world.lights[0];
    let spot = light.soft_spot.as_ref().unwrap();
    let s = light.position;
    // A perpendicular to the axis, to tilt directions away from it.
    let side = spot.direction.any_orthonormal_vector();
    let dir_at = |deg: f64| {
        let t = deg.to_radians();
        s + t.cos() * spot.direction + t.sin() * side
    };
    assert_eq!(light.emission_toward(dir_at(0.0)), 1.0);
    assert_eq!(light.emission_toward(dir_at(14.9)), 1.0);
    assert_eq!(light.emission_toward(dir_at(25.1)), 0.0);
    let mut prev = 1.0;
    for k in 1..20 {
        let f = light.emission_toward(dir_at(15.0 + 10.0 * k as f64 / 20.0));
        assert!(
            f < prev && f > 0.0,
            "not decreasing in the band: {f} after {prev}"
        );
        prev = f;
    }
    let (hard_world, _) = world(&spot_scene(0.0));
    // A hard spot emits fully wherever its cone mesh lets light through, even in the slivers
    // outside the circular cone.
    assert_eq!(hard_world.lights[0].emission_toward(dir_at(25.1)), 1.0);
}

/// The extreme soft edge, `soft_edge = cone_angle` (the inner cone shrinks to the axis:
/// cos_inner = 1, so every lit sub-piece is band), seen by a camera standing inside the beam
/// and looking up past the light: view rays start inside the cone, cross its nappe near the
/// apex and leave it behind the light.
#[test]
fn all_band_spot_seen_from_inside_the_beam_matches_reference() {
    let (world, frame) = world(
        r#"
[camera]
position = [0.3, 0.8, 0.6]
look_at = [0.0, 4.0, -0.5]
fov_y = 70.0
[medium]
kt = [0.15, 0.15, 0.15]
albedo = [1.0, 1.0, 1.0]
phase = "hg"
g = -0.2
[[lights]]
name = "spot"
type = "spot"
position = [0.0, 3.5, 0.0]
direction = [0.0, -1.0, 0.0]
cone_angle = 35.0
soft_edge = 35.0
intensity = [60.0, 60.0, 60.0]
[[objects]]
name = "plate"
box = { size = [0.6, 0.05, 0.6] }
translation = [0.6, 2.3, 0.0]
[[objects]]
name = "floor"
box = { size = [12.0, 0.2, 12.0] }
translation = [0.0, -0.1, 0.0]
[[objects]]
name = "wall"
box = { size = [12.0, 8.0, 0.2] }
translation = [0.0, 4.0, -3.0]
"#,
    );
    let light = &world.lights[0];
    let spot = light.soft_spot.as_ref().expect("soft spot");
    assert_eq!(spot.cos_inner, 1.0, "the inner cone is the axis");
    assert!(
        light.emission_toward(world.camera.position()) > 0.0,
        "the camera is not in the beam"
    );
    const W: usize = 120;
    const H: usize = 90;
    let reference = common::reference_to_noise(&world, W, H, 256, NOISE);
    let actual = common::analytic(&world, W, H);
    if std::env::var_os("CPU_TEST_DUMP").is_some() {
        println!(
            "{}",
            common::write_failure(
                "soft-spot-all-band",
                &actual,
                &reference.image,
                &frame.tone_mapping
            )
        );
    }
    assert!(reference.relative_noise <= NOISE, "reference too noisy");
    // 1%: the project's renderer-agreement figure (docs/architecture.md §6).
    common::assert_close(
        "soft-spot-all-band",
        &actual,
        &reference,
        1e-2,
        &frame.tone_mapping,
    );
}
