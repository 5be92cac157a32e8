//! End-to-end tests of `animate`: a frame sequence is the scene at each frame's time, the same
//! image `render --time` gives, whichever renderer draws it.
//!
//! The scene, testdata/moving-caster.toml, moves everything that can move: a caster, a
//! spinning box, a light that changes colour and a bounded medium, over a 2 s loop.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_crepuscular"));
    // The tests' GPU policy: Vulkan only (lavapipe in CI).
    cmd.env("WGPU_BACKEND", "vulkan");
    cmd
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir()
        .join(format!("crepuscular-cli-animate-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(cmd: &mut Command) -> (bool, String) {
    let out = cmd.output().unwrap();
    (
        out.status.success(),
        format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ),
    )
}

fn run_ok(cmd: &mut Command) -> String {
    let (ok, text) = run(cmd);
    assert!(ok, "{cmd:?} failed: {text}");
    text
}

const SCENE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../testdata/moving-caster.toml"
);
const SIZE: &str = "64x48";
/// 2 s at 1.5 fps: the default length is round(2 · 1.5) = 3 frames.
const FPS: f64 = 1.5;
const START: f64 = 0.25;

/// Renders the scene's default sequence (three frames) with `renderer` and checks each frame
/// against `render --time` at its time; returns the frames.
fn sequence_matches_single_frames(renderer: &str, tolerance: f64) -> Vec<cpu::Image> {
    let dir = temp_dir(renderer);
    let text = run_ok(
        bin()
            .args(["animate", SCENE, "--size", SIZE])
            .args(["--fps", &FPS.to_string(), "--start", &START.to_string()])
            .args(["--renderer", renderer, "-o"])
            .arg(dir.join("f-##.exr")),
    );
    assert!(text.contains("wrote 3 frames"), "{text}");
    let names: Vec<String> = (0..3).map(|i| format!("f-{i:02}.exr")).collect();
    let mut listed: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    listed.sort();
    assert_eq!(listed, names, "the sequence's files");

    let mut frames = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let frame = cpu::Image::read(&dir.join(name)).unwrap();
        let single: &Path = &dir.join(format!("single-{i}.exr"));
        let time = START + i as f64 / FPS;
        run_ok(
            bin()
                .args(["render", SCENE, "--size", SIZE])
                .args(["--time", &time.to_string(), "--renderer", renderer, "-o"])
                .arg(single),
        );
        let single = cpu::Image::read(single).unwrap();
        let m = cpu::diff::compare(&frame, &single).unwrap();
        assert!(
            m.relative_rmse <= tolerance,
            "{renderer} frame {i} (t = {time} s) is {} from render --time",
            m.relative_rmse
        );
        frames.push(frame);
    }
    // The scene moves between the frames, so the frames differ: a sequence of one frame
    // repeated would fail here.
    let moved = cpu::diff::compare(&frames[0], &frames[2]).unwrap();
    assert!(
        moved.relative_rmse > 1e-2,
        "{renderer}: frames 0 and 2 are {} apart",
        moved.relative_rmse
    );
    let _ = std::fs::remove_dir_all(&dir);
    frames
}

#[test]
fn a_cpu_sequence_is_render_at_each_frames_time() {
    // The analytic CPU renderer computes each pixel on its own, in the same order whatever the
    // thread count: the same frame is bit for bit the same image.
    sequence_matches_single_frames("cpu", 0.0);
}

#[test]
fn a_gpu_sequence_reusing_its_renderer_is_render_at_each_frames_time() {
    // One renderer draws every frame of the sequence, keeping its buffers and the silhouettes
    // of the casters that did not move (the post, the floor, the spot's cone for the orbiting
    // light); a fresh renderer draws each single frame. Stale state
    // (a silhouette of a moved object, a buffer of the last frame) would show as a difference.
    // Bound: the exact mode sums each pixel's crossings in depth order, so the same frame
    // gives the same f32 sums; 1e-6 leaves room for ties in that order only.
    if gpu::test_context().is_none() {
        return;
    }
    let frames = sequence_matches_single_frames("gpu", 1e-6);
    // And the GPU frames agree with the CPU renderer, as `render` does (relative RMSE ≤ 1%).
    let dir = temp_dir("gpu-vs-cpu");
    let cpu_last = dir.join("cpu-last.exr");
    run_ok(
        bin()
            .args(["render", SCENE, "--size", SIZE, "--renderer", "cpu"])
            .args(["--time", &(START + 2.0 / FPS).to_string(), "-o"])
            .arg(&cpu_last),
    );
    let m = cpu::diff::compare(&frames[2], &cpu::Image::read(&cpu_last).unwrap()).unwrap();
    assert!(
        m.relative_rmse <= 1e-2,
        "gpu frame 2 vs cpu: {}",
        m.relative_rmse
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_sequences_fail_with_a_message_and_write_nothing() {
    let dir = temp_dir("bad");
    let cases: [(&[&str], &str, &str); 6] = [
        (&["sphere-spot"], "f-##.png", "does not move"),
        (&[SCENE, "--frames", "2"], "shaft.png", "no run of '#'"),
        (&[SCENE, "--frames", "2"], "f-##.jpg", "jpg"),
        (&[SCENE, "--fps", "0"], "f-##.png", "--fps 0"),
        (&[SCENE, "--fps", "NaN"], "f-##.png", "--fps NaN"),
        (&[SCENE, "--frames", "0"], "f-##.png", "--frames 0"),
    ];
    for (args, output, expected) in cases {
        let (ok, text) = run(bin()
            .arg("animate")
            .args(args)
            .args(["--size", "16x12", "--renderer", "cpu", "-o"])
            .arg(dir.join(output)));
        assert!(!ok, "animate {args:?} -o {output} succeeded: {text}");
        assert!(text.contains(expected), "{args:?} {output}: {text}");
        assert!(!text.contains("panicked"), "{text}");
    }
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "a refused sequence wrote files"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
