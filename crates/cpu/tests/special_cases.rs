//! Configurations the paper's method must get right, each a test against the reference:
//! shadow in shadow (one light, and two casters under two lights), the camera inside a shadow
//! volume, the camera inside a bounded medium, the light inside a bounded medium, an open mesh
//! as a caster, and the light inside a closed caster and inside an open one. Each test first
//! checks that its scene really is the configuration it names. The scenes are in testdata/,
//! shared with crates/gpu/tests/special_cases.rs, which holds the GPU renderer to this one.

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

/// A scene of testdata/ (shared with crates/gpu/tests/special_cases.rs, which holds the GPU
/// renderer to this one), prepared.
fn testdata(file: &str) -> (World, scene::Frame) {
    testdata_edited(file, |t| t)
}

/// [`testdata`] with `edit` applied to the file's text.
fn testdata_edited(file: &str, edit: impl Fn(String) -> String) -> (World, scene::Frame) {
    let path = format!("{}/../../testdata/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let frame = scene::Scene::from_toml_str(&edit(text), &path)
        .unwrap()
        .frame(0.0);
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
    let (world, frame) = testdata("camera-in-shadow.toml");
    let camera = world.camera.position();
    assert!(
        world.shadow_count(0, camera) >= 1,
        "camera is not in shadow"
    );
    compare("camera-in-shadow", &world, &frame.tone_mapping);
}

#[test]
fn camera_inside_a_bounded_medium() {
    // The fog ball, and a box of about its size in its place (the two shapes' ray intervals
    // are separate code on the GPU).
    for (name, shape) in [
        ("camera-in-medium", None),
        ("camera-in-box-medium", Some(BOX)),
    ] {
        let (world, frame) = testdata_edited("camera-in-medium.toml", |t| match shape {
            Some(b) => {
                assert!(t.contains(BALL), "the ball is not in the file");
                t.replace(BALL, b)
            }
            None => t,
        });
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
        compare(name, &world, &frame.tone_mapping);
    }
}

/// testdata/camera-in-medium.toml's fog ball, and the box that replaces it in a variant.
const BALL: &str = "sphere = { center = [0.0, 1.5, 2.5], radius = 3.2 }";
const BOX: &str = "box = { min = [-3.2, -1.7, -0.7], max = [3.2, 4.7, 5.7] }";

#[test]
fn light_inside_a_bounded_medium() {
    let (world, frame) = testdata("light-in-medium.toml");
    let shape = &world.media.bounded[0].shape;
    assert!(
        shape.contains(world.lights[0].position),
        "light outside the medium"
    );
    assert!(!shape.contains(world.camera.position()));
    compare("light-in-medium", &world, &frame.tone_mapping);
}

#[test]
fn overlapping_shadow_volumes_of_two_casters_and_two_lights() {
    let (world, frame) = testdata("two-casters-two-lights.toml");
    // For each light, the floor point behind the ball's centre lies in the shadow volumes of
    // both casters (count 2).
    let centre = glam::DVec3::new(0.3, 1.6, 0.2);
    for (light, l) in frame.lights.iter().enumerate() {
        let s = l.position;
        let below = s + (centre - s) * (s.y / (s.y - centre.y));
        assert_eq!(
            world.shadow_count(light, below),
            2,
            "light {light} at {below}"
        );
    }
    compare("two-casters-two-lights", &world, &frame.tone_mapping);
}

#[test]
fn an_open_mesh_casts_its_shadow() {
    let (world, frame) = testdata("open-teapot.toml");
    // The teapot is open: both sides of it count for the lamp.
    assert_eq!(sides(&frame, "teapot", "lamp"), geometry::ShadowSides::Both);
    assert!(world.notes.is_empty(), "{:?}", world.notes);
    compare("open-teapot", &world, &frame.tone_mapping);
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
