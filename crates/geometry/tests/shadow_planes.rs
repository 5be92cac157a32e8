//! Shadow planes: winding, caps, the paper's order key, camera facing, box culling, meshing,
//! and the silhouette cache.

use geometry::{
    Aabb, Caster, ShadowPlane, SilhouetteCache, plane_crossings, primitives, shadow_caps,
    shadow_planes, sort_back_to_front,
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

/// A point of the quad at parameters α, β ≥ 0 with α + β ≥ 1.
fn quad_point(p: &ShadowPlane, alpha: f64, beta: f64) -> DVec3 {
    sp(p) + alpha * (p.a - sp(p)) + beta * (p.b - sp(p))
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
        let mut planes: Vec<ShadowPlane> = (0..12)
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
        sort_back_to_front(&mut planes, camera);
        assert!(
            planes
                .windows(2)
                .all(|w| w[0].order_key(camera) <= w[1].order_key(camera))
        );
    }
    assert!(checked > 100, "{checked} ordered pairs");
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
            assert_eq!(c.entering, p.faces_camera(camera));
            if c.entering { front += 1 } else { back += 1 }
        }
    }
    assert!(
        front > 50 && back > 50,
        "{front} front, {back} back crossings"
    );
}

/// Exact oracle: does the quad meet the box? Intersects the supporting plane with the box
/// (a convex polygon), writes it in the quad's (α, β) coordinates, and clips it by α ≥ 0,
/// β ≥ 0, α + β ≥ 1 (Sutherland–Hodgman). Returns the area-ish size of what is left: 0 when
/// they do not meet, tiny when they only touch.
fn quad_box_overlap(p: &ShadowPlane, bounds: &Aabb) -> f64 {
    let corners = bounds.corners().map(|c| c.as_dvec3());
    let n = p.normal;
    let side = corners.map(|c| n.dot(c - sp(p)));
    let mut points = Vec::new();
    for i in 0..8 {
        if side[i] == 0.0 {
            points.push(corners[i]);
        }
        for axis in 0..3 {
            let j = i | (1 << axis);
            if j != i && side[i] * side[j] < 0.0 {
                let k = side[i] / (side[i] - side[j]);
                points.push(corners[i] + k * (corners[j] - corners[i]));
            }
        }
    }
    if points.len() < 3 {
        return 0.0;
    }
    let (u, v) = (p.a - sp(p), p.b - sp(p));
    let nn = u.cross(v);
    let to_ab = |x: DVec3| {
        let w = x - sp(p);
        (
            w.cross(v).dot(nn) / nn.length_squared(),
            u.cross(w).dot(nn) / nn.length_squared(),
        )
    };
    let mut poly: Vec<(f64, f64)> = points.iter().map(|&x| to_ab(x)).collect();
    let (cx, cy) = poly.iter().fold((0.0, 0.0), |s, q| (s.0 + q.0, s.1 + q.1));
    let (cx, cy) = (cx / poly.len() as f64, cy / poly.len() as f64);
    poly.sort_by(|a, b| {
        (a.1 - cy)
            .atan2(a.0 - cx)
            .total_cmp(&(b.1 - cy).atan2(b.0 - cx))
    });
    // Keep the points where f ≥ 0, f linear.
    let clip = |poly: Vec<(f64, f64)>, f: &dyn Fn((f64, f64)) -> f64| {
        let mut out = Vec::new();
        for i in 0..poly.len() {
            let (p0, p1) = (poly[i], poly[(i + 1) % poly.len()]);
            let (f0, f1) = (f(p0), f(p1));
            if f0 >= 0.0 {
                out.push(p0);
            }
            if f0 * f1 < 0.0 {
                let k = f0 / (f0 - f1);
                out.push((p0.0 + k * (p1.0 - p0.0), p0.1 + k * (p1.1 - p0.1)));
            }
        }
        out
    };
    let poly = clip(poly, &|q| q.0);
    let poly = clip(poly, &|q| q.1);
    let poly = clip(poly, &|q| q.0 + q.1 - 1.0);
    if poly.is_empty() {
        return 0.0;
    }
    // Extent of what is left, in (α, β) units.
    let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
    for q in &poly {
        lo = (lo.0.min(q.0), lo.1.min(q.1));
        hi = (hi.0.max(q.0), hi.1.max(q.1));
    }
    (hi.0 - lo.0).max(hi.1 - lo.1).max(f64::MIN_POSITIVE)
}

#[test]
fn box_culling_is_exact() {
    let mut rng = Pcg64::seed_from_u64(17);
    let (mut culled, mut kept) = (0, 0);
    for _ in 0..20000 {
        let light = random_vec(&mut rng, 2.0);
        let p = plane(random_vec(&mut rng, 2.0), random_vec(&mut rng, 2.0), light);
        let c = random_vec(&mut rng, 4.0).as_vec3();
        let h = Vec3::new(
            rng.random_range(0.05..1.5),
            rng.random_range(0.05..1.5),
            rng.random_range(0.05..1.5),
        );
        let bounds = Aabb::new(c - h, c + h);
        let overlap = quad_box_overlap(&p, &bounds);
        if p.can_cut(&bounds) {
            kept += 1;
            // Kept planes meet the box (touching counts: the oracle returns a tiny extent).
            assert!(
                overlap > 0.0,
                "kept a plane that misses the box: {p:?} {bounds:?}"
            );
        } else {
            culled += 1;
            // A second, independent witness: no sampled quad point lies in the box.
            for _ in 0..50 {
                let alpha: f64 = 10f64.powf(rng.random_range(-2.0..2.0)) - 0.01;
                let beta: f64 = 10f64.powf(rng.random_range(-2.0..2.0)) - 0.01;
                if alpha + beta >= 1.0 {
                    assert!(!bounds.contains(quad_point(&p, alpha, beta).as_vec3()));
                }
            }
            // 1e−9 (in α, β units) lets the oracle's own rounding decide planes that only
            // touch the box.
            assert!(
                overlap < 1e-9,
                "culled a plane that cuts the box ({overlap}): {p:?} {bounds:?}"
            );
        }
    }
    println!("culled {culled}, kept {kept}");
    assert!(culled > 2000 && kept > 2000);
    // Fixed cases: a box behind the light is never cut; a box around the edge always is.
    let p = plane(
        DVec3::new(-1.0, 1.0, 0.0),
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::ZERO,
    );
    assert!(!p.can_cut(&Aabb::new(
        Vec3::new(-1.0, -3.0, -1.0),
        Vec3::new(1.0, -2.0, 1.0)
    )));
    assert!(p.can_cut(&Aabb::new(
        Vec3::new(-0.5, 0.5, -0.5),
        Vec3::new(0.5, 1.5, 0.5)
    )));
    // Between the light and the edge (the wedge's near side) is not part of the quad.
    assert!(!p.can_cut(&Aabb::new(
        Vec3::new(-0.2, 0.2, -0.2),
        Vec3::new(0.2, 0.6, 0.2)
    )));
    assert!(!p.can_cut(&Aabb::EMPTY));
}

#[test]
fn meshed_planes_are_finer_near_the_light_and_lie_on_the_plane() {
    let p = plane(
        DVec3::new(-0.5, 1.0, 0.2),
        DVec3::new(0.5, 1.2, -0.1),
        DVec3::new(0.1, -0.3, 0.05),
    );
    let m = p.meshed(6, 50.0, true);
    assert_eq!(m.vertices.len(), 2 * 7 + 2);
    assert_eq!(m.triangles.len(), 2 * 7);
    assert_eq!(m.vertices[0], p.a.as_vec3().extend(1.0));
    assert_eq!(m.vertices[1], p.b.as_vec3().extend(1.0));
    let last = &m.vertices[m.vertices.len() - 2..];
    assert_eq!((last[0].w, last[1].w), (0.0, 0.0));
    let dist = |v: Vec4| (v.truncate().as_dvec3() - sp(p)).length();
    let mut previous_step = 0.0;
    for i in 0..6 {
        let step = dist(m.vertices[2 * i + 2]) - dist(m.vertices[2 * i]);
        assert!(
            step > previous_step,
            "rows must spread out away from the light"
        );
        previous_step = step;
    }
    // The last finite row is 50 times as far from S as the edge (f32 rounding: 1e−5).
    assert!((dist(m.vertices[12]) / dist(m.vertices[0]) - 50.0).abs() < 1e-3);
    for v in &m.vertices {
        if v.w == 1.0 {
            // On the supporting plane, up to f32 rounding of coordinates ≤ 60.
            assert!(p.normal.dot(v.truncate().as_dvec3() - sp(p)).abs() < 1e-4);
        }
    }
    for t in &m.triangles {
        let [a, b, c] = t.map(|i| {
            let v = m.vertices[i as usize];
            if v.w == 0.0 {
                sp(p) + 1e3 * v.truncate().as_dvec3()
            } else {
                v.truncate().as_dvec3()
            }
        });
        assert!((b - a).cross(c - a).normalize().dot(p.normal) > 0.999);
    }
    assert_eq!(p.meshed(3, 10.0, false).vertices.len(), 8);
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
