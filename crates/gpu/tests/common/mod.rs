//! Shared helpers of the GPU-against-CPU tests: render a frame with both renderers, compare,
//! and on failure write `*-actual.png`, `*-expected.png` and `*-difference.png` under
//! `target/gpu-test-output/` (outside git) and print their paths.

#![allow(dead_code)]

use std::path::PathBuf;

use cpu::Image;
use gpu::{GpuContext, RenderOptions, Renderer};
use scene::Frame;

/// GPU render of `frame` as an `Image`.
pub fn gpu_image(
    context: &GpuContext,
    renderer: &mut Renderer,
    frame: &Frame,
    width: u32,
    height: u32,
    options: &RenderOptions,
) -> (Image, gpu::FrameStats) {
    let (rgb, stats) = renderer
        .render(context, frame, width, height, options)
        .expect("GPU render");
    let image = Image::from_pixels(width as usize, height as usize, rgb).expect("image size");
    (image, stats)
}

/// The analytic CPU renderer's image (the oracle of these tests), default options.
pub fn cpu_image(frame: &Frame, width: u32, height: u32) -> Image {
    let world = cpu::World::new(frame);
    let (image, _) = cpu::analytic::render(
        &world,
        width as usize,
        height as usize,
        &cpu::AnalyticOptions::default(),
    );
    image
}

/// Relative RMSE of `actual` against `expected`; writes the debug images when it exceeds
/// `tolerance`.
pub fn relative_rmse(name: &str, actual: &Image, expected: &Image, tolerance: f64) -> f64 {
    let metrics = cpu::diff::compare(actual, expected).expect("same size");
    if metrics.relative_rmse.is_nan() || metrics.relative_rmse > tolerance {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/gpu-test-output");
        let _ = std::fs::create_dir_all(&dir);
        let mapping = scene::ToneMapping::default();
        let write = |suffix: &str, image: &Image| {
            let path = dir.join(format!("{name}-{suffix}.png"));
            let bytes = image.to_rgb8(|p| mapping.encode_u8(p));
            match cpu::image::write_png_srgb8(&path, image.width, image.height, &bytes) {
                Ok(()) => eprintln!("wrote {}", path.display()),
                Err(e) => eprintln!("could not write {}: {e}", path.display()),
            }
        };
        write("actual", actual);
        write("expected", expected);
        let diff = Image::from_pixels(
            actual.width,
            actual.height,
            actual
                .rgb
                .iter()
                .zip(&expected.rgb)
                .map(|(a, b)| [0, 1, 2].map(|c| (a[c] - b[c]).abs()))
                .collect(),
        )
        .expect("same size");
        write("difference", &diff);
    }
    metrics.relative_rmse
}

/// One quad (an open two-triangle mesh, facing up) under a point light, seen through a 4 × 4
/// image at 2° field of view by a camera level with the middle of its shadow volume: every
/// pixel's ray enters the volume through the plane of the quad's near edge and leaves through
/// the far edge's plane, and misses the two side planes and everything else.
pub fn quad_frame(dir: &std::path::Path) -> scene::Frame {
    let obj = dir.join("quad.obj");
    // Counter-clockwise seen from +y: the quad faces the light above it.
    std::fs::write(
        &obj,
        "v -3 0 -3\nv 3 0 -3\nv 3 0 3\nv -3 0 3\nf 1 3 2\nf 1 4 3\n",
    )
    .unwrap();
    let toml = format!(
        r#"
[camera]
position = [0.0, 2.0, 30.0]
look_at = [0.0, 2.0, 0.0]
fov_y = 2.0
resolution = [4, 4]

[medium]
kt = [0.05, 0.05, 0.05]
albedo = [1.0, 1.0, 1.0]
phase = "isotropic"

[[lights]]
name = "lamp"
position = [0.0, 10.0, 0.0]
intensity = [50.0, 50.0, 50.0]

[[objects]]
name = "quad"
mesh = "{}"
translation = [0.0, 5.0, 0.0]
"#,
        obj.display()
    );
    scene::Scene::from_toml_str(&toml, "quad.toml")
        .expect("quad scene parses")
        .frame(0.0)
}
