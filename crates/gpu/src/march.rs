//! Stage 5 as the engines do it ([`crate::ShadowMode::March`]): a shadow map per light and a ray
//! march with one shadow-map lookup per step, in compute, after the raster depth pre-pass. It is
//! the baseline the exact modes are measured against (`bench --compare`), written to the
//! engines' standard rather than as a strawman, with the other modes' radiometric model
//! (`march.wgsl` says what each step adds):
//!
//! 1. **shadow maps**: the casters' world triangles (drawn or not, as for the shadow planes)
//!    drawn depth-only into one `Depth32Float` array: six 90° faces for a point light (a cube
//!    map, faces chosen by the major axis), one perspective map for a spot whose cone fits in
//!    150°, one orthographic map over the casters' bounds for a directional light. Reversed
//!    depth with the far plane at infinity; the side is [`MarchOptions::map_size`]. Each layer
//!    draws only the chunks of [`CHUNK_TRIANGLES`] caster triangles whose bounds reach into
//!    its frustum, as engines cull per cube face.
//! 2. **march** (one dispatch, a thread per pixel): per light, [`MarchOptions::steps`]
//!    jittered, stratified steps over the view ray's media pieces (equal angles from a point or
//!    spot light, equal steps of view transmittance for the sun), each with one shadow-map tap
//!    or a 2 × 2 PCF tap ([`MarchOptions::pcf`]); surfaces take the map's visibility at P
//!    (normal offset 1.5 texels). No temporal accumulation.
//!
//! Per pixel and light the work is `steps` samples (one shadow-map tap each, plus the light
//! path's optical depth) and one surface tap: counted, not timed, that is the cost model. With
//! [`crate::RenderOptions::work`] the march counts, per pixel, the samples it took and the
//! shadow-map lookups it made (each one tap, or one 2 × 2 PCF tap), and the frame reports the
//! shadow-map layers it drew and the caster triangles drawn into them.
//! The spot's cone, which the other modes draw as a caster, bounds the emission instead.

use crate::GpuContext;
use crate::buffers::StreamBuffer;
use crate::pipeline::{
    compute_pipeline, entry, pipeline_layout, shader, storage, storage_texture, texture, uniform,
};
use crate::target::HdrFormat;
use glam::{DMat4, DVec3};

/// The march mode's settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MarchOptions {
    /// Steps per light along each view ray (1 ..= [`MAX_STEPS`]). Default 64, Bevy's.
    pub steps: u32,
    /// Side of each shadow map in texels (16 ..= the device's largest texture). Default 1024.
    pub map_size: u32,
    /// A 2 × 2 bilinear PCF tap per lookup (true, default) or one nearest tap.
    pub pcf: bool,
}

impl Default for MarchOptions {
    fn default() -> Self {
        MarchOptions {
            steps: 64,
            map_size: 1024,
            pcf: true,
        }
    }
}

/// Most steps per light the march takes.
pub const MAX_STEPS: u32 = 4096;
/// Smallest shadow-map side.
pub const MIN_MAP_SIZE: u32 = 16;

/// What is wrong with a [`MarchOptions`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MarchOptionsError {
    /// `steps` outside 1 ..= MAX_STEPS.
    #[error("march steps {0}: must be between 1 and {MAX_STEPS}")]
    Steps(u32),
    /// `map_size` outside MIN_MAP_SIZE ..= the device's largest 2D texture.
    #[error("shadow-map size {size}: must be between {MIN_MAP_SIZE} and {max} texels")]
    MapSize {
        /// The size asked for.
        size: u32,
        /// The device's largest 2D texture side.
        max: u32,
    },
    /// Shadow maps beyond [`MAX_MAP_BYTES`].
    #[error(
        "the frame's {layers} shadow maps need {bytes} bytes, more than the {} allowed: use a \
         smaller --shadow-map-size",
        MAX_MAP_BYTES
    )]
    Memory {
        /// Bytes needed.
        bytes: u64,
        /// Layers needed.
        layers: u32,
    },
    /// More shadow-map layers than the device's largest texture array.
    #[error(
        "the frame's lights need {layers} shadow-map layers (6 per point light), more than \
         the device's max_texture_array_layers ({max})"
    )]
    Layers {
        /// Layers needed.
        layers: u32,
        /// The device's limit.
        max: u32,
    },
}

impl MarchOptions {
    /// Checks the options against `limits`.
    pub fn check(&self, limits: &wgpu::Limits) -> Result<(), MarchOptionsError> {
        if self.steps == 0 || self.steps > MAX_STEPS {
            return Err(MarchOptionsError::Steps(self.steps));
        }
        let max = limits.max_texture_dimension_2d;
        if self.map_size < MIN_MAP_SIZE || self.map_size > max {
            return Err(MarchOptionsError::MapSize {
                size: self.map_size,
                max,
            });
        }
        Ok(())
    }
}

/// Rust twin of `MarchParams` in `march.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MarchParams {
    /// Steps per light, PCF (0/1), shadow-map side, per-pixel work counters wanted (0/1).
    pub steps: [u32; 4],
}

/// Rust twin of `MarchLight` in `march.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MarchLight {
    /// First layer, map kind (`MAP_CUBE`, `MAP_PERSPECTIVE`, `MAP_ORTHO`), 0, 0.
    pub info: [u32; 4],
    /// A texel's world size at unit distance (perspective) or everywhere (ortho), 0, 0, 0.
    pub texel: [f32; 4],
    /// A spot's cone (the caster the other modes draw): its frame's x axis (xyz) and rim
    /// radius ρ (w).
    pub cone_x: [f32; 4],
    /// The frame's y axis (xyz) and the rim's distance L from the light (w).
    pub cone_y: [f32; 4],
    /// Rim segments n (0 without a cone), how far the apex lies behind the light, 0, 0.
    pub cone: [f32; 4],
}

/// The spot cone of `light` as [`MarchLight`]'s fields (cone_x, cone_y, cone), zero without
/// one. The cone mesh ([`scene::Spot::cone_mesh`]) is a pyramid with its apex `eps` behind the
/// light and a regular n-gon rim of circumradius ρ at distance L in front of it; the other
/// modes light exactly the points that the segment from the light reaches without crossing
/// it (march.wgsl `march_emission`).
fn cone_fields(light: &scene::FrameLight) -> ([f32; 4], [f32; 4], [f32; 4]) {
    let Some(spot) = &light.spot else {
        return ([0.0; 4], [0.0; 4], [0.0; 4]);
    };
    let mesh = &spot.cone_mesh;
    if mesh.positions.len() < 4 || mesh.triangles.len() < 3 {
        return ([0.0; 4], [0.0; 4], [0.0; 4]);
    }
    let apex = mesh.positions[0].as_dvec3();
    let rim = mesh.positions[1].as_dvec3();
    let x = spot.world_from_cone.transform_vector3(DVec3::X).normalize();
    let y = spot.world_from_cone.transform_vector3(DVec3::Y).normalize();
    let rho = rim.truncate().length();
    (
        [x.x as f32, x.y as f32, x.z as f32, rho as f32],
        [y.x as f32, y.y as f32, y.z as f32, rim.z as f32],
        [mesh.triangles.len() as f32, -apex.z as f32, 0.0, 0.0],
    )
}

use crate::border::{MAP_CUBE, MAP_ORTHO, MAP_PERSPECTIVE};
/// Widest spot cone (full angle, degrees) drawn into one perspective map; wider ones get a
/// cube map (a perspective map's texels grow as 1/cos² toward its edges).
const MAX_SPOT_FOV_DEG: f64 = 150.0;
/// Stride of the per-layer uniforms (the dynamic-offset alignment wgpu guarantees).
const LAYER_STRIDE: u64 = 256;

/// The names of the resources a march-mode frame binds.
pub(crate) const RESOURCES: [&str; 7] = [
    "march params",
    "march lights",
    "march layers",
    "shadow maps",
    "shadow sampler",
    "radiance (storage)",
    "march work counters",
];

/// Per-pixel words of the march's work counters: samples, shadow-map lookups.
const WORK_PER_PIXEL: usize = 2;

/// The complete WGSL of the march module for radiance targets of `format`.
pub fn march_wgsl(format: HdrFormat) -> String {
    let mut s = crate::scene_pass::scene_wgsl();
    s.push('\n');
    let name = match format {
        HdrFormat::Rgba16Float => "rgba16float",
        HdrFormat::Rgba32Float => "rgba32float",
    };
    s.push_str(&include_str!("march.wgsl").replace("RADIANCE_FORMAT", name));
    s
}

/// The WGSL of the shadow-map pass.
pub fn shadow_wgsl() -> &'static str {
    include_str!("march_shadow.wgsl")
}

/// One light's shadow maps: its kind, first layer, and each layer's reversed-depth projection.
#[derive(Clone, Debug)]
pub(crate) struct LightMaps {
    pub kind: u32,
    pub clip_from_world: Vec<DMat4>,
    /// A texel's world size at unit distance (perspective) or everywhere (ortho).
    pub texel: f64,
}

/// The shadow maps of `light` over casters within `bounds` (min, max; None without casters),
/// `size` texels on a side.
pub(crate) fn light_maps(
    light: &scene::FrameLight,
    bounds: Option<(DVec3, DVec3)>,
    size: u32,
) -> LightMaps {
    let (lo, hi) = bounds.unwrap_or((DVec3::splat(-1.0), DVec3::splat(1.0)));
    let center = 0.5 * (lo + hi);
    let s = f64::from(size);
    // The casters' bounding ball, grown by 1% and 4 texels so that no corner triangle sits on
    // the orthographic map's edge or depth range.
    let radius = (0.5 * (hi - lo).length()).max(1e-3) * (1.01 + 4.0 / s);
    if let Some(t) = light.directional {
        let t = t.normalize();
        let eye = center - t * (2.0 * radius);
        let view = DMat4::look_to_rh(eye, t, any_up(t));
        // Reversed depth: near (the sun's side, depth 1) at distance radius, far (depth 0) at
        // 3 radius; nearer points clamp to 1 (lit), farther ones to 0 (shadowed by what lies
        // above them).
        let proj = DMat4::orthographic_rh(-radius, radius, -radius, radius, 3.0 * radius, radius);
        return LightMaps {
            kind: MAP_ORTHO,
            clip_from_world: vec![proj * view],
            texel: 2.0 * radius / s,
        };
    }
    let p = light.position;
    // Near plane: a fraction of the distance to the casters' bounds (or of their size when the
    // light is inside them); reversed infinite depth keeps f32 precision at every distance.
    let gap = (p - p.clamp(lo, hi)).length();
    let near = if gap > 0.0 {
        (0.5 * gap).max(1e-4 * radius)
    } else {
        1e-3 * radius
    };
    if let Some(spot) = &light.spot {
        // The cone mesh's rim corners (beyond the circular cone by 1/cos(π/n)), or the circle.
        let (x, y, cone) = cone_fields(light);
        let tan_cone = if y[3] > 0.0 {
            f64::from(x[3]) / f64::from(y[3])
        } else {
            spot.cos_half_angle.clamp(-1.0, 1.0).acos().tan()
        };
        let fov = 2.0 * tan_cone.atan();
        // Short of its rim the cone's lit region is the pyramid from its apex, behind the light,
        // which reaches outside this map's frustum: a caster that close gets the cube.
        let near_cone = f64::from(y[3]).hypot(f64::from(x[3])) + f64::from(cone[1]);
        if tan_cone > 0.0 && fov.to_degrees() <= MAX_SPOT_FOV_DEG && gap >= near_cone {
            // A few texels of margin around the cone.
            let half = tan_cone * (1.0 + 4.0 / s);
            let proj = DMat4::perspective_infinite_reverse_rh(2.0 * half.atan(), 1.0, near);
            let axis = spot.direction.normalize();
            let view = DMat4::look_to_rh(p, axis, any_up(axis));
            return LightMaps {
                kind: MAP_PERSPECTIVE,
                clip_from_world: vec![proj * view],
                texel: 2.0 * half / s,
            };
        }
    }
    // A cube: +X, −X, +Y, −Y, +Z, −Z (march.wgsl map_layer's order), each face 4 texels wider
    // than 90° so that PCF taps at the seams read drawn texels.
    let half = 1.0 + 4.0 / s;
    let proj = DMat4::perspective_infinite_reverse_rh(2.0 * half.atan(), 1.0, near);
    let faces = [
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Y,
        DVec3::NEG_Y,
        DVec3::Z,
        DVec3::NEG_Z,
    ];
    LightMaps {
        kind: MAP_CUBE,
        clip_from_world: faces
            .iter()
            .map(|&f| proj * DMat4::look_to_rh(p, f, any_up(f)))
            .collect(),
        texel: 2.0 * half / s,
    }
}

/// An up vector not parallel to `dir`.
fn any_up(dir: DVec3) -> DVec3 {
    if dir.y.abs() < 0.9 {
        DVec3::Y
    } else {
        DVec3::Z
    }
}

/// The casters as the shadow maps draw them: (id, placement version, world mesh) per object;
/// the mesh is held, so that a freed mesh's address cannot come back as another's.
type CasterKey = Vec<(scene::ObjectId, u64, std::sync::Arc<geometry::Mesh>)>;

/// Most triangles of one caster chunk, the unit a shadow-map layer draws or skips: small
/// enough that a cube face skips most of a large caster outside it, large enough that the
/// bounds tests (chunks × layers × 4 planes) cost nothing beside the drawing.
pub const CHUNK_TRIANGLES: usize = 256;

/// A run of caster triangles in the vertex buffer and its world bounds.
#[derive(Clone, Debug)]
struct CasterChunk {
    vertices: std::ops::Range<u32>,
    lo: DVec3,
    hi: DVec3,
}

impl CasterChunk {
    /// False only when the chunk's bounds lie wholly outside one of a layer's side planes
    /// (n·X + d ≥ 0 inside), so that none of its triangles can touch the layer: the box
    /// corner farthest along n is outside, by more than f64 rounding of the plane's terms.
    fn may_reach(&self, planes: &[glam::DVec4; 4]) -> bool {
        planes.iter().all(|p| {
            let n = p.truncate();
            let corner = DVec3::select(n.cmpge(DVec3::ZERO), self.hi, self.lo);
            let scale = n.abs().dot(corner.abs()) + p.w.abs();
            n.dot(corner) + p.w >= -1e-9 * scale
        })
    }
}

/// The four side planes of the clip volume of `clip` in world space, inside where
/// w ± x ≥ 0 and w ± y ≥ 0: the layer's pyramid (perspective) or slab (orthographic). The
/// depth range is not tested, so a chunk kept by them may still be clipped, never the reverse.
fn side_planes(clip: &DMat4) -> [glam::DVec4; 4] {
    let (x, y, w) = (clip.row(0), clip.row(1), clip.row(3));
    [w + x, w - x, w + y, w - y]
}

/// Most bytes of shadow maps a frame may hold (side² × 4 bytes × layers): beyond this, an
/// error instead of a device lost to memory.
pub const MAX_MAP_BYTES: u64 = 4 << 30;

/// The march mode's pipelines, shadow maps and buffers (kept across frames).
pub(crate) struct MarchPass {
    layout: wgpu::BindGroupLayout,
    march: wgpu::ComputePipeline,
    shadow: wgpu::RenderPipeline,
    shadow_group: Option<wgpu::BindGroup>,
    shadow_group_layout: wgpu::BindGroupLayout,
    pcf_sampler: wgpu::Sampler,
    tap_sampler: wgpu::Sampler,
    params: StreamBuffer,
    lights: StreamBuffer,
    layers: StreamBuffer,
    layer_uniforms: StreamBuffer,
    casters: StreamBuffer,
    /// The caster vertex buffer's chunks: runs of at most [`CHUNK_TRIANGLES`] triangles of one
    /// caster, in buffer order, each with its world bounds, which a layer draws only when
    /// they reach into its frustum.
    chunks: Vec<CasterChunk>,
    caster_key: Option<CasterKey>,
    caster_bounds: Option<(DVec3, DVec3)>,
    /// The per-pixel work counters and the image size they were made for.
    work: Option<(wgpu::Buffer, (u32, u32))>,
    /// What the counters' binding holds in frames that do not count.
    no_work: wgpu::Buffer,
    /// What the last frame's shadow maps drew.
    drawn: MapWork,
    /// The shadow-map array (side, layers) and a view per layer.
    maps: Option<(
        wgpu::Texture,
        u32,
        u32,
        wgpu::TextureView,
        Vec<wgpu::TextureView>,
    )>,
}

fn sampler(device: &wgpu::Device, label: &'static str, filter: wgpu::FilterMode) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some(label),
        address_mode_u: wgpu::AddressMode::ClampToEdge,
        address_mode_v: wgpu::AddressMode::ClampToEdge,
        address_mode_w: wgpu::AddressMode::ClampToEdge,
        mag_filter: filter,
        min_filter: filter,
        mipmap_filter: wgpu::MipmapFilterMode::Nearest,
        // Reversed depth: lit where the point's depth is at least the nearest caster's.
        compare: Some(wgpu::CompareFunction::GreaterEqual),
        ..Default::default()
    })
}

/// The shadow maps' depth format.
const MAP_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

impl MarchPass {
    /// Compiles the march passes for radiance targets of `format`, reading the world and
    /// G-buffer bind groups of the scene passes.
    pub fn new(
        context: &GpuContext,
        world_layout: &wgpu::BindGroupLayout,
        gbuffer_layout: &wgpu::BindGroupLayout,
        format: HdrFormat,
    ) -> MarchPass {
        let device = &context.device;
        let compute = wgpu::ShaderStages::COMPUTE;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("march mode bind group layout"),
            entries: &[
                entry(0, compute, uniform(false)),
                entry(1, compute, storage(true)),
                entry(2, compute, storage(true)),
                entry(
                    3,
                    compute,
                    texture(
                        wgpu::TextureSampleType::Depth,
                        wgpu::TextureViewDimension::D2Array,
                    ),
                ),
                entry(
                    4,
                    compute,
                    wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                ),
                entry(5, compute, storage_texture(format.texture_format())),
                entry(6, compute, storage(false)),
            ],
        });
        let module = shader(device, "march mode (march.wgsl)", march_wgsl(format));
        let pass_layout = pipeline_layout(
            device,
            "march mode",
            &[world_layout, gbuffer_layout, &layout],
        );
        let march = compute_pipeline(device, &pass_layout, &module, "cs_march");
        let shadow_group_layout =
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("shadow map layer"),
                entries: &[wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: true,
                        min_binding_size: wgpu::BufferSize::new(64),
                    },
                    count: None,
                }],
            });
        let shadow_module = shader(
            device,
            "march shadow maps (march_shadow.wgsl)",
            shadow_wgsl().to_string(),
        );
        let shadow_layout = pipeline_layout(device, "march shadow maps", &[&shadow_group_layout]);
        let shadow = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("march shadow maps"),
            layout: Some(&shadow_layout),
            vertex: wgpu::VertexState {
                module: &shadow_module,
                entry_point: Some("vs_shadow"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 16,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &[wgpu::VertexAttribute {
                        format: wgpu::VertexFormat::Float32x4,
                        offset: 0,
                        shader_location: 0,
                    }],
                })],
            },
            primitive: wgpu::PrimitiveState {
                // Both sides: open meshes cast from either side, as in the other modes.
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: MAP_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: Default::default(),
                // Reversed depth: the bias pushes casters away from the light (smaller depth),
                // against acne on slopes; the surface lookups' normal offset does the rest.
                bias: wgpu::DepthBiasState {
                    constant: 0,
                    slope_scale: -1.0,
                    clamp: 0.0,
                },
            }),
            multisample: Default::default(),
            fragment: None,
            multiview_mask: None,
            cache: None,
        });
        MarchPass {
            layout,
            march,
            shadow,
            shadow_group: None,
            shadow_group_layout,
            pcf_sampler: sampler(device, "shadow sampler (2x2 pcf)", wgpu::FilterMode::Linear),
            tap_sampler: sampler(
                device,
                "shadow sampler (one tap)",
                wgpu::FilterMode::Nearest,
            ),
            params: StreamBuffer::new(RESOURCES[0], wgpu::BufferUsages::UNIFORM),
            lights: StreamBuffer::new(RESOURCES[1], wgpu::BufferUsages::STORAGE),
            layers: StreamBuffer::new(RESOURCES[2], wgpu::BufferUsages::STORAGE),
            layer_uniforms: StreamBuffer::new("shadow layer uniforms", wgpu::BufferUsages::UNIFORM),
            casters: StreamBuffer::new("shadow casters", wgpu::BufferUsages::VERTEX),
            chunks: Vec::new(),
            caster_key: None,
            caster_bounds: None,
            maps: None,
            work: None,
            no_work: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(RESOURCES[6]),
                size: 16,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            }),
            drawn: MapWork::default(),
        }
    }

    /// Uploads the casters' world triangles when they changed since the last frame.
    fn update_casters(&mut self, context: &GpuContext, frame: &scene::Frame) {
        let casters = || frame.objects.iter().filter(|o| o.casts_shadow);
        let same = self.caster_key.as_ref().is_some_and(|k| {
            k.len() == casters().count()
                && k.iter().zip(casters()).all(|((id, version, mesh), o)| {
                    *id == o.id && *version == o.version && std::sync::Arc::ptr_eq(mesh, &o.mesh)
                })
        });
        if same {
            return;
        }
        let key: CasterKey = casters()
            .map(|o| (o.id, o.version, std::sync::Arc::clone(&o.mesh)))
            .collect();
        let mut vertices: Vec<[f32; 4]> = Vec::new();
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        self.chunks.clear();
        for o in casters() {
            for run in o.mesh.triangles.chunks(CHUNK_TRIANGLES) {
                let first = vertices.len() as u32;
                let mut chunk_lo = DVec3::splat(f64::INFINITY);
                let mut chunk_hi = DVec3::splat(f64::NEG_INFINITY);
                for &i in run.iter().flatten() {
                    let p = o.mesh.positions[i as usize];
                    chunk_lo = chunk_lo.min(p.as_dvec3());
                    chunk_hi = chunk_hi.max(p.as_dvec3());
                    vertices.push(p.extend(1.0).to_array());
                }
                lo = lo.min(chunk_lo);
                hi = hi.max(chunk_hi);
                self.chunks.push(CasterChunk {
                    vertices: first..vertices.len() as u32,
                    lo: chunk_lo,
                    hi: chunk_hi,
                });
            }
        }
        self.caster_bounds = (!vertices.is_empty()).then_some((lo, hi));
        self.casters.write(
            &context.device,
            &context.queue,
            bytemuck::cast_slice(&vertices),
        );
        self.caster_key = Some(key);
    }

    /// Records the frame's shadow maps (one render pass per layer) into `encoder`. `timed`
    /// hands out a pass's timestamp writes when the device has them.
    pub fn encode_maps<'t>(
        &mut self,
        context: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        mut timed: impl FnMut(&'static str) -> Option<wgpu::RenderPassTimestampWrites<'t>>,
        frame: &scene::Frame,
        options: &MarchOptions,
        work: bool,
    ) -> Result<(), MarchOptionsError> {
        let device = &context.device;
        options.check(&device.limits())?;
        self.update_casters(context, frame);
        let mut march_lights = Vec::with_capacity(frame.lights.len());
        let mut clips: Vec<DMat4> = Vec::new();
        for light in &frame.lights {
            let maps = light_maps(light, self.caster_bounds, options.map_size);
            let (cone_x, cone_y, cone) = cone_fields(light);
            march_lights.push(MarchLight {
                info: [clips.len() as u32, maps.kind, 0, 0],
                texel: [maps.texel as f32, 0.0, 0.0, 0.0],
                cone_x,
                cone_y,
                cone,
            });
            clips.extend(maps.clip_from_world);
        }
        // The layers' projections as the shaders read them.
        let mut layers: Vec<[[f32; 4]; 4]> = clips
            .iter()
            .map(|m| m.as_mat4().to_cols_array_2d())
            .collect();
        // Per layer, the runs of chunks that reach into its frustum (consecutive ones merged
        // into one draw).
        let draws: Vec<Vec<std::ops::Range<u32>>> = clips
            .iter()
            .map(|clip| {
                let planes = side_planes(clip);
                let mut runs: Vec<std::ops::Range<u32>> = Vec::new();
                for c in self.chunks.iter().filter(|c| c.may_reach(&planes)) {
                    match runs.last_mut() {
                        Some(last) if last.end == c.vertices.start => last.end = c.vertices.end,
                        _ => runs.push(c.vertices.clone()),
                    }
                }
                runs
            })
            .collect();
        self.drawn = MapWork {
            layers: layers.len() as u32,
            triangles: draws
                .iter()
                .flatten()
                .map(|r| u64::from(r.end - r.start) / 3)
                .sum(),
            texels: u64::from(options.map_size).pow(2) * layers.len() as u64,
        };
        let layer_count = (layers.len() as u32).max(1);
        let max = device.limits().max_texture_array_layers;
        if layer_count > max {
            return Err(MarchOptionsError::Layers {
                layers: layer_count,
                max,
            });
        }
        let bytes = u64::from(options.map_size).pow(2) * 4 * u64::from(layer_count);
        if bytes > MAX_MAP_BYTES {
            return Err(MarchOptionsError::Memory {
                bytes,
                layers: layer_count,
            });
        }
        if march_lights.is_empty() {
            march_lights.push(bytemuck::Zeroable::zeroed());
        }
        if layers.is_empty() {
            layers.push(glam::Mat4::IDENTITY.to_cols_array_2d());
        }
        let queue = &context.queue;
        self.params.write(
            device,
            queue,
            bytemuck::bytes_of(&MarchParams {
                steps: [
                    options.steps,
                    u32::from(options.pcf),
                    options.map_size,
                    u32::from(work),
                ],
            }),
        );
        self.lights
            .write(device, queue, bytemuck::cast_slice(&march_lights));
        self.layers
            .write(device, queue, bytemuck::cast_slice(&layers));
        let mut uniforms = vec![0u8; layers.len() * LAYER_STRIDE as usize];
        for (i, m) in layers.iter().enumerate() {
            let at = i * LAYER_STRIDE as usize;
            uniforms[at..at + 64].copy_from_slice(bytemuck::cast_slice(m));
        }
        if self.layer_uniforms.write(device, queue, &uniforms) || self.shadow_group.is_none() {
            self.shadow_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("shadow map layer"),
                layout: &self.shadow_group_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: self.layer_uniforms.buffer(),
                        offset: 0,
                        size: wgpu::BufferSize::new(64),
                    }),
                }],
            }));
        }
        let side = options.map_size;
        if self
            .maps
            .as_ref()
            .is_none_or(|m| m.1 != side || m.2 < layer_count)
        {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some(RESOURCES[3]),
                size: wgpu::Extent3d {
                    width: side,
                    height: side,
                    depth_or_array_layers: layer_count,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: MAP_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let array = texture.create_view(&wgpu::TextureViewDescriptor {
                label: Some("shadow maps (array)"),
                dimension: Some(wgpu::TextureViewDimension::D2Array),
                ..Default::default()
            });
            let per_layer = (0..layer_count)
                .map(|l| {
                    texture.create_view(&wgpu::TextureViewDescriptor {
                        label: Some("shadow map layer"),
                        dimension: Some(wgpu::TextureViewDimension::D2),
                        base_array_layer: l,
                        array_layer_count: Some(1),
                        ..Default::default()
                    })
                })
                .collect();
            self.maps = Some((texture, side, layer_count, array, per_layer));
        }
        let (_, _, _, _, views) = self.maps.as_ref().expect("made above");
        let group = self.shadow_group.as_ref().expect("made above");
        for (l, (view, runs)) in views.iter().zip(&draws).enumerate() {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("march: shadow map"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view,
                    depth_ops: Some(wgpu::Operations {
                        // Reversed depth: 0 is infinitely far, lit everywhere.
                        load: wgpu::LoadOp::Clear(0.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: timed("march: shadow map"),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if let (Some(buffer), false) = (self.casters.non_empty(), runs.is_empty()) {
                pass.set_pipeline(&self.shadow);
                pass.set_bind_group(0, group, &[(l as u64 * LAYER_STRIDE) as u32]);
                pass.set_vertex_buffer(0, buffer.slice(..));
                for run in runs {
                    pass.draw(run.clone(), 0..1);
                }
            }
        }
        Ok(())
    }

    /// Records the march (after [`MarchPass::encode_maps`] and the depth pre-pass) into
    /// `radiance`.
    #[allow(clippy::too_many_arguments)]
    pub fn encode_march<'t>(
        &mut self,
        context: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        timed: Option<wgpu::ComputePassTimestampWrites<'t>>,
        world_group: &wgpu::BindGroup,
        gbuffer_group: &wgpu::BindGroup,
        radiance: &wgpu::TextureView,
        width: u32,
        height: u32,
        pcf: bool,
        work: bool,
    ) {
        let counters = if work {
            let words = (WORK_PER_PIXEL * width as usize * height as usize) as u64;
            if self.work.as_ref().is_none_or(|w| w.1 != (width, height)) {
                let buffer = context.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(RESOURCES[6]),
                    size: 4 * words,
                    usage: wgpu::BufferUsages::STORAGE
                        | wgpu::BufferUsages::COPY_SRC
                        | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                });
                self.work = Some((buffer, (width, height)));
            }
            let buffer = &self.work.as_ref().expect("made above").0;
            encoder.clear_buffer(buffer, 0, None);
            buffer
        } else {
            &self.no_work
        };
        let (_, _, _, array, _) = self.maps.as_ref().expect("encode_maps ran first");
        let group = context
            .device
            .create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("march mode bind group"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: self.params.buffer().as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: self.lights.buffer().as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: self.layers.buffer().as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: wgpu::BindingResource::TextureView(array),
                    },
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: wgpu::BindingResource::Sampler(if pcf {
                            &self.pcf_sampler
                        } else {
                            &self.tap_sampler
                        }),
                    },
                    wgpu::BindGroupEntry {
                        binding: 5,
                        resource: wgpu::BindingResource::TextureView(radiance),
                    },
                    wgpu::BindGroupEntry {
                        binding: 6,
                        resource: counters.as_entire_binding(),
                    },
                ],
            });
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("march: ray march"),
            timestamp_writes: timed,
        });
        pass.set_bind_group(0, world_group, &[0]);
        pass.set_bind_group(1, gbuffer_group, &[]);
        pass.set_bind_group(2, &group, &[]);
        pass.set_pipeline(&self.march);
        let tile = crate::border::TILE;
        pass.dispatch_workgroups(width.div_ceil(tile), height.div_ceil(tile), 1);
    }
}

/// What a frame's shadow maps drew (march mode's work besides the march itself).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MapWork {
    /// Shadow-map layers (6 per point light, 1 per spot or directional light).
    pub layers: u32,
    /// Caster triangles drawn, over all layers: each layer draws the chunks of
    /// [`CHUNK_TRIANGLES`] caster triangles whose bounds reach into its frustum.
    pub triangles: u64,
    /// Depth texels of all layers.
    pub texels: u64,
}

impl MarchPass {
    /// The last counted frame's per-pixel counters (samples, shadow-map lookups) and what its
    /// shadow maps drew.
    pub(crate) fn read_work(
        &self,
        context: &GpuContext,
    ) -> Result<(Vec<[u32; WORK_PER_PIXEL]>, MapWork), crate::target::ReadbackError> {
        let (buffer, (width, height)) = self.work.as_ref().expect("a counted frame made them");
        let pixels = *width as usize * *height as usize;
        let words = crate::target::read_words(context, buffer, WORK_PER_PIXEL * pixels)?;
        let rows = words
            .chunks_exact(WORK_PER_PIXEL)
            .map(|p| [p[0], p[1]])
            .collect();
        Ok((rows, self.drawn))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn march_modules_validate_for_both_radiance_formats() {
        use wgpu::naga;
        let validate = |source: &str| {
            let module = naga::front::wgsl::parse_str(source).expect("WGSL parses");
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::empty(),
            )
            .validate(&module)
            .expect("the march module validates with no extra capability");
        };
        for format in [HdrFormat::Rgba16Float, HdrFormat::Rgba32Float] {
            validate(&march_wgsl(format));
        }
        validate(shadow_wgsl());
    }

    /// A chunk is skipped by a layer only when none of its points is inside the layer's
    /// pyramid: on 3000 random small triangles around a point light, every triangle with a
    /// point inside a face is kept by that face; and a box wholly below the light, within 45°
    /// of straight down, is kept by the −Y face alone.
    #[test]
    fn chunk_culling_keeps_every_chunk_a_face_sees() {
        let scene = scene::builtin::load("sphere-spot").expect("built-in scene");
        let mut light = scene.frame(0.0).lights[0].clone();
        light.spot = None;
        light.directional = None;
        let maps = light_maps(&light, Some((DVec3::splat(-2.0), DVec3::splat(2.0))), 64);
        let s = light.position;
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut unit = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut kept, mut skipped) = (0, 0);
        for _ in 0..3000 {
            let centre = s + 4.0 * DVec3::new(unit() - 0.5, unit() - 0.5, unit() - 0.5);
            let corners: Vec<DVec3> = (0..3)
                .map(|_| centre + 0.6 * DVec3::new(unit() - 0.5, unit() - 0.5, unit() - 0.5))
                .collect();
            let chunk = CasterChunk {
                vertices: 0..3,
                lo: corners.iter().copied().fold(DVec3::INFINITY, DVec3::min),
                hi: corners
                    .iter()
                    .copied()
                    .fold(DVec3::NEG_INFINITY, DVec3::max),
            };
            for clip in &maps.clip_from_world {
                let reach = chunk.may_reach(&side_planes(clip));
                // Points of the triangle on a 10 × 10 barycentric lattice.
                let seen = (0..=10).any(|i| {
                    (0..=10 - i).any(|j| {
                        let (a, b) = (f64::from(i) / 10.0, f64::from(j) / 10.0);
                        let p = corners[0]
                            + a * (corners[1] - corners[0])
                            + b * (corners[2] - corners[0]);
                        let c = *clip * p.extend(1.0);
                        c.w > 0.0 && c.x.abs() <= c.w && c.y.abs() <= c.w
                    })
                });
                assert!(
                    reach || !seen,
                    "a face skips a triangle it sees: {corners:?}"
                );
                if reach {
                    kept += 1;
                } else {
                    skipped += 1;
                }
            }
        }
        assert!(skipped > 3 * kept / 2, "kept {kept}, skipped {skipped}");
        let below = CasterChunk {
            vertices: 0..6,
            lo: s + DVec3::new(-3.0, -5.0, -3.0),
            hi: s + DVec3::new(3.0, -5.0, 3.0),
        };
        let keep: Vec<bool> = maps
            .clip_from_world
            .iter()
            .map(|clip| below.may_reach(&side_planes(clip)))
            .collect();
        assert_eq!(keep, [false, false, false, true, false, false]);
    }

    /// A point light's six faces cover every direction, each exactly where its axis is the
    /// major one, with the texel margin beyond 45°.
    #[test]
    fn cube_faces_cover_their_major_axis_directions() {
        let scene = scene::builtin::load("sphere-spot").expect("built-in scene");
        let frame = scene.frame(0.0);
        let mut light = frame.lights[0].clone();
        light.spot = None;
        light.directional = None;
        let maps = light_maps(&light, Some((DVec3::splat(-2.0), DVec3::splat(2.0))), 64);
        assert_eq!(maps.kind, MAP_CUBE);
        assert_eq!(maps.clip_from_world.len(), 6);
        let mut seen = [0usize; 6];
        for i in 0..2000 {
            // Directions from a spiral over the sphere.
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / 2000.0;
            let a = i as f64 * 2.399963;
            let r = (1.0 - z * z).sqrt();
            let v = DVec3::new(r * a.cos(), z, r * a.sin());
            let m = v.abs();
            let face = if m.x >= m.y && m.x >= m.z {
                usize::from(v.x <= 0.0)
            } else if m.y >= m.z {
                2 + usize::from(v.y <= 0.0)
            } else {
                4 + usize::from(v.z <= 0.0)
            };
            seen[face] += 1;
            let c = maps.clip_from_world[face] * (light.position + 3.0 * v).extend(1.0);
            assert!(c.w > 0.0, "direction {v} is in front of face {face}");
            let ndc = c.truncate() / c.w;
            // Inside the face, by at least the 4-texel margin's worth of a 64-texel map.
            assert!(
                ndc.x.abs() <= 1.0 - 2.0 / 64.0 && ndc.y.abs() <= 1.0 - 2.0 / 64.0,
                "direction {v} on face {face}: ndc {ndc}"
            );
            assert!((0.0..=1.0).contains(&ndc.z), "depth {}", ndc.z);
        }
        assert!(seen.iter().all(|&n| n > 200), "every face used: {seen:?}");
    }
}
