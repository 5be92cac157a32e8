//! End-to-end tests of `render`, `reference`, `diff` and `scenes`, through the built binary.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_crepuscular"))
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("crepuscular-cli-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn run_ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{cmd:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn scenes_lists_every_builtin() {
    let out = run_ok(bin().arg("scenes"));
    for name in scene::builtin::names() {
        assert!(out.contains(name), "{name} missing from:\n{out}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&run_ok(bin().args(["scenes", "--json"]))).unwrap();
    assert_eq!(
        json.as_array().unwrap().len(),
        scene::builtin::names().len()
    );
}

#[test]
fn render_reference_and_diff_agree() {
    let (cpu_exr, ref_exr, png, diff_png) = (
        temp("cpu.exr"),
        temp("ref.exr"),
        temp("cpu.png"),
        temp("diff.png"),
    );
    run_ok(
        bin()
            .args(["render", "stacked-planes", "--size", "80x60", "-o"])
            .arg(&cpu_exr),
    );
    run_ok(
        bin()
            .args(["render", "stacked-planes", "--size", "80x60", "-o"])
            .arg(&png),
    );
    run_ok(
        bin()
            .args([
                "reference",
                "stacked-planes",
                "--size",
                "80x60",
                "--spp",
                "256",
                "-o",
            ])
            .arg(&ref_exr),
    );
    let a = cpu::Image::read(&cpu_exr).unwrap();
    assert_eq!((a.width, a.height), (80, 60));
    assert!(a.rgb.iter().any(|p| p[0] > 0.0), "black image");
    let p = cpu::Image::read(&png).unwrap();
    assert_eq!((p.width, p.height), (80, 60));
    let out = run_ok(
        bin()
            .arg("diff")
            .arg(&cpu_exr)
            .arg(&ref_exr)
            .arg("--json")
            .arg("--out")
            .arg(&diff_png),
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in ["rmse", "relative_rmse", "max_abs", "psnr"] {
        assert!(v[key].is_number(), "{key} missing in {out}");
    }
    // The two renderers agree within the project's 1% (the reference at 256 spp has about
    // 0.1% noise on this scene).
    assert!(v["relative_rmse"].as_f64().unwrap() < 1e-2, "{out}");
    assert!(diff_png.is_file());
    // An image against itself: zero error, PSNR null (infinite).
    let same: serde_json::Value = serde_json::from_str(&run_ok(
        bin().arg("diff").arg(&cpu_exr).arg(&cpu_exr).arg("--json"),
    ))
    .unwrap();
    assert_eq!(same["relative_rmse"].as_f64(), Some(0.0));
    assert!(same["psnr"].is_null());
}

#[test]
fn bad_input_fails_with_a_message() {
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "render".into(),
                "no-such-scene".into(),
                "-o".into(),
                "x.png".into(),
            ],
            "no-such-scene",
        ),
        (
            vec![
                "render".into(),
                "sphere-spot".into(),
                "-o".into(),
                "x.tiff".into(),
            ],
            "unknown image format",
        ),
        (
            vec![
                "render".into(),
                "sphere-spot".into(),
                "-o".into(),
                "x.png".into(),
                "--evaluator".into(),
                "nope".into(),
            ],
            "evaluator",
        ),
        (
            vec![
                "render".into(),
                "sphere-spot".into(),
                "-o".into(),
                "x.png".into(),
                "--size".into(),
                "10".into(),
            ],
            "WxH",
        ),
        (
            vec![
                "diff".into(),
                "missing-a.exr".into(),
                "missing-b.exr".into(),
            ],
            "missing-a.exr",
        ),
        (
            vec![
                "reference".into(),
                "sphere-spot".into(),
                "-o".into(),
                "x.exr".into(),
                "--target-noise=-1".into(),
            ],
            "target-noise",
        ),
        (
            vec![
                "render".into(),
                "sphere-spot".into(),
                "-o".into(),
                "x.png".into(),
                "--tile".into(),
                "0".into(),
            ],
            "--tile 0",
        ),
    ];
    for (args, needle) in cases {
        let out = bin()
            .args(&args)
            .current_dir(std::env::temp_dir())
            .output()
            .unwrap();
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(needle),
            "{args:?}: stderr lacks '{needle}':\n{err}"
        );
    }
}

#[test]
fn an_evaluator_the_gpu_lacks_renders_on_the_cpu_unless_the_gpu_is_asked_for() {
    // `exact` is CPU-only: with no --renderer the analytic CPU renderer draws the frame and
    // says why (this holds with or without a GPU adapter); --renderer gpu is an error.
    let out_png = temp("exact-evaluator.png");
    let out = bin()
        .args([
            "render",
            "sphere-spot",
            "--size",
            "32x24",
            "--evaluator",
            "exact",
            "-o",
        ])
        .arg(&out_png)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{text}");
    assert!(text.contains("has no exact evaluator"), "{text}");
    assert!(text.contains("with the analytic CPU renderer"), "{text}");
    assert!(out_png.exists());
    let refused = bin()
        .args([
            "render",
            "sphere-spot",
            "--size",
            "32x24",
            "--evaluator",
            "exact",
        ])
        .args(["--renderer", "gpu", "-o"])
        .arg(temp("refused.png"))
        .output()
        .unwrap();
    assert!(!refused.status.success());
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("gl16, gl8 or taylor4"), "{err}");
}

#[test]
fn files_that_cannot_be_used_are_named_with_the_reason_once() {
    let dir = temp("unusable");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("mesh.obj"), "v 0 0 0\n").unwrap();
    std::fs::write(
        dir.join("missing-mesh.toml"),
        "[camera]\nposition = [0, 1, 5]\nlook_at = [0, 1, 0]\n\n[[objects]]\nname = \"a\"\nmesh = \"gone.obj\"\n",
    )
    .unwrap();
    let p = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["render".into(), p("absent.toml")], "No such file"),
        (vec!["render".into(), p("")], "directory"),
        (
            vec!["render".into(), p("mesh.obj")],
            "is a mesh, not a scene",
        ),
        (vec!["render".into(), p("missing-mesh.toml")], "gone.obj"),
    ];
    for (args, needle) in cases {
        let out = bin()
            .args(&args)
            .args(["--renderer", "cpu", "-o"])
            .arg(dir.join("x.png"))
            .output()
            .unwrap();
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(needle),
            "{args:?}: stderr lacks '{needle}':\n{err}"
        );
        // Each cause once: "…(os error 2): …(os error 2)" was the old chain.
        assert!(err.matches("os error").count() <= 1, "{args:?}: {err}");
    }
    // Outputs whose format the command cannot write are refused before any work.
    for (args, needle) in [
        (
            vec![
                "reference",
                "sphere-spot",
                "--noise-out",
                "n.png",
                "-o",
                "r.exr",
            ],
            "--noise-out",
        ),
        (vec!["accuracy", "--plot", "p.exr"], "--plot"),
    ] {
        let out = bin().args(&args).current_dir(&dir).output().unwrap();
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    assert!(!dir.join("p.exr").exists() && !dir.join("r.exr").exists());
}

#[test]
fn options_for_another_renderer_are_named_as_unused() {
    // --spp belongs to the reference renderer, --tile to the analytic one: each says when it
    // was given an option it does not use, and still renders.
    for (renderer, option, value) in [("cpu", "--spp", "64"), ("reference", "--tile", "8")] {
        let out_png = temp(&format!("unused-{renderer}.png"));
        let out = bin()
            .args([
                "render",
                "stacked-planes",
                "--size",
                "16x12",
                "--renderer",
                renderer,
            ])
            .args([option, value, "-o"])
            .arg(&out_png)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{renderer}: {err}");
        assert!(
            err.contains(&format!("does not use {option}")),
            "{renderer}: {err}"
        );
        assert!(out_png.exists());
    }
}

/// Issue 12's budgets through the CLI: `--limit` raises one, names it when it is exceeded, and
/// refuses a name that is not a budget; each refusal comes before any rendering.
#[test]
fn budgets_are_named_and_raised_with_limit() {
    let fails_with = |args: &[&str], needle: &str| {
        let out = bin()
            .args(args)
            .current_dir(std::env::temp_dir())
            .output()
            .unwrap();
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(needle),
            "{args:?}: stderr lacks '{needle}':\n{err}"
        );
    };
    let out = temp("budget.exr");
    let out = out.to_str().unwrap();
    // 64 × 48 pixels × 4 spp = 12288 samples: one under the budget is refused, at it renders.
    fails_with(
        &[
            "reference",
            "sphere-spot",
            "--size",
            "64x48",
            "--spp",
            "4",
            "-o",
            out,
            "--limit",
            "samples=12287",
        ],
        "--limit samples=12288",
    );
    run_ok(bin().args([
        "reference",
        "sphere-spot",
        "--size",
        "64x48",
        "--spp",
        "4",
        "-o",
        out,
        "--limit",
        "samples=12288",
    ]));
    assert!(std::fs::metadata(out).unwrap().len() > 0);
    fails_with(
        &[
            "render",
            "sphere-spot",
            "--size",
            "64x48",
            "-o",
            out,
            "--limit",
            "pixels=3071",
        ],
        "--limit pixels=3072",
    );
    fails_with(
        &["render", "sphere-spot", "-o", out, "--limit", "triangles=5"],
        "not a budget",
    );
    // A scene file asking for a 100000² image is refused at its key, with the flag.
    let scene = temp("huge.toml");
    std::fs::write(
        &scene,
        "[camera]\nposition = [0, 1, 5]\nlook_at = [0, 1, 0]\nresolution = [100000, 100000]\n",
    )
    .unwrap();
    fails_with(
        &[
            "render",
            scene.to_str().unwrap(),
            "--renderer",
            "cpu",
            "-o",
            out,
        ],
        "camera.resolution",
    );
}

/// A closed stdout (`crepuscular scenes | head -1` once `head` has gone) ends the output, not the
/// command: no panic, success, and a command that writes a file still writes it. The pipe's read
/// end is closed before the child starts, so its first write fails with EPIPE every time (Rust
/// ignores SIGPIPE, so `println!` would panic on it).
#[test]
fn a_closed_stdout_ends_the_output_not_the_command() {
    let closed = || {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        writer
    };
    let out = bin().arg("scenes").stdout(closed()).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "scenes failed: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let png = temp("closed-stdout.png");
    let _ = std::fs::remove_file(&png);
    let out = bin()
        .args([
            "render",
            "sphere-spot",
            "--renderer",
            "cpu",
            "--size",
            "32x24",
            "-o",
        ])
        .arg(&png)
        .stdout(closed())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "render failed: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(png.exists(), "render wrote no {}", png.display());
    // The batch of `inscatter` stops at the first answer it cannot write, quietly.
    let mut child = bin()
        .args(["inscatter", "--batch"])
        .stdin(std::process::Stdio::piped())
        .stdout(closed())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().unwrap();
        let query = r#"{"o":[0,0,0],"p":[0,0,5],"light":[1,1,2],"kt":0.1}"#;
        // The child may stop reading at its first answer: a failed write here is expected.
        let _ = writeln!(stdin, "{query}\n{query}");
    }
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "inscatter --batch failed: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}
