//! Built-in scenes reproducing the paper's figures, embedded in the binary.
//!
//! The scene files are the TOML files of the repository's `scenes/` folder, embedded with
//! `include_str!`, and so are the mesh files they name (the bunny from `assets/`, the convex
//! prism and the valley's terrain from `scenes/meshes/`): a built-in scene loads the same from
//! any working directory, and loading `scenes/NAME.toml` from disk gives the same scene.
//!
//! | name | paper | what it shows | triangles (paper's Table 2) |
//! |---|---|---|---|
//! | `sphere-spot` | Fig. 7 | a sphere under a spot light, 32-edge silhouette | 972 |
//! | `stacked-planes` | Fig. 4 | a slab above another: shadow in shadow | 36 |
//! | `two-pens` | Fig. 8a | two pens bumping in front of a light | 34 840 (34 549) |
//! | `three-media` | Fig. 8b | a box (cube frame) in red, green and blue moving media | 14 424 (14 785) |
//! | `many-planes` | Fig. 8c | many shadow planes, a moving light changing colour | 21 180 (20 747) |
//! | `complex` | Fig. 1 | the bunny and procedural geometry, a moving light | 109 670 (107 514) |
//! | `bunny-fog` | – | the bunny in fog under a spot light | 3 686 |
//! | `window-sun` | – | a low sun through a window with mullions into a dusty room | 300 |
//! | `valley-fog` | – | height fog in a valley, trees, a low sun and a lantern | 3 828 |
//!
//! Every scene is 800 × 600 (the paper's size), has a floor to receive shadows and a medium
//! whose optical depth across the scene is 0.5–1 so that the shafts show.

use std::path::PathBuf;

use crate::load::{Assets, scene_from_toml};
use crate::{Scene, SceneError};

/// (name, TOML text) of every built-in scene.
const SCENES: &[(&str, &str)] = &[
    (
        "sphere-spot",
        include_str!("../../../scenes/sphere-spot.toml"),
    ),
    (
        "stacked-planes",
        include_str!("../../../scenes/stacked-planes.toml"),
    ),
    ("two-pens", include_str!("../../../scenes/two-pens.toml")),
    (
        "three-media",
        include_str!("../../../scenes/three-media.toml"),
    ),
    (
        "many-planes",
        include_str!("../../../scenes/many-planes.toml"),
    ),
    ("complex", include_str!("../../../scenes/complex.toml")),
    ("bunny-fog", include_str!("../../../scenes/bunny-fog.toml")),
    (
        "window-sun",
        include_str!("../../../scenes/window-sun.toml"),
    ),
    (
        "valley-fog",
        include_str!("../../../scenes/valley-fog.toml"),
    ),
];

/// The mesh files the built-in scenes name, as written in them (relative to `scenes/`).
const FILES: &[(&str, &[u8])] = &[
    (
        "../assets/bunny.obj",
        include_bytes!("../../../assets/bunny.obj"),
    ),
    (
        "meshes/hex-prism.obj",
        include_bytes!("../../../scenes/meshes/hex-prism.obj"),
    ),
    (
        "meshes/valley-fog-terrain.obj",
        include_bytes!("../../../scenes/meshes/valley-fog-terrain.obj"),
    ),
];

const NAMES: [&str; 9] = [
    "sphere-spot",
    "stacked-planes",
    "two-pens",
    "three-media",
    "many-planes",
    "complex",
    "bunny-fog",
    "window-sun",
    "valley-fog",
];

/// The names of the built-in scenes, in the order of the table above.
pub fn names() -> &'static [&'static str] {
    &NAMES
}

/// The TOML text of a built-in scene, or `None` for an unknown name.
pub fn source(name: &str) -> Option<&'static str> {
    SCENES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

/// Loads a built-in scene by name. Errors name the file as `<builtin>/scenes/NAME.toml`.
pub fn load(name: &str) -> Result<Scene, SceneError> {
    let Some(text) = source(name) else {
        return Err(SceneError::UnknownScene {
            name: name.to_owned(),
            known: names().to_vec(),
        });
    };
    load_source(name, text)
}

/// Loads `text` as the TOML of built-in scene `name`, its mesh files from the embedded ones
/// (an edited built-in scene: the viewer's panel). Errors name the file as
/// `<builtin>/scenes/NAME.toml`, as [`load`] does.
pub fn load_source(name: &str, text: &str) -> Result<Scene, SceneError> {
    let path = PathBuf::from(format!("<builtin>/scenes/{name}.toml"));
    let mut scene = scene_from_toml(
        text,
        &path,
        Assets::Embedded(FILES),
        &crate::Limits::default(),
    )?;
    scene.source = None;
    Ok(scene)
}
