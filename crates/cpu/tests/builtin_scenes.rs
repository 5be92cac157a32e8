//! Every built-in scene: the analytic renderer against the reference renderer, per pixel.

mod common;

use crepuscular_cpu::World;

/// Image size of the comparisons: small enough for CI, large enough for shadows to be many
/// pixels wide.
const W: usize = 160;
const H: usize = 120;
/// Reference samples per light per media piece of each ray to start from; doubled until the
/// reference's estimated relative RMSE is below [`NOISE`] (the count used is printed).
const SPP: u32 = 512;
/// Reference noise target: a third of the 1% tolerance, so that the comparison measures the
/// analytic renderer and not the reference's noise.
const NOISE: f64 = 3e-3;

fn check(name: &str) {
    let scene = scene::builtin::load(name).unwrap();
    let frame = scene.frame(0.0);
    let world = World::new(&frame);
    let reference = common::reference_to_noise(&world, W, H, SPP, NOISE);
    let actual = common::analytic(&world, W, H);
    if std::env::var_os("CPU_TEST_DUMP").is_some() {
        println!(
            "{}",
            common::write_failure(name, &actual, &reference.image, &frame.tone_mapping)
        );
    }
    // 1% is the project's accuracy figure (docs/architecture.md §6).
    common::assert_close(name, &actual, &reference, 1e-2, &frame.tone_mapping);
    // The reference's own noise estimate must be well below it for the comparison to mean
    // something.
    assert!(
        reference.relative_noise <= NOISE,
        "{name}: reference noise {} too high for a 1% test",
        reference.relative_noise
    );
}

#[test]
fn sphere_spot() {
    check("sphere-spot");
}
#[test]
fn stacked_planes() {
    check("stacked-planes");
}
#[test]
fn two_pens() {
    check("two-pens");
}
#[test]
fn three_media() {
    check("three-media");
}
#[test]
fn many_planes() {
    check("many-planes");
}
#[test]
fn complex() {
    check("complex");
}
#[test]
fn bunny_fog() {
    check("bunny-fog");
}
#[test]
fn window_sun() {
    check("window-sun");
}
#[test]
fn valley_fog() {
    check("valley-fog");
}
