//! glTF 2.0 import: a whole scene from a `.gltf`/`.glb` file.
//!
//! * **Meshes**: every triangle primitive of every node, placed by its node's world transform,
//!   through [`geometry::load_gltf`]; one [`Object`] per primitive, static, casting shadows,
//!   with diffuse reflectance = the material's base colour factor (RGB, glTF's default white
//!   when the primitive has no material; textures are not read).
//! * **Lights** (`KHR_lights_punctual`): point and spot lights at their node's world position,
//!   spots along the node's −Z axis. glTF gives intensity in candela (lm/sr); the renderer's
//!   intensity is radiometric (W/sr), so I = colour × intensity / 683, 683 lm/W being the
//!   luminous efficacy of the 555 nm light that defines the candela ([`LUMENS_PER_WATT`]).
//!   Spot cones: `cone_angle` = outerConeAngle, `soft_edge` = outer − inner. `range` is
//!   ignored (the paper's lights have none). Directional lights become directional
//!   [`Light`]s: glTF gives their intensity in lux (lm/m²), so the irradiance is
//!   E = colour × intensity / 683 W/m² by the same convention, and their light travels along
//!   the node's world −Z axis (normalised); the node's position is not used.
//! * **Camera**: the first node with a perspective camera: position, −Z view direction, +Y up,
//!   yfov, znear, zfar, and a resolution of 600 pixels high with its aspect ratio (800 × 600
//!   when none). Orthographic cameras are skipped with a note.
//!
//! A glTF file has no participating medium, and may have no camera or light. Then defaults
//! derived from the bounding sphere (centre c, radius r) of the meshes are used, each recorded in
//! [`Scene::notes`]: a camera 2.9 r from c looking at it from the direction (0.5, 0.4, 1), fov
//! 45°; a global isotropic medium with kt = 0.25 / r (optical depth 0.5 across the scene),
//! albedo 1; when the file has no light at all (point, spot or directional), a point light at
//! c + (0, 1.5 r, 0) with intensity π (1.5 r)² W/sr (irradiance π W/m² at c, so a white diffuse
//! surface there has radiance 1).

use std::path::Path;

use geometry::{GltfMesh, MeshError};
use glam::{DMat4, DVec3, Mat4};
use scatter::{Medium, Phase};

use crate::animation::Track;
use crate::camera::Camera;
use crate::error::SceneError;
use crate::limits::Limits;
use crate::model::{CameraAnimation, Light, Material, Object, ObjectId, Scene, Spot};
use crate::tonemap::ToneMapping;

/// Lumens per watt at 555 nm: candela → W/sr (point and spot lights), lux → W/m² (directional
/// lights).
pub const LUMENS_PER_WATT: f64 = 683.0;

fn gltf_error(path: &Path, e: &gltf::Error) -> SceneError {
    let (line, column) = match e {
        gltf::Error::Deserialize(j) => (j.line(), j.column()),
        _ => (0, 0),
    };
    SceneError::Gltf {
        path: path.to_owned(),
        line,
        column,
        message: e.to_string(),
    }
}

pub(crate) fn scene_from_gltf(path: &Path, limits: &Limits) -> Result<Scene, SceneError> {
    // One read of the file: the meshes from it, then the document again for what
    // load_gltf_bytes does not return (lights and cameras).
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: path.to_owned(),
        source,
    })?;
    let mesh_error = |e: MeshError| match &e {
        MeshError::Gltf { source, .. } => gltf_error(path, source),
        other => SceneError::Gltf {
            path: path.to_owned(),
            line: 0,
            column: 0,
            message: other.to_string(),
        },
    };
    let meshes: Vec<GltfMesh> =
        geometry::load_gltf_bytes(path, &bytes, &limits.load_options()).map_err(mesh_error)?;
    let doc = geometry::parse_gltf(path, &bytes).map_err(mesh_error)?;

    let mut notes = Vec::new();
    let mut objects = Vec::new();
    for g in &meshes {
        let colour = g
            .base_color
            .map(|c| DVec3::new(c[0].into(), c[1].into(), c[2].into()));
        let name = g
            .node_name
            .clone()
            .or_else(|| g.mesh_name.clone())
            .unwrap_or_else(|| format!("node{}", g.node));
        let material = Material {
            diffuse: colour.unwrap_or(DVec3::ONE).clamp(DVec3::ZERO, DVec3::ONE),
            ..Material::default()
        };
        objects.push(
            Object {
                id: ObjectId(objects.len() as u32),
                name: format!("{name}/{}", g.primitive),
                mesh: std::sync::Arc::new(g.world_mesh()),
                material,
                casts_shadow: true,
                visible: true,
                translation: Track::constant(DVec3::ZERO),
                rotation_deg: Track::constant(DVec3::ZERO),
                scale: DVec3::ONE,
                static_world: None,
            }
            .finish(),
        );
    }

    // World transforms of all nodes, from every root (a node no other node lists as child).
    let n = doc.nodes().len();
    let mut is_child = vec![false; n];
    for node in doc.nodes() {
        for c in node.children() {
            is_child[c.index()] = true;
        }
    }
    let mut world: Vec<Option<DMat4>> = vec![None; n];
    let mut stack: Vec<(gltf::Node<'_>, DMat4)> = doc
        .nodes()
        .filter(|nd| !is_child[nd.index()])
        .map(|nd| (nd, DMat4::IDENTITY))
        .collect();
    while let Some((node, parent)) = stack.pop() {
        if world[node.index()].is_some() {
            continue; // a malformed file with a cycle or a shared child: first placement wins
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix()).as_dmat4();
        let m = parent * local;
        world[node.index()] = Some(m);
        for c in node.children() {
            stack.push((c, m));
        }
    }

    // Bounding sphere of the meshes, for defaults.
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for o in &objects {
        let b = o.mesh.bounds();
        lo = lo.min(b.min.as_dvec3());
        hi = hi.max(b.max.as_dvec3());
    }
    let (centre, radius) = if lo.is_finite() && hi.is_finite() {
        ((lo + hi) * 0.5, ((hi - lo).length() * 0.5).max(1e-3))
    } else {
        (DVec3::ZERO, 1.0)
    };

    let mut lights = Vec::new();
    let mut camera = None;
    for node in doc.nodes() {
        let Some(m) = world[node.index()] else {
            continue;
        };
        let position = m.transform_point3(DVec3::ZERO);
        let forward = m.transform_vector3(DVec3::NEG_Z).normalize_or_zero();
        let node_name = node
            .name()
            .map(str::to_owned)
            .unwrap_or_else(|| format!("node{}", node.index()));
        let reach = position.abs().max_element();
        // A directional light has no position: only point and spot lights and cameras are
        // placed by their node's translation.
        let placed_light = node
            .light()
            .is_some_and(|l| !matches!(l.kind(), gltf::khr_lights_punctual::Kind::Directional));
        if (placed_light || node.camera().is_some())
            && (reach.is_nan() || reach > geometry::MAX_COORDINATE)
        {
            return Err(SceneError::Gltf {
                path: path.to_owned(),
                line: 0,
                column: 0,
                message: format!(
                    "node {} places its light or camera at {position}, outside the scene-scale range ±{:e} (see docs/scene-format.md, \"Ranges and budgets\")",
                    node.index(),
                    geometry::MAX_COORDINATE
                ),
            });
        }
        if let Some(light) = node.light() {
            let c = light.color();
            // Point and spot: colour × cd / (lm/W) = W/sr. Directional: colour × lux / (lm/W)
            // = W/m².
            let intensity = DVec3::new(c[0].into(), c[1].into(), c[2].into())
                * f64::from(light.intensity())
                / LUMENS_PER_WATT;
            let name = light.name().map(str::to_owned).unwrap_or(node_name.clone());
            let bad = |what: String| SceneError::Gltf {
                path: path.to_owned(),
                line: 0,
                column: 0,
                message: format!("light `{name}` (node {}): {what}", node.index()),
            };
            let (position, spot, directional) = match light.kind() {
                gltf::khr_lights_punctual::Kind::Directional => {
                    if !intensity.is_finite() || intensity.min_element() < 0.0 {
                        return Err(bad(format!(
                            "irradiance {intensity} W/m² (colour × intensity / {LUMENS_PER_WATT}) is not finite and non-negative"
                        )));
                    }
                    if forward == DVec3::ZERO {
                        return Err(bad(
                            "the node's transform has no −Z direction for the directional light to travel along".into(),
                        ));
                    }
                    // At infinity: no position; the light travels along the node's −Z.
                    (DVec3::ZERO, None, Some(Track::constant(forward)))
                }
                kind => {
                    if !position.is_finite()
                        || !intensity.is_finite()
                        || intensity.min_element() < 0.0
                    {
                        return Err(bad(format!(
                            "position {position} or intensity {intensity} is not finite and non-negative"
                        )));
                    }
                    let spot = match kind {
                        gltf::khr_lights_punctual::Kind::Spot {
                            inner_cone_angle,
                            outer_cone_angle,
                        } => {
                            let outer = f64::from(outer_cone_angle).to_degrees();
                            let inner = f64::from(inner_cone_angle).to_degrees();
                            if !(outer > 0.0 && outer <= 85.0) {
                                return Err(bad(format!(
                                    "outerConeAngle {outer}° is not within (0°, 85°]"
                                )));
                            }
                            if !(inner >= 0.0 && inner < outer) {
                                return Err(bad(format!(
                                    "innerConeAngle {inner}° is not within [0°, outer)"
                                )));
                            }
                            if forward == DVec3::ZERO {
                                return Err(bad("the node's transform has no −Z direction".into()));
                            }
                            Some(
                                Spot::new(
                                    Track::constant(forward),
                                    outer,
                                    outer - inner,
                                    Spot::DEFAULT_CONE_LENGTH,
                                    Spot::DEFAULT_CONE_SEGMENTS,
                                )
                                .map_err(|e| bad(e.to_string()))?,
                            )
                        }
                        gltf::khr_lights_punctual::Kind::Point
                        | gltf::khr_lights_punctual::Kind::Directional => None,
                    };
                    (position, spot, None)
                }
            };
            lights.push(Light {
                name,
                position: Track::constant(position),
                intensity: Track::constant(intensity),
                spot,
                directional,
            });
        }
        if camera.is_none()
            && let Some(cam) = node.camera()
        {
            match cam.projection() {
                gltf::camera::Projection::Perspective(p) => {
                    let up = m.transform_vector3(DVec3::Y);
                    let distance = (centre - position).dot(forward).max(1.0);
                    // 600 pixels high at the camera's aspect ratio, within the image budget
                    // (an aspectRatio of 1e9 once asked for a 4294967295-pixel width).
                    let resolution = match p.aspect_ratio() {
                        Some(a) if a.is_finite() && a > 0.0 => {
                            let width = (600.0 * f64::from(a)).round().max(1.0);
                            let asked = if width < 1e18 { width as u64 } else { u64::MAX };
                            limits.check_image(asked, 600).map_err(|e| SceneError::Gltf {
                                path: path.to_owned(),
                                line: 0,
                                column: 0,
                                message: format!(
                                    "camera of node {}: aspectRatio {a} gives a {asked}x600 image: {e}",
                                    node.index()
                                ),
                            })?;
                            [asked as u32, 600]
                        }
                        _ => Camera::DEFAULT_RESOLUTION,
                    };
                    let far = p.zfar().map(f64::from).unwrap_or(Camera::DEFAULT_FAR);
                    let c = Camera::new(
                        position,
                        position + forward * distance,
                        up,
                        f64::from(p.yfov()).to_degrees(),
                        resolution,
                        f64::from(p.znear()),
                        far,
                    )
                    .map_err(|e| SceneError::Gltf {
                        path: path.to_owned(),
                        line: 0,
                        column: 0,
                        message: format!("camera of node {}: {e}", node.index()),
                    })?;
                    camera = Some(c);
                }
                gltf::camera::Projection::Orthographic(_) => {
                    notes.push(format!("orthographic camera of node `{node_name}` skipped"));
                }
            }
        }
    }

    let camera = match camera {
        Some(c) => c,
        None => {
            notes.push(
                "no perspective camera in the file: default camera framing the meshes".into(),
            );
            let dir = DVec3::new(0.5, 0.4, 1.0).normalize();
            let distance = 1.1 * radius / (0.5 * Camera::DEFAULT_FOV_Y_DEG.to_radians()).sin();
            Camera::new(
                centre + dir * distance,
                centre,
                DVec3::Y,
                Camera::DEFAULT_FOV_Y_DEG,
                Camera::DEFAULT_RESOLUTION,
                (distance * 1e-3).max(1e-4),
                (distance + radius) * 10.0,
            )
            .map_err(|e| SceneError::Gltf {
                path: path.to_owned(),
                line: 0,
                column: 0,
                message: format!("default camera: {e}"),
            })?
        }
    };
    if lights.is_empty() {
        notes.push(
            "no light (point, spot or directional) in the file: default point light above the meshes"
                .into(),
        );
        let d = 1.5 * radius;
        lights.push(Light {
            name: "default".into(),
            position: Track::constant(centre + DVec3::new(0.0, d, 0.0)),
            intensity: Track::constant(DVec3::splat(std::f64::consts::PI * d * d)),
            spot: None,
            directional: None,
        });
    }
    notes.push("glTF has no participating medium: default isotropic global medium".into());
    let kt = 0.25 / radius;
    let medium = Medium::new([kt; 3], [1.0; 3], Phase::Isotropic, [0.0; 3]).map_err(|e| {
        SceneError::Gltf {
            path: path.to_owned(),
            line: 0,
            column: 0,
            message: format!("default medium: {e}"),
        }
    })?;

    Ok(Scene {
        name: path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "gltf".into()),
        description: format!("imported from {}", path.display()),
        source: Some(path.to_owned()),
        duration: 0.0,
        camera,
        camera_animation: CameraAnimation::default(),
        tone_mapping: ToneMapping::default(),
        medium: Some(medium),
        media: Vec::new(),
        lights,
        objects,
        notes,
    })
}
