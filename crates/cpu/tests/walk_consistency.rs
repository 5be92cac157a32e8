//! The analytic renderer's shadow-count walk (`cpu::analytic::shadow_walk`): starting from the
//! exact count at the far end of a view ray and flipping at every shadow-plane crossing, it
//! must arrive at the camera with the camera's own exact count (`World::shadow_count` at O,
//! computed the same way as at the far end).
//!
//! The rays below come from built-in scenes at 400 × 300 where the far-end count used to be
//! taken at P + ε·n (the visible point pushed along its normal, ε = `SURFACE_EPS`·(1 + |P|∞)):
//! P lies on a back face just past a silhouette edge (the terminator of a column, a pillar, a
//! sphere), where the shadow wedge between that face and the edge's shadow plane is thinner
//! than ε, so the pushed point was on the lit side of a plane the ray had crossed, and the
//! walk arrived at the camera one below the camera's count (−1 for a lit camera; the cameras
//! of `complex` and `many-planes` are inside a column's shadow volume, count 1).

use crepuscular_cpu::analytic::{self, AnalyticOptions, ShadowWalk};
use crepuscular_cpu::flips::{Bins, ScreenFrame};
use crepuscular_cpu::world::SURFACE_EPS;
use crepuscular_cpu::{World, flips::Flip};

const W: usize = 400;
const H: usize = 300;

fn world(name: &str) -> World {
    World::new(&scene::builtin::load(name).unwrap().frame(0.0))
}

/// The walk of pixel (`x`, `y`) for light 0, from the tile lists the renderer uses, and from
/// every flip surface of the light tested directly (no binning).
fn walks(world: &World, x: usize, y: usize) -> (ShadowWalk, ShadowWalk) {
    let flips = world.flip_surfaces(0);
    let screen = ScreenFrame::new(&world.camera, W, H);
    let bins = Bins::new(&screen, &flips, 16);
    let ray = world
        .camera
        .primary_ray(x as u32, y as u32, W as u32, H as u32);
    let hit = world.closest_hit(ray.origin, ray.direction);
    let mut binned = ShadowWalk::default();
    analytic::shadow_walk(
        world,
        0,
        bins.at(x, y),
        ray.origin,
        ray.direction,
        hit.as_ref(),
        &mut binned,
    );
    // The same walk over all surfaces, through `Flip::crossing` (geometry's predicates).
    let mut direct = binned.clone();
    direct.crossings = flips
        .iter()
        .filter_map(|f: &Flip| f.crossing(ray.origin, ray.direction))
        .filter(|c| c.0 < binned.x_count)
        .collect();
    direct.crossings.sort_by(|a, b| a.0.total_cmp(&b.0));
    (binned, direct)
}

/// The pixel's configuration and its walk: the ray hits a face turned away from the light by
/// less than `max_turn` (sine of the angle), a shadow plane crossed in front of P lies within ε
/// of P, and the normal-pushed point's count differs from the on-ray count. Then the walk, from
/// the on-ray count, must arrive at the camera's count.
fn check_terminator_pixel(name: &str, x: usize, y: usize, max_turn: f64) {
    let world = world(name);
    let ray = world
        .camera
        .primary_ray(x as u32, y as u32, W as u32, H as u32);
    let hit = world
        .closest_hit(ray.origin, ray.direction)
        .unwrap_or_else(|| panic!("{name} ({x}, {y}): the ray must hit a surface"));
    let s = world.lights[0].position;
    let turn = hit.normal.dot((s - hit.point).normalize());
    assert!(
        turn < 0.0 && turn > -max_turn,
        "{name} ({x}, {y}): P must be on a face just past the light's terminator (n·l = {turn})"
    );
    let (walk, direct) = walks(&world, x, y);
    let eps = SURFACE_EPS * (1.0 + hit.point.abs().max_element());
    let last = walk
        .crossings
        .last()
        .expect("the ray crosses a shadow plane");
    assert!(
        hit.t - last.0 < 2.0 * eps && last.1 == 1,
        "{name} ({x}, {y}): the last crossing ({last:?}) must enter shadow within 2ε of P \
         (L = {}, ε = {eps:.2e})",
        hit.t
    );
    // The old far-end point, pushed off the ray along the normal, is on the lit side.
    let pushed = world.shadow_count(0, hit.point + eps * hit.normal);
    assert!(
        pushed < walk.end_count,
        "{name} ({x}, {y}): the pushed point's count {pushed} should be below the ray's {}",
        walk.end_count
    );
    let camera = i64::from(world.shadow_count(0, world.camera.position()));
    assert_eq!(
        walk.camera_count(),
        camera,
        "{name} ({x}, {y}): walk {walk:?} does not arrive at the camera's count"
    );
    assert_eq!(direct.camera_count(), camera, "{name} ({x}, {y}): unbinned");
    assert_eq!(walk.crossings.len(), direct.crossings.len());
}

#[test]
fn walk_beside_a_column_terminator_arrives_at_the_camera_count() {
    // complex: a column's back face turned 0.37° from the light.
    check_terminator_pixel("complex", 97, 101, 0.02);
}

#[test]
fn walk_beside_a_pillar_terminator_arrives_at_the_camera_count() {
    // many-planes: a pillar's back face turned 0.006° from the light.
    check_terminator_pixel("many-planes", 146, 93, 0.001);
}

#[test]
fn walk_beside_a_sphere_terminator_under_a_spot_arrives_at_the_camera_count() {
    // sphere-spot: the sphere's back face turned 2.6° from the light, inside the spot's cone.
    check_terminator_pixel("sphere-spot", 189, 97, 0.05);
}

#[test]
fn every_walk_of_every_builtin_scene_arrives_at_the_camera_count() {
    // The renderer's own tally over every pixel (walks that reach the camera with another
    // count than its exact one, or pass below 0). Before the count point was put on the view
    // ray, 2 to 98 walks per scene at this size failed.
    let mut total = 0;
    for name in scene::builtin::names() {
        let world = world(name);
        let (_, stats) = analytic::render(&world, W, H, &AnalyticOptions::default());
        // Every scene has a medium in front of a good part of the image (three-media, bounded
        // media only, has the fewest: about a ninth of its pixels).
        assert!(
            stats.walks > W * H / 20,
            "{name}: only {} walks",
            stats.walks
        );
        assert_eq!(
            stats.inconsistent_walks,
            0,
            "{name}: {}",
            stats.note().unwrap_or_default()
        );
        assert!(stats.note().is_none());
        total += stats.walks;
    }
    assert!(total > 5 * W * H, "{total} walks over the built-in scenes");
}
