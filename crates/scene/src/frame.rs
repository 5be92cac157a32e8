//! The scene evaluated at one time: what every renderer draws.
//!
//! [`Scene::frame`] samples every track at time t (seconds) and returns world-space values:
//! the camera, each light's position, RGB intensity and spot cone (or, for a directional
//! light, its unit travel direction and irradiance), the global medium, each bounded medium's
//! shape moved by its track, each object's world-space mesh and transform.
//!
//! **Change detection.** Silhouettes need recomputing only for casters that moved, or for every
//! caster of a light that moved (docs/architecture.md §5). Frames are stateless values, so each
//! object, light and medium carries a `version`: a 64-bit FNV-1a hash of the bit patterns of
//! its placement (the world transform; the light position, spot axis and a directional
//! light's direction; a medium's shape and, for a height fog, its base and scale height, which
//! place its density; [`Frame::medium_version`] for the global medium). Equal
//! versions mean bit-identical placement; compare a frame's versions with those cached from an
//! earlier frame ([`FrameObject::moved_since`]). Static things have the same version at every t.
//!
//! **Spot cones.** A spot light's open-cone caster ([`FrameSpot::caster`]) shadows only its own
//! light and is never drawn; [`Frame::casters`] lists, for one light, the objects that cast
//! shadows plus that light's cone. A directional light never has a cone.
//!
//! **Directional lights.** A light at infinity ([`FrameLight::directional`]) has a unit
//! travel direction t and no position ([`FrameLight::position`] is zero); its
//! [`FrameLight::intensity`] is an irradiance (W/m²), and [`FrameLight::source`] gives the
//! shadow geometry's [`LightSource::Directional`].

use std::sync::Arc;

use geometry::{LightSource, Mesh};
use glam::{DMat4, DQuat, DVec3};
use scatter::{ConvexShape, Medium};

use crate::camera::Camera;
use crate::model::{Material, ObjectId, Scene, rotation_matrix};
use crate::tonemap::ToneMapping;

/// The scene at one time.
#[derive(Debug, Clone)]
pub struct Frame {
    /// The time the frame was evaluated at, seconds.
    pub time: f64,
    /// The camera at that time.
    pub camera: Camera,
    /// Exposure and tone mapping.
    pub tone_mapping: ToneMapping,
    /// The medium filling all space, if any.
    pub medium: Option<Medium>,
    /// Bounded media, in scene order.
    pub media: Vec<FrameMedium>,
    /// Lights, in scene order.
    pub lights: Vec<FrameLight>,
    /// Objects, in scene order (`objects[i].id == ObjectId(i)`).
    pub objects: Vec<FrameObject>,
}

/// A bounded medium at one time.
#[derive(Debug, Clone)]
pub struct FrameMedium {
    /// Index in [`Scene::media`].
    pub index: usize,
    /// Name.
    pub name: String,
    /// Its region, world space.
    pub shape: ConvexShape,
    /// kt, albedo, phase, ambient, height fog.
    pub medium: Medium,
    /// Hash of the shape's placement and of the height fog's base and scale height, if any
    /// (see the module doc).
    pub version: u64,
}

/// A light at one time.
#[derive(Debug, Clone)]
pub struct FrameLight {
    /// Index in [`Scene::lights`].
    pub index: usize,
    /// Name.
    pub name: String,
    /// Position S, metres. `DVec3::ZERO` for a directional light, which has none (use
    /// [`FrameLight::source`] rather than this where a light may be directional).
    pub position: DVec3,
    /// Point and spot lights: RGB radiant intensity I, W/sr. Directional light: RGB
    /// irradiance E, W/m², on a surface facing the light (normal along −t), before any
    /// attenuation.
    pub intensity: DVec3,
    /// The cone, for a spot light (never for a directional light).
    pub spot: Option<FrameSpot>,
    /// For a directional light, the unit vector t along which its light travels at this time
    /// (the light comes from −t); `None` for point and spot lights. A sample of the direction
    /// track that is zero (antiparallel keys, halfway) gives −Y.
    pub directional: Option<DVec3>,
    /// Hash of position, spot axis and directional direction (see the module doc): silhouettes
    /// depend on nothing else.
    pub version: u64,
}

impl FrameLight {
    /// The light as the shadow geometry sees it: [`LightSource::Directional`]`(t)` for a
    /// directional light, else [`LightSource::Point`]`(position)`.
    pub fn source(&self) -> LightSource {
        match self.directional {
            Some(t) => LightSource::Directional(t),
            None => LightSource::Point(self.position),
        }
    }

    /// Whether this is a directional light (a light at infinity).
    pub fn is_directional(&self) -> bool {
        self.directional.is_some()
    }

    /// The fraction of the intensity emitted toward the world point `p`: 1 for a point or
    /// directional light; for a spot, [`FrameSpot::falloff`] of the direction S→p.
    pub fn emission_toward(&self, p: DVec3) -> f64 {
        if self.is_directional() {
            return 1.0;
        }
        match &self.spot {
            None => 1.0,
            Some(spot) => spot.falloff((p - self.position).normalize_or_zero()),
        }
    }
}

/// A spot light's cone at one time.
#[derive(Debug, Clone)]
pub struct FrameSpot {
    /// Cone axis, unit vector.
    pub direction: DVec3,
    /// Half-angle of the cone, radians.
    pub half_angle: f64,
    /// Width of the soft edge, radians (0 = hard edge).
    pub soft_edge: f64,
    /// cos(half_angle): a unit direction w from the light is inside the cone when
    /// w·direction ≥ cos_half_angle.
    pub cos_half_angle: f64,
    /// cos(half_angle − soft_edge): at and above this the spot emits fully.
    pub cos_inner: f64,
    /// The open-cone caster at the light, world space: shadows everything outside the cone for
    /// this light only; not drawn.
    pub caster: Arc<Mesh>,
    /// The same caster in cone space (light at the origin, axis +Z; see
    /// [`crate::Spot::cone_mesh`]), for renderers that keep object-space casters.
    pub cone_mesh: Arc<Mesh>,
    /// Cone space → world: rotation taking +Z to `direction`, then translation to the light.
    pub world_from_cone: DMat4,
}

impl FrameSpot {
    /// Whether the renderers draw a soft edge (`soft_edge` > 0): only then is
    /// [`FrameSpot::falloff`] applied; a hard spot is bounded by its cone mesh alone.
    pub fn has_soft_edge(&self) -> bool {
        self.soft_edge > 0.0
    }

    /// Emission factor for a unit direction `w` leaving the light: 0 outside the cone, 1 inside
    /// the soft edge, smoothstep in between (on the cosine). With no soft edge: a hard step.
    pub fn falloff(&self, w: DVec3) -> f64 {
        let c = w.dot(self.direction);
        if c < self.cos_half_angle {
            0.0
        } else if c >= self.cos_inner {
            1.0
        } else {
            let s = (c - self.cos_half_angle) / (self.cos_inner - self.cos_half_angle);
            s * s * (3.0 - 2.0 * s)
        }
    }

    /// Where the line `origin + x·dir` (x any real, `dir` non-zero, not necessarily unit)
    /// crosses the circular cone of apex `apex` (the light position S), axis
    /// [`FrameSpot::direction`] and half-angle acos(`cos_angle`): the cone of the unit
    /// directions w from S with w·direction = `cos_angle`. Pass [`FrameSpot::cos_half_angle`]
    /// for the outer cone (where the falloff reaches 0) and [`FrameSpot::cos_inner`] for the
    /// inner one (where it reaches 1).
    ///
    /// With v = c + y·dir, c = origin + x0·dir − apex the line's closest point to the apex
    /// (x = x0 + y), and axis a, the cone is (v·a)² = cos²·|v|², a quadratic in y solved in the cancellation-free form (q = −(b' + sign(b')·√(b'² − AC)),
    /// roots q/A and C/q); only roots on the nappe in front of the light (v·a > 0) are kept,
    /// so the backward nappe of the quadratic is never reported. Returns 0, 1 or 2 distances
    /// in increasing order; a tangent line gives a double root or none, depending on
    /// rounding. `cos_angle` outside (0, 1] gives no crossings (the scene's cone angles are
    /// in (0°, 85°]).
    pub fn cone_crossings(
        &self,
        apex: DVec3,
        cos_angle: f64,
        origin: DVec3,
        dir: DVec3,
    ) -> ConeCrossings {
        let mut out = ConeCrossings::default();
        if !(cos_angle > 0.0 && cos_angle <= 1.0) {
            return out;
        }
        let axis = self.direction;
        // Measured from the line's closest point to the apex, x = x0 + y: from `origin`, |c|
        // would be the distance to the light, and for a line passing close to it b'² − AC
        // cancels (in f32 on the GPU, at millimetres from a light 10 m away, to nothing).
        let to_apex = apex - origin;
        let x0 = to_apex.dot(dir) / dir.dot(dir);
        let c = x0 * dir - to_apex;
        let k = cos_angle * cos_angle;
        let (dv, cv) = (dir.dot(axis), c.dot(axis));
        // A x² + 2 b' x + C = 0.
        let qa = dv * dv - k * dir.dot(dir);
        let qb = cv * dv - k * c.dot(dir);
        let qc = cv * cv - k * c.dot(c);
        let disc = qb * qb - qa * qc;
        if disc.is_nan() || disc < 0.0 {
            return out;
        }
        let q = -(qb + disc.sqrt().copysign(qb));
        let mut keep = |y: f64| {
            if y.is_finite() && cv + y * dv > 0.0 {
                out.x[out.len] = x0 + y;
                out.len += 1;
            }
        };
        if q == 0.0 {
            // b' = 0 and b'² = AC: x = 0 is a double root when A ≠ 0 (then C = 0); with A = 0
            // as well the line lies on the cone or never meets it.
            if qa != 0.0 {
                keep(0.0);
            }
        } else {
            keep(qc / q);
            if qa != 0.0 {
                keep(q / qa);
            }
        }
        if out.len == 2 && out.x[1] < out.x[0] {
            out.x.swap(0, 1);
        }
        out
    }
}

/// The crossings of a line with a spot's circular cone ([`FrameSpot::cone_crossings`]): up to
/// two distances along the line, ascending.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ConeCrossings {
    x: [f64; 2],
    len: usize,
}

impl ConeCrossings {
    /// The crossing distances, ascending (0, 1 or 2 of them).
    pub fn as_slice(&self) -> &[f64] {
        &self.x[..self.len]
    }
}

/// An object at one time.
#[derive(Debug, Clone)]
pub struct FrameObject {
    /// Stable identifier (index in [`Scene::objects`]).
    pub id: ObjectId,
    /// Name.
    pub name: String,
    /// The mesh in world space (shared, not copied, for static objects).
    pub mesh: Arc<Mesh>,
    /// The mesh in object space (shared with the scene), for renderers that keep object-space
    /// casters and update only their transform.
    pub object_mesh: Arc<Mesh>,
    /// The transform that placed it: `mesh` = `object_mesh` transformed by this.
    pub world_from_object: DMat4,
    /// Surface material.
    pub material: Material,
    /// Whether it casts shadows.
    pub casts_shadow: bool,
    /// Whether it is drawn.
    pub visible: bool,
    /// Whether its transform is animated at all.
    pub animated: bool,
    /// Hash of `world_from_object` (see the module doc).
    pub version: u64,
}

impl FrameObject {
    /// Whether this object's placement differs from `earlier`'s (same object, another frame).
    pub fn moved_since(&self, earlier: &FrameObject) -> bool {
        self.id != earlier.id || self.version != earlier.version
    }
}

/// What casts a shadow for a light.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CasterId {
    /// An object of the scene.
    Object(ObjectId),
    /// The open cone of the spot light with this index.
    SpotCone(usize),
}

/// A shadow caster for one light: a world-space mesh with an identity and a version.
#[derive(Debug, Clone, Copy)]
pub struct Caster<'a> {
    /// Which caster.
    pub id: CasterId,
    /// Its world-space mesh.
    pub mesh: &'a Mesh,
    /// Its placement hash: recompute its silhouette when this or the light's version changes.
    pub version: u64,
    /// Whether it is drawn (an object's `visible`; a spot's cone never is). A view ray can
    /// cross an undrawn caster, so its light-facing triangles are flip surfaces too
    /// (`geometry::flips`).
    pub drawn: bool,
}

impl Frame {
    /// The shadow casters of light `light`: every object with `casts_shadow`, then the light's
    /// own cone if it is a spot (a directional light has none). Empty for an out-of-range
    /// index.
    pub fn casters(&self, light: usize) -> Vec<Caster<'_>> {
        let Some(l) = self.lights.get(light) else {
            return Vec::new();
        };
        let mut out: Vec<Caster<'_>> = self
            .objects
            .iter()
            .filter(|o| o.casts_shadow)
            .map(|o| Caster {
                id: CasterId::Object(o.id),
                mesh: &o.mesh,
                version: o.version,
                drawn: o.visible,
            })
            .collect();
        if let Some(spot) = &l.spot {
            out.push(Caster {
                id: CasterId::SpotCone(light),
                mesh: &spot.caster,
                version: l.version,
                drawn: false,
            });
        }
        out
    }

    /// Hash of the global medium's placement, like [`FrameMedium::version`]: of its height
    /// fog's base and scale height (the same value for every homogeneous global medium, which
    /// fills all space alike); `None` without a global medium.
    pub fn medium_version(&self) -> Option<u64> {
        self.medium
            .as_ref()
            .map(|m| medium_hash(Fnv::new().finish(), m))
    }

    /// Number of triangles drawn (visible objects).
    pub fn triangle_count(&self) -> usize {
        self.objects
            .iter()
            .filter(|o| o.visible)
            .map(|o| o.mesh.triangles.len())
            .sum()
    }
}

impl Scene {
    /// The scene at time `t`, seconds (tracks wrap or clamp as they say; a NaN time samples
    /// each track's first key).
    pub fn frame(&self, t: f64) -> Frame {
        let camera = self.camera_at(t);
        let media = self
            .media
            .iter()
            .enumerate()
            .map(|(index, m)| {
                let offset = m
                    .translation
                    .as_ref()
                    .map(|tr| tr.sample(t))
                    .unwrap_or(DVec3::ZERO);
                let shape = m.shape.translated(offset);
                FrameMedium {
                    index,
                    name: m.name.clone(),
                    version: medium_hash(shape_hash(&shape), &m.medium),
                    shape,
                    medium: m.medium.clone(),
                }
            })
            .collect();
        let lights = self
            .lights
            .iter()
            .enumerate()
            .map(|(index, l)| {
                let intensity = l.intensity.sample(t);
                let mut h = Fnv::new();
                if let Some(d) = &l.directional {
                    // A light at infinity: no position, no cone; its direction is its
                    // placement. The leading infinity (no coordinate of a point light is one)
                    // keeps it from sharing a version with a point light at S = t.
                    let direction = d.sample(t).normalize_or(DVec3::NEG_Y);
                    h.f64(f64::INFINITY);
                    h.vec(direction);
                    return FrameLight {
                        index,
                        name: l.name.clone(),
                        position: DVec3::ZERO,
                        intensity,
                        spot: None,
                        directional: Some(direction),
                        version: h.finish(),
                    };
                }
                let position = l.position.sample(t);
                h.vec(position);
                let spot = l.spot.as_ref().map(|s| {
                    let direction = s.direction().sample(t).normalize_or(DVec3::NEG_Y);
                    h.vec(direction);
                    let half_angle = s.cone_angle_deg().to_radians();
                    let soft_edge = s.soft_edge_deg().to_radians();
                    let world_from_cone = DMat4::from_rotation_translation(
                        DQuat::from_rotation_arc(DVec3::Z, direction),
                        position,
                    );
                    FrameSpot {
                        direction,
                        half_angle,
                        soft_edge,
                        cos_half_angle: half_angle.cos(),
                        cos_inner: (half_angle - soft_edge).cos(),
                        caster: Arc::new(s.cone_mesh().transformed(&world_from_cone.as_mat4())),
                        cone_mesh: Arc::clone(s.cone_mesh_arc()),
                        world_from_cone,
                    }
                });
                FrameLight {
                    index,
                    name: l.name.clone(),
                    position,
                    intensity,
                    spot,
                    directional: None,
                    version: h.finish(),
                }
            })
            .collect();
        let objects = self
            .objects
            .iter()
            .map(|o| {
                let world_from_object = o.world_from_object(t);
                let mesh = o.world_mesh(&world_from_object);
                let mut h = Fnv::new();
                for v in world_from_object.to_cols_array() {
                    h.f64(v);
                }
                FrameObject {
                    id: o.id,
                    name: o.name.clone(),
                    mesh,
                    object_mesh: Arc::clone(&o.mesh),
                    world_from_object,
                    material: o.material,
                    casts_shadow: o.casts_shadow,
                    visible: o.visible,
                    animated: o.is_animated(),
                    version: h.finish(),
                }
            })
            .collect();
        Frame {
            time: t,
            camera,
            tone_mapping: self.tone_mapping,
            medium: self.medium.clone(),
            media,
            lights,
            objects,
        }
    }

    /// The camera at time `t`. If the animated position and look-at point coincide at `t`
    /// (no viewing direction), the rest camera is returned.
    pub fn camera_at(&self, t: f64) -> Camera {
        let a = &self.camera_animation;
        if a.position.is_none() && a.look_at.is_none() {
            return self.camera.clone();
        }
        let position = a
            .position
            .as_ref()
            .map(|tr| tr.sample(t))
            .unwrap_or(self.camera.position());
        let look_at = a
            .look_at
            .as_ref()
            .map(|tr| tr.sample(t))
            .unwrap_or(self.camera.look_at());
        Camera::new(
            position,
            look_at,
            self.camera.up(),
            self.camera.fov_y_deg(),
            self.camera.resolution(),
            self.camera.near(),
            self.camera.far(),
        )
        .unwrap_or_else(|_| self.camera.clone())
    }
}

/// The shape rotated about the origin by R = Rz·Ry·Rx (degrees), then moved by `offset`. A
/// rotated box becomes a polyhedron of its six planes.
pub(crate) fn place_shape(shape: &ConvexShape, rotation_deg: DVec3, offset: DVec3) -> ConvexShape {
    if rotation_deg == DVec3::ZERO {
        return shape.translated(offset);
    }
    shape
        .rotated(rotation_matrix(rotation_deg))
        .translated(offset)
}

fn shape_hash(shape: &ConvexShape) -> u64 {
    let mut h = Fnv::new();
    match shape {
        ConvexShape::Box { min, max } => {
            h.vec(*min);
            h.vec(*max);
        }
        ConvexShape::Sphere { center, radius } => {
            h.vec(*center);
            h.f64(*radius);
        }
        ConvexShape::Polyhedron { planes } => {
            for &(n, d) in planes {
                h.vec(n);
                h.f64(d);
            }
        }
    }
    h.finish()
}

/// Continues the hash `h` of a medium's shape with its height fog's base and scale height; a
/// homogeneous medium's hash is the shape's. The leading infinity (no shape value is one) keeps
/// the fog's numbers from reading as more of the shape.
fn medium_hash(h: u64, medium: &Medium) -> u64 {
    let Some(fog) = medium.height_fog() else {
        return h;
    };
    let mut h = Fnv(h);
    h.f64(f64::INFINITY);
    h.f64(fog.base());
    h.f64(fog.scale());
    h.finish()
}

/// 64-bit FNV-1a over the bit patterns of f64 values (deterministic across runs and builds).
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn f64(&mut self, v: f64) {
        for b in v.to_bits().to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn vec(&mut self, v: DVec3) {
        self.f64(v.x);
        self.f64(v.y);
        self.f64(v.z);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A spot at the origin pointing down −Y with half-angle `deg`, soft edge 0.
    fn spot(deg: f64) -> FrameSpot {
        let half_angle = deg.to_radians();
        FrameSpot {
            direction: DVec3::NEG_Y,
            half_angle,
            soft_edge: 0.0,
            cos_half_angle: half_angle.cos(),
            cos_inner: half_angle.cos(),
            caster: Arc::new(Mesh::default()),
            cone_mesh: Arc::new(Mesh::default()),
            world_from_cone: DMat4::IDENTITY,
        }
    }

    //        S (apex, origin)
    //       / \        45° cone about −Y
    //      /   \
    // ----x=-1--x=+1----  line y = −1 along +X from (−3, −1, 0): crossings at x = 2 and 4
    #[test]
    fn cone_crossings_of_a_line_across_a_45_degree_cone() {
        let s = spot(45.0);
        let c = s.cone_crossings(
            DVec3::ZERO,
            s.cos_half_angle,
            DVec3::new(-3.0, -1.0, 0.0),
            DVec3::X,
        );
        // Exact answer 2 and 4; cos 45° = √½ is rounded, so the roots carry a few ulps: 1e-12.
        assert_eq!(c.as_slice().len(), 2, "{c:?}");
        assert!((c.as_slice()[0] - 2.0).abs() < 1e-12, "{c:?}");
        assert!((c.as_slice()[1] - 4.0).abs() < 1e-12, "{c:?}");
        // The same line mirrored above the light meets only the backward nappe: no crossing.
        let back = s.cone_crossings(
            DVec3::ZERO,
            s.cos_half_angle,
            DVec3::new(-3.0, 1.0, 0.0),
            DVec3::X,
        );
        assert!(back.as_slice().is_empty(), "{back:?}");
        // A non-unit direction scales the distances: crossings at 1 and 2 for dir = 2·X.
        let scaled = s.cone_crossings(
            DVec3::ZERO,
            s.cos_half_angle,
            DVec3::new(-3.0, -1.0, 0.0),
            2.0 * DVec3::X,
        );
        assert!((scaled.as_slice()[0] - 1.0).abs() < 1e-12, "{scaled:?}");
        assert!((scaled.as_slice()[1] - 2.0).abs() < 1e-12, "{scaled:?}");
    }

    #[test]
    fn cone_crossings_of_lines_through_the_apex_region() {
        let s = spot(30.0);
        // The axis line from above the light: it enters the cone's inside at the apex (x = 2),
        // where both nappes meet; the apex itself is not on the front nappe (v·a = 0), and the
        // rest of the line is inside or behind, so there is no crossing.
        let axis = s.cone_crossings(
            DVec3::ZERO,
            s.cos_half_angle,
            DVec3::new(0.0, 2.0, 0.0),
            DVec3::NEG_Y,
        );
        assert!(axis.as_slice().is_empty(), "{axis:?}");
        // A line parallel to a generator (A = 0): one crossing on the front nappe. Generator
        // direction g = (sin 30°, −cos 30°, 0); the line through (−1, −2, 0) along g meets the
        // opposite generator once.
        let (sn, cs) = 30f64.to_radians().sin_cos();
        let g = DVec3::new(sn, -cs, 0.0);
        let one = s.cone_crossings(
            DVec3::ZERO,
            s.cos_half_angle,
            DVec3::new(-1.0, -2.0, 0.0),
            g,
        );
        // Rounding can leave A a few ulps from 0, which puts a second, correct root near
        // x ~ 1e16 (the line is parallel to a generator only up to rounding): count the
        // finite-distance ones.
        let near: Vec<f64> = one
            .as_slice()
            .iter()
            .copied()
            .filter(|x| x.abs() < 1e6)
            .collect();
        assert_eq!(near.len(), 1, "{one:?}");
        // By hand: the line, walked backwards up-left, meets the left generator x = y·tan 30°
        // where −1 + x·sin 30° = tan 30°·(−2 − x·cos 30°), i.e. x = 1 − 2/√3 ≈ −0.155;
        // 1e-12 for the rounding of sin/cos and of the quadratic's coefficients.
        assert!(
            (near[0] - (1.0 - 2.0 / 3f64.sqrt())).abs() < 1e-12,
            "{one:?}"
        );
        let p = DVec3::new(-1.0, -2.0, 0.0) + near[0] * g;
        // On the cone: the angle to the axis is 30°; 1e-12 for the rounding of sin/cos.
        assert!((p.normalize().dot(DVec3::NEG_Y) - cs).abs() < 1e-12, "{p}");
        // cos outside (0, 1] is refused.
        assert!(
            s.cone_crossings(DVec3::ZERO, 0.0, DVec3::new(-3.0, -1.0, 0.0), DVec3::X)
                .as_slice()
                .is_empty()
        );
    }
}
