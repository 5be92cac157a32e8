//! Shadow planes: winding, caps, the paper's order key, the crossing's sign against the camera's
//! side of the plane, and the silhouette cache.

mod common;
use common::plane_crossings;
use geometry::{
    Caster, LightSource, OrderRank, ShadowPlane, SilhouetteCache, order_key, primitives,
    shadow_caps, shadow_planes,
};
use glam::{DVec3, Mat4, Vec3, Vec4};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

fn random_vec(rng: &mut Pcg64, r: f64) -> DVec3 {
    DVec3::new(
        rng.random_range(-r..r),
        rng.random_range(-r..r),
        rng.random_range(-r..r),
    )
}

fn plane(a: DVec3, b: DVec3, light: DVec3) -> ShadowPlane {
    let n = (a - light).cross(b - light);
    ShadowPlane {
        a,
        b,
        light: light.into(),
        normal: n.normalize(),
        vertices: [0, 1],
        caster: 0,
    }
}

fn sphere_caster() -> Caster {
    Caster::new_closed(&primitives::uv_sphere(1.0, 24, 12).unwrap(), Mat4::IDENTITY).unwrap()
}

#[test]
fn quads_face_the_lit_side_and_caps_close_the_volume() {
    let caster = sphere_caster();
    let light = DVec3::new(0.5, 3.0, 1.0);
    let s = caster.silhouette(light);
    let mut planes = Vec::new();
    shadow_planes(&caster, &s, 3, &mut planes);
    assert_eq!(planes.len(), s.edges.len());
    for p in &planes {
        let q = p.quad();
        assert_eq!(q[0], p.b.as_vec3().extend(1.0));
        assert_eq!(q[1], p.a.as_vec3().extend(1.0));
        assert_eq!((q[2].w, q[3].w), (0.0, 0.0));
        // Replace the far corners by finite points 10 units out and take the polygon normal:
        // counter-clockwise seen from the lit side means it points along `normal`.
        let finite = |v: Vec4| {
            if v.w == 0.0 {
                light + 10.0 * v.truncate().as_dvec3()
            } else {
                v.truncate().as_dvec3()
            }
        };
        let [b, a, af, bf] = q.map(finite);
        let polygon_normal = (a - b).cross(af - b) + (af - b).cross(bf - b);
        assert!(polygon_normal.normalize().dot(p.normal) > 0.999);
        // The sphere lies on the shadowed side of each of its silhouette planes.
        assert!(p.normal.dot(DVec3::ZERO - sp(p)) < 0.0);
    }

    let (mut front, mut back) = (Vec::new(), Vec::new());
    shadow_caps(&caster, &s, &mut front, &mut back);
    let facing = s.facing.iter().filter(|&&f| f).count();
    assert!(facing > 0);
    assert_eq!((front.len(), back.len()), (facing, facing));
    for (f, b) in front.iter().zip(&back) {
        assert!(f.iter().all(|v| v.w == 1.0) && b.iter().all(|v| v.w == 0.0));
        // Front cap: counter-clockwise seen from the light (det[a−S, b−S, c−S] < 0).
        let [fa, fb, fc] = f.map(|v| v.truncate().as_dvec3() - light);
        assert!(fa.cross(fb).dot(fc) < 0.0);
        // Back cap: the same directions in reversed order (front face away from the light).
        let [ba, bb, bc] = b.map(|v| v.truncate().as_dvec3());
        assert!(ba.cross(bb).dot(bc) > 0.0);
        assert!((ba.normalize() - fa.normalize()).length() < 1e-6); // f32 rounding of p − S
    }
}

#[test]
fn order_key_sorts_back_to_front_in_the_papers_2d_setting() {
    // The paper's Fig. 5 setting: light, camera, view rays and edge midpoints in one plane
    // (z = 0), edges perpendicular to it, so each plane crosses z = 0 along the line from S
    // through its midpoint and the key orders crossings exactly.
    let mut rng = Pcg64::seed_from_u64(11);
    let mut crossings = Vec::new();
    let mut checked = 0;
    for _ in 0..200 {
        let light = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            0.0,
        );
        let camera = DVec3::new(
            rng.random_range(-8.0..8.0),
            rng.random_range(-8.0..8.0),
            0.0,
        );
        let planes: Vec<ShadowPlane> = (0..12)
            .map(|_| {
                let m = DVec3::new(
                    rng.random_range(-4.0..4.0),
                    rng.random_range(-4.0..4.0),
                    0.0,
                );
                let h = DVec3::Z * rng.random_range(0.1..0.5);
                plane(m - h, m + h, light)
            })
            .collect();
        let angle = rng.random_range(0.0..std::f64::consts::TAU);
        let dir = DVec3::new(angle.cos(), angle.sin(), 0.0);
        plane_crossings(&planes, camera, dir, 0.0, 1e3, &mut crossings);
        // Along the view ray, later crossings have smaller keys (ascending key = back first).
        for w in crossings.windows(2) {
            let (k0, k1) = (
                planes[w[0].plane as usize].order_key(camera),
                planes[w[1].plane as usize].order_key(camera),
            );
            assert!(k1 <= k0 + 1e-12, "{k0} then {k1}"); // equal only for collinear planes
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked} ordered pairs");
}

#[test]
fn order_rank_orders_as_order_key() {
    // Paper mode sorts by the rank; it must put every pair of surfaces in the key's order, for
    // point and directional lights, including the key's conventions at S and O.
    let mut rng = Pcg64::seed_from_u64(12);
    let mut pairs = 0;
    for case in 0..400 {
        let light: LightSource = if case % 4 == 3 {
            LightSource::Directional(random_vec(&mut rng, 1.0).normalize())
        } else {
            random_vec(&mut rng, 3.0).into()
        };
        let camera = random_vec(&mut rng, 8.0);
        let rank = OrderRank::new(light, camera);
        let mut points: Vec<DVec3> = (0..40).map(|_| random_vec(&mut rng, 6.0)).collect();
        if let Some(s) = light.point() {
            // M = S gives the key 1 by convention; a point just off the line S -> O a key
            // within ~1e-12 of 1.
            points.push(s);
            points.push(s + 2.0 * (camera - s) + DVec3::splat(1e-6));
        }
        let keyed: Vec<(f64, f64)> = points
            .iter()
            .map(|&m| (order_key(light, camera, m), rank.of(m)))
            .collect();
        for (i, a) in keyed.iter().enumerate() {
            for b in &keyed[i + 1..] {
                // Keys closer than this could round either way in both forms (f64, terms of
                // magnitude ~10); random points are never that close.
                if (a.0 - b.0).abs() > 1e-13 {
                    assert_eq!(
                        a.0.total_cmp(&b.0),
                        a.1.total_cmp(&b.1),
                        "keys {} {} ranks {} {} for {light:?}",
                        a.0,
                        b.0,
                        a.1,
                        b.1
                    );
                    pairs += 1;
                }
            }
        }
    }
    assert!(pairs > 300_000, "{pairs} ordered pairs");
    // A camera at the light: every key is 1, every rank equal.
    let s = DVec3::new(0.5, 1.0, -2.0);
    let at = OrderRank::new(s, s);
    assert_eq!(at.of(DVec3::ZERO), at.of(DVec3::new(3.0, -1.0, 2.0)));
}

#[test]
fn camera_facing_matches_crossing_direction() {
    // A camera ray that crosses a plane enters shadow there exactly when the camera sees the
    // plane's front face (it is on the lit side).
    let mut rng = Pcg64::seed_from_u64(3);
    let mut crossings = Vec::new();
    let (mut front, mut back) = (0, 0);
    for _ in 0..2000 {
        let light = random_vec(&mut rng, 1.0);
        let p = plane(random_vec(&mut rng, 3.0), random_vec(&mut rng, 3.0), light);
        let camera = random_vec(&mut rng, 6.0);
        let dir = random_vec(&mut rng, 1.0);
        plane_crossings(
            std::slice::from_ref(&p),
            camera,
            dir,
            0.0,
            f64::INFINITY,
            &mut crossings,
        );
        if let Some(c) = crossings.first() {
            // The camera is on the lit side of the plane's supporting plane.
            let faces_camera = p.normal.dot(camera - sp(p)) > 0.0;
            assert_eq!(c.entering, faces_camera);
            if c.entering { front += 1 } else { back += 1 }
        }
    }
    assert!(
        front > 50 && back > 50,
        "{front} front, {back} back crossings"
    );
}

#[test]
fn cache_recomputes_only_for_moved_casters_or_a_moved_light() {
    let mut a = sphere_caster();
    let b = Caster::new_closed(
        &primitives::torus(1.0, 0.3, 16, 8).unwrap(),
        Mat4::from_translation(Vec3::new(3.0, 0.0, 0.0)),
    )
    .unwrap();
    let mut cache = SilhouetteCache::new();
    let light = DVec3::new(0.0, 5.0, 0.0);
    let first_a = cache.get(1, &a, light).edges.len();
    cache.get(2, &b, light);
    assert_eq!(cache.recomputed(), 2);
    cache.get(1, &a, light);
    cache.get(2, &b, light);
    assert_eq!(cache.recomputed(), 2, "nothing moved");
    // Only caster 1 moves.
    a.set_world_from_object(Mat4::from_translation(Vec3::new(0.0, 0.0, 0.5)));
    cache.get(1, &a, light);
    cache.get(2, &b, light);
    assert_eq!(cache.recomputed(), 3);
    // The light moves: both are recomputed.
    let moved = light + DVec3::new(0.0, 0.0, 1e-9);
    let again_a = cache.get(1, &a, moved).clone();
    cache.get(2, &b, moved);
    assert_eq!(cache.recomputed(), 5);
    assert_eq!(again_a.light, moved.into());
    assert!(first_a > 0 && !again_a.edges.is_empty());
    // The cached silhouette equals a fresh one.
    let fresh = a.silhouette(moved);
    assert_eq!(fresh.edges, again_a.edges);
    cache.retain(|id| id == 2);
    cache.get(1, &a, moved);
    assert_eq!(cache.recomputed(), 6);
}

/// The point light of a shadow plane (these tests use point lights only).
fn sp(p: impl std::borrow::Borrow<geometry::ShadowPlane>) -> glam::DVec3 {
    p.borrow().light.point().expect("a point light")
}
