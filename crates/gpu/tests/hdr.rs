//! HDR targets: values above 1.0 survive an add followed by a subtract (the paper's clamping
//! drawback is gone), and the GPU display transform equals `scene::tonemap`.
//!
//! These run on lavapipe in CI; they skip with a message only when there is no adapter and
//! `CI` is unset (`gpu::test_context`).

use gpu::{BLEND_ADD, BLEND_SUBTRACT, GpuContext, HdrFormat, HdrTarget, ToneMapPass};
use scene::tonemap::{ToneMap, ToneMapping};

/// A full-screen triangle writing the constant colour of a uniform.
const FILL_WGSL: &str = r#"
@group(0) @binding(0) var<uniform> colour: vec4<f32>;
@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    return vec4<f32>(f32((i << 1u) & 2u) * 2.0 - 1.0, f32(i & 2u) * 2.0 - 1.0, 0.0, 1.0);
}
@fragment
fn fs_main() -> @location(0) vec4<f32> { return colour; }
"#;

/// Draws `value` over the whole target with the given blend state, in its own submission.
fn fill(
    context: &GpuContext,
    target: &HdrTarget,
    blend: Option<wgpu::BlendState>,
    value: [f32; 4],
    clear: bool,
) {
    let device = &context.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("fill"),
        source: wgpu::ShaderSource::Wgsl(FILL_WGSL.into()),
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("fill pipeline"),
        layout: None,
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: target.format.texture_format(),
                blend,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        multiview_mask: None,
        cache: None,
    });
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("fill colour"),
        size: 16,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    context
        .queue
        .write_buffer(&buffer, 0, bytemuck::cast_slice(&value));
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("fill bind group"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }],
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("fill pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: if clear {
                        wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT)
                    } else {
                        wgpu::LoadOp::Load
                    },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
    context.queue.submit([encoder.finish()]);
}

#[test]
fn values_above_one_survive_add_then_subtract() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let mut formats = vec![HdrFormat::Rgba16Float];
    if context.float32_blendable {
        formats.push(HdrFormat::Rgba32Float);
    }
    for format in formats {
        let target = HdrTarget::new(&context, 8, 4, format);
        // 0.25 + 5 + 2.5 = 7.75, then − 7.0 = 0.75. An 8-bit (clamped) framebuffer would give
        // min(1, 7.75) − 7 → 0. Every value is a dyadic rational with few bits, exact in f16
        // and f32, so the result must be exact.
        fill(&context, &target, None, [0.25, 0.5, 1.0, 1.0], true);
        fill(
            &context,
            &target,
            Some(BLEND_ADD),
            [5.0, 40.0, 1000.0, 0.0],
            false,
        );
        fill(
            &context,
            &target,
            Some(BLEND_ADD),
            [2.5, 2.5, 2.5, 0.0],
            false,
        );
        fill(
            &context,
            &target,
            Some(BLEND_SUBTRACT),
            [7.0, 42.0, 1002.5, 0.0],
            false,
        );
        let pixels = target.read_rgba(&context).expect("readback");
        assert_eq!(pixels.len(), 8 * 4);
        for p in pixels {
            assert_eq!(p, [0.75, 1.0, 1.0, 1.0], "{format:?}");
        }
    }
}

#[test]
fn gpu_tone_mapping_matches_scene_tonemap() {
    let Some(context) = gpu::test_context() else {
        return;
    };
    let width = 64u32;
    let height = 4u32;
    // Radiance values spanning black, toe, shoulder and far above 1, one per pixel, written
    // with queue.write_texture into an Rgba32Float target.
    let values: Vec<[f32; 4]> = (0..width * height)
        .map(|i| {
            let x = (i as f32 / (width * height) as f32 * 14.0 - 9.0).exp2();
            [x, 0.5 * x, 2.0 * x, 1.0]
        })
        .collect();
    let hdr = HdrTarget::new(&context, width, height, HdrFormat::Rgba32Float);
    context.queue.write_texture(
        hdr.texture.as_image_copy(),
        bytemuck::cast_slice(&values),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(width * 16),
            rows_per_image: Some(height),
        },
        hdr.texture.size(),
    );
    for operator in [ToneMap::Aces, ToneMap::Reinhard, ToneMap::Clamp] {
        let mapping = ToneMapping {
            exposure: 0.5,
            operator,
        };
        for format in [
            wgpu::TextureFormat::Rgba8Unorm,
            wgpu::TextureFormat::Rgba8UnormSrgb,
        ] {
            let output = context.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("tonemapped"),
                size: hdr.texture.size(),
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let pass = ToneMapPass::new(&context, format);
            let mut encoder = context.device.create_command_encoder(&Default::default());
            pass.encode(
                &context,
                &mut encoder,
                &mapping,
                &hdr.view,
                &output.create_view(&Default::default()),
            );
            context.queue.submit([encoder.finish()]);
            let got = gpu::target::read_texture_f32(&context, &output).expect("readback");
            for (i, v) in values.iter().enumerate() {
                let want = mapping.encode_u8([v[0], v[1], v[2]]);
                for c in 0..3 {
                    let got_u8 = (got[4 * i + c] * 255.0).round() as i32;
                    // One 8-bit step: the GPU's pow/exp and the hardware sRGB encoder round
                    // differently from the CPU's f32 powf near quantisation boundaries.
                    assert!(
                        (got_u8 - i32::from(want[c])).abs() <= 1,
                        "{operator:?} {format:?} pixel {i} channel {c}: gpu {got_u8} cpu {}",
                        want[c]
                    );
                }
            }
        }
    }
}
