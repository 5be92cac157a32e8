//! `crepuscular view` end to end: a real window on an X server, a few frames presented, the
//! screenshot compared with `crepuscular render` of the same frame; and the two failures a
//! user meets first (no display, no GPU adapter) as clear errors, not panics.
//!
//! The window tests use `$DISPLAY` when it is set, otherwise start their own `Xvfb` (Debian
//! package `xvfb`, which `.ci/run` installs) on a display number it picks (`-displayfd`). With
//! neither, they skip with a message, except when `CI` is set, where they fail. They also skip
//! (or fail under CI) without a Vulkan adapter, the project's GPU-test policy.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

fn exe() -> Command {
    Command::new(env!("CARGO_BIN_EXE_crepuscular"))
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("crepuscular-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// An X display for the test: the session's, or an Xvfb this test started (killed on drop).
struct Display {
    name: String,
    xvfb: Option<Child>,
}

impl Drop for Display {
    fn drop(&mut self) {
        if let Some(child) = self.xvfb.as_mut() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Skips (returns `None` with a message) unless CI is set, where it fails.
fn skip(reason: &str) -> Option<Display> {
    if std::env::var_os("CI").is_none() {
        eprintln!("SKIPPED (CI is unset): {reason}");
        return None;
    }
    panic!("CI is set, so the viewer's window tests must run, but: {reason}");
}

fn display() -> Option<Display> {
    if let Some(name) = std::env::var_os("DISPLAY").filter(|d| !d.is_empty()) {
        return Some(Display {
            name: name.to_string_lossy().into_owned(),
            xvfb: None,
        });
    }
    let spawned = Command::new("Xvfb")
        .args([
            "-displayfd",
            "1",
            "-screen",
            "0",
            "640x480x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn();
    let mut child = match spawned {
        Ok(child) => child,
        Err(err) => return skip(&format!("no DISPLAY and Xvfb cannot be started ({err})")),
    };
    // Xvfb writes its display number once it accepts connections.
    let mut line = String::new();
    let stdout = child.stdout.take().expect("piped");
    let read = BufReader::new(stdout).read_line(&mut line);
    let number = line.trim().to_string();
    if read.is_err() || number.is_empty() {
        let _ = child.kill();
        let _ = child.wait();
        return skip("Xvfb started but reported no display number");
    }
    Some(Display {
        name: format!(":{number}"),
        xvfb: Some(child),
    })
}

fn view(display: &Display, args: &[&str]) -> Output {
    exe()
        .args(["view", "--renderer", "gpu"])
        .args(args)
        .env("DISPLAY", &display.name)
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .env("WGPU_BACKEND", "vulkan")
        .output()
        .expect("run crepuscular view")
}

fn rgb(path: &Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|err| panic!("{}: {err}", path.display()))
        .to_rgb8()
}

/// The largest per-channel difference between two images of the same size, 8-bit steps.
fn max_step(a: &image::RgbImage, b: &image::RgbImage) -> u8 {
    assert_eq!(a.dimensions(), b.dimensions());
    a.pixels()
        .zip(b.pixels())
        .flat_map(|(p, q)| (0..3).map(move |c| p.0[c].abs_diff(q.0[c])))
        .max()
        .unwrap()
}

/// The paper's Fig. 7 scene with its sphere and its camera animated: cheap on lavapipe (32
/// shadow planes), and a frame shows its time through both.
const ANIMATED_SCENE: &str = r#"
[scene]
name = "sliding-sphere"

[camera]
position = [0.0, 1.9, 7.5]
look_at = [0.0, 1.6, 0.0]
fov_y = 45.0
animation.position = { wrap = "loop", keys = [
    { t = 0, value = [0.0, 1.9, 7.5] },
    { t = 1, value = [1.5, 2.2, 7.0] },
    { t = 2, value = [0.0, 1.9, 7.5] },
] }

[medium]
kt = [0.1, 0.1, 0.1]
albedo = [1.0, 1.0, 1.0]
phase = "isotropic"

[[lights]]
name = "spot"
type = "spot"
position = [0.0, 4.2, 0.0]
direction = [0.0, -1.0, 0.0]
cone_angle = 28.0
intensity = [90.0, 90.0, 90.0]
cone_segments = 32

[[objects]]
name = "sphere"
uv_sphere = { radius = 0.6, segments = 32, rings = 16 }
rotation = [-90.0, 0.0, 0.0]
material = { diffuse = [0.8, 0.75, 0.7], specular = [0.2, 0.2, 0.2], shininess = 40.0 }
animation.translation = { wrap = "loop", keys = [
    { t = 0, value = [-0.5, 2.4, 0.0] },
    { t = 1, value = [0.5, 2.4, 0.0] },
    { t = 2, value = [-0.5, 2.4, 0.0] },
] }

[[objects]]
name = "floor"
box = { size = [12.0, 0.2, 12.0] }
translation = [0.0, -0.1, 0.0]
material = { diffuse = [0.7, 0.7, 0.7] }
"#;

const SIZE: &str = "96x72";

fn render(scene: &Path, time: &str, out: &Path) -> image::RgbImage {
    let rendered = exe()
        .arg("render")
        .arg(scene)
        .args(["--renderer", "gpu", "--size", SIZE, "--time", time, "-o"])
        .arg(out)
        .env("WGPU_BACKEND", "vulkan")
        .output()
        .expect("run crepuscular render");
    assert!(
        rendered.status.success(),
        "render failed: {}",
        String::from_utf8_lossy(&rendered.stderr)
    );
    rgb(out)
}

#[test]
fn view_presents_frames_and_its_screenshot_matches_render() {
    if gpu::test_context().is_none() {
        return;
    }
    let Some(display) = display() else {
        return;
    };
    let dir = temp_dir("view");
    let scene = dir.join("sliding-sphere.toml");
    std::fs::write(&scene, ANIMATED_SCENE).unwrap();
    let (paused, running) = (dir.join("paused.png"), dir.join("running.png"));
    let at_05 = render(&scene, "0.5", &dir.join("render-0.5.png"));
    let at_03 = render(&scene, "0.3", &dir.join("render-0.3.png"));
    assert!(
        max_step(&at_05, &at_03) > 32,
        "the scene moves between 0.3 and 0.5 s"
    );
    let runs = [
        (&paused, "0.5", "2", vec!["--paused"]),
        // 0.3 s + 6 steps of 1/30 s: the 7th frame is at 0.5 s.
        (&running, "0.3", "7", vec![]),
    ];
    for (shot, time, frames, extra) in runs {
        let mut args = vec![scene.to_str().unwrap(), "--size", SIZE, "--time", time];
        args.extend(["--frames", frames, "--screenshot", shot.to_str().unwrap()]);
        args.extend(extra);
        let output = view(&display, &args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "view failed: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        let summary = format!("{frames} frames of sliding-sphere at {SIZE}");
        assert!(stderr.contains(&summary), "{stderr}");
        assert!(
            stderr.contains("t = 0.500 s"),
            "the last frame is at 0.5 s: {stderr}"
        );
        let image = rgb(shot);
        assert_eq!(image.dimensions(), (96, 72));
        // The same renderer draws the same frame; only the order in which fragments append
        // crossings (atomics) may change float sums by an ulp, which moves a channel by at
        // most one 8-bit step at a rounding boundary. A wrong time, camera or exposure moves
        // some by far more (over 32 steps for 0.2 s of animation, checked above).
        let step = max_step(&image, &at_05);
        assert!(
            step <= 1,
            "{}: differs from render by {step} steps",
            shot.display()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn view_without_an_adapter_says_so() {
    let Some(display) = display() else {
        return;
    };
    let dir = temp_dir("view-noadapter");
    let output = exe()
        .args(["view", "stacked-planes", "--frames", "1", "--size", "64x48"])
        .args(["--renderer", "gpu"])
        .env("DISPLAY", &display.name)
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", dir.join("no-such-driver.json"))
        .env("VK_DRIVER_FILES", dir.join("no-such-driver.json"))
        .output()
        .expect("run crepuscular view");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !output.status.success(),
        "view succeeded without an adapter"
    );
    assert!(stderr.contains("no GPU adapter"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn view_without_a_display_says_so() {
    let output = exe()
        .args(["view", "sphere-spot", "--frames", "1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .expect("run crepuscular view");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "view succeeded without a display");
    assert!(stderr.contains("no display"), "{stderr}");
    assert!(stderr.contains("DISPLAY"), "names the variables: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn view_rejects_bad_arguments_before_opening_a_window() {
    let output = exe()
        .args(["view", "sphere-spot", "--screenshot", "shot.bmp"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run crepuscular view");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(stderr.contains("shot.bmp"), "{stderr}");
    assert!(
        !stderr.contains("no display"),
        "checked before the window: {stderr}"
    );
    let output = exe()
        .args(["view", "no-such-scene"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run crepuscular view");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(stderr.contains("no-such-scene"), "{stderr}");
}

/// `view --renderer cpu` needs no GPU or Vulkan driver (the loader is pointed at a driver that
/// does not exist): its screenshot is `render --renderer cpu` of the same frame. Without
/// `--renderer` and without an adapter, `view` says so and draws with the CPU renderer too.
#[test]
fn view_draws_with_the_cpu_renderer_without_a_gpu() {
    let Some(display) = display() else {
        return;
    };
    let dir = temp_dir("view-cpu");
    let scene = dir.join("sliding-sphere.toml");
    std::fs::write(&scene, ANIMATED_SCENE).unwrap();
    let rendered = exe()
        .arg("render")
        .arg(&scene)
        .args(["--renderer", "cpu", "--size", SIZE, "--time", "0.5", "-o"])
        .arg(dir.join("render.png"))
        .output()
        .expect("run crepuscular render");
    assert!(rendered.status.success());
    let expected = rgb(&dir.join("render.png"));
    let no_driver = dir.join("no-such-driver.json");
    for (label, renderer) in [("explicit", Some("cpu")), ("default", None)] {
        let shot = dir.join(format!("{label}.png"));
        let mut command = exe();
        command
            .arg("view")
            .arg(&scene)
            .args(renderer.map(|r| ["--renderer", r]).into_iter().flatten())
            .args([
                "--size",
                SIZE,
                "--time",
                "0.3",
                "--frames",
                "7",
                "--screenshot",
            ])
            .arg(&shot)
            .env("DISPLAY", &display.name)
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("WAYLAND_SOCKET")
            .env("WGPU_BACKEND", "vulkan")
            .env("VK_ICD_FILENAMES", &no_driver)
            .env("VK_DRIVER_FILES", &no_driver);
        let output = command.output().expect("run crepuscular view");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "{label}: view failed: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(
            stderr.contains("7 frames of sliding-sphere at 96x72 on the analytic CPU renderer"),
            "{label}: {stderr}"
        );
        if renderer.is_none() {
            assert!(stderr.contains("no GPU adapter"), "{label}: {stderr}");
        }
        // The same renderer, the same frame: identical pixels.
        let image = rgb(&shot);
        assert_eq!(
            max_step(&image, &expected),
            0,
            "{label}: differs from render"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
