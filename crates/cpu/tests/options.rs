//! The analytic renderer's options: the paper's sum of differences, the paper's Taylor-4
//! evaluator and the paper's constant-R bounded media, each against the default (direct
//! integration of lit sub-segments with gl16 and exact in-medium paths).

use crepuscular_cpu::diff::compare;
use crepuscular_cpu::{AnalyticOptions, BoundedModel, LitIntegration, World};
use scatter::Method;

const W: usize = 120;
const H: usize = 90;

fn render(world: &World, options: AnalyticOptions) -> crepuscular_cpu::Image {
    crepuscular_cpu::analytic::render(world, W, H, &options).0
}

#[test]
fn sum_of_differences_matches_direct_integration() {
    let frame = scene::builtin::load("stacked-planes").unwrap().frame(0.0);
    let world = World::new(&frame);
    let direct = render(&world, AnalyticOptions::default());
    let diffs = render(
        &world,
        AnalyticOptions {
            lit: LitIntegration::Differences,
            ..AnalyticOptions::default()
        },
    );
    let m = compare(&diffs, &direct).unwrap();
    println!(
        "differences vs direct: relative RMSE {:.2e}",
        m.relative_rmse
    );
    // docs/math.md §5/§9: the sum of differences errs by at most 3e−3 · Γ(O→P) per ray; the images
    // must agree at least that well, and not exactly (they are different computations).
    assert!(m.relative_rmse <= 3e-3, "{m:?}");
    assert!(m.relative_rmse > 0.0);
}

fn taylor4_vs_gl16(world: &World) -> f64 {
    let gl16 = render(world, AnalyticOptions::default());
    let taylor = render(
        world,
        AnalyticOptions {
            method: Method::Taylor4,
            ..AnalyticOptions::default()
        },
    );
    let m = compare(&taylor, &gl16).unwrap();
    assert_eq!(m.non_finite, 0);
    m.relative_rmse
}

#[test]
fn taylor4_has_the_papers_accuracy_pattern() {
    // Isotropic fog of small optical depth (sphere-spot): the paper's degree-4 polynomial is
    // accurate (docs/math.md §8: median 6e−3 over the visible grid, far better for u = kt·h ≪ 1),
    // so the image is within the project's 1% of gl16's — and not identical to it.
    let frame = scene::builtin::load("sphere-spot").unwrap().frame(0.0);
    let iso = taylor4_vs_gl16(&World::new(&frame));
    println!("taylor4 vs gl16, isotropic (sphere-spot): relative RMSE {iso:.2e}");
    assert!(iso < 1e-2 && iso > 0.0, "{iso}");
    // Strongly forward-scattering fog (HG g = 0.8), looking toward the light: the forward lobe
    // sits at θ = −π/2, at the edge of the series' convergence, and Taylor-4 is poor
    // (docs/math.md §8: median error 70–100% for HG ≥ 0.7). The image error must show it (> 5%).
    let toml = r#"
[camera]
position = [0.0, 1.0, 6.0]
look_at = [0.0, 1.5, 0.0]
fov_y = 50.0
[medium]
kt = [0.15, 0.15, 0.15]
albedo = [1.0, 1.0, 1.0]
phase = "hg"
g = 0.8
[[lights]]
name = "ahead"
position = [0.5, 2.0, -2.0]
intensity = [40.0, 40.0, 40.0]
"#;
    let frame = scene::Scene::from_toml_str(toml, "hg.toml")
        .unwrap()
        .frame(0.0);
    let hg = taylor4_vs_gl16(&World::new(&frame));
    println!("taylor4 vs gl16, HG 0.8: relative RMSE {hg:.2e}");
    assert!(hg > 5e-2, "{hg}");
}

#[test]
fn constant_r_is_close_in_an_optically_thin_medium() {
    let toml = r#"
[camera]
position = [0.0, 1.0, 4.0]
look_at = [0.0, 1.0, 0.0]
fov_y = 50.0
[[media]]
name = "thin ball"
kt = [0.05, 0.05, 0.05]
albedo = [1.0, 1.0, 1.0]
phase = "isotropic"
sphere = { center = [0.0, 1.0, 0.0], radius = 1.0 }
[[lights]]
name = "side"
position = [2.5, 1.0, 0.0]
intensity = [50.0, 50.0, 50.0]
"#;
    let frame = scene::Scene::from_toml_str(toml, "thin.toml")
        .unwrap()
        .frame(0.0);
    let world = World::new(&frame);
    let exact = render(&world, AnalyticOptions::default());
    let paper = render(
        &world,
        AnalyticOptions {
            bounded: BoundedModel::ConstantR,
            ..AnalyticOptions::default()
        },
    );
    let m = compare(&paper, &exact).unwrap();
    println!(
        "constant R vs exact paths: relative RMSE {:.2e}",
        m.relative_rmse
    );
    // docs/math.md §6: for kt = 0.05, a unit sphere and the light at 2.5, the volume-mean R errs by
    // 2.1% (median) to 4.9% (max) per ray; it must be that close, and not exact.
    assert!(m.relative_rmse < 5e-2 && m.relative_rmse > 1e-4, "{m:?}");
}

#[test]
fn empty_image_sizes_give_empty_images() {
    let frame = scene::builtin::load("stacked-planes").unwrap().frame(0.0);
    let world = World::new(&frame);
    for (w, h) in [(0, 10), (10, 0), (0, 0)] {
        let (img, _) = crepuscular_cpu::analytic::render(&world, w, h, &AnalyticOptions::default());
        assert_eq!((img.width, img.height, img.rgb.len()), (w, h, 0));
        let r = crepuscular_cpu::reference::render(
            &world,
            w,
            h,
            &crepuscular_cpu::ReferenceOptions::default(),
            &|_| {},
        );
        assert!(r.image.rgb.is_empty());
        assert_eq!(r.relative_noise, 0.0);
    }
}
