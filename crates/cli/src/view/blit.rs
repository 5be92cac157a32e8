//! The panel's resolution scale: the frame is rendered and tone-mapped at a fraction of the
//! window's size into an intermediate texture of the surface's format, and this pass stretches
//! it over the window (nearest neighbour, so every window pixel shows one rendered pixel as it
//! was tone-mapped; sRGB formats decode and re-encode the same 8-bit values).

use gpu::pipeline::{bind_group, entry, fullscreen_pass, fullscreen_pipeline, texture, texture_2d};
use gpu::wgpu;

const SHADER: &str = r"
@group(0) @binding(0) var source: texture_2d<f32>;
@group(0) @binding(1) var nearest: sampler;

struct Out {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> Out {
    // One triangle covering the viewport: (-1,-1), (3,-1), (-1,3).
    let x = f32((index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(index & 2u) * 2.0 - 1.0;
    var out: Out;
    out.position = vec4<f32>(x, y, 0.0, 1.0);
    out.uv = vec2<f32>((x + 1.0) * 0.5, (1.0 - y) * 0.5);
    return out;
}

@fragment
fn fs_main(in: Out) -> @location(0) vec4<f32> {
    return vec4<f32>(textureSample(source, nearest, in.uv).rgb, 1.0);
}
";

/// A stretch of a texture over a render target of `format`.
pub struct Blit {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    /// The intermediate texture (size, view), re-made when the size changes.
    intermediate: Option<((u32, u32), wgpu::TextureView)>,
    format: wgpu::TextureFormat,
}

impl Blit {
    /// The pass for targets (and intermediates) of `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Blit {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("view blit"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let float = wgpu::TextureSampleType::Float { filterable: true };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view blit"),
            entries: &[
                entry(0, fragment, texture(float, wgpu::TextureViewDimension::D2)),
                entry(
                    1,
                    fragment,
                    wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                ),
            ],
        });
        let pipeline = fullscreen_pipeline(
            device,
            "view blit",
            &module,
            "vs_main",
            "fs_main",
            format,
            &layout,
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("view blit"),
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Nearest,
            ..Default::default()
        });
        Blit {
            pipeline,
            layout,
            sampler,
            intermediate: None,
            format,
        }
    }

    /// The intermediate texture of `size` to tone-map into.
    pub fn intermediate(&mut self, device: &wgpu::Device, size: (u32, u32)) -> wgpu::TextureView {
        if let Some((s, view)) = &self.intermediate
            && *s == size
        {
            return view.clone();
        }
        let texture = texture_2d(
            device,
            "view scaled frame",
            size.0,
            size.1,
            self.format,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        self.intermediate = Some((size, view.clone()));
        view
    }

    /// Stretches `source` over `target`.
    pub fn encode(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        source: &wgpu::TextureView,
        target: &wgpu::TextureView,
    ) {
        let bind_group = bind_group(
            device,
            "view blit",
            &self.layout,
            &[
                (0, wgpu::BindingResource::TextureView(source)),
                (1, wgpu::BindingResource::Sampler(&self.sampler)),
            ],
        );
        fullscreen_pass(encoder, "view blit", target, &self.pipeline, &bind_group);
    }
}
