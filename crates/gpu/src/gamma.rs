//! Γ in WGSL: the in-scattering of a point light along a view-ray segment, evaluated per pixel
//! or per fragment on the GPU, and a compute pass that evaluates it for a batch of segments.
//!
//! `gamma.wgsl` holds the WGSL twins of crepuscular-scatter's f32 evaluators:
//! * `gamma_gl16`: 16-node Gauss–Legendre in the cancellation-free φ-form (docs/math.md §7a), the
//!   default per-pixel evaluator (max relative error ≤ 2.2e−3 on the visible domain);
//! * `gamma_gl8`: the same with 8 nodes (the budget evaluator);
//! * `gamma_taylor4`: the paper's degree-4 Taylor formula about θ = 0 (its eq. 2, docs/math.md §4);
//! * `gamma_bounded_gl16`: a convex bounded medium with the exact in-medium light path at every
//!   node (docs/math.md §6);
//! * `gamma_height_gl16`: an exponential height fog (docs/math.md §12): the parts of
//!   `scatter::height::plan` planned in f32 (`fog_plan`), Gauss–Legendre in the φ-form on each
//!   with the closed-form columns (`fog_column`) at every node, node for node as
//!   `scatter::height::gamma_height_f32`. The renderer's height-fog pieces use the same plan,
//!   columns and node geometry (world.wgsl `inscatter_piece`).
//!
//! The numbers (Gauss–Legendre nodes and weights, the Taylor coefficient polynomials P_i(u),
//! H_MIN) exist once, in `scatter::constants`: [`library_wgsl`] prepends
//! `scatter::wgsl_constants()` to the WGSL at pipeline-creation time, so no constant is retyped.
//! The phase-dependent Taylor factors come from `scatter::Phase::taylor4_series` through
//! [`PhaseUniform`].
//!
//! [`GammaBatch`] runs `cs_gamma_batch` over a list of [`GammaQuery`]; the tests compare it with
//! `scatter::gamma_gl16_f32` on the accuracy grid (`scatter::accuracy::visible_grid`).
//! [`HeightBatch`] runs `cs_gamma_height_batch` over a list of [`HeightQuery`], compared with
//! `scatter::height::gamma_height_f32` and the f64 reference on `scatter::accuracy::height_grid`.

use glam::Vec3;
use scatter::{ConvexShape, Phase};
use wgpu::util::DeviceExt;

use crate::GpuContext;
use crate::border;
use crate::target::{ReadbackError, read_buffer};

/// The Γ evaluators available in WGSL.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GpuMethod {
    /// 16-node Gauss–Legendre, φ-form, f32 (the default).
    Gl16,
    /// 8-node Gauss–Legendre, φ-form, f32.
    Gl8,
    /// The paper's degree-4 Taylor formula.
    Taylor4,
}

impl GpuMethod {
    /// The code `gamma_batch.wgsl` and the renderer's shaders switch on (`border::EVAL_*`).
    pub fn code(self) -> u32 {
        match self {
            GpuMethod::Gl16 => border::EVAL_GL16,
            GpuMethod::Gl8 => border::EVAL_GL8,
            GpuMethod::Taylor4 => border::EVAL_TAYLOR4,
        }
    }

    /// The name shared with `scatter::Method` (`gl16`, `gl8`, `taylor4`).
    pub fn name(self) -> &'static str {
        match self {
            GpuMethod::Gl16 => "gl16",
            GpuMethod::Gl8 => "gl8",
            GpuMethod::Taylor4 => "taylor4",
        }
    }
}

/// The WGSL library of Γ evaluators: scatter's generated constants, the height-fog plan's
/// constants of `scatter::height`, then `gamma.wgsl`.
pub fn library_wgsl() -> String {
    let mut source = scatter::wgsl_constants();
    source.push_str(&crate::border::wgsl());
    source.push_str(&height_constants_wgsl());
    source.push('\n');
    source.push_str(include_str!("gamma.wgsl"));
    source
}

/// The constants of `scatter::height::plan` as WGSL (`FOG_*`), so that the GPU's plan has the
/// same rules as the CPU's without retyping a number.
fn height_constants_wgsl() -> String {
    use scatter::height::{DENSITY_WINDOW, GEOMETRIC_SPAN, MAX_PARTS, PART_SPAN, TAIL_DEPTHS};
    format!(
        "// Height-fog plan constants (scatter::height).\n\
         const FOG_TAIL_DEPTHS: f32 = {:?};\n\
         const FOG_DENSITY_WINDOW: f32 = {:?};\n\
         const FOG_PART_SPAN: f32 = {:?};\n\
         const FOG_GEOMETRIC_SPAN: f32 = {:?};\n\
         const FOG_MAX_PARTS: u32 = {}u;\n\
         const FOG_MAX_BOUNDS: u32 = {}u;\n",
        TAIL_DEPTHS as f32,
        DENSITY_WINDOW as f32,
        PART_SPAN as f32,
        GEOMETRIC_SPAN as f32,
        MAX_PARTS,
        MAX_PARTS + 1,
    )
}

/// The complete source of the batch compute shader.
pub fn batch_wgsl() -> String {
    let mut source = library_wgsl();
    source.push('\n');
    source.push_str(include_str!("gamma_batch.wgsl"));
    source
}

/// Rust twin of `PhaseParams` in `gamma.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PhaseUniform {
    /// [`border::PHASE_ISOTROPIC`] … [`border::PHASE_MURKY`].
    pub kind: u32,
    /// Henyey–Greenstein asymmetry g (0 for the others).
    pub g: f32,
    /// b4 of the phase's Taylor-4 series.
    pub b4: f32,
    /// Padding.
    pub _pad: f32,
    /// b0..b3 of the phase's Taylor-4 series (`Phase::taylor4_series`).
    pub series: [f32; 4],
}

impl PhaseUniform {
    /// The uniform of `phase`.
    pub fn new(phase: &Phase) -> PhaseUniform {
        let (kind, g) = match *phase {
            Phase::Isotropic => (border::PHASE_ISOTROPIC, 0.0),
            Phase::Rayleigh => (border::PHASE_RAYLEIGH, 0.0),
            Phase::HenyeyGreenstein { g } => (border::PHASE_HG, g as f32),
            Phase::HazyMie => (border::PHASE_HAZY, 0.0),
            Phase::MurkyMie => (border::PHASE_MURKY, 0.0),
        };
        let b = phase.taylor4_series().map(|v| v as f32);
        PhaseUniform {
            kind,
            g,
            b4: b[4],
            _pad: 0.0,
            series: [b[0], b[1], b[2], b[3]],
        }
    }
}

pub use crate::border::MAX_SHAPE_PLANES;

/// Rust twin of `Shape` in `gamma.wgsl`: a convex region as the GPU sees it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ShapeUniform {
    /// 0 unbounded (fills space), 1 sphere, 2 half-spaces.
    pub kind: u32,
    /// Number of used entries of `planes`.
    pub plane_count: u32,
    /// Padding.
    pub _pad: [u32; 2],
    /// Sphere centre (xyz) and radius (w), scene units. For half-spaces: a bounding sphere
    /// (a box's circumsphere), or w = −1 when none is known (a general polyhedron); the
    /// renderer's Taylor-4 path uses it to decide which light paths may meet the medium.
    pub sphere: [f32; 4],
    /// Half-spaces n·x ≤ w: outward unit normal (xyz) and offset (w).
    pub planes: [[f32; 4]; MAX_SHAPE_PLANES],
}

/// Why a convex shape cannot go to the GPU.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ShapeError {
    /// A polyhedron with more half-spaces than the shader holds.
    #[error("convex medium has {planes} planes; the GPU renderer holds at most {max}")]
    TooManyPlanes {
        /// Planes of the shape.
        planes: usize,
        /// [`MAX_SHAPE_PLANES`].
        max: usize,
    },
}

impl ShapeUniform {
    /// A medium that fills all of space.
    pub fn unbounded() -> ShapeUniform {
        ShapeUniform {
            kind: border::SHAPE_UNBOUNDED,
            plane_count: 0,
            _pad: [0; 2],
            sphere: [0.0; 4],
            planes: [[0.0; 4]; MAX_SHAPE_PLANES],
        }
    }

    /// The uniform of a bounded convex shape.
    pub fn new(shape: &ConvexShape) -> Result<ShapeUniform, ShapeError> {
        let mut out = ShapeUniform::unbounded();
        match shape {
            ConvexShape::Sphere { center, radius } => {
                out.kind = border::SHAPE_SPHERE;
                out.sphere = [
                    center.x as f32,
                    center.y as f32,
                    center.z as f32,
                    *radius as f32,
                ];
            }
            ConvexShape::Box { min, max } => {
                out.kind = border::SHAPE_PLANES;
                out.plane_count = 6;
                let (c, r) = (0.5 * (*min + *max), 0.5 * (*max - *min).length());
                out.sphere = [c.x as f32, c.y as f32, c.z as f32, r as f32];
                for axis in 0..3 {
                    let mut n = [0.0f32; 3];
                    n[axis] = 1.0;
                    out.planes[2 * axis] = [n[0], n[1], n[2], max[axis] as f32];
                    n[axis] = -1.0;
                    out.planes[2 * axis + 1] = [n[0], n[1], n[2], -min[axis] as f32];
                }
            }
            ConvexShape::Polyhedron { planes } => {
                if planes.len() > MAX_SHAPE_PLANES {
                    return Err(ShapeError::TooManyPlanes {
                        planes: planes.len(),
                        max: MAX_SHAPE_PLANES,
                    });
                }
                out.kind = border::SHAPE_PLANES;
                out.plane_count = planes.len() as u32;
                out.sphere = [0.0, 0.0, 0.0, -1.0];
                for (slot, (n, offset)) in out.planes.iter_mut().zip(planes) {
                    *slot = [n.x as f32, n.y as f32, n.z as f32, *offset as f32];
                }
            }
        }
        Ok(out)
    }
}

/// One segment to evaluate: Γ over [x_a, x_b] of the ray origin + x·dir for a light at `light`
/// in a medium of extinction `kt`. Rust twin of `GammaQuery` in `gamma_batch.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct GammaQuery {
    /// Camera position O, scene units.
    pub origin: [f32; 3],
    /// Extinction kt per scene unit.
    pub kt: f32,
    /// Unit view direction ω.
    pub dir: [f32; 3],
    /// Segment start, distance from O.
    pub x_a: f32,
    /// Light position S, scene units.
    pub light: [f32; 3],
    /// Segment end, distance from O.
    pub x_b: f32,
}

impl GammaQuery {
    /// A query from glam vectors.
    pub fn new(kt: f32, origin: Vec3, dir: Vec3, x_a: f32, x_b: f32, light: Vec3) -> Self {
        GammaQuery {
            origin: origin.to_array(),
            kt,
            dir: dir.to_array(),
            x_a,
            light: light.to_array(),
            x_b,
        }
    }
}

/// One height-fog segment to evaluate: Γ over [x_a, x_b] of the ray origin + x·dir for a light
/// at `light` in an exponential height fog filling all space, extinction `kt` at the height
/// `base`, scale height `scale` (`scatter::height::gamma_height_f32`). Rust twin of
/// `HeightQuery` in `gamma_batch.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct HeightQuery {
    /// Camera position O, scene units.
    pub origin: [f32; 3],
    /// Extinction kt per scene unit at the base height.
    pub kt: f32,
    /// Unit view direction ω.
    pub dir: [f32; 3],
    /// Segment start, distance from O.
    pub x_a: f32,
    /// Light position S, scene units.
    pub light: [f32; 3],
    /// Segment end, distance from O.
    pub x_b: f32,
    /// The height where the density is 1.
    pub base: f32,
    /// The scale height H (> 0).
    pub scale: f32,
    /// Padding.
    pub _pad: [f32; 2],
}

impl HeightQuery {
    /// A query from glam vectors.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        kt: f32,
        base: f32,
        scale: f32,
        origin: Vec3,
        dir: Vec3,
        x_a: f32,
        x_b: f32,
        light: Vec3,
    ) -> Self {
        HeightQuery {
            origin: origin.to_array(),
            kt,
            dir: dir.to_array(),
            x_a,
            light: light.to_array(),
            x_b,
            base,
            scale,
            _pad: [0.0; 2],
        }
    }
}

/// Rust twin of `BatchParams` in `gamma_batch.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct BatchUniform {
    phase: PhaseUniform,
    method: u32,
    count: u32,
    _pad: [u32; 2],
}

/// Compiles entry point `entry` of the batch shader.
fn batch_pipeline(context: &GpuContext, entry: &str) -> wgpu::ComputePipeline {
    let module = context
        .device
        .create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("gamma_batch.wgsl"),
            source: wgpu::ShaderSource::Wgsl(batch_wgsl().into()),
        });
    context
        .device
        .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry),
            layout: None,
            module: &module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            cache: None,
        })
}

/// Runs `pipeline` over `count` queries (`queries`, bound at `binding`) and reads back one f32
/// per query.
fn run_batch(
    context: &GpuContext,
    pipeline: &wgpu::ComputePipeline,
    uniform: BatchUniform,
    queries: &[u8],
    binding: u32,
) -> Result<Vec<f32>, ReadbackError> {
    let count = uniform.count as usize;
    if count == 0 {
        return Ok(Vec::new());
    }
    let device = &context.device;
    let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("gamma batch params"),
        contents: bytemuck::bytes_of(&uniform),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("gamma batch queries"),
        contents: queries,
        usage: wgpu::BufferUsages::STORAGE,
    });
    let size = (count * 4) as u64;
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("gamma batch results"),
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("gamma batch staging"),
        size,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("gamma batch bind group"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: params.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: output.as_entire_binding(),
            },
        ],
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("gamma batch encoder"),
    });
    encoder.push_debug_group("gamma batch");
    {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("gamma batch pass"),
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.dispatch_workgroups((count as u32).div_ceil(64), 1, 1);
    }
    encoder.pop_debug_group();
    encoder.copy_buffer_to_buffer(&output, 0, &staging, 0, size);
    context.queue.submit([encoder.finish()]);
    let bytes = read_buffer(context, &staging)?;
    Ok(bytemuck::cast_slice(&bytes).to_vec())
}

/// The batch compute pass: Γ of many segments with one phase function and one method.
pub struct GammaBatch {
    pipeline: wgpu::ComputePipeline,
}

impl GammaBatch {
    /// Compiles `cs_gamma_batch`.
    pub fn new(context: &GpuContext) -> GammaBatch {
        GammaBatch {
            pipeline: batch_pipeline(context, "cs_gamma_batch"),
        }
    }

    /// Γ (per unit σs and intensity) of every query, in order.
    pub fn evaluate(
        &self,
        context: &GpuContext,
        method: GpuMethod,
        phase: &Phase,
        queries: &[GammaQuery],
    ) -> Result<Vec<f32>, ReadbackError> {
        let uniform = BatchUniform {
            phase: PhaseUniform::new(phase),
            method: method.code(),
            count: queries.len() as u32,
            _pad: [0; 2],
        };
        run_batch(
            context,
            &self.pipeline,
            uniform,
            bytemuck::cast_slice(queries),
            1,
        )
    }
}

/// The batch compute pass of the height-fog evaluator: `gamma_height_gl16` (or its 8-node
/// form) of `gamma.wgsl` for many [`HeightQuery`], the renderer's plan and node arithmetic.
pub struct HeightBatch {
    pipeline: wgpu::ComputePipeline,
}

impl HeightBatch {
    /// Compiles `cs_gamma_height_batch`.
    pub fn new(context: &GpuContext) -> HeightBatch {
        HeightBatch {
            pipeline: batch_pipeline(context, "cs_gamma_height_batch"),
        }
    }

    /// Γ (per unit σs0 and intensity) of every query, in order: [`GpuMethod::Gl16`] or
    /// [`GpuMethod::Gl8`] (the height fog has no Taylor-4 form; it evaluates as `Gl16`).
    pub fn evaluate(
        &self,
        context: &GpuContext,
        method: GpuMethod,
        phase: &Phase,
        queries: &[HeightQuery],
    ) -> Result<Vec<f32>, ReadbackError> {
        let uniform = BatchUniform {
            phase: PhaseUniform::new(phase),
            method: method.code(),
            count: queries.len() as u32,
            _pad: [0; 2],
        };
        run_batch(
            context,
            &self.pipeline,
            uniform,
            bytemuck::cast_slice(queries),
            3,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_uniform_carries_the_taylor_series_of_scatter() {
        let phase = Phase::HenyeyGreenstein { g: 0.7 };
        let u = PhaseUniform::new(&phase);
        let b = phase.taylor4_series();
        assert_eq!(u.kind, 2);
        assert_eq!(u.g, 0.7f32);
        assert_eq!(
            u.series,
            [b[0] as f32, b[1] as f32, b[2] as f32, b[3] as f32]
        );
        assert_eq!(u.b4, b[4] as f32);
    }

    #[test]
    fn box_becomes_six_half_spaces_that_contain_exactly_the_box() {
        let shape = ConvexShape::aabb(
            glam::DVec3::new(-1.0, 0.0, 2.0),
            glam::DVec3::new(1.0, 3.0, 4.0),
        )
        .unwrap();
        let u = ShapeUniform::new(&shape).unwrap();
        assert_eq!((u.kind, u.plane_count), (2, 6));
        let inside = |p: [f32; 3]| {
            u.planes[..6]
                .iter()
                .all(|q| q[0] * p[0] + q[1] * p[1] + q[2] * p[2] <= q[3])
        };
        assert!(inside([0.0, 1.0, 3.0]));
        assert!(inside([1.0, 3.0, 4.0]));
        assert!(!inside([1.1, 1.0, 3.0]));
        assert!(!inside([0.0, -0.1, 3.0]));
        assert!(!inside([0.0, 1.0, 4.5]));
    }

    #[test]
    fn too_many_planes_is_an_error_naming_the_count() {
        let planes: Vec<(glam::DVec3, f64)> = (0..40)
            .map(|i| {
                let a = i as f64 * 0.157;
                (glam::DVec3::new(a.cos(), a.sin(), 0.0), 1.0)
            })
            .collect();
        let shape = ConvexShape::Polyhedron { planes };
        let err = ShapeUniform::new(&shape).unwrap_err();
        assert!(err.to_string().contains("40 planes"), "{err}");
    }
}
