//! Exponential height fog (docs/math.md §12): a medium whose density falls with height,
//! σt(X) = kt · ρ(X) and σs(X) = Ω kt · ρ(X) with ρ(X) = exp(−(X_y − base)/scale). Height is
//! the world's +y axis; `kt` is the extinction at the height `base`; `scale` is the scale
//! height H (> 0, scene units).
//!
//! **Optical depth in closed form.** Along a line X(s) = P + s ω (|ω| = 1) the height is linear,
//! so ρ(X(s)) = ρ(P) e^{−k s} with k = ω_y / H, and the column ∫_0^ℓ ρ ds is
//! ρ(P) ℓ (1 − e^{−kℓ})/(kℓ). [`HeightFog::column`] evaluates it from the segment's *denser* end,
//! where the factor (1 − e^{−z})/z, z = |k|ℓ ≥ 0, lies in (0, 1] and has no cancellation
//! (`exp_m1`). An infinite ray has the column ρ(P)/k going up (k > 0) and an infinite one level or
//! going down. [`HeightFog::distance_to_column`] inverts it in closed form, which gives the
//! reference renderer its transmittance sampling and the evaluators their tail cut.
//!
//! **In-scattering.** Along a view ray, Γ has no closed form for a point light. [`plan`] cuts a
//! segment into parts on which the integrand is smooth and not too steep:
//! 1. beyond the distance where the view optical depth of the least extinguishing channel
//!    reaches [`TAIL_DEPTHS`], the integrand weighs below e^{−50} (the rest of the ray, however
//!    dense, adds at most Ω e^{−50} of the light's radiance there): cut;
//! 2. where ρ is below e^{−[`DENSITY_WINDOW`]} of its largest value on the segment, the
//!    integrand is negligible: cut (an upward ray that never reaches the tail depth ends here);
//! 3. the rest is cut into equal parts over which ln ρ changes by at most [`PART_SPAN`], and each
//!    of those into parts of equal column over which the view optical depth of the most
//!    extinguishing channel grows by at most [`PART_SPAN`] (up to that channel's own tail depth;
//!    beyond it, of the least extinguishing one), at most [`MAX_PARTS`] in all.
//!
//! Each part is then integrated by Gauss–Legendre, in the φ-form for a point light
//! ([`gl_phi_parts`]; docs/math.md §7a: dx/r² = dφ/h removes the 1/r² peak), and in x for the
//! sun, whose phase angle is constant along the ray ([`sun_height`]; in a fog filling all space
//! with nothing else on the sun's paths the sun's integral even has a closed form,
//! [`sun_height_closed`]). On such a part, ln ρ and τ change by at most
//! 4 and the 16-node rule's error is far below the f32 rounding of the GPU (docs/math.md §12).
//! The cost is countable: 16 nodes per part, at most [`MAX_PARTS`] parts, and a typical ray
//! through a fog of scale height H ≳ its length has one part.

use glam::{DVec3, Vec3};

use crate::{Phase, ScatterError, Segment, SegmentF32};

/// View optical depth beyond which the tail of a segment is cut (e^{−50} ≈ 2e−22).
pub const TAIL_DEPTHS: f64 = 50.0;
/// ln ρ below its largest value on a segment where the segment is cut (e^{−30} ≈ 1e−13).
pub const DENSITY_WINDOW: f64 = 30.0;
/// Largest change of ln ρ, and of the view optical depth, over one part.
pub const PART_SPAN: f64 = 4.0;
/// Parts per segment at most (beyond, the parts grow: see [`plan`]).
pub const MAX_PARTS: usize = 32;
/// Change of ln ρ over a segment above which a point light's segment is also cut around the
/// foot of the perpendicular ([`plan`], step 4).
pub const GEOMETRIC_SPAN: f64 = 0.05;

/// The density profile of an exponential height fog: ρ(X) = exp(−(X_y − base)/scale).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeightFog {
    base: f64,
    scale: f64,
}

impl HeightFog {
    /// The profile with density 1 at height `base` (finite) and the scale height `scale`
    /// (finite, > 0: the height over which the density falls by e).
    pub fn new(base: f64, scale: f64) -> Result<HeightFog, ScatterError> {
        if !base.is_finite() {
            return Err(ScatterError::InvalidValue {
                field: "base height",
                value: base,
                requirement: "finite",
            });
        }
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ScatterError::InvalidValue {
                field: "scale height",
                value: scale,
                requirement: "finite and > 0",
            });
        }
        Ok(HeightFog { base, scale })
    }

    /// The height at which the density is 1 (the medium's kt is the extinction there).
    pub fn base(&self) -> f64 {
        self.base
    }

    /// The scale height H.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// ln ρ(P) = −(P_y − base)/H.
    #[inline]
    pub fn log_density(&self, p: DVec3) -> f64 {
        -(p.y - self.base) / self.scale
    }

    /// ρ(P) (may overflow to ∞ far below `base`, which reads as opaque).
    #[inline]
    pub fn density(&self, p: DVec3) -> f64 {
        self.log_density(p).exp()
    }

    /// The column ∫_0^len ρ(P + s ω) ds of a ray from `p` whose unit direction has the y
    /// component `dir_y`; `len` ≥ 0 may be +∞ (then the column is finite only going up).
    pub fn column(&self, p: DVec3, dir_y: f64, len: f64) -> f64 {
        if !(len > 0.0) {
            return 0.0;
        }
        let k = dir_y / self.scale;
        let ln_a = self.log_density(p);
        if len.is_infinite() {
            return if k > 0.0 {
                ln_a.exp() / k
            } else {
                f64::INFINITY
            };
        }
        let z = k * len;
        // From the denser end: ln ρ there is ln_a (going up) or ln_a − z (going down).
        let ln_dense = if z >= 0.0 { ln_a } else { ln_a - z };
        let z = z.abs();
        let factor = if z > 0.0 { -(-z).exp_m1() / z } else { 1.0 };
        ln_dense.exp() * len * factor
    }

    /// The distance s ≥ 0 along the ray of [`HeightFog::column`] at which the column reaches
    /// `c` ≥ 0, or `None` when it never does (a ray going up whose whole column is below `c`).
    pub fn distance_to_column(&self, p: DVec3, dir_y: f64, c: f64) -> Option<f64> {
        if !(c > 0.0) {
            return Some(0.0);
        }
        let k = dir_y / self.scale;
        let ln_a = self.log_density(p);
        if k == 0.0 {
            return Some((c.ln() - ln_a).exp());
        }
        // q = c |k| / ρ(P), in logs (ρ(P) may under- or overflow).
        let ln_q = c.ln() + k.abs().ln() - ln_a;
        if k > 0.0 {
            // ρ(P)(1 − e^{−ks})/k = c  ⇒  s = −ln(1 − q)/k, for q < 1.
            if ln_q >= 0.0 {
                return None;
            }
            Some(-(-ln_q.exp()).ln_1p() / k)
        } else {
            // ρ(P)(e^{|k|s} − 1)/|k| = c  ⇒  s = ln(1 + q)/|k|.
            let ln_1p_q = if ln_q > 36.0 {
                ln_q + (-ln_q).exp()
            } else {
                ln_q.exp().ln_1p()
            };
            Some(ln_1p_q / -k)
        }
    }
}

/// The parts of one segment to integrate ([`plan`]): ascending, contiguous, each of positive
/// length.
#[derive(Clone, Copy, Debug)]
pub struct Parts {
    bounds: [f64; MAX_PARTS + 1],
    len: usize,
}

impl Parts {
    /// The parts as (start, end) pairs along the ray.
    pub fn iter(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.bounds[..self.len]
            .windows(2)
            .map(|w| (w[0], w[1]))
            .filter(|(a, b)| b > a)
    }

    /// How many parts there are (0 for a segment that contributes nothing).
    pub fn count(&self) -> usize {
        self.iter().count()
    }

    fn push(&mut self, x: f64) {
        if self.len < self.bounds.len() {
            self.bounds[self.len] = x;
            self.len += 1;
        }
    }
}

/// The parts of the segment [a, b] (b may be ∞) of the ray `o + x·w` (|w| = 1) in a height
/// fog whose least and largest positive extinctions at the base height are `kt_min` and
/// `kt_max` (see the module documentation). `foot` is (d, h) of a point light (the distance
/// along the ray of the foot of the perpendicular from the light, and the light's distance
/// to the line), or `None` for the sun. The parts cover the part of [a, b] that matters.
#[allow(clippy::too_many_arguments)]
pub fn plan(
    fog: &HeightFog,
    kt_min: f64,
    kt_max: f64,
    o: DVec3,
    w: DVec3,
    a: f64,
    b: f64,
    foot: Option<(f64, f64)>,
) -> Parts {
    let mut parts = Parts {
        bounds: [0.0; MAX_PARTS + 1],
        len: 0,
    };
    if !(b > a) || !(kt_max > 0.0) {
        return parts;
    }
    let k = w.y / fog.scale;
    let start = o + a * w;
    // 1. The tail beyond TAIL_DEPTHS of the least extinguishing channel.
    let mut b = b;
    if let Some(s) = fog.distance_to_column(start, w.y, TAIL_DEPTHS / kt_min) {
        b = b.min(a + s);
    }
    // 2. The density window: ln ρ is linear in x with slope −k.
    let mut a = a;
    if k > 0.0 {
        b = b.min(a + DENSITY_WINDOW / k);
    } else if k < 0.0 && b.is_finite() {
        a = a.max(b - DENSITY_WINDOW / -k);
    }
    if !(b > a) || !b.is_finite() {
        // A level ray to infinity (never cut by 1.) cannot be: its column is infinite.
        return parts;
    }
    parts.push(a);
    parts.push(b);
    // 3. Equal parts in ln ρ.
    let span = k.abs() * (b - a);
    let n_rho = ((span / PART_SPAN).ceil() as usize).clamp(1, MAX_PARTS);
    let step = (b - a) / n_rho as f64;
    for i in 1..n_rho {
        parts.push(a + i as f64 * step);
    }
    // 4. Around a point light's foot, where the φ-form crowds far parts of the ray into a
    //    small angle: at d and d ± h·4^j, so that no part spans more than a factor 4 in its
    //    distance to the foot (then ρ is smooth in φ on every part).
    if let Some((d, h)) = foot
        && span > GEOMETRIC_SPAN
    {
        if d > a && d < b {
            parts.push(d);
        }
        let mut r = h;
        while r < (b - a) + (d - a).abs() + (b - d).abs() {
            for x in [d - r, d + r] {
                if x > a && x < b {
                    parts.push(x);
                }
            }
            r *= 4.0;
        }
    }
    let n = parts.len;
    parts.bounds[..n].sort_unstable_by(f64::total_cmp);
    // 5. Parts of equal column where the view optical depth grows by more than PART_SPAN: in
    //    the most extinguishing channel up to its own tail depth (beyond it that channel
    //    weighs below e^{−50}), in the least extinguishing one after that.
    let column_total = fog.column(start, w.y, b - a);
    let depth_of = |c_from_a: f64, c: f64| {
        let fast = (TAIL_DEPTHS / kt_max - c_from_a).clamp(0.0, c);
        kt_max * fast + kt_min * (c - fast)
    };
    let total_depth = depth_of(0.0, column_total);
    if total_depth > PART_SPAN {
        let room = MAX_PARTS + 1 - n;
        let depth_span = PART_SPAN.max(total_depth / room.max(1) as f64);
        let mut c_from_a = 0.0;
        for i in 0..n - 1 {
            let (pa, pb) = (parts.bounds[i], parts.bounds[i + 1]);
            let p0 = o + pa * w;
            let c_part = fog.column(p0, w.y, pb - pa);
            let depth = depth_of(c_from_a, c_part);
            let m = (depth / depth_span).ceil() as usize;
            // Equal steps in depth, mapped back to the column (depth_of is piecewise linear).
            for j in 1..m {
                let target = j as f64 * depth / m as f64;
                let fast = (TAIL_DEPTHS / kt_max - c_from_a).clamp(0.0, c_part);
                let c_at = if target <= kt_max * fast {
                    target / kt_max
                } else {
                    fast + (target - kt_max * fast) / kt_min
                };
                if let Some(s) = fog.distance_to_column(p0, w.y, c_at)
                    && pa + s < pb
                {
                    parts.push(pa + s);
                }
            }
            c_from_a += c_part;
        }
        let n = parts.len;
        parts.bounds[..n].sort_unstable_by(f64::total_cmp);
    }
    parts
}

/// ∫ p(α(x)) f(x) / r(x)² dx over the parts, for the light at `s` and the ray `o + x·w`
/// (|w| = 1): Gauss–Legendre in the φ-form on each part (`nodes`, `weights` on [−1, 1]), with
/// α(x) the phase angle (cos α = the cosine between the light's travel direction and ω) and
/// r(x) = |X(x) − S|. `f(x, X(x))` gives the rest of the integrand per channel (density,
/// transmittances, emission).
#[allow(clippy::too_many_arguments)]
pub fn gl_phi_parts(
    nodes: &[f64],
    weights: &[f64],
    phase: &Phase,
    o: DVec3,
    w: DVec3,
    s: DVec3,
    parts: impl Iterator<Item = (f64, f64)>,
    mut f: impl FnMut(f64, DVec3) -> [f64; 3],
) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (a, b) in parts {
        let seg = Segment::new(0.0, o, w, a, b, s);
        let sum = crate::gl::phi_rule(&seg, phase, nodes, weights, |n| {
            let x = n.x(&seg).clamp(a, b);
            f(x, o + x * w)
        });
        for c in 0..3 {
            out[c] += sum[c] / seg.h;
        }
    }
    out
}

/// Γ of a point light at `s` over [a, b] of the ray `o + x·w` (|w| = 1, camera at x = 0) in a
/// height fog filling all space, extinction `kt` at the base height: ∫ p ρ e^{−τ(O, X) − τ(X, S)}
/// / r² dx with the closed-form optical depths, by 16-node Gauss–Legendre on the parts of [`plan`]
/// (without σs I, like [`crate::gamma`]).
#[allow(clippy::too_many_arguments)]
pub fn gamma_height(
    phase: &Phase,
    kt: f64,
    fog: &HeightFog,
    o: DVec3,
    w: DVec3,
    a: f64,
    b: f64,
    s: DVec3,
) -> f64 {
    use crate::constants::{GL16_NODES, GL16_WEIGHTS};
    if !(kt > 0.0) {
        return 0.0;
    }
    let v = s - o;
    let foot = (v.dot(w), v.cross(w).length().max(crate::H_MIN));
    let parts = plan(fog, kt, kt, o, w, a, b, Some(foot));
    let tau_a = kt * fog.column(o, w.y, a);
    let start = o + a * w;
    gl_phi_parts(
        &GL16_NODES,
        &GL16_WEIGHTS,
        phase,
        o,
        w,
        s,
        parts.iter(),
        |x, p| {
            let to_s = s - p;
            let r = to_s.length();
            let tau_s = if r > 0.0 {
                kt * fog.column(p, to_s.y / r, r)
            } else {
                0.0
            };
            let tau_o = tau_a + kt * fog.column(start, w.y, x - a);
            [(fog.log_density(p) - tau_o - tau_s).exp(); 3]
        },
    )[0]
}

/// The sun's in-scattering integral over [a, b] of the ray `o + x·w` (camera at x = 0) in a
/// height fog filling all space, extinction `kt` at the base height, for sunlight arriving from
/// the unit direction `toward` (pointing at the sun): ∫ ρ e^{−τ(O, X) − τ_sun(X)} dx with
/// τ_sun(X) = kt ρ(X) H / toward_y (∞ for a sun at or below the horizon), by 16-node
/// Gauss–Legendre on the parts of [`plan`]. Without σs E p, which are constant along the ray.
#[allow(clippy::too_many_arguments)]
pub fn sun_height(
    kt: f64,
    fog: &HeightFog,
    o: DVec3,
    w: DVec3,
    a: f64,
    b: f64,
    toward: DVec3,
) -> f64 {
    use crate::constants::{GL16_NODES, GL16_WEIGHTS};
    if !(kt > 0.0) || !(toward.y > 0.0) {
        return 0.0;
    }
    let parts = plan(fog, kt, kt, o, w, a, b, None);
    let tau_a = kt * fog.column(o, w.y, a);
    let start = o + a * w;
    let mut out = 0.0;
    for (pa, pb) in parts.iter() {
        let (mid, half) = (0.5 * (pa + pb), 0.5 * (pb - pa));
        let mut sum = 0.0;
        for (&xn, &wt) in GL16_NODES.iter().zip(&GL16_WEIGHTS) {
            let x = mid + half * xn;
            let p = o + x * w;
            let ln_rho = fog.log_density(p);
            let tau_sun = kt * ln_rho.exp() * fog.scale / toward.y;
            let tau_o = tau_a + kt * fog.column(start, w.y, x - a);
            sum += wt * (ln_rho - tau_o - tau_sun).exp();
        }
        out += sum * half;
    }
    out
}

/// The sun's in-scattering integral in closed form over a stretch [a, b] of a view ray inside a
/// height fog that fills all space, when nothing else lies on the sun's paths:
/// ∫_a^b ρ e^{−τ(O, X) − τ_sun(X)} dx with τ_sun(X) = kt ρ(X) H / t_up. Along the ray,
/// d(τ + τ_sun)/dx = kt ρ (1 − ω_y / t_up), a constant times ρ, so with c = kt (1 − ω_y/t_up),
/// ΔE = c · C(a, b) and T(a) = e^{−τ(O, X(a)) − τ_sun(X(a))}:
///
///   ∫ = T(a) · C(a, b) · (1 − e^{−ΔE}) / ΔE = T(b) · C(a, b) · (e^{ΔE} − 1) / ΔE,
///
/// evaluated from the end with the larger transmittance (T(a) for ΔE ≥ 0, T(b) = T(a) e^{−ΔE}
/// for a ray climbing more steeply than the sun, where T(a) may underflow while T(b) does not),
/// so the factor lies in (0, 1]; T(a)/c for an infinite column (c > 0 there: a level or
/// descending ray). `ln_t_a` is ln T(a), `column` C(a, b) (may be ∞), `dir_y` = ω_y and `t_up`
/// the sun direction's y (> 0).
pub fn sun_height_closed(kt: f64, ln_t_a: f64, column: f64, dir_y: f64, t_up: f64) -> f64 {
    if !(ln_t_a > f64::NEG_INFINITY) || !(column > 0.0) || !(t_up > 0.0) {
        return 0.0;
    }
    let c = kt * (1.0 - dir_y / t_up);
    if column.is_infinite() {
        return if c > 0.0 { ln_t_a.exp() / c } else { 0.0 };
    }
    let de = c * column;
    if de == 0.0 {
        return ln_t_a.exp() * column;
    }
    let (ln_t, z) = if de > 0.0 {
        (ln_t_a, de)
    } else {
        (ln_t_a - de, -de)
    };
    ln_t.exp() * column * (-(-z).exp_m1() / z)
}

/// [`gamma_height`] in single precision, node for node as the WGSL evaluator
/// (`gamma_height_gl16` in crepuscular-gpu's gamma.wgsl) computes it, for the accuracy study.
/// The parts are planned in f64 (where the breakpoints fall changes the integral only within
/// the rule's error; the GPU plans them in f32). An invalid profile gives 0.
#[allow(clippy::too_many_arguments)]
pub fn gamma_height_f32(
    phase: &Phase,
    kt: f32,
    base: f32,
    scale: f32,
    o: Vec3,
    w: Vec3,
    a: f32,
    b: f32,
    s: Vec3,
) -> f32 {
    use crate::constants::{GL16_NODES, GL16_WEIGHTS};
    if !(kt > 0.0) {
        return 0.0;
    }
    let fog = HeightFog32 { base, scale };
    let mut out = 0.0f32;
    let tau_a = kt * fog.column(o, w.y, a);
    let start = o + a * w;
    // The parts are planned in f64 (where they fall does not change the integral; the GPU
    // plans them in f32), and integrated in f32.
    let Ok(fog64) = HeightFog::new(f64::from(base), f64::from(scale)) else {
        return 0.0;
    };
    let (o64, w64, s64) = (o.as_dvec3(), w.as_dvec3(), s.as_dvec3());
    let v = s64 - o64;
    let foot = (v.dot(w64), v.cross(w64).length().max(crate::H_MIN));
    let k = f64::from(kt);
    let parts = plan(
        &fog64,
        k,
        k,
        o64,
        w64,
        f64::from(a),
        f64::from(b),
        Some(foot),
    );
    for (pa, pb) in parts.iter().map(|(x, y)| (x as f32, y as f32)) {
        let seg = SegmentF32::new(0.0, o, w, pa, pb, s);
        let [sum] = crate::gl::phi_rule_f32(&seg, phase, &GL16_NODES, &GL16_WEIGHTS, |n| {
            let x = n.x(&seg).clamp(pa, pb);
            let q = o + x * w;
            let to_s = s - q;
            let r = to_s.length();
            let tau_s = if r > 0.0 {
                kt * fog.column(q, to_s.y / r, r)
            } else {
                0.0
            };
            let tau_o = tau_a + kt * fog.column(start, w.y, x - a);
            [(fog.log_density(q) - tau_o - tau_s).exp()]
        });
        out += sum / seg.h;
    }
    out
}

/// The f32 twin of [`HeightFog`]'s column (what the GPU computes at every node).
#[derive(Clone, Copy)]
struct HeightFog32 {
    base: f32,
    scale: f32,
}

impl HeightFog32 {
    fn log_density(&self, p: Vec3) -> f32 {
        -(p.y - self.base) / self.scale
    }

    fn column(&self, p: Vec3, dir_y: f32, len: f32) -> f32 {
        if !(len > 0.0) {
            return 0.0;
        }
        let k = dir_y / self.scale;
        let ln_a = self.log_density(p);
        if len.is_infinite() {
            return if k > 0.0 {
                ln_a.exp() / k
            } else {
                f32::INFINITY
            };
        }
        let z = k * len;
        let ln_dense = if z >= 0.0 { ln_a } else { ln_a - z };
        let z = z.abs();
        let factor = if z > 0.0 { -(-z).exp_m1() / z } else { 1.0 };
        ln_dense.exp() * len * factor
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadrature::integrate;

    fn fog(scale: f64) -> HeightFog {
        HeightFog::new(0.5, scale).unwrap()
    }

    #[test]
    fn column_matches_numerical_integration_on_horizontal_vertical_and_oblique_lines() {
        // Target 1e-7 relative (issue 11): the closed form is exact; the adaptive GK15
        // integration is asked for 1e-13, so the bound is the rounding of exp over a few
        // ulps of the exponent (|ln ρ| ≤ 60 here: 60 · 2.2e-16 ≈ 1e-14).
        let dirs = [
            DVec3::X,
            DVec3::Y,
            -DVec3::Y,
            DVec3::new(1.0, 0.3, 0.2).normalize(),
            DVec3::new(0.2, -0.9, 0.1).normalize(),
            DVec3::new(1.0, 1e-7, 0.0).normalize(),
        ];
        for scale in [0.1, 1.0, 7.0, 100.0] {
            let f = fog(scale);
            for p in [DVec3::new(0.0, -0.5, 1.0), DVec3::new(2.0, 3.0, -1.0)] {
                for w in dirs {
                    for len in [1e-3, 0.7, 3.0, 5.0] {
                        let closed = f.column(p, w.y, len);
                        let (num, _) = integrate(|s| f.density(p + s * w), &[0.0, len], 1e-13);
                        let rel = (closed - num).abs() / num;
                        assert!(
                            rel < 1e-7,
                            "H {scale} p {p} w {w} len {len}: {closed} vs {num}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn infinite_columns_and_their_inverse() {
        let f = fog(2.0);
        let p = DVec3::new(0.0, 1.0, 0.0);
        let up = DVec3::new(0.6, 0.8, 0.0);
        // ρ(P)/k going up; ∞ level or going down.
        let expected = f.density(p) * 2.0 / 0.8;
        assert!((f.column(p, up.y, f64::INFINITY) - expected).abs() < 1e-15 * expected);
        assert!(f.column(p, 0.0, f64::INFINITY).is_infinite());
        assert!(f.column(p, -0.1, f64::INFINITY).is_infinite());
        // distance_to_column inverts column in every direction; beyond the whole column: None.
        for dir_y in [0.8, 0.0, -0.3, -1.0] {
            for c in [1e-6, 0.1, 0.3, 3.0] {
                match f.distance_to_column(p, dir_y, c) {
                    Some(s) => {
                        let back = f.column(p, dir_y, s);
                        assert!((back - c).abs() < 1e-12 * c, "{dir_y} {c}: {back}");
                    }
                    None => assert!(dir_y > 0.0 && c >= expected, "{dir_y} {c}"),
                }
            }
        }
        // Far below the base, ρ overflows: the column reads as opaque, not NaN.
        let deep = DVec3::new(0.0, -1e4, 0.0);
        assert!(f.column(deep, 0.5, 1.0).is_infinite());
        assert!(f.distance_to_column(deep, 0.5, 1.0).unwrap() < 1e-300);
    }

    #[test]
    fn bad_profiles_are_errors_naming_the_value() {
        for (base, scale, needle) in [
            (0.0, 0.0, "scale height"),
            (0.0, -1.0, "scale height"),
            (0.0, f64::NAN, "scale height"),
            (f64::INFINITY, 1.0, "base height"),
        ] {
            let msg = HeightFog::new(base, scale).unwrap_err().to_string();
            assert!(msg.contains(needle), "{msg}");
        }
    }

    #[test]
    fn plan_parts_are_contiguous_and_bounded() {
        let f = fog(0.1);
        // A steep ray down through a thin fog layer: the density varies by e^{100} over it.
        let o = DVec3::new(0.0, 10.0, 0.0);
        let w = DVec3::new(0.1, -1.0, 0.0).normalize();
        let parts = plan(&f, 0.5, 0.5, o, w, 0.0, 12.0, None);
        let v: Vec<(f64, f64)> = parts.iter().collect();
        assert!(!v.is_empty() && v.len() <= MAX_PARTS);
        for pair in v.windows(2) {
            assert_eq!(pair[0].1, pair[1].0);
        }
        // The window keeps the dense end only: ln ρ over the kept range spans ≤ 30.
        let (start, end) = (v[0].0, v.last().unwrap().1);
        assert!(end <= 12.0 && start > 0.0);
        let span = f.log_density(o + end * w) - f.log_density(o + start * w);
        assert!(span <= DENSITY_WINDOW + 1e-9, "{span}");
        // Homogeneous-like fog (H huge), thin: one part.
        assert_eq!(
            plan(&fog(1e6), 0.1, 0.1, o, w, 0.0, 5.0, Some((1.0, 0.1))).count(),
            1
        );
    }
}
