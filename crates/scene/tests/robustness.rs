//! Issue 12: scene inputs that used to panic inside a dependency, allocate without bound, take
//! quadratic time or load wrongly. Each test failed before its fix; each asserts that the
//! error names the offending key (with its line and column) or file, and that nothing panics.

use std::path::{Path, PathBuf};

use scatter::ConvexShape;
use scene::{Limits, Scene, SceneError};

const CAMERA: &str = "[camera]\nposition = [0, 1, 5]\nlook_at = [0, 1, 0]\n";

fn load(text: &str) -> Result<Scene, SceneError> {
    Scene::from_toml_str(text, Path::new("dir/bad.toml"))
}

/// The error of `text`, which must name `field` at `line` and contain every word of `words`.
fn error_at(text: &str, line: usize, field: &str, words: &[&str]) -> String {
    error_with(text, &Limits::default(), line, field, words)
}

fn error_with(text: &str, limits: &Limits, line: usize, field: &str, words: &[&str]) -> String {
    let e = match Scene::from_toml_str_with(text, Path::new("dir/bad.toml"), limits) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    };
    let shown = e.to_string();
    assert_eq!(e.field(), Some(field), "wrong field in `{shown}`");
    assert_eq!(
        e.location().map(|l| l.line),
        Some(line),
        "wrong line in `{shown}`"
    );
    assert!(
        shown.starts_with("dir/bad.toml:"),
        "`{shown}` names no file"
    );
    for w in words {
        assert!(shown.contains(w), "`{shown}` lacks `{w}`");
    }
    shown
}

/// A folder of its own per test and process.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "crepuscular-robustness-{name}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// P1: two unit boxes, one at y = 1e20, panicked inside obvhs (bvh2_to_cwbvh.rs:465) in the
/// CPU and reference renderers; 1e19 did not. Now any coordinate beyond the scene-scale
/// range is refused at the value.
#[test]
fn p1_a_far_translation_is_a_located_error() {
    let text = format!(
        "{CAMERA}[[objects]]\nbox = {{ size = [1, 1, 1] }}\n\n[[objects]]\nbox = {{ size = [1, 1, 1] }}\ntranslation = [0, 1e20, 0]\n"
    );
    error_at(
        &text,
        9,
        "objects[1].translation[1]",
        &["scene-scale range", "1e6"],
    );
    // The edge of the range loads.
    let text = text.replace("1e20", "1e6");
    assert!(load(&text).is_ok());
    // Animation keys too.
    let text = format!(
        "{CAMERA}[[objects]]\nbox = {{ size = [1, 1, 1] }}\n[objects.animation.translation]\nkeys = [{{ t = 0, value = [0, 0, 0] }}, {{ t = 1, value = [3e19, 0, 0] }}]\n"
    );
    error_at(
        &text,
        7,
        "objects[0].animation.translation.keys[1].value[0]",
        &["scene-scale range"],
    );
}

/// P2: a scale of 1e30, or a spot light at 1e30, panicked in obvhs (bvh2_to_cwbvh.rs:369).
#[test]
fn p2_a_huge_scale_or_a_far_light_is_a_located_error() {
    let text = format!("{CAMERA}[[objects]]\nbox = {{ size = [1, 1, 1] }}\nscale = [1, 1, 1e30]\n");
    error_at(&text, 6, "objects[0].scale[2]", &["scene-scale range"]);
    let text = format!("{CAMERA}[[objects]]\nbox = {{ size = [1, 1, 1] }}\nscale = 1e-30\n");
    error_at(&text, 6, "objects[0].scale", &["scene-scale range"]);
    // A large mesh times a large (in-range) scale reaches beyond the range.
    let text =
        format!("{CAMERA}[[objects]]\nbox = {{ size = [1e6, 1, 1] }}\nscale = [1e3, 1, 1]\n");
    error_at(
        &text,
        6,
        "objects[0].scale",
        &["reaches", "scene-scale range"],
    );
    let text = format!(
        "{CAMERA}[[lights]]\ntype = \"spot\"\nposition = [0, 1e30, 0]\nintensity = [1, 1, 1]\ndirection = [0, -1, 0]\ncone_angle = 20\n"
    );
    error_at(&text, 6, "lights[0].position[1]", &["scene-scale range"]);
    let text = "[camera]\nposition = [0, 1, 5e7]\nlook_at = [0, 1, 0]\n";
    error_at(text, 2, "camera.position[2]", &["scene-scale range"]);
}

/// A spot's cone caster reaches cone_length / cos(angle) / cos(π / segments): at 85° and
/// 3 segments a length of 1e5 reaches 2.3e6, past the range.
#[test]
fn a_spot_cone_reaching_beyond_the_range_is_refused() {
    let spot = |length: &str| {
        format!(
            "{CAMERA}[[lights]]\ntype = \"spot\"\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\ndirection = [0, -1, 0]\ncone_angle = 85\ncone_segments = 3\ncone_length = {length}\n"
        )
    };
    error_at(
        &spot("1e5"),
        11,
        "lights[0].cone_length",
        &["cone caster reaches"],
    );
    assert!(load(&spot("1e4")).is_ok());
}

/// An OBJ vertex at 1e30 is refused naming the mesh file and the vertex.
#[test]
fn p2_a_far_obj_vertex_names_the_file() {
    let dir = temp_dir("far-obj");
    std::fs::write(
        dir.join("far.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 0 1e30\nf 1 2 3\n",
    )
    .unwrap();
    let text = format!("{CAMERA}[[objects]]\nmesh = \"far.obj\"\ncasts_shadow = false\n");
    let e = Scene::from_toml_str(&text, dir.join("s.toml")).unwrap_err();
    let shown = e.to_string();
    assert_eq!(e.field(), Some("objects[0].mesh"), "{shown}");
    assert!(
        shown.contains("far.obj")
            && shown.contains("vertex 2")
            && shown.contains("scene-scale range"),
        "{shown}"
    );
}

/// A scene file's resolution was not capped (only --size was): 100000² aborted on allocation.
#[test]
fn image_budget_just_under_and_just_over() {
    let text =
        "[camera]\nposition = [0, 1, 5]\nlook_at = [0, 1, 0]\nresolution = [100000, 100000]\n";
    error_at(
        text,
        4,
        "camera.resolution",
        &["image-side", "--limit image-side=100000"],
    );
    let at = |w: u32, h: u32| {
        format!("[camera]\nposition = [0, 1, 5]\nlook_at = [0, 1, 0]\nresolution = [{w}, {h}]\n")
    };
    // 8192² = 2^26 pixels is the pixel budget exactly.
    let s = load(&at(8192, 8192)).unwrap();
    assert_eq!(s.camera.resolution(), [8192, 8192]);
    error_at(
        &at(8192, 8193),
        4,
        "camera.resolution",
        &["--limit pixels="],
    );
    // A raised budget lets it through.
    let raised = Limits {
        pixels: 8192 * 8193,
        ..Limits::default()
    };
    assert!(Scene::from_toml_str_with(&at(8192, 8193), "a.toml", &raised).is_ok());
}

/// A 4- or 5-element vector where 3 are expected was accepted and its extra elements ignored
/// unchecked, even a negative kt or a string.
#[test]
fn vectors_must_have_exactly_three_elements() {
    let text = format!("{CAMERA}[medium]\nkt = [0.1, 0.1, 0.1, -5]\n");
    error_at(&text, 5, "medium.kt", &["exactly 3"]);
    let text = format!("{CAMERA}[medium]\nkt = [0.1, 0.1, 0.1, \"x\", 2]\n");
    error_at(&text, 5, "medium.kt", &["exactly 3"]);
    let text = format!("{CAMERA}[medium]\nkt = [0.1, 0.1]\n");
    error_at(&text, 5, "medium.kt", &["exactly 3"]);
    let text = "[camera]\nposition = [0, 1, 5]\nlook_at = [0, 1, 0]\nresolution = [64, 48, 2]\n";
    error_at(text, 4, "camera.resolution", &["exactly 2"]);
    let text = format!("{CAMERA}[[objects]]\nbox = {{ size = [1, 1, 1] }}\nscale = [1, 1, 1, 1]\n");
    error_at(&text, 6, "objects[0].scale", &["exactly 3"]);
}

/// A spot cone of 1e-5° or less leaked light and made the three renderers disagree.
#[test]
fn a_cone_narrower_than_f32_resolves_is_refused() {
    let spot = |angle: &str| {
        format!(
            "{CAMERA}[[lights]]\ntype = \"spot\"\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\ndirection = [0, -1, 0]\ncone_angle = {angle}\n"
        )
    };
    error_at(&spot("1e-5"), 9, "lights[0].cone_angle", &["[0.1, 85]"]);
    error_at(&spot("0.09"), 9, "lights[0].cone_angle", &["[0.1, 85]"]);
    assert!(load(&spot("0.1")).is_ok());
}

/// uv_sphere counts up to 65536 each asked for 8.6e9 triangles with no budget. The count is
/// checked before the mesh is built: 2·s·(k − 1) triangles exactly at the budget loads.
#[test]
fn generated_mesh_budget_just_under_and_just_over() {
    let sphere = |s: u32, k: u32| {
        format!("{CAMERA}[[objects]]\nuv_sphere = {{ radius = 1, segments = {s}, rings = {k} }}\n")
    };
    error_at(
        &sphere(65536, 65536),
        5,
        "objects[0].uv_sphere.segments",
        &["--limit mesh-triangles=8589803520"],
    );
    let limits = Limits {
        mesh_triangles: 2 * 40 * 19,
        ..Limits::default()
    };
    let s = Scene::from_toml_str_with(&sphere(40, 20), "a.toml", &limits).unwrap();
    assert_eq!(s.objects[0].mesh.triangles.len(), 2 * 40 * 19);
    error_with(
        &sphere(41, 20),
        &limits,
        5,
        "objects[0].uv_sphere.segments",
        &["--limit mesh-triangles=1558"],
    );
    let torus = format!(
        "{CAMERA}[[objects]]\ntorus = {{ major_radius = 2, minor_radius = 1, major_segments = 65536, minor_segments = 65536 }}\n"
    );
    error_at(
        &torus,
        5,
        "objects[0].torus.major_segments",
        &["mesh-triangles"],
    );
}

/// The scene-triangles budget counts every object: at the budget loads, one over names the
/// object that crossed it.
#[test]
fn scene_triangle_budget_just_under_and_just_over() {
    let text = format!(
        "{CAMERA}[[objects]]\nbox = {{ size = [1, 1, 1] }}\n[[objects]]\nbox = {{ size = [1, 1, 1] }}\ntranslation = [3, 0, 0]\n"
    );
    let limits = |n: u64| Limits {
        scene_triangles: n,
        ..Limits::default()
    };
    assert!(Scene::from_toml_str_with(&text, "a.toml", &limits(24)).is_ok());
    error_with(
        &text,
        &limits(23),
        6,
        "objects[1]",
        &["--limit scene-triangles=24"],
    );
}

/// A glTF camera's aspectRatio of 1e9 asked for a 4294967295-pixel-wide image.
#[test]
fn gltf_camera_aspect_ratio_is_within_the_image_budget() {
    let dir = temp_dir("aspect");
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
  "nodes": [{"mesh": 0}, {"camera": 0, "translation": [0, 0, 5]}],
  "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "aspectRatio": 1e9}}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}]}"#;
    let path = dir.join("wide.gltf");
    std::fs::write(&path, json).unwrap();
    let e = Scene::from_gltf(&path).unwrap_err().to_string();
    assert!(
        e.contains("wide.gltf") && e.contains("aspectRatio") && e.contains("--limit image-side="),
        "{e}"
    );
    let path = dir.join("ok.gltf");
    std::fs::write(&path, json.replace("1e9", "1.5")).unwrap();
    assert_eq!(
        Scene::from_gltf(&path).unwrap().camera.resolution(),
        [900, 600]
    );
}

/// A finely tessellated cube as an OBJ: `n` × `n` quads per face, 12 n² triangles, 6 planes.
fn tessellated_cube(n: usize) -> String {
    let mut out = String::new();
    let mut v = 0usize;
    // Each face: origin corner, two in-face axes (u × w = outward normal).
    let faces: [([f64; 3], [f64; 3], [f64; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]),
    ];
    for (o, u, w) in faces {
        let base = v;
        for i in 0..=n {
            for j in 0..=n {
                let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
                let p: Vec<f64> = (0..3).map(|k| o[k] + a * u[k] + b * w[k]).collect();
                out += &format!("v {} {} {}\n", p[0], p[1], p[2]);
                v += 1;
            }
        }
        let at = |i: usize, j: usize| base + i * (n + 1) + j + 1;
        for i in 0..n {
            for j in 0..n {
                out += &format!(
                    "f {} {} {} {}\n",
                    at(i, j),
                    at(i + 1, j),
                    at(i + 1, j + 1),
                    at(i, j + 1)
                );
            }
        }
    }
    out
}

/// The convex-medium check was quadratic (2.9 s at 40k faces, past 120 s at 1M). It is
/// O(n log n) now; a 150k-triangle cube, split at its seams as OBJ exports are, loads as 6
/// planes. The medium-faces budget counts distinct planes: 6 loads, 5 names the flag.
#[test]
fn convex_medium_check_is_fast_and_its_plane_budget_holds() {
    let dir = temp_dir("medium");
    std::fs::write(dir.join("cube.obj"), tessellated_cube(112)).unwrap();
    let text = format!("{CAMERA}[[media]]\nkt = [0.1, 0.1, 0.1]\nmesh = \"cube.obj\"\n");
    let path = dir.join("s.toml");
    let with = |faces: u64| Limits {
        medium_faces: faces,
        ..Limits::default()
    };
    let s = Scene::from_toml_str_with(&text, &path, &with(6)).unwrap();
    let ConvexShape::Polyhedron { planes } = &s.media[0].shape else {
        panic!("a mesh medium is a polyhedron");
    };
    assert_eq!(planes.len(), 6);
    let e = Scene::from_toml_str_with(&text, &path, &with(5)).unwrap_err();
    assert_eq!(e.field(), Some("media[0].mesh"));
    assert!(e.to_string().contains("--limit medium-faces=6"), "{e}");

    // Non-convex meshes are still refused: the cube with the centre of its top face pushed in.
    let dented = tessellated_cube(4).replacen("v 0.5 0.5 1\n", "v 0.5 0.5 0.8\n", 1);
    assert_ne!(dented, tessellated_cube(4));
    std::fs::write(dir.join("dented.obj"), dented).unwrap();
    let text = format!("{CAMERA}[[media]]\nkt = [0.1, 0.1, 0.1]\nmesh = \"dented.obj\"\n");
    let e = Scene::from_toml_str(&text, &path).unwrap_err().to_string();
    assert!(e.contains("not convex"), "{e}");
}
