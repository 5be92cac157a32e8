//! The reference renderer's determinism and its own noise estimate.

use crepuscular_cpu::diff::compare;
use crepuscular_cpu::{ReferenceOptions, World};

const W: usize = 100;
const H: usize = 75;

fn render(world: &World, spp: u32, seed: u64) -> crepuscular_cpu::ReferenceOutput {
    crepuscular_cpu::reference::render(world, W, H, &ReferenceOptions { spp, seed }, &|_| {})
}

#[test]
fn same_seed_same_image_on_any_number_of_threads() {
    let frame = scene::builtin::load("stacked-planes").unwrap().frame(0.0);
    let world = World::new(&frame);
    let a = render(&world, 16, 5);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = one.install(|| render(&world, 16, 5));
    assert_eq!(a.image, b.image);
    let c = render(&world, 16, 6);
    assert_ne!(a.image, c.image, "the seed changes nothing");
}

#[test]
fn noise_estimate_predicts_the_difference_between_two_seeds() {
    // Two independent estimates A and B of the same image differ by
    // E|A − B|² = Var A + Var B, so their relative RMSE must match
    // sqrt(noise_A² + noise_B²) computed from each image's own estimate.
    let frame = scene::builtin::load("sphere-spot").unwrap().frame(0.0);
    let world = World::new(&frame);
    for spp in [16, 128] {
        let (a, b) = (render(&world, spp, 1), render(&world, spp, 2));
        let measured = compare(&a.image, &b.image).unwrap().relative_rmse;
        let predicted = a.relative_noise.hypot(b.relative_noise);
        println!("{spp} spp: measured {measured:.3e}, predicted {predicted:.3e}");
        // The prediction is itself a sum of 22 500 noisy per-pixel terms dominated by the
        // pixels near the light; a factor 1.5 either way bounds its sampling error here, while
        // a wrong variance formula (e.g. (A − B)² instead of (A − B)²/4) is off by 2.
        assert!(
            measured < 1.5 * predicted && measured > predicted / 1.5,
            "{spp} spp: measured {measured}, predicted {predicted}"
        );
    }
}
