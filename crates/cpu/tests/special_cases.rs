//! Configurations the paper's method must get right, each a test against the reference:
//! shadow in shadow, the camera inside a shadow volume, the camera inside a bounded medium,
//! the light inside a bounded medium, and the light inside a closed caster and inside an open
//! one. Each test first checks that its scene really is the configuration it names.

mod common;

use crepuscular_cpu::World;

const W: usize = 120;
const H: usize = 90;
/// Reference noise target: a third of the 1% tolerance.
const NOISE: f64 = 3e-3;

fn compare(name: &str, world: &World, tm: &scene::ToneMapping) {
    let reference = common::reference_to_noise(world, W, H, 256, NOISE);
    let actual = common::analytic(world, W, H);
    if std::env::var_os("CPU_TEST_DUMP").is_some() {
        println!(
            "{}",
            common::write_failure(name, &actual, &reference.image, tm)
        );
    }
    // 1%: the project's renderer-agreement figure (docs/architecture.md §6).
    common::assert_close(name, &actual, &reference, 1e-2, tm);
    assert!(
        reference.relative_noise <= NOISE,
        "{name}: reference too noisy"
    );
}

fn world(toml: &str) -> (World, scene::Frame) {
    let scene = scene::Scene::from_toml_str(toml, "test.toml").unwrap();
    let frame = scene.frame(0.0);
    (World::new(&frame), frame)
}

#[test]
fn shadow_in_shadow_stacked_planes() {
    let frame = scene::builtin::load("stacked-planes").unwrap().frame(0.0);
    let world = World::new(&frame);
    // The configuration: some visible floor points lie in both slabs' shadow volumes.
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
    assert!(max_count >= 2, "no visible point is in two shadow volumes");
    compare("shadow-in-shadow", &world, &frame.tone_mapping);
}

#[test]
fn camera_inside_a_shadow_volume() {
    let (world, frame) = world(
        r#"
[camera]
position = [0.0, 1.4, 0.5]
look_at = [5.0, 0.4, -3.0]
fov_y = 60.0
[medium]
kt = [0.12, 0.12, 0.12]
albedo = [1.0, 1.0, 1.0]
phase = "hg"
g = 0.4
[[lights]]
name = "above"
position = [0.0, 6.0, 0.0]
intensity = [150.0, 140.0, 130.0]
[[objects]]
name = "roof"
box = { size = [2.0, 0.1, 2.0] }
translation = [0.0, 4.0, 0.0]
[[objects]]
name = "pillar"
box = { size = [0.4, 2.5, 0.4] }
translation = [4.0, 1.25, -2.0]
[[objects]]
name = "floor"
box = { size = [30.0, 0.2, 30.0] }
translation = [0.0, -0.1, 0.0]
"#,
    );
    let camera = world.camera.position();
    assert!(
        world.shadow_count(0, camera) >= 1,
        "camera is not in shadow"
    );
    compare("camera-in-shadow", &world, &frame.tone_mapping);
}

#[test]
fn camera_inside_a_bounded_medium() {
    let (world, frame) = world(
        r#"
[camera]
position = [0.0, 1.5, 5.0]
look_at = [0.0, 1.5, 0.0]
fov_y = 55.0
[[media]]
name = "fog ball"
kt = [0.25, 0.3, 0.35]
albedo = [0.9, 0.9, 0.9]
phase = "rayleigh"
ambient = [0.01, 0.01, 0.02]
sphere = { center = [0.0, 1.5, 2.5], radius = 3.2 }
[[lights]]
name = "key"
position = [0.5, 4.8, -1.0]
intensity = [120.0, 120.0, 120.0]
[[objects]]
name = "occluder"
box = { size = [0.8, 0.15, 0.8] }
translation = [0.3, 3.2, 0.2]
[[objects]]
name = "floor"
box = { size = [30.0, 0.2, 30.0] }
translation = [0.0, -0.1, 0.0]
[[objects]]
name = "wall"
box = { size = [30.0, 10.0, 0.2] }
translation = [0.0, 5.0, -3.0]
"#,
    );
    let camera = world.camera.position();
    assert!(
        world.media.bounded[0].shape.contains(camera),
        "camera outside the medium"
    );
    assert!(
        !world.media.bounded[0]
            .shape
            .contains(world.lights[0].position)
    );
    compare("camera-in-medium", &world, &frame.tone_mapping);
}

#[test]
fn light_inside_a_bounded_medium() {
    let (world, frame) = world(
        r#"
[camera]
position = [3.5, 2.2, 6.5]
look_at = [0.0, 1.5, 0.0]
fov_y = 50.0
[[media]]
name = "smoke box"
kt = [0.35, 0.35, 0.35]
albedo = [0.8, 0.8, 0.8]
phase = "hg"
g = 0.6
box = { min = [-2.0, 0.0, -2.0], max = [2.0, 4.0, 2.0] }
[[lights]]
name = "inside"
position = [0.0, 3.2, 0.0]
intensity = [60.0, 55.0, 50.0]
[[objects]]
name = "ball"
uv_sphere = { radius = 0.45, segments = 24, rings = 12 }
translation = [0.4, 1.9, 0.3]
[[objects]]
name = "floor"
box = { size = [30.0, 0.2, 30.0] }
translation = [0.0, -0.1, 0.0]
"#,
    );
    let shape = &world.media.bounded[0].shape;
    assert!(
        shape.contains(world.lights[0].position),
        "light outside the medium"
    );
    assert!(!shape.contains(world.camera.position()));
    compare("light-in-medium", &world, &frame.tone_mapping);
}

/// The sides of `object`'s shadow for `light` (geometry::ShadowSides), from its world mesh.
fn sides(frame: &scene::Frame, object: &str, light: &str) -> geometry::ShadowSides {
    let o = frame.objects.iter().find(|o| o.name == object).unwrap();
    let l = frame.lights.iter().find(|l| l.name == light).unwrap();
    geometry::silhouette::Caster::new(&o.mesh, glam::Mat4::IDENTITY)
        .unwrap()
        .shadow_sides(l.source())
}

/// A closed box around a lamp (testdata/light-inside-closed-caster.toml): its shadow is
/// everything outside the box, which no shadow plane bounds (the box has no light-facing face,
/// so no silhouette); the box's back faces do, counted 1 at infinity. Beside it a pillar outside
/// the box, in a second lamp's light. Twice: the box drawn (the view rays stop at it) and
/// invisible (the view rays cross its faces, the fog inside it lit).
#[test]
fn a_light_inside_a_closed_caster() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../testdata/light-inside-closed-caster.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    for visible in [true, false] {
        let text = text.replace("visible = true", &format!("visible = {visible}"));
        let frame = scene::Scene::from_toml_str(&text, path).unwrap().frame(0.0);
        let world = World::new(&frame);
        assert_eq!(sides(&frame, "cage", "caged"), geometry::ShadowSides::Back);
        assert_eq!(sides(&frame, "cage", "lamp"), geometry::ShadowSides::Front);
        assert_eq!(
            sides(&frame, "pillar", "caged"),
            geometry::ShadowSides::Front
        );
        assert!(world.notes.is_empty(), "{:?}", world.notes);
        // Everything outside the cage is dark to the caged lamp (the first light), inside it
        // is lit.
        assert!(world.shadow_count(0, world.camera.position()) >= 1);
        assert_eq!(world.shadow_count(0, glam::DVec3::new(-1.0, 1.2, 0.0)), 0);
        let name = if visible {
            "caged-light-drawn"
        } else {
            "caged-light-invisible"
        };
        compare(name, &world, &frame.tone_mapping);
    }
}

/// The open Utah teapot around a lamp in its body (testdata/light-inside-open-caster.toml):
/// light leaves through the gap between lid and rim, and the body's walls, which face away from
/// the lamp, shadow the rest. Both sides' shadow volumes are counted
/// (geometry::ShadowSides::Both).
#[test]
fn a_light_inside_an_open_caster() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../testdata/light-inside-open-caster.toml"
    );
    let frame = scene::Scene::from_toml_str(&std::fs::read_to_string(path).unwrap(), path)
        .unwrap()
        .frame(0.0);
    let world = World::new(&frame);
    assert_eq!(
        sides(&frame, "teapot", "inside"),
        geometry::ShadowSides::Both
    );
    // An open caster counts both sides for every light.
    assert_eq!(sides(&frame, "teapot", "lamp"), geometry::ShadowSides::Both);
    assert!(world.notes.is_empty(), "{:?}", world.notes);
    compare("open-teapot-light-inside", &world, &frame.tone_mapping);
}
