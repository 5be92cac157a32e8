//! Fuzz targets of crepuscular, one function per target, each taking arbitrary bytes.
//!
//! Every target feeds its input to the project's real entry point and drops an `Err`: an
//! error is the correct answer to bad input. What a target hunts is a panic, a hang, an abort
//! or an out-of-memory, and, where the target says so, a wrong answer it can check cheaply
//! (an answer that is not one JSON line, a negative or NaN pixel).
//!
//! The same functions serve two harnesses:
//! * `fuzz/` (cargo-fuzz, nightly): one `fuzz_targets/<name>.rs` per entry of [`TARGETS`];
//! * `tests/regressions.rs` (stable `cargo test`): replays every file of `fuzz/seeds/<name>/`
//!   and `fuzz/regressions/<name>/` through the target, so a crash once found stays fixed.
//!
//! | target | entry point |
//! |---|---|
//! | [`scene_toml`] | `scene::Scene::from_toml_str`, then `Scene::frame` at t = 0 and t = duration |
//! | [`obj`] | `geometry::load_obj_bytes`, `Topology::new` + `validate`, a silhouette, shadow planes and caps |
//! | [`gltf`] | `geometry::load_gltf_bytes`, each primitive's world mesh, `Topology::new` + `validate` |
//! | [`inscatter_line`] | `scatter::query::answer_bytes`, checked to be one JSON line with `value` or `error` |
//! | [`render_tiny`] | a scene TOML rendered at 8 × 6 by the analytic CPU renderer, every pixel finite and ≥ 0 |

use std::path::{Path, PathBuf};

use glam::{DVec3, Mat4};

/// Scene files name mesh files relative to this path's directory, which does not exist on
/// purpose: a mesh name must fail cleanly (and fast), never read the fuzzing machine's files.
const SCENE_PATH: &str = "/nonexistent-fuzz/scene.toml";

/// A scene with more triangles than this (objects and spot cones together) is not rendered by
/// [`render_tiny`], so that one execution stays fast.
pub const RENDER_MAX_TRIANGLES: usize = 20_000;

/// The image size [`render_tiny`] renders at.
pub const RENDER_SIZE: [u32; 2] = [8, 6];

/// A fuzz target: runs one input.
pub type Target = fn(&[u8]);

/// Every target, by name (the name of its `fuzz/fuzz_targets/<name>.rs` and of its folders
/// under `fuzz/seeds/` and `fuzz/regressions/`).
pub const TARGETS: &[(&str, Target)] = &[
    ("scene_toml", scene_toml),
    ("obj", obj),
    ("gltf", gltf),
    ("inscatter_line", inscatter_line),
    ("render_tiny", render_tiny),
];

/// The target named `name`, if any.
pub fn target(name: &str) -> Option<Target> {
    TARGETS.iter().find(|(n, _)| *n == name).map(|(_, f)| *f)
}

/// A scene TOML: [`scene::Scene::from_toml_str`] and, when it loads, the frames at t = 0 and
/// t = duration. Non-UTF-8 input is skipped (a scene file is text).
pub fn scene_toml(data: &[u8]) {
    let Some(scene) = load_scene(data) else {
        return;
    };
    let _ = scene.frame(0.0);
    let _ = scene.frame(scene.duration);
}

/// An OBJ file: [`geometry::load_obj_bytes`]; when it loads, its topology and the validation
/// the scene loader runs on shadow casters (`Topology::new(..)` then `validate(mesh, false)`),
/// and for a valid caster its silhouette from one light, with shadow planes and caps.
pub fn obj(data: &[u8]) {
    let Ok(mesh) = geometry::load_obj_bytes(Path::new("fuzz.obj"), data) else {
        return;
    };
    let valid = geometry::Topology::new(&mesh)
        .map_err(geometry::TopologyError::from)
        .and_then(|t| t.validate(&mesh, false));
    if valid.is_err() {
        return;
    }
    let Ok(caster) = geometry::Caster::new(&mesh, Mat4::IDENTITY) else {
        return;
    };
    let light = light_for(&mesh.bounds());
    let silhouette = caster.silhouette(light);
    let mut planes = Vec::new();
    geometry::shadow_planes(&caster, &silhouette, 0, &mut planes);
    let (mut front, mut back) = (Vec::new(), Vec::new());
    geometry::shadow_caps(&caster, &silhouette, &mut front, &mut back);
}

/// A light off the mesh's axes, above and beside its bounds (in f64, so it stays finite for
/// any finite f32 bounds).
fn light_for(bounds: &geometry::Aabb) -> DVec3 {
    let c = bounds.center().as_dvec3();
    let r = bounds.half_extents().as_dvec3().length();
    let light = c + DVec3::new(0.31, 1.7, 0.53) * (1.0 + 2.0 * r);
    if light.is_finite() {
        light
    } else {
        DVec3::new(0.31, 1.7, 0.53)
    }
}

/// A glTF or GLB file: [`geometry::load_gltf_bytes`] with the default budgets, named
/// `/nonexistent-fuzz/fuzz.glb` (the directory does not exist, so external buffer URIs fail
/// cleanly); when it loads, every primitive's world mesh and the scene loader's caster check
/// on it (`Topology::new(..)` then `validate(mesh, false)`).
pub fn gltf(data: &[u8]) {
    let Ok(meshes) = geometry::load_gltf_bytes(
        Path::new("/nonexistent-fuzz/fuzz.glb"),
        data,
        &geometry::LoadOptions::default(),
    ) else {
        return;
    };
    for m in &meshes {
        let world = m.world_mesh();
        let _ = geometry::Topology::new(&world)
            .map_err(geometry::TopologyError::from)
            .and_then(|t| t.validate(&world, false));
    }
}

/// One JSON query line of `crepuscular inscatter`: [`scatter::query::answer_bytes`]. The
/// answer must be exactly one line of valid JSON, an object with a `value` or an `error` key.
pub fn inscatter_line(data: &[u8]) {
    let answer = scatter::query::answer_bytes(data);
    assert!(
        !answer.contains('\n') && !answer.contains('\r'),
        "the answer is not one line: {answer:?}"
    );
    let json: serde_json::Value = match serde_json::from_str(&answer) {
        Ok(v) => v,
        Err(e) => panic!("the answer is not valid JSON ({e}): {answer:?}"),
    };
    let object = json
        .as_object()
        .unwrap_or_else(|| panic!("the answer is not a JSON object: {answer:?}"));
    match (object.get("value"), object.get("error")) {
        (Some(v), None) => assert!(v.is_number(), "the value is not a number: {answer:?}"),
        (None, Some(e)) => assert!(e.is_string(), "the error is not a string: {answer:?}"),
        _ => panic!("the answer has neither exactly a \"value\" nor an \"error\": {answer:?}"),
    }
}

/// A scene TOML, loaded like [`scene_toml`], rendered at 8 × 6 ([`RENDER_SIZE`]) at t = 0 by
/// the analytic CPU renderer ([`cpu::World::try_new`], [`cpu::analytic::render`], default
/// options); every pixel must be finite and ≥ 0. Scenes with more than [`RENDER_MAX_TRIANGLES`] triangles are skipped.
pub fn render_tiny(data: &[u8]) {
    let Some(scene) = load_scene(data) else {
        return;
    };
    if render_triangles(&scene) > RENDER_MAX_TRIANGLES {
        return;
    }
    let mut frame = scene.frame(0.0);
    let c = &frame.camera;
    let Ok(camera) = scene::Camera::new(
        c.position(),
        c.look_at(),
        c.up(),
        c.fov_y_deg(),
        RENDER_SIZE,
        c.near(),
        c.far(),
    ) else {
        return;
    };
    frame.camera = camera;
    // As `crepuscular render` does: a frame whose BVH cannot be built is an error.
    let Ok(world) = cpu::World::try_new(&frame) else {
        return;
    };
    let [w, h] = RENDER_SIZE.map(|n| n as usize);
    let (image, _stats) = cpu::analytic::render(&world, w, h, &cpu::AnalyticOptions::default());
    assert_eq!((image.width, image.height), (w, h));
    for (i, p) in image.rgb.iter().enumerate() {
        assert!(
            p.iter().all(|v| v.is_finite() && *v >= 0.0),
            "pixel ({}, {}) is {p:?}: radiance must be finite and >= 0",
            i % w,
            i / w
        );
    }
}

/// The triangles [`render_tiny`] counts against [`RENDER_MAX_TRIANGLES`]: those of every
/// object (drawn or not) and of every spot light's cone caster.
pub fn render_triangles(scene: &scene::Scene) -> usize {
    let objects: usize = scene.objects.iter().map(|o| o.mesh.triangles.len()).sum();
    let cones: usize = scene
        .lights
        .iter()
        .filter_map(|l| l.spot.as_ref())
        .map(|s| s.cone_mesh().triangles.len())
        .sum();
    objects + cones
}

fn load_scene(data: &[u8]) -> Option<scene::Scene> {
    let text = std::str::from_utf8(data).ok()?;
    scene::Scene::from_toml_str(text, SCENE_PATH).ok()
}

/// The input files of a seed or regression folder, sorted by name: every plain file except
/// `README.md` and hidden files (`.gitkeep`, say). Panics if the folder cannot be read.
pub fn input_files(dir: &Path) -> Vec<PathBuf> {
    let entries = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot read the folder {}: {e}", dir.display()));
    let mut files: Vec<PathBuf> = entries
        .map(|e| {
            e.unwrap_or_else(|e| panic!("cannot read the folder {}: {e}", dir.display()))
                .path()
        })
        .filter(|p| p.is_file())
        .filter(|p| {
            let name = p.file_name().map(|n| n.to_string_lossy().into_owned());
            name.is_some_and(|n| n != "README.md" && !n.starts_with('.'))
        })
        .collect();
    files.sort();
    files
}

/// Runs every input file of `dir` ([`input_files`]) through the target named `target` and
/// returns how many it ran. Panics on an unknown target name or an unreadable file, and, like
/// the target itself, on the bug an input triggers.
pub fn replay_dir(target: &str, dir: &Path) -> usize {
    let run = self::target(target).unwrap_or_else(|| {
        let names: Vec<&str> = TARGETS.iter().map(|(n, _)| *n).collect();
        panic!("unknown fuzz target {target:?}; the targets are {names:?}")
    });
    let files = input_files(dir);
    for file in &files {
        let data =
            std::fs::read(file).unwrap_or_else(|e| panic!("cannot read {}: {e}", file.display()));
        run(&data);
    }
    files.len()
}
