//! Reading a TOML scene file into a validated [`Scene`].
//!
//! Three passes, each error located at `file:line:column`:
//!
//! 1. **Syntax**: the text is parsed into the `toml` crate's spanned document
//!    ([`crate::span::SourceMap`]); a syntax error points where the parser stopped.
//! 2. **Shape**: the document is deserialized into the serde types of [`crate::file`], which
//!    deny unknown keys; unknown keys, wrong types and missing required keys point at the
//!    offending key or value, and the error names its key path.
//! 3. **Meaning**: every number is checked (finite; kt ≥ 0; albedo in [0, 1]; |g| < 1; a
//!    height fog's `base` and `scale` both given, the scale height > 0; intensity and
//!    irradiance ≥ 0; vectors that must be directions non-zero, a directional light's at
//!    least `MIN_LENGTH` long; angles, sizes and counts in range), keys that a kind
//!    of light does not use are refused (a directional light's `position`, `intensity` and
//!    cone keys; a point light's `direction`; `irradiance` on a point or spot light), mesh files
//!    are resolved relative to the scene file's directory and loaded. The error points at the
//!    value (at the component, for a bad entry of an RGB triple) and names its key path.
//!
//! Nothing panics on bad input: every failure is a [`SceneError`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use geometry::{MAX_COORDINATE, MIN_LENGTH, Mesh};
use glam::{DVec3, Vec3};
use scatter::{ConvexShape, HeightFog, Medium, Phase, ScatterError};
use serde::Deserialize;

use crate::animation::{Key, Lerp, Track, TrackError};
use crate::camera::{Camera, CameraError};
use crate::error::SceneError;
use crate::file::*;
use crate::frame::place_shape;
use crate::limits::{Limits, OverBudget};
use crate::model::*;
use crate::span::{FieldPath, SourceMap};
use crate::tonemap::ToneMapping;

/// Where the mesh files a scene names come from.
#[derive(Clone, Copy)]
pub(crate) enum Assets<'a> {
    /// Files, relative to this directory (the scene file's).
    Dir(&'a Path),
    /// Embedded files (built-in scenes): each name as written in the scene, with its bytes.
    Embedded(&'a [(&'static str, &'static [u8])]),
}

/// Loads a scene from TOML text. `path` names the text in error messages; mesh files are
/// found through `assets`.
pub(crate) fn scene_from_toml(
    text: &str,
    path: &Path,
    assets: Assets<'_>,
    limits: &Limits,
) -> Result<Scene, SceneError> {
    let map = SourceMap::parse(path, text)?;
    let de = toml::de::Deserializer::from(map.document());
    let file = SceneFile::deserialize(de).map_err(|e| map.deserialize_error(e))?;
    let cx = Cx {
        map: &map,
        assets,
        limits,
        triangles: std::cell::Cell::new(0),
    };
    cx.scene(file)
}

struct Cx<'m, 'a> {
    map: &'m SourceMap<'m>,
    assets: Assets<'a>,
    limits: &'a Limits,
    /// Triangles of the objects loaded so far, for the `scene-triangles` budget.
    triangles: std::cell::Cell<u64>,
}

type R<T> = Result<T, SceneError>;

const SHAPES: &str = "mesh, uv_sphere, box, slab, cylinder, pen, torus, cone";

impl Cx<'_, '_> {
    fn err<T>(&self, field: &FieldPath, message: impl Into<String>) -> R<T> {
        Err(self.map.invalid(field, message))
    }

    // ---- numbers -------------------------------------------------------------------------

    fn budget(&self, f: &FieldPath, check: Result<(), OverBudget>) -> R<()> {
        check.or_else(|e| self.err(f, e.to_string()))
    }

    /// Counts `n` more triangles of the scene (objects, spot cones) against its budget; an
    /// error at `f` when the total is over it.
    fn add_triangles(&self, f: &FieldPath, n: u64) -> R<()> {
        self.triangles.set(self.triangles.get() + n);
        self.budget(f, self.limits.check_scene(self.triangles.get()))
    }

    fn finite(&self, f: &FieldPath, v: f64) -> R<f64> {
        if v.is_nan() {
            self.err(f, "is NaN; a finite number is required")
        } else if v.is_infinite() {
            self.err(f, format!("is {v}; a finite number is required"))
        } else {
            Ok(v)
        }
    }

    fn positive(&self, f: &FieldPath, v: f64) -> R<f64> {
        let v = self.finite(f, v)?;
        if v > 0.0 {
            Ok(v)
        } else {
            self.err(f, format!("must be > 0 (got {v})"))
        }
    }

    fn in_range(&self, f: &FieldPath, v: f64, lo: f64, hi: f64, what: &str) -> R<f64> {
        let v = self.finite(f, v)?;
        if v >= lo && v <= hi {
            Ok(v)
        } else {
            self.err(f, format!("{what} must be within [{lo}, {hi}] (got {v})"))
        }
    }

    fn vec3(&self, f: &FieldPath, v: V3) -> R<DVec3> {
        for (i, c) in v.iter().enumerate() {
            self.finite(&f.index(i), *c)?;
        }
        Ok(DVec3::from_array(*v))
    }

    /// A point or offset of the world: finite and within the scene-scale range.
    fn point3(&self, f: &FieldPath, v: V3) -> R<DVec3> {
        for (i, c) in v.iter().enumerate() {
            let c = self.finite(&f.index(i), *c)?;
            if c.abs() > MAX_COORDINATE {
                return self.err(
                    &f.index(i),
                    format!(
                        "{c:e} lies outside the scene-scale range: coordinates must be within ±{MAX_COORDINATE:e} scene units (f32 positions; see docs/scene-format.md, \"Ranges and budgets\")"
                    ),
                );
            }
        }
        Ok(DVec3::from_array(*v))
    }

    /// A size, radius or scale factor: > 0 and within [MIN_LENGTH, 2·MAX_COORDINATE].
    fn length(&self, f: &FieldPath, v: f64) -> R<f64> {
        let v = self.positive(f, v)?;
        if (MIN_LENGTH..=2.0 * MAX_COORDINATE).contains(&v) {
            Ok(v)
        } else {
            self.err(
                f,
                format!(
                    "{v:e} lies outside the scene-scale range: lengths must be within [{MIN_LENGTH:e}, {:e}] scene units (f32 positions; see docs/scene-format.md, \"Ranges and budgets\")",
                    2.0 * MAX_COORDINATE
                ),
            )
        }
    }

    fn nonneg3(&self, f: &FieldPath, v: V3, what: &str) -> R<DVec3> {
        for (i, c) in v.iter().enumerate() {
            let c = self.finite(&f.index(i), *c)?;
            if c < 0.0 {
                return self.err(&f.index(i), format!("{what} must be >= 0 (got {c})"));
            }
        }
        Ok(DVec3::from_array(*v))
    }

    fn unit3(&self, f: &FieldPath, v: V3, what: &str) -> R<DVec3> {
        for (i, c) in v.iter().enumerate() {
            self.in_range(&f.index(i), *c, 0.0, 1.0, what)?;
        }
        Ok(DVec3::from_array(*v))
    }

    fn direction(&self, f: &FieldPath, v: V3) -> R<DVec3> {
        let d = self.vec3(f, v)?;
        if d.length_squared() > 0.0 && d.length().is_finite() {
            Ok(d.normalize())
        } else {
            self.err(f, "is a zero-length vector; a direction is required")
        }
    }

    /// Keys of the table at `f`, sorted by where they appear in the file.
    fn in_file_order<'k>(&self, f: &FieldPath, mut keys: Vec<&'k str>) -> Vec<&'k str> {
        keys.sort_by_key(|k| self.map.span_of(&f.key(k)).start);
        keys
    }

    fn count(&self, f: &FieldPath, v: Option<u32>, default: u32, min: u32) -> R<u32> {
        let v = v.unwrap_or(default);
        const MAX: u32 = 1 << 16;
        if (min..=MAX).contains(&v) {
            Ok(v)
        } else {
            self.err(f, format!("must be between {min} and {MAX} (got {v})"))
        }
    }

    fn track<T: Lerp>(
        &self,
        f: &FieldPath,
        tf: TrackFile<V3>,
        value: impl Fn(&FieldPath, V3) -> R<T>,
    ) -> R<Track<T>> {
        let keys_path = f.key("keys");
        if tf.keys.is_empty() {
            return self.err(&keys_path, "a track needs at least one key");
        }
        let mut keys = Vec::with_capacity(tf.keys.len());
        for (i, k) in tf.keys.into_iter().enumerate() {
            let kp = keys_path.index(i);
            let t = self.finite(&kp.key("t"), k.t)?;
            keys.push(Key {
                t,
                value: value(&kp.key("value"), k.value)?,
            });
        }
        Track::new(
            keys,
            tf.wrap.unwrap_or_default(),
            tf.interpolation.unwrap_or_default(),
        )
        .or_else(|e| match e {
            TrackError::NotIncreasing { index, t, previous } => self.err(
                &keys_path.index(index).key("t"),
                format!("key times must increase strictly ({t} follows {previous})"),
            ),
            other => self.err(&keys_path, other.to_string()),
        })
    }

    // ---- scene ---------------------------------------------------------------------------

    fn scene(&self, file: SceneFile) -> R<Scene> {
        let root = FieldPath::root();
        let meta = file.scene.unwrap_or(MetaFile {
            name: None,
            description: None,
            duration: None,
        });
        let camera_path = root.key("camera");
        let (camera, camera_animation) = self.camera(&camera_path, file.camera)?;
        let tone_mapping = match file.render {
            None => ToneMapping::default(),
            Some(r) => ToneMapping {
                exposure: match r.exposure {
                    Some(e) => self.finite(&root.key("render").key("exposure"), e)?,
                    None => 0.0,
                },
                operator: r.tonemap.unwrap_or_default(),
            },
        };
        let medium = match file.medium {
            None => None,
            Some(m) => {
                let f = root.key("medium");
                let medium = self.medium(&f, m.kt, m.albedo, m.phase, m.g, m.ambient)?;
                Some(self.height_fog(&f, m.height_fog, medium)?)
            }
        };
        let mut media = Vec::with_capacity(file.media.len());
        for (i, m) in file.media.into_iter().enumerate() {
            media.push(self.bounded_medium(&root.key("media").index(i), i, m)?);
        }
        let mut lights = Vec::with_capacity(file.lights.len());
        for (i, l) in file.lights.into_iter().enumerate() {
            lights.push(self.light(&root.key("lights").index(i), i, l)?);
        }
        let mut objects = Vec::with_capacity(file.objects.len());
        for (i, o) in file.objects.into_iter().enumerate() {
            self.objects(&root.key("objects").index(i), i, o, &mut objects)?;
        }

        let mut end: f64 = 0.0;
        let mut see = |k: f64| end = end.max(k);
        for tr in [&camera_animation.position, &camera_animation.look_at]
            .into_iter()
            .flatten()
        {
            see(tr.end());
        }
        for m in &media {
            if let Some(tr) = &m.translation {
                see(tr.end());
            }
        }
        for l in &lights {
            see(l.position.end());
            see(l.intensity.end());
            if let Some(s) = &l.spot {
                see(s.direction().end());
            }
            if let Some(d) = &l.directional {
                see(d.end());
            }
        }
        for o in &objects {
            see(o.translation.end());
            see(o.rotation_deg.end());
        }
        let duration = match meta.duration {
            None => end,
            Some(d) => {
                let f = root.key("scene").key("duration");
                let d = self.finite(&f, d)?;
                if d < 0.0 {
                    return self.err(&f, format!("must be >= 0 seconds (got {d})"));
                }
                d
            }
        };
        let name = meta.name.unwrap_or_else(|| {
            self.map
                .path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scene".into())
        });
        Ok(Scene {
            name,
            description: meta.description.unwrap_or_default(),
            source: Some(self.map.path.to_owned()),
            duration,
            camera,
            camera_animation,
            tone_mapping,
            medium,
            media,
            lights,
            objects,
            notes: Vec::new(),
        })
    }

    fn camera(&self, f: &FieldPath, c: CameraFile) -> R<(Camera, CameraAnimation)> {
        let position = self.point3(&f.key("position"), c.position)?;
        let look_at = self.point3(&f.key("look_at"), c.look_at)?;
        let up = match c.up {
            Some(u) => {
                let u = self.vec3(&f.key("up"), u)?;
                if u.length_squared() == 0.0 {
                    return self.err(
                        &f.key("up"),
                        "is a zero-length vector; the up direction is required",
                    );
                }
                u
            }
            None => DVec3::Y,
        };
        let fov = match c.fov_y {
            Some(v) => self.finite(&f.key("fov_y"), v)?,
            None => Camera::DEFAULT_FOV_Y_DEG,
        };
        let near = match c.near {
            Some(v) => self.finite(&f.key("near"), v)?,
            None => Camera::DEFAULT_NEAR,
        };
        let far = match c.far {
            Some(v) => self.finite(&f.key("far"), v)?,
            None => Camera::DEFAULT_FAR,
        };
        let resolution = c.resolution.map_or(Camera::DEFAULT_RESOLUTION, |r| *r);
        if let Err(e) = self
            .limits
            .check_image(resolution[0].into(), resolution[1].into())
        {
            return self.err(&f.key("resolution"), e.to_string());
        }
        let camera =
            Camera::new(position, look_at, up, fov, resolution, near, far).or_else(|e| {
                let (key, message) = match &e {
                    CameraError::NonFinite { field } => (*field, e.to_string()),
                    CameraError::NoDirection => (
                        "look_at",
                        "equals position, so the camera has no viewing direction".into(),
                    ),
                    CameraError::BadUp => (
                        "up",
                        "is parallel to the viewing direction (look_at - position)".into(),
                    ),
                    CameraError::BadFov { fov_y_deg } => (
                        "fov_y",
                        format!("must be within (0, 180) degrees (got {fov_y_deg})"),
                    ),
                    CameraError::BadResolution { .. } => ("resolution", e.to_string()),
                    CameraError::BadClip { .. } => ("near", e.to_string()),
                };
                self.err(&f.key(key), message)
            })?;
        let mut anim = CameraAnimation::default();
        if let Some(a) = c.animation {
            let af = f.key("animation");
            if let Some(tf) = a.position {
                anim.position =
                    Some(self.track(&af.key("position"), tf, |p, v| self.point3(p, v))?);
            }
            if let Some(tf) = a.look_at {
                anim.look_at = Some(self.track(&af.key("look_at"), tf, |p, v| self.point3(p, v))?);
            }
        }
        Ok((camera, anim))
    }

    fn medium(
        &self,
        f: &FieldPath,
        kt: V3,
        albedo: Option<V3>,
        phase: Option<PhaseName>,
        g: Option<f64>,
        ambient: Option<V3>,
    ) -> R<Medium> {
        let kt = self.nonneg3(&f.key("kt"), kt, "extinction kt")?;
        let albedo = match albedo {
            Some(a) => self.unit3(&f.key("albedo"), a, "albedo")?,
            None => DVec3::ONE,
        };
        let ambient = match ambient {
            Some(a) => self.nonneg3(&f.key("ambient"), a, "ambient radiance")?,
            None => DVec3::ZERO,
        };
        let phase = match (phase, g) {
            (None | Some(PhaseName::HenyeyGreenstein), Some(g)) => {
                let gp = f.key("g");
                let g = self.finite(&gp, g)?;
                Phase::henyey_greenstein(g).or_else(|_| {
                    self.err(
                        &gp,
                        format!("Henyey-Greenstein asymmetry must satisfy |g| < 1 (got {g})"),
                    )
                })?
            }
            (Some(PhaseName::HenyeyGreenstein), None) => {
                return self.err(
                    &f.key("phase"),
                    "\"henyey-greenstein\" needs the asymmetry `g` (-1 < g < 1)",
                );
            }
            (Some(other), Some(_)) => {
                return self.err(
                    &f.key("g"),
                    format!("is only used with phase = \"henyey-greenstein\", not {other:?}"),
                );
            }
            (None, None) | (Some(PhaseName::Isotropic), None) => Phase::Isotropic,
            (Some(PhaseName::Rayleigh), None) => Phase::Rayleigh,
            (Some(PhaseName::Hazy), None) => Phase::HazyMie,
            (Some(PhaseName::Murky), None) => Phase::MurkyMie,
        };
        Medium::new(kt.to_array(), albedo.to_array(), phase, ambient.to_array()).or_else(
            |e| match e {
                ScatterError::InvalidMedium { field, channel, .. } => {
                    self.err(&f.key(field).index(channel), e.to_string())
                }
                ScatterError::InvalidAsymmetry { .. } => self.err(&f.key("g"), e.to_string()),
                other => self.err(f, other.to_string()),
            },
        )
    }

    /// `medium` as an exponential height fog when the medium at `f` has `height_fog`: both keys
    /// required, `base` a finite height within the scene-scale range (a world height: a bounded
    /// medium's placement moves its region, not its fog), `scale` a length (> 0).
    fn height_fog(&self, f: &FieldPath, fog: Option<HeightFogFile>, medium: Medium) -> R<Medium> {
        let Some(fog) = fog else {
            return Ok(medium);
        };
        let hf = f.key("height_fog");
        let (bp, sp) = (hf.key("base"), hf.key("scale"));
        let Some(base) = fog.base else {
            return self.err(
                &bp,
                "missing field `base`: a height fog needs its base height (m, world +y), where the extinction is kt",
            );
        };
        let Some(scale) = fog.scale else {
            return self.err(
                &sp,
                "missing field `scale`: a height fog needs its scale height H (m, > 0), over which the density falls by a factor e",
            );
        };
        let base = self.finite(&bp, base)?;
        if base.abs() > MAX_COORDINATE {
            return self.err(
                &bp,
                format!(
                    "{base:e} lies outside the scene-scale range: coordinates must be within ±{MAX_COORDINATE:e} scene units (f32 positions; see docs/scene-format.md, \"Ranges and budgets\")"
                ),
            );
        }
        let scale = self.finite(&sp, scale)?;
        if scale <= 0.0 {
            return self.err(&sp, format!("the scale height must be > 0 (got {scale})"));
        }
        let scale = self.length(&sp, scale)?;
        let fog = HeightFog::new(base, scale).or_else(|e| {
            let key = match &e {
                ScatterError::InvalidValue {
                    field: "base height",
                    ..
                } => &bp,
                _ => &sp,
            };
            self.err(key, e.to_string())
        })?;
        Ok(medium.with_height_fog(fog))
    }

    fn bounded_medium(&self, f: &FieldPath, i: usize, m: BoundedMediumFile) -> R<BoundedMedium> {
        let medium = self.medium(f, m.kt, m.albedo, m.phase, m.g, m.ambient)?;
        let medium = self.height_fog(f, m.height_fog, medium)?;
        let given: Vec<&str> = [
            m.box_.as_ref().map(|_| "box"),
            m.sphere.as_ref().map(|_| "sphere"),
            m.mesh.as_ref().map(|_| "mesh"),
        ]
        .into_iter()
        .flatten()
        .collect();
        let given = self.in_file_order(f, given);
        if given.is_empty() {
            return self.err(
                f,
                "a bounded medium needs its region: one of box, sphere, mesh",
            );
        }
        if given.len() > 1 {
            return self.err(
                &f.key(given[1]),
                format!(
                    "a bounded medium has one region, but `{}` and `{}` are both given",
                    given[0], given[1]
                ),
            );
        }
        let shape = if let Some(b) = m.box_ {
            let bf = f.key("box");
            let min = self.point3(&bf.key("min"), b.min)?;
            let max = self.point3(&bf.key("max"), b.max)?;
            for axis in 0..3 {
                if min[axis] >= max[axis] {
                    return self.err(
                        &bf.key("max").index(axis),
                        format!(
                            "box max must exceed min on every axis ({} <= {})",
                            max[axis], min[axis]
                        ),
                    );
                }
            }
            ConvexShape::Box { min, max }
        } else if let Some(s) = m.sphere {
            let sf = f.key("sphere");
            let center = match s.center {
                Some(c) => self.point3(&sf.key("center"), c)?,
                None => DVec3::ZERO,
            };
            let radius = self.length(&sf.key("radius"), s.radius)?;
            ConvexShape::Sphere { center, radius }
        } else {
            let mf = f.key("mesh");
            let name = m.mesh.unwrap_or_default();
            let meshes = self.mesh_file(&mf, &name)?;
            let mut mesh = Mesh::default();
            for (part, _) in &meshes {
                mesh.append(part);
            }
            let planes = geometry::convex_planes(&mesh, self.limits.medium_faces).map_err(|e| {
                let message = match e {
                    geometry::ConvexError::TooManyPlanes { planes, max } => OverBudget {
                        name: "medium-faces",
                        asked: planes,
                        limit: max,
                        what: "distinct face planes",
                    }
                    .to_string(),
                    other => other.to_string(),
                };
                SceneError::MeshLoad {
                    at: self.map.location_of(&mf),
                    field: mf.to_string(),
                    file: self.display_path(&name),
                    message,
                }
            })?;
            ConvexShape::polyhedron(&planes).or_else(|e| self.err(&mf, e.to_string()))?
        };
        let translation = match m.translation {
            Some(t) => self.point3(&f.key("translation"), t)?,
            None => DVec3::ZERO,
        };
        let rotation = match m.rotation {
            Some(r) => self.vec3(&f.key("rotation"), r)?,
            None => DVec3::ZERO,
        };
        let shape = place_shape(&shape, rotation, translation);
        let mut track = None;
        if let Some(a) = m.animation
            && let Some(tf) = a.translation
        {
            track = Some(
                self.track(&f.key("animation").key("translation"), tf, |p, v| {
                    self.point3(p, v)
                })?,
            );
        }
        Ok(BoundedMedium {
            name: m.name.unwrap_or_else(|| format!("media[{i}]")),
            medium,
            shape,
            translation: track,
        })
    }

    /// The travel direction t of a directional light: a vector of the scene-scale range
    /// ([`Cx::point3`]) at least [`MIN_LENGTH`] long, normalised.
    fn travel_direction(&self, f: &FieldPath, v: V3) -> R<DVec3> {
        let d = self.point3(f, v)?;
        let length = d.length();
        if length >= MIN_LENGTH {
            Ok(d.normalize())
        } else if length == 0.0 {
            self.err(f, "a directional light's direction must be non-zero")
        } else {
            self.err(
                f,
                format!(
                    "a directional light's direction must be non-zero: its length {length:e} is below the scene-scale minimum {MIN_LENGTH:e} (see docs/scene-format.md, \"Ranges and budgets\")"
                ),
            )
        }
    }

    fn light(&self, f: &FieldPath, i: usize, l: LightFile) -> R<Light> {
        let kind = l.kind.unwrap_or_default();
        if kind == LightType::Directional {
            return self.directional_light(f, i, l);
        }
        const IRRADIANCE_ONLY: &str = "is only used by directional lights (add type = \"directional\"); a point or spot light's strength is `intensity`, in W/sr";
        if l.irradiance.is_some() {
            return self.err(&f.key("irradiance"), IRRADIANCE_ONLY);
        }
        if let Some(a) = &l.animation
            && a.irradiance.is_some()
        {
            return self.err(&f.key("animation").key("irradiance"), IRRADIANCE_ONLY);
        }
        // Required for point and spot lights; optional in the file's types only because a
        // directional light has neither, so a missing one reads as serde's missing key would.
        let Some(position) = l.position else {
            return self.err(f, "missing field `position`");
        };
        let Some(intensity) = l.intensity else {
            return self.err(f, "missing field `intensity`");
        };
        let position = self.point3(&f.key("position"), position)?;
        let intensity = self.nonneg3(&f.key("intensity"), intensity, "intensity")?;
        let (mut position_track, mut intensity_track) =
            (Track::constant(position), Track::constant(intensity));
        let mut direction_track = None;
        if let Some(a) = l.animation {
            let af = f.key("animation");
            if let Some(tf) = a.position {
                position_track = self.track(&af.key("position"), tf, |p, v| self.point3(p, v))?;
            }
            if let Some(tf) = a.intensity {
                intensity_track = self.track(&af.key("intensity"), tf, |p, v| {
                    self.nonneg3(p, v, "intensity")
                })?;
            }
            if let Some(tf) = a.direction {
                direction_track = Some((af.key("direction"), tf));
            }
        }
        let spot = match kind {
            LightType::Point => {
                if l.direction.is_some() {
                    return self.err(
                        &f.key("direction"),
                        "is only used by spot and directional lights (add type = \"spot\" or type = \"directional\")",
                    );
                }
                if let Some((p, _)) = direction_track {
                    return self.err(
                        &p,
                        "is only used by spot and directional lights (add type = \"spot\" or type = \"directional\")",
                    );
                }
                let spot_only = [
                    ("cone_angle", l.cone_angle.is_some()),
                    ("soft_edge", l.soft_edge.is_some()),
                    ("cone_length", l.cone_length.is_some()),
                    ("cone_segments", l.cone_segments.is_some()),
                ];
                if let Some((key, _)) = spot_only.iter().find(|(_, given)| *given) {
                    return self.err(
                        &f.key(key),
                        "is only used by spot lights (add type = \"spot\")",
                    );
                }
                None
            }
            // Handled by `directional_light` above.
            LightType::Directional => None,
            LightType::Spot => {
                let Some(d) = l.direction else {
                    return self.err(f, "a spot light needs `direction`");
                };
                let direction = self.direction(&f.key("direction"), d)?;
                let Some(a) = l.cone_angle else {
                    return self.err(f, "a spot light needs `cone_angle` (half-angle, degrees)");
                };
                let ap = f.key("cone_angle");
                let cone_angle = self.finite(&ap, a)?;
                if !(Spot::MIN_CONE_ANGLE..=85.0).contains(&cone_angle) {
                    return self.err(
                        &ap,
                        format!(
                            "cone half-angle must be within [{}, 85] degrees (got {cone_angle}){}",
                            Spot::MIN_CONE_ANGLE,
                            if cone_angle < Spot::MIN_CONE_ANGLE {
                                "; narrower cones are below f32's resolution of cos θ near 1, and the renderers would disagree"
                            } else {
                                ""
                            }
                        ),
                    );
                }
                let soft_edge = match l.soft_edge {
                    Some(s) => {
                        let sp = f.key("soft_edge");
                        let s = self.finite(&sp, s)?;
                        if !(s >= 0.0 && s <= cone_angle) {
                            return self.err(&sp, format!("must be within [0, cone_angle = {cone_angle}] degrees (got {s})"));
                        }
                        s
                    }
                    None => 0.0,
                };
                let cone_length = match l.cone_length {
                    Some(c) => self.length(&f.key("cone_length"), c)?,
                    None => Spot::DEFAULT_CONE_LENGTH,
                };
                let cone_segments = self.count(
                    &f.key("cone_segments"),
                    l.cone_segments,
                    Spot::DEFAULT_CONE_SEGMENTS,
                    3,
                )?;
                // The cone caster reaches cone_length / cos(angle) / cos(π / segments) from
                // the light (its rim circumscribes the cone): a length of the scene-scale range.
                let reach = cone_length
                    / cone_angle.to_radians().cos()
                    / (std::f64::consts::PI / f64::from(cone_segments)).cos();
                if reach > 2.0 * MAX_COORDINATE {
                    return self.err(
                        &f.key("cone_length"),
                        format!(
                            "the spot's cone caster reaches {reach:e} scene units from the light, outside the scene-scale range (at most {:e}; see docs/scene-format.md, \"Ranges and budgets\")",
                            2.0 * MAX_COORDINATE
                        ),
                    );
                }
                // Its triangles count towards the scene's.
                self.add_triangles(f, u64::from(cone_segments))?;
                let direction = match direction_track {
                    Some((p, tf)) => self.track(&p, tf, |p, v| self.direction(p, v))?,
                    None => Track::constant(direction),
                };
                // Every parameter was checked above with its location; what remains is the
                // geometry crate's view of the cone.
                Some(
                    Spot::new(direction, cone_angle, soft_edge, cone_length, cone_segments)
                        .or_else(|e| self.err(&ap, e.to_string()))?,
                )
            }
        };
        Ok(Light {
            name: l.name.unwrap_or_else(|| format!("lights[{i}]")),
            position: position_track,
            intensity: intensity_track,
            spot,
            directional: None,
        })
    }

    /// A `type = "directional"` light (the sun): `direction` and `irradiance`, with their
    /// tracks; it has no position, no radiant intensity and no cone.
    fn directional_light(&self, f: &FieldPath, i: usize, l: LightFile) -> R<Light> {
        const NO_POSITION: &str = "a directional light has no position (it is at infinity); `direction` gives the way its light travels";
        const NOT_INTENSITY: &str =
            "a directional light's strength is `irradiance` in W/m², not `intensity`";
        const NO_CONE: &str = "is only used by spot lights; a directional light has no cone";
        let af = f.key("animation");
        let mut refused: Vec<(FieldPath, &str)> = [
            (l.position.is_some(), f.key("position"), NO_POSITION),
            (l.intensity.is_some(), f.key("intensity"), NOT_INTENSITY),
            (l.cone_angle.is_some(), f.key("cone_angle"), NO_CONE),
            (l.soft_edge.is_some(), f.key("soft_edge"), NO_CONE),
            (l.cone_length.is_some(), f.key("cone_length"), NO_CONE),
            (l.cone_segments.is_some(), f.key("cone_segments"), NO_CONE),
            (
                l.animation.as_ref().is_some_and(|a| a.position.is_some()),
                af.key("position"),
                NO_POSITION,
            ),
            (
                l.animation.as_ref().is_some_and(|a| a.intensity.is_some()),
                af.key("intensity"),
                NOT_INTENSITY,
            ),
        ]
        .into_iter()
        .filter(|(given, _, _)| *given)
        .map(|(_, p, why)| (p, why))
        .collect();
        // The first of them in the file.
        refused.sort_by_key(|(p, _)| self.map.span_of(p).start);
        if let Some((p, why)) = refused.first() {
            return self.err(p, *why);
        }
        let Some(d) = l.direction else {
            return self.err(
                f,
                "a directional light needs `direction` (the way its light travels; [0, -1, 0] for a sun overhead)",
            );
        };
        let direction = self.travel_direction(&f.key("direction"), d)?;
        let Some(e) = l.irradiance else {
            return self.err(
                f,
                "a directional light needs `irradiance` (RGB, W/m², on a surface facing the light)",
            );
        };
        let irradiance = self.nonneg3(&f.key("irradiance"), e, "irradiance")?;
        let (mut direction_track, mut irradiance_track) =
            (Track::constant(direction), Track::constant(irradiance));
        if let Some(a) = l.animation {
            if let Some(tf) = a.direction {
                direction_track =
                    self.track(&af.key("direction"), tf, |p, v| self.travel_direction(p, v))?;
            }
            if let Some(tf) = a.irradiance {
                irradiance_track = self.track(&af.key("irradiance"), tf, |p, v| {
                    self.nonneg3(p, v, "irradiance")
                })?;
            }
        }
        Ok(Light {
            name: l.name.unwrap_or_else(|| format!("lights[{i}]")),
            position: Track::constant(DVec3::ZERO),
            intensity: irradiance_track,
            spot: None,
            directional: Some(direction_track),
        })
    }

    /// One `[[objects]]` entry; a glTF file gives one object per primitive.
    fn objects(&self, f: &FieldPath, i: usize, o: ObjectFile, out: &mut Vec<Object>) -> R<()> {
        let given: Vec<&str> = [
            o.mesh.as_ref().map(|_| "mesh"),
            o.uv_sphere.as_ref().map(|_| "uv_sphere"),
            o.box_.as_ref().map(|_| "box"),
            o.slab.as_ref().map(|_| "slab"),
            o.cylinder.as_ref().map(|_| "cylinder"),
            o.pen.as_ref().map(|_| "pen"),
            o.torus.as_ref().map(|_| "torus"),
            o.cone.as_ref().map(|_| "cone"),
        ]
        .into_iter()
        .flatten()
        .collect();
        let given = self.in_file_order(f, given);
        if given.is_empty() {
            return self.err(f, format!("an object needs a shape: one of {SHAPES}"));
        }
        if given.len() > 1 {
            return self.err(
                &f.key(given[1]),
                format!(
                    "an object has one shape, but `{}` and `{}` are both given",
                    given[0], given[1]
                ),
            );
        }
        let shape_key = given[0];
        let sf = f.key(shape_key);
        // (mesh, base colour, name suffix)
        let parts: Vec<(Mesh, Option<DVec3>, String)> = if let Some(name) = &o.mesh {
            let meshes = self.mesh_file(&sf, name)?;
            if o.casts_shadow.unwrap_or(true) {
                for (mesh, _) in &meshes {
                    let valid = geometry::Topology::new(mesh)
                        .map_err(geometry::TopologyError::from)
                        .and_then(|t| t.validate(mesh, false));
                    if let Err(e) = valid {
                        return Err(SceneError::MeshLoad {
                            at: self.map.location_of(&sf),
                            field: sf.to_string(),
                            file: self.display_path(name),
                            message: format!(
                                "not a valid shadow caster: {e} (repair the mesh, or set casts_shadow = false)"
                            ),
                        });
                    }
                }
            }
            let n = meshes.len();
            meshes
                .into_iter()
                .enumerate()
                .map(|(k, (m, c))| {
                    (
                        m,
                        c,
                        if n > 1 {
                            format!("#{k}")
                        } else {
                            String::new()
                        },
                    )
                })
                .collect()
        } else {
            vec![(self.primitive(&sf, &o)?, None, String::new())]
        };
        let base_name = o.name.clone().unwrap_or_else(|| match &o.mesh {
            Some(m) => Path::new(m)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| m.clone()),
            None => format!("{shape_key}[{i}]"),
        });

        let translation = match o.translation {
            Some(t) => self.point3(&f.key("translation"), t)?,
            None => DVec3::ZERO,
        };
        let rotation = match o.rotation {
            Some(r) => self.vec3(&f.key("rotation"), r)?,
            None => DVec3::ZERO,
        };
        let scale = match o.scale {
            None => DVec3::ONE,
            Some(s) => {
                let sp = f.key("scale");
                let v = match s {
                    ScaleFile::Uniform(u) => DVec3::splat(self.finite(&sp, u)?),
                    ScaleFile::PerAxis(v) => self.vec3(&sp, v)?,
                };
                if v.min_element() <= 0.0 {
                    return self.err(&sp, "must be > 0 on every axis (a mirroring scale would turn the mesh inside out)");
                }
                match s {
                    ScaleFile::Uniform(u) => {
                        self.length(&sp, u)?;
                    }
                    ScaleFile::PerAxis(p) => {
                        for (k, c) in p.iter().enumerate() {
                            self.length(&sp.index(k), *c)?;
                        }
                    }
                }
                v
            }
        };
        let mut material = Material::default();
        let mut diffuse_given = false;
        if let Some(m) = &o.material {
            let mp = f.key("material");
            if let Some(d) = m.diffuse {
                material.diffuse = self.unit3(&mp.key("diffuse"), d, "diffuse reflectance")?;
                diffuse_given = true;
            }
            if let Some(s) = m.specular {
                material.specular = self.unit3(&mp.key("specular"), s, "specular reflectance")?;
            }
            if let Some(n) = m.shininess {
                material.shininess = self.positive(&mp.key("shininess"), n)?;
            }
        }
        let (mut translation_track, mut rotation_track) =
            (Track::constant(translation), Track::constant(rotation));
        if let Some(a) = o.animation {
            let af = f.key("animation");
            if let Some(tf) = a.translation {
                translation_track =
                    self.track(&af.key("translation"), tf, |p, v| self.point3(p, v))?;
            }
            if let Some(tf) = a.rotation {
                rotation_track = self.track(&af.key("rotation"), tf, |p, v| self.vec3(p, v))?;
            }
        }
        let added: u64 = parts.iter().map(|(m, _, _)| m.triangles.len() as u64).sum();
        self.add_triangles(f, added)?;
        // The placed object must stay within the scene-scale range: its mesh's reach from its
        // own origin, at any rotation, times the largest scale factor is a length.
        for (mesh, _, _) in &parts {
            let b = mesh.bounds();
            let reach = f64::from(b.min.abs().max(b.max.abs()).length()) * scale.max_element();
            if reach > 2.0 * MAX_COORDINATE {
                let key = if o.scale.is_some() {
                    f.key("scale")
                } else {
                    sf.clone()
                };
                return self.err(
                    &key,
                    format!(
                        "the scaled mesh reaches {reach:e} scene units from its origin, outside the scene-scale range (at most {:e}; see docs/scene-format.md, \"Ranges and budgets\")",
                        2.0 * MAX_COORDINATE
                    ),
                );
            }
        }
        for (mesh, colour, suffix) in parts {
            let mut material = material;
            if let (Some(c), false) = (colour, diffuse_given) {
                material.diffuse = c.clamp(DVec3::ZERO, DVec3::ONE);
            }
            let id = ObjectId(out.len() as u32);
            out.push(
                Object {
                    id,
                    name: format!("{base_name}{suffix}"),
                    mesh: Arc::new(mesh),
                    material,
                    casts_shadow: o.casts_shadow.unwrap_or(true),
                    visible: o.visible.unwrap_or(true),
                    translation: translation_track.clone(),
                    rotation_deg: rotation_track.clone(),
                    scale,
                    static_world: None,
                }
                .finish(),
            );
        }
        Ok(())
    }

    fn primitive(&self, sf: &FieldPath, o: &ObjectFile) -> R<Mesh> {
        let f32_of = |p: &FieldPath, v: f64| -> R<f32> { self.length(p, v).map(|v| v as f32) };
        // Generated meshes are counted before they are built (the counts of
        // geometry::primitives: a UV sphere has 2s(k − 1) triangles, a torus 2Mm).
        let two_counts = |key: &str, a: u32, b: u32| -> R<()> {
            self.budget(
                &sf.key(key),
                self.limits.check_mesh(2 * u64::from(a) * u64::from(b)),
            )
        };
        let result = if let Some(s) = &o.uv_sphere {
            let segments = self.count(&sf.key("segments"), s.segments, 32, 3)?;
            let rings = self.count(&sf.key("rings"), s.rings, 16, 2)?;
            two_counts("segments", segments, rings - 1)?;
            geometry::primitives::uv_sphere(f32_of(&sf.key("radius"), s.radius)?, segments, rings)
        } else if let Some(b) = &o.box_ {
            let sp = sf.key("size");
            let mut half = Vec3::ZERO;
            for k in 0..3 {
                half[k] = 0.5 * f32_of(&sp.index(k), b.size[k])?;
            }
            geometry::primitives::cuboid(half)
        } else if let Some(s) = &o.slab {
            geometry::primitives::slab(
                f32_of(&sf.key("width"), s.width)?,
                f32_of(&sf.key("depth"), s.depth)?,
                f32_of(&sf.key("thickness"), s.thickness)?,
            )
        } else if let Some(c) = &o.cylinder {
            geometry::primitives::cylinder(
                f32_of(&sf.key("radius"), c.radius)?,
                0.5 * f32_of(&sf.key("height"), c.height)?,
                self.count(&sf.key("segments"), c.segments, 32, 3)?,
            )
        } else if let Some(p) = &o.pen {
            geometry::primitives::pen(
                f32_of(&sf.key("radius"), p.radius)?,
                f32_of(&sf.key("body_length"), p.body_length)?,
                f32_of(&sf.key("tip_length"), p.tip_length)?,
                self.count(&sf.key("segments"), p.segments, 32, 3)?,
            )
        } else if let Some(t) = &o.torus {
            let major = f32_of(&sf.key("major_radius"), t.major_radius)?;
            let minor = f32_of(&sf.key("minor_radius"), t.minor_radius)?;
            if minor >= major {
                return self.err(
                    &sf.key("minor_radius"),
                    format!("must be smaller than major_radius = {major} (got {minor})"),
                );
            }
            let major_segments = self.count(&sf.key("major_segments"), t.major_segments, 48, 3)?;
            let minor_segments = self.count(&sf.key("minor_segments"), t.minor_segments, 24, 3)?;
            two_counts("major_segments", major_segments, minor_segments)?;
            geometry::primitives::torus(major, minor, major_segments, minor_segments)
        } else if let Some(c) = &o.cone {
            let ap = sf.key("half_angle");
            let a = self.finite(&ap, c.half_angle)?;
            if !(a > 0.0 && a < 90.0) {
                return self.err(&ap, format!("must be within (0, 90) degrees (got {a})"));
            }
            geometry::primitives::cone_open(
                a.to_radians() as f32,
                f32_of(&sf.key("length"), c.length)?,
                self.count(&sf.key("segments"), c.segments, 32, 3)?,
            )
        } else {
            return self.err(sf, format!("an object needs a shape: one of {SHAPES}"));
        };
        result.or_else(|e| {
            let key = match e.parameter {
                "half_height" => "height",
                p if p.starts_with("half_extents") => "size",
                p => p,
            };
            self.err(&sf.key(key), e.to_string())
        })
    }

    // ---- files ---------------------------------------------------------------------------

    fn display_path(&self, name: &str) -> PathBuf {
        match self.assets {
            Assets::Dir(dir) => dir.join(name),
            Assets::Embedded(_) => PathBuf::from(name),
        }
    }

    /// Loads a mesh file named at `f`: OBJ (one mesh), glTF/GLB (one mesh per primitive, in
    /// glTF world space, with its base colour).
    fn mesh_file(&self, f: &FieldPath, name: &str) -> R<Vec<(Mesh, Option<DVec3>)>> {
        let lower = name.to_ascii_lowercase();
        let is_gltf = lower.ends_with(".gltf") || lower.ends_with(".glb");
        let is_obj = lower.ends_with(".obj");
        if !is_gltf && !is_obj {
            return self.err(
                f,
                format!("`{name}`: mesh files must be .obj, .gltf or .glb"),
            );
        }
        let file = self.display_path(name);
        let load_error = |message: String| SceneError::MeshLoad {
            at: self.map.location_of(f),
            field: f.to_string(),
            file: file.clone(),
            message,
        };
        match self.assets {
            Assets::Embedded(table) => {
                let Some((_, bytes)) = table.iter().find(|(n, _)| *n == name) else {
                    return Err(SceneError::MissingFile {
                        at: self.map.location_of(f),
                        field: f.to_string(),
                        file,
                        source: std::io::Error::new(
                            std::io::ErrorKind::NotFound,
                            "not among the files embedded with the built-in scenes",
                        ),
                    });
                };
                if !is_obj {
                    return Err(load_error("only OBJ files are embedded".into()));
                }
                let mesh = geometry::load_obj_bytes_with(
                    Path::new(name),
                    bytes,
                    &self.limits.load_options(),
                )
                .map_err(|e| load_error(e.to_string()))?;
                Ok(vec![(mesh, None)])
            }
            Assets::Dir(_) => {
                if let Err(source) = std::fs::metadata(&file) {
                    return Err(SceneError::MissingFile {
                        at: self.map.location_of(f),
                        field: f.to_string(),
                        file,
                        source,
                    });
                }
                if is_obj {
                    let mesh = geometry::load_obj_with(&file, &self.limits.load_options())
                        .map_err(|e| load_error(e.to_string()))?;
                    Ok(vec![(mesh, None)])
                } else {
                    let parts = geometry::load_gltf_with(&file, &self.limits.load_options())
                        .map_err(|e| load_error(e.to_string()))?;
                    if parts.is_empty() {
                        return Err(load_error("the glTF file has no triangle mesh".into()));
                    }
                    Ok(parts
                        .into_iter()
                        .map(|g| {
                            let colour = g
                                .base_color
                                .map(|c| DVec3::new(c[0].into(), c[1].into(), c[2].into()));
                            (g.world_mesh(), colour)
                        })
                        .collect())
                }
            }
        }
    }
}
