//! Study of node placements for the beyond-paper evaluator `log-gl16x2` (module
//! `scatter::logpole`): prints max / p99 / median relative error on `visible_grid(1)` for
//! variants of the log-pole scheme (nodes per panel, truncation depth, log shift κ).
//! `cargo run --release -p crepuscular-scatter --example logpole`
#![allow(clippy::too_many_arguments)]
use rayon::prelude::*;
use scatter::accuracy::{error_stats, relative_error, visible_grid};
use scatter::constants::{GL8_NODES, GL8_WEIGHTS, GL16_NODES, GL16_WEIGHTS};
use scatter::{Method, Phase, Segment, j_segment};
use std::f64::consts::{FRAC_PI_2, PI};

const GL10_N: [f64; 10] = [
    -0.9739065285171717,
    -0.8650633666889845,
    -0.6794095682990244,
    -0.4333953941292472,
    -0.14887433898163122,
    0.14887433898163122,
    0.4333953941292472,
    0.6794095682990244,
    0.8650633666889845,
    0.9739065285171717,
];
const GL10_W: [f64; 10] = [
    0.06667134430868814,
    0.1494513491505806,
    0.21908636251598204,
    0.26926671930999635,
    0.29552422471475287,
    0.29552422471475287,
    0.26926671930999635,
    0.21908636251598204,
    0.1494513491505806,
    0.06667134430868814,
];
const GL12_N: [f64; 12] = [
    -0.9815606342467192,
    -0.9041172563704749,
    -0.7699026741943047,
    -0.5873179542866175,
    -0.3678314989981802,
    -0.1252334085114689,
    0.1252334085114689,
    0.3678314989981802,
    0.5873179542866175,
    0.7699026741943047,
    0.9041172563704749,
    0.9815606342467192,
];
const GL12_W: [f64; 12] = [
    0.04717533638651183,
    0.10693932599531843,
    0.16007832854334622,
    0.20316742672306592,
    0.2334925365383548,
    0.24914704581340277,
    0.24914704581340277,
    0.2334925365383548,
    0.20316742672306592,
    0.16007832854334622,
    0.10693932599531843,
    0.04717533638651183,
];

const GL14_N: [f64; 14] = [
    -0.9862838086968123,
    -0.9284348836635735,
    -0.827201315069765,
    -0.6872929048116855,
    -0.5152486363581541,
    -0.31911236892788974,
    -0.10805494870734367,
    0.10805494870734367,
    0.31911236892788974,
    0.5152486363581541,
    0.6872929048116855,
    0.827201315069765,
    0.9284348836635735,
    0.9862838086968123,
];
const GL14_W: [f64; 14] = [
    0.03511946033175186,
    0.08015808715976021,
    0.12151857068790319,
    0.15720316715819355,
    0.18553839747793782,
    0.2051984637212956,
    0.2152638534631578,
    0.2152638534631578,
    0.2051984637212956,
    0.18553839747793782,
    0.15720316715819355,
    0.12151857068790319,
    0.08015808715976021,
    0.03511946033175186,
];

fn kernel(seg: &Segment, phase: &Phase, phi: f64, psi: f64, delta: f64) -> f64 {
    let s = (0.5 * phi).sin();
    let c = (0.5 * psi).sin();
    let dt = (0.5 * delta).sin() / (s * seg.sin_half_phi_a);
    phase.eval_w(s * s, c * c) * (-seg.u * dt).exp()
}

/// GL on [a, b] of the log variable; `before` = variable is ln ψ, else ln φ.
fn panel(
    seg: &Segment,
    phase: &Phase,
    lo: f64,
    hi: f64,
    before: bool,
    eps: f64,
    nodes: &[f64],
    w: &[f64],
) -> f64 {
    // lo < hi are values of φ.
    let (va, vb) = if before {
        ((PI - hi + eps).ln(), (PI - lo + eps).ln())
    } else {
        ((lo + eps).ln(), (hi + eps).ln())
    };
    let half = 0.5 * (vb - va);
    let mid = 0.5 * (va + vb);
    let mut sum = 0.0;
    for (x, wt) in nodes.iter().zip(w) {
        let e = (mid + half * x).exp();
        let v = e - eps;
        let (phi, psi, delta) = if before {
            (PI - v, v, v - seg.psi_a)
        } else {
            (v, PI - v, seg.phi_a - v)
        };
        sum += wt * e * kernel(seg, phase, phi, psi, delta);
    }
    half * sum
}

fn widths(seg: &Segment, phase: &Phase, kappa: f64, mode: u32) -> (f64, f64) {
    if kappa == 0.0 {
        return (0.0, 0.0);
    }
    let (fw, bw) = match *phase {
        Phase::HenyeyGreenstein { g } if g > 0.0 => (1.0 - g, f64::INFINITY),
        Phase::HenyeyGreenstein { g } if g < 0.0 => (f64::INFINITY, 1.0 + g),
        Phase::MurkyMie => (0.25, f64::INFINITY),
        Phase::HazyMie => (0.7, f64::INFINITY),
        _ => (f64::INFINITY, f64::INFINITY),
    };
    let dec = if seg.u > 0.0 && mode & 1 == 1 {
        2.0 / seg.u
    } else {
        f64::INFINITY
    };
    let f = kappa * fw.min(dec);
    let b = if mode & 2 == 2 {
        kappa * bw.min(2.0 * seg.u)
    } else if bw.is_finite() {
        kappa * bw
    } else {
        0.0
    };
    let f = if f.is_finite() { f } else { 0.0 };
    (f.min(1e6), b.min(1e6))
}

fn j_variant(seg: &Segment, phase: &Phase, variant: u32, cut: f64, kappa: f64, mode: u32) -> f64 {
    let (ef, eb) = widths(seg, phase, kappa, mode);
    if seg.delta <= 0.0 {
        return 0.0;
    }
    let mut lo = seg.phi_b;
    let hi = seg.phi_a;
    if seg.u > 0.0 && cut > 0.0 {
        let t = seg.t_a + cut / seg.u;
        lo = lo.max(2.0 * 1f64.atan2(t));
    }
    let (n, w): (&[f64], &[f64]) = match variant {
        1 => (&GL8_NODES, &GL8_WEIGHTS),
        2 => (&GL12_N, &GL12_W),
        3 => (&GL10_N, &GL10_W),
        4 => (&GL8_NODES, &GL8_WEIGHTS),
        5 => (&GL14_N, &GL14_W),
        _ => (&GL16_NODES, &GL16_WEIGHTS),
    };
    let per_side = if variant == 1 { 2 } else { 1 };
    let mut sides = vec![];
    if lo < FRAC_PI_2 && hi > FRAC_PI_2 {
        sides.push((lo, FRAC_PI_2, false, per_side));
        sides.push((FRAC_PI_2, hi, true, per_side));
    } else if hi <= FRAC_PI_2 {
        sides.push((lo, hi, false, 2 * per_side));
    } else {
        sides.push((lo, hi, true, 2 * per_side));
    }
    let mut total = 0.0;
    for (a, b, before, k) in sides {
        // split [a, b] into k panels evenly in the log variable
        let eps = if before { ef } else { eb };
        let (va, vb) = if before {
            ((PI - b + eps).ln(), (PI - a + eps).ln())
        } else {
            ((a + eps).ln(), (b + eps).ln())
        };
        for i in 0..k {
            let v0 = va + (vb - va) * i as f64 / k as f64;
            let v1 = va + (vb - va) * (i + 1) as f64 / k as f64;
            let (p0, p1) = if before {
                (PI - (v1.exp() - eps), PI - (v0.exp() - eps))
            } else {
                (v0.exp() - eps, v1.exp() - eps)
            };
            let p0 = if (i == 0 && !before) || (i == k - 1 && before) {
                a
            } else {
                p0
            };
            let p1 = if (i == 0 && before) || (i == k - 1 && !before) {
                b
            } else {
                p1
            };
            total += panel(seg, phase, p0, p1, before, eps, n, w);
        }
    }
    total
}

fn main() {
    let grid = visible_grid(1);
    for phase in Phase::study_set() {
        let truth: Vec<f64> = grid
            .par_iter()
            .map(|c| j_segment(Method::Quadrature, &phase, &c.segment()))
            .collect();
        for (variant, cut, kappa, mode) in [(0, 30.0, 0.3, 0), (5, 30.0, 0.3, 0), (2, 30.0, 0.3, 0)]
        {
            let mut errs: Vec<f64> = grid
                .par_iter()
                .zip(&truth)
                .map(|(c, &t)| {
                    relative_error(
                        j_variant(&c.segment(), &phase, variant, cut, kappa, mode),
                        t,
                    )
                })
                .collect();
            let worst = errs
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map(|(i, _)| grid[i])
                .unwrap();
            let s = error_stats(&mut errs);
            println!(
                "{:10} v{variant} cut{cut:3} k{kappa:.1} m{mode} max {:9.2e} p99 {:9.2e} med {:9.2e} worst {:?}",
                phase.name(),
                s.max,
                s.p99,
                s.median,
                worst
            );
        }
    }
}
