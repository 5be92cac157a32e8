//! The built-in scenes: each parses, validates, has the paper's triangle count, and is set up so
//! that light shafts can be seen (a medium of sensible optical depth, a floor, lights in view).

use std::path::PathBuf;

use glam::DVec3;
use scene::{Scene, builtin};

/// (name, expected triangles, tolerance as a fraction). The four scenes of the paper's Table 2
/// carry its counts with the ±10% the scene issue allows for procedural stand-ins of the
/// paper's models; the others are exact counts of their primitives (sphere 2·32·15 + floor 12;
/// three boxes; bunny 3674 + floor 12).
const EXPECTED: &[(&str, usize, f64)] = &[
    ("sphere-spot", 972, 0.0),
    ("stacked-planes", 36, 0.0),
    ("two-pens", 34_549, 0.10),
    ("three-media", 14_785, 0.10),
    ("many-planes", 20_747, 0.10),
    ("complex", 107_514, 0.10),
    ("bunny-fog", 3_686, 0.0),
    ("window-sun", 300, 0.0),
    ("valley-fog", 3_828, 0.0),
];

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

#[test]
fn names_match_the_table() {
    let names: Vec<&str> = EXPECTED.iter().map(|e| e.0).collect();
    assert_eq!(builtin::names(), names.as_slice());
}

#[test]
fn every_builtin_parses_and_has_its_triangle_count() {
    for &(name, expected, tol) in EXPECTED {
        let s = builtin::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        let n = s.triangle_count();
        let err = (n as f64 - expected as f64).abs() / expected as f64;
        assert!(
            err <= tol,
            "{name}: {n} triangles, expected {expected} ± {:.0}%",
            tol * 100.0
        );
        assert_eq!(s.name, name);
        assert_eq!(
            s.camera.resolution(),
            [800, 600],
            "{name}: the paper's images are 800×600"
        );
        assert!(!s.lights.is_empty(), "{name}: no light");
    }
}

#[test]
fn files_on_disk_equal_the_embedded_ones() {
    for &(name, _, _) in EXPECTED {
        let path = scenes_dir().join(format!("{name}.toml"));
        let on_disk = std::fs::read_to_string(&path).unwrap();
        assert_eq!(builtin::source(name), Some(on_disk.as_str()), "{name}");
        // Loaded from disk, mesh paths resolve relative to scenes/.
        let a = Scene::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        let b = builtin::load(name).unwrap();
        assert_eq!(a.triangle_count(), b.triangle_count(), "{name}");
        assert_eq!(a.objects.len(), b.objects.len(), "{name}");
        let (fa, fb) = (a.frame(0.7), b.frame(0.7));
        for (oa, ob) in fa.objects.iter().zip(&fb.objects) {
            assert_eq!(oa.mesh.positions, ob.mesh.positions, "{name}: {}", oa.name);
        }
    }
}

#[test]
fn load_by_name_or_path() {
    let s = scene::load("sphere-spot").unwrap();
    assert_eq!(s.name, "sphere-spot");
    let path = scenes_dir().join("stacked-planes.toml");
    let s = scene::load(path.to_str().unwrap()).unwrap();
    assert_eq!(s.triangle_count(), 36);
    let e = scene::load("no-such-scene").unwrap_err().to_string();
    assert!(
        e.contains("no-such-scene") && e.contains("bunny-fog"),
        "{e}"
    );
}

/// Bounds of the drawn geometry at time 0.
fn bounds(s: &Scene) -> (glam::DVec3, glam::DVec3) {
    let f = s.frame(0.0);
    let mut lo = glam::DVec3::splat(f64::INFINITY);
    let mut hi = -lo;
    for o in f.objects.iter().filter(|o| o.visible) {
        for p in &o.mesh.positions {
            lo = lo.min(p.as_dvec3());
            hi = hi.max(p.as_dvec3());
        }
    }
    (lo, hi)
}

#[test]
fn shafts_can_be_seen() {
    for &(name, _, _) in EXPECTED {
        let s = builtin::load(name).unwrap();
        let (lo, hi) = bounds(&s);
        // Scene size: the extent of the geometry near the light and camera, not the floor's
        // full width; the floors are made large to catch long shadows.
        let f = s.frame(0.0);
        let cam = f.camera.position();
        // The first light with a position (a directional light has none), else the camera's
        // look-at point.
        let light = f
            .lights
            .iter()
            .find(|l| !l.is_directional())
            .map_or(f.camera.look_at(), |l| l.position);
        let size = (light - cam).length().max((hi.y - lo.y).abs());
        // Optical depth across the scene: 0.1–1.5 (the 0.1–1 for kt·size, with a
        // margin for the scene-size estimate above). For bounded media, the size is the longest
        // chord the camera sees through the medium (rays on a 40 × 30 grid).
        let max_kt = |k: [f64; 3]| k.into_iter().fold(0.0, f64::max);
        if let Some(m) = &f.medium {
            // A height fog's kt is its value at the base height: there, the optical depth
            // along the camera's central ray over the scene size.
            let tau = match m.height_fog() {
                None => max_kt(m.kt()) * size,
                Some(_) => {
                    let view = (f.camera.look_at() - cam).normalize();
                    max_kt(m.kt()) * m.column(cam, view, size)
                }
            };
            assert!(
                (0.1..=1.5).contains(&tau),
                "{name}: optical depth {tau:.2} (size {size:.1})"
            );
        }
        for m in &f.media {
            let mut chord: f64 = 0.0;
            for j in 0..30 {
                for i in 0..40 {
                    let r = f
                        .camera
                        .ray_through(i as f64 * 20.0, j as f64 * 20.0, 800, 600);
                    if let Some((t0, t1)) = m.shape.ray_interval(r.origin, r.direction) {
                        chord = chord.max(t1 - t0);
                    }
                }
            }
            let tau = max_kt(m.medium.kt()) * chord;
            assert!(
                (0.1..=1.5).contains(&tau),
                "{name}: {} optical depth {tau:.2}",
                m.name
            );
        }
        assert!(
            f.medium.is_some() || !f.media.is_empty(),
            "{name}: no medium"
        );
        // A floor: the lowest drawn geometry spans at least 6 m in x and z.
        assert!(hi.x - lo.x >= 6.0 && hi.z - lo.z >= 6.0, "{name}: no floor");
        // Every light is above the floor and in front of the camera, and near or inside the
        // view: its projection lies within one image size of the frame (a light just outside
        // the frame still shows its shafts).
        for l in f.lights.iter().filter(|l| !l.is_directional()) {
            assert!(l.position.y > lo.y, "{name}: light below the floor");
            let (px, _) = f
                .camera
                .project(l.position, 800, 600)
                .unwrap_or_else(|| panic!("{name}: light {} behind the camera", l.name));
            assert!(
                (-800.0..=1600.0).contains(&px.x) && (-600.0..=1200.0).contains(&px.y),
                "{name}: light {} projects to {px}",
                l.name
            );
        }
        // The camera is not inside any caster's bounds (it would see nothing).
        for o in f.objects.iter().filter(|o| o.visible) {
            let b = o.mesh.bounds();
            let c = cam.as_vec3();
            assert!(!b.contains(c), "{name}: camera inside {}", o.name);
        }
    }
}

#[test]
fn animated_scenes_move() {
    // (name, what moves)
    for (name, lights, objects, media) in [
        ("two-pens", false, true, false),
        ("three-media", false, false, true),
        ("many-planes", true, false, false),
        ("complex", true, false, false),
    ] {
        let s = builtin::load(name).unwrap();
        assert!(s.duration > 0.0, "{name}");
        let (a, b) = (s.frame(0.0), s.frame(0.5 * s.duration));
        let moved = |x: u64, y: u64| x != y;
        assert_eq!(
            a.lights
                .iter()
                .zip(&b.lights)
                .any(|(x, y)| moved(x.version, y.version)),
            lights,
            "{name}: lights"
        );
        assert_eq!(
            a.objects
                .iter()
                .zip(&b.objects)
                .any(|(x, y)| y.moved_since(x)),
            objects,
            "{name}: objects"
        );
        assert_eq!(
            a.media
                .iter()
                .zip(&b.media)
                .any(|(x, y)| moved(x.version, y.version)),
            media,
            "{name}: media"
        );
    }
    // many-planes: the light also changes colour.
    let s = builtin::load("many-planes").unwrap();
    let (a, b) = (s.frame(0.0), s.frame(2.0));
    assert!((a.lights[0].intensity - b.lights[0].intensity).length() > 1.0);
}

#[test]
fn sphere_spot_light_is_on_the_sphere_axis() {
    // The 32-edge silhouette of Fig. 7 needs the light on the sphere's polar axis, and the
    // spot's cone caster has 32 sides.
    let s = builtin::load("sphere-spot").unwrap();
    let f = s.frame(0.0);
    let sphere = f.objects.iter().find(|o| o.name == "sphere").unwrap();
    let pole_axis = sphere
        .world_from_object
        .transform_vector3(glam::DVec3::Z)
        .normalize();
    let centre = sphere.world_from_object.transform_point3(glam::DVec3::ZERO);
    let to_light = (f.lights[0].position - centre).normalize();
    // Rotations of ±90° in f64: the axis is exact to ~1e-16.
    assert!(pole_axis.cross(to_light).length() < 1e-12);
    let spot = f.lights[0].spot.as_ref().unwrap();
    assert_eq!(spot.caster.triangles.len(), 32);
}

#[test]
fn valley_fog_is_a_height_fog_over_a_closed_terrain_under_a_sun_and_a_lantern() {
    let s = builtin::load("valley-fog").unwrap();
    let f = s.frame(0.0);
    let m = f.medium.as_ref().expect("a global medium");
    let fog = m.height_fog().expect("a height fog");
    assert_eq!((fog.base(), fog.scale()), (0.0, 0.7));
    // A low sun and one point light (the lantern), warm: more red than blue.
    let sun = f.lights.iter().find(|l| l.is_directional()).expect("a sun");
    let elevation = (-sun.directional.unwrap().y).asin().to_degrees();
    assert!((5.0..=30.0).contains(&elevation), "sun {elevation:.1}° up");
    let lanterns: Vec<_> = f.lights.iter().filter(|l| !l.is_directional()).collect();
    assert_eq!(lanterns.len(), 1);
    assert!(lanterns[0].intensity.x > 2.0 * lanterns[0].intensity.z);
    // The terrain is a closed caster, and the camera is above all of it.
    let terrain = f.objects.iter().find(|o| o.name == "terrain").unwrap();
    assert!(terrain.casts_shadow);
    let mesh = terrain.mesh.weld_exact();
    let topology = geometry::Topology::new(&mesh).unwrap();
    topology.validate(&mesh, true).unwrap();
    assert!(topology.is_closed());
    let top = terrain.mesh.bounds().max.y as f64;
    assert!(f.camera.position().y > top + 0.5);
    // The fog lies in the low ground: dense at the valley floor, under a tenth of that on the
    // hilltops; the lantern is in it.
    assert!(fog.density(DVec3::new(0.0, top, 0.0)) < 0.1);
    assert!(fog.density(lanterns[0].position) > 0.1);
}
