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

/// The panel's parameter path (`view --apply KEY=VALUE`, the function the panel calls) gives
/// the same image as `render` of a scene file holding that value: for kt, g, a light's colour
/// and the exposure. The kt run also saves the edited scene ("save scene as…"), whose
/// `render` is the same image again.
#[test]
fn panel_edits_match_render_of_the_edited_file() {
    if gpu::test_context().is_none() {
        return;
    }
    let Some(display) = display() else {
        return;
    };
    let dir = temp_dir("view-edits");
    let scene = dir.join("sliding-sphere.toml");
    std::fs::write(&scene, ANIMATED_SCENE).unwrap();
    let unedited = render(&scene, "0.5", &dir.join("unedited.png"));
    let cases = [
        (
            "kt",
            "medium.kt=[0.2, 0.15, 0.05]",
            ANIMATED_SCENE.replace("kt = [0.1, 0.1, 0.1]", "kt = [0.2, 0.15, 0.05]"),
        ),
        (
            "g",
            "medium.g=0.6",
            ANIMATED_SCENE.replace(
                "phase = \"isotropic\"",
                "phase = \"henyey-greenstein\"\ng = 0.6",
            ),
        ),
        (
            "colour",
            "lights[0].colour=[1.0, 0.5, 0.25]",
            ANIMATED_SCENE.replace(
                "intensity = [90.0, 90.0, 90.0]",
                "intensity = [90.0, 45.0, 22.5]",
            ),
        ),
        (
            "exposure",
            "render.exposure=1.5",
            format!("{ANIMATED_SCENE}\n[render]\nexposure = 1.5\n"),
        ),
    ];
    for (label, spec, text) in cases {
        assert_ne!(text, ANIMATED_SCENE, "{label}: the replacement applies");
        let file = dir.join(format!("{label}.toml"));
        std::fs::write(&file, &text).unwrap();
        let expected = render(&file, "0.5", &dir.join(format!("{label}-render.png")));
        // Each edit shows: far more than the one-step tolerance below.
        assert!(
            max_step(&expected, &unedited) > 8,
            "{label}: the edit changes the image"
        );
        let shot = dir.join(format!("{label}-view.png"));
        let saved = dir.join(format!("{label}-saved.toml"));
        let mut args = vec![scene.to_str().unwrap(), "--size", SIZE, "--time", "0.5"];
        args.extend(["--paused", "--frames", "2", "--apply", spec]);
        args.extend(["--screenshot", shot.to_str().unwrap()]);
        if label == "kt" {
            args.extend(["--save-as", saved.to_str().unwrap()]);
        }
        let output = view(&display, &args);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(output.status.success(), "{label}: view failed: {stderr}");
        // One 8-bit step: the atomics' order, as in the test above.
        let step = max_step(&rgb(&shot), &expected);
        assert!(
            step <= 1,
            "{label}: view --apply differs from render by {step} steps"
        );
        if label == "kt" {
            let again = render(&saved, "0.5", &dir.join("saved-render.png"));
            let step = max_step(&again, &expected);
            assert!(step <= 1, "the saved scene renders {step} steps away");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A value the scene loader refuses is refused on the panel's path with the loader's own
/// message (checked before any window opens, so no display is needed).
#[test]
fn panel_refuses_invalid_values_with_the_loaders_message() {
    let dir = temp_dir("view-refuse");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        ANIMATED_SCENE.replace("albedo = [1.0, 1.0, 1.0]", "albedo = [1.5, 1.0, 1.0]"),
    )
    .unwrap();
    let loader = exe()
        .arg("render")
        .arg(&bad)
        .args(["--renderer", "cpu", "-o"])
        .arg(dir.join("x.png"))
        .output()
        .expect("run crepuscular render");
    let loader_err = String::from_utf8_lossy(&loader.stderr);
    let message = "medium.albedo[0]: albedo must be within [0, 1] (got 1.5)";
    assert!(!loader.status.success());
    assert!(loader_err.contains(message), "{loader_err}");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, ANIMATED_SCENE).unwrap();
    for (spec, message) in [
        ("medium.albedo=[1.5, 1.0, 1.0]", message),
        (
            "medium.g=1.0",
            "medium.g: Henyey-Greenstein asymmetry must satisfy |g| < 1 (got 1)",
        ),
    ] {
        let output = exe()
            .arg("view")
            .arg(&scene)
            .args(["--frames", "1", "--apply", spec])
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .expect("run crepuscular view");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{spec} was accepted");
        assert!(stderr.contains(&format!("refused: {message}")), "{stderr}");
        assert!(
            !stderr.contains("no display"),
            "refused before the window: {stderr}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// With the panel open, the window's image (`--screenshot-ui`) differs from the scene-only
/// screenshot in the panel's region only, and its scene region is `render`'s image.
#[test]
fn panel_is_drawn_over_its_region_only_and_not_in_screenshots() {
    if gpu::test_context().is_none() {
        return;
    }
    let Some(display) = display() else {
        return;
    };
    let dir = temp_dir("view-panel");
    let scene = dir.join("sliding-sphere.toml");
    std::fs::write(&scene, ANIMATED_SCENE).unwrap();
    // Wider than the panel (300 px at one pixel per point, as under Xvfb).
    let size = "400x90";
    let rendered = exe()
        .arg("render")
        .arg(&scene)
        .args(["--renderer", "gpu", "--size", size, "--time", "0.5", "-o"])
        .arg(dir.join("render.png"))
        .env("WGPU_BACKEND", "vulkan")
        .output()
        .expect("run crepuscular render");
    assert!(rendered.status.success());
    let expected = rgb(&dir.join("render.png"));
    let (shot, ui) = (dir.join("scene.png"), dir.join("ui.png"));
    let output = view(
        &display,
        &[
            scene.to_str().unwrap(),
            "--size",
            size,
            "--time",
            "0.5",
            "--paused",
            "--frames",
            "2",
            "--panel",
            "--screenshot",
            shot.to_str().unwrap(),
            "--screenshot-ui",
            ui.to_str().unwrap(),
        ],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "view failed: {stderr}");
    let right = stderr
        .lines()
        .find_map(|l| l.split("panel at x 0..").nth(1))
        .and_then(|rest| rest.split(',').next())
        .and_then(|n| n.parse::<u32>().ok())
        .unwrap_or_else(|| panic!("no panel region in: {stderr}"));
    assert!(
        (250..=350).contains(&right),
        "panel right edge {right}: {stderr}"
    );
    let (scene_only, with_panel) = (rgb(&shot), rgb(&ui));
    assert_eq!(scene_only.dimensions(), (400, 90));
    assert_eq!(with_panel.dimensions(), (400, 90));
    // The scene-only screenshot is render's image (one step: the atomics' order).
    assert!(max_step(&scene_only, &expected) <= 1);
    let mut panel_changed = 0u32;
    let (mut sum, mut n, mut worst) = (0.0f64, 0u32, 0u8);
    for (x, y, p) in with_panel.enumerate_pixels() {
        let q = scene_only.get_pixel(x, y);
        let r = expected.get_pixel(x, y);
        if x < right {
            panel_changed += u32::from(p != q);
        } else {
            for c in 0..3 {
                let d = p.0[c].abs_diff(r.0[c]);
                worst = worst.max(d);
                sum += f64::from(d) / 255.0;
                n += 1;
            }
        }
    }
    assert!(
        panel_changed > 1000,
        "the panel covers its region: {panel_changed} pixels changed"
    );
    // Outside the panel the window shows the GPU tone map of the same HDR image that
    // `render` encodes on the CPU: the two round to 8 bits independently, so a channel may
    // differ by one step; the mean difference over the region stays below 1e-3.
    let mean = sum / f64::from(n.max(1));
    assert!(
        worst <= 1,
        "scene region differs from render by {worst} steps"
    );
    assert!(mean <= 1e-3, "scene region mean difference {mean:e}");
    let _ = std::fs::remove_dir_all(&dir);
}
