//! The validated scene: camera, lights, media, objects, tone mapping, and their animation.
//!
//! A [`Scene`] is what a scene file (or a glTF file, or a built-in name) describes, checked:
//! every number is finite and in range, every mesh is loaded. It is static data plus keyframe
//! [`Track`]s; [`Scene::frame`] evaluates it at a time t into a [`crate::Frame`], the view the
//! renderers draw.
//!
//! Transforms: an object's `world_from_object` = T(translation) · R(rotation) · S(scale), with
//! R = Rz(rz) · Ry(ry) · Rx(rx) for `rotation = [rx, ry, rz]` in degrees (the X rotation is
//! applied first). Animated rotation interpolates the three angles linearly.
//!
//! Spot lights, as the paper builds them (Biri et al. 2006, §6: "the spot light is obtained by
//! adding a cone above our point light"), are a point light inside an open cone. The scene keeps
//! both representations: the hard cone test (direction, cos of the half-angle, optional soft
//! edge) for renderers that test directions, and the open-cone caster mesh
//! ([`geometry::primitives::cone_open`]) placed at the light, which shadows everything outside
//! the cone, for the shadow-plane renderers (see [`Spot::cone_mesh`]).

use std::path::PathBuf;
use std::sync::Arc;

use geometry::Mesh;
use glam::{DMat3, DMat4, DVec3};
use scatter::{ConvexShape, Medium};

use crate::animation::Track;
use crate::camera::Camera;
use crate::tonemap::ToneMapping;

/// A complete, validated scene.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Scene name (`[scene] name`, default: the file stem).
    pub name: String,
    /// Free text (`[scene] description`, default empty).
    pub description: String,
    /// The file the scene was read from; `None` for scenes built in code.
    pub source: Option<PathBuf>,
    /// Length of the animation, seconds (`[scene] duration`, default: the end of the longest
    /// track, 0 for a still scene).
    pub duration: f64,
    /// The camera at rest (animated by `camera_animation`).
    pub camera: Camera,
    /// Optional keyframes of the camera position and look-at point.
    pub camera_animation: CameraAnimation,
    /// Exposure and tone mapping.
    pub tone_mapping: ToneMapping,
    /// The medium filling all space (`[medium]`), if any.
    pub medium: Option<Medium>,
    /// Bounded convex media (`[[media]]`).
    pub media: Vec<BoundedMedium>,
    /// Point, spot and directional lights (`[[lights]]`).
    pub lights: Vec<Light>,
    /// Drawn objects and shadow casters (`[[objects]]`).
    pub objects: Vec<Object>,
    /// Things the loader did not import, or defaulted, and said so (an orthographic glTF
    /// camera, say).
    pub notes: Vec<String>,
}

/// Keyframes of the camera; absent tracks keep the rest camera's value.
#[derive(Debug, Clone, Default)]
pub struct CameraAnimation {
    /// Camera position over time, metres.
    pub position: Option<Track<DVec3>>,
    /// Look-at point over time, metres.
    pub look_at: Option<Track<DVec3>>,
}

/// A homogeneous medium filling a convex region.
#[derive(Debug, Clone)]
pub struct BoundedMedium {
    /// Name (`name`, default `media[i]`).
    pub name: String,
    /// kt, albedo, phase, ambient.
    pub medium: Medium,
    /// The region at rest, world space.
    pub shape: ConvexShape,
    /// Offset of the region over time, metres (added to `shape`), if animated.
    pub translation: Option<Track<DVec3>>,
}

/// A point light, a spot light when `spot` is set, or a directional light (the sun, a light
/// at infinity) when `directional` is set.
#[derive(Debug, Clone)]
pub struct Light {
    /// Name (`name`, default `lights[i]`).
    pub name: String,
    /// Position S over time, metres. Unused for a directional light, which has none (it is at
    /// infinity): there a constant zero track.
    pub position: Track<DVec3>,
    /// Point and spot lights: RGB radiant intensity I over time, W/sr (power per unit solid
    /// angle, emitted the same in every direction of the light, or of the cone for a spot).
    ///
    /// Directional light: RGB irradiance E over time, W/m², on a surface facing the light
    /// (normal along −t), before any attenuation; it does not fall off with distance.
    pub intensity: Track<DVec3>,
    /// The cone of a spot light. `None` for point and directional lights (a directional light
    /// has no cone; [`Scene::frame`] ignores one set here).
    pub spot: Option<Spot>,
    /// `Some` for a directional light: the way its light travels over time, the direction t
    /// from the light toward the scene (the sun's light comes from −t). The track's values are
    /// non-zero; they are normalised when sampled ([`crate::FrameLight::directional`] is a unit
    /// vector). For a directional light `position` is unused and `intensity` is the irradiance
    /// in W/m². `None` for point and spot lights.
    pub directional: Option<Track<DVec3>>,
}

impl Light {
    /// Whether this is a directional light (`directional` is set).
    pub fn is_directional(&self) -> bool {
        self.directional.is_some()
    }
}

/// Why spot-light parameters are not acceptable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpotError {
    /// `cone_angle` is not in [[`Spot::MIN_CONE_ANGLE`], 85°].
    #[error("cone half-angle {0}° is not within [0.1°, 85°]")]
    ConeAngle(f64),
    /// `soft_edge` is not in [0°, cone_angle].
    #[error("soft edge {soft_edge}° is not within [0°, cone_angle = {cone_angle}°]")]
    SoftEdge {
        /// The rejected width, degrees.
        soft_edge: f64,
        /// The cone half-angle, degrees.
        cone_angle: f64,
    },
    /// `cone_length` is not finite and > 0.
    #[error("cone length {0} m is not finite and > 0")]
    ConeLength(f64),
    /// `cone_segments` is below 3 or above 65536.
    #[error("cone segments {0} is not within [3, 65536]")]
    ConeSegments(u32),
    /// A direction key is zero or not finite.
    #[error("direction key {index} is zero or not finite")]
    Direction {
        /// Index of the key.
        index: usize,
    },
}

/// The cone of a spot light, validated by [`Spot::new`]; read with the accessors.
#[derive(Debug, Clone)]
pub struct Spot {
    direction: Track<DVec3>,
    cone_angle_deg: f64,
    soft_edge_deg: f64,
    cone_length: f64,
    cone_segments: u32,
    cone_mesh: Arc<Mesh>,
}

impl Spot {
    /// Fraction of the cone length by which the caster's apex sits behind the light: the light
    /// must be strictly inside the open cone for its rim to be the silhouette.
    pub const APEX_BEHIND: f64 = 0.05;
    /// Default length of the open-cone caster, metres.
    pub const DEFAULT_CONE_LENGTH: f64 = 0.2;
    /// The narrowest cone half-angle, degrees. The renderers test the cone in f32, where
    /// 1 − cos θ ≈ θ²/2 falls below the spacing of f32 near 1 (6e-8) at θ ≈ 0.02°; at 1e-5°
    /// and below the three renderers leaked light and disagreed (issue 12). 0.1° leaves a
    /// factor of 25 in 1 − cos θ.
    pub const MIN_CONE_ANGLE: f64 = 0.1;
    /// Default number of sides of the open-cone caster (the paper's Fig. 7).
    pub const DEFAULT_CONE_SEGMENTS: u32 = 32;

    /// A spot cone: axis `direction` over time (keys normalized), half-angle `cone_angle_deg`
    /// in (0, 85], soft edge `soft_edge_deg` in [0, cone_angle], and its open-cone caster of
    /// `cone_length` metres (> 0) and `cone_segments` sides (3 to 65536).
    pub fn new(
        direction: Track<DVec3>,
        cone_angle_deg: f64,
        soft_edge_deg: f64,
        cone_length: f64,
        cone_segments: u32,
    ) -> Result<Spot, SpotError> {
        if !(Spot::MIN_CONE_ANGLE..=85.0).contains(&cone_angle_deg) {
            return Err(SpotError::ConeAngle(cone_angle_deg));
        }
        if !(soft_edge_deg >= 0.0 && soft_edge_deg <= cone_angle_deg) {
            return Err(SpotError::SoftEdge {
                soft_edge: soft_edge_deg,
                cone_angle: cone_angle_deg,
            });
        }
        if !(cone_length.is_finite() && cone_length > 0.0) {
            return Err(SpotError::ConeLength(cone_length));
        }
        if !(3..=1 << 16).contains(&cone_segments) {
            return Err(SpotError::ConeSegments(cone_segments));
        }
        let mut keys = direction.keys().to_vec();
        for (index, k) in keys.iter_mut().enumerate() {
            let d = k.value;
            if !d.is_finite() || d.length_squared() == 0.0 {
                return Err(SpotError::Direction { index });
            }
            k.value = d.normalize();
        }
        let direction = Track::new(keys, direction.wrap(), direction.interpolation())
            .map_err(|_| SpotError::Direction { index: 0 })?;
        let cone_mesh = Self::build_cone(cone_angle_deg, cone_length, cone_segments)
            .map_err(|_| SpotError::ConeAngle(cone_angle_deg))?;
        Ok(Spot {
            direction,
            cone_angle_deg,
            soft_edge_deg,
            cone_length,
            cone_segments,
            cone_mesh: Arc::new(cone_mesh),
        })
    }

    /// Cone axis over time, unit vectors.
    pub fn direction(&self) -> &Track<DVec3> {
        &self.direction
    }

    /// Half-angle of the cone, degrees, in (0, 85]: directions farther than this from the axis
    /// are dark.
    pub fn cone_angle_deg(&self) -> f64 {
        self.cone_angle_deg
    }

    /// Width of the soft edge inside the cone, degrees, in [0, cone_angle]: the intensity ramps
    /// (smoothstep) from 1 at `cone_angle − soft_edge` to 0 at `cone_angle`. 0 (the default) is
    /// a hard edge.
    pub fn soft_edge_deg(&self) -> f64 {
        self.soft_edge_deg
    }

    /// Length of the open-cone caster, metres (default 0.2).
    pub fn cone_length(&self) -> f64 {
        self.cone_length
    }

    /// Number of sides of the open-cone caster (default 32, the paper's Fig. 7).
    pub fn cone_segments(&self) -> u32 {
        self.cone_segments
    }

    /// The open-cone caster in cone space: the light at the origin looking along +Z.
    ///
    /// The cone's apex is `APEX_BEHIND · cone_length` behind the light, its rim at
    /// `cone_length` in front, its front faces inward, so the light faces every triangle and the
    /// rim is the silhouette. Its half-angle is chosen so that the rim polygon, seen from the
    /// light, *circumscribes* the circular cone of `cone_angle` (the middle of each rim edge is
    /// at exactly `cone_angle` from the axis): the hard cone test is inside the caster's
    /// opening, and the two differ only in the thin slivers between circle and polygon.
    pub fn cone_mesh(&self) -> &Mesh {
        &self.cone_mesh
    }

    pub(crate) fn cone_mesh_arc(&self) -> &Arc<Mesh> {
        &self.cone_mesh
    }

    /// Builds the light-space caster (see [`Spot::cone_mesh`]).
    pub(crate) fn build_cone(
        cone_angle_deg: f64,
        cone_length: f64,
        segments: u32,
    ) -> Result<Mesh, geometry::PrimitiveError> {
        let eps = Self::APEX_BEHIND * cone_length;
        let full = cone_length + eps;
        // Rim radius ρ at distance `cone_length` from the light such that the edge midpoints
        // (at ρ cos(π/n)) are seen at cone_angle: ρ = L tan α / cos(π/n).
        let rho = cone_length * cone_angle_deg.to_radians().tan()
            / (std::f64::consts::PI / f64::from(segments)).cos();
        let beta = (rho / full).atan();
        let mesh = geometry::primitives::cone_open(beta as f32, full as f32, segments)?;
        let to_light = DMat4::from_translation(DVec3::new(0.0, 0.0, -eps));
        Ok(mesh.transformed(&to_light.as_mat4()))
    }
}

/// A stable identifier of an object: its index in [`Scene::objects`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ObjectId(pub u32);

/// A Blinn–Phong material. Every renderer shades with [`Material::reflect`]: the radiance
/// reflected toward the eye from a light whose normal irradiance at the point is E is
/// `reflect(n, l, v) · E`, with the energy-normalized Blinn–Phong BRDF
/// f = kd/π + ks (n+8)/(8π) cos^n θh (Akenine-Möller et al., *Real-Time Rendering*, 4th ed.,
/// §9.8), θh the angle between the normal and the half vector of l and v.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Diffuse reflectance kd, RGB in [0, 1]. Default [0.8, 0.8, 0.8].
    pub diffuse: DVec3,
    /// Specular reflectance ks, RGB in [0, 1]. Default [0, 0, 0].
    pub specular: DVec3,
    /// Blinn–Phong exponent n (> 0). Default 32.
    pub shininess: f64,
}

impl Material {
    /// f · cos θi for unit normal `n`, unit direction to the light `l` and unit direction to the
    /// eye `v`; 0 when the light or the eye is below the surface. Multiply by the light's
    /// normal irradiance (I e^(−kt r) / r², W/m², for a point or spot light; E times the
    /// transmittance toward the light for a directional one) for the reflected radiance.
    pub fn reflect(&self, n: DVec3, l: DVec3, v: DVec3) -> DVec3 {
        let cos_i = n.dot(l);
        if cos_i <= 0.0 || n.dot(v) <= 0.0 {
            return DVec3::ZERO;
        }
        let h = (l + v).normalize_or_zero();
        let cos_h = n.dot(h).max(0.0);
        let inv_pi = std::f64::consts::FRAC_1_PI;
        let spec = (self.shininess + 8.0) * 0.125 * inv_pi * cos_h.powf(self.shininess);
        (self.diffuse * inv_pi + self.specular * spec) * cos_i
    }
}

impl Default for Material {
    fn default() -> Self {
        Material {
            diffuse: DVec3::splat(0.8),
            specular: DVec3::ZERO,
            shininess: 32.0,
        }
    }
}

/// A mesh placed in the scene.
#[derive(Debug, Clone)]
pub struct Object {
    /// Stable identifier: the index in [`Scene::objects`].
    pub id: ObjectId,
    /// Name (`name`, default the mesh file stem or the primitive's name and index).
    pub name: String,
    /// The mesh in object space.
    pub mesh: Arc<Mesh>,
    /// Surface material.
    pub material: Material,
    /// Whether it casts shadows (surface and volumetric). Default true.
    pub casts_shadow: bool,
    /// Whether it is drawn. Default true; an invisible caster only casts shadows.
    pub visible: bool,
    /// Translation over time, metres.
    pub translation: Track<DVec3>,
    /// Rotation [rx, ry, rz] over time, degrees (R = Rz·Ry·Rx).
    pub rotation_deg: Track<DVec3>,
    /// Scale per axis (static), default [1, 1, 1].
    pub scale: DVec3,
    /// The world-space mesh of a static object, computed once, with what it was computed
    /// from (used only while those still match the fields above).
    pub(crate) static_world: Option<StaticWorld>,
}

/// A cached world-space mesh and the inputs it was computed from.
#[derive(Debug, Clone)]
pub(crate) struct StaticWorld {
    pub source: Arc<Mesh>,
    pub world_from_object: DMat4,
    pub world: Arc<Mesh>,
}

impl Object {
    /// Whether the transform changes over time.
    pub fn is_animated(&self) -> bool {
        self.translation.keys().len() > 1 || self.rotation_deg.keys().len() > 1
    }

    /// world_from_object at time `t` (seconds).
    pub fn world_from_object(&self, t: f64) -> DMat4 {
        transform(
            self.translation.sample(t),
            self.rotation_deg.sample(t),
            self.scale,
        )
    }

    /// A static, visible, shadow-casting object with the default material, placed at the
    /// origin; set the public fields to change it. `id` is set by [`Scene::add_object`].
    pub fn new(name: impl Into<String>, mesh: Mesh) -> Object {
        Object {
            id: ObjectId(0),
            name: name.into(),
            mesh: Arc::new(mesh),
            material: Material::default(),
            casts_shadow: true,
            visible: true,
            translation: Track::constant(DVec3::ZERO),
            rotation_deg: Track::constant(DVec3::ZERO),
            scale: DVec3::ONE,
            static_world: None,
        }
        .finish()
    }

    /// The world-space mesh at time `t`: the cached one for a static object whose mesh and
    /// transform are those it was computed from, else transformed now.
    pub(crate) fn world_mesh(&self, world_from_object: &DMat4) -> Arc<Mesh> {
        if let Some(c) = &self.static_world
            && Arc::ptr_eq(&c.source, &self.mesh)
            && c.world_from_object == *world_from_object
        {
            return Arc::clone(&c.world);
        }
        Arc::new(self.mesh.transformed(&world_from_object.as_mat4()))
    }

    /// Caches the world mesh of a static object.
    pub(crate) fn finish(mut self) -> Object {
        self.static_world = None;
        if !self.is_animated() {
            let world_from_object = self.world_from_object(0.0);
            self.static_world = Some(StaticWorld {
                source: Arc::clone(&self.mesh),
                world_from_object,
                world: Arc::new(self.mesh.transformed(&world_from_object.as_mat4())),
            });
        }
        self
    }
}

/// T · Rz · Ry · Rx · S.
pub(crate) fn transform(translation: DVec3, rotation_deg: DVec3, scale: DVec3) -> DMat4 {
    let r = rotation_matrix(rotation_deg);
    DMat4::from_translation(translation) * DMat4::from_mat3(r) * DMat4::from_scale(scale)
}

/// Rz(rz) · Ry(ry) · Rx(rx), angles in degrees.
pub(crate) fn rotation_matrix(rotation_deg: DVec3) -> DMat3 {
    DMat3::from_rotation_z(rotation_deg.z.to_radians())
        * DMat3::from_rotation_y(rotation_deg.y.to_radians())
        * DMat3::from_rotation_x(rotation_deg.x.to_radians())
}

impl Scene {
    /// An empty scene (no medium, light or object) seen by `camera`, tone-mapped with the
    /// defaults; fill it with [`Scene::add_object`], [`Scene::add_light`] and the public fields.
    pub fn new(name: impl Into<String>, camera: Camera) -> Scene {
        Scene {
            name: name.into(),
            description: String::new(),
            source: None,
            duration: 0.0,
            camera,
            camera_animation: CameraAnimation::default(),
            tone_mapping: ToneMapping::default(),
            medium: None,
            media: Vec::new(),
            lights: Vec::new(),
            objects: Vec::new(),
            notes: Vec::new(),
        }
    }

    /// Adds an object, giving it the next [`ObjectId`] (its index), and returns that id.
    /// Extends `duration` to the end of its tracks.
    pub fn add_object(&mut self, mut object: Object) -> ObjectId {
        let id = ObjectId(self.objects.len() as u32);
        object.id = id;
        self.duration = self
            .duration
            .max(object.translation.end())
            .max(object.rotation_deg.end());
        self.objects.push(object.finish());
        id
    }

    /// Adds a light and returns its index. Extends `duration` to the end of its tracks.
    pub fn add_light(&mut self, light: Light) -> usize {
        let mut end = light.position.end().max(light.intensity.end());
        if let Some(s) = &light.spot {
            end = end.max(s.direction().end());
        }
        if let Some(d) = &light.directional {
            end = end.max(d.end());
        }
        self.duration = self.duration.max(end);
        self.lights.push(light);
        self.lights.len() - 1
    }

    /// Total number of triangles of the drawn (visible) objects.
    pub fn triangle_count(&self) -> usize {
        self.objects
            .iter()
            .filter(|o| o.visible)
            .map(|o| o.mesh.triangles.len())
            .sum()
    }

    /// Whether anything moves or changes over time.
    pub fn is_animated(&self) -> bool {
        self.duration > 0.0
    }
}
