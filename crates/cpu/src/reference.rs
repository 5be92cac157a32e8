//! The ground-truth reference renderer: ray casting in BVHs, exact hard shadows, and the
//! single-scattering integral along each view ray estimated by stratified **equiangular
//! sampling** toward each light (Kulla & Fajardo, "Importance Sampling Techniques for Path
//! Tracing in Participating Media", EGSR 2012), with an exact shadow ray and exact optical
//! depths at every sample. It knows nothing of shadow planes.
//!
//! For one light and one media piece [x_a, x_b] of the view ray (crate documentation), with
//! d = (S − O)·ω and h the distance from S to the view line, the substitution x = d + h tan θ
//! gives dx / r² = dθ / h (docs/math.md §3), so
//!
//! ```text
//! ∫ σs I f p V T_S T_O / r² dx = (σs I / h) ∫_{θ_a}^{θ_b} f p V T_S T_O dθ,
//! θ_a = atan((x_a − d)/h), θ_b = atan((x_b − d)/h) (π/2 for x_b = ∞).
//! ```
//!
//! Sampling θ uniformly is the equiangular pdf of Kulla & Fajardo: the 1/r² singularity is
//! removed, and what is left is bounded (p ≤ its peak, f, V, T ≤ 1; f is a soft spot's
//! emission factor, 1 otherwise, and multiplies each sample: the sampling does not follow
//! it). The θ range is cut into M = `spp`/2 equal strata with **two** independent uniform
//! samples in each. The two interleaved half-estimates A (first sample of every stratum) and
//! B (second) are independent, unbiased and identically distributed, so E[(A − B)²] =
//! 2 Var(A) and the variance of the estimate (A + B)/2 is estimated without bias by
//! (A − B)²/4. Summed over pixels this gives
//! the image's own **noise estimate**: the expected relative RMSE of the image against the
//! exact integral, sqrt(Σ (A − B)²/4 / Σ L²) ([`ReferenceOutput::relative_noise`]).
//!
//! Stratification makes the integral near-noiseless where V is smooth along the ray (the error
//! falls as M^{-3/2}); pixels whose ray crosses a shadow boundary keep an error of order
//! 1/M of their in-scattering. The surface term and the ambient fog are evaluated exactly
//! (they are closed forms of the radiance model), so they add no noise. `spp` counts samples
//! per light per media piece of each view ray; anti-aliasing is deliberately absent (one
//! primary ray through each pixel centre, as in the analytic renderer), so images compare per
//! pixel.
//!
//! **Directional lights** (the sun): the phase angle is constant along a view ray, so x is
//! sampled by the view transmittance instead (an exponential pdf in the medium's column, see
//! the doc of `sun`), with the same strata, halves, shadow rays and exact optical depths.
//!
//! **Height fog** (docs/math.md §12): σs carries the density ρ(X), which weighs every
//! equiangular sample of a point light; the sun's samples follow ρ and the transmittance
//! together (the column pdf), so ρ cancels there. Optical depths are the fog's closed-form
//! columns. Nothing of the analytic renderer's parts or quadrature is used.
//!
//! Determinism: sample k of pixel (x, y) is drawn from a PCG stream seeded by
//! (`seed`, pixel index), so an image depends only on the scene, the size, `spp` and `seed`,
//! not on the number of threads. Rows are rendered in parallel with rayon.

use std::sync::atomic::{AtomicUsize, Ordering};

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;

use crate::image::Image;
use crate::world::{PixelRay, World};

/// Options of the reference renderer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceOptions {
    /// Samples of the in-scattering integral per light per media piece of each view ray
    /// (even, ≥ 2; odd values are rounded up). Default 256.
    pub spp: u32,
    /// Seed of the sample streams. Default 0.
    pub seed: u64,
}

impl Default for ReferenceOptions {
    fn default() -> Self {
        ReferenceOptions { spp: 256, seed: 0 }
    }
}

/// What the reference renderer returns.
#[derive(Clone, Debug)]
pub struct ReferenceOutput {
    /// The estimate of the radiance model per pixel.
    pub image: Image,
    /// Per pixel and channel, the estimated standard error of `image` (sqrt of (A − B)²/4, see
    /// the module documentation). Noisy per pixel; meaningful summed over many pixels.
    pub std_error: Image,
    /// Estimated relative RMSE of `image` against the exact radiance model:
    /// sqrt(Σ std_error² / Σ image²) over all pixels and channels.
    pub relative_noise: f64,
    /// The sample count actually used.
    pub spp: u32,
}

/// Renders `world` at `width` × `height` with the reference integrator. `progress` is called
/// with the number of rows finished so far (from worker threads, in no particular order).
pub fn render(
    world: &World,
    width: usize,
    height: usize,
    options: &ReferenceOptions,
    progress: &(dyn Fn(usize) + Sync),
) -> ReferenceOutput {
    let spp = options.spp.max(2).div_ceil(2) * 2;
    let done = AtomicUsize::new(0);
    type Row = (Vec<[f32; 3]>, Vec<[f32; 3]>);
    let rows: Vec<Row> = (0..height)
        .into_par_iter()
        .map(|y| {
            let mut row = Vec::with_capacity(width);
            let mut err = Vec::with_capacity(width);
            for x in 0..width {
                let index = (y * width + x) as u64;
                let mut rng = Pcg64Mcg::seed_from_u64(
                    options.seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15),
                );
                let (l, var) = pixel(world, x, y, width, height, spp, &mut rng);
                row.push(l.map(|v| v as f32));
                err.push(var.map(|v| v.sqrt() as f32));
            }
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            (row, err)
        })
        .collect();
    let mut image = Image::new(width, height);
    let mut std_error = Image::new(width, height);
    for (y, (row, err)) in rows.into_iter().enumerate() {
        image.rgb[y * width..(y + 1) * width].copy_from_slice(&row);
        std_error.rgb[y * width..(y + 1) * width].copy_from_slice(&err);
    }
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for (p, e) in image.rgb.iter().zip(&std_error.rgb) {
        for c in 0..3 {
            num += (e[c] as f64).powi(2);
            den += (p[c] as f64).powi(2);
        }
    }
    let relative_noise = if num == 0.0 { 0.0 } else { (num / den).sqrt() };
    ReferenceOutput {
        image,
        std_error,
        relative_noise,
        spp,
    }
}

/// Radiance and its estimated variance (per channel) of one pixel.
fn pixel(
    world: &World,
    x: usize,
    y: usize,
    width: usize,
    height: usize,
    spp: u32,
    rng: &mut Pcg64Mcg,
) -> ([f64; 3], [f64; 3]) {
    let PixelRay {
        origin: o,
        dir: w,
        pieces,
        base: mut l,
        ..
    } = world.pixel_ray(x, y, width, height);
    let mut var = [0.0; 3];
    let strata = (spp / 2) as usize;
    for (li, light) in world.lights.iter().enumerate() {
        if let geometry::LightSource::Directional(t) = light.source {
            sun(
                world,
                li,
                t,
                light.intensity,
                o,
                w,
                &pieces,
                strata,
                rng,
                &mut l,
                &mut var,
            );
            continue;
        }
        let s = light.position;
        let v = s - o;
        let d = v.dot(w);
        let h = v.cross(w).length().max(scatter::H_MIN);
        for (piece, tau_front) in &pieces {
            let Some(medium) = world.media.medium(piece.medium) else {
                continue;
            };
            let (sigma_s, phase) = (medium.sigma_s(), medium.phase());
            let start = o + piece.x_a * w;
            let theta_a = (piece.x_a - d).atan2(h);
            let theta_b = if piece.x_b.is_infinite() {
                std::f64::consts::FRAC_PI_2
            } else {
                (piece.x_b - d).atan2(h)
            };
            let width_theta = theta_b - theta_a;
            if !(width_theta > 0.0) {
                continue;
            }
            // The two half-estimates A and B of ∫ p V T_S T_O dθ.
            let mut est = [[0.0f64; 3]; 2];
            for k in 0..strata {
                for half in est.iter_mut() {
                    let u: f64 = rng.random();
                    let theta = theta_a + width_theta * (k as f64 + u) / strata as f64;
                    // Rounding of tan may step just outside the piece: clamp, keeping the weight.
                    let xs = (d + h * theta.tan()).clamp(piece.x_a, piece.x_b);
                    if !xs.is_finite() {
                        continue;
                    }
                    let point = o + xs * w;
                    // The spot's emission factor f (1 for point lights and hard spots).
                    let emission = light.emission_toward(point);
                    if !(emission > 0.0) || world.occluded(li, point) {
                        continue;
                    }
                    let to_x = point - s;
                    let r = to_x.length();
                    let cos_alpha = if r > 0.0 { -(to_x / r).dot(w) } else { 1.0 };
                    let p = phase.eval(cos_alpha);
                    let tau_s = world.media.optical_depth(point, s);
                    let tau_in = medium.optical_depth(start, w, xs - piece.x_a);
                    // σs(X) = σs ρ(X): the density weighs the sample (1 for homogeneous media).
                    let ln_rho = medium.log_density(point);
                    for c in 0..3 {
                        let tau_o = tau_front[c] + tau_in[c];
                        half[c] += emission * p * (ln_rho - (tau_s[c] + tau_o)).exp();
                    }
                }
            }
            let scale = width_theta / strata as f64 / h;
            for c in 0..3 {
                let k = sigma_s[c] * light.intensity[c] * scale;
                let (a, b) = (est[0][c] * k, est[1][c] * k);
                l[c] += 0.5 * (a + b);
                var[c] += 0.25 * (a - b) * (a - b);
            }
        }
    }
    (l, var)
}

/// The in-scattering of a directional light (travelling along `t`, irradiance `irradiance`) over
/// the view ray's media pieces, added to `l` with its variance estimate added to `var`.
///
/// The phase angle is constant along the ray (cos α = −t·ω), so each piece's integral is
/// σs E p(cos α) ∫ ρ V T_sun T_O dx (ρ = 1 in a homogeneous medium, a height fog's density
/// otherwise). x is drawn with the pdf ∝ ρ(x) e^{−k C(x)} truncated to the piece, C(x) the
/// column from x_a (x − x_a in a homogeneous medium) and k the least kt of the channels that
/// scatter: the transmittance of that channel times its extinction, by inverting the CDF in
/// closed form (`scatter::HeightFog::distance_to_column`) at stratified uniforms (`strata`
/// strata, two samples each, the same A/B halves as the point lights); each sample weighs
/// V T_sun T_O ρ / pdf with an exact shadow ray toward the sun and the exact optical depth
/// toward it (bounded media and a global height fog, docs/scene-format.md). An infinite piece
/// (a ray that hits nothing in the global medium) is sampled over all of [x_a, ∞).
#[allow(clippy::too_many_arguments)]
fn sun(
    world: &World,
    li: usize,
    t: glam::DVec3,
    irradiance: [f64; 3],
    o: glam::DVec3,
    w: glam::DVec3,
    pieces: &[(crate::media::Piece, [f64; 3])],
    strata: usize,
    rng: &mut Pcg64Mcg,
    l: &mut [f64; 3],
    var: &mut [f64; 3],
) {
    let cos_alpha = -t.dot(w);
    for (piece, tau_front) in pieces {
        let Some(medium) = world.media.medium(piece.medium) else {
            continue;
        };
        let (kt, sigma_s, phase) = (medium.kt(), medium.sigma_s(), medium.phase());
        // σs > 0 implies kt ≥ σs > 0, so k > 0 whenever any channel scatters.
        let k = (0..3)
            .filter(|&c| sigma_s[c] > 0.0)
            .map(|c| kt[c])
            .fold(f64::INFINITY, f64::min);
        if !(k > 0.0 && k.is_finite()) {
            continue;
        }
        let start = o + piece.x_a * w;
        let len = piece.x_b - piece.x_a;
        // The piece's column C (its length for a homogeneous medium), and 1 − e^{−k C}: the
        // truncated exponential's mass in the column variable.
        let column = medium.column(start, w, len);
        let mass = if column.is_infinite() {
            1.0
        } else {
            -(-k * column).exp_m1()
        };
        if !(mass > 0.0) {
            continue;
        }
        let p = phase.eval(cos_alpha);
        let mut est = [[0.0f64; 3]; 2];
        for stratum in 0..strata {
            for half in est.iter_mut() {
                let u = (stratum as f64 + rng.random::<f64>()) / strata as f64;
                // Inverse CDF in the column: c = −ln(1 − u·mass)/k beyond x_a, at the distance
                // where the column reaches c (c itself in a homogeneous medium).
                let c_s = -(-u * mass).ln_1p() / k;
                // (None only by rounding at the very top of an upward ray's column: its end.)
                let s = medium.distance_to_column(start, w, c_s).unwrap_or(len);
                let xs = (piece.x_a + s).min(piece.x_b);
                if !xs.is_finite() {
                    continue;
                }
                let point = o + xs * w;
                if world.occluded(li, point) {
                    continue;
                }
                let tau_sun = world.media.sun_optical_depth(point, -t);
                for c in 0..3 {
                    if sigma_s[c] > 0.0 {
                        // σs ρ V T_sun T_O / pdf with pdf = k ρ e^{−k c_s} / mass: ρ cancels;
                        // without the constant mass / k.
                        half[c] += (-(tau_front[c] + (kt[c] - k) * c_s + tau_sun[c])).exp();
                    }
                }
            }
        }
        let scale = mass / k / strata as f64;
        for c in 0..3 {
            let kk = sigma_s[c] * irradiance[c] * p * scale;
            let (a, b) = (est[0][c] * kk, est[1][c] * kk);
            l[c] += 0.5 * (a + b);
            var[c] += 0.25 * (a - b) * (a - b);
        }
    }
}
