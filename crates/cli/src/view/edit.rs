//! The viewer's scene edits, without a window: the panel ([`super::panel`]), the hidden
//! `view --apply KEY=VALUE` flag and the tests all change the scene through [`apply`].
//!
//! The scene is edited in its own TOML source (a [`toml_edit`] document, so comments, meshes,
//! animation and every key the panel does not show survive), and every edit is checked by
//! loading the edited source with the scene crate's own loader: an edit the loader refuses is
//! refused with the loader's message (`medium.albedo[0]: albedo must be within [0, 1] (got
//! 1.5)`) and leaves both the source and the scene unchanged; an accepted one replaces the
//! viewer's scene by the loaded one, drawn from the next frame on. Nothing is read from disk
//! again (a built-in scene's meshes are the embedded ones; a file's meshes are replaced by
//! boxes for the loader's checks and taken from the scene loaded before, see `load`). "Save
//! scene as…" writes the edited source ([`SceneSource::saved_text`]), which the loader reads
//! back to the same frame.
//!
//! glTF scenes have no TOML source: they cannot be edited or saved ([`SceneSource::open`]
//! says so); the render settings, which live in the viewer, still can.

use std::path::{Path, PathBuf};

use glam::DVec3;
use toml_edit::{DocumentMut, Item, TableLike, Value};

/// Which medium an edit changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MediumId {
    /// `[medium]`, the global one.
    Global,
    /// `[[media]]` number i (0-based).
    Bounded(usize),
}

/// A phase function of the scene format (`phase = "..."`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PhaseName {
    /// `isotropic`.
    Isotropic,
    /// `rayleigh`.
    Rayleigh,
    /// `henyey-greenstein` (with `g`).
    HenyeyGreenstein,
    /// `hazy` (Mie).
    Hazy,
    /// `murky` (Mie).
    Murky,
}

impl PhaseName {
    /// Every phase function, in the panel's list order.
    pub const ALL: [PhaseName; 5] = [
        PhaseName::Isotropic,
        PhaseName::Rayleigh,
        PhaseName::HenyeyGreenstein,
        PhaseName::Hazy,
        PhaseName::Murky,
    ];

    /// The name the scene format writes.
    pub fn name(self) -> &'static str {
        match self {
            PhaseName::Isotropic => "isotropic",
            PhaseName::Rayleigh => "rayleigh",
            PhaseName::HenyeyGreenstein => "henyey-greenstein",
            PhaseName::Hazy => "hazy",
            PhaseName::Murky => "murky",
        }
    }

    /// The phase function a loaded medium has.
    pub fn of(phase: &scatter::Phase) -> PhaseName {
        match phase {
            scatter::Phase::Isotropic => PhaseName::Isotropic,
            scatter::Phase::Rayleigh => PhaseName::Rayleigh,
            scatter::Phase::HazyMie => PhaseName::Hazy,
            scatter::Phase::MurkyMie => PhaseName::Murky,
            _ => PhaseName::HenyeyGreenstein,
        }
    }
}

/// One change to the scene or to the viewer's render settings.
#[derive(Debug, Clone, PartialEq)]
pub enum Edit {
    /// A medium's extinction kt, RGB, per metre.
    Kt(MediumId, [f64; 3]),
    /// A medium's single-scattering albedo, RGB.
    Albedo(MediumId, [f64; 3]),
    /// A medium's phase function (Henyey–Greenstein keeps its `g`, or starts at 0).
    Phase(MediumId, PhaseName),
    /// A medium's Henyey–Greenstein asymmetry g (makes the phase Henyey–Greenstein).
    G(MediumId, f64),
    /// A medium's ambient radiance, RGB.
    Ambient(MediumId, [f64; 3]),
    /// A light's intensity (W/sr) or, for a directional light, irradiance (W/m²), RGB.
    /// Replaces an animation of it by this constant.
    LightStrength(usize, [f64; 3]),
    /// A light's colour: its strength (largest channel, at the current time) times this RGB,
    /// whose largest channel counts as 1.
    LightColour(usize, [f64; 3]),
    /// A point or spot light's position, metres. Replaces an animation of it.
    LightPosition(usize, [f64; 3]),
    /// A spot light's axis or a directional light's travel direction. Replaces an animation.
    LightDirection(usize, [f64; 3]),
    /// A spot light's cone half-angle, degrees.
    ConeAngle(usize, f64),
    /// A spot light's soft edge, degrees.
    SoftEdge(usize, f64),
    /// A light on (true) or off (false): an off light is left out of the frames and out of
    /// a saved file.
    LightOn(usize, bool),
    /// The exposure, stops (`[render] exposure`).
    Exposure(f64),
    /// The tone mapper (`[render] tonemap`).
    ToneMap(scene::ToneMap),
    /// The camera's vertical field of view, degrees (the viewer's orbit camera too).
    FovY(f64),
}

/// Where the scene's TOML came from.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Origin {
    /// A built-in scene, by name (meshes embedded).
    Builtin(String),
    /// A scene file (meshes relative to its directory).
    File(PathBuf),
}

/// The editable TOML source of the viewer's scene.
#[derive(Debug, Clone)]
pub struct SceneSource {
    doc: DocumentMut,
    origin: Origin,
}

/// Why a scene cannot be edited: glTF, or a source that is not TOML.
pub type NotEditable = String;

impl SceneSource {
    /// The source of the scene `view` was given (`name_or_path` as `scene::load` takes it).
    /// Reads a file once, at start; `Err` says why the scene cannot be edited.
    pub fn open(name_or_path: &str) -> Result<SceneSource, NotEditable> {
        let path = Path::new(name_or_path);
        let (text, origin) = if path.is_file() {
            let ext = path
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase());
            if matches!(ext.as_deref(), Some("gltf" | "glb")) {
                return Err(
                    "a glTF scene has no TOML source: its scene values cannot be edited or saved"
                        .into(),
                );
            }
            let text = std::fs::read_to_string(path)
                .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
            (text, Origin::File(path.to_path_buf()))
        } else if let Some(text) = scene::builtin::source(name_or_path) {
            (text.to_string(), Origin::Builtin(name_or_path.to_string()))
        } else {
            return Err(format!("{name_or_path} is not a TOML scene"));
        };
        let doc = text
            .parse::<DocumentMut>()
            .map_err(|e| format!("the scene's TOML cannot be edited: {e}"))?;
        Ok(SceneSource { doc, origin })
    }

    /// The current (edited) TOML text.
    #[cfg(test)]
    pub fn text(&self) -> String {
        self.doc.to_string()
    }

    /// Loads `doc` as this source's scene, with the scene loader, without reading any file:
    /// a built-in's meshes are embedded; a file's mesh files are not read again but taken from
    /// `previous`, the scene loaded from the source before this edit (the panel edits no
    /// object or medium region). For the loader's checks each `mesh = "..."` is replaced by a
    /// box of the same entry, so every other value, and every key path, is checked as written.
    fn load(
        &self,
        doc: &DocumentMut,
        previous: &scene::Scene,
    ) -> Result<scene::Scene, scene::SceneError> {
        let path = match &self.origin {
            Origin::Builtin(name) => return scene::builtin::load_source(name, &doc.to_string()),
            Origin::File(path) => path,
        };
        let mut checked = doc.clone();
        let mut meshes = false;
        for (list, placeholder) in [
            ("objects", "{ size = [1.0, 1.0, 1.0] }"),
            ("media", "{ min = [0.0, 0.0, 0.0], max = [1.0, 1.0, 1.0] }"),
        ] {
            for entry in entries_mut(&mut checked, list) {
                if entry.remove("mesh").is_some() {
                    meshes = true;
                    let value: Value = placeholder.parse().expect("a TOML inline table");
                    entry.insert("box", Item::Value(value));
                }
            }
        }
        let mut scene =
            scene::Scene::from_toml_str_with(&checked.to_string(), path, crate::limits())?;
        if meshes {
            // Objects are never edited: the previous ones, meshes and all.
            scene.objects.clone_from(&previous.objects);
            for (i, entry) in entries_mut(&mut doc.clone(), "media")
                .into_iter()
                .enumerate()
            {
                if entry.contains_key("mesh")
                    && let (Some(new), Some(old)) = (scene.media.get_mut(i), previous.media.get(i))
                {
                    new.shape = old.shape.clone();
                }
            }
        }
        Ok(scene)
    }

    /// The directory the source's relative mesh paths are resolved against, when it exists.
    fn asset_dir(&self) -> Option<PathBuf> {
        match &self.origin {
            Origin::File(path) => Some(
                path.parent()
                    .filter(|p| !p.as_os_str().is_empty())
                    .unwrap_or(Path::new("."))
                    .to_path_buf(),
            ),
            // The repository's scenes/ folder, where the built-ins' mesh paths point.
            Origin::Builtin(_) => {
                let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
                dir.is_dir().then_some(dir)
            }
        }
    }

    /// The TOML a "save scene as" writes to `dest`: the edited source with the viewer's
    /// exposure, the off lights left out, the viewer's camera when the user took it over
    /// (`free_camera`, at the frame's size; its animation dropped), and relative mesh paths
    /// made absolute when `dest` is in another directory. `Err` when a mesh of a built-in
    /// scene cannot be found on disk.
    pub fn saved_text(
        &self,
        exposure: f64,
        lights_on: &[bool],
        free_camera: Option<&scene::Camera>,
        dest: &Path,
    ) -> Result<String, String> {
        let mut doc = self.doc.clone();
        set(
            table_or_insert(&mut doc, "render"),
            "exposure",
            Value::from(exposure),
        );
        if let Some(camera) = free_camera
            && let Some(t) = doc.get_mut("camera").and_then(Item::as_table_like_mut)
        {
            let v3 = |v: DVec3| array([v.x, v.y, v.z]);
            set(t, "position", v3(camera.position()));
            set(t, "look_at", v3(camera.look_at()));
            set(t, "up", v3(camera.up()));
            set(t, "fov_y", Value::from(camera.fov_y_deg()));
            t.remove("animation");
        }
        if let Some(lights) = doc.get_mut("lights") {
            let mut index = 0;
            if let Some(aot) = lights.as_array_of_tables_mut() {
                aot.retain(|_| {
                    index += 1;
                    lights_on.get(index - 1).copied().unwrap_or(true)
                });
            } else if let Some(array) = lights.as_array_mut() {
                array.retain(|_| {
                    index += 1;
                    lights_on.get(index - 1).copied().unwrap_or(true)
                });
            }
        }
        let dest_dir = dest
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let same_dir = match (&self.origin, self.asset_dir()) {
            (Origin::File(_), Some(dir)) => same_directory(&dir, dest_dir),
            _ => false,
        };
        if !same_dir {
            let dir = self.asset_dir();
            for list in ["objects", "media"] {
                for entry in entries_mut(&mut doc, list) {
                    let Some(mesh) = entry.get("mesh").and_then(Item::as_str) else {
                        continue;
                    };
                    if Path::new(mesh).is_absolute() {
                        continue;
                    }
                    let Some(dir) = dir.as_ref() else {
                        return Err(format!(
                            "mesh `{mesh}` of the built-in scene is embedded in the binary and not \
                             on disk here, so a saved copy could not load it"
                        ));
                    };
                    let full = dir.join(mesh);
                    let full = full.canonicalize().unwrap_or(full);
                    set(entry, "mesh", Value::from(full.to_string_lossy().as_ref()));
                }
            }
        }
        Ok(doc.to_string())
    }
}

fn same_directory(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// Sets `key` of `table` to `value`, keeping the old value's comments.
fn set(table: &mut dyn TableLike, key: &str, mut value: Value) {
    if let Some(old) = table.get(key).and_then(Item::as_value) {
        *value.decor_mut() = old.decor().clone();
    }
    table.insert(key, Item::Value(value));
}

fn array(v: [f64; 3]) -> Value {
    Value::Array(v.into_iter().map(Value::from).collect())
}

fn table_or_insert<'d>(doc: &'d mut DocumentMut, key: &str) -> &'d mut dyn TableLike {
    if doc.get(key).and_then(Item::as_table_like).is_none() {
        doc.insert(key, Item::Table(toml_edit::Table::new()));
    }
    doc.get_mut(key)
        .and_then(Item::as_table_like_mut)
        .expect("inserted above")
}

/// The tables of an array of tables `key` (`[[lights]]`, or `lights = [{...}]`).
fn entries_mut<'d>(doc: &'d mut DocumentMut, key: &str) -> Vec<&'d mut dyn TableLike> {
    match doc.get_mut(key) {
        Some(Item::ArrayOfTables(aot)) => aot.iter_mut().map(|t| t as &mut dyn TableLike).collect(),
        Some(Item::Value(Value::Array(array))) => array
            .iter_mut()
            .filter_map(|v| v.as_inline_table_mut().map(|t| t as &mut dyn TableLike))
            .collect(),
        _ => Vec::new(),
    }
}

fn entry_mut<'d>(
    doc: &'d mut DocumentMut,
    key: &str,
    index: usize,
) -> Option<&'d mut dyn TableLike> {
    entries_mut(doc, key).into_iter().nth(index)
}

fn medium_mut(doc: &mut DocumentMut, id: MediumId) -> Result<&mut dyn TableLike, String> {
    match id {
        MediumId::Global => doc
            .get_mut("medium")
            .and_then(Item::as_table_like_mut)
            .ok_or_else(|| "the scene has no global medium ([medium])".to_string()),
        MediumId::Bounded(i) => {
            entry_mut(doc, "media", i).ok_or_else(|| format!("the scene has no media[{i}]"))
        }
    }
}

fn light_mut(doc: &mut DocumentMut, i: usize) -> Result<&mut dyn TableLike, String> {
    entry_mut(doc, "lights", i).ok_or_else(|| format!("the scene has no lights[{i}]"))
}

/// Removes `lights[i].animation.KEY` (an edit of the constant replaces the track), and the
/// animation table when that leaves it empty.
fn drop_track(light: &mut dyn TableLike, key: &str) {
    let empty = match light.get_mut("animation").and_then(Item::as_table_like_mut) {
        Some(anim) => {
            anim.remove(key);
            anim.is_empty()
        }
        None => false,
    };
    if empty {
        light.remove("animation");
    }
}

/// The message of a scene error as the panel shows it: the loader's `field: message`,
/// without the place in the (edited, in-memory) text.
pub fn refusal(err: &scene::SceneError) -> String {
    match err {
        scene::SceneError::Invalid { field, message, .. } => format!("{field}: {message}"),
        scene::SceneError::Parse {
            field: Some(field),
            message,
            ..
        } => format!("{field}: {message}"),
        scene::SceneError::Parse { message, .. } => message.clone(),
        other => other.to_string(),
    }
}

/// Applies `edit` to `source` and the viewer `state`: on success the state's scene is the
/// edited one from the next frame on; on `Err` (the loader's message, or a light that does not
/// exist) nothing changed.
pub fn apply(
    state: &mut super::state::ViewState,
    source: Option<&mut SceneSource>,
    edit: &Edit,
) -> Result<(), String> {
    // Viewer-only settings first.
    match edit {
        Edit::LightOn(i, on) => {
            if *i >= state.scene.lights.len() {
                return Err(format!("the scene has no lights[{i}]"));
            }
            state.set_light_on(*i, *on);
            return Ok(());
        }
        Edit::Exposure(ev) if source.is_none() => {
            if !ev.is_finite() {
                return Err(format!(
                    "render.exposure: is {ev}; a finite number is required"
                ));
            }
            state.exposure = *ev;
            state.invalidate();
            return Ok(());
        }
        _ => {}
    }
    let Some(source) = source else {
        return Err("this scene cannot be edited (it has no TOML source)".into());
    };
    let mut doc = source.doc.clone();
    edit_doc(&mut doc, edit, state)?;
    let scene = source.load(&doc, &state.scene).map_err(|e| refusal(&e))?;
    source.doc = doc;
    state.replace_scene(scene);
    match edit {
        Edit::Exposure(ev) => state.exposure = *ev,
        Edit::FovY(deg) => state.camera.set_fov_y(*deg),
        _ => {}
    }
    Ok(())
}

fn edit_doc(
    doc: &mut DocumentMut,
    edit: &Edit,
    state: &super::state::ViewState,
) -> Result<(), String> {
    match edit {
        Edit::Kt(m, v) => set(medium_mut(doc, *m)?, "kt", array(*v)),
        Edit::Albedo(m, v) => set(medium_mut(doc, *m)?, "albedo", array(*v)),
        Edit::Ambient(m, v) => set(medium_mut(doc, *m)?, "ambient", array(*v)),
        Edit::Phase(m, phase) => {
            let t = medium_mut(doc, *m)?;
            set(t, "phase", Value::from(phase.name()));
            if *phase == PhaseName::HenyeyGreenstein {
                if t.get("g").is_none() {
                    t.insert("g", toml_edit::value(0.0));
                }
            } else {
                t.remove("g");
            }
        }
        Edit::G(m, g) => {
            let t = medium_mut(doc, *m)?;
            set(t, "g", Value::from(*g));
            set(t, "phase", Value::from(PhaseName::HenyeyGreenstein.name()));
        }
        Edit::LightStrength(i, v) => {
            let key = strength_key(state, *i)?;
            let t = light_mut(doc, *i)?;
            set(t, key, array(*v));
            drop_track(t, key);
        }
        Edit::LightColour(i, c) => {
            let key = strength_key(state, *i)?;
            let light = &state.scene.lights[*i];
            let now = light.intensity.sample(state.time.time);
            let strength = now.max_element();
            let peak = c.iter().copied().fold(0.0_f64, f64::max);
            // A light at zero strength or a black colour: the colour alone sets the light
            // (strength 1), so a colour chosen from black is not lost.
            let strength = if strength > 0.0 { strength } else { 1.0 };
            let scale = if peak > 0.0 { strength / peak } else { 0.0 };
            let t = light_mut(doc, *i)?;
            set(t, key, array(c.map(|x| x * scale)));
            drop_track(t, key);
        }
        Edit::LightPosition(i, v) => {
            let t = light_mut(doc, *i)?;
            set(t, "position", array(*v));
            drop_track(t, "position");
        }
        Edit::LightDirection(i, v) => {
            let t = light_mut(doc, *i)?;
            set(t, "direction", array(*v));
            drop_track(t, "direction");
        }
        Edit::ConeAngle(i, deg) => set(light_mut(doc, *i)?, "cone_angle", Value::from(*deg)),
        Edit::SoftEdge(i, deg) => set(light_mut(doc, *i)?, "soft_edge", Value::from(*deg)),
        Edit::Exposure(ev) => set(table_or_insert(doc, "render"), "exposure", Value::from(*ev)),
        Edit::ToneMap(op) => set(
            table_or_insert(doc, "render"),
            "tonemap",
            Value::from(tonemap_name(*op)),
        ),
        Edit::FovY(deg) => {
            let t = doc
                .get_mut("camera")
                .and_then(Item::as_table_like_mut)
                .ok_or_else(|| "the scene has no [camera]".to_string())?;
            set(t, "fov_y", Value::from(*deg));
        }
        Edit::LightOn(..) => {}
    }
    Ok(())
}

fn strength_key(state: &super::state::ViewState, i: usize) -> Result<&'static str, String> {
    let light = state
        .scene
        .lights
        .get(i)
        .ok_or_else(|| format!("the scene has no lights[{i}]"))?;
    Ok(if light.is_directional() {
        "irradiance"
    } else {
        "intensity"
    })
}

/// The scene-format name of a tone mapper.
pub fn tonemap_name(op: scene::ToneMap) -> &'static str {
    match op {
        scene::ToneMap::Aces => "aces",
        scene::ToneMap::Reinhard => "reinhard",
        scene::ToneMap::Clamp => "clamp",
    }
}

/// Parses `KEY=VALUE` of `view --apply` into an edit: KEY is a scene-file key path
/// (`medium.kt`, `media[1].g`, `lights[0].intensity`, `lights[0].colour`, `lights[0].on`,
/// `render.exposure`, `render.tonemap`, `camera.fov_y`, ...), VALUE a TOML value.
pub fn parse_apply(spec: &str) -> Result<Edit, String> {
    let (key, value) = spec
        .split_once('=')
        .ok_or_else(|| format!("`{spec}` is not KEY=VALUE"))?;
    let (key, value) = (key.trim(), value.trim());
    let doc: DocumentMut = format!("v = {value}")
        .parse()
        .map_err(|e| format!("`{value}` is not a TOML value: {e}"))?;
    let v = doc.get("v").and_then(Item::as_value).expect("parsed `v`");
    let num = || -> Result<f64, String> {
        v.as_float()
            .or_else(|| v.as_integer().map(|i| i as f64))
            .ok_or_else(|| format!("{key}: `{value}` is not a number"))
    };
    let v3 = || -> Result<[f64; 3], String> {
        let a = v
            .as_array()
            .filter(|a| a.len() == 3)
            .ok_or_else(|| format!("{key}: `{value}` is not an array of 3 numbers"))?;
        let mut out = [0.0; 3];
        for (o, x) in out.iter_mut().zip(a.iter()) {
            *o = x
                .as_float()
                .or_else(|| x.as_integer().map(|i| i as f64))
                .ok_or_else(|| format!("{key}: `{value}` is not an array of 3 numbers"))?;
        }
        Ok(out)
    };
    let (head, field) = key
        .rsplit_once('.')
        .ok_or_else(|| format!("`{key}` is not a key path such as medium.kt"))?;
    let indexed = |prefix: &str| -> Option<usize> {
        head.strip_prefix(prefix)?
            .strip_prefix('[')?
            .strip_suffix(']')?
            .parse()
            .ok()
    };
    let medium = if head == "medium" {
        Some(MediumId::Global)
    } else {
        indexed("media").map(MediumId::Bounded)
    };
    if let Some(m) = medium {
        return Ok(match field {
            "kt" => Edit::Kt(m, v3()?),
            "albedo" => Edit::Albedo(m, v3()?),
            "ambient" => Edit::Ambient(m, v3()?),
            "g" => Edit::G(m, num()?),
            "phase" => {
                let name = v.as_str().unwrap_or_default();
                let phase = PhaseName::ALL
                    .into_iter()
                    .find(|p| p.name() == name)
                    .ok_or_else(|| format!("{key}: unknown phase function `{value}`"))?;
                Edit::Phase(m, phase)
            }
            _ => return Err(format!("`{key}`: the panel does not edit `{field}`")),
        });
    }
    if let Some(i) = indexed("lights") {
        return Ok(match field {
            "intensity" | "irradiance" => Edit::LightStrength(i, v3()?),
            "colour" | "color" => Edit::LightColour(i, v3()?),
            "position" => Edit::LightPosition(i, v3()?),
            "direction" => Edit::LightDirection(i, v3()?),
            "cone_angle" => Edit::ConeAngle(i, num()?),
            "soft_edge" => Edit::SoftEdge(i, num()?),
            "on" => Edit::LightOn(
                i,
                v.as_bool()
                    .ok_or_else(|| format!("{key}: `{value}` is not true or false"))?,
            ),
            _ => return Err(format!("`{key}`: the panel does not edit `{field}`")),
        });
    }
    match key {
        "render.exposure" => Ok(Edit::Exposure(num()?)),
        "render.tonemap" => {
            let op = match v.as_str() {
                Some("aces") => scene::ToneMap::Aces,
                Some("reinhard") => scene::ToneMap::Reinhard,
                Some("clamp") => scene::ToneMap::Clamp,
                _ => return Err(format!("{key}: unknown tone mapper `{value}`")),
            };
            Ok(Edit::ToneMap(op))
        }
        "camera.fov_y" => Ok(Edit::FovY(num()?)),
        _ => Err(format!("`{key}` is not a key the panel edits")),
    }
}

#[cfg(test)]
mod tests {
    use super::super::state::ViewState;
    use super::*;
    use gpu::ShadowMode;
    use gpu::gamma::GpuMethod;

    fn open(name: &str) -> (ViewState, SceneSource) {
        let scene = scene::load(name).expect("scene");
        let state = ViewState::new(scene, 0.0, ShadowMode::Exact, GpuMethod::Gl16);
        (state, SceneSource::open(name).expect("editable"))
    }

    /// The analytic CPU renderer's image of the viewer's frame, small and exact.
    fn image(frame: &scene::Frame) -> Vec<f32> {
        let c = &frame.camera;
        let camera = scene::Camera::new(
            c.position(),
            c.look_at(),
            c.up(),
            c.fov_y_deg(),
            [48, 36],
            c.near(),
            c.far(),
        )
        .expect("camera");
        let frame = scene::Frame {
            camera,
            ..frame.clone()
        };
        super::super::cpu_view::render(&frame, 48, 36, scatter::Method::Gl16)
            .expect("render")
            .rgb
            .into_iter()
            .flatten()
            .collect()
    }

    #[test]
    fn edits_reach_the_frame() {
        let (mut s, mut src) = open("sphere-spot");
        let before = image(&s.frame(48, 36));
        apply(
            &mut s,
            Some(&mut src),
            &Edit::Kt(MediumId::Global, [0.2, 0.1, 0.05]),
        )
        .unwrap();
        let m = s.scene.medium.as_ref().unwrap();
        assert_eq!(m.kt(), [0.2, 0.1, 0.05]);
        apply(&mut s, Some(&mut src), &Edit::G(MediumId::Global, 0.4)).unwrap();
        assert_eq!(
            PhaseName::of(&s.scene.medium.as_ref().unwrap().phase()),
            PhaseName::HenyeyGreenstein
        );
        apply(
            &mut s,
            Some(&mut src),
            &Edit::LightColour(0, [1.0, 0.5, 0.25]),
        )
        .unwrap();
        let i = s.scene.lights[0].intensity.sample(0.0);
        assert_eq!(i.to_array(), [90.0, 45.0, 22.5]);
        apply(&mut s, Some(&mut src), &Edit::Exposure(1.5)).unwrap();
        assert_eq!(s.frame(48, 36).tone_mapping.exposure, 1.5);
        assert!(src.text().contains("# Fog"), "comments survive");
        assert_ne!(before, image(&s.frame(48, 36)));
    }

    #[test]
    fn invalid_values_are_refused_with_the_loaders_message() {
        let (mut s, mut src) = open("sphere-spot");
        let text = src.text();
        let kt = s.scene.medium.as_ref().unwrap().kt();
        let cases = [
            (
                Edit::Albedo(MediumId::Global, [1.5, 1.0, 1.0]),
                "medium.albedo[0]: albedo must be within [0, 1] (got 1.5)",
            ),
            (
                Edit::G(MediumId::Global, 1.0),
                "medium.g: Henyey-Greenstein asymmetry must satisfy |g| < 1 (got 1)",
            ),
            (
                Edit::Kt(MediumId::Global, [0.1, -0.1, 0.1]),
                "medium.kt[1]: extinction kt must be >= 0 (got -0.1)",
            ),
            (Edit::ConeAngle(0, 90.0), "lights[0].cone_angle"),
            (
                Edit::LightStrength(3, [1.0; 3]),
                "the scene has no lights[3]",
            ),
        ];
        for (edit, message) in cases {
            let err = apply(&mut s, Some(&mut src), &edit).unwrap_err();
            assert!(err.starts_with(message), "{edit:?}: {err}");
            assert_eq!(src.text(), text, "source unchanged");
            assert_eq!(s.scene.medium.as_ref().unwrap().kt(), kt, "scene unchanged");
        }
        // The same text in a file gives the same message from the loader.
        let bad = text.replace("albedo = [1.0, 1.0, 1.0]", "albedo = [1.5, 1.0, 1.0]");
        let err = scene::Scene::from_toml_str(&bad, "x.toml").unwrap_err();
        assert!(
            refusal(&err).starts_with("medium.albedo[0]: albedo must be within [0, 1] (got 1.5)")
        );
    }

    #[test]
    fn saved_scene_loads_to_the_edited_frame() {
        let (mut s, mut src) = open("sphere-spot");
        for edit in [
            Edit::Kt(MediumId::Global, [0.15, 0.12, 0.1]),
            Edit::Phase(MediumId::Global, PhaseName::HenyeyGreenstein),
            Edit::G(MediumId::Global, 0.3),
            Edit::LightColour(0, [1.0, 0.8, 0.6]),
            Edit::LightPosition(0, [0.3, 4.0, 0.2]),
            Edit::SoftEdge(0, 4.0),
            Edit::FovY(50.0),
            Edit::ToneMap(scene::ToneMap::Reinhard),
        ] {
            apply(&mut s, Some(&mut src), &edit).unwrap();
        }
        s.exposure = 0.5;
        let dest =
            std::env::temp_dir().join(format!("crepuscular-save-{}.toml", std::process::id()));
        let text = src.saved_text(s.exposure, &[true], None, &dest).unwrap();
        std::fs::write(&dest, &text).unwrap();
        let loaded = scene::load(dest.to_str().unwrap()).expect("saved scene loads");
        let _ = std::fs::remove_file(&dest);
        let edited = s.frame(48, 36);
        let again = loaded.frame(s.time.time);
        assert_eq!(again.tone_mapping.exposure, 0.5);
        // The same renderer on the same values: identical pixels.
        assert_eq!(image(&edited), image(&again));
    }

    /// A scene file with a mesh: an edit reads nothing again (the object keeps the very mesh
    /// loaded at start), and the file saved elsewhere finds its mesh.
    #[test]
    fn file_scenes_keep_their_meshes_and_save_elsewhere() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/bunny-fog.toml");
        let path = path.to_str().unwrap();
        let (mut s, mut src) = open(path);
        let bunny = s
            .scene
            .objects
            .iter()
            .position(|o| o.mesh.triangles.len() > 1000)
            .expect("the bunny");
        let mesh = std::sync::Arc::clone(&s.scene.objects[bunny].mesh);
        apply(
            &mut s,
            Some(&mut src),
            &Edit::Kt(MediumId::Global, [0.05, 0.06, 0.07]),
        )
        .unwrap();
        assert!(std::sync::Arc::ptr_eq(&mesh, &s.scene.objects[bunny].mesh));
        assert_eq!(s.scene.medium.as_ref().unwrap().kt(), [0.05, 0.06, 0.07]);
        let dest =
            std::env::temp_dir().join(format!("crepuscular-bunny-{}.toml", std::process::id()));
        let text = src
            .saved_text(s.exposure, s.lights_on(), None, &dest)
            .unwrap();
        std::fs::write(&dest, &text).unwrap();
        let loaded = scene::load(dest.to_str().unwrap());
        let _ = std::fs::remove_file(&dest);
        let loaded = loaded.expect("the saved copy loads its mesh");
        assert_eq!(
            loaded.objects[bunny].mesh.triangles.len(),
            mesh.triangles.len()
        );
        assert_eq!(loaded.medium.as_ref().unwrap().kt(), [0.05, 0.06, 0.07]);
    }

    #[test]
    fn apply_specs_parse() {
        assert_eq!(
            parse_apply("medium.kt=[0.2, 0.2, 0.2]").unwrap(),
            Edit::Kt(MediumId::Global, [0.2, 0.2, 0.2])
        );
        assert_eq!(
            parse_apply("media[1].g = 0.5").unwrap(),
            Edit::G(MediumId::Bounded(1), 0.5)
        );
        assert_eq!(
            parse_apply("lights[0].colour=[1, 0.5, 0]").unwrap(),
            Edit::LightColour(0, [1.0, 0.5, 0.0])
        );
        assert_eq!(
            parse_apply("render.exposure=1").unwrap(),
            Edit::Exposure(1.0)
        );
        assert!(parse_apply("medium.kt=[1,2]").is_err());
        assert!(parse_apply("nonsense").is_err());
        assert!(parse_apply("objects[0].mesh=\"x\"").is_err());
    }
}
