//! `height_fog = { base, scale }` in `[medium]` and `[[media]]`: it loads to a `Medium` with
//! that profile, bad values are located errors naming the key path, the frame's versions see
//! it, and the test scenes and the documentation's example load.

use std::path::{Path, PathBuf};

use glam::DVec3;
use scene::{Scene, SceneError};

/// Lines 1–3.
const CAMERA: &str = "[camera]\nposition = [0, 1, 5]\nlook_at = [0, 1, 0]\n";

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn load(text: &str) -> Scene {
    Scene::from_toml_str(text, "fog.toml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn load_err(text: &str) -> SceneError {
    match Scene::from_toml_str(text, "dir/fog.toml") {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

/// The error is at `line:column`, names `field` as its key path and in its text, and says
/// every word of `words`.
fn check(e: &SceneError, line: usize, column: usize, field: &str, words: &[&str]) {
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
        shown.starts_with(&format!("dir/fog.toml:{line}:{column}: {field}: ")),
        "`{shown}` does not start with dir/fog.toml:{line}:{column}: {field}:"
    );
    assert_eq!(e.field(), Some(field), "wrong field in `{shown}`");
    for w in words {
        assert!(shown.contains(w), "`{shown}` lacks `{w}`");
    }
}

/// A global medium whose line 6 is `line6` (the medium's kt on line 5).
fn global(line6: &str) -> String {
    format!("{CAMERA}[medium]\nkt = [0.35, 0.35, 0.35]\n{line6}\n")
}

/// A bounded medium whose line 7 is `line7` (its box on line 6).
fn bounded(line7: &str) -> String {
    format!(
        "{CAMERA}[[media]]\nkt = [0.8, 0.8, 0.8]\nbox = {{ min = [-1, 0, -1], max = [1, 2, 1] }}\n{line7}\n"
    )
}

#[test]
fn global_and_bounded_height_fogs_load_with_their_profile() {
    let s = load(&global("height_fog = { base = 0.5, scale = 1.5 }"));
    let m = s.medium.as_ref().unwrap();
    let fog = m.height_fog().expect("a height fog");
    assert_eq!((fog.base(), fog.scale()), (0.5, 1.5));
    assert!(!m.is_homogeneous());
    assert_eq!(m.kt(), [0.35; 3], "kt is the value at the base height");

    let s = load(&bounded("height_fog = { base = -0.25, scale = 0.4 }"));
    let fog = s.media[0].medium.height_fog().expect("a height fog");
    assert_eq!((fog.base(), fog.scale()), (-0.25, 0.4));
    // Without the key a medium stays homogeneous.
    let s = load(&format!("{CAMERA}[medium]\nkt = [0.1, 0.1, 0.1]\n"));
    assert!(s.medium.unwrap().height_fog().is_none());
    // Any TOML spelling of the table, and integers, are accepted.
    let s = load(&format!(
        "{CAMERA}[medium]\nkt = [0.1, 0.1, 0.1]\n[medium.height_fog]\nbase = 1\nscale = 2\n"
    ));
    let fog = *s.medium.unwrap().height_fog().unwrap();
    assert_eq!((fog.base(), fog.scale()), (1.0, 2.0));
}

#[test]
fn bounded_fog_base_is_a_world_height_not_moved_with_the_region() {
    let s = load(&format!(
        "{CAMERA}[[media]]\nkt = [0.8, 0.8, 0.8]\nsphere = {{ radius = 1 }}\ntranslation = [0, 3, 0]\nheight_fog = {{ base = 0.0, scale = 0.5 }}\nanimation.translation = {{ keys = [ {{ t = 0, value = [0, 0, 0] }}, {{ t = 1, value = [0, 2, 0] }} ] }}\n"
    ));
    let (a, b) = (s.frame(0.0), s.frame(1.0));
    assert_ne!(a.media[0].version, b.media[0].version);
    for f in [&a, &b] {
        let fog = f.media[0].medium.height_fog().unwrap();
        assert_eq!((fog.base(), fog.scale()), (0.0, 0.5));
    }
}

#[test]
fn scale_zero_and_negative_are_errors_at_the_scale() {
    // `height_fog = { base = 0.0, scale = ` is 35 characters: the value is at column 36.
    let e = load_err(&global("height_fog = { base = 0.0, scale = 0 }"));
    check(
        &e,
        6,
        36,
        "medium.height_fog.scale",
        &["scale height must be > 0", "got 0"],
    );
    let e = load_err(&bounded("height_fog = { base = 0.0, scale = -1.0 }"));
    check(
        &e,
        7,
        36,
        "media[0].height_fog.scale",
        &["scale height must be > 0", "got -1"],
    );
}

#[test]
fn non_finite_base_and_scale_are_errors() {
    let e = load_err(&global("height_fog = { base = 0.0, scale = nan }"));
    check(&e, 6, 36, "medium.height_fog.scale", &["is NaN", "finite"]);
    // `height_fog = { base = ` is 22 characters.
    let e = load_err(&global("height_fog = { base = -inf, scale = 1.0 }"));
    check(&e, 6, 23, "medium.height_fog.base", &["is -inf", "finite"]);
    // A base beyond the scene-scale range.
    let e = load_err(&global("height_fog = { base = 2e6, scale = 1.0 }"));
    check(&e, 6, 23, "medium.height_fog.base", &["scene-scale range"]);
    // And a scale height below it (f32 positions cannot resolve such a profile).
    let e = load_err(&global("height_fog = { base = 0.0, scale = 1e-9 }"));
    check(&e, 6, 36, "medium.height_fog.scale", &["scene-scale range"]);
}

#[test]
fn missing_keys_are_errors_naming_the_key_at_the_table() {
    // The missing key's path, located at the inline table (`height_fog = ` is 13 characters).
    let e = load_err(&global("height_fog = { base = 0.0 }"));
    check(
        &e,
        6,
        14,
        "medium.height_fog.scale",
        &["missing field `scale`", "scale height"],
    );
    let e = load_err(&bounded("height_fog = { scale = 1.0 }"));
    check(
        &e,
        7,
        14,
        "media[0].height_fog.base",
        &["missing field `base`", "base height"],
    );
}

#[test]
fn unknown_keys_are_errors() {
    // `height_fog = { base = 0.0, scale = 1.0, ` is 40 characters.
    let e = load_err(&global(
        "height_fog = { base = 0.0, scale = 1.0, top = 3.0 }",
    ));
    check(
        &e,
        6,
        41,
        "medium.height_fog.top",
        &["unknown field `top`", "`base`", "`scale`"],
    );
    // The fog is not animated: there is no `animation.height_fog`.
    let e = load_err(&bounded(
        "animation.height_fog = { keys = [ { t = 0, value = [0, 1, 0] } ] }",
    ));
    check(
        &e,
        7,
        11,
        "media[0].animation.height_fog",
        &["unknown field `height_fog`"],
    );
}

#[test]
fn a_nan_kt_of_a_height_fog_is_an_error_at_the_channel() {
    // The issue's "σt0 that is NaN": kt, the extinction at the base height, read as `nan`.
    // `kt = [0.35, ` is 12 characters.
    let text = format!(
        "{CAMERA}[medium]\nkt = [0.35, nan, 0.35]\nheight_fog = {{ base = 0.0, scale = 1.0 }}\n"
    );
    let e = load_err(&text);
    check(
        &e,
        5,
        13,
        "medium.kt[1]",
        &["is NaN", "finite number is required"],
    );
    // `kt = [` is 6 characters.
    let text = format!(
        "{CAMERA}[[media]]\nkt = [nan, 0.8, 0.8]\nbox = {{ min = [-1, 0, -1], max = [1, 2, 1] }}\nheight_fog = {{ base = 0.0, scale = 1.0 }}\n"
    );
    let e = load_err(&text);
    check(&e, 5, 7, "media[0].kt[0]", &["is NaN"]);
}

#[test]
fn frame_versions_include_the_fog_profile() {
    let a = load(&bounded("height_fog = { base = 0.0, scale = 1.0 }")).frame(0.0);
    let b = load(&bounded("height_fog = { base = 0.0, scale = 1.5 }")).frame(0.0);
    let c = load(&bounded("height_fog = { base = 0.1, scale = 1.0 }")).frame(0.0);
    let plain = load(&bounded("")).frame(0.0);
    let v = [&a, &b, &c, &plain].map(|f| f.media[0].version);
    for i in 0..4 {
        for j in 0..i {
            assert_ne!(v[i], v[j], "media versions {i} and {j}");
        }
    }
    // Static: the same version at every time.
    let s = load(&bounded("height_fog = { base = 0.0, scale = 1.0 }"));
    assert_eq!(s.frame(0.0).media[0].version, s.frame(3.0).media[0].version);

    // The global medium's version.
    let g = |line: &str| load(&global(line)).frame(0.0).medium_version();
    let (ga, gb, gc) = (
        g("height_fog = { base = 0.0, scale = 1.0 }"),
        g("height_fog = { base = 0.0, scale = 2.0 }"),
        g(""),
    );
    assert!(ga.is_some() && gb.is_some() && gc.is_some());
    assert_ne!(ga, gb);
    assert_ne!(ga, gc);
    let none = load(CAMERA).frame(0.0).medium_version();
    assert_eq!(none, None);
}

fn testdata(name: &str) -> Scene {
    Scene::from_file(repo().join("testdata").join(name)).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn height_test_scenes_load_as_described() {
    let s = testdata("height-point-light.toml");
    let m = s.medium.as_ref().unwrap();
    let fog = m.height_fog().unwrap();
    assert_eq!((fog.base(), fog.scale()), (0.0, 1.0));
    assert_eq!(s.camera.resolution(), [160, 120]);
    let light = s.lights[0].position.sample(0.0);
    assert_eq!(light, DVec3::new(0.0, 1.2, 0.0));
    // The caster-free region its comment promises: every caster lies at x >= 2.4 (the
    // pillar) or below y = 0 (the floor).
    let f = s.frame(0.0);
    for o in f.objects.iter().filter(|o| o.casts_shadow) {
        let b = o.mesh.bounds();
        assert!(b.min.x >= 2.39 || b.max.y <= 0.0, "{}: {b:?}", o.name);
    }

    let s = testdata("height-camera-above.toml");
    let fog = s.medium.as_ref().unwrap().height_fog().unwrap();
    assert_eq!((fog.base(), fog.scale()), (0.0, 0.4));
    assert!(s.camera.position().y >= 15.0 * fog.scale());
    let f = s.frame(0.0);
    let sun = f.lights.iter().find(|l| l.is_directional()).expect("a sun");
    let toward = -sun.directional.unwrap();
    assert!(
        toward.y > 0.0 && toward.y < 0.5,
        "a low sun: {}",
        toward.y.asin().to_degrees()
    );
}

#[test]
fn documented_example_loads() {
    let doc = std::fs::read_to_string(repo().join("docs/scene-format.md")).unwrap();
    let section = doc
        .split("### Height fog")
        .nth(1)
        .expect("the section exists");
    let start = section.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let end = start + section[start..].find("```").unwrap();
    let s = Scene::from_toml_str(&section[start..end], Path::new("docs-height-fog.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let fog = s.medium.as_ref().unwrap().height_fog().unwrap();
    assert_eq!((fog.base(), fog.scale()), (0.0, 1.0));
    assert!(s.media[0].medium.height_fog().is_some());
}
