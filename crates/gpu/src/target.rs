//! HDR render targets, their linear float readback, and the blend states that add and
//! subtract radiance in them.
//!
//! The paper's stated drawback was the 8-bit framebuffer: a contribution that pushed a pixel
//! past 1.0 was clamped, and a later subtraction (a back-facing shadow plane) left it too dark
//! (Biri et al. 2006, §6). Here every radiance target is floating point: `Rgba32Float` where the
//! adapter can blend it (`FLOAT32_BLENDABLE`), `Rgba16Float` otherwise. Nothing is clamped
//! between passes; only the final display transform ([`crate::tonemap`]) maps to [0, 1].
//!
//! Readback copies a texture into a mapped buffer (rows padded to
//! [`wgpu::COPY_BYTES_PER_ROW_ALIGNMENT`]) and converts to linear `f32` (half floats with the
//! `half` crate), row 0 at the top, as the CPU renderers store images.

use crate::GpuContext;
use crate::pipeline::{bind_group, texture_2d};

/// The floating-point format of the radiance target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HdrFormat {
    /// 16-bit float per channel (always blendable; about 3 significant digits, max 65504).
    Rgba16Float,
    /// 32-bit float per channel (needs `FLOAT32_BLENDABLE` for the additive passes).
    Rgba32Float,
}

impl HdrFormat {
    /// Bytes per texel.
    pub fn bytes_per_texel(self) -> u64 {
        match self {
            HdrFormat::Rgba16Float => 8,
            HdrFormat::Rgba32Float => 16,
        }
    }

    /// `Rgba32Float` when the context can blend it, otherwise `Rgba16Float`.
    pub fn best(context: &GpuContext) -> HdrFormat {
        if context.float32_blendable {
            HdrFormat::Rgba32Float
        } else {
            HdrFormat::Rgba16Float
        }
    }

    /// The wgpu texture format.
    pub fn texture_format(self) -> wgpu::TextureFormat {
        match self {
            HdrFormat::Rgba16Float => wgpu::TextureFormat::Rgba16Float,
            HdrFormat::Rgba32Float => wgpu::TextureFormat::Rgba32Float,
        }
    }
}

/// Radiance += fragment (one, one, add). Alpha is left as written by the first pass.
pub const BLEND_ADD: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
};

/// Radiance −= fragment (destination minus source: `ReverseSubtract`).
pub const BLEND_SUBTRACT: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::ReverseSubtract,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::One,
        operation: wgpu::BlendOperation::Add,
    },
};

/// An HDR colour texture with its view.
pub struct HdrTarget {
    /// The texture (render attachment, sampled, copy source).
    pub texture: wgpu::Texture,
    /// A view of the whole texture.
    pub view: wgpu::TextureView,
    /// Its format.
    pub format: HdrFormat,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
}

impl HdrTarget {
    /// A `width` × `height` radiance target.
    pub fn new(context: &GpuContext, width: u32, height: u32, format: HdrFormat) -> HdrTarget {
        let texture = texture_2d(
            &context.device,
            "hdr radiance target",
            width,
            height,
            format.texture_format(),
            // STORAGE_BINDING: the compute mode writes the radiance from a compute shader
            // (rgba16float and rgba32float are write-only storage formats of core WebGPU).
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::STORAGE_BINDING
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::COPY_DST,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        HdrTarget {
            texture,
            view,
            format,
            width,
            height,
        }
    }

    /// Reads the target back as linear RGBA `f32`, row 0 at the top.
    pub fn read_rgba(&self, context: &GpuContext) -> Result<Vec<[f32; 4]>, ReadbackError> {
        let channels = read_texture_f32(context, &self.texture)?;
        Ok(channels
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect())
    }

    /// Reads the target back as linear RGB `f32` (alpha dropped), row 0 at the top.
    pub fn read_rgb(&self, context: &GpuContext) -> Result<Vec<[f32; 3]>, ReadbackError> {
        Ok(self
            .read_rgba(context)?
            .into_iter()
            .map(|[r, g, b, _]| [r, g, b])
            .collect())
    }
}

/// Why a readback failed.
#[derive(Debug, thiserror::Error)]
pub enum ReadbackError {
    /// The texture's format is not one this module converts.
    #[error(
        "cannot read back texture format {format:?} as f32 (expected Rgba32Float, Rgba16Float, R32Float, R32Uint or Rgba8Unorm)"
    )]
    UnsupportedFormat {
        /// The format met.
        format: wgpu::TextureFormat,
    },
    /// Mapping the staging buffer failed (device lost).
    #[error("mapping the readback buffer failed: {0}")]
    Map(String),
}

/// Copies a 2D texture to the host and converts every channel to `f32`: float formats exactly,
/// `R32Uint` by `as f32`, `Rgba8Unorm` to [0, 1]. Row 0 is the top row.
pub fn read_texture_f32(
    context: &GpuContext,
    texture: &wgpu::Texture,
) -> Result<Vec<f32>, ReadbackError> {
    let format = texture.format();
    let (bytes_per_texel, channels): (u32, usize) = match format {
        wgpu::TextureFormat::Rgba32Float => (16, 4),
        wgpu::TextureFormat::Rgba16Float => (8, 4),
        wgpu::TextureFormat::R32Float | wgpu::TextureFormat::R32Uint => (4, 1),
        wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Rgba8UnormSrgb => (4, 4),
        other => return Err(ReadbackError::UnsupportedFormat { format: other }),
    };
    let (width, height) = (texture.width(), texture.height());
    let unpadded = width * bytes_per_texel;
    let padded =
        unpadded.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let bytes = read_buffer_rows(context, texture, padded, height)?;
    let mut out = Vec::with_capacity(width as usize * height as usize * channels);
    for row in bytes.chunks_exact(padded as usize) {
        let row = &row[..unpadded as usize];
        match format {
            wgpu::TextureFormat::Rgba32Float | wgpu::TextureFormat::R32Float => out.extend(
                row.chunks_exact(4)
                    .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            ),
            wgpu::TextureFormat::R32Uint => out.extend(
                row.chunks_exact(4)
                    .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32),
            ),
            wgpu::TextureFormat::Rgba16Float => out.extend(
                row.chunks_exact(2)
                    .map(|b| half::f16::from_le_bytes([b[0], b[1]]).to_f32()),
            ),
            _ => out.extend(row.iter().map(|&b| f32::from(b) / 255.0)),
        }
    }
    Ok(out)
}

/// Copies the raw rows of mip 0 of `texture` (each `padded_bytes_per_row` long) to the host.
pub(crate) fn read_buffer_rows(
    context: &GpuContext,
    texture: &wgpu::Texture,
    padded_bytes_per_row: u32,
    height: u32,
) -> Result<Vec<u8>, ReadbackError> {
    let device = &context.device;
    let size = u64::from(padded_bytes_per_row) * u64::from(height);
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback staging buffer"),
        size,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("readback encoder"),
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &staging,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_bytes_per_row),
                rows_per_image: Some(height),
            },
        },
        texture.size(),
    );
    context.queue.submit([encoder.finish()]);
    read_buffer(context, &staging)
}

/// The first `words` u32 of a `COPY_SRC` buffer (counters a pass wrote), copied to a staging
/// buffer after all submitted work.
pub(crate) fn read_words(
    context: &GpuContext,
    buffer: &wgpu::Buffer,
    words: usize,
) -> Result<Vec<u32>, ReadbackError> {
    let size = (words as u64 * 4).max(4);
    let staging = context.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("counter staging"),
        size,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = context
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("counter readback"),
        });
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, size);
    context.queue.submit([encoder.finish()]);
    let bytes = read_buffer(context, &staging)?;
    Ok(bytemuck::cast_slice::<u8, u32>(&bytes)[..words].to_vec())
}

/// Maps a `MAP_READ` buffer after all submitted work and returns its bytes.
pub(crate) fn read_buffer(
    context: &GpuContext,
    buffer: &wgpu::Buffer,
) -> Result<Vec<u8>, ReadbackError> {
    let slice = buffer.slice(..);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        // The receiver outlives the poll below; a send error cannot happen.
        let _ = sender.send(result);
    });
    context
        .device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|err| ReadbackError::Map(err.to_string()))?;
    receiver
        .recv()
        .map_err(|err| ReadbackError::Map(err.to_string()))?
        .map_err(|err| ReadbackError::Map(err.to_string()))?;
    let bytes = slice
        .get_mapped_range()
        .map_err(|err| ReadbackError::Map(err.to_string()))?
        .to_vec();
    buffer.unmap();
    Ok(bytes)
}

/// The size-dependent targets of a frame: the radiance target, the G-buffer of the depth
/// pre-pass (P and its distance along the primary ray; the viewer-facing normal and the
/// material) and the depth-stencil buffer, with the views and the bind group the passes read
/// them through.
pub(crate) struct FrameTargets {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// The radiance target.
    pub hdr: HdrTarget,
    /// G-buffer 0: P (xyz) and its distance (w, −1 for background pixels).
    pub gbuffer_position: wgpu::TextureView,
    /// G-buffer 1: the viewer-facing geometric normal (xyz) and the material (w).
    pub gbuffer_normal: wgpu::TextureView,
    /// Depth and stencil, for attachments.
    pub depth_view: wgpu::TextureView,
    /// The depth aspect alone, sampled by the exact mode's append pass.
    pub depth_only_view: wgpu::TextureView,
    /// The stencil aspect alone, read by the exact mode's resolve pass.
    pub stencil_view: wgpu::TextureView,
    /// Both G-buffer textures, for the passes after the pre-pass.
    pub gbuffer_group: wgpu::BindGroup,
    /// The G-buffer and depth-stencil textures the views are of.
    _textures: [wgpu::Texture; 3],
}

impl FrameTargets {
    /// Targets of `width` × `height` with a radiance target of `hdr_format` and a
    /// depth-stencil buffer of `depth_format`, bound through `gbuffer_layout`.
    pub(crate) fn new(
        context: &GpuContext,
        width: u32,
        height: u32,
        hdr_format: HdrFormat,
        depth_format: wgpu::TextureFormat,
        gbuffer_layout: &wgpu::BindGroupLayout,
    ) -> FrameTargets {
        let device = &context.device;
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC;
        let texture = |label: &str, format: wgpu::TextureFormat| {
            texture_2d(device, label, width, height, format, usage)
        };
        let position = texture(
            "gbuffer position+distance",
            wgpu::TextureFormat::Rgba32Float,
        );
        let normal = texture("gbuffer normal+material", wgpu::TextureFormat::Rgba32Float);
        let depth_stencil = texture("depth-stencil", depth_format);
        let aspect_view = |label: &str, aspect: wgpu::TextureAspect| {
            depth_stencil.create_view(&wgpu::TextureViewDescriptor {
                label: Some(label),
                aspect,
                ..Default::default()
            })
        };
        let gbuffer_position = position.create_view(&Default::default());
        let gbuffer_normal = normal.create_view(&Default::default());
        let gbuffer_group = bind_group(
            device,
            "gbuffer bind group",
            gbuffer_layout,
            &[
                (0, wgpu::BindingResource::TextureView(&gbuffer_position)),
                (1, wgpu::BindingResource::TextureView(&gbuffer_normal)),
            ],
        );
        FrameTargets {
            width,
            height,
            hdr: HdrTarget::new(context, width, height, hdr_format),
            gbuffer_position,
            gbuffer_normal,
            depth_view: depth_stencil.create_view(&Default::default()),
            depth_only_view: aspect_view("depth-only view", wgpu::TextureAspect::DepthOnly),
            stencil_view: aspect_view("stencil view", wgpu::TextureAspect::StencilOnly),
            gbuffer_group,
            _textures: [position, normal, depth_stencil],
        }
    }
}
