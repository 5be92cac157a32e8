//! Replays every seed and every saved crash input of every fuzz target on stable Rust:
//! `fuzz/seeds/<target>/` and `fuzz/regressions/<target>/`. Both folders must exist for every
//! target and the seeds folder must hold inputs, so the test cannot pass on nothing; no input
//! may panic. A failure lists every input that panicked, with its panic message.
//!
//! An input that aborts the process (a stack overflow, an allocation failure) cannot be caught:
//! run with `CREPUSCULAR_REPLAY_TRACE=1` to have each file named on stderr before it runs.

use std::io::Write;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::Instant;

use crepuscular_fuzz_targets::{TARGETS, input_files};

fn fuzz_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    dir.canonicalize().unwrap_or(dir)
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(a panic payload that is not a string)".to_owned()
    }
}

#[test]
fn every_seed_and_regression_input_runs_without_panicking() {
    let trace = std::env::var_os("CREPUSCULAR_REPLAY_TRACE").is_some();
    let mut failures = Vec::new();
    let mut missing = Vec::new();
    let mut ran = 0usize;
    for (name, run) in TARGETS {
        for kind in ["seeds", "regressions"] {
            let dir = fuzz_dir().join(kind).join(name);
            if !dir.is_dir() {
                missing.push(format!("{} does not exist", dir.display()));
                continue;
            }
            let files = input_files(&dir);
            if kind == "seeds" && files.is_empty() {
                missing.push(format!("{} holds no seed inputs", dir.display()));
            }
            for file in files {
                let data = std::fs::read(&file)
                    .unwrap_or_else(|e| panic!("cannot read {}: {e}", file.display()));
                if trace {
                    let _ = writeln!(std::io::stderr(), "replay {name} {}", file.display());
                }
                let start = Instant::now();
                let result = catch_unwind(AssertUnwindSafe(|| run(&data)));
                let seconds = start.elapsed().as_secs_f64();
                if seconds > 10.0 {
                    eprintln!("slow input: {name} {} took {seconds:.1} s", file.display());
                }
                if let Err(payload) = result {
                    failures.push(format!(
                        "{name}: {}: {}",
                        file.display(),
                        panic_message(payload.as_ref())
                    ));
                }
                ran += 1;
            }
        }
    }
    assert!(
        missing.is_empty(),
        "missing input folders:\n  {}",
        missing.join("\n  ")
    );
    assert!(
        failures.is_empty(),
        "{} of {ran} inputs panicked:\n  {}",
        failures.len(),
        failures.join("\n  ")
    );
    eprintln!("replayed {ran} inputs through {} targets", TARGETS.len());
}

#[test]
fn replay_dir_counts_the_seed_files() {
    let dir = fuzz_dir().join("seeds/inscatter_line");
    let n = crepuscular_fuzz_targets::replay_dir("inscatter_line", &dir);
    assert_eq!(n, input_files(&dir).len());
    assert!(n > 0);
}

/// Seeds named `error-*` are inputs the loaders must refuse (limits, known-bad files).
fn is_error_seed(file: &Path) -> bool {
    file.file_name()
        .is_some_and(|n| n.to_string_lossy().starts_with("error-"))
}

/// The render seeds must reach the renderer: each loads from the nonexistent directory the
/// targets use (so names no mesh file) and is under the target's triangle limit.
#[test]
fn every_render_seed_loads_and_is_small_enough_to_render() {
    let dir = fuzz_dir().join("seeds/render_tiny");
    for file in input_files(&dir).into_iter().filter(|f| !is_error_seed(f)) {
        let text = std::fs::read_to_string(&file).unwrap();
        let scene = scene::Scene::from_toml_str(&text, "/nonexistent-fuzz/scene.toml")
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let n = crepuscular_fuzz_targets::render_triangles(&scene);
        assert!(
            n <= crepuscular_fuzz_targets::RENDER_MAX_TRIANGLES,
            "{}: {n} triangles",
            file.display()
        );
    }
}

/// The OBJ seeds must reach the silhouette code: the closed ones load and are valid casters.
#[test]
fn the_closed_obj_seeds_are_valid_casters() {
    let dir = fuzz_dir().join("seeds/obj");
    for name in ["tetra.obj", "scenes-meshes-hex-prism.obj"] {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        let mesh = geometry::load_obj_bytes(Path::new(name), &bytes)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        geometry::Caster::new_closed(&mesh, glam::Mat4::IDENTITY)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

/// The glTF seeds must get past the parser: each loads from the nonexistent directory (their
/// buffers are data URIs or the GLB blob), except the `error-*` seeds, which are bad on
/// purpose.
#[test]
fn every_gltf_seed_loads() {
    let dir = fuzz_dir().join("seeds/gltf");
    for file in input_files(&dir).into_iter().filter(|f| !is_error_seed(f)) {
        let bytes = std::fs::read(&file).unwrap();
        let meshes = geometry::load_gltf_bytes(
            Path::new("/nonexistent-fuzz/fuzz.glb"),
            &bytes,
            &geometry::LoadOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert!(!meshes.is_empty(), "{}", file.display());
    }
}
