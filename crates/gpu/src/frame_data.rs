//! What the GPU passes read, built from a `scene::Frame` on the CPU: the Rust twins of the WGSL
//! structs of `world.wgsl`, the drawn triangles, and per light the geometry of the paper's
//! stages 1 and 2 — silhouettes, shadow planes, caps and their back-to-front order.
//!
//! Stage 1 (silhouettes) and stage 2 (shadow planes, caps, flip surfaces, ordering)
//! run on the CPU with `geometry`, as in the paper; [`FrameGeometry::build`] times them on the
//! CPU clock. Silhouettes are cached per (light, caster) and recomputed only when the caster
//! or the light moved (`geometry::SilhouetteCache`), the paper's stage-1 rule.
//!
//! Per light:
//! * **shadow volume** for the z-fail stencil (Everitt & Kilgard 2002): side quads (far edge at
//!   w = 0) and front caps, drawn with the depth test, and back caps at infinity (w = 0), drawn
//!   without it (they are behind everything, so they always count as failing the depth test);
//!   all faces counter-clockwise seen from outside the volume;
//! * **flip surfaces** (exact and paper mode): the shadow planes and the front caps of casters
//!   that are not drawn (a spot's open cone), each vertex carrying its plane (lit-side normal,
//!   offset);
//! * **paper mode**: their vertex indices in the order of `geometry::ShadowPlane::order_key`
//!   (cos(S→O, S→M), ascending = back to front, §5.1.4; a cap triangle's M is its centroid),
//!   sorted by `geometry::OrderRank`, the same order without square roots.
//!   Γ is evaluated per fragment, so the planes are not meshed (§5.1.5 meshes them only for
//!   per-vertex evaluation).
//!
//! The radiance model is crates/cpu's (its crate documentation): media, materials and lights
//! are copied as they are, in f32.

use std::collections::HashMap;
use std::time::Instant;

use geometry::FlipSurface;
use geometry::shadow_caps_each;
use geometry::silhouette::{Caster, ShadowSides, SilhouetteCache};
use glam::DVec3;
use scene::{CasterId, Frame, ObjectId};

use crate::gamma::{GpuMethod, PhaseUniform, ShapeError, ShapeUniform};
use crate::renderer::ShadowMode;

/// Media slots the shaders hold: the global medium plus 8 bounded media (`MAX_MEDIA`).
pub const MAX_BOUNDED_MEDIA: usize = 8;

/// Rust twin of `FrameParams` in `world.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FrameUniform {
    /// clip_from_world with the far plane at infinity (column-major).
    pub clip_from_world: [[f32; 4]; 4],
    /// Camera position O (xyz), tan(fov_y/2) (w).
    pub camera: [f32; 4],
    /// Camera right (xyz), aspect W/H (w).
    pub right: [f32; 4],
    /// Camera up (xyz), width in pixels (w).
    pub up: [f32; 4],
    /// Camera forward (xyz), height in pixels (w).
    pub forward: [f32; 4],
    /// Lights, media slots used, has_global, evaluator ([`GpuMethod::code`]).
    pub counts: [u32; 4],
    /// Exact mode: the node-pool capacity, work counters wanted (0/1), two unused words
    /// (written by the renderer, [`FrameUniform::with_lists`]).
    pub lists: [u32; 4],
}

impl FrameUniform {
    /// This uniform with the exact mode's crossing-list fields: a pool of `capacity` nodes,
    /// and whether the work counters are wanted.
    pub fn with_lists(self, capacity: u32, work: bool) -> FrameUniform {
        FrameUniform {
            lists: [capacity, u32::from(work), 0, 0],
            ..self
        }
    }
}

/// Rust twin of `MediumGpu` in `world.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MediumGpu {
    /// Extinction kt per metre, RGB (at the base height for a height fog); w: the height fog's
    /// scale height H, 0 for a homogeneous medium.
    pub kt: [f32; 4],
    /// Scattering σs = albedo·kt per metre, RGB (at the base height for a height fog); w: the
    /// height fog's base height (0 for a homogeneous medium).
    pub sigma_s: [f32; 4],
    /// Ambient radiance A of the fog term, RGB (w = 0).
    pub ambient: [f32; 4],
    /// The phase function.
    pub phase: PhaseUniform,
    /// The region (unbounded for the global medium).
    pub shape: ShapeUniform,
}

/// Rust twin of `LightGpu` in `world.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LightGpu {
    /// Position S, metres (w = 1).
    pub position: [f32; 4],
    /// RGB intensity I, W/sr (w = 0).
    pub intensity: [f32; 4],
    /// A spot's cone axis (xyz, unit) and cos(half-angle) (w); zero for a point light.
    pub spot_axis: [f32; 4],
    /// A soft spot's cos(half-angle − soft edge) (x) and 1 when the soft edge is drawn (y;
    /// `soft_edge` > 0), else 0 (hard spots and point lights: the cone mesh alone bounds the
    /// light, `scene::FrameSpot::falloff` is not applied).
    pub spot_edge: [f32; 4],
    /// The paper's constant in-medium light path R of this light for bounded medium slot
    /// 1 + k at component k (`scatter::ConvexShape::mean_light_path`), scene units; −1 where
    /// it is not known (a polyhedron) or not needed (evaluators other than Taylor-4).
    pub constant_r: [[f32; 4]; 2],
    /// Compute mode: the camera's exact shadow count for this light (x: the number of its
    /// casters' light-facing triangles crossed by the segment from O to S, and of their back
    /// faces for the casters around it, geometry::ShadowSides; where every pixel's walk
    /// starts), the light's first flip surface and their number in the surface
    /// array (y, z), 0 (w). Zero in the other modes.
    pub shadow: [u32; 4],
}

/// Rust twin of `MaterialGpu` in `world.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MaterialGpu {
    /// Diffuse kd (rgb), shininess n (w).
    pub diffuse: [f32; 4],
    /// Specular ks (rgb), 0.
    pub specular: [f32; 4],
}

/// Rust twin of `LightParams` in `world.wgsl`; one per light at a 256-byte stride.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LightUniform {
    /// Index into the light array.
    pub index: u32,
    /// Padding.
    pub _pad: [u32; 3],
}

/// A drawn vertex (`ObjectVertex` in `passes.wgsl`): position (w = 1), flat geometric normal,
/// material index.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ObjectVertex {
    /// World position, w = 1.
    pub position: [f32; 4],
    /// Unit geometric normal of the triangle (counter-clockwise front).
    pub normal: [f32; 3],
    /// Index into the material array.
    pub material: u32,
}

/// The vertex attributes of [`ObjectVertex`] (`vs_object` in passes.wgsl): position,
/// normal, material.
pub const OBJECT_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x3, 2 => Uint32];
/// The vertex attribute of the shadow volumes' positions ([`LightGeometry::volume`] and
/// `dark_caps`, `vs_volume` in passes.wgsl).
pub const POSITION_ATTRIBUTES: [wgpu::VertexAttribute; 1] =
    wgpu::vertex_attr_array![0 => Float32x4];
/// The vertex attributes of [`FlipVertex`] (`vs_flip` in planes_exact.wgsl, `vs_paper` in
/// planes_paper.wgsl): position, plane.
pub const FLIP_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];

/// A flip surface as the compute mode reads it (`Surface` in `planes_compute.wgsl`): the
/// crossing test of `geometry::shadow::CameraFlip` prepared for rays from the camera O in
/// f64 and rounded to f32 (rounding is symmetric, so the edge vectors that neighbouring
/// planes share stay exactly negated and the test stays watertight), and the surface as a
/// homogeneous polygon relative to O for the binning.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SurfaceGpu {
    /// Normal n, unnormalised (xyz), and n_dot (w): the crossing is at x = n_dot / (n·d).
    pub n: [f32; 4],
    /// Edge vectors e_k (xyz) of the predicates e_k·d; `e[0][3]` is 1 for a shadow plane's
    /// quad, 0 for a cap triangle.
    pub e: [[f32; 4]; 3],
    /// Corners relative to O: X − w·O (xyz) with w (1 for points, 0 for the quad's two
    /// directions to infinity), in polygon order.
    pub polygon: [[f32; 4]; 4],
    /// Light index, number of corners (3 or 4), 0, 0.
    pub info: [u32; 4],
}

impl SurfaceGpu {
    fn new(flip: &geometry::shadow::CameraFlip, polygon: &[(DVec3, f32)], light: u32) -> Self {
        let (n, n_dot) = flip.plane();
        let e = flip.edges();
        let quad = if flip.is_quad() { 1.0 } else { 0.0 };
        let mut corners = [[0.0f32; 4]; 4];
        for (c, &(q, w)) in corners.iter_mut().zip(polygon) {
            *c = v4(q, w);
        }
        SurfaceGpu {
            n: v4(n, n_dot as f32),
            e: [v4(e[0], quad), v4(e[1], 0.0), v4(e[2], 0.0)],
            polygon: corners,
            info: [light, polygon.len() as u32, 0, 0],
        }
    }
}

/// A flip-surface vertex (`FlipVertex` in `planes_exact.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FlipVertex {
    /// Homogeneous world position (w = 0 at infinity).
    pub position: [f32; 4],
    /// Lit-side unit normal (xyz) and n·Q for a point Q of the plane (w).
    pub plane: [f32; 4],
}

/// Why a frame cannot be drawn by the GPU renderer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// More bounded media than the shaders hold.
    #[error("the frame has {count} bounded media; the GPU renderer holds at most {max}")]
    TooManyMedia {
        /// Bounded media in the frame.
        count: usize,
        /// [`MAX_BOUNDED_MEDIA`].
        max: usize,
    },
    /// A medium's shape cannot go to the GPU.
    #[error("bounded medium '{name}': {source}")]
    Shape {
        /// The medium's name.
        name: String,
        /// What is wrong.
        #[source]
        source: ShapeError,
    },
}

/// One light's geometry for the passes.
#[derive(Default)]
pub struct LightGeometry {
    /// Side quads (as triangles) and front caps, homogeneous positions.
    pub volume: Vec<[f32; 4]>,
    /// Back caps at infinity (w = 0), reversed winding.
    pub dark_caps: Vec<[f32; 4]>,
    /// Flip surfaces as triangles with their planes (exact and paper mode).
    pub flips: Vec<FlipVertex>,
    /// Indices into `flips` of the flip surfaces' triangles sorted back to front in the
    /// paper's order (paper mode; empty in the other modes).
    pub paper: Vec<u32>,
    /// Flip surfaces prepared for the compute mode's crossing test and binning (compute mode
    /// only).
    pub surfaces: Vec<SurfaceGpu>,
    /// Number of shadow planes.
    pub planes: usize,
    /// Number of flip surfaces: the shadow planes and the front-cap triangles of undrawn
    /// casters.
    pub flip_surfaces: usize,
}

/// CPU times of the paper's stages 1 and 2 for one frame, seconds.
#[derive(Clone, Copy, Debug, Default)]
pub struct CpuStageTimes {
    /// Stage 1: silhouettes (cached per light and caster).
    pub silhouettes: f64,
    /// Stage 2: shadow planes, caps, flip surfaces, paper-mode ordering, compute-mode
    /// surface records and camera counts.
    pub planes: f64,
}

/// A caster kept between frames (built once from the object-space mesh, re-placed when the
/// object moves).
struct CachedCaster {
    caster: Caster,
    /// Its reversed twin ([`Caster::reversed`]), built the first time a light inside the
    /// caster needs it, and re-placed with it.
    reversed: Option<Caster>,
    /// The object-space mesh it was built from (another scene may reuse the object id).
    mesh: std::sync::Arc<geometry::Mesh>,
    version: u64,
}

/// Per-renderer caches of casters and silhouettes (stage 1 work saved between frames).
#[derive(Default)]
pub struct GeometryCache {
    casters: HashMap<ObjectId, CachedCaster>,
    cones: HashMap<usize, (u64, Caster, std::sync::Arc<geometry::Mesh>)>,
    silhouettes: SilhouetteCache<SilhouetteKey>,
    /// Per (object, light), the caster version and light bits a [`ShadowSides`] was found for.
    sides: HashMap<(ObjectId, usize), (u64, [u64; 4], ShadowSides)>,
    /// The vertex arrays of the last frame, cleared and refilled by the next one so that a
    /// frame allocates (and faults in) no new memory once the sizes have settled.
    spare_lights: Vec<LightGeometry>,
    spare_objects: Vec<ObjectVertex>,
    /// Paper mode's sort items of one light, kept for the same reason.
    spare_paper_items: Vec<(u64, u32, u32)>,
    /// What `spare_objects` holds, when it holds the last frame's drawn triangles: per drawn
    /// object its id, placement version and both meshes (held, so that a freed mesh's
    /// address cannot come back as another's).
    spare_objects_key: Option<Vec<DrawnKey>>,
    /// Bumped each time the drawn triangles are rebuilt.
    objects_generation: u64,
    /// Human-readable notes (casters the renderer could not use), deduplicated.
    pub notes: Vec<String>,
}

/// A drawn object as far as its triangles go (see `GeometryCache::spare_objects_key`).
#[derive(Clone)]
struct DrawnKey {
    id: ObjectId,
    version: u64,
    casts_shadow: bool,
    mesh: std::sync::Arc<geometry::Mesh>,
    object_mesh: std::sync::Arc<geometry::Mesh>,
}

impl DrawnKey {
    fn of(obj: &scene::FrameObject) -> DrawnKey {
        DrawnKey {
            id: obj.id,
            version: obj.version,
            casts_shadow: obj.casts_shadow,
            mesh: std::sync::Arc::clone(&obj.mesh),
            object_mesh: std::sync::Arc::clone(&obj.object_mesh),
        }
    }
}

impl PartialEq for DrawnKey {
    fn eq(&self, other: &DrawnKey) -> bool {
        self.id == other.id
            && self.version == other.version
            && self.casts_shadow == other.casts_shadow
            && std::sync::Arc::ptr_eq(&self.mesh, &other.mesh)
            && std::sync::Arc::ptr_eq(&self.object_mesh, &other.object_mesh)
    }
}

/// Everything a frame uploads.
pub struct FrameGeometry {
    /// The frame uniform (without the list fields, which the renderer fills).
    pub frame: FrameUniform,
    /// Media slots: the global medium (or a clear placeholder) then the bounded media.
    pub media: Vec<MediumGpu>,
    /// Lights.
    pub lights: Vec<LightGpu>,
    /// Materials of drawn objects.
    pub materials: Vec<MaterialGpu>,
    /// Drawn triangles, three vertices each.
    pub objects: Vec<ObjectVertex>,
    /// Changes whenever `objects` was rebuilt; the same value means the same triangles as
    /// the frame that had it, so a renderer may keep its uploaded copy.
    pub objects_generation: u64,
    /// Per light.
    pub per_light: Vec<LightGeometry>,
    /// Stage 1 and 2 CPU times.
    pub cpu: CpuStageTimes,
}

fn v4(v: DVec3, w: f32) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w]
}

fn medium_gpu(medium: &scatter::Medium, shape: ShapeUniform) -> MediumGpu {
    let kt = medium.kt();
    let ss = medium.sigma_s();
    let a = medium.ambient();
    // A height fog: its scale height in kt.w (> 0 marks the fog), its base height in sigma_s.w.
    // (f32's range: a scale height beyond it reads as homogeneous, ρ ≈ 1 everywhere.)
    let (scale, base) = medium.height_fog().map_or((0.0, 0.0), |f| {
        (
            (f.scale() as f32).clamp(f32::MIN_POSITIVE, 1e30),
            (f.base() as f32).clamp(-1e30, 1e30),
        )
    });
    MediumGpu {
        kt: [kt[0] as f32, kt[1] as f32, kt[2] as f32, scale],
        sigma_s: [ss[0] as f32, ss[1] as f32, ss[2] as f32, base],
        ambient: [a[0] as f32, a[1] as f32, a[2] as f32, 0.0],
        phase: PhaseUniform::new(&medium.phase()),
        shape,
    }
}

/// Pushes a convex polygon (counter-clockwise) as a triangle fan, each vertex mapped by `f`.
fn emit<T>(poly: &[glam::Vec4], out: &mut Vec<T>, f: impl Fn(glam::Vec4) -> T) {
    for k in 1..poly.len().saturating_sub(1) {
        out.push(f(poly[0]));
        out.push(f(poly[k]));
        out.push(f(poly[k + 1]));
    }
}

/// A flip surface's triangles with its lit-side plane on each vertex, appended to `out`;
/// nothing for a degenerate cap (no lit side).
fn emit_flip(f: &FlipSurface, out: &mut Vec<FlipVertex>) {
    let Some((normal, point)) = f.lit_side() else {
        return;
    };
    let plane = plane_of(normal, point);
    let vertex = |v: glam::Vec4| FlipVertex {
        position: v.to_array(),
        plane,
    };
    match f {
        FlipSurface::Plane(p) => emit(&p.quad(), out, vertex),
        FlipSurface::Cap { p, .. } => emit(&p.map(|q| q.as_vec3().extend(1.0)), out, vertex),
    }
}

/// `x`'s bits mapped so that unsigned integer order is [`f64::total_cmp`]'s order.
fn total_order_bits(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 { !b } else { b | 1 << 63 }
}

fn plane_of(normal: DVec3, point: DVec3) -> [f32; 4] {
    v4(normal, normal.dot(point) as f32)
}

impl FrameGeometry {
    /// Builds the GPU data of `frame` for a `width` × `height` image drawn with the evaluator
    /// `method` (the paper's Taylor-4 only where its assumptions hold, gl16 elsewhere, as the
    /// shaders decide); runs stages 1 and 2 on the CPU. The flip surfaces are built for one
    /// shadow mode: in the paper's order when `paper_order`, else unordered
    /// for the exact mode's crossing lists, or as [`SurfaceGpu`] records with each light's
    /// camera shadow count for the compute mode (which needs no shadow volume).
    pub fn build(
        frame: &Frame,
        width: u32,
        height: u32,
        method: GpuMethod,
        mode: ShadowMode,
        cache: &mut GeometryCache,
    ) -> Result<FrameGeometry, FrameError> {
        let paper_order = mode == ShadowMode::Paper;
        let compute = mode == ShadowMode::Compute;
        if frame.media.len() > MAX_BOUNDED_MEDIA {
            return Err(FrameError::TooManyMedia {
                count: frame.media.len(),
                max: MAX_BOUNDED_MEDIA,
            });
        }
        let camera = &frame.camera;
        let o = camera.position();
        let (right, up, forward) = camera.basis();
        // Reversed-Z with the far plane at infinity: depth = near / distance, so f32 depth keeps
        // ~1e−7 relative precision at every distance (the z-fail comparisons of shadow planes
        // against surfaces decide hard-shadow edges), points at infinity (w = 0) land exactly
        // on depth 0, and x, y are the scene camera's (same fov and aspect).
        let clip_from_view = glam::DMat4::perspective_infinite_reverse_rh(
            camera.fov_y_deg().to_radians(),
            f64::from(width) / f64::from(height),
            camera.near(),
        );
        let clip = (clip_from_view * camera.view_from_world()).as_mat4();
        let tan_half = (0.5 * camera.fov_y_deg().to_radians()).tan();
        let mut media = Vec::with_capacity(1 + frame.media.len());
        let has_global = frame.medium.is_some();
        match &frame.medium {
            Some(m) => media.push(medium_gpu(m, ShapeUniform::unbounded())),
            None => media.push(bytemuck::Zeroable::zeroed()),
        }
        for m in &frame.media {
            let shape = ShapeUniform::new(&m.shape).map_err(|source| FrameError::Shape {
                name: m.name.clone(),
                source,
            })?;
            media.push(medium_gpu(&m.medium, shape));
        }
        let media_slots = if has_global || !frame.media.is_empty() {
            media.len() as u32
        } else {
            0
        };
        let lights: Vec<LightGpu> = frame
            .lights
            .iter()
            .map(|l| {
                let mut constant_r = [[-1.0f32; 4]; 2];
                if method == GpuMethod::Taylor4 && !l.is_directional() {
                    for (k, m) in frame.media.iter().enumerate() {
                        if let Some(r) = m.shape.mean_light_path(l.position) {
                            constant_r[k / 4][k % 4] = r as f32;
                        }
                    }
                }
                let (spot_axis, spot_edge) = match &l.spot {
                    Some(spot) => (
                        v4(spot.direction, spot.cos_half_angle as f32),
                        [
                            spot.cos_inner as f32,
                            if spot.has_soft_edge() { 1.0 } else { 0.0 },
                            0.0,
                            0.0,
                        ],
                    ),
                    None => ([0.0; 4], [0.0; 4]),
                };
                LightGpu {
                    // A directional light: its travel direction t, w = 0.
                    position: match l.directional {
                        Some(t) => v4(t, 0.0),
                        None => v4(l.position, 1.0),
                    },
                    intensity: v4(l.intensity, 0.0),
                    spot_axis,
                    spot_edge,
                    constant_r,
                    shadow: [0; 4],
                }
            })
            .collect();
        let uniform = FrameUniform {
            clip_from_world: clip.to_cols_array_2d(),
            camera: v4(o, tan_half as f32),
            right: v4(right, (f64::from(width) / f64::from(height)) as f32),
            up: v4(up, width as f32),
            forward: v4(forward, height as f32),
            counts: [
                lights.len() as u32,
                media_slots,
                u32::from(has_global),
                method.code(),
            ],
            lists: [0; 4],
        };

        // Stage 1: casters (moved ones re-placed) and silhouettes.
        // March mode builds no shadow plane: every light gets empty geometry.
        let t1 = Instant::now();
        let planes_wanted = mode.uses_planes();
        if planes_wanted {
            cache.update_casters(frame);
        }
        // Per light, (silhouette key, drawn) of the casters whose silhouettes are now cached.
        let mut silhouettes = Vec::new();
        for (li, light) in frame.lights.iter().enumerate() {
            let mut per = Vec::new();
            let casters = if planes_wanted {
                frame.casters(li)
            } else {
                Vec::new()
            };
            // A caster the cache could not build (noted there) has no entry and is skipped.
            for &scene::Caster { id, drawn, .. } in &casters {
                // Which sides bound the caster's shadow (geometry::ShadowSides): a light inside
                // a caster needs its reversed twin. The spot's own cone surrounds its light by
                // design and faces it.
                let (sides, back) = match id {
                    CasterId::Object(object) => {
                        let sides = cache.shadow_sides(li, object, light.source());
                        (sides, sides.back() && cache.ensure_reversed(object, frame))
                    }
                    CasterId::SpotCone(_) => (ShadowSides::Front, false),
                };
                for reversed in [false, true] {
                    if !(if reversed { back } else { sides.front() }) {
                        continue;
                    }
                    let Some(caster) = lookup_caster(&cache.casters, &cache.cones, id, reversed)
                    else {
                        continue;
                    };
                    let key = SilhouetteKey {
                        caster: id,
                        light: li,
                        reversed,
                    };
                    cache.silhouettes.get(key, caster, light.source());
                    per.push((key, drawn));
                }
            }
            silhouettes.push(per);
        }
        let stage1 = t1.elapsed().as_secs_f64();

        // Stage 2: each caster's flip surfaces (geometry::flips, as the CPU renderer builds
        // them), and what the shadow mode draws of them: the compute mode's surface records,
        // or the shadow volume and the flip triangles (in the paper's order in paper mode).
        let t2 = Instant::now();
        let mut per_light = Vec::with_capacity(frame.lights.len());
        let mut lights = lights;
        let mut first_surface = 0u32;
        let arr = |v: glam::Vec4| v.to_array();
        let mut flips = Vec::new();
        // Paper mode: (order rank's bits, first vertex, vertex count) of each surface in
        // `g.flips`, whose vertex indices are listed in `g.paper` in that order after the last
        // caster.
        let mut paper_items = std::mem::take(&mut cache.spare_paper_items);
        for (li, light) in frame.lights.iter().enumerate() {
            let source = light.source();
            let mut g = cache.spare_lights.pop().unwrap_or_default();
            g.clear();
            paper_items.clear();
            let rank = geometry::OrderRank::new(source, o);
            for &(key, drawn) in &silhouettes[li] {
                let Some(caster) =
                    lookup_caster(&cache.casters, &cache.cones, key.caster, key.reversed)
                else {
                    continue;
                };
                let sil = cache.silhouettes.cached(key).expect("stage 1 computed it");
                flips.clear();
                geometry::flip_surfaces(caster, sil, caster_tag(key.caster), drawn, &mut flips);
                g.planes += flips.iter().filter(|f| f.is_plane()).count();
                g.flip_surfaces += flips.len();
                if compute {
                    // The camera's count, and the surfaces as the compute passes read them:
                    // points relative to O (directions to infinity as they are).
                    lights[li].shadow[0] += caster.shadow_count(o, source);
                    for f in &flips {
                        let (poly, corners) = f.polygon();
                        let polygon =
                            poly.map(|(q, w)| (if w == 1.0 { q - o } else { q }, w as f32));
                        g.surfaces.push(SurfaceGpu::new(
                            &f.prepared(o),
                            &polygon[..corners],
                            li as u32,
                        ));
                    }
                    continue;
                }
                // The shadow volume's side quads, and every flip surface with its lit-side plane
                // on each vertex (planes first, then an undrawn caster's caps).
                for f in &flips {
                    let first = g.flips.len() as u32;
                    emit_flip(f, &mut g.flips);
                    let count = g.flips.len() as u32 - first;
                    // A plane's side quad is the triangles just emitted, without their planes.
                    if f.is_plane() {
                        let quad = &g.flips[first as usize..];
                        g.volume.extend(quad.iter().map(|v| v.position));
                    }
                    if paper_order && count > 0 {
                        paper_items.push((total_order_bits(f.order_rank(&rank)), first, count));
                    }
                }
                // The shadow volume's caps, after its side quads.
                shadow_caps_each(caster, sil, |f, b| {
                    g.volume.extend_from_slice(&f.map(arr));
                    if let Some(b) = b {
                        g.dark_caps.extend_from_slice(&b.map(arr));
                    }
                });
            }
            if paper_order {
                // Ascending rank, ties in the order the surfaces were made (a stable radix
                // sort of the bits that order as f64::total_cmp).
                radsort::sort_by_key(&mut paper_items, |k| k.0);
                for &(_, first, count) in &paper_items {
                    g.paper.extend(first..first + count);
                }
            }
            lights[li].shadow[1] = first_surface;
            lights[li].shadow[2] = g.surfaces.len() as u32;
            first_surface += g.surfaces.len() as u32;
            per_light.push(g);
        }
        cache.spare_paper_items = paper_items;
        let stage2 = t2.elapsed().as_secs_f64();

        // Drawn triangles and materials.
        let mut materials = Vec::new();
        let drawn_key: Vec<DrawnKey> = frame
            .objects
            .iter()
            .filter(|o| o.visible)
            .map(DrawnKey::of)
            .collect();
        let mut objects = std::mem::take(&mut cache.spare_objects);
        let unchanged = cache.spare_objects_key.take().as_deref() == Some(&drawn_key[..]);
        if !unchanged {
            objects.clear();
            objects.reserve(frame.triangle_count() * 3);
            cache.objects_generation += 1;
        }
        for obj in frame.objects.iter().filter(|o| o.visible) {
            let index = materials.len() as u32;
            let m = &obj.material;
            materials.push(MaterialGpu {
                diffuse: v4(m.diffuse, m.shininess as f32),
                specular: v4(m.specular, 0.0),
            });
            if unchanged {
                continue;
            }
            let mesh = cache.drawn_mesh(obj);
            for t in &mesh.triangles {
                let p = t.map(|i| mesh.positions[i as usize]);
                let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
                for v in p {
                    objects.push(ObjectVertex {
                        position: v.extend(1.0).to_array(),
                        normal: n.to_array(),
                        material: index,
                    });
                }
            }
        }
        if materials.is_empty() {
            materials.push(bytemuck::Zeroable::zeroed());
        }
        cache.spare_objects_key = Some(drawn_key);
        Ok(FrameGeometry {
            frame: uniform,
            media,
            lights,
            materials,
            objects,
            objects_generation: cache.objects_generation,
            per_light,
            cpu: CpuStageTimes {
                silhouettes: stage1,
                planes: stage2,
            },
        })
    }
}

/// What the silhouette cache keeps one silhouette for: a caster seen from a light, or its
/// reversed twin (the shadow volume of the back faces, geometry::ShadowSides).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct SilhouetteKey {
    caster: CasterId,
    light: usize,
    reversed: bool,
}

/// The tag a caster's shadow planes carry ([`geometry::ShadowPlane::caster`]): the object's
/// index, or `u32::MAX` for a spot's cone.
fn caster_tag(id: CasterId) -> u32 {
    match id {
        CasterId::Object(ObjectId(k)) => k,
        CasterId::SpotCone(_) => u32::MAX,
    }
}

/// The caster `id` (an object, or the cone of the spot light with that index), or its
/// reversed twin (objects only, once built).
fn lookup_caster<'a>(
    casters: &'a HashMap<ObjectId, CachedCaster>,
    cones: &'a HashMap<usize, (u64, Caster, std::sync::Arc<geometry::Mesh>)>,
    id: CasterId,
    reversed: bool,
) -> Option<&'a Caster> {
    match id {
        CasterId::SpotCone(li) => (!reversed)
            .then(|| cones.get(&li).map(|(_, c, _)| c))
            .flatten(),
        CasterId::Object(object) => {
            let c = casters.get(&object)?;
            if reversed {
                c.reversed.as_ref()
            } else {
                Some(&c.caster)
            }
        }
    }
}

impl LightGeometry {
    fn clear(&mut self) {
        self.volume.clear();
        self.dark_caps.clear();
        self.flips.clear();
        self.paper.clear();
        self.surfaces.clear();
        self.planes = 0;
        self.flip_surfaces = 0;
    }
}

impl GeometryCache {
    /// Takes back a frame's vertex arrays (after their upload) for the next frame to refill.
    pub fn recycle(&mut self, geometry: FrameGeometry) {
        self.spare_lights = geometry.per_light;
        if geometry.objects_generation == self.objects_generation {
            self.spare_objects = geometry.objects;
        } else {
            self.spare_objects_key = None;
        }
    }

    /// Brings the casters up to date with `frame`: new ones built, moved ones re-placed.
    fn update_casters(&mut self, frame: &Frame) {
        for obj in frame.objects.iter().filter(|o| o.casts_shadow) {
            if self
                .casters
                .get(&obj.id)
                .is_some_and(|c| !std::sync::Arc::ptr_eq(&c.mesh, &obj.object_mesh))
            {
                self.casters.remove(&obj.id);
            }
            match self.casters.get_mut(&obj.id) {
                Some(c) if c.version == obj.version => {}
                Some(c) => {
                    c.caster
                        .set_world_from_object(obj.world_from_object.as_mat4());
                    if let Some(r) = &mut c.reversed {
                        r.set_world_from_object(obj.world_from_object.as_mat4());
                    }
                    c.version = obj.version;
                }
                None => match Caster::new(&obj.object_mesh, obj.world_from_object.as_mat4()) {
                    Ok(caster) => {
                        self.casters.insert(
                            obj.id,
                            CachedCaster {
                                caster,
                                reversed: None,
                                mesh: std::sync::Arc::clone(&obj.object_mesh),
                                version: obj.version,
                            },
                        );
                    }
                    Err(e) => {
                        let note = format!(
                            "object '{}': not usable as a shadow caster ({e}); the GPU \
                             renderer draws no shadow for it",
                            obj.name
                        );
                        if !self.notes.contains(&note) {
                            self.notes.push(note);
                        }
                    }
                },
            }
        }
        let live: Vec<ObjectId> = frame
            .objects
            .iter()
            .filter(|o| o.casts_shadow)
            .map(|o| o.id)
            .collect();
        self.casters.retain(|id, _| live.contains(id));
        for (li, light) in frame.lights.iter().enumerate() {
            let Some(spot) = &light.spot else {
                self.cones.remove(&li);
                continue;
            };
            let m = spot.world_from_cone.as_mat4();
            if self
                .cones
                .get(&li)
                .is_some_and(|(_, _, mesh)| !std::sync::Arc::ptr_eq(mesh, &spot.cone_mesh))
            {
                self.cones.remove(&li);
            }
            if let Some((v, c, _)) = self.cones.get_mut(&li) {
                if *v != light.version {
                    c.set_world_from_object(m);
                    *v = light.version;
                }
            } else {
                match Caster::new(&spot.cone_mesh, m) {
                    Ok(c) => {
                        self.cones.insert(
                            li,
                            (light.version, c, std::sync::Arc::clone(&spot.cone_mesh)),
                        );
                    }
                    Err(e) => {
                        let note = format!("light '{}': spot cone unusable ({e})", light.name);
                        if !self.notes.contains(&note) {
                            self.notes.push(note);
                        }
                    }
                }
            }
        }
    }

    /// [`Caster::shadow_sides`] of object caster `object` for light `li` at `source`, kept
    /// until the caster or the light moves (it is O(triangles) for a light inside the caster's
    /// bounds).
    fn shadow_sides(
        &mut self,
        li: usize,
        object: ObjectId,
        source: geometry::LightSource,
    ) -> ShadowSides {
        let Some(c) = self.casters.get(&object) else {
            return ShadowSides::Front;
        };
        let (version, bits) = (c.caster.version(), source.bits());
        if let Some(&(v, b, sides)) = self.sides.get(&(object, li))
            && v == version
            && b == bits
        {
            return sides;
        }
        let sides = c.caster.shadow_sides(source);
        self.sides.insert((object, li), (version, bits, sides));
        sides
    }

    /// Builds the reversed twin of object caster `object` if it is not there yet; false (with
    /// a note) when it cannot be built.
    fn ensure_reversed(&mut self, object: ObjectId, frame: &Frame) -> bool {
        let Some(c) = self.casters.get_mut(&object) else {
            return false;
        };
        if c.reversed.is_some() {
            return true;
        }
        match c.caster.reversed() {
            Ok(r) => {
                c.reversed = Some(r);
                true
            }
            Err(e) => {
                let name = frame
                    .objects
                    .iter()
                    .find(|o| o.id == object)
                    .map_or("?", |o| o.name.as_str());
                let note = format!(
                    "object '{name}': its reversed mesh is not usable as a shadow caster ({e}); \
                     the GPU renderer draws no shadow of it for the lights inside it"
                );
                if !self.notes.contains(&note) {
                    self.notes.push(note);
                }
                false
            }
        }
    }

    /// The triangles to draw for an object: a caster's own world mesh (so that its front caps
    /// coincide exactly with its surface), otherwise the frame's mesh.
    fn drawn_mesh<'a>(&'a self, obj: &'a scene::FrameObject) -> &'a geometry::Mesh {
        match self.casters.get(&obj.id) {
            Some(c) if obj.casts_shadow => c.caster.world_mesh(),
            _ => &obj.mesh,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The size naga computes for the WGSL struct `name` of the renderer's module.
    fn wgsl_size(name: &str) -> u32 {
        use wgpu::naga;
        let source = crate::planes_exact::exact_wgsl();
        let module = naga::front::wgsl::parse_str(&source).expect("WGSL parses");
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layouts");
        let (handle, _) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no WGSL struct {name}"));
        layouter[handle].size
    }

    /// The member names and offsets naga computes for the WGSL struct `name` of the renderer's
    /// module.
    fn wgsl_offsets(name: &str) -> Vec<(String, u32)> {
        use wgpu::naga;
        let source = crate::planes_exact::exact_wgsl();
        let module = naga::front::wgsl::parse_str(&source).expect("WGSL parses");
        let (_, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no WGSL struct {name}"));
        match &ty.inner {
            naga::TypeInner::Struct { members, .. } => members
                .iter()
                .map(|m| {
                    // `_pad0`, `_pad1`… of the WGSL are the Rust twin's `_pad` array.
                    let name = m.name.clone().unwrap_or_default();
                    let name = if name.starts_with("_pad") {
                        "_pad".into()
                    } else {
                        name
                    };
                    (name, m.offset)
                })
                .collect(),
            other => panic!("{name} is not a struct: {other:?}"),
        }
    }

    /// Reordering a member on either side of the border moves an offset: each twin's fields,
    /// in declaration order, sit where naga lays out the WGSL struct's members.
    #[test]
    fn rust_twins_have_the_member_offsets_of_their_wgsl_structs() {
        use std::mem::offset_of;
        let twins: [(&str, Vec<(&str, usize)>); 7] = [
            (
                "FrameParams",
                vec![
                    ("clip_from_world", offset_of!(FrameUniform, clip_from_world)),
                    ("camera", offset_of!(FrameUniform, camera)),
                    ("right", offset_of!(FrameUniform, right)),
                    ("up", offset_of!(FrameUniform, up)),
                    ("forward", offset_of!(FrameUniform, forward)),
                    ("counts", offset_of!(FrameUniform, counts)),
                    ("lists", offset_of!(FrameUniform, lists)),
                ],
            ),
            (
                "MediumGpu",
                vec![
                    ("kt", offset_of!(MediumGpu, kt)),
                    ("sigma_s", offset_of!(MediumGpu, sigma_s)),
                    ("ambient", offset_of!(MediumGpu, ambient)),
                    ("phase", offset_of!(MediumGpu, phase)),
                    ("shape", offset_of!(MediumGpu, shape)),
                ],
            ),
            (
                "LightGpu",
                vec![
                    ("position", offset_of!(LightGpu, position)),
                    ("intensity", offset_of!(LightGpu, intensity)),
                    ("spot_axis", offset_of!(LightGpu, spot_axis)),
                    ("spot_edge", offset_of!(LightGpu, spot_edge)),
                    ("constant_r", offset_of!(LightGpu, constant_r)),
                    ("shadow", offset_of!(LightGpu, shadow)),
                ],
            ),
            (
                "MaterialGpu",
                vec![
                    ("diffuse", offset_of!(MaterialGpu, diffuse)),
                    ("specular", offset_of!(MaterialGpu, specular)),
                ],
            ),
            (
                "LightParams",
                // The WGSL spells the padding as three scalars.
                vec![
                    ("index", offset_of!(LightUniform, index)),
                    ("_pad", offset_of!(LightUniform, _pad)),
                    ("_pad", offset_of!(LightUniform, _pad) + 4),
                    ("_pad", offset_of!(LightUniform, _pad) + 8),
                ],
            ),
            (
                "PhaseParams",
                vec![
                    ("kind", offset_of!(PhaseUniform, kind)),
                    ("g", offset_of!(PhaseUniform, g)),
                    ("b4", offset_of!(PhaseUniform, b4)),
                    ("_pad", offset_of!(PhaseUniform, _pad)),
                    ("series", offset_of!(PhaseUniform, series)),
                ],
            ),
            (
                "Shape",
                vec![
                    ("kind", offset_of!(ShapeUniform, kind)),
                    ("plane_count", offset_of!(ShapeUniform, plane_count)),
                    ("_pad", offset_of!(ShapeUniform, _pad)),
                    ("_pad", offset_of!(ShapeUniform, _pad) + 4),
                    ("sphere", offset_of!(ShapeUniform, sphere)),
                    ("planes", offset_of!(ShapeUniform, planes)),
                ],
            ),
        ];
        for (wgsl, rust) in twins {
            let naga: Vec<(String, usize)> = wgsl_offsets(wgsl)
                .into_iter()
                .map(|(n, o)| (n, o as usize))
                .collect();
            let rust: Vec<(String, usize)> = rust.into_iter().map(|(n, o)| (n.into(), o)).collect();
            assert_eq!(
                naga, rust,
                "{wgsl}: WGSL members (name, offset) against the Rust twin's"
            );
        }
    }

    #[test]
    fn rust_twins_have_the_sizes_of_their_wgsl_structs() {
        for (wgsl, rust) in [
            ("FrameParams", std::mem::size_of::<FrameUniform>()),
            ("MediumGpu", std::mem::size_of::<MediumGpu>()),
            ("LightGpu", std::mem::size_of::<LightGpu>()),
            ("MaterialGpu", std::mem::size_of::<MaterialGpu>()),
            ("LightParams", std::mem::size_of::<LightUniform>()),
            ("PhaseParams", std::mem::size_of::<PhaseUniform>()),
            ("Shape", std::mem::size_of::<ShapeUniform>()),
        ] {
            assert_eq!(wgsl_size(wgsl) as usize, rust, "{wgsl}");
        }
        // Vertex layouts: their strides are what the pipelines use.
        assert_eq!(std::mem::size_of::<ObjectVertex>(), 32);
        assert_eq!(std::mem::size_of::<FlipVertex>(), 32);
    }

    /// The vertex inputs (location, type) of the WGSL entry point `entry` of `source`, from
    /// its arguments or the members of its argument structs.
    fn vertex_inputs(source: &str, entry: &str) -> Vec<(u32, wgpu::naga::TypeInner)> {
        use wgpu::naga;
        let module = naga::front::wgsl::parse_str(source).expect("WGSL parses");
        let ep = module
            .entry_points
            .iter()
            .find(|e| e.name == entry)
            .unwrap_or_else(|| panic!("no entry point {entry}"));
        let mut out = Vec::new();
        for arg in &ep.function.arguments {
            match (&arg.binding, &module.types[arg.ty].inner) {
                (Some(naga::Binding::Location { location, .. }), inner) => {
                    out.push((*location, inner.clone()))
                }
                (None, naga::TypeInner::Struct { members, .. }) => {
                    for m in members {
                        if let Some(naga::Binding::Location { location, .. }) = m.binding {
                            out.push((location, module.types[m.ty].inner.clone()));
                        }
                    }
                }
                _ => {}
            }
        }
        out.sort_by_key(|(l, _)| *l);
        out
    }

    /// The WGSL type a vertex format reaches a shader as.
    fn shader_type(format: wgpu::VertexFormat) -> wgpu::naga::TypeInner {
        use wgpu::naga::{Scalar, TypeInner, VectorSize};
        match format {
            wgpu::VertexFormat::Float32x4 => TypeInner::Vector {
                size: VectorSize::Quad,
                scalar: Scalar::F32,
            },
            wgpu::VertexFormat::Float32x3 => TypeInner::Vector {
                size: VectorSize::Tri,
                scalar: Scalar::F32,
            },
            wgpu::VertexFormat::Uint32 => TypeInner::Scalar(Scalar::U32),
            other => panic!("no case for {other:?}"),
        }
    }

    /// Each vertex layout against its Rust struct (an attribute per field, at the field's
    /// offset, of the field's size) and against the vertex shaders that read it (a
    /// `@location` of the attribute's type for each attribute, and no other).
    #[test]
    fn vertex_layouts_match_their_structs_and_shaders() {
        use std::mem::{offset_of, size_of};
        // Per layout, its attributes and the (offset, size) of each field of its struct.
        type Layout<'a> = (&'a [wgpu::VertexAttribute], Vec<(usize, usize)>);
        let rust: [Layout; 3] = [
            (
                &OBJECT_ATTRIBUTES,
                vec![
                    (offset_of!(ObjectVertex, position), size_of::<[f32; 4]>()),
                    (offset_of!(ObjectVertex, normal), size_of::<[f32; 3]>()),
                    (offset_of!(ObjectVertex, material), size_of::<u32>()),
                ],
            ),
            (&POSITION_ATTRIBUTES, vec![(0, size_of::<[f32; 4]>())]),
            (
                &FLIP_ATTRIBUTES,
                vec![
                    (offset_of!(FlipVertex, position), size_of::<[f32; 4]>()),
                    (offset_of!(FlipVertex, plane), size_of::<[f32; 4]>()),
                ],
            ),
        ];
        for (attributes, fields) in &rust {
            assert_eq!(attributes.len(), fields.len());
            for (a, &(offset, size)) in attributes.iter().zip(fields) {
                assert_eq!(
                    (a.offset as usize, a.format.size() as usize),
                    (offset, size),
                    "{a:?}"
                );
            }
        }
        let scene = crate::scene_pass::scene_wgsl();
        let exact = crate::planes_exact::exact_wgsl();
        let paper = crate::planes_paper::paper_wgsl();
        for (attributes, source, entry) in [
            (&OBJECT_ATTRIBUTES[..], &scene, "vs_object"),
            (&POSITION_ATTRIBUTES[..], &scene, "vs_volume"),
            (&FLIP_ATTRIBUTES[..], &exact, "vs_flip"),
            (&FLIP_ATTRIBUTES[..], &paper, "vs_paper"),
        ] {
            let expected: Vec<_> = attributes
                .iter()
                .map(|a| (a.shader_location, shader_type(a.format)))
                .collect();
            assert_eq!(vertex_inputs(source, entry), expected, "{entry}");
        }
    }

    #[test]
    fn order_key_is_the_cosine_seen_from_the_light() {
        let s = DVec3::ZERO;
        let o = DVec3::new(0.0, 0.0, 10.0);
        assert!((geometry::order_key(s, o, DVec3::new(0.0, 0.0, 3.0)) - 1.0).abs() < 1e-15);
        assert!(geometry::order_key(s, o, DVec3::new(3.0, 0.0, 0.0)).abs() < 1e-15);
    }

    #[test]
    fn total_order_bits_sort_as_total_cmp() {
        // Paper mode sorts these bits; any pair they order otherwise than f64::total_cmp
        // would draw two planes in another order than the paper's key says.
        let mut xs = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::from_bits(1),
            -f64::from_bits(1),
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            1.0 - f64::EPSILON,
            -1.0 + f64::EPSILON,
        ];
        // Cosines as the paper's key gives them, a few ulps apart.
        let mut x = 0.999_999_9_f64;
        for _ in 0..20 {
            xs.push(x);
            xs.push(-x);
            x = f64::from_bits(x.to_bits() + 1);
        }
        for a in &xs {
            for b in &xs {
                assert_eq!(
                    total_order_bits(*a).cmp(&total_order_bits(*b)),
                    a.total_cmp(b),
                    "{a:e} against {b:e}"
                );
            }
        }
    }
}
