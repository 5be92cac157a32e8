//! Every class of bad scene file gives `file:line:column: field: message`, never a panic.
//!
//! Each test writes a small scene whose offending token sits at a known line and column, and
//! checks the error's location, its field path and the words of its message.

use std::path::{Path, PathBuf};

use scene::{Scene, SceneError};

const CAMERA: &str = "[camera]\nposition = [0, 1, 5]\nlook_at = [0, 1, 0]\n";

fn load(text: &str) -> SceneError {
    load_at(text, Path::new("dir/bad.toml"))
}

fn load_at(text: &str, path: &Path) -> SceneError {
    match Scene::from_toml_str(text, path) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

/// Asserts the error is at `line:column` (1-based), its field path (if any) and that its
/// display starts with `dir/bad.toml:line:column:` and contains every word of `words`.
fn check(e: &SceneError, line: usize, column: usize, field: Option<&str>, words: &[&str]) {
    check_at(e, "dir/bad.toml", line, column, field, words)
}

fn check_at(
    e: &SceneError,
    file: &str,
    line: usize,
    column: usize,
    field: Option<&str>,
    words: &[&str],
) {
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
        shown.starts_with(&format!("{file}:{line}:{column}: ")),
        "`{shown}` does not start with {file}:line:column"
    );
    if let Some(f) = field {
        assert_eq!(e.field(), Some(f), "wrong field in `{shown}`");
        assert!(shown.contains(f), "`{shown}` does not name the field {f}");
    }
    for w in words {
        assert!(shown.contains(w), "`{shown}` lacks `{w}`");
    }
}

#[test]
fn syntax_error() {
    // A missing comma: the parser stops at the second number of `0.1 0.1`.
    let text = format!("{CAMERA}[medium]\nkt = [0.1, 0.1 0.1]\n");
    let e = load(&text);
    check(&e, 5, 12, None, &[]);
    assert!(matches!(e, SceneError::Parse { .. }));
    // An unterminated table header.
    let text = format!("{CAMERA}[medium\nkt = [0.1, 0.1, 0.1]\n");
    let e = load(&text);
    println!("{e}");
    check(&e, 4, 8, None, &[]);
}

#[test]
fn unknown_key() {
    let text = format!("{CAMERA}fov = 40\n");
    let e = load(&text);
    println!("{e}");
    check(&e, 4, 1, Some("camera.fov"), &["unknown field", "fov"]);
}

#[test]
fn unknown_key_in_array_of_tables() {
    let text = format!(
        "{CAMERA}\n[[lights]]\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\n\n[[lights]]\nposition = [0, 3, 0]\ncolour = [1, 1, 1]\n"
    );
    let e = load(&text);
    println!("{e}");
    check(
        &e,
        11,
        1,
        Some("lights[1].colour"),
        &["unknown field", "colour"],
    );
}

#[test]
fn wrong_type() {
    let text = format!("{CAMERA}fov_y = \"wide\"\n");
    let e = load(&text);
    println!("{e}");
    check(&e, 4, 9, Some("camera.fov_y"), &["invalid type"]);
}

#[test]
fn nan_literal() {
    let text = format!("{CAMERA}\n[[lights]]\nposition = [0, 3, 0]\nintensity = [1, nan, 1]\n");
    let e = load(&text);
    println!("{e}");
    check(&e, 7, 17, Some("lights[0].intensity[1]"), &["NaN"]);
}

#[test]
fn negative_kt() {
    let text = format!("{CAMERA}\n[medium]\nkt = [0.1, 0.1, -0.2]\n");
    let e = load(&text);
    println!("{e}");
    check(&e, 6, 17, Some("medium.kt[2]"), &["kt", ">= 0", "-0.2"]);
}

#[test]
fn g_out_of_range() {
    let text = format!(
        "{CAMERA}\n[medium]\nkt = [0.1, 0.1, 0.1]\nphase = \"henyey-greenstein\"\ng = 1.0\n"
    );
    let e = load(&text);
    println!("{e}");
    check(&e, 8, 5, Some("medium.g"), &["|g| < 1"]);
}

#[test]
fn missing_mesh_file() {
    let text = format!("{CAMERA}\n[[objects]]\nmesh = \"no-such.obj\"\n");
    let e = load(&text);
    println!("{e}");
    check(
        &e,
        6,
        8,
        Some("objects[0].mesh"),
        &["no-such.obj", "cannot read"],
    );
}

/// A fresh directory for files a test writes (removed at the start, left for inspection).
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("crepuscular-scene-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn infinite_literal() {
    let e = load(&format!("{CAMERA}fov_y = inf\n"));
    println!("{e}");
    check(&e, 4, 9, Some("camera.fov_y"), &["inf", "finite"]);
}

#[test]
fn zero_length_up_vector() {
    let e = load(&format!("{CAMERA}up = [0, 0, 0]\n"));
    println!("{e}");
    check(&e, 4, 6, Some("camera.up"), &["zero-length"]);
}

#[test]
fn up_parallel_to_view() {
    let e = load(&format!("{CAMERA}up = [0, 0, 2]\n"));
    check(&e, 4, 6, Some("camera.up"), &["parallel"]);
}

#[test]
fn albedo_outside_unit_interval() {
    let e = load(&format!(
        "{CAMERA}\n[medium]\nkt = [0.1, 0.1, 0.1]\nalbedo = [1.5, 0.5, 0.5]\n"
    ));
    println!("{e}");
    check(
        &e,
        7,
        11,
        Some("medium.albedo[0]"),
        &["albedo", "[0, 1]", "1.5"],
    );
}

#[test]
fn bounded_medium_errors() {
    // Negative kt in the second bounded medium.
    let text = format!(
        "{CAMERA}\n[[media]]\nkt = [1, 1, 1]\nsphere = {{ radius = 1 }}\n\n[[media]]\nkt = [1, -1, 1]\nbox = {{ min = [0, 0, 0], max = [1, 1, 1] }}\n"
    );
    let e = load(&text);
    println!("{e}");
    check(&e, 10, 10, Some("media[1].kt[1]"), &[">= 0"]);
    // An inverted box: max.y < min.y.
    let text = format!(
        "{CAMERA}\n[[media]]\nkt = [1, 1, 1]\nbox = {{ min = [0, 2, 0], max = [1, 1, 1] }}\n"
    );
    let e = load(&text);
    println!("{e}");
    check(&e, 7, 36, Some("media[0].box.max[1]"), &["exceed"]);
    // No region at all.
    let e = load(&format!("{CAMERA}\n[[media]]\nkt = [1, 1, 1]\n"));
    println!("{e}");
    assert_eq!(e.field(), Some("media[0]"));
    assert!(e.to_string().contains("box, sphere, mesh"));
}

#[test]
fn g_with_another_phase_and_hg_without_g() {
    let e = load(&format!(
        "{CAMERA}\n[medium]\nkt = [0.1, 0.1, 0.1]\nphase = \"rayleigh\"\ng = 0.5\n"
    ));
    check(&e, 8, 5, Some("medium.g"), &["henyey-greenstein"]);
    let e = load(&format!(
        "{CAMERA}\n[medium]\nkt = [0.1, 0.1, 0.1]\nphase = \"hg\"\n"
    ));
    check(&e, 7, 9, Some("medium.phase"), &["needs", "`g`"]);
    let e = load(&format!(
        "{CAMERA}\n[medium]\nkt = [0.1, 0.1, 0.1]\ng = -1.5\n"
    ));
    check(&e, 7, 5, Some("medium.g"), &["|g| < 1", "-1.5"]);
    let e = load(&format!(
        "{CAMERA}\n[medium]\nkt = [0.1, 0.1, 0.1]\nphase = \"mie\"\n"
    ));
    println!("{e}");
    check(&e, 7, 9, Some("medium.phase"), &["unknown variant", "mie"]);
}

#[test]
fn malformed_mesh_file() {
    let dir = temp_dir("malformed");
    std::fs::write(
        dir.join("broken.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
    )
    .unwrap();
    let path = dir.join("scene.toml");
    let e = load_at(
        &format!("{CAMERA}\n[[objects]]\nmesh = \"broken.obj\"\n"),
        &path,
    );
    println!("{e}");
    check_at(
        &e,
        &path.display().to_string(),
        6,
        8,
        Some("objects[0].mesh"),
        &["cannot load mesh", "broken.obj"],
    );
    assert!(matches!(e, SceneError::MeshLoad { .. }));
}

#[test]
fn mesh_that_cannot_cast_shadows() {
    // Three triangles on the edge 1–2: not edge-manifold.
    let dir = temp_dir("nonmanifold");
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
    std::fs::write(dir.join("fin.obj"), obj).unwrap();
    let path = dir.join("scene.toml");
    let text = format!("{CAMERA}\n[[objects]]\nmesh = \"fin.obj\"\n");
    let e = load_at(&text, &path);
    println!("{e}");
    check_at(
        &e,
        &path.display().to_string(),
        6,
        8,
        Some("objects[0].mesh"),
        &["not a valid shadow caster", "shared by 3"],
    );
    // Drawn without shadows, it loads.
    let text = format!("{CAMERA}\n[[objects]]\nmesh = \"fin.obj\"\ncasts_shadow = false\n");
    let s = Scene::from_toml_str(&text, &path).unwrap();
    assert_eq!(s.triangle_count(), 3);
}

#[test]
fn concave_medium_mesh() {
    // An octahedron whose top vertex is pushed below the equator: closed, outward, not convex.
    let dir = temp_dir("concave");
    let obj = "v 1 0 0\nv 0 0 1\nv -1 0 0\nv 0 0 -1\nv 0 -0.3 0\nv 0 -1 0\n\
               f 5 2 1\nf 5 3 2\nf 5 4 3\nf 5 1 4\nf 6 1 2\nf 6 2 3\nf 6 3 4\nf 6 4 1\n";
    std::fs::write(dir.join("dent.obj"), obj).unwrap();
    let path = dir.join("scene.toml");
    let e = load_at(
        &format!("{CAMERA}\n[[media]]\nkt = [1, 1, 1]\nmesh = \"dent.obj\"\n"),
        &path,
    );
    println!("{e}");
    check_at(
        &e,
        &path.display().to_string(),
        7,
        8,
        Some("media[0].mesh"),
        &["not convex"],
    );
}

#[test]
fn missing_required_key() {
    let e = load(&format!("{CAMERA}\n[[lights]]\nposition = [0, 3, 0]\n"));
    println!("{e}");
    let at = e.location().unwrap();
    assert_eq!(at.line, 5, "{e}");
    assert!(e.to_string().contains("missing field `intensity`"), "{e}");
    let e = load("[camera]\nposition = [0, 1, 5]\n");
    println!("{e}");
    assert!(e.to_string().contains("missing field `look_at`"), "{e}");
}

#[test]
fn object_shape_errors() {
    let e = load(&format!(
        "{CAMERA}\n[[objects]]\nbox = {{ size = [1, 1, 1] }}\nuv_sphere = {{ radius = 1 }}\n"
    ));
    println!("{e}");
    check(
        &e,
        7,
        13,
        Some("objects[0].uv_sphere"),
        &["one shape", "box", "uv_sphere"],
    );
    let e = load(&format!("{CAMERA}\n[[objects]]\ntranslation = [0, 1, 0]\n"));
    assert_eq!(e.field(), Some("objects[0]"));
    assert!(e.to_string().contains("needs a shape"));
    let e = load(&format!(
        "{CAMERA}\n[[objects]]\nbox = {{ size = [1, 0, 1] }}\n"
    ));
    check(&e, 6, 20, Some("objects[0].box.size[1]"), &["> 0"]);
    let e = load(&format!(
        "{CAMERA}\n[[objects]]\ntorus = {{ major_radius = 1, minor_radius = 2 }}\n"
    ));
    check(
        &e,
        6,
        44,
        Some("objects[0].torus.minor_radius"),
        &["smaller"],
    );
    let e = load(&format!(
        "{CAMERA}\n[[objects]]\nbox = {{ size = [1, 1, 1] }}\nscale = [1, -1, 1]\n"
    ));
    check(&e, 7, 9, Some("objects[0].scale"), &["> 0"]);
    let e = load(&format!(
        "{CAMERA}\n[[objects]]\nbox = {{ size = [1, 1, 1] }}\nmaterial = {{ diffuse = [0.5, 0.5, 2] }}\n"
    ));
    check(
        &e,
        7,
        35,
        Some("objects[0].material.diffuse[2]"),
        &["[0, 1]"],
    );
}

#[test]
fn light_errors() {
    let e = load(&format!(
        "{CAMERA}\n[[lights]]\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\ncone_angle = 30\n"
    ));
    println!("{e}");
    check(&e, 8, 14, Some("lights[0].cone_angle"), &["spot"]);
    let e = load(&format!(
        "{CAMERA}\n[[lights]]\ntype = \"spot\"\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\ndirection = [0, 0, 0]\ncone_angle = 30\n"
    ));
    check(&e, 9, 13, Some("lights[0].direction"), &["zero-length"]);
    let e = load(&format!(
        "{CAMERA}\n[[lights]]\ntype = \"spot\"\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\ndirection = [0, -1, 0]\ncone_angle = 95\n"
    ));
    check(&e, 10, 14, Some("lights[0].cone_angle"), &["[0.1, 85]"]);
    let e = load(&format!(
        "{CAMERA}\n[[lights]]\ntype = \"spot\"\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\ndirection = [0, -1, 0]\ncone_angle = 20\nsoft_edge = 25\n"
    ));
    check(&e, 11, 13, Some("lights[0].soft_edge"), &["cone_angle"]);
    let e = load(&format!(
        "{CAMERA}\n[[lights]]\ntype = \"spot\"\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\n"
    ));
    println!("{e}");
    assert_eq!(e.field(), Some("lights[0]"));
    assert!(e.to_string().contains("needs `direction`"));
    let e = load(&format!(
        "{CAMERA}\n[[lights]]\ntype = \"laser\"\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\n"
    ));
    check(
        &e,
        6,
        8,
        Some("lights[0].type"),
        &["unknown variant", "laser"],
    );
}

#[test]
fn track_errors() {
    let base = format!("{CAMERA}\n[[lights]]\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\n");
    let e = load(&format!(
        "{base}animation.position = {{ keys = [\n  {{ t = 0, value = [0, 3, 0] }},\n  {{ t = 0, value = [1, 3, 0] }},\n] }}\n"
    ));
    println!("{e}");
    check(
        &e,
        10,
        9,
        Some("lights[0].animation.position.keys[1].t"),
        &["increase"],
    );
    let e = load(&format!(
        "{base}animation.intensity = {{ keys = [ {{ t = 0, value = [1, nan, 1] }} ] }}\n"
    ));
    println!("{e}");
    check(
        &e,
        8,
        55,
        Some("lights[0].animation.intensity.keys[0].value[1]"),
        &["NaN"],
    );
    let e = load(&format!("{base}animation.position = {{ keys = [] }}\n"));
    check(
        &e,
        8,
        31,
        Some("lights[0].animation.position.keys"),
        &["at least one key"],
    );
    let e = load(&format!(
        "{base}animation.position = {{ wrap = \"bounce\", keys = [] }}\n"
    ));
    check(
        &e,
        8,
        31,
        Some("lights[0].animation.position.wrap"),
        &["unknown variant", "bounce"],
    );
}

#[test]
fn file_level_errors_name_the_file() {
    let e = Scene::from_file("no/such/scene.toml").unwrap_err();
    assert!(matches!(e, SceneError::Io { .. }));
    assert!(e.to_string().starts_with("no/such/scene.toml: "), "{e}");
    assert!(e.location().is_none());
    // A glTF whose JSON is broken on line 3, column 13 (the `}` closing an array).
    let dir = temp_dir("gltf-json");
    let path = dir.join("broken.gltf");
    std::fs::write(
        &path,
        "{\n  \"asset\": { \"version\": \"2.0\" },\n  \"nodes\": [}\n",
    )
    .unwrap();
    let e = Scene::from_gltf(&path).unwrap_err();
    println!("{e}");
    assert!(
        e.to_string()
            .starts_with(&format!("{}:3:13: glTF", path.display())),
        "{e}"
    );
}

#[test]
fn every_error_names_a_field_or_file_and_nothing_panics() {
    // Bad values in every numeric field of a light, one at a time: each must fail with the
    // field named, and none may panic.
    let fields = [
        ("position = [0, 3, nan]", "lights[0].position[2]"),
        ("position = [0, inf, 0]", "lights[0].position[1]"),
        ("intensity = [1, 1, -1]", "lights[0].intensity[2]"),
        ("intensity = [1, 1]", "lights[0].intensity"),
        ("intensity = \"bright\"", "lights[0].intensity"),
    ];
    for (line, field) in fields {
        let key = line.split(' ').next().unwrap();
        let mut text = format!("{CAMERA}\n[[lights]]\n");
        for default in ["position = [0, 3, 0]", "intensity = [1, 1, 1]"] {
            text += if default.starts_with(key) {
                line
            } else {
                default
            };
            text += "\n";
        }
        let e = load(&text);
        println!("{e}");
        assert!(e.field().unwrap().starts_with(field), "{field}: {e}");
        assert_eq!(
            e.location().unwrap().line,
            if key == "position" { 6 } else { 7 },
            "{e}"
        );
    }
}

#[test]
fn scale_accepts_a_number_or_three() {
    let base = format!("{CAMERA}\n[[objects]]\nbox = {{ size = [1, 1, 1] }}\n");
    let s = Scene::from_toml_str(&format!("{base}scale = 2\n"), "ok.toml").unwrap();
    assert_eq!(s.objects[0].scale, glam::DVec3::splat(2.0));
    let s = Scene::from_toml_str(&format!("{base}scale = [1, 2.5, 3]\n"), "ok.toml").unwrap();
    assert_eq!(s.objects[0].scale, glam::DVec3::new(1.0, 2.5, 3.0));
    let e = load(&format!("{base}scale = \"big\"\n"));
    println!("{e}");
    check(
        &e,
        7,
        9,
        Some("objects[0].scale"),
        &["a number or an array of 3 numbers"],
    );
    let e = load(&format!("{base}scale = [1, 2]\n"));
    println!("{e}");
    check(&e, 7, 9, Some("objects[0].scale"), &["3"]);
}
