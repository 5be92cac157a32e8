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
    // Measured on this subsample (every 9th case, seed 3): f64 3.4e-4, f32 3.4e-4, both at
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
            let ln_t_a = -c.kt * fog.density(o) * c.scale / t.y;
            let closed = sun_height_closed(c.kt, ln_t_a, fog.column(o, w.y, c.l), w.y, t.y);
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

#[test]
fn the_suns_closed_form_holds_when_the_sun_is_blocked_at_the_camera_but_not_above() {
    use scatter::HeightFog;
    use scatter::height::{sun_height, sun_height_closed};
    use scatter::quadrature::sun_height_x_domain;
    // A camera at the base of a fog (kt 1, H 1) looking straight up at a sun almost on the
    // horizon: τ_sun at the camera is kt H / t_up = 720 or 800 (T underflows there), while a
    // few metres up the ray the fog is thin and the sun shines: the integral is ≈ e^{−1}/719.
    let fog = HeightFog::new(0.0, 1.0).unwrap();
    let (o, w) = (glam::DVec3::ZERO, glam::DVec3::Y);
    for t_up in [1.0 / 720.0, 1.0 / 800.0] {
        let t = glam::DVec3::new((1.0f64 - t_up * t_up).sqrt(), t_up, 0.0);
        let closed = sun_height_closed(1.0, -1.0 / t_up, fog.column(o, 1.0, 12.0), 1.0, t_up);
        let quad = sun_height_x_domain(1.0, &fog, o, w, 0.0, 12.0, t);
        let gl = sun_height(1.0, &fog, o, w, 0.0, 12.0, t);
        assert!(quad > 4e-4, "{quad}");
        // As above: exact up to rounding; quadrature at 1e-12.
        assert!(
            relative_error(closed, quad) < 1e-9,
            "{t_up}: {closed} vs {quad}"
        );
        assert!(relative_error(gl, quad) < 1e-9, "{t_up}: {gl} vs {quad}");
    }
}

#[test]
fn a_strongly_coloured_fog_keeps_its_bound_in_the_most_extinguishing_channel() {
    use scatter::HeightFog;
    use scatter::constants::{GL16_NODES, GL16_WEIGHTS};
    use scatter::height::{gl_phi_parts, plan};
    // A level ray through a fog whose channels' extinctions differ by 100 and 1000: the tail is
    // cut at 50 depths of the least extinguishing channel, so the most extinguishing one sees
    // thousands of depths over the segment; the parts must still follow its first 50.
    let fog = HeightFog::new(0.0, 1.0).unwrap();
    let (o, w) = (glam::DVec3::new(0.0, 0.0, 0.0), glam::DVec3::X);
    for (ratio, light_y) in [(100.0, 200.0), (1000.0, 1000.0), (100.0, 3.0)] {
        let (kt_min, kt_max) = (1.0 / ratio, 1.0);
        let s = glam::DVec3::new(10.0, light_y, 0.0);
        let v = s - o;
        let foot = (v.dot(w), v.cross(w).length());
        let parts = plan(&fog, kt_min, kt_max, o, w, 0.0, 1e4, Some(foot));
        let phase = scatter::Phase::Isotropic;
        let got = gl_phi_parts(
            &GL16_NODES,
            &GL16_WEIGHTS,
            &phase,
            o,
            w,
            s,
            parts.iter(),
            |x, p| {
                let to_s = s - p;
                let r = to_s.length();
                let tau_s = kt_max * fog.column(p, to_s.y / r, r);
                let tau_o = kt_max * fog.column(o, w.y, x);
                [(fog.log_density(p) - tau_o - tau_s).exp(); 3]
            },
        )[0];
        let truth = gamma_height_x_domain(&phase, kt_max, &fog, o, w, 0.0, 60.0, s);
        // 1e-6: far below the 3e-3 budget, far above the rule's error on parts of ≤ 4 depths
        // (before the fix, 3e-3 at ratio 100 and 0.94 at ratio 1000).
        assert!(
            relative_error(got, truth) < 1e-6,
            "ratio {ratio}: {got} vs {truth}"
        );
    }
}
