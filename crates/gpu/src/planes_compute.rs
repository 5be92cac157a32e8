//! Stage 5 in compute ([`crate::ShadowMode::Compute`]): the analytic CPU renderer's method on
//! the GPU, after the raster depth pre-pass. `planes_compute.wgsl` holds the passes:
//!
//! 1. **bin** (four dispatches): each 16 × 16 screen tile finds its farthest visible point;
//!    every flip surface (shadow plane, or front cap of an undrawn caster) is clipped to the
//!    view frustum, projected, and counted into the tiles its footprint (grown by a margin)
//!    may cover, one row of tiles at a time, except the tiles whose farthest visible point is
//!    nearer than the surface's plane (depth-range culling: no ray of such a tile crosses the
//!    surface in front of its visible point, so the images do not change); a one-workgroup
//!    scan turns the counts into list offsets; the same walk then writes the lists. Work:
//!    O(rows + tiles covered) per surface.
//! 2. **shade** (one dispatch, a workgroup per tile, so that its threads read one list): per
//!    light, each pixel intersects its primary ray with its tile's surfaces exactly, keeps the
//!    crossings in front of its visible point P (at most 64; more are counted), sorts them and
//!    walks the count from the camera's exact count (CPU, once per light) to P, collecting the
//!    lit intervals; Γ is integrated over each lit interval directly (one evaluation per lit
//!    interval, none in shadow). The count at P decides the surface shadow, so there are no
//!    stencil volumes. The pass adds the ambient fog and writes each pixel once (one dispatch
//!    for all lights).
//!
//! Per pixel and light the work is (surfaces in its tile) crossing tests plus (lit intervals)
//! Γ evaluations; [`crate::WorkCounters`] reports both.
//!
//! It uses only what WebGPU allows by default: 7 storage buffers per stage (of 8), 1 KiB of
//! workgroup memory (the scan's; the tile-depth pass uses 4 bytes), 256 invocations per workgroup, a write-only storage texture
//! of the radiance format, no float atomics, no timestamp queries needed.
//!
//! (A first version loaded each tile's surfaces into workgroup memory in batches of 128 behind
//! barriers; on lavapipe that made the shading pass 1.7× slower, 2485 against 1490 ms for
//! sphere-spot at 256 × 192, so the threads read the list from the storage buffer, where a
//! GPU's caches serve the whole workgroup the same entries.)

use crate::GpuContext;
use crate::buffers::StreamBuffer;
use crate::frame_data::{FrameGeometry, SurfaceGpu};
use crate::pipeline::{
    compute_pipeline, entry, pipeline_layout, shader, storage, storage_texture, uniform,
};
use crate::target::HdrFormat;

pub use crate::border::TILE;
/// Words of counters before the per-pixel work records.
const WORK_HEADER: u64 = crate::border::WORK_HEADER as u64;
/// Words per pixel in the work buffer: surfaces tested, crossings, Γ evaluations.
const WORK_PER_PIXEL: u64 = crate::border::WORK_PER_PIXEL as u64;
/// Margin of the binning, pixels: covers the f32 rounding of the projected corners (about
/// 10⁻³ pixel at 2k pixels) with room to spare; the footprint is conservative by this much.
const MARGIN_PX: f32 = 2.0;
/// Guard band of the frustum clip, pixels beyond each image edge (more than the margin, so a
/// clipped polygon's edge never pulls a tile inside the image).
const GUARD_PX: f32 = 4.0;

/// Rust twin of `ComputeParams` in `planes_compute.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ComputeParams {
    /// Tiles across, tiles down, tiles per light, flip surfaces (all lights).
    pub tiles: [u32; 4],
    /// Tile-list capacity (entries), per-pixel work wanted (0/1), lights, 0.
    pub lists: [u32; 4],
    /// Clip half-slopes with the guard band (x, y), without (z, w).
    pub clip: [f32; 4],
    /// Binning margin, pixels (x).
    pub margin: [f32; 4],
}

/// The counters the compute passes leave (`work` header) and, when asked, per pixel.
#[derive(Clone, Debug, Default)]
pub(crate) struct ComputeCounters {
    /// Tile–surface pairs listed by the binning.
    pub pairs: u32,
    /// Pairs that did not fit the tile lists (the frame is then redrawn with room).
    pub dropped: u32,
    /// Pixel-light walks with more crossings than the 64 kept.
    pub overflowed: u32,
    /// Pixel-light walks whose count went below 0, the arithmetic to blame.
    pub negative: u32,
    /// Pixel-light walks whose count went below 0 at the shadow plane of a caster edge that
    /// the ray grazes (the raster's coverage decided the visible point).
    pub raster_edge: u32,
    /// Per pixel (row-major): surfaces tested, crossings in front of P, Γ evaluations.
    pub per_pixel: Option<Vec<[u32; 3]>>,
}

/// The complete WGSL of the compute-mode module for radiance targets of `format`.
pub fn compute_wgsl(format: HdrFormat) -> String {
    let mut s = crate::scene_pass::scene_wgsl();
    s.push('\n');
    let name = match format {
        HdrFormat::Rgba16Float => "rgba16float",
        HdrFormat::Rgba32Float => "rgba32float",
    };
    s.push_str(&include_str!("planes_compute.wgsl").replace("RADIANCE_FORMAT", name));
    s
}

/// The compute mode's pipelines and buffers (kept across frames; they grow, never shrink).
pub(crate) struct ComputePass {
    layout: wgpu::BindGroupLayout,
    tile_depth: wgpu::ComputePipeline,
    bin_count: wgpu::ComputePipeline,
    scan: wgpu::ComputePipeline,
    bin_fill: wgpu::ComputePipeline,
    shade: wgpu::ComputePipeline,
    params: StreamBuffer,
    surfaces: StreamBuffer,
    /// The frame's surfaces of all lights, refilled each frame.
    staging: Vec<SurfaceGpu>,
    bins: Option<wgpu::Buffer>,
    entries: Option<wgpu::Buffer>,
    work: Option<wgpu::Buffer>,
    /// Tile-list capacity, entries.
    capacity: u32,
    /// What the last encoded frame wrote to `work`, words.
    work_words: u64,
}

/// The names of the resources a compute-mode frame binds, for the test that it uses no
/// stencil and no per-pixel lists.
pub(crate) const RESOURCES: [&str; 6] = [
    "compute params",
    "compute surfaces",
    "tile bins",
    "tile lists",
    "work counters",
    "radiance (storage)",
];

impl ComputePass {
    /// Compiles the compute passes for radiance targets of `format`, reading the world and
    /// G-buffer bind groups of the scene passes.
    pub fn new(
        context: &GpuContext,
        world_layout: &wgpu::BindGroupLayout,
        gbuffer_layout: &wgpu::BindGroupLayout,
        format: HdrFormat,
    ) -> ComputePass {
        let device = &context.device;
        let compute = wgpu::ShaderStages::COMPUTE;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("compute mode bind group layout"),
            entries: &[
                entry(0, compute, uniform(false)),
                entry(1, compute, storage(true)),
                entry(2, compute, storage(false)),
                entry(3, compute, storage(false)),
                entry(4, compute, storage(false)),
                entry(5, compute, storage_texture(format.texture_format())),
            ],
        });
        let module = shader(
            device,
            "compute mode (planes_compute.wgsl)",
            compute_wgsl(format),
        );
        let pass_layout = pipeline_layout(
            device,
            "compute mode",
            &[world_layout, gbuffer_layout, &layout],
        );
        let make = |entry_point: &str| compute_pipeline(device, &pass_layout, &module, entry_point);
        ComputePass {
            tile_depth: make("cs_tile_depth"),
            bin_count: make("cs_bin_count"),
            scan: make("cs_scan"),
            bin_fill: make("cs_bin_fill"),
            shade: make("cs_shade"),
            layout,
            params: StreamBuffer::new(RESOURCES[0], wgpu::BufferUsages::UNIFORM),
            surfaces: StreamBuffer::new(RESOURCES[1], wgpu::BufferUsages::STORAGE),
            staging: Vec::new(),
            bins: None,
            entries: None,
            work: None,
            capacity: 0,
            work_words: WORK_HEADER,
        }
    }

    /// Records the compute passes of a frame into `encoder` (after the depth pre-pass has
    /// filled the G-buffer): binning, then shading into `radiance`. `timed` hands out the
    /// timestamp writes of a pass (stage 5) when the device has them.
    #[allow(clippy::too_many_arguments)]
    pub fn encode<'t>(
        &mut self,
        context: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        mut timed: impl FnMut(&'static str) -> Option<wgpu::ComputePassTimestampWrites<'t>>,
        world_group: &wgpu::BindGroup,
        gbuffer_group: &wgpu::BindGroup,
        radiance: &wgpu::TextureView,
        g: &FrameGeometry,
        collect_work: bool,
    ) {
        let (device, queue) = (&context.device, &context.queue);
        let width = g.frame.up[3] as u32;
        let height = g.frame.forward[3] as u32;
        let tiles_x = width.div_ceil(TILE);
        let tiles_y = height.div_ceil(TILE);
        let lights = g.per_light.len() as u32;
        let slots = u64::from(tiles_x * tiles_y) * u64::from(lights.max(1));
        self.staging.clear();
        for l in &g.per_light {
            self.staging.extend_from_slice(&l.surfaces);
        }
        let surface_count = self.staging.len() as u32;
        let limit = device.limits().max_storage_buffer_binding_size / 4;
        if self.capacity == 0 {
            self.capacity = (slots * 8).clamp(1024, limit) as u32;
        }
        let tan = g.frame.camera[3];
        let aspect = g.frame.right[3];
        let (sx, sy) = (tan * aspect, tan);
        let params = ComputeParams {
            tiles: [tiles_x, tiles_y, tiles_x * tiles_y, surface_count],
            lists: [self.capacity, u32::from(collect_work), lights, 0],
            clip: [
                sx * (1.0 + 2.0 * GUARD_PX / width as f32),
                sy * (1.0 + 2.0 * GUARD_PX / height as f32),
                sx,
                sy,
            ],
            margin: [MARGIN_PX, 0.0, 0.0, 0.0],
        };
        self.params
            .write(device, queue, bytemuck::bytes_of(&params));
        self.surfaces
            .write(device, queue, bytemuck::cast_slice(&self.staging));
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        // Counts, offsets and the total, then each tile's farthest visible distance.
        let bins_size = (2 * slots + 1 + u64::from(tiles_x * tiles_y)) * 4;
        ensure(device, &mut self.bins, RESOURCES[2], bins_size, storage);
        ensure(
            device,
            &mut self.entries,
            RESOURCES[3],
            u64::from(self.capacity) * 4,
            storage,
        );
        self.work_words = if collect_work {
            WORK_HEADER + WORK_PER_PIXEL * u64::from(width) * u64::from(height)
        } else {
            WORK_HEADER
        };
        ensure(
            device,
            &mut self.work,
            RESOURCES[4],
            self.work_words * 4,
            storage | wgpu::BufferUsages::COPY_SRC,
        );
        let (bins, entries, work) = (
            self.bins.as_ref().expect("ensured"),
            self.entries.as_ref().expect("ensured"),
            self.work.as_ref().expect("ensured"),
        );
        encoder.clear_buffer(bins, 0, Some(slots * 4));
        // (The tile distances are written whole by cs_tile_depth.)
        encoder.clear_buffer(work, 0, Some(WORK_HEADER * 4));
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("compute mode bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.params.buffer().as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: self.surfaces.buffer().as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: bins.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: entries.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: work.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::TextureView(radiance),
                },
            ],
        });
        let groups = [world_group, gbuffer_group, &group];
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("compute: bin flip surfaces"),
                timestamp_writes: timed("compute: bin"),
            });
            for (i, g) in groups.iter().enumerate() {
                pass.set_bind_group(i as u32, *g, if i == 0 { &[0] } else { &[] });
            }
            let surface_groups = surface_count.div_ceil(crate::border::BIN_GROUP);
            pass.set_pipeline(&self.tile_depth);
            pass.dispatch_workgroups(tiles_x, tiles_y, 1);
            if surface_groups > 0 {
                pass.set_pipeline(&self.bin_count);
                pass.dispatch_workgroups(surface_groups, 1, 1);
            }
            pass.set_pipeline(&self.scan);
            pass.dispatch_workgroups(1, 1, 1);
            if surface_groups > 0 {
                pass.set_pipeline(&self.bin_fill);
                pass.dispatch_workgroups(surface_groups, 1, 1);
            }
        }
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("compute: shade"),
                timestamp_writes: timed("compute: shade"),
            });
            for (i, g) in groups.iter().enumerate() {
                pass.set_bind_group(i as u32, *g, if i == 0 { &[0] } else { &[] });
            }
            pass.set_pipeline(&self.shade);
            pass.dispatch_workgroups(tiles_x, tiles_y, 1);
        }
    }

    /// Reads the counters of the last encoded frame (after its submission) and, when pairs
    /// were dropped, grows the tile lists so that the next frame holds them.
    pub fn read_counters(
        &mut self,
        context: &GpuContext,
        width: u32,
        height: u32,
    ) -> Result<ComputeCounters, crate::target::ReadbackError> {
        let Some(work) = &self.work else {
            return Ok(ComputeCounters::default());
        };
        let v = crate::target::read_words(context, work, self.work_words as usize)?;
        let pixels = width as usize * height as usize;
        let per_pixel = (self.work_words > WORK_HEADER).then(|| {
            v[WORK_HEADER as usize..WORK_HEADER as usize + WORK_PER_PIXEL as usize * pixels]
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect()
        });
        let counters = ComputeCounters {
            pairs: v[0],
            dropped: v[1],
            overflowed: v[2],
            negative: v[3],
            raster_edge: v[4],
            per_pixel,
        };
        if counters.dropped > 0 {
            let limit = context.device.limits().max_storage_buffer_binding_size / 4;
            self.capacity = (u64::from(counters.pairs).next_power_of_two()).min(limit) as u32;
        }
        Ok(counters)
    }

    /// Whether the tile lists can grow (they are below the device's largest binding).
    pub fn can_grow(&self, context: &GpuContext) -> bool {
        u64::from(self.capacity) < context.device.limits().max_storage_buffer_binding_size / 4
    }
}

/// (Re)creates `buffer` when it is missing or smaller than `size` bytes (grown to a power of
/// two).
fn ensure(
    device: &wgpu::Device,
    buffer: &mut Option<wgpu::Buffer>,
    label: &'static str,
    size: u64,
    usage: wgpu::BufferUsages,
) {
    let size = size.max(16);
    if buffer.as_ref().is_none_or(|b| b.size() < size) {
        *buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: size.next_power_of_two(),
            usage,
            mapped_at_creation: false,
        }));
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn compute_module_validates_for_both_radiance_formats() {
        use wgpu::naga;
        for format in [super::HdrFormat::Rgba16Float, super::HdrFormat::Rgba32Float] {
            let source = super::compute_wgsl(format);
            let module = naga::front::wgsl::parse_str(&source).expect("WGSL parses");
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::empty(),
            )
            .validate(&module)
            .expect("the compute module validates with no extra capability");
        }
    }
}
