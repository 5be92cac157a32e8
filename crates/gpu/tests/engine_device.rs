//! The renderer on a device its caller opened, as an engine that already has one would: wgpu's
//! default features and limits, wrapped with `GpuContext::from_device`. The renderer must fall
//! back to what that device has (Rgba16Float targets, Depth24PlusStencil8, CPU-clock stages)
//! and draw the same image as on the device it opens itself.
//!
//! Runs on lavapipe in CI; skips with a message only when there is no adapter and `CI` is unset.

use gpu::{GpuContext, HdrFormat, RenderError, RenderOptions, Renderer};

/// A Vulkan device with wgpu's defaults: no optional features, default limits.
fn plain_device() -> GpuContext {
    let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
    descriptor.backends = wgpu::Backends::VULKAN;
    let instance = wgpu::Instance::new(descriptor);
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .expect("test_context found a Vulkan adapter");
    let (device, queue) =
        pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default()))
            .expect("a device with default features and limits");
    GpuContext::from_device(instance, adapter, device, queue).expect("lavapipe is suitable")
}

#[test]
fn a_device_with_default_features_draws_the_image_the_renderers_own_device_draws() {
    let Some(own) = gpu::test_context() else {
        return;
    };
    let plain = plain_device();
    assert!(!plain.float32_blendable && !plain.timestamps, "{plain:?}");
    assert!(matches!(
        Renderer::with_format(&plain, HdrFormat::Rgba32Float),
        Err(RenderError::Unblendable)
    ));

    let frame = scene::builtin::load("sphere-spot").unwrap().frame(0.0);
    let (w, h) = (128, 96);
    let options = RenderOptions::default();
    let mut on_plain = Renderer::new(&plain);
    let (image, stats) = on_plain.render(&plain, &frame, w, h, &options).unwrap();
    assert_eq!(
        on_plain.hdr_target().unwrap().format,
        HdrFormat::Rgba16Float,
        "without FLOAT32_BLENDABLE the target is Rgba16Float"
    );
    // Without timestamp queries, stages 3–5 have no GPU clock and are left out; stages 1–2
    // are on the CPU clock either way.
    assert!(stats.stages.iter().all(|s| s.clock == "cpu"), "{stats:?}");
    assert!(stats.shadow_planes > 0);

    let (expected, _) = Renderer::new(&own)
        .render(&own, &frame, w, h, &options)
        .unwrap();
    // The renderer's own device with Rgba16Float targets: what is left against `plain` is the
    // depth format (Depth24PlusStencil8 against Depth32FloatStencil8).
    let (own16, _) = Renderer::with_format(&own, HdrFormat::Rgba16Float)
        .unwrap()
        .render(&own, &frame, w, h, &options)
        .unwrap();
    let a = cpu::Image::from_pixels(w as usize, h as usize, image).unwrap();
    let b = cpu::Image::from_pixels(w as usize, h as usize, expected).unwrap();
    let c = cpu::Image::from_pixels(w as usize, h as usize, own16).unwrap();
    // Only a surface-shadow boundary pixel could change with the depth precision (the shadow
    // volumes' z-fail test); on lavapipe none does (measured: 0).
    let depth = cpu::diff::compare(&a, &c).unwrap();
    assert!(depth.relative_rmse <= 1e-3, "depth format: {depth:?}");
    let m = cpu::diff::compare(&a, &b).unwrap();
    eprintln!("default-feature device against the renderer's own: {m:?}");
    // What is left is the target's storage. sphere-spot has one light, so each pixel is
    // written four times (ambient fog, then added: Blinn–Phong, Γ on lit surfaces, the
    // crossing-list resolve), and each f16 write rounds to 11 significant bits: at most half
    // an ulp, 2^-11 of the value. Measured: 1.1e-3.
    let bound = 4.0 * 2f64.powi(-11);
    assert!(
        m.relative_rmse <= bound,
        "relative RMSE {}",
        m.relative_rmse
    );
    assert!(
        a.rgb.iter().any(|p| p[0] > 0.05),
        "the image is lit: a black frame would agree with nothing"
    );
}

#[test]
fn the_compute_mode_runs_on_a_device_with_default_features() {
    // What an engine's device (or a browser's WebGPU) gives: no FLOAT32_BLENDABLE, no
    // timestamp queries, default limits. The compute mode writes each pixel once into an
    // Rgba16Float storage texture.
    let Some(own) = gpu::test_context() else {
        return;
    };
    let plain = plain_device();
    let frame = scene::builtin::load("sphere-spot").unwrap().frame(0.0);
    let (w, h) = (128, 96);
    let options = RenderOptions {
        shadow_mode: gpu::ShadowMode::Compute,
        ..RenderOptions::default()
    };
    let mut on_plain = Renderer::new(&plain);
    let (image, stats) = on_plain.render(&plain, &frame, w, h, &options).unwrap();
    assert_eq!(
        on_plain.hdr_target().unwrap().format,
        HdrFormat::Rgba16Float
    );
    assert!(stats.stages.iter().all(|s| s.clock == "cpu"), "{stats:?}");
    assert_eq!(stats.inconsistent_walks, 0);
    let (expected, _) = Renderer::new(&own)
        .render(&own, &frame, w, h, &options)
        .unwrap();
    let a = cpu::Image::from_pixels(w as usize, h as usize, image).unwrap();
    let b = cpu::Image::from_pixels(w as usize, h as usize, expected).unwrap();
    let m = cpu::diff::compare(&a, &b).unwrap();
    eprintln!("compute mode, default-feature device against the renderer's own: {m:?}");
    // One f16 write per pixel: at most half an ulp, 2^-12 of the value; 2^-11 leaves room
    // for the depth format (Depth24PlusStencil8 here), which moves no pixel on lavapipe.
    assert!(
        m.relative_rmse <= 2f64.powi(-11),
        "relative RMSE {}",
        m.relative_rmse
    );
    assert!(a.rgb.iter().any(|p| p[0] > 0.05), "the image is lit");
}

#[test]
fn images_beyond_the_devices_limits_are_errors_not_panics() {
    if gpu::test_context().is_none() {
        return;
    }
    let plain = plain_device();
    let limits = plain.device.limits();
    let frame = scene::builtin::load("stacked-planes").unwrap().frame(0.0);
    let mut renderer = Renderer::new(&plain);
    let max = limits.max_texture_dimension_2d;
    // A side over the texture limit; then a square within it whose crossing-list heads (4
    // bytes per pixel) exceed wgpu's default 128 MiB binding (`render_frame`, which reads
    // nothing back), and whose Rgba16Float readback, 8 bytes per pixel in 256-byte rows,
    // exceeds the default 256 MiB buffer (`render`, which checks that before drawing).
    let side = ((limits.max_storage_buffer_binding_size / 4) as f64).sqrt() as u32 + 1;
    assert!(side <= max, "the default limits changed: {limits:?}");
    let options = RenderOptions::default();
    let cases = [
        (
            renderer.render(&plain, &frame, max + 1, 8, &options).err(),
            "max_texture_dimension_2d",
        ),
        (
            renderer
                .render_frame(&plain, &frame, side, side, &options)
                .err(),
            "max_storage_buffer_binding_size",
        ),
        (
            renderer.render(&plain, &frame, side, side, &options).err(),
            "max_buffer_size",
        ),
    ];
    for (err, limit) in cases {
        let err = err.expect("refused");
        assert!(matches!(err, RenderError::TooLarge { .. }), "{err}");
        assert!(err.to_string().contains(limit), "{limit}: {err}");
    }
}
