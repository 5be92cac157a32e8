//! Height-fog evaluators against adaptive quadrature on the height grid (docs/math.md §12):
//! grazing and steep rays, scale heights 0.1 to 100.

use scatter::Phase;
use scatter::accuracy::{error_stats, height_grid, relative_error};
use scatter::height::{gamma_height, gamma_height_f32};
use scatter::quadrature::gamma_height_x_domain;

#[test]
fn height_fog_gl16_meets_its_bound_on_the_grid() {
    let grid = height_grid(3);
    let phases = [Phase::Isotropic, Phase::henyey_greenstein(0.7).unwrap()];
    let mut e64 = Vec::new();
    let mut e32 = Vec::new();
    let mut worst = (0.0, None);
    for c in grid.iter().step_by(9) {
        for phase in &phases {
            let (o, w, s, fog) = (c.origin(), c.dir(), c.light(), c.fog());
            let truth = gamma_height_x_domain(phase, c.kt, &fog, o, w, 0.0, c.l, s);
            let v = gamma_height(phase, c.kt, &fog, o, w, 0.0, c.l, s);
            let v32 = gamma_height_f32(
                phase,
                c.kt as f32,
                0.0,
                c.scale as f32,
                o.as_vec3(),
                w.as_vec3(),
                0.0,
                c.l as f32,
                s.as_vec3(),
            );
            let e = relative_error(v, truth);
            if e > worst.0 {
                worst = (e, Some((*c, truth, v)));
            }
            e64.push(e);
            e32.push(relative_error(f64::from(v32), truth));
        }
    }
    let (s64, s32) = (error_stats(&mut e64), error_stats(&mut e32));
    eprintln!("f64 {s64:?}\nf32 {s32:?}\nworst {worst:?}");
    // Measured on this subsample (every 9th case, seed 3): f64 3.4e-4, f32 5.6e-4, both at
    // level rays with the light off to the side, where the φ-form's 16 nodes are what limits
    // (the homogeneous gl16 is within 2.2e-3 on its own grid, docs/math.md §8). The issue's
    // target for the GPU's f32 evaluator is 3e-3; f64 must stay within a third of it.
    assert!(s64.max < 1e-3, "{s64:?}");
    assert!(s32.max < 3e-3, "{s32:?}");
    assert!(s64.count > 10_000);
}

#[test]
fn the_suns_closed_form_matches_gauss_legendre_and_quadrature() {
    use scatter::height::{sun_height, sun_height_closed};
    use scatter::quadrature::sun_height_x_domain;
    // Grazing, steep, up and down rays; suns low and high; H from 0.1 to 100.
    let mut checked = 0;
    for c in height_grid(5).iter().step_by(41) {
        for elevation in [5f64, 30.0, 80.0] {
            let e = elevation.to_radians();
            let t = glam::DVec3::new(e.cos() * 0.6, e.sin(), e.cos() * 0.8);
            let (fog, o, w) = (c.fog(), c.origin(), c.dir());
            if c.kt * fog.density(o) * c.scale / t.y > 5.0 {
                continue; // the sun is not visible from the camera (as in `accuracy`)
            }
            let t_a = (-c.kt * fog.density(o) * c.scale / t.y).exp();
            let closed = sun_height_closed(c.kt, t_a, fog.column(o, w.y, c.l), w.y, t.y);
            let gl = sun_height(c.kt, &fog, o, w, 0.0, c.l, t);
            let quad = sun_height_x_domain(c.kt, &fog, o, w, 0.0, c.l, t);
            // The closed form is exact up to rounding of a few exp and one expm1; the
            // quadrature is asked for 1e-12: 1e-9 leaves room for both on exponents up to 50.
            assert!(
                relative_error(closed, quad) < 1e-9,
                "{c:?} {t}: {closed} vs {quad}"
            );
            assert!(relative_error(gl, quad) < 1e-9, "{c:?} {t}: {gl} vs {quad}");
            checked += 1;
        }
    }
    assert!(checked > 1000, "{checked}");
}
