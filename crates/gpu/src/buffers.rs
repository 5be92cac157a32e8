//! Frame data buffers that live across frames.
//!
//! A [`StreamBuffer`] keeps one GPU buffer and rewrites it each frame with `Queue::write_buffer`
//! (ordered by wgpu before the next submission, after the submissions that read the previous
//! contents). It grows to the next power of two when a frame needs more room and never
//! shrinks, so an animated scene allocates during its first frames and then not at all. Draw
//! calls use the frame's own element counts, so the unused tail is never read; storage
//! buffers are read only up to the counts in the frame uniform.
//!
//! The renderer's `FrameBuffers` holds the frame uniform, the media, lights and materials,
//! the per-light uniforms, the drawn triangles and each light's stage-2 vertex streams.

use crate::GpuContext;
use crate::frame_data::{FrameGeometry, FrameUniform, LightUniform};

/// One reusable buffer of a fixed usage.
#[derive(Debug)]
pub struct StreamBuffer {
    label: &'static str,
    usage: wgpu::BufferUsages,
    buffer: Option<wgpu::Buffer>,
    /// Bytes written by the last [`StreamBuffer::write`].
    len: u64,
}

/// Smallest allocation, bytes: a binding must not be empty, and small buffers are cheap.
const MIN_SIZE: u64 = 256;

impl StreamBuffer {
    /// An empty buffer that will be created with `usage` (plus `COPY_DST`) on first write.
    pub fn new(label: &'static str, usage: wgpu::BufferUsages) -> StreamBuffer {
        StreamBuffer {
            label,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            buffer: None,
            len: 0,
        }
    }

    /// Replaces the contents with `bytes` (a multiple of 4 bytes long, as every GPU twin
    /// struct is), growing the buffer when needed. Returns whether it was (re)allocated.
    pub fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) -> bool {
        let need = (bytes.len() as u64).max(MIN_SIZE);
        let grow = self.buffer.as_ref().is_none_or(|b| b.size() < need);
        if grow {
            self.buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: need.next_power_of_two(),
                usage: self.usage,
                mapped_at_creation: false,
            }));
        }
        if !bytes.is_empty() {
            let buffer = self.buffer.as_ref().expect("allocated above");
            queue.write_buffer(buffer, 0, bytes);
        }
        self.len = bytes.len() as u64;
        grow
    }

    /// The buffer (after a first [`StreamBuffer::write`]).
    pub fn buffer(&self) -> &wgpu::Buffer {
        self.buffer
            .as_ref()
            .expect("StreamBuffer::write runs before the buffer is used")
    }

    /// The buffer when the last write was not empty (for vertex buffers: nothing to draw
    /// otherwise).
    pub fn non_empty(&self) -> Option<&wgpu::Buffer> {
        self.buffer.as_ref().filter(|_| self.len > 0)
    }

    /// Allocated size in bytes (0 before the first write).
    pub fn capacity(&self) -> u64 {
        self.buffer.as_ref().map_or(0, |b| b.size())
    }
}

/// A light's vertex streams of stage 2, kept across frames.
pub(crate) struct LightBuffers {
    /// Shadow-volume sides and front caps (z-fail, with the depth test).
    pub volume: StreamBuffer,
    /// Shadow-volume back caps at infinity.
    pub dark_caps: StreamBuffer,
    /// Flip surfaces (exact and paper mode).
    pub flips: StreamBuffer,
    /// Indices of the flip surfaces' vertices in the paper's order (paper mode).
    pub paper: StreamBuffer,
}

impl LightBuffers {
    fn new() -> LightBuffers {
        let vertex = wgpu::BufferUsages::VERTEX;
        LightBuffers {
            volume: StreamBuffer::new("shadow volume", vertex),
            dark_caps: StreamBuffer::new("dark caps", vertex),
            flips: StreamBuffer::new("flip surfaces", vertex),
            paper: StreamBuffer::new("paper order", wgpu::BufferUsages::INDEX),
        }
    }
}

/// Bytes between two lights' [`LightUniform`]s in the per-light uniform buffer: the dynamic
/// offset alignment that every device allows.
pub(crate) const LIGHT_STRIDE: usize = 256;

/// The frame data buffers of the renderer, kept across frames.
pub(crate) struct FrameBuffers {
    frame: StreamBuffer,
    media: StreamBuffer,
    lights: StreamBuffer,
    materials: StreamBuffer,
    light_params: StreamBuffer,
    /// The drawn triangles.
    pub objects: StreamBuffer,
    /// The [`FrameGeometry::objects_generation`] whose triangles `objects` holds.
    objects_generation: Option<u64>,
    /// Per light, its stage-2 streams.
    pub per_light: Vec<LightBuffers>,
}

impl FrameBuffers {
    /// Buffers not yet allocated.
    pub(crate) fn new() -> FrameBuffers {
        let storage = wgpu::BufferUsages::STORAGE;
        FrameBuffers {
            frame: StreamBuffer::new("frame uniform", wgpu::BufferUsages::UNIFORM),
            media: StreamBuffer::new("media", storage),
            lights: StreamBuffer::new("lights", storage),
            materials: StreamBuffer::new("materials", storage),
            light_params: StreamBuffer::new("per-light uniforms", wgpu::BufferUsages::UNIFORM),
            objects: StreamBuffer::new("object vertices", wgpu::BufferUsages::VERTEX),
            objects_generation: None,
            per_light: Vec::new(),
        }
    }

    /// Writes the frame's data, growing buffers where needed.
    pub(crate) fn upload(
        &mut self,
        context: &GpuContext,
        g: &FrameGeometry,
        frame_uniform: &FrameUniform,
    ) {
        let (device, queue) = (&context.device, &context.queue);
        self.frame
            .write(device, queue, bytemuck::bytes_of(frame_uniform));
        self.media
            .write(device, queue, bytemuck::cast_slice(&g.media));
        self.lights
            .write(device, queue, bytemuck::cast_slice(&g.lights));
        self.materials
            .write(device, queue, bytemuck::cast_slice(&g.materials));
        let light_count = g.lights.len().max(1);
        let mut light_bytes = vec![0u8; LIGHT_STRIDE * light_count];
        for (i, bytes) in light_bytes.chunks_exact_mut(LIGHT_STRIDE).enumerate() {
            let u = LightUniform {
                index: i as u32,
                _pad: [0; 3],
            };
            bytes[..16].copy_from_slice(bytemuck::bytes_of(&u));
        }
        self.light_params.write(device, queue, &light_bytes);
        // Drawn triangles only when they changed (static scenes, or only lights moving).
        if self.objects_generation != Some(g.objects_generation) {
            self.objects
                .write(device, queue, bytemuck::cast_slice(&g.objects));
            self.objects_generation = Some(g.objects_generation);
        }
        while self.per_light.len() < g.per_light.len() {
            self.per_light.push(LightBuffers::new());
        }
        for (l, b) in g.per_light.iter().zip(&mut self.per_light) {
            b.volume
                .write(device, queue, bytemuck::cast_slice(&l.volume));
            b.dark_caps
                .write(device, queue, bytemuck::cast_slice(&l.dark_caps));
            b.flips.write(device, queue, bytemuck::cast_slice(&l.flips));
            b.paper.write(device, queue, bytemuck::cast_slice(&l.paper));
        }
    }

    /// The world bind group (frame uniform, media, lights, materials, and the per-light
    /// uniform at a dynamic offset of [`LIGHT_STRIDE`] × light) of the uploaded frame.
    pub(crate) fn world_group(
        &self,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
    ) -> wgpu::BindGroup {
        let per_light = wgpu::BufferBinding {
            buffer: self.light_params.buffer(),
            offset: 0,
            size: wgpu::BufferSize::new(std::mem::size_of::<LightUniform>() as u64),
        };
        crate::pipeline::bind_group(
            device,
            "world bind group",
            layout,
            &[
                (0, self.frame.buffer().as_entire_binding()),
                (1, self.media.buffer().as_entire_binding()),
                (2, self.lights.buffer().as_entire_binding()),
                (3, self.materials.buffer().as_entire_binding()),
                (4, wgpu::BindingResource::Buffer(per_light)),
            ],
        )
    }
}

/// The dynamic offset of light `index`'s uniform in the world bind group.
pub(crate) fn light_offset(index: usize) -> [u32; 1] {
    [(LIGHT_STRIDE * index) as u32]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grows_to_powers_of_two_and_is_reused_when_it_fits() {
        let Some(context) = crate::test_context() else {
            return;
        };
        let (device, queue) = (&context.device, &context.queue);
        let mut b = StreamBuffer::new("test", wgpu::BufferUsages::VERTEX);
        assert!(b.write(device, queue, &[0u8; 16]));
        assert_eq!(b.capacity(), MIN_SIZE);
        assert!(!b.write(device, queue, &[1u8; 200]), "fits: no new buffer");
        assert!(b.write(device, queue, &[2u8; 1000]));
        assert_eq!(b.capacity(), 1024);
        assert!(!b.write(device, queue, &[]), "empty writes keep the buffer");
        assert!(b.non_empty().is_none());
        assert!(!b.write(device, queue, &[3u8; 1024]));
        assert!(b.non_empty().is_some());
    }
}
