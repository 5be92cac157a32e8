//! Γ, the in-scattering integral of a point light along a segment of a view ray, by every
//! evaluator; unbounded and bounded convex media.
//!
//! Γ(A→B) = ∫_{x_a}^{x_b} p(cos α) e^{−kt (r(x) + x)} / r(x)² dx for X(x) = O + xω, r = |X − S|,
//! cos α = ((X − S)/r)·(−ω), per unit scattering coefficient and unit intensity (multiply by
//! σs·I for radiance). x is measured from the camera O for every segment, so Γ is additive along
//! the ray and any lit sub-segment is integrated directly (docs/math.md §5). h is clamped to
//! [`crate::H_MIN`].
//!
//! Bounded convex medium M (docs/math.md §6): Γ_M = ∫ p e^{−kt (r_M(X) + x − x_entry)} / r² dx,
//! with r_M(X) = |[X, S] ∩ M| exact at every node ([`RModel::Exact`]) or the paper's constant
//! ([`RModel::ConstantR`]).

use glam::{DVec3, Vec3};

use crate::constants::{GL8_NODES, GL8_WEIGHTS, GL16_NODES, GL16_WEIGHTS, TAYLOR4_EXP_TAN};
use crate::gl::{PhiNode, gamma_taylor4, j_gl_phi, j_gl_phi_f32, phi_rule};
use crate::quadrature::{QUADRATURE_EPSREL, integrate, phi_breakpoints};
use crate::{ConvexShape, Method, Phase, ScatterError, Segment, SegmentF32};

/// Γ over [x_a, x_b] (0 ≤ x_a ≤ x_b) of the ray `origin + x·dir` (|dir| = 1) for a unit point
/// light at `light` in an unbounded medium of extinction `kt`, per unit scattering coefficient:
/// ∫ p(cos α) e^{−kt(r + x)}/r² dx. Inputs are not checked (NaN in, NaN out; never a panic); use
/// [`try_gamma`] for user input. The f32 methods round every input to f32 first and compute
/// in f32 throughout.
#[allow(clippy::too_many_arguments)]
pub fn gamma(
    method: Method,
    phase: &Phase,
    kt: f64,
    origin: DVec3,
    dir: DVec3,
    x_a: f64,
    x_b: f64,
    light: DVec3,
) -> f64 {
    if method.is_f32() {
        let seg = SegmentF32::new(
            kt as f32,
            origin.as_vec3(),
            dir.as_vec3(),
            x_a as f32,
            x_b as f32,
            light.as_vec3(),
        );
        return gamma_segment_f32(method, phase, &seg) as f64;
    }
    let seg = Segment::new(kt, origin, dir, x_a, x_b, light);
    gamma_segment(method, phase, &seg)
}

/// Γ of a prepared f64 segment (f32 methods are evaluated in f32 from the rounded segment
/// scalars).
pub fn gamma_segment(method: Method, phase: &Phase, seg: &Segment) -> f64 {
    match method {
        Method::Taylor4 => gamma_taylor4(seg, phase),
        Method::Gl8 => seg.prefactor() * j_gl_phi(seg, phase, &GL8_NODES, &GL8_WEIGHTS),
        Method::Gl16 => seg.prefactor() * j_gl_phi(seg, phase, &GL16_NODES, &GL16_WEIGHTS),
        Method::Exact => seg.prefactor() * crate::exact::j_exact(seg, phase),
        Method::Quadrature => seg.prefactor() * crate::quadrature::j_quadrature(seg, phase).0,
        Method::LogGl16x2 => seg.prefactor() * crate::logpole::j_log_gl16x2(seg, phase),
        Method::Gl8F32 | Method::Gl16F32 | Method::LogGl16x2F32 => {
            let s = SegmentF32::from_dh(
                seg.kt as f32,
                seg.d as f32,
                seg.h as f32,
                seg.x_a as f32,
                seg.x_b as f32,
            );
            gamma_segment_f32(method, phase, &s) as f64
        }
    }
}

/// J of a prepared f64 segment (Γ = `seg.prefactor()` · J), for the methods that have the
/// φ-form factorisation; Taylor-4 is returned as Γ / prefactor.
pub fn j_segment(method: Method, phase: &Phase, seg: &Segment) -> f64 {
    match method {
        Method::Taylor4 => gamma_taylor4(seg, phase) / seg.prefactor(),
        Method::Gl8 => j_gl_phi(seg, phase, &GL8_NODES, &GL8_WEIGHTS),
        Method::Gl16 => j_gl_phi(seg, phase, &GL16_NODES, &GL16_WEIGHTS),
        Method::Exact => crate::exact::j_exact(seg, phase),
        Method::Quadrature => crate::quadrature::j_quadrature(seg, phase).0,
        Method::LogGl16x2 => crate::logpole::j_log_gl16x2(seg, phase),
        Method::Gl8F32 | Method::Gl16F32 | Method::LogGl16x2F32 => {
            let s = SegmentF32::from_dh(
                seg.kt as f32,
                seg.d as f32,
                seg.h as f32,
                seg.x_a as f32,
                seg.x_b as f32,
            );
            j_segment_f32(method, phase, &s) as f64
        }
    }
}

fn j_segment_f32(method: Method, phase: &Phase, seg: &SegmentF32) -> f32 {
    match method {
        Method::Gl8F32 => j_gl_phi_f32(seg, phase, &GL8_NODES, &GL8_WEIGHTS),
        Method::LogGl16x2F32 => crate::logpole::j_log_gl16x2_f32(seg, phase),
        _ => j_gl_phi_f32(seg, phase, &GL16_NODES, &GL16_WEIGHTS),
    }
}

fn gamma_segment_f32(method: Method, phase: &Phase, seg: &SegmentF32) -> f32 {
    seg.prefactor() * j_segment_f32(method, phase, seg)
}

fn check_vec(field: &'static str, v: DVec3, requirement: &'static str) -> ScatterError {
    ScatterError::InvalidVector {
        field,
        x: v.x,
        y: v.y,
        z: v.z,
        requirement,
    }
}

/// Checks the arguments of [`gamma`]: `kt` finite ≥ 0, finite `origin` and `light`, `dir`
/// finite with |dir| = 1 (within 1e−6), 0 ≤ x_a ≤ x_b finite, valid phase.
pub fn check_gamma_args(
    phase: &Phase,
    kt: f64,
    origin: DVec3,
    dir: DVec3,
    x_a: f64,
    x_b: f64,
    light: DVec3,
) -> Result<(), ScatterError> {
    phase.validate()?;
    if !(kt.is_finite() && kt >= 0.0) {
        return Err(ScatterError::InvalidValue {
            field: "kt",
            value: kt,
            requirement: "finite and >= 0",
        });
    }
    if !origin.is_finite() {
        return Err(check_vec("origin", origin, "finite"));
    }
    if !light.is_finite() {
        return Err(check_vec("light", light, "finite"));
    }
    if !dir.is_finite() || (dir.length() - 1.0).abs() > 1e-6 {
        return Err(check_vec("dir", dir, "finite with unit length"));
    }
    if !(x_a.is_finite() && x_b.is_finite() && x_a >= 0.0 && x_b >= x_a) {
        return Err(ScatterError::InvalidSegment { x_a, x_b });
    }
    Ok(())
}

/// [`gamma`] with every argument checked first.
#[allow(clippy::too_many_arguments)]
pub fn try_gamma(
    method: Method,
    phase: &Phase,
    kt: f64,
    origin: DVec3,
    dir: DVec3,
    x_a: f64,
    x_b: f64,
    light: DVec3,
) -> Result<f64, ScatterError> {
    check_gamma_args(phase, kt, origin, dir, x_a, x_b, light)?;
    Ok(gamma(method, phase, kt, origin, dir, x_a, x_b, light))
}

/// How the light's path inside a bounded medium is modelled (docs/math.md §6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RModel {
    /// r_M(X) = |[X, S] ∩ M| computed exactly at every quadrature node.
    Exact,
    /// The paper's approximation: r_M(X) replaced by a constant R (scene units, ≥ 0), e.g. the
    /// mean distance between the boundary and a point of the medium.
    ConstantR(f64),
}

impl RModel {
    fn name(&self) -> &'static str {
        match self {
            RModel::Exact => "exact path lengths",
            RModel::ConstantR(_) => "constant R",
        }
    }
}

/// Γ in a bounded convex medium: ∫_{x_a}^{x_b} p(cos α) e^{−kt (r_M(X) + x − x_entry)}/r² dx, where
/// [x_a, x_b] is (the caller's clip of) the ray's interval inside `shape`, `x_entry` the ray's
/// entry distance into the shape (0 when the camera is inside), and r_M per `r_model`.
///
/// Gauss–Legendre methods use their nodes in the φ-form; `quadrature` and `exact` use adaptive
/// quadrature (there is no closed form with exact in-medium paths); `taylor4` supports only the
/// paper's [`RModel::ConstantR`], where the kernel becomes p(π/2+θ) e^{−u tan θ} and only the
/// coefficients change (docs/math.md §6). Bounded evaluation runs in f64 for every method; the f32
/// methods use the node counts of their f64 twins. Arguments are checked as in [`try_gamma`]
/// plus `x_entry` finite ≥ 0 and R finite ≥ 0.
#[allow(clippy::too_many_arguments)]
pub fn gamma_bounded(
    method: Method,
    phase: &Phase,
    kt: f64,
    origin: DVec3,
    dir: DVec3,
    x_a: f64,
    x_b: f64,
    light: DVec3,
    shape: &ConvexShape,
    x_entry: f64,
    r_model: RModel,
) -> Result<f64, ScatterError> {
    check_gamma_args(phase, kt, origin, dir, x_a, x_b, light)?;
    if !(x_entry.is_finite() && x_entry >= 0.0) {
        return Err(ScatterError::InvalidValue {
            field: "x_entry",
            value: x_entry,
            requirement: "finite and >= 0",
        });
    }
    if let RModel::ConstantR(r) = r_model
        && !(r.is_finite() && r >= 0.0)
    {
        return Err(ScatterError::InvalidValue {
            field: "R",
            value: r,
            requirement: "finite and >= 0",
        });
    }
    let seg = Segment::new(kt, origin, dir, x_a, x_b, light);
    if seg.delta.is_nan() || seg.delta <= 0.0 {
        return Ok(0.0);
    }
    if method == Method::Taylor4 {
        let RModel::ConstantR(r) = r_model else {
            return Err(ScatterError::Unsupported {
                method: method.name(),
                model: r_model.name(),
                reason: "the degree-4 expansion needs a constant path length R (use a quadrature method)",
            });
        };
        return Ok(taylor4_constant_r(&seg, phase, r, x_entry));
    }
    let transmittance = |x: f64| -> f64 {
        let r_m = match r_model {
            RModel::Exact => shape.segment_length_inside(origin + x * dir, light),
            RModel::ConstantR(r) => r,
        };
        (-kt * (r_m + x - x_entry)).exp()
    };
    let node = |phi: f64| -> f64 {
        let psi = std::f64::consts::PI - phi;
        let (s, c) = (0.5 * phi).sin_cos();
        phase.eval_w(s * s, c * c) * transmittance(PhiNode::x_at(&seg, phi, psi))
    };
    let gl = |nodes: &[f64], weights: &[f64]| {
        let [j] = phi_rule(&seg, phase, nodes, weights, |n| [transmittance(n.x(&seg))]);
        j
    };
    let j = match method {
        Method::Gl8 | Method::Gl8F32 => gl(&GL8_NODES, &GL8_WEIGHTS),
        Method::Gl16 | Method::Gl16F32 => gl(&GL16_NODES, &GL16_WEIGHTS),
        Method::LogGl16x2 | Method::LogGl16x2F32 => {
            // The log-pole node map needs the unbounded kernel's structure; with in-medium
            // path lengths its nodes are used on the bounded integrand as they are.
            crate::logpole::bounded_log_gl16x2(&seg, phase, node)
        }
        Method::Exact | Method::Quadrature | Method::Taylor4 => {
            let mut pts = phi_breakpoints(&seg, phase);
            // Kinks of r_M where the light path changes exit face: add a few uniform points so
            // the adaptive scheme starts from several panels.
            let (lo, hi) = (seg.phi_b, seg.phi_a);
            for k in 1..8 {
                pts.push(lo + (hi - lo) * k as f64 / 8.0);
            }
            pts.sort_by(f64::total_cmp);
            pts.dedup();
            integrate(node, &pts, QUADRATURE_EPSREL).0
        }
    };
    Ok(j / seg.h)
}

/// The paper's bounded-medium formula: Γ ≈ e^{−kt(R − x_entry + d)}/h ·
/// Σ c'_i (θ_b^{i+1} − θ_a^{i+1})/(i+1), c' = phase series ∗ Taylor(e^{−u tan θ}).
fn taylor4_constant_r(seg: &Segment, phase: &Phase, r: f64, x_entry: f64) -> f64 {
    let b = phase.taylor4_series();
    let q = crate::constants::taylor4_polys(&TAYLOR4_EXP_TAN, seg.u);
    let (ta, tb) = (seg.theta_a, seg.theta_b);
    let (mut pa, mut pb, mut sum) = (ta, tb, 0.0);
    for i in 0..5 {
        let ci: f64 = (0..=i).map(|j| b[j] * q[i - j]).sum();
        sum += ci * (pb - pa) / (i as f64 + 1.0);
        pa *= ta;
        pb *= tb;
    }
    (-seg.kt * (r - x_entry + seg.d)).exp() / seg.h * sum
}

/// [`gamma`] for an f32 ray (convenience for renderers holding f32 data): the f32 methods run
/// in f32, the others in f64 from the widened inputs.
#[allow(clippy::too_many_arguments)]
pub fn gamma_f32(
    method: Method,
    phase: &Phase,
    kt: f32,
    origin: Vec3,
    dir: Vec3,
    x_a: f32,
    x_b: f32,
    light: Vec3,
) -> f32 {
    if method.is_f32() {
        let seg = SegmentF32::new(kt, origin, dir, x_a, x_b, light);
        return gamma_segment_f32(method, phase, &seg);
    }
    gamma(
        method,
        phase,
        kt as f64,
        origin.as_dvec3(),
        dir.as_dvec3(),
        x_a as f64,
        x_b as f64,
        light.as_dvec3(),
    ) as f32
}
