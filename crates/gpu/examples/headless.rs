//! The wgpu renderer inside a program that owns its wgpu device, as an engine does: the device
//! is made here with plain wgpu (default features and limits), wrapped with
//! `GpuContext::from_device`, and a scene is rendered, read back as linear HDR radiance,
//! tone-mapped with the scene's own settings and written as a PNG (or an EXR: linear).
//!
//! Run: `cargo run --release -p crepuscular-gpu --example headless -- [SCENE] [OUT] [WxH]`,
//! e.g. `… -- sphere-spot sphere-spot.png 320x240` (the defaults). SCENE is a built-in scene
//! name or a scene file. On a machine without a GPU it runs on a software Vulkan driver
//! (lavapipe), which compiles the shaders first: a few minutes the first time.

use std::error::Error;
use std::path::Path;

use gpu::{GpuContext, RenderOptions, Renderer, wgpu};

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene_name = args.first().map_or("sphere-spot", String::as_str);
    let out = Path::new(args.get(1).map_or("sphere-spot.png", String::as_str));
    let (width, height) = match args.get(2) {
        Some(size) => parse_size(size)?,
        None => (320, 240),
    };

    // The program's own device. The renderer needs nothing beyond wgpu's defaults; with
    // FLOAT32_BLENDABLE it would accumulate in Rgba32Float, without in Rgba16Float.
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .map_err(|e| {
        format!(
            "no GPU adapter ({e}); the CPU renderer needs none: `crepuscular render --renderer cpu`"
        )
    })?;
    let (device, queue) =
        pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default()))?;
    let context = GpuContext::from_device(instance, adapter, device, queue)?;
    println!(
        "adapter: {} ({:?})",
        context.info.name, context.info.backend
    );

    let scene = scene::load(scene_name)?;
    for note in &scene.notes {
        println!("note: {note}");
    }
    let frame = scene.frame(0.0);
    let mut renderer = Renderer::new(&context);
    let (rgb, stats) =
        renderer.render(&context, &frame, width, height, &RenderOptions::default())?;
    println!(
        "{width}x{height}: {} shadow planes, stages {}",
        stats.shadow_planes,
        stats
            .stages
            .iter()
            .map(|s| format!("{} {:.2} ms ({})", s.stage, s.ms, s.clock))
            .collect::<Vec<_>>()
            .join(", ")
    );

    let image = cpu::image::Image::from_pixels(width as usize, height as usize, rgb)?;
    match out.extension().and_then(|e| e.to_str()) {
        Some("exr") => image.write_exr(out)?,
        _ => {
            let tm = &frame.tone_mapping;
            let bytes = image.to_rgb8(|p| tm.encode_u8(p));
            cpu::image::write_png_srgb8(out, image.width, image.height, &bytes)?;
        }
    }
    println!("wrote {}", out.display());
    Ok(())
}

/// "WxH" as two positive sizes.
fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once('x')
        .ok_or_else(|| format!("size '{text}' is not WxH"))?;
    let parse = |s: &str| {
        s.parse::<u32>()
            .ok()
            .filter(|&v| v > 0)
            .ok_or_else(|| format!("size '{text}': '{s}' is not a positive integer"))
    };
    Ok((parse(w)?, parse(h)?))
}
