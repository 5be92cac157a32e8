//! Rays exactly on an edge line that several flip surfaces share (geometry::shadow::edge_side).
//!
//! Every coordinate below is a small dyadic number, so the Plücker products of the rays with
//! the lines they pass through are exactly 0 in f64, and the tie rule decides. Each surface must
//! decide the ray on the line as it decides the same ray turned by a small δ along the tie
//! rule's direction (x first): then the count along the ray is the count of a generic ray
//! beside the line, whatever the configuration. An earlier rule (the line's test strict on one
//! plane, not on the other) did so only for planes crossed from the same side; two planes that
//! fold back at a silhouette vertex's line S → A (both on the same side of it, so the ray
//! crosses them from opposite sides) then disagreed, and a compute-mode walk on bunny-fog at
//! 1280 × 720 ended one off.

use geometry::LightSource;
use geometry::flips::FlipSurface;
use geometry::shadow::{ShadowPlane, edge_side};
use glam::DVec3;

fn plane(a: DVec3, b: DVec3, s: DVec3) -> FlipSurface {
    FlipSurface::Plane(ShadowPlane {
        a,
        b,
        light: LightSource::Point(s),
        normal: (a - s).cross(b - s).normalize(),
        vertices: [0, 1],
        caster: 0,
    })
}

/// Which of `surfaces` the ray from `o` along `d` crosses, by the exact form and by the form
/// prepared for `o`; the two must agree.
fn crossed(surfaces: &[FlipSurface], o: DVec3, d: DVec3) -> Vec<bool> {
    surfaces
        .iter()
        .map(|f| {
            let exact = f.crossing(o, d);
            let prepared = f.prepared(o).crossing(d);
            assert_eq!(exact.map(|c| c.1), prepared.map(|c| c.1), "{f:?} along {d}");
            exact.is_some()
        })
        .collect()
}

/// The ray from `o` through `x` (a point on a shared line): each surface decides it as it
/// decides the ray turned by δ = h (1, 10⁻⁵, 10⁻¹⁰) (the tie rule's direction), for two sizes of
/// h (the turned rays are generic: their products with the line are not 0). Returns how many
/// surfaces the ray crosses.
fn check_on_line(surfaces: &[FlipSurface], o: DVec3, x: DVec3, what: &str) -> usize {
    let d = x - o;
    let on = crossed(surfaces, o, d);
    for h in [1e-7, 1e-9] {
        let turned = d + h * DVec3::new(1.0, 1e-5, 1e-10);
        assert_eq!(on, crossed(surfaces, o, turned), "{what}: h = {h}");
    }
    on.iter().filter(|&&c| c).count()
}

const S: DVec3 = DVec3::ZERO;
const A: DVec3 = DVec3::new(0.0, 0.0, 2.0);
const O: DVec3 = DVec3::new(2.0, -3.0, 5.0);

#[test]
fn the_tie_rule_is_the_sign_of_the_first_nonzero_coordinate() {
    let e = DVec3::new(0.0, -2.0, 5.0);
    assert_eq!(edge_side(e, 0.0), -1.0);
    assert_eq!(edge_side(-e, 0.0), 1.0);
    assert_eq!(edge_side(e, 0.25), 0.25);
    assert_eq!(edge_side(DVec3::new(0.0, 0.0, -3.0), 0.0), -1.0);
    assert_eq!(edge_side(DVec3::ZERO, 0.0), 0.0);
}

#[test]
fn folded_planes_count_a_ray_on_their_shared_line_twice_or_not_at_all() {
    // Silhouette edges P → A and A → Q; both wedges lie on the side x > 0 of the line S → A
    // (the z axis), so the planes fold back there. The ray passes through 2A, on the line.
    let (p, q) = (DVec3::new(1.0, 0.0, 2.0), DVec3::new(1.0, 1.0, 2.0));
    let folded = [plane(p, A, S), plane(A, q, S)];
    // The ray meets the line exactly: the line's vector (A − S) × (O − S) is orthogonal to it.
    let d = 2.0 * A - O;
    assert_eq!(A.cross(O).dot(d), 0.0);
    // Seen from either side of the line, the ray crosses both planes or neither; here both
    // (so the test does not pass for want of crossings).
    for o in [O, DVec3::new(-2.0, 3.0, 5.0)] {
        assert_eq!(check_on_line(&folded, o, 2.0 * A, "folded"), 2, "from {o}");
    }
}

#[test]
fn continuing_planes_decide_a_ray_on_their_shared_line_as_beside_it() {
    // Wedges on either side of the line S → A, crossed from the same side: one of them counts
    // the ray.
    let (p, q) = (DVec3::new(1.0, 0.0, 2.0), DVec3::new(-1.0, 0.5, 2.5));
    let sheet = [plane(p, A, S), plane(A, q, S)];
    for o in [O, DVec3::new(-2.0, 3.0, 5.0)] {
        assert_eq!(
            check_on_line(&sheet, o, 2.0 * A, "continuing"),
            1,
            "from {o}"
        );
    }
}

#[test]
fn a_cap_and_its_plane_decide_a_ray_on_their_edge_alike() {
    // The front cap triangle (P, A, C) of an undrawn caster and the shadow plane of its edge
    // P → A share the line P → A; the ray passes through the edge's midpoint. Triangles sharing
    // an edge do too: (P, A, C) and (A, P, D) across P → A.
    let s = DVec3::new(0.0, 0.0, 4.0);
    let (p, c, d) = (
        DVec3::new(1.0, 0.0, 2.0),
        DVec3::new(0.5, -1.0, 2.5),
        DVec3::new(0.5, 1.0, 2.5),
    );
    let light = LightSource::Point(s);
    let cap = |t: [DVec3; 3]| FlipSurface::Cap { p: t, light };
    let mid = 0.5 * (p + A);
    let surfaces = [plane(p, A, s), cap([p, A, c]), cap([A, p, d])];
    let mut total = 0;
    for o in [O, DVec3::new(-2.0, 3.0, 0.5), DVec3::new(0.5, 4.0, -1.0)] {
        total += check_on_line(&surfaces, o, mid, "cap edge");
    }
    assert!(total > 0, "no ray crossed any surface");
    // The shared edge's two triangles alone: a ray through the edge's midpoint that crosses
    // their union does so once, as a generic ray through the union does.
    let pair = [cap([p, A, c]), cap([A, p, d])];
    let n = check_on_line(&pair, DVec3::new(0.5, 0.0, 6.0), mid, "triangle pair");
    assert_eq!(n, 1, "the two triangles are one surface across their edge");
}
