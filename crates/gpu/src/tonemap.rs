//! The display transform on the GPU: HDR radiance → exposure → tone map → sRGB, drawn as one
//! full-screen triangle into any colour target (a window surface, or an 8-bit texture).
//!
//! It is the same transform as `scene::tonemap` (Narkowicz's ACES fit, Reinhard, or clamp,
//! then the IEC 61966-2-1 sRGB curve); `tonemap.wgsl` is tested against it. When the output
//! format is an `*Srgb` format the hardware encodes, so the shader writes display-linear values;
//! otherwise the shader encodes. For PNG files the CLI may equally read the linear radiance
//! back ([`crate::HdrTarget::read_rgb`]) and apply `scene::tonemap` on the CPU: the results
//! agree to one 8-bit step.

use scene::tonemap::{ToneMap, ToneMapping};

use crate::GpuContext;
use crate::pipeline::{self, bind_group, entry, fullscreen_pass, fullscreen_pipeline, texture};

/// Rust twin of `ToneMapUniform` in `tonemap.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ToneMapUniform {
    /// 2^exposure.
    pub scale: f32,
    /// 0 = ACES, 1 = Reinhard, 2 = clamp.
    pub tone_operator: u32,
    /// 1 when the shader must sRGB-encode (non-sRGB output format).
    pub encode_srgb: u32,
    /// Padding to 16 bytes.
    pub _pad: u32,
}

impl ToneMapUniform {
    /// The uniform for `mapping`, writing to a target of format `output`.
    pub fn new(mapping: &ToneMapping, output: wgpu::TextureFormat) -> ToneMapUniform {
        ToneMapUniform {
            scale: mapping.scale(),
            tone_operator: match mapping.operator {
                ToneMap::Aces => 0,
                ToneMap::Reinhard => 1,
                ToneMap::Clamp => 2,
            },
            encode_srgb: u32::from(!output.is_srgb()),
            _pad: 0,
        }
    }
}

/// The tone-mapping pass: pipeline for one output format, plus its uniform buffer.
pub struct ToneMapPass {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
    output: wgpu::TextureFormat,
}

impl ToneMapPass {
    /// A pass writing to targets of format `output`.
    pub fn new(context: &GpuContext, output: wgpu::TextureFormat) -> ToneMapPass {
        let device = &context.device;
        let module = device.create_shader_module(wgpu::include_wgsl!("tonemap.wgsl"));
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let float = wgpu::TextureSampleType::Float { filterable: false };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("tonemap bind group layout"),
            entries: &[
                entry(0, fragment, pipeline::uniform(false)),
                entry(1, fragment, texture(float, wgpu::TextureViewDimension::D2)),
            ],
        });
        let pipeline = fullscreen_pipeline(
            device,
            "tonemap pipeline",
            &module,
            "vs_fullscreen",
            "fs_tonemap",
            output,
            &layout,
        );
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tonemap uniform"),
            size: std::mem::size_of::<ToneMapUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        ToneMapPass {
            pipeline,
            layout,
            uniform,
            output,
        }
    }

    /// Records the transform of `hdr` (a float texture view) into `output` (a view of the
    /// format this pass was made for, same size).
    pub fn encode(
        &self,
        context: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        mapping: &ToneMapping,
        hdr: &wgpu::TextureView,
        output: &wgpu::TextureView,
    ) {
        let uniform = ToneMapUniform::new(mapping, self.output);
        context
            .queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
        let bind_group = bind_group(
            &context.device,
            "tonemap bind group",
            &self.layout,
            &[
                (0, self.uniform.as_entire_binding()),
                (1, wgpu::BindingResource::TextureView(hdr)),
            ],
        );
        encoder.push_debug_group("tonemap");
        fullscreen_pass(encoder, "tonemap pass", output, &self.pipeline, &bind_group);
        encoder.pop_debug_group();
    }
}
