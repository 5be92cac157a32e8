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
