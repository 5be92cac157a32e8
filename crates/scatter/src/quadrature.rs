//! Adaptive quadrature: the ground truth every other evaluator is tested against.
//!
//! A globally adaptive Gauss–Kronrod 7/15 scheme (QUADPACK QAG with breakpoints, Piessens et
//! al. 1983): the panel with the largest error estimate |K15 − G7| is bisected until the sum of
//! estimates is below `epsrel` times the integral. |K15 − G7| overestimates the K15 error of a
//! smooth panel by many orders of magnitude, so the requested 1e−12 yields results correct to
//! about rounding.
//!
//! J is integrated over δ = φ_a − φ (docs/math.md §3, §7a) with the cancellation-free exponent
//! cot(φ/2) − t_a = sin((φ_a − φ)/2)/(sin(φ/2) sin(φ_a/2)) and initial breakpoints at the
//! kernel's features (docs/math.md §8): optical depths u(t − t_a) ∈ {1/2, 2, 8, 32} (which near
//! φ = 0 are also the backward boundary layer of width ≈ 2u), the forward peak at angular
//! distances k(1 − |g|) from φ = π (HG) or from φ = 0 (HG with g < 0), the Mie lobes' widths, and
//! θ = 0 (the foot T). An independent x-domain integral of eq. (1) is provided as a cross-check
//! ([`gamma_x_domain`]).

use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::PI;

use crate::constants::{G7_W, GK15_WK, GK15_X};
use crate::{Phase, Segment};

/// Relative tolerance requested from the adaptive integrator by [`j_quadrature`].
pub const QUADRATURE_EPSREL: f64 = 1e-12;
const MAX_PANELS: usize = 20_000;

fn gk15(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let c = 0.5 * (a + b);
    let hl = 0.5 * (b - a);
    let fc = f(c);
    let mut rk = fc * GK15_WK[7];
    let mut rg = fc * G7_W[3];
    for j in 0..7 {
        let x = hl * GK15_X[j];
        let s = f(c - x) + f(c + x);
        rk += GK15_WK[j] * s;
        if j % 2 == 1 {
            rg += G7_W[j / 2] * s;
        }
    }
    (rk * hl, ((rk - rg) * hl).abs())
}

struct Panel {
    a: f64,
    b: f64,
    value: f64,
    err: f64,
}

impl PartialEq for Panel {
    fn eq(&self, other: &Self) -> bool {
        self.err.total_cmp(&other.err) == Ordering::Equal
    }
}
impl Eq for Panel {}
impl PartialOrd for Panel {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Panel {
    fn cmp(&self, other: &Self) -> Ordering {
        self.err.total_cmp(&other.err)
    }
}

/// ∫ f over `[points[0], points[last]]` with `points` as initial breakpoints (ascending), to
/// relative accuracy `epsrel` (estimated). Returns (value, error estimate).
pub fn integrate(f: impl Fn(f64) -> f64, points: &[f64], epsrel: f64) -> (f64, f64) {
    let mut heap = BinaryHeap::new();
    let (mut total, mut err) = (0.0, 0.0);
    for w in points.windows(2) {
        if w[1] > w[0] {
            let (value, e) = gk15(&f, w[0], w[1]);
            total += value;
            err += e;
            heap.push(Panel {
                a: w[0],
                b: w[1],
                value,
                err: e,
            });
        }
    }
    while err > epsrel * total.abs() && heap.len() < MAX_PANELS {
        let Some(p) = heap.pop() else { break };
        let m = 0.5 * (p.a + p.b);
        if m <= p.a || m >= p.b {
            heap.push(p);
            break;
        }
        let (v1, e1) = gk15(&f, p.a, m);
        let (v2, e2) = gk15(&f, m, p.b);
        total += v1 + v2 - p.value;
        err += e1 + e2 - p.err;
        heap.push(Panel {
            a: p.a,
            b: m,
            value: v1,
            err: e1,
        });
        heap.push(Panel {
            a: m,
            b: p.b,
            value: v2,
            err: e2,
        });
    }
    // Re-sum to remove the drift of the running updates.
    let total: f64 = heap.iter().map(|p| p.value).sum();
    let err: f64 = heap.iter().map(|p| p.err).sum();
    (total, err)
}

/// φ and ψ = π − φ at angular distance δ ∈ [0, Δ] from the segment start, each measured from
/// the nearer end so that neither loses relative precision.
#[inline]
pub(crate) fn phi_psi_at(seg: &Segment, delta: f64) -> (f64, f64) {
    if delta <= 0.5 * seg.delta {
        (seg.phi_a - delta, seg.psi_a + delta)
    } else {
        let back = seg.delta - delta;
        (seg.phi_b + back, seg.psi_b - back)
    }
}

/// The kernel of J at angular distance δ = φ_a − φ from the start: p(w, w̄) e^{−u(cot(φ/2) − t_a)}.
#[inline]
pub(crate) fn kernel_delta(seg: &Segment, phase: &Phase, delta: f64) -> f64 {
    let (phi, psi) = phi_psi_at(seg, delta);
    let s = (0.5 * phi).sin();
    let c = (0.5 * psi).sin();
    let dt = (0.5 * delta).sin() / (s * seg.sin_half_phi_a);
    phase.eval_w(s * s, c * c) * (-seg.u * dt).exp()
}

/// Initial breakpoints in φ for J over [φ_b, φ_a], ascending, ends included.
pub(crate) fn phi_breakpoints(seg: &Segment, phase: &Phase) -> Vec<f64> {
    let (lo, hi) = (seg.phi_b, seg.phi_a);
    let mut pts = vec![lo, hi, 0.5 * PI];
    if seg.u > 0.0 {
        for m in [0.5, 2.0, 8.0, 32.0] {
            let t = seg.t_a + m / seg.u;
            pts.push(2.0 * 1f64.atan2(t));
        }
    }
    let widths: &[f64] = match *phase {
        Phase::HenyeyGreenstein { g } => &[0.5 * (1.0 - g.abs()), 2.0 * (1.0 - g.abs())],
        Phase::HazyMie => &[0.3, 1.0],
        Phase::MurkyMie => &[0.15, 0.5],
        _ => &[],
    };
    let backward = matches!(*phase, Phase::HenyeyGreenstein { g } if g < 0.0);
    for &w in widths {
        pts.push(if backward { w } else { PI - w });
    }
    pts.retain(|&p| p >= lo && p <= hi);
    pts.sort_by(f64::total_cmp);
    pts.dedup();
    pts
}

/// J of the segment by adaptive quadrature over δ = φ_a − φ ∈ [0, Δ] (the segment's own
/// angular width, known without cancellation). Returns (J, error estimate).
pub fn j_quadrature(seg: &Segment, phase: &Phase) -> (f64, f64) {
    if seg.delta.is_nan() || seg.delta <= 0.0 {
        return (0.0, 0.0);
    }
    let mut pts: Vec<f64> = phi_breakpoints(seg, phase)
        .into_iter()
        .map(|phi| (seg.phi_a - phi).clamp(0.0, seg.delta))
        .chain([0.0, seg.delta])
        .collect();
    pts.sort_by(f64::total_cmp);
    pts.dedup();
    integrate(
        |delta| kernel_delta(seg, phase, delta),
        &pts,
        QUADRATURE_EPSREL,
    )
}

/// Γ over [x_a, x_b] by direct adaptive quadrature of eq. (1) in x,
/// ∫ p(cos α) e^{−kt(r + x)}/r² dx with r = √((x − d)² + h²), cos α = −(x − d)/r — an
/// independent cross-check of the θ/φ-forms (no change of variables).
pub fn gamma_x_domain(phase: &Phase, kt: f64, d: f64, h: f64, x_a: f64, x_b: f64) -> f64 {
    let h = h.max(crate::H_MIN);
    if x_b.is_nan() || x_b <= x_a {
        return 0.0;
    }
    let f = |x: f64| {
        let e = x - d;
        let r = e.hypot(h);
        // w̄ = (1 − μ)/2 without cancellation at the forward peak (e → −∞).
        let w_bar = if e < 0.0 {
            0.5 * h * h / (r * (r - e))
        } else {
            0.5 * (1.0 + e / r)
        };
        let w = if e > 0.0 {
            0.5 * h * h / (r * (r + e))
        } else {
            0.5 * (1.0 - e / r)
        };
        phase.eval_w(w, w_bar) * (-kt * (r + x)).exp() / (r * r)
    };
    let mut pts = vec![x_a, x_b];
    for k in [-100.0, -10.0, -3.0, -1.0, 0.0, 1.0, 3.0, 10.0, 100.0] {
        pts.push(d + k * h);
    }
    if kt > 0.0 {
        for m in [1.0, 4.0, 16.0] {
            pts.push(x_a + m / kt);
        }
    }
    pts.retain(|&p| p >= x_a && p <= x_b);
    pts.sort_by(f64::total_cmp);
    pts.dedup();
    integrate(f, &pts, QUADRATURE_EPSREL).0
}

/// Γ of a point light at `s` over [x_a, x_b] of the ray `o + x·w` (|w| = 1, camera at x = 0) in
/// a height fog filling all space (extinction `kt` at its base height), by direct adaptive
/// quadrature in x of ∫ p(cos α) ρ e^{−τ(O, X) − τ(X, S)} / r² dx with the closed-form columns
/// of [`crate::HeightFog::column`]: the reference of the height-fog evaluators (no φ-form, no
/// parts). Breakpoints: the foot of the perpendicular and ±1, 3, 10, 100 h around it, every unit
/// of ln ρ along the segment (at most 400), and view optical depths 1/2, 2, 8, 32.
#[allow(clippy::too_many_arguments)]
pub fn gamma_height_x_domain(
    phase: &Phase,
    kt: f64,
    fog: &crate::HeightFog,
    o: glam::DVec3,
    w: glam::DVec3,
    x_a: f64,
    x_b: f64,
    s: glam::DVec3,
) -> f64 {
    if !(x_b > x_a) || !x_b.is_finite() {
        return 0.0;
    }
    let v = s - o;
    let d = v.dot(w);
    let h = v.cross(w).length().max(crate::H_MIN);
    let f = |x: f64| {
        let p = o + x * w;
        let to_s = s - p;
        let r = to_s.length();
        if !(r > 0.0) {
            return 0.0;
        }
        // The light travels along (X − S)/r; the camera looks back along −ω.
        let cos_alpha = (to_s / r).dot(w);
        let tau_o = kt * fog.column(o, w.y, x);
        let tau_s = kt * fog.column(p, to_s.y / r, r);
        phase.eval(cos_alpha) * (fog.log_density(p) - tau_o - tau_s).exp() / (r * r)
    };
    let mut pts = vec![x_a, x_b];
    for k in [-100.0, -10.0, -3.0, -1.0, 0.0, 1.0, 3.0, 10.0, 100.0] {
        pts.push(d + k * h);
    }
    let k = w.y.abs() / fog.scale();
    if k > 0.0 {
        let n = ((k * (x_b - x_a)).ceil() as usize).min(400);
        let step = (x_b - x_a) / n.max(1) as f64;
        pts.extend((1..n).map(|i| x_a + i as f64 * step));
    }
    if kt > 0.0 {
        let start = o + x_a * w;
        for depth in [0.5, 2.0, 8.0, 32.0] {
            if let Some(s) = fog.distance_to_column(start, w.y, depth / kt) {
                pts.push(x_a + s);
            }
        }
    }
    pts.retain(|&p| p >= x_a && p <= x_b);
    pts.sort_by(f64::total_cmp);
    pts.dedup();
    integrate(f, &pts, QUADRATURE_EPSREL).0
}

/// The sun's in-scattering integral over [x_a, x_b] of the ray `o + x·w` (camera at x = 0) in a
/// height fog filling all space, for sunlight from the unit direction `toward`: ∫ ρ e^{−τ(O, X)
/// − τ_sun(X)} dx with τ_sun = kt ρ H / toward_y, by adaptive quadrature in x with breakpoints at
/// every unit of ln ρ (at most 400) and at view optical depths ½, 2, 8, 32: the reference of
/// [`crate::height::sun_height`].
#[allow(clippy::too_many_arguments)]
pub fn sun_height_x_domain(
    kt: f64,
    fog: &crate::HeightFog,
    o: glam::DVec3,
    w: glam::DVec3,
    x_a: f64,
    x_b: f64,
    toward: glam::DVec3,
) -> f64 {
    if !(x_b > x_a) || !x_b.is_finite() || !(toward.y > 0.0) {
        return 0.0;
    }
    let f = |x: f64| {
        let p = o + x * w;
        let ln_rho = fog.log_density(p);
        let tau_sun = kt * ln_rho.exp() * fog.scale() / toward.y;
        (ln_rho - kt * fog.column(o, w.y, x) - tau_sun).exp()
    };
    let mut pts = vec![x_a, x_b];
    let k = w.y.abs() / fog.scale();
    if k > 0.0 {
        let n = ((k * (x_b - x_a)).ceil() as usize).min(400);
        let step = (x_b - x_a) / n.max(1) as f64;
        pts.extend((1..n).map(|i| x_a + i as f64 * step));
    }
    if kt > 0.0 {
        let start = o + x_a * w;
        for depth in [0.5, 2.0, 8.0, 32.0] {
            if let Some(s) = fog.distance_to_column(start, w.y, depth / kt) {
                pts.push(x_a + s);
            }
        }
    }
    pts.retain(|&p| p >= x_a && p <= x_b);
    pts.sort_by(f64::total_cmp);
    pts.dedup();
    integrate(f, &pts, QUADRATURE_EPSREL).0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_known_functions() {
        // ∫_0^π sin = 2; ∫_0^1 √x = 2/3 (endpoint singularity forces refinement);
        // ∫_{-1}^{1} 1/(1e-4 + x²) = 2·atan(100)/0.01 (a sharp interior peak).
        type Case = (Box<dyn Fn(f64) -> f64>, [f64; 2], f64);
        let cases: [Case; 3] = [
            (Box::new(f64::sin), [0.0, PI], 2.0),
            (Box::new(f64::sqrt), [0.0, 1.0], 2.0 / 3.0),
            (
                Box::new(|x: f64| 1.0 / (1e-4 + x * x)),
                [-1.0, 1.0],
                2.0 * 100f64.atan() / 0.01,
            ),
        ];
        for (f, pts, exact) in cases {
            let (v, _) = integrate(f, &pts, 1e-12);
            // Requested 1e−12; allow 1e−11 for the √x endpoint, where |K − G| is a
            // less reliable estimate.
            assert!((v - exact).abs() <= 1e-11 * exact.abs(), "{v} vs {exact}");
        }
    }
}
