//! `render` with no GPU adapter: a clear message, the analytic CPU renderer instead, no panic.
//!
//! The Vulkan loader is pointed at a driver manifest that does not exist and wgpu is limited to
//! Vulkan (`WGPU_BACKEND`), so no adapter can be found whatever the machine has.

use std::process::Command;

#[test]
fn render_without_an_adapter_falls_back_to_the_cpu_renderer() {
    let dir = std::env::temp_dir().join(format!("crepuscular-fallback-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("fallback.png");
    let _ = std::fs::remove_file(&out);
    let output = Command::new(env!("CARGO_BIN_EXE_crepuscular"))
        .args(["render", "stacked-planes", "--size", "48x36", "-o"])
        .arg(&out)
        .env("WGPU_BACKEND", "vulkan")
        .env("VK_ICD_FILENAMES", dir.join("no-such-driver.json"))
        .env("VK_DRIVER_FILES", dir.join("no-such-driver.json"))
        .output()
        .expect("run crepuscular");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "render failed: {stderr}");
    assert!(
        stderr.contains("no GPU adapter"),
        "no message about the missing adapter: {stderr}"
    );
    assert!(
        stderr.contains("analytic CPU renderer"),
        "no message about the fallback: {stderr}"
    );
    let image = image::open(&out)
        .expect("the fallback wrote a PNG")
        .to_rgb8();
    assert_eq!(image.dimensions(), (48, 36));
    // The scene is lit: an all-black image would mean nothing was rendered.
    assert!(image.pixels().any(|p| p.0.iter().any(|&c| c > 16)));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 14: when the only adapter is a software rasterizer (lavapipe in CI), `render` with no
/// `--renderer` draws with the analytic CPU renderer and says so in one line, `--renderer gpu`
/// still uses the adapter, and neither run prints a line starting with "error" (Mesa's
/// device-select layer would print "error: XDG_RUNTIME_DIR is invalid…" twice without a usable
/// runtime directory, so the variable is removed here).
#[test]
fn a_software_adapter_gives_way_to_the_cpu_renderer() {
    let adapter = match gpu::GpuContext::new(&gpu::ContextOptions::vulkan()) {
        Ok(context) => context.info,
        Err(e) => {
            assert!(std::env::var_os("CI").is_none(), "CI has lavapipe: {e}");
            eprintln!("skipped: no Vulkan adapter ({e})");
            return;
        }
    };
    if adapter.device_type != gpu::wgpu::DeviceType::Cpu {
        eprintln!("skipped: {} is a hardware adapter", adapter.name);
        return;
    }
    let dir = std::env::temp_dir().join(format!("crepuscular-software-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |renderer: Option<&str>, out: &std::path::Path| {
        let mut command = Command::new(env!("CARGO_BIN_EXE_crepuscular"));
        command
            .args(["render", "sphere-spot", "--size", "128x96"])
            .args(renderer.map(|r| ["--renderer", r]).into_iter().flatten())
            .arg("-o")
            .arg(out)
            .env("WGPU_BACKEND", "vulkan")
            .env_remove("XDG_RUNTIME_DIR")
            .env_remove("NODEVICE_SELECT");
        let output = command.output().expect("run crepuscular");
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert!(output.status.success(), "render failed: {stderr}");
        assert!(
            !stderr.lines().any(|l| l.trim_start().starts_with("error")),
            "a successful run printed an error line: {stderr}"
        );
        assert!(out.is_file(), "no image: {stderr}");
        stderr
    };
    let by_default = run(None, &dir.join("default.exr"));
    assert!(
        by_default.contains("is a software rasterizer")
            && by_default.contains("with the analytic CPU renderer"),
        "{by_default}"
    );
    let forced = run(Some("gpu"), &dir.join("gpu.exr"));
    assert!(
        forced.contains("with the gpu renderer") && forced.contains(&adapter.name),
        "{forced}"
    );
    // Both drew the same frame: the GPU renderer agrees with the CPU one to the project's 1%.
    let (a, b) = (
        cpu::Image::read(&dir.join("gpu.exr")).unwrap(),
        cpu::Image::read(&dir.join("default.exr")).unwrap(),
    );
    let rel = cpu::diff::compare(&a, &b).unwrap().relative_rmse;
    assert!(rel < 1e-2, "gpu against cpu: relative RMSE {rel}");
    let _ = std::fs::remove_dir_all(&dir);
}
