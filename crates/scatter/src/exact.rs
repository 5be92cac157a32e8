//! The exact closed form of J with the complex exponential integral E1 (docs/math.md §7c), for the
//! phase functions that are polynomials in w = (1 + cos α)/2: isotropic, Rayleigh, hazy, murky.
//!
//! In t = cot(φ/2) ∈ (0, ∞): dθ = 2 dt/(1 + t²) and w = 1/(1 + t²), so J is a combination of
//! I_n = ∫_{t_a}^{t_b} e^{−u(t − t_a)} (1 + t²)^{−n} dt (and M_n, the same with a factor t):
//!
//! * isotropic: J = I_1/(2π); Rayleigh: (3/8π)(2I_1 − 4I_2 + 4I_3);
//! * hazy: (I_1 + 9 I_9)/(4π); murky: 33(I_1 + 50 I_33)/(166π).
//!
//! I_1 + i·M_1... precisely, Z = ∫ e^{−u(t − t_a)}/(t − i) dt = M_1 + i I_1 is evaluated with the
//! scaled function G(z) = e^z E1(z) as Z = G(u(t_a − i)) − e^{−u(t_b − t_a)} G(u(t_b − i)),
//! which never overflows. The higher I_n follow from the integration-by-parts recurrence
//!
//! M_n = −([e (1+t²)^{1−n}] + u I_{n−1}) / (2(n−1)),
//! I_{n+1} = ([e t (1+t²)^{−n}] + u M_n + (2n−1) I_n) / (2n),
//!
//! ([·] = value at t_b minus value at t_a, e = e^{−u(t − t_a)}). This upward recurrence is
//! unstable for large u (docs/math.md §7c: hazy reaches an error of 1.9, murky 3e18, for
//! u ≳ 10–50). We therefore carry a first-order bound of the absolute error through the recurrence, starting
//! from the rounding of Z, and [`j_exact`] falls back to adaptive quadrature when the bound
//! exceeds [`EXACT_MAX_REL_ERR_BOUND`] of |J|. Henyey–Greenstein has no such closed form:
//! `exact` evaluates it by adaptive quadrature.
//!
//! E1 is computed by its power series for |z| ≤ 1 and by the modified-Lentz continued
//! fraction e^z E1(z) = 1/(z + 1 − 1²/(z + 3 − 2²/(z + 5 − …))) otherwise (Abramowitz & Stegun
//! 5.1.11 and 5.1.22; Press et al., Numerical Recipes §6.3). Here Re z = u t ≥ 0.

use std::f64::consts::PI;
use std::ops::{Add, Div, Mul, Sub};

use crate::{Phase, Segment};

/// Largest estimated relative error of the closed form that [`j_exact`] accepts before falling
/// back to adaptive quadrature.
pub const EXACT_MAX_REL_ERR_BOUND: f64 = 1e-9;

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// Minimal complex arithmetic for E1 (private; four operations, exp and ln).
#[derive(Clone, Copy, Debug, PartialEq)]
struct C {
    re: f64,
    im: f64,
}

impl C {
    const fn new(re: f64, im: f64) -> C {
        C { re, im }
    }
    fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    fn exp(self) -> C {
        let m = self.re.exp();
        let (s, c) = self.im.sin_cos();
        C::new(m * c, m * s)
    }
    fn ln(self) -> C {
        C::new(self.abs().ln(), self.im.atan2(self.re))
    }
    fn scale(self, s: f64) -> C {
        C::new(self.re * s, self.im * s)
    }
}
impl Add for C {
    type Output = C;
    fn add(self, o: C) -> C {
        C::new(self.re + o.re, self.im + o.im)
    }
}
impl Sub for C {
    type Output = C;
    fn sub(self, o: C) -> C {
        C::new(self.re - o.re, self.im - o.im)
    }
}
impl Mul for C {
    type Output = C;
    fn mul(self, o: C) -> C {
        C::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}
impl Div for C {
    type Output = C;
    fn div(self, o: C) -> C {
        // Smith's algorithm, robust against overflow.
        if o.re.abs() >= o.im.abs() {
            let r = o.im / o.re;
            let den = o.re + o.im * r;
            C::new((self.re + self.im * r) / den, (self.im - self.re * r) / den)
        } else {
            let r = o.re / o.im;
            let den = o.re * r + o.im;
            C::new((self.re * r + self.im) / den, (self.im * r - self.re) / den)
        }
    }
}

/// G(z) = e^z E1(z) for Re z ≥ 0, z ≠ 0.
fn scaled_e1(z: C) -> C {
    if z.abs() <= 1.0 {
        // E1(z) = −γ − ln z − Σ_{k≥1} (−z)^k / (k·k!).
        let mut sum = C::new(0.0, 0.0);
        let mut term = C::new(1.0, 0.0);
        for k in 1..60 {
            term = term * z.scale(-1.0 / k as f64);
            let add = term.scale(1.0 / k as f64);
            sum = sum + add;
            if add.abs() < 1e-17 * sum.abs().max(1e-300) {
                break;
            }
        }
        let e1 = C::new(-EULER_GAMMA, 0.0) - z.ln() - sum;
        z.exp() * e1
    } else {
        // Modified Lentz for 1/(z+1− 1/(z+3− 4/(z+5− …))).
        let tiny = 1e-300;
        let one = C::new(1.0, 0.0);
        let mut b = z + one;
        let mut c = C::new(1.0 / tiny, 0.0);
        let mut d = one / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -((i * i) as f64);
            b = b + C::new(2.0, 0.0);
            d = one / (d.scale(an) + b);
            c = b + one.scale(an) / c;
            let del = c * d;
            h = h * del;
            if (del - one).abs() < 1e-16 {
                break;
            }
        }
        h
    }
}

/// The I_n needed by a phase function, with first-order absolute error bounds.
struct Moments {
    i: Vec<f64>,
    err: Vec<f64>,
}

/// I_1..I_nmax (index 0 unused) of the segment and their error bounds.
fn moments(seg: &Segment, nmax: usize) -> Moments {
    let (u, ta) = (seg.u, seg.t_a);
    // t_b = cot(φ_b/2) = t_a + sin(Δ/2)/(sin(φ_b/2) sin(φ_a/2)) (no cancellation).
    let dtb = (0.5 * seg.delta).sin() / ((0.5 * seg.phi_b).sin() * seg.sin_half_phi_a);
    let tb = ta + dtb;
    let eb = (-u * dtb).exp();
    let eps = f64::EPSILON;
    let (z, ez) = if u > 0.0 {
        let ga = scaled_e1(C::new(u * ta, -u));
        let gb = scaled_e1(C::new(u * tb, -u));
        let z = ga - gb.scale(eb);
        // Rounding of each G (about 8 ulps of its magnitude, series/continued fraction and
        // the exponential) and of the subtraction.
        (z, 8.0 * eps * (ga.abs() + eb * gb.abs()))
    } else {
        // u = 0: I_1 = atan t_b − atan t_a = Δ/2 exactly, M_1 = ½ ln((1 + t_b²)/(1 + t_a²)).
        let m1 = 0.5 * (dtb * (ta + tb) / (1.0 + ta * ta)).ln_1p();
        let z = C::new(m1, 0.5 * seg.delta);
        (z, 4.0 * eps * z.abs())
    };
    let mut i = vec![0.0; nmax + 2];
    let mut m = vec![0.0; nmax + 2];
    let mut ei = vec![0.0; nmax + 2];
    let mut em = vec![0.0; nmax + 2];
    i[1] = z.im;
    m[1] = z.re;
    ei[1] = ez;
    em[1] = ez;
    let (qa, qb) = (1.0 / (1.0 + ta * ta), 1.0 / (1.0 + tb * tb));
    for n in 1..nmax {
        let nf = n as f64;
        if n >= 2 {
            let br = eb * qb.powi(n as i32 - 1) - qa.powi(n as i32 - 1);
            m[n] = -(br + u * i[n - 1]) / (2.0 * (nf - 1.0));
            em[n] = (4.0 * eps * br.abs() + u * ei[n - 1]) / (2.0 * (nf - 1.0))
                + 4.0 * eps * m[n].abs();
        }
        let br = eb * tb * qb.powi(n as i32) - ta * qa.powi(n as i32);
        i[n + 1] = (br + u * m[n] + (2.0 * nf - 1.0) * i[n]) / (2.0 * nf);
        ei[n + 1] = (4.0 * eps * br.abs() + u * em[n] + (2.0 * nf - 1.0) * ei[n]) / (2.0 * nf)
            + 4.0 * eps * i[n + 1].abs();
    }
    Moments { i, err: ei }
}

/// J by the closed form, with its first-order error bound, or `None` for Henyey–Greenstein
/// (no closed form).
pub fn j_closed_form(seg: &Segment, phase: &Phase) -> Option<(f64, f64)> {
    if seg.delta.is_nan() || seg.delta <= 0.0 {
        return Some((0.0, 0.0));
    }
    let (terms, scale): (&[(usize, f64)], f64) = match phase {
        Phase::Isotropic => (&[(1, 1.0)], 1.0 / (2.0 * PI)),
        Phase::Rayleigh => (&[(1, 2.0), (2, -4.0), (3, 4.0)], 3.0 / (8.0 * PI)),
        Phase::HazyMie => (&[(1, 1.0), (9, 9.0)], 1.0 / (4.0 * PI)),
        Phase::MurkyMie => (&[(1, 1.0), (33, 50.0)], 33.0 / (166.0 * PI)),
        Phase::HenyeyGreenstein { .. } => return None,
    };
    let nmax = terms.iter().map(|t| t.0).max().unwrap_or(1);
    let mo = moments(seg, nmax);
    let (mut j, mut e) = (0.0, 0.0);
    for &(n, c) in terms {
        j += c * mo.i[n];
        e += c.abs() * mo.err[n];
    }
    Some((scale * j, scale * e))
}

/// J by the `exact` method: the closed form when its error bound is at most
/// [`EXACT_MAX_REL_ERR_BOUND`] relative, adaptive quadrature otherwise (always for HG).
pub fn j_exact(seg: &Segment, phase: &Phase) -> f64 {
    match j_closed_form(seg, phase) {
        Some((j, e)) if e <= EXACT_MAX_REL_ERR_BOUND * j.abs() => j,
        _ => crate::quadrature::j_quadrature(seg, phase).0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn e1_matches_reference_values() {
        // E1(1) = 0.21938393439552027 (A&S table 5.1), E1(0.5) = 0.5597735947761608,
        // E1(2) = 0.04890051070806112, E1(10) = 4.156968929685324e-6.
        for (x, e1) in [
            (0.5, 0.5597735947761608),
            (1.0, 0.21938393439552027),
            (2.0, 0.04890051070806112),
            (10.0, 4.156968929685324e-6),
        ] {
            let g = scaled_e1(C::new(x, 0.0));
            let got = g.re * (-x).exp();
            // Series/continued fraction converge to ~1e−16; 1e−14 covers the exp rescaling.
            assert!((got - e1).abs() < 1e-14 * e1, "E1({x}) = {got} vs {e1}");
            assert!(g.im.abs() < 1e-15);
        }
        // Continuity across the |z| = 1 switch, off the real axis.
        let a = scaled_e1(C::new(0.6, -0.79999));
        let b = scaled_e1(C::new(0.6, -0.80001));
        // The derivative of G is O(1): a step of 2e−5 moves G by O(2e−5).
        assert!((a - b).abs() < 1e-4, "{a:?} {b:?}");
    }
}
