//! Errors of scene loading, each with the place in the scene file it comes from.
//!
//! Every error about the content of a scene file carries a [`Location`] (file, 1-based line,
//! 1-based column counted in characters) and is displayed as `path:line:column: message`, the
//! format compilers use, so editors and terminals can jump to it. Errors that concern a whole
//! file (it cannot be read, a glTF file is malformed) name the file.

use std::fmt;
use std::path::PathBuf;

/// A place in a scene file: `path:line:column`, line and column 1-based, the column counted in
/// Unicode scalar values (characters) from the start of the line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The scene file as it was named to the loader (or `<builtin>/name.toml` for built-ins).
    pub path: PathBuf,
    /// Line number, 1-based.
    pub line: usize,
    /// Column number, 1-based, in characters.
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.path.display(), self.line, self.column)
    }
}

/// Why a scene could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file is not valid TOML, has a key the format does not know, a value of the
    /// wrong type, or lacks a required key. `field` is the dotted key path of the value the
    /// error points into (`lights[0].intensity`), when the error points into one.
    #[error("{at}: {}{message}", field_prefix(field))]
    Parse {
        /// Where the offending text starts.
        at: Location,
        /// Dotted key path of the value the error is in, if any.
        field: Option<String>,
        /// The parser's message.
        message: String,
    },

    /// A value is well formed but not acceptable: NaN or infinity, a negative extinction, an
    /// albedo outside [0, 1], |g| ≥ 1, a zero-length vector, keys that contradict each other.
    #[error("{at}: {field}: {message}")]
    Invalid {
        /// Where the offending value starts.
        at: Location,
        /// Dotted key path of the offending value (`media[1].kt[2]`).
        field: String,
        /// What is wrong with it.
        message: String,
    },

    /// A file named by the scene (a mesh, a glTF file) does not exist or cannot be read. The
    /// file is resolved relative to the directory of the scene file.
    #[error("{at}: {field}: cannot read `{}`: {source}", file.display())]
    MissingFile {
        /// Where the file name is written.
        at: Location,
        /// Dotted key path of the file name (`objects[2].mesh`).
        field: String,
        /// The resolved path that could not be read.
        file: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },

    /// A mesh file named by the scene exists but could not be loaded (malformed OBJ or glTF, a
    /// mesh that fails validation, a medium mesh that is not convex).
    #[error("{at}: {field}: cannot load mesh `{}`: {message}", file.display())]
    MeshLoad {
        /// Where the file name is written.
        at: Location,
        /// Dotted key path of the file name.
        field: String,
        /// The resolved path of the mesh file.
        file: PathBuf,
        /// The loader's message.
        message: String,
    },

    /// The scene file itself cannot be read.
    #[error("{}: cannot read scene file: {source}", path.display())]
    Io {
        /// The scene file.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },

    /// A glTF file given to [`crate::Scene::from_gltf`] is malformed or has content this crate
    /// cannot import. `line`/`column` are given when the glTF JSON parser reports them.
    #[error("{}{}: glTF: {message}", path.display(), gltf_position(*line, *column))]
    Gltf {
        /// The glTF file.
        path: PathBuf,
        /// 1-based line of a JSON error, 0 if unknown.
        line: usize,
        /// 1-based column of a JSON error, 0 if unknown.
        column: usize,
        /// What is wrong.
        message: String,
    },

    /// A name given to [`crate::builtin::load`] or [`crate::load`] is neither a built-in scene
    /// nor an existing file.
    #[error("`{name}` is neither a scene file nor a built-in scene (built-ins: {})", known.join(", "))]
    UnknownScene {
        /// The name that was asked for.
        name: String,
        /// The built-in scene names.
        known: Vec<&'static str>,
    },
}

fn field_prefix(field: &Option<String>) -> String {
    match field {
        Some(f) if !f.is_empty() => format!("{f}: "),
        _ => String::new(),
    }
}

fn gltf_position(line: usize, column: usize) -> String {
    if line > 0 {
        format!(":{line}:{column}")
    } else {
        String::new()
    }
}

impl SceneError {
    /// The location in the scene file, for the errors that have one.
    pub fn location(&self) -> Option<&Location> {
        match self {
            SceneError::Parse { at, .. }
            | SceneError::Invalid { at, .. }
            | SceneError::MissingFile { at, .. }
            | SceneError::MeshLoad { at, .. } => Some(at),
            _ => None,
        }
    }

    /// The dotted key path of the offending value, for the errors that have one.
    pub fn field(&self) -> Option<&str> {
        match self {
            SceneError::Parse { field, .. } => field.as_deref(),
            SceneError::Invalid { field, .. }
            | SceneError::MissingFile { field, .. }
            | SceneError::MeshLoad { field, .. } => Some(field),
            _ => None,
        }
    }
}
