//! glTF import: meshes with their node transforms, base colours, KHR_lights_punctual point and
//! spot lights (candela → W/sr) and directional lights (lux → W/m², see also
//! tests/directional.rs), the camera, and defaults where the file has none.
//!
//! The test file is written here by hand: a tetrahedron (4 vertices, 4 triangles) in a base64
//! data-URI buffer, a material, three lights (point, spot, directional) and a perspective camera.

use std::path::{Path, PathBuf};

use glam::DVec3;
use scene::Scene;

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(A[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The tetrahedron (0,0,0), (1,0,0), (0,1,0), (0,0,1), outward counter-clockwise faces.
fn buffer() -> Vec<u8> {
    let positions: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let indices: [u16; 12] = [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
    let mut b = Vec::new();
    for p in positions {
        for c in p {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in indices {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b
}

fn gltf_json(with_lights_and_camera: bool) -> String {
    let data = base64(&buffer());
    let (extensions, light_nodes, camera) = if with_lights_and_camera {
        (
            r#""extensionsUsed": ["KHR_lights_punctual"],
  "extensions": {"KHR_lights_punctual": {"lights": [
    {"type": "point", "name": "bulb", "color": [1.0, 0.5, 0.25], "intensity": 683.0},
    {"type": "spot", "name": "spot", "intensity": 1366.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}},
    {"type": "directional", "name": "sun", "intensity": 3.0}
  ]}},"#,
            r#",
    {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0, 3, 0]},
    {"extensions": {"KHR_lights_punctual": {"light": 1}}, "translation": [0, 2, 2],
     "rotation": [-0.70710678, 0, 0, 0.70710678]},
    {"extensions": {"KHR_lights_punctual": {"light": 2}}},
    {"camera": 0, "translation": [0, 1, 6]}"#,
            r#""cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 50, "aspectRatio": 1.5}}],"#,
        )
    } else {
        ("", "", "")
    };
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  {extensions}
  "scene": 0,
  "scenes": [{{"nodes": [0]}}],
  "nodes": [
    {{"mesh": 0, "name": "tet", "translation": [1, 0, 0]}}{light_nodes}
  ],
  {camera}
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1, "material": 0}}]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.2, 0.4, 0.6, 1.0]}}}}],
  "buffers": [{{"byteLength": 72, "uri": "data:application/octet-stream;base64,{data}"}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": 48}},
    {{"buffer": 0, "byteOffset": 48, "byteLength": 24}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1]}},
    {{"bufferView": 1, "componentType": 5123, "count": 12, "type": "SCALAR"}}
  ]
}}
"#
    )
}

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("crepuscular-scene-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

// The values compared below pass through f32 (glTF stores f32) and a few f64 operations:
// 1e-6 absolute is well above f32 rounding of numbers of order 1 (6e-8) and far below any
// conversion mistake (a factor, a sign, a degree/radian swap).
const EPS: f64 = 1e-6;

#[test]
fn imports_mesh_colour_lights_and_camera() {
    let path = write("full.gltf", &gltf_json(true));
    let s = Scene::from_gltf(&path).unwrap_or_else(|e| panic!("{e}"));

    // Mesh: 4 triangles, placed by its node's translation.
    assert_eq!(s.objects.len(), 1);
    assert_eq!(s.triangle_count(), 4);
    let f = s.frame(0.0);
    let o = &f.objects[0];
    let b = o.mesh.bounds();
    assert!(
        (b.min.as_dvec3() - DVec3::new(1.0, 0.0, 0.0)).length() < EPS,
        "{b:?}"
    );
    assert!(
        (b.max.as_dvec3() - DVec3::new(2.0, 1.0, 1.0)).length() < EPS,
        "{b:?}"
    );
    assert!((o.material.diffuse - DVec3::new(0.2, 0.4, 0.6)).length() < EPS);
    assert!(o.casts_shadow && o.visible);

    // Lights: the point, the spot and the directional one (an unrotated node: along −Z,
    // 3 lux of white / 683 lm/W).
    assert_eq!(s.lights.len(), 3, "{:?}", s.lights);
    let sun = &f.lights[2];
    assert_eq!(sun.name, "sun");
    assert_eq!(sun.directional, Some(DVec3::NEG_Z));
    assert!((sun.intensity - DVec3::splat(3.0 / 683.0)).length() < EPS);
    let point = &f.lights[0];
    assert_eq!(point.name, "bulb");
    assert!(point.spot.is_none());
    assert!((point.position - DVec3::new(0.0, 3.0, 0.0)).length() < EPS);
    // 683 cd × colour / 683 lm/W.
    assert!(
        (point.intensity - DVec3::new(1.0, 0.5, 0.25)).length() < EPS,
        "{}",
        point.intensity
    );
    let spot = &f.lights[1];
    assert!((spot.position - DVec3::new(0.0, 2.0, 2.0)).length() < EPS);
    assert!((spot.intensity - DVec3::splat(2.0)).length() < EPS);
    let cone = spot.spot.as_ref().expect("a spot");
    // The node is rotated −90° about X, so its −Z axis points down.
    assert!(
        (cone.direction - DVec3::NEG_Y).length() < EPS,
        "{}",
        cone.direction
    );
    assert!((cone.half_angle - 0.5).abs() < EPS);
    assert!((cone.soft_edge - 0.3).abs() < EPS);
    assert!((cone.cos_inner - 0.2f64.cos()).abs() < EPS);

    // Camera: position, −Z view, yfov, aspect → 900 × 600, clip planes.
    let c = &f.camera;
    assert!((c.position() - DVec3::new(0.0, 1.0, 6.0)).length() < EPS);
    assert!((c.forward() - DVec3::NEG_Z).length() < EPS);
    assert!((c.fov_y_deg() - 0.8f64.to_degrees()).abs() < 1e-4);
    assert_eq!(c.resolution(), [900, 600]);
    assert!((c.near() - 0.1).abs() < EPS && (c.far() - 50.0).abs() < EPS);

    // No medium in glTF: the default one, optical depth 0.5 across the bounding sphere.
    let m = s.medium.as_ref().expect("default medium");
    let r = (DVec3::new(2.0, 1.0, 1.0) - DVec3::new(1.0, 0.0, 0.0)).length() / 2.0;
    assert!((m.kt()[0] * 2.0 * r - 0.5).abs() < 1e-5);
}

#[test]
fn defaults_when_the_file_has_no_light_or_camera() {
    let path = write("bare.gltf", &gltf_json(false));
    let s = Scene::from_gltf(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.lights.len(), 1);
    assert!(s.notes.iter().any(|n| n.contains("camera")));
    assert!(s.notes.iter().any(|n| n.contains("light")));
    // The default camera looks at the centre of the meshes and sees all of them.
    let f = s.frame(0.0);
    let centre = DVec3::new(1.5, 0.5, 0.5);
    assert!((f.camera.look_at() - centre).length() < EPS);
    for p in &f.objects[0].mesh.positions {
        let (px, _) = f.camera.project(p.as_dvec3(), 800, 600).unwrap();
        assert!(
            (0.0..800.0).contains(&px.x) && (0.0..600.0).contains(&px.y),
            "{px}"
        );
    }
    // The default light is above the meshes.
    assert!(f.lights[0].position.y > 1.0);
}

#[test]
fn scene_file_object_referencing_gltf() {
    let gltf = write("obj.gltf", &gltf_json(true));
    let dir = gltf.parent().unwrap();
    let text = "[camera]\nposition = [0, 1, 5]\nlook_at = [0, 0, 0]\n\n\
                [[objects]]\nmesh = \"obj.gltf\"\ntranslation = [0, 2, 0]\n\n\
                [[objects]]\nmesh = \"obj.gltf\"\nmaterial = { diffuse = [0.9, 0.1, 0.1] }\n";
    let s = Scene::from_toml_str(text, dir.join("s.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.objects.len(), 2);
    let f = s.frame(0.0);
    // glTF world placement (x + 1), then the object's translation (y + 2).
    let b = f.objects[0].mesh.bounds();
    assert!(
        (b.min.as_dvec3() - DVec3::new(1.0, 2.0, 0.0)).length() < EPS,
        "{b:?}"
    );
    // The base colour is the default diffuse; a material in the scene file overrides it.
    assert!((f.objects[0].material.diffuse - DVec3::new(0.2, 0.4, 0.6)).length() < EPS);
    assert!((f.objects[1].material.diffuse - DVec3::new(0.9, 0.1, 0.1)).length() < EPS);
    // Scene::from_file dispatches .gltf to the importer.
    let s = Scene::from_file(&gltf).unwrap();
    assert_eq!(s.lights.len(), 3);
    assert_eq!(s.source.as_deref(), Some(Path::new(&gltf)));
}

#[test]
fn bad_spot_angle_is_an_error_naming_the_light() {
    let text = gltf_json(true).replace("\"outerConeAngle\": 0.5", "\"outerConeAngle\": 1.55");
    let path = write("wide.gltf", &text);
    let e = Scene::from_gltf(&path).unwrap_err().to_string();
    assert!(e.contains("spot") && e.contains("outerConeAngle"), "{e}");
}
