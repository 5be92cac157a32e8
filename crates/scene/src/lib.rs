//! The scene model of crepuscular: what is rendered, read from human-written TOML files, glTF
//! files or built-in names, and evaluated at a time t into the [`Frame`] every renderer draws.
//!
//! * [`Scene`] ([`model`]): a camera, point, spot and directional [`Light`]s (a directional
//!   light, the sun, is at infinity: [`Light::directional`], [`FrameLight::source`]), a global
//!   [`scatter::Medium`] and
//!   bounded convex media ([`BoundedMedium`]: box, sphere, convex mesh), [`Object`]s (a mesh file
//!   or a primitive, a transform, a Blinn–Phong [`Material`], `casts_shadow`), exposure and tone
//!   mapping, and keyframe [`animation`] of light position, direction and colour, object
//!   translation and rotation, medium position and the camera.
//! * Scene files: TOML, format documented in `docs/scene-format.md`. Unknown keys are errors,
//!   and every error reads `file:line:column: field: message` ([`SceneError`]).
//!   [`Scene::from_file`], [`Scene::from_toml_str`].
//! * glTF: [`Scene::from_gltf`] imports meshes, base colours, KHR_lights_punctual point, spot
//!   and directional lights and the first perspective camera; an object of a scene file may
//!   also name a
//!   `.gltf`/`.glb` mesh.
//! * Built-in scenes reproducing the paper's figures ([`builtin`]), embedded in the binary.
//! * [`Scene::frame`]: world-space camera, lights, media and meshes at time t, with versions
//!   for change detection ([`frame`]).
//! * One convention for cameras and rays ([`camera`]) and for tone mapping ([`tonemap`]), so the
//!   renderers agree pixel for pixel.
//!
//! Units: metres, seconds, degrees in files (radians where a field says so), radiant intensity
//! in W/sr (a directional light's irradiance in W/m²), extinction kt per metre. Reference: Biri, Arquès & Michelin, "Real time rendering of
//! atmospheric scattering and volumetric shadows", Journal of WSCG 14 (2006).

pub mod animation;
pub mod builtin;
pub mod camera;
pub mod error;
mod file;
pub mod frame;
mod gltf_import;
pub mod limits;
mod load;
pub mod model;
mod span;
pub mod tonemap;

use std::path::Path;

pub use animation::{Interpolation, Key, Track, Wrap};
pub use camera::{Camera, Ray};
pub use error::{Location, SceneError};
pub use frame::{Caster, CasterId, Frame, FrameLight, FrameMedium, FrameObject, FrameSpot};
pub use gltf_import::LUMENS_PER_WATT;
pub use limits::{LIMIT_NAMES, Limits, OverBudget};
pub use model::{
    BoundedMedium, CameraAnimation, Light, Material, Object, ObjectId, Scene, Spot, SpotError,
};
pub use tonemap::{ToneMap, ToneMapping};

impl Scene {
    /// Reads a scene file: TOML (`.toml` or any other extension), or glTF (`.gltf`, `.glb`,
    /// through [`Scene::from_gltf`]). Mesh files are resolved relative to the file's directory.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        Scene::from_file_with(path, &Limits::default())
    }

    /// [`Scene::from_file`] within the budgets of `limits`.
    pub fn from_file_with(path: impl AsRef<Path>, limits: &Limits) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if matches!(ext.as_deref(), Some("gltf" | "glb")) {
            return Scene::from_gltf_with(path, limits);
        }
        if ext.as_deref() == Some("obj") {
            return Err(SceneError::Io {
                path: path.to_owned(),
                source: std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    "an OBJ file is a mesh, not a scene; name it in a scene file \
                     ([[objects]] mesh = \"...\")",
                ),
            });
        }
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            path: path.to_owned(),
            source,
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        load::scene_from_toml(&text, path, load::Assets::Dir(dir), limits)
    }

    /// Reads a scene from TOML text. `path` names the text in error messages and gives the
    /// directory mesh files are resolved against (its parent).
    pub fn from_toml_str(text: &str, path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        Scene::from_toml_str_with(text, path, &Limits::default())
    }

    /// [`Scene::from_toml_str`] within the budgets of `limits`.
    pub fn from_toml_str_with(
        text: &str,
        path: impl AsRef<Path>,
        limits: &Limits,
    ) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let dir = path.parent().unwrap_or(Path::new("."));
        load::scene_from_toml(text, path, load::Assets::Dir(dir), limits)
    }

    /// Imports a glTF 2.0 file (`.gltf` with external or data-URI buffers, or `.glb`) as a
    /// scene; see the `gltf_import` module notes in `docs/scene-format.md`.
    pub fn from_gltf(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        Scene::from_gltf_with(path, &Limits::default())
    }

    /// [`Scene::from_gltf`] within the budgets and path rules of `limits`.
    pub fn from_gltf_with(path: impl AsRef<Path>, limits: &Limits) -> Result<Scene, SceneError> {
        gltf_import::scene_from_gltf(path.as_ref(), limits)
    }
}

/// Loads a scene by file path or built-in name: an existing file is read with
/// [`Scene::from_file`]; otherwise a built-in name ([`builtin::names`]) is loaded; otherwise a
/// name that is written as a path gets [`SceneError::Io`] with the reason it cannot be read,
/// and any other name [`SceneError::UnknownScene`].
pub fn load(name_or_path: &str) -> Result<Scene, SceneError> {
    load_with(name_or_path, &Limits::default())
}

/// [`load`] within the budgets of `limits` (built-in scenes are within the defaults).
pub fn load_with(name_or_path: &str, limits: &Limits) -> Result<Scene, SceneError> {
    let path = Path::new(name_or_path);
    if path.is_file() {
        return Scene::from_file_with(path, limits);
    }
    if builtin::names().contains(&name_or_path) {
        return builtin::load(name_or_path);
    }
    // A name written as a path (an existing directory, a folder or an extension in it) is a
    // file that cannot be read: say why, rather than that no built-in has that name.
    if path.exists() || path.extension().is_some() || path.components().count() > 1 {
        return Scene::from_file_with(path, limits);
    }
    Err(SceneError::UnknownScene {
        name: name_or_path.to_owned(),
        known: builtin::names().to_vec(),
    })
}
