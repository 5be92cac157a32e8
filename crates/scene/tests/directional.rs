//! Directional lights (the sun): `type = "directional"` in scene files, with `direction` and
//! `irradiance` and their animation tracks; the frame's unit travel direction, irradiance and
//! versions; located errors for every bad input; and the glTF importer's `KHR_lights_punctual`
//! directional lights (lux → W/m², the node's world −Z).

use std::path::{Path, PathBuf};

use geometry::LightSource;
use glam::DVec3;
use scene::{CasterId, Scene, SceneError};

const CAMERA: &str = "[camera]\nposition = [0, 1, 5]\nlook_at = [0, 1, 0]\n";

fn scene(text: &str) -> Scene {
    Scene::from_toml_str(text, "dir/sun.toml").unwrap_or_else(|e| panic!("{e}"))
}

fn load_err(text: &str) -> SceneError {
    match Scene::from_toml_str(text, Path::new("dir/bad.toml")) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

/// Asserts the error of `text` is at `line:column` (1-based), names `field` and contains every
/// word of `words`; returns its display.
fn check(text: &str, line: usize, column: usize, field: &str, words: &[&str]) -> String {
    let e = load_err(text);
    let shown = e.to_string();
    let at = e
        .location()
        .unwrap_or_else(|| panic!("no location in `{shown}`"));
    assert_eq!(
        (at.line, at.column),
        (line, column),
        "wrong place in `{shown}`"
    );
    assert!(
        shown.starts_with(&format!("dir/bad.toml:{line}:{column}: {field}: ")),
        "`{shown}` does not start with dir/bad.toml:{line}:{column}: {field}: "
    );
    assert_eq!(e.field(), Some(field), "wrong field in `{shown}`");
    for w in words {
        assert!(shown.contains(w), "`{shown}` lacks `{w}`");
    }
    shown
}

/// A directional light on line 5 whose keys start on line 7 (after `type`).
fn sun(keys: &str) -> String {
    format!("{CAMERA}\n[[lights]]\ntype = \"directional\"\n{keys}")
}

const SUN: &str = r#"
[camera]
position = [0, 1, 6]
look_at = [0, 1, 0]

[[lights]]
name = "sun"
type = "directional"
direction = [1, -2, 0.5]
irradiance = [3, 2, 1]

[[objects]]
box = { size = [1, 1, 1] }

[[objects]]
uv_sphere = { radius = 0.3 }
translation = [1, 2, 0]
casts_shadow = false
"#;

#[test]
fn a_directional_light_parses() {
    let s = scene(SUN);
    let l = &s.lights[0];
    assert!(l.is_directional());
    assert!(l.spot.is_none());
    assert_eq!(l.position.sample(0.0), DVec3::ZERO);
    // The travel direction is kept as written, normalised (keys are normalised by the loader).
    let t = DVec3::new(1.0, -2.0, 0.5).normalize();
    let keys = l.directional.as_ref().unwrap().keys();
    assert_eq!(keys.len(), 1);
    assert!((keys[0].value - t).length() < 1e-15);
    assert_eq!(
        s.duration, 0.0,
        "a still sun does not make the scene animated"
    );

    let f = s.frame(0.0);
    let fl = &f.lights[0];
    assert_eq!(fl.name, "sun");
    assert!(fl.is_directional());
    // A unit vector from f64 inputs: 1e-15 is rounding.
    let d = fl.directional.expect("a direction");
    assert!((d - t).length() < 1e-15, "{d}");
    assert!((d.length() - 1.0).abs() < 1e-15);
    assert_eq!(fl.source(), LightSource::Directional(d));
    assert_eq!(fl.position, DVec3::ZERO);
    // The irradiance, W/m², is carried in `intensity`.
    assert_eq!(fl.intensity, DVec3::new(3.0, 2.0, 1.0));
    assert!(fl.spot.is_none());
    // No falloff: every point receives the full irradiance.
    assert_eq!(fl.emission_toward(DVec3::new(100.0, -50.0, 3.0)), 1.0);
    // Casters: the shadow-casting objects only (no cone).
    let casters = f.casters(0);
    assert_eq!(casters.len(), 1);
    assert_eq!(casters[0].id, CasterId::Object(scene::ObjectId(0)));
    // Static: the same version at every time, and deterministic.
    assert_eq!(s.frame(5.0).lights[0].version, fl.version);
}

#[test]
fn a_point_light_is_still_a_point_source() {
    let s = scene(&format!(
        "{CAMERA}\n[[lights]]\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\n"
    ));
    let f = s.frame(0.0);
    assert!(!s.lights[0].is_directional());
    assert!(!f.lights[0].is_directional());
    assert_eq!(f.lights[0].directional, None);
    assert_eq!(
        f.lights[0].source(),
        LightSource::Point(DVec3::new(0.0, 3.0, 0.0))
    );
}

#[test]
fn animated_direction_and_irradiance_sample_as_expected() {
    let s = scene(&format!(
        "{CAMERA}\n[[lights]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nirradiance = [1, 1, 1]\n\
         animation.direction = {{ keys = [ {{ t = 0, value = [0, -1, 0] }}, {{ t = 2, value = [1, -1, 0] }} ] }}\n\
         animation.irradiance = {{ keys = [ {{ t = 0, value = [1, 1, 1] }}, {{ t = 2, value = [3, 1, 1] }} ] }}\n"
    ));
    assert_eq!(
        s.duration, 2.0,
        "the direction and irradiance tracks set the duration"
    );
    let (a, b, c, d) = (s.frame(0.0), s.frame(1.0), s.frame(2.0), s.frame(3.0));
    assert_eq!(a.lights[0].directional, Some(DVec3::NEG_Y));
    // Halfway between −Y and the normalised (1, −1, 0): the bisector, 22.5° from −Y toward
    // +X, after normalisation. 1e-12 for the rounding of √½ and of sin/cos.
    let half = 22.5f64.to_radians();
    let expected = DVec3::new(half.sin(), -half.cos(), 0.0);
    let mid = b.lights[0].directional.unwrap();
    assert!((mid - expected).length() < 1e-12, "{mid}");
    assert!((mid.length() - 1.0).abs() < 1e-15);
    let end = c.lights[0].directional.unwrap();
    assert!((end - DVec3::new(1.0, -1.0, 0.0).normalize()).length() < 1e-15);
    // Irradiance: linear, exact in binary.
    assert_eq!(a.lights[0].intensity, DVec3::new(1.0, 1.0, 1.0));
    assert_eq!(b.lights[0].intensity, DVec3::new(2.0, 1.0, 1.0));
    assert_eq!(c.lights[0].intensity, DVec3::new(3.0, 1.0, 1.0));
    // The sun turns: the version changes; clamped past the last key it holds still.
    assert_ne!(a.lights[0].version, b.lights[0].version);
    assert_ne!(b.lights[0].version, c.lights[0].version);
    assert_eq!(c.lights[0].version, d.lights[0].version);
    assert_eq!(s.frame(1.0).lights[0].version, b.lights[0].version);
}

#[test]
fn irradiance_alone_does_not_change_the_version() {
    let s = scene(&sun("direction = [0, -1, 0]\nirradiance = [1, 1, 1]\n\
         animation.irradiance = { keys = [ { t = 0, value = [1, 1, 1] }, { t = 4, value = [0, 0, 0] } ] }\n"));
    assert_eq!(s.duration, 4.0);
    let (a, b) = (s.frame(0.0), s.frame(2.0));
    assert_eq!(b.lights[0].intensity, DVec3::splat(0.5));
    assert_eq!(a.lights[0].version, b.lights[0].version);
}

#[test]
fn a_directional_light_never_shares_a_point_lights_version() {
    // A point light at S and a directional light along t = S hash different placements.
    let p = scene(&format!(
        "{CAMERA}\n[[lights]]\nposition = [0, -1, 0]\nintensity = [1, 1, 1]\n"
    ));
    let d = scene(&sun("direction = [0, -1, 0]\nirradiance = [1, 1, 1]\n"));
    assert_ne!(
        p.frame(0.0).lights[0].version,
        d.frame(0.0).lights[0].version
    );
}

#[test]
fn built_in_code_directional_lights_are_normalised_and_have_no_cone() {
    let camera = scene::Camera::new(
        DVec3::new(0.0, 1.0, 5.0),
        DVec3::ZERO,
        DVec3::Y,
        45.0,
        [64, 48],
        0.1,
        100.0,
    )
    .unwrap();
    let mut s = Scene::new("code", camera);
    let spot = scene::Spot::new(scene::Track::constant(DVec3::NEG_Y), 30.0, 0.0, 0.2, 16).unwrap();
    let keys = vec![
        scene::Key {
            t: 0.0,
            value: DVec3::new(0.0, 0.0, -4.0),
        },
        scene::Key {
            t: 3.0,
            value: DVec3::new(0.0, 0.0, 4.0),
        },
    ];
    let track = scene::Track::new(keys, scene::Wrap::Clamp, scene::Interpolation::Linear).unwrap();
    s.add_light(scene::Light {
        name: "sun".into(),
        position: scene::Track::constant(DVec3::new(0.0, 9.0, 0.0)),
        intensity: scene::Track::constant(DVec3::ONE),
        // A cone set by mistake is ignored for a directional light.
        spot: Some(spot),
        directional: Some(track),
    });
    assert_eq!(s.duration, 3.0);
    let f = s.frame(0.0);
    let l = &f.lights[0];
    assert_eq!(l.directional, Some(DVec3::NEG_Z), "normalised when sampled");
    assert_eq!(
        l.position,
        DVec3::ZERO,
        "a directional light has no position"
    );
    assert!(l.spot.is_none());
    assert!(
        f.casters(0)
            .iter()
            .all(|c| !matches!(c.id, CasterId::SpotCone(_)))
    );
    // Antiparallel keys halfway: the sample is zero, and the frame falls back to −Y rather than
    // giving NaN.
    assert_eq!(s.frame(1.5).lights[0].directional, Some(DVec3::NEG_Y));
}

#[test]
fn a_missing_direction_or_irradiance_is_named() {
    let e = load_err(&sun("irradiance = [1, 1, 1]\n"));
    assert_eq!(e.field(), Some("lights[0]"), "{e}");
    assert!(e.to_string().contains("needs `direction`"), "{e}");
    let e = load_err(&sun("direction = [0, -1, 0]\n"));
    assert_eq!(e.field(), Some("lights[0]"), "{e}");
    assert!(e.to_string().contains("needs `irradiance`"), "{e}");
    assert!(e.to_string().starts_with("dir/bad.toml:5:"), "{e}");
}

#[test]
fn a_zero_or_tiny_direction_is_refused() {
    check(
        &sun("direction = [0, 0, 0]\nirradiance = [1, 1, 1]\n"),
        7,
        13,
        "lights[0].direction",
        &["a directional light's direction must be non-zero"],
    );
    check(
        &sun("direction = [1e-7, 0, -1e-7]\nirradiance = [1, 1, 1]\n"),
        7,
        13,
        "lights[0].direction",
        &["must be non-zero", "below", "1e-6"],
    );
    // The smallest accepted length (MIN_LENGTH) loads, and is normalised.
    let s = scene(&sun("direction = [0, -1e-6, 0]\nirradiance = [1, 1, 1]\n"));
    assert_eq!(s.frame(0.0).lights[0].directional, Some(DVec3::NEG_Y));
}

#[test]
fn non_finite_and_out_of_range_values_are_refused() {
    check(
        &sun("direction = [0, -1e300, 0]\nirradiance = [1, 1, 1]\n"),
        7,
        17,
        "lights[0].direction[1]",
        &["scene-scale range"],
    );
    check(
        &sun("direction = [nan, -1, 0]\nirradiance = [1, 1, 1]\n"),
        7,
        14,
        "lights[0].direction[0]",
        &["NaN", "finite"],
    );
    check(
        &sun("direction = [0, -inf, 0]\nirradiance = [1, 1, 1]\n"),
        7,
        17,
        "lights[0].direction[1]",
        &["finite"],
    );
    check(
        &sun("direction = [0, -1, 0]\nirradiance = [inf, 1, 1]\n"),
        8,
        15,
        "lights[0].irradiance[0]",
        &["finite"],
    );
    check(
        &sun("direction = [0, -1, 0]\nirradiance = [1, 1, nan]\n"),
        8,
        21,
        "lights[0].irradiance[2]",
        &["NaN"],
    );
    // 1e400 overflows f64: refused at the value, whichever pass catches it.
    let e = load_err(&sun("direction = [0, -1, 0]\nirradiance = [1e400, 1, 1]\n"));
    let at = e.location().unwrap_or_else(|| panic!("no location: {e}"));
    assert_eq!((at.line, at.column), (8, 15), "{e}");
}

#[test]
fn a_negative_irradiance_is_refused() {
    check(
        &sun("direction = [0, -1, 0]\nirradiance = [1, -2, 1]\n"),
        8,
        18,
        "lights[0].irradiance[1]",
        &["irradiance must be >= 0", "-2"],
    );
}

#[test]
fn keys_a_directional_light_does_not_have_are_refused() {
    check(
        &sun("position = [0, 3, 0]\ndirection = [0, -1, 0]\nirradiance = [1, 1, 1]\n"),
        7,
        12,
        "lights[0].position",
        &["a directional light has no position (it is at infinity)"],
    );
    check(
        &sun("direction = [0, -1, 0]\nintensity = [1, 1, 1]\n"),
        8,
        13,
        "lights[0].intensity",
        &["a directional light's strength is `irradiance` in W/m², not `intensity`"],
    );
    check(
        &sun("direction = [0, -1, 0]\nirradiance = [1, 1, 1]\ncone_angle = 30\n"),
        9,
        14,
        "lights[0].cone_angle",
        &["spot", "no cone"],
    );
    check(
        &sun("direction = [0, -1, 0]\nirradiance = [1, 1, 1]\ncone_segments = 8\n"),
        9,
        17,
        "lights[0].cone_segments",
        &["no cone"],
    );
    // The first of several, in file order.
    check(
        &sun(
            "soft_edge = 2\ndirection = [0, -1, 0]\nirradiance = [1, 1, 1]\nposition = [0, 3, 0]\n",
        ),
        7,
        13,
        "lights[0].soft_edge",
        &["no cone"],
    );
    // Their animation tracks too.
    check(
        &sun(
            "direction = [0, -1, 0]\nirradiance = [1, 1, 1]\nanimation.position = { keys = [ { t = 0, value = [0, 3, 0] } ] }\n",
        ),
        9,
        22,
        "lights[0].animation.position",
        &["no position"],
    );
    check(
        &sun(
            "direction = [0, -1, 0]\nirradiance = [1, 1, 1]\nanimation.intensity = { keys = [ { t = 0, value = [1, 1, 1] } ] }\n",
        ),
        9,
        23,
        "lights[0].animation.intensity",
        &["`irradiance`", "W/m²"],
    );
}

#[test]
fn irradiance_on_a_point_or_spot_light_is_refused() {
    let point = format!(
        "{CAMERA}\n[[lights]]\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\nirradiance = [1, 1, 1]\n"
    );
    check(
        &point,
        8,
        14,
        "lights[0].irradiance",
        &["only used by directional lights", "intensity"],
    );
    // Also when the light has no intensity: the likelier mistake is the missing type.
    let no_type = format!("{CAMERA}\n[[lights]]\ndirection = [0, -1, 0]\nirradiance = [1, 1, 1]\n");
    check(
        &no_type,
        7,
        14,
        "lights[0].irradiance",
        &["type = \"directional\""],
    );
    let spot = format!(
        "{CAMERA}\n[[lights]]\ntype = \"spot\"\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\ndirection = [0, -1, 0]\ncone_angle = 20\n\
         animation.irradiance = {{ keys = [ {{ t = 0, value = [1, 1, 1] }} ] }}\n"
    );
    check(
        &spot,
        11,
        24,
        "lights[0].animation.irradiance",
        &["only used by directional lights"],
    );
    // A point light's `direction` names both kinds that use it.
    check(
        &format!(
            "{CAMERA}\n[[lights]]\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\ndirection = [0, -1, 0]\n"
        ),
        8,
        13,
        "lights[0].direction",
        &["spot", "directional"],
    );
}

#[test]
fn point_lights_still_need_position_and_intensity() {
    let e = load_err(&format!("{CAMERA}\n[[lights]]\nintensity = [1, 1, 1]\n"));
    assert_eq!(e.location().unwrap().line, 5, "{e}");
    assert!(e.to_string().contains("missing field `position`"), "{e}");
    let e = load_err(&format!(
        "{CAMERA}\n[[lights]]\ntype = \"spot\"\nposition = [0, 3, 0]\n"
    ));
    assert_eq!(e.location().unwrap().line, 5, "{e}");
    assert!(e.to_string().contains("missing field `intensity`"), "{e}");
}

#[test]
fn bad_animation_keys_are_located() {
    check(
        &sun(
            "direction = [0, -1, 0]\nirradiance = [1, 1, 1]\nanimation.direction = { keys = [ { t = 0, value = [0, -1, 0] }, { t = 1, value = [0, 0, 0] } ] }\n",
        ),
        9,
        82,
        "lights[0].animation.direction.keys[1].value",
        &["must be non-zero"],
    );
    check(
        &sun(
            "direction = [0, -1, 0]\nirradiance = [1, 1, 1]\nanimation.direction = { keys = [ { t = 0, value = [0, 2e6, 0] } ] }\n",
        ),
        9,
        55,
        "lights[0].animation.direction.keys[0].value[1]",
        &["scene-scale range"],
    );
    check(
        &sun(
            "direction = [0, -1, 0]\nirradiance = [1, 1, 1]\nanimation.irradiance = { keys = [ { t = 0, value = [1, 1, -0.5] } ] }\n",
        ),
        9,
        59,
        "lights[0].animation.irradiance.keys[0].value[2]",
        &["irradiance must be >= 0"],
    );
    check(
        &sun(
            "direction = [0, -1, 0]\nirradiance = [1, 1, 1]\nanimation.irradiance = { keys = [ { t = 1, value = [1, 1, 1] }, { t = 1, value = [2, 2, 2] } ] }\n",
        ),
        9,
        71,
        "lights[0].animation.irradiance.keys[1].t",
        &["increase strictly"],
    );
}

/// Every number of a directional scene replaced in turn by bad values: a valid scene or a
/// located error, never a panic.
#[test]
fn bad_values_anywhere_never_panic() {
    let text = format!(
        "{CAMERA}\n[[lights]]\ntype = \"directional\"\ndirection = [0.3, -1, 0.2]\nirradiance = [2, 1.5, 1]\n\
         animation.direction = {{ wrap = \"loop\", keys = [ {{ t = 0, value = [0.3, -1, 0.2] }}, {{ t = 2, value = [-0.3, -1, 0.2] }} ] }}\n\
         animation.irradiance = {{ keys = [ {{ t = 0, value = [2, 1.5, 1] }}, {{ t = 2, value = [1, 1, 1] }} ] }}\n\
         \n[[objects]]\nbox = {{ size = [1, 1, 1] }}\n"
    );
    scene(&text);
    let b = text.as_bytes();
    let mut numbers = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if (b[i].is_ascii_digit() || b[i] == b'-') && i > 0 && matches!(b[i - 1], b' ' | b'[') {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || matches!(b[i], b'.' | b'-')) {
                i += 1;
            }
            numbers.push((start, i));
        }
        i += 1;
    }
    assert!(numbers.len() > 20, "found only {} numbers", numbers.len());
    for &(a, z) in &numbers {
        for bad in [
            "nan", "-inf", "1e400", "1e300", "-1", "0", "1e-300", "\"x\"",
        ] {
            let mutated = format!("{}{}{}", &text[..a], bad, &text[z..]);
            match Scene::from_toml_str(&mutated, Path::new("dir/bad.toml")) {
                Err(e) => assert!(e.location().is_some(), "no location: {e}"),
                Ok(s) => {
                    for t in [0.0, 0.7, 1.0, 2.5] {
                        let l = &s.frame(t).lights[0];
                        let d = l.directional.expect("still directional");
                        assert!(
                            d.is_finite() && (d.length() - 1.0).abs() < 1e-12,
                            "{mutated}: {d}"
                        );
                        assert!(l.intensity.is_finite() && l.intensity.min_element() >= 0.0);
                    }
                }
            }
        }
    }
}

/// The `### Directional lights` example of docs/scene-format.md loads as described.
#[test]
fn documented_example_loads() {
    let doc = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/scene-format.md"),
    )
    .unwrap();
    let section = doc
        .split("### Directional lights")
        .nth(1)
        .expect("the section exists");
    let start = section.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let end = start + section[start..].find("```").unwrap();
    let s = scene(&format!("{CAMERA}\n{}", &section[start..end]));
    let l = &s.lights[0];
    assert!(l.is_directional());
    let f = s.frame(0.0);
    let d = f.lights[0].directional.unwrap();
    assert!((d.length() - 1.0).abs() < 1e-15 && d.y < 0.0, "{d}");
    assert!(s.duration > 0.0, "the example is animated");
}

// ---- glTF ------------------------------------------------------------------------------------

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(A[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The tetrahedron (0,0,0), (1,0,0), (0,1,0), (0,0,1), outward counter-clockwise faces.
fn buffer() -> Vec<u8> {
    let positions: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let indices: [u16; 12] = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    let mut b = Vec::new();
    for p in positions {
        for c in p {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in indices {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b
}

/// A tetrahedron and one directional light on a child node: the parent is translated by
/// `parent_translation`, scaled by 2 and turned +90° about Y; the child turned −45° about X.
fn sun_gltf(parent_translation: &str, light: &str) -> String {
    let data = base64(&buffer());
    // sin 45° = cos 45° = 0.70710678; half-angles 45° and −22.5° for the quaternions.
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "extensionsUsed": ["KHR_lights_punctual"],
  "extensions": {{"KHR_lights_punctual": {{"lights": [{light}]}}}},
  "scene": 0,
  "scenes": [{{"nodes": [0, 1]}}],
  "nodes": [
    {{"mesh": 0, "name": "tet"}},
    {{"name": "rig", "translation": {parent_translation}, "scale": [2, 2, 2],
      "rotation": [0, 0.70710678, 0, 0.70710678], "children": [2]}},
    {{"name": "sun node", "rotation": [-0.38268343, 0, 0, 0.92387953],
      "extensions": {{"KHR_lights_punctual": {{"light": 0}}}}}}
  ],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
  "buffers": [{{"byteLength": 72, "uri": "data:application/octet-stream;base64,{data}"}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": 48}},
    {{"buffer": 0, "byteOffset": 48, "byteLength": 24}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]}},
    {{"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}}
  ]
}}
"#
    )
}

const SUN_LIGHT: &str =
    r#"{"type": "directional", "name": "sun", "color": [1.0, 0.5, 0.25], "intensity": 683.0}"#;

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "crepuscular-scene-directional-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

// glTF stores f32: 1e-6 is well above the f32 rounding of the quaternions and colours (6e-8)
// and far below any convention mistake (a factor, a sign, an axis).
const EPS: f64 = 1e-6;

#[test]
fn gltf_directional_light_imports_with_irradiance_and_world_direction() {
    let path = write("sun.gltf", &sun_gltf("[5, 6, 7]", SUN_LIGHT));
    let s = Scene::from_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    // The file's light is a light: no default one is added.
    assert_eq!(s.lights.len(), 1, "{:?}", s.lights);
    assert!(
        !s.notes.iter().any(|n| n.contains("default point light")),
        "{:?}",
        s.notes
    );
    assert!(
        !s.notes.iter().any(|n| n.contains("skipped")),
        "{:?}",
        s.notes
    );
    let l = &s.lights[0];
    assert_eq!(l.name, "sun");
    assert!(l.is_directional() && l.spot.is_none());
    let f = s.frame(0.0);
    let sun = &f.lights[0];
    // E = colour × 683 lux / 683 lm/W = colour W/m².
    assert_eq!(scene::LUMENS_PER_WATT, 683.0);
    let e = DVec3::new(1.0, 0.5, 0.25) * 683.0 / scene::LUMENS_PER_WATT;
    assert!((sun.intensity - e).length() < EPS, "{}", sun.intensity);
    assert!((sun.intensity - DVec3::new(1.0, 0.5, 0.25)).length() < EPS);
    // −Z turned −45° about X: (0, −√½, −√½); then +90° about Y: (−√½, −√½, 0). The parent's
    // scale and translation change neither the (normalised) direction nor anything else.
    let t = sun.directional.expect("directional");
    let expected = DVec3::new(-1.0, -1.0, 0.0).normalize();
    assert!((t - expected).length() < EPS, "{t}");
    assert!((t.length() - 1.0).abs() < 1e-12);
    assert_eq!(sun.source(), LightSource::Directional(t));
    assert_eq!(sun.position, DVec3::ZERO);
}

#[test]
fn gltf_directional_light_on_a_far_node_is_not_refused() {
    // A directional light has no position: its node's translation does not matter.
    let path = write("far-sun.gltf", &sun_gltf("[0, 1e20, 0]", SUN_LIGHT));
    let s = Scene::from_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    let t = s.frame(0.0).lights[0].directional.unwrap();
    assert!(
        (t - DVec3::new(-1.0, -1.0, 0.0).normalize()).length() < EPS,
        "{t}"
    );
}

#[test]
fn gltf_bad_directional_light_is_an_error_naming_it() {
    let light = SUN_LIGHT.replace("683.0", "-5.0");
    let path = write("dark-sun.gltf", &sun_gltf("[0, 0, 0]", &light));
    match Scene::from_gltf(&path) {
        // A negative intensity is refused by the glTF crate's validation or by the importer.
        Err(e) => {
            let shown = e.to_string();
            assert!(shown.contains("dark-sun.gltf"), "{shown}");
        }
        Ok(s) => panic!("a negative irradiance loaded: {:?}", s.lights),
    }
    // A node that collapses −Z (scale 0) has no direction to travel along.
    let text =
        sun_gltf("[0, 0, 0]", SUN_LIGHT).replace("\"scale\": [2, 2, 2]", "\"scale\": [0, 0, 0]");
    let path = write("flat-sun.gltf", &text);
    let e = Scene::from_gltf(&path).unwrap_err().to_string();
    assert!(e.contains("sun") && e.contains("direction"), "{e}");
}
