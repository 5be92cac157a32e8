//! Frames: transforms, spot cones (hard cone test and open-cone caster agree with the paper's
//! construction), versions for change detection, casters per light, moving media.

use std::sync::Arc;

use glam::{DVec3, Mat4};
use scatter::ConvexShape;
use scene::{CasterId, Scene, builtin};

fn scene(text: &str) -> Scene {
    Scene::from_toml_str(text, "t.toml").unwrap_or_else(|e| panic!("{e}"))
}

const SPOT: &str = r#"
[camera]
position = [0, 1, 6]
look_at = [0, 1, 0]

[[lights]]
type = "spot"
position = [0.5, 3, -0.2]
direction = [0.3, -1, 0.2]
cone_angle = 25
soft_edge = 5
cone_segments = 24
intensity = [10, 10, 10]

[[objects]]
box = { size = [1, 1, 1] }
translation = [0, 0.5, 0]

[[objects]]
uv_sphere = { radius = 0.3 }
translation = [1, 2, 0]
casts_shadow = false
"#;

#[test]
fn spot_cone_caster_is_the_cone_seen_from_the_light() {
    let s = scene(SPOT);
    let f = s.frame(0.0);
    let light = &f.lights[0];
    let spot = light.spot.as_ref().unwrap();
    let axis = DVec3::new(0.3, -1.0, 0.2).normalize();
    // Unit vectors from f64 inputs: 1e-12 is rounding.
    assert!((spot.direction - axis).length() < 1e-12);
    assert!((spot.cos_half_angle - 25f64.to_radians().cos()).abs() < 1e-12);
    assert!((spot.cos_inner - 20f64.to_radians().cos()).abs() < 1e-12);

    // The caster is a valid open mesh; from the light it faces every triangle and its
    // silhouette is the rim: one closed loop of `cone_segments` edges.
    let caster = geometry::Caster::new(&spot.caster, Mat4::IDENTITY).unwrap();
    assert!(!caster.is_closed());
    let sil = caster.silhouette(light.position);
    assert!(
        sil.facing.iter().all(|&f| f),
        "the light must face every cone triangle"
    );
    assert_eq!(sil.edges.len(), 24);
    assert_eq!(sil.loops().len(), 1);
    assert!(sil.loops()[0].closed);

    // The rim polygon circumscribes the hard cone: each rim edge's midpoint is seen from the
    // light at exactly the cone angle, each rim vertex slightly outside it.
    // f32 positions of size ~3 m: directions good to ~1e-7; 1e-5 rad is ample and far below
    // the 0.34° (6e-3 rad) by which a corner lies outside a 24-gon's incircle.
    for e in &sil.edges {
        let a = spot.caster.positions[e.vertices[0] as usize].as_dvec3();
        let b = spot.caster.positions[e.vertices[1] as usize].as_dvec3();
        let mid = ((a + b) * 0.5 - light.position).normalize();
        let angle = mid.dot(axis).clamp(-1.0, 1.0).acos().to_degrees();
        assert!((angle - 25.0).abs() < 1e-3, "edge midpoint at {angle}°");
        let corner = (a - light.position)
            .normalize()
            .dot(axis)
            .acos()
            .to_degrees();
        assert!(corner > 25.0 + 0.1, "corner at {corner}°");
    }
    // The caster is small and at the light: within cone_length (0.2 m default) of it.
    for p in &spot.caster.positions {
        assert!(
            (p.as_dvec3() - light.position).length()
                < 0.2 / 25f64.to_radians().cos() / (std::f64::consts::PI / 24.0).cos() + 1e-5
        );
    }
}

#[test]
fn spot_falloff_is_hard_outside_and_smooth_in_the_edge() {
    let s = scene(SPOT);
    let f = s.frame(0.0);
    let l = &f.lights[0];
    let spot = l.spot.as_ref().unwrap();
    // A direction at angle θ from the axis (rotated about an axis perpendicular to it).
    let perp = spot.direction.any_orthonormal_vector();
    let at = |deg: f64| {
        let q = glam::DQuat::from_axis_angle(perp, deg.to_radians());
        q * spot.direction
    };
    assert_eq!(spot.falloff(at(0.0)), 1.0);
    assert_eq!(spot.falloff(at(19.9)), 1.0);
    assert_eq!(spot.falloff(at(25.1)), 0.0);
    assert_eq!(spot.falloff(-spot.direction), 0.0);
    let mut prev = 1.0;
    for k in 1..50 {
        let v = spot.falloff(at(20.0 + 5.0 * k as f64 / 50.0));
        assert!(v < prev && v > 0.0, "not decreasing inside the soft edge");
        prev = v;
    }
    // The point-toward form agrees.
    let p = l.position + 3.0 * at(10.0);
    assert_eq!(l.emission_toward(p), 1.0);
}

#[test]
fn casters_per_light_include_the_cone_and_exclude_non_casters() {
    let s = scene(SPOT);
    let f = s.frame(0.0);
    let c = f.casters(0);
    let ids: Vec<CasterId> = c.iter().map(|c| c.id).collect();
    assert_eq!(
        ids,
        vec![CasterId::Object(scene::ObjectId(0)), CasterId::SpotCone(0)]
    );
    assert!(f.casters(1).is_empty());
    // The spot cone is not drawn: the scene's triangle count is the box and the sphere.
    assert_eq!(f.triangle_count(), 12 + 2 * 32 * 15);
}

const ANIMATED: &str = r#"
[camera]
position = [0, 1, 6]
look_at = [0, 1, 0]

[[lights]]
position = [0, 3, 0]
intensity = [1, 1, 1]
animation.intensity = { keys = [ { t = 0, value = [1, 1, 1] }, { t = 2, value = [3, 0, 1] } ] }

[[objects]]
name = "still"
box = { size = [1, 1, 1] }

[[objects]]
name = "mover"
box = { size = [1, 1, 1] }
translation = [0, 0, 0]
animation.translation = { wrap = "loop", keys = [
    { t = 0, value = [0, 0, 0] },
    { t = 1, value = [2, 0, 0] },
    { t = 2, value = [0, 0, 0] },
] }
animation.rotation = { keys = [ { t = 0, value = [0, 0, 0] }, { t = 2, value = [0, 180, 0] } ] }

[[media]]
kt = [1, 1, 1]
sphere = { center = [0, 1, 0], radius = 0.5 }
animation.translation = { keys = [ { t = 0, value = [0, 0, 0] }, { t = 1, value = [0, 2, 0] } ] }

[[media]]
kt = [1, 1, 1]
box = { min = [-1, 0, -1], max = [1, 1, 1] }
rotation = [0, 45, 0]
"#;

#[test]
fn versions_change_only_for_what_moves() {
    let s = scene(ANIMATED);
    assert_eq!(s.duration, 2.0);
    let (a, b, c) = (s.frame(0.0), s.frame(0.5), s.frame(2.0));
    // The still box: same version, and the very same world mesh (shared, not recomputed).
    assert!(!b.objects[0].moved_since(&a.objects[0]));
    assert!(Arc::ptr_eq(&a.objects[0].mesh, &b.objects[0].mesh));
    assert!(!a.objects[0].animated && a.objects[1].animated);
    // The mover moved at 0.5 and, looping with period 2 and rotated by 180°, not back at 2.
    assert!(b.objects[1].moved_since(&a.objects[1]));
    assert!(c.objects[1].moved_since(&a.objects[1]));
    // Its translation at t = 0.5 is halfway to x = 2 (keys are exact binary fractions).
    let centre = b.objects[1].world_from_object.transform_point3(DVec3::ZERO);
    assert_eq!(centre, DVec3::new(1.0, 0.0, 0.0));
    // The light changes colour but not position: same version (silhouettes stay valid).
    assert_eq!(a.lights[0].version, b.lights[0].version);
    assert_eq!(b.lights[0].intensity, DVec3::new(1.5, 0.75, 1.0));
    // Same time, same versions: versions are deterministic.
    assert_eq!(s.frame(0.5).objects[1].version, b.objects[1].version);
}

#[test]
fn rotation_order_is_x_then_y_then_z() {
    let s = scene(
        "[camera]\nposition = [0, 1, 6]\nlook_at = [0, 1, 0]\n\n[[objects]]\nbox = { size = [1, 1, 1] }\nrotation = [90, 90, 0]\ntranslation = [0, 0, 5]\nscale = [1, 2, 3]\n",
    );
    let m = s.frame(0.0).objects[0].world_from_object;
    // S: (1, 0, 0) → (1, 0, 0); Rx(90): → (1, 0, 0); Ry(90): x → −z; then + (0, 0, 5).
    // Exact angles in f64: sin/cos of π/2 are within 1e-16 of 1 and 0.
    assert!((m.transform_point3(DVec3::X) - DVec3::new(0.0, 0.0, 4.0)).length() < 1e-12);
    // (0, 1, 0) → S (0, 2, 0) → Rx(90) (0, 0, 2) → Ry(90) (2, 0, 0) → (2, 0, 5).
    assert!((m.transform_point3(DVec3::Y) - DVec3::new(2.0, 0.0, 5.0)).length() < 1e-12);
}

#[test]
fn media_move_and_rotated_boxes_become_polyhedra() {
    let s = scene(ANIMATED);
    let f = s.frame(0.5);
    match &f.media[0].shape {
        ConvexShape::Sphere { center, radius } => {
            assert_eq!(*center, DVec3::new(0.0, 2.0, 0.0));
            assert_eq!(*radius, 0.5);
        }
        other => panic!("{other:?}"),
    }
    assert_ne!(f.media[0].version, s.frame(0.0).media[0].version);
    // The box rotated 45° about Y: a polyhedron containing (1.3, 0.5, 0) (inside the rotated
    // square, whose corners reach √2 along the axes) but not (0.9, 0.5, 0.9).
    let poly = &f.media[1].shape;
    assert!(matches!(poly, ConvexShape::Polyhedron { .. }));
    assert!(poly.contains(DVec3::new(1.3, 0.5, 0.0)));
    assert!(!poly.contains(DVec3::new(0.9, 0.5, 0.9)));
    assert!(!poly.contains(DVec3::new(0.0, 1.5, 0.0)));
}

#[test]
fn camera_animation() {
    let s = scene(
        "[camera]\nposition = [0, 1, 6]\nlook_at = [0, 1, 0]\nanimation.position = { keys = [ { t = 0, value = [0, 1, 6] }, { t = 4, value = [6, 1, 0] } ] }\n",
    );
    let c = s.frame(2.0).camera;
    assert_eq!(c.position(), DVec3::new(3.0, 1.0, 3.0));
    assert_eq!(c.look_at(), DVec3::new(0.0, 1.0, 0.0));
    assert_eq!(s.duration, 4.0);
}

#[test]
fn sphere_spot_sphere_has_the_papers_32_edge_silhouette() {
    let s = builtin::load("sphere-spot").unwrap();
    let f = s.frame(0.0);
    let sphere = f.objects.iter().find(|o| o.name == "sphere").unwrap();
    let caster =
        geometry::Caster::new(&sphere.object_mesh, sphere.world_from_object.as_mat4()).unwrap();
    let sil = caster.silhouette(f.lights[0].position);
    assert_eq!(sil.edges.len(), 32);
    assert_eq!(sil.loops().len(), 1);
    // And the cone: 32 rim edges.
    let cone = f.lights[0].spot.as_ref().unwrap();
    let c = geometry::Caster::new(&cone.cone_mesh, cone.world_from_cone.as_mat4()).unwrap();
    assert_eq!(c.silhouette(f.lights[0].position).edges.len(), 32);
}

#[test]
fn material_reflect_is_the_normalized_blinn_phong() {
    let m = scene::Material {
        diffuse: DVec3::splat(0.5),
        specular: DVec3::splat(0.25),
        shininess: 10.0,
    };
    let n = DVec3::Y;
    // Light and eye along the normal: cos = 1, half vector = n.
    // kd/π + ks (n+8)/(8π) = 0.5/π + 0.25·18/(8π).
    let expected = 0.5 / std::f64::consts::PI + 0.25 * 18.0 / (8.0 * std::f64::consts::PI);
    assert!((m.reflect(n, n, n).x - expected).abs() < 1e-12);
    // Light below the surface: nothing.
    assert_eq!(m.reflect(n, -n, n), DVec3::ZERO);
    // Lambert's cosine: at 60° incidence, the diffuse part halves.
    let d = scene::Material {
        specular: DVec3::ZERO,
        ..m
    };
    let l = DVec3::new(60f64.to_radians().sin(), 60f64.to_radians().cos(), 0.0);
    assert!((d.reflect(n, l, n).x - 0.5 * 0.5 / std::f64::consts::PI).abs() < 1e-12);
}

#[test]
fn scenes_built_in_code_and_edited_fields_stay_consistent() {
    let camera = scene::Camera::new(
        DVec3::new(0.0, 1.0, 5.0),
        DVec3::ZERO,
        DVec3::Y,
        45.0,
        [64, 48],
        0.1,
        100.0,
    )
    .unwrap();
    let mut s = Scene::new("code", camera);
    let cube = geometry::primitives::cuboid(glam::Vec3::splat(0.5)).unwrap();
    let id = s.add_object(scene::Object::new("cube", cube));
    assert_eq!(id, scene::ObjectId(0));
    let spot = scene::Spot::new(
        scene::Track::constant(DVec3::new(0.0, -2.0, 0.0)),
        30.0,
        0.0,
        0.2,
        16,
    )
    .unwrap();
    s.add_light(scene::Light {
        name: "spot".into(),
        position: scene::Track::constant(DVec3::new(0.0, 3.0, 0.0)),
        intensity: scene::Track::constant(DVec3::ONE),
        spot: Some(spot),
        directional: None,
    });
    let f = s.frame(0.0);
    assert_eq!(f.objects[0].mesh.bounds().max.y, 0.5);
    // The spot's direction key was normalized.
    assert_eq!(f.lights[0].spot.as_ref().unwrap().direction, DVec3::NEG_Y);
    // Editing a public field after construction: the frame follows it (no stale cache).
    s.objects[0].translation = scene::Track::constant(DVec3::new(0.0, 2.0, 0.0));
    let g = s.frame(0.0);
    assert_eq!(g.objects[0].mesh.bounds().max.y, 2.5);
    assert!(g.objects[0].moved_since(&f.objects[0]));
}

#[test]
fn spot_parameters_are_checked() {
    use scene::{Spot, SpotError, Track};
    let d = Track::constant(DVec3::NEG_Y);
    assert_eq!(
        Spot::new(d.clone(), 0.0, 0.0, 0.2, 32).unwrap_err(),
        SpotError::ConeAngle(0.0)
    );
    assert!(matches!(
        Spot::new(d.clone(), f64::NAN, 0.0, 0.2, 32),
        Err(SpotError::ConeAngle(_))
    ));
    assert!(matches!(
        Spot::new(d.clone(), 30.0, 31.0, 0.2, 32),
        Err(SpotError::SoftEdge { .. })
    ));
    assert!(matches!(
        Spot::new(d.clone(), 30.0, 0.0, -1.0, 32),
        Err(SpotError::ConeLength(_))
    ));
    assert!(matches!(
        Spot::new(d, 30.0, 0.0, 0.2, 2),
        Err(SpotError::ConeSegments(2))
    ));
    let zero = Track::constant(DVec3::ZERO);
    assert!(matches!(
        Spot::new(zero, 30.0, 0.0, 0.2, 32),
        Err(SpotError::Direction { index: 0 })
    ));
}
