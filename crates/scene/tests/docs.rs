//! docs/scene-format.md stays true: its complete example loads, and the defaults it documents
//! are the ones the loader applies.

use std::path::PathBuf;

use glam::DVec3;
use scene::{Scene, ToneMap, Wrap};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn complete_example_loads() {
    let doc = std::fs::read_to_string(repo().join("docs/scene-format.md")).unwrap();
    let section = doc
        .split("## Complete example")
        .nth(1)
        .expect("the section exists");
    let start = section.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let end = start + section[start..].find("```").unwrap();
    let text = &section[start..end];
    // As if saved in scenes/, so that `../assets/bunny.obj` resolves.
    let s = Scene::from_toml_str(text, repo().join("scenes/example.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.name, "example");
    assert_eq!(s.duration, 6.0);
    assert_eq!(s.lights.len(), 2);
    assert_eq!(s.media.len(), 1);
    assert_eq!(s.objects.len(), 3);
    assert!(s.lights[0].spot.is_some());
    assert_eq!(s.tone_mapping.exposure, 0.5);
    // The ring spins: a full turn in 6 s, so a quarter turn at 1.5 s.
    let f = s.frame(1.5);
    let x = f.objects[1].world_from_object.transform_vector3(DVec3::X);
    // Rotation by exactly 90° in f64: components within 1e-12 of 0 and −1.
    assert!((x - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-12, "{x}");
}

#[test]
fn documented_defaults() {
    let text = r#"
[camera]
position = [0, 1, 5]
look_at = [0, 1, 0]

[medium]
kt = [0.1, 0.2, 0.3]

[[media]]
kt = [1, 1, 1]
g = 0.5
sphere = { radius = 1 }

[[lights]]
type = "spot"
position = [0, 3, 0]
intensity = [1, 1, 1]
direction = [0, -1, 0]
cone_angle = 30
animation.position = { keys = [ { t = 0, value = [0, 3, 0] }, { t = 1, value = [1, 3, 0] } ] }

[[objects]]
uv_sphere = { radius = 1 }

[[objects]]
torus = { major_radius = 1, minor_radius = 0.25 }
"#;
    let s = Scene::from_toml_str(text, "defaults.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.name, "defaults");
    assert_eq!(s.description, "");
    assert_eq!(
        s.duration, 1.0,
        "duration defaults to the end of the longest track"
    );
    let c = &s.camera;
    assert_eq!(c.up(), DVec3::Y);
    assert_eq!(c.fov_y_deg(), 45.0);
    assert_eq!(c.resolution(), [800, 600]);
    assert_eq!((c.near(), c.far()), (0.05, 1000.0));
    assert_eq!(s.tone_mapping.exposure, 0.0);
    assert_eq!(s.tone_mapping.operator, ToneMap::Aces);
    let m = s.medium.as_ref().unwrap();
    assert_eq!(m.albedo(), [1.0; 3]);
    assert_eq!(m.ambient(), [0.0; 3]);
    assert_eq!(m.phase(), scatter::Phase::Isotropic);
    assert_eq!(
        s.media[0].medium.phase(),
        scatter::Phase::HenyeyGreenstein { g: 0.5 }
    );
    assert_eq!(s.media[0].name, "media[0]");
    let l = &s.lights[0];
    assert_eq!(l.name, "lights[0]");
    assert_eq!(l.position.wrap(), Wrap::Clamp);
    let spot = l.spot.as_ref().unwrap();
    assert_eq!(spot.soft_edge_deg(), 0.0);
    assert_eq!(spot.cone_length(), 0.2);
    assert_eq!(spot.cone_segments(), 32);
    let o = &s.objects[0];
    assert!(o.casts_shadow && o.visible);
    assert_eq!(o.scale, DVec3::ONE);
    assert_eq!(o.material.diffuse, DVec3::splat(0.8));
    assert_eq!(o.material.specular, DVec3::ZERO);
    assert_eq!(o.material.shininess, 32.0);
    // uv_sphere: segments 32, rings 16 → 2·32·15 triangles; torus 48 × 24 → 2·48·24.
    assert_eq!(o.mesh.triangles.len(), 960);
    assert_eq!(s.objects[1].mesh.triangles.len(), 2 * 48 * 24);
    assert_eq!(o.name, "uv_sphere[0]");
}
