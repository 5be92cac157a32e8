//! Mesh file loaders: Wavefront OBJ (through `tobj`) and glTF 2.0 / GLB (through `gltf`).
//!
//! Both loaders return meshes exactly as the file stores them: no welding, no dropping of
//! degenerate triangles (see [`Mesh::weld_exact`] for the explicit repair). Every error names
//! the file and the problem (line, face, triangle, vertex, mesh or primitive), and no malformed
//! input panics.
//!
//! * OBJ: every object and group of the file is appended into one mesh. Vertices keep the
//!   file's identity: a position index of the file becomes one vertex per object (so a file
//!   whose objects share positions gets them duplicated per object), and positions no face
//!   uses are dropped. Polygons are fanned into triangles from their first corner; a face with
//!   fewer than three corners (an OBJ "line" or "point" written with `f`) is an error.
//! * glTF: every triangle primitive (modes TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN) of every
//!   mesh instanced by a node, with the node's world transform (the product of the node
//!   hierarchy's local transforms), the primitive's material base colour factor, and the
//!   indices needed to find it in the file. Nodes are walked from every root node (a node that
//!   is no other node's child), so nodes outside the default scene are included. Point and line
//!   primitives are an error, since they cast no shadow. Images are not loaded.

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};

use crate::mesh::{MAX_COORDINATE, Mesh, MeshDataError};

/// An error while loading a mesh file. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file cannot be read. (The message includes `source`, which is also the error
    /// source: print chains without repeating it, e.g. with `to_string()`.)
    #[error("{}: cannot read the file: {source}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The OBJ parser rejected the file.
    #[error("{}{}: OBJ {error}{}", .path.display(), line_suffix(*.line), .detail)]
    Obj {
        /// The file.
        path: PathBuf,
        /// The 1-based line of the problem, where it could be located.
        line: Option<usize>,
        /// What `tobj` reported (shown in the message, so not also an error source).
        error: tobj::LoadError,
        /// More detail found by re-reading the offending line (may be empty).
        detail: String,
    },
    /// An OBJ face with fewer than three vertex indices.
    #[error("{}: OBJ face {face} has {count} vertex index(es); a face needs at least 3", .path.display())]
    FaceTooFewVertices {
        /// The file.
        path: PathBuf,
        /// 0-based index of the face among the faces of its object.
        face: usize,
        /// How many indices it has.
        count: u32,
    },
    /// The glTF parser, validator or buffer loader rejected the file. (As for `Io`, the
    /// message includes `source`.)
    #[error("{}: glTF {source}", .path.display())]
    Gltf {
        /// The file.
        path: PathBuf,
        /// What `gltf` reported.
        source: gltf::Error,
    },
    /// A glTF file the gltf crate cannot check (its validator failed on it).
    #[error("{}: invalid glTF file: {problem}", .path.display())]
    GltfInvalid {
        /// The file.
        path: PathBuf,
        /// What is known of the problem.
        problem: String,
    },
    /// A GLB header whose length field is inconsistent with the file (truncated file).
    #[error("{}: GLB header says {declared} bytes, but the file has {actual} bytes (truncated file?)", .path.display())]
    GlbLength {
        /// The file.
        path: PathBuf,
        /// Length in the header.
        declared: u64,
        /// Length of the file.
        actual: u64,
    },
    /// A glTF primitive that cannot be read as triangles.
    #[error("{}: glTF mesh {mesh} primitive {primitive}: {problem}", .path.display())]
    GltfPrimitive {
        /// The file.
        path: PathBuf,
        /// Index of the mesh in the file.
        mesh: usize,
        /// Index of the primitive in the mesh.
        primitive: usize,
        /// What is wrong.
        problem: String,
    },
    /// The file asks for more than a budget of [`LoadOptions`] allows.
    #[error("{}: {what} {asked} exceed the budget of {limit} (raise it with --limit {name}={asked})", .path.display())]
    OverBudget {
        /// The file.
        path: PathBuf,
        /// What is counted ("triangles in one mesh", "glTF nodes").
        what: &'static str,
        /// The budget's name as the CLI's `--limit` spells it.
        name: &'static str,
        /// What the file asks for.
        asked: u64,
        /// The budget.
        limit: u64,
    },
    /// A glTF buffer URI that points outside the file's own folder tree.
    #[error("{}: glTF buffer {buffer}: the URI `{uri}` {why}; only data: URIs and relative paths inside the glTF file's folder are read (pass --allow-outside-paths to read it anyway)", .path.display())]
    OutsidePath {
        /// The file.
        path: PathBuf,
        /// Index of the buffer.
        buffer: usize,
        /// The URI as written (cut to 200 characters).
        uri: String,
        /// Why it is refused.
        why: &'static str,
    },
    /// The loaded mesh has a bad index, a non-finite position, or no triangles.
    #[error("{}{}: {problem}", .path.display(), .part)]
    Data {
        /// The file.
        path: PathBuf,
        /// Which part of the file (empty for OBJ; " mesh M primitive P" for glTF).
        part: String,
        /// The problem (shown in the message, so not also an error source).
        problem: MeshDataError,
    },
}

/// What a loader may read and how much: the budgets the scene crate's `Limits` passes down.
/// The default is the documented budget (`docs/scene-format.md`, "Ranges and budgets").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoadOptions {
    /// Most triangles of one mesh (an OBJ file, or one glTF primitive).
    pub max_triangles: u64,
    /// Most triangles of all instances of a glTF file together.
    pub max_total_triangles: u64,
    /// Most nodes of a glTF file.
    pub max_nodes: u64,
    /// Whether a glTF file may read buffers outside its own folder tree.
    pub allow_outside_paths: bool,
}

impl Default for LoadOptions {
    fn default() -> LoadOptions {
        LoadOptions {
            max_triangles: 1 << 22,
            max_total_triangles: 1 << 24,
            max_nodes: 1 << 16,
            allow_outside_paths: false,
        }
    }
}

/// `Ok` when `asked` is within `limit`, else the [`MeshError::OverBudget`] naming the budget.
fn within_budget(
    path: &Path,
    what: &'static str,
    name: &'static str,
    asked: u64,
    limit: u64,
) -> Result<(), MeshError> {
    if asked > limit {
        return Err(MeshError::OverBudget {
            path: path.to_owned(),
            what,
            name,
            asked,
            limit,
        });
    }
    Ok(())
}

fn line_suffix(line: Option<usize>) -> String {
    line.map(|l| format!(":{l}")).unwrap_or_default()
}

/// Loads every object of a Wavefront OBJ file into one mesh (see the module doc), within the
/// default budgets.
pub fn load_obj(path: &Path) -> Result<Mesh, MeshError> {
    load_obj_with(path, &LoadOptions::default())
}

/// [`load_obj`] within the budgets of `options`.
pub fn load_obj_with(path: &Path, options: &LoadOptions) -> Result<Mesh, MeshError> {
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.to_owned(),
        source,
    })?;
    load_obj_bytes_with(path, &bytes, options)
}

/// Loads OBJ data held in memory; `path` is only used to name the source in errors.
pub fn load_obj_bytes(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    load_obj_bytes_with(path, bytes, &LoadOptions::default())
}

/// OBJ text as `tobj` reads it: without a UTF-8 byte-order mark (tobj would read `\u{feff}v`
/// as an unknown keyword and drop the first vertex) and with classic-Mac CR-only line ends
/// turned into LF (tobj splits lines at LF only, so a CR-only file is one long line).
fn normalise_obj_text(bytes: &[u8]) -> std::borrow::Cow<'_, [u8]> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let lone_cr = |i: usize| bytes[i] == b'\r' && bytes.get(i + 1) != Some(&b'\n');
    if !(0..bytes.len()).any(lone_cr) {
        return std::borrow::Cow::Borrowed(bytes);
    }
    let mut out = bytes.to_vec();
    for (i, b) in out.iter_mut().enumerate() {
        if lone_cr(i) {
            *b = b'\n';
        }
    }
    std::borrow::Cow::Owned(out)
}

/// [`load_obj_bytes`] within the budgets of `options`.
pub fn load_obj_bytes_with(
    path: &Path,
    bytes: &[u8],
    options: &LoadOptions,
) -> Result<Mesh, MeshError> {
    let bytes = &normalise_obj_text(bytes)[..];
    let load_options = tobj::LoadOptions {
        single_index: false,
        triangulate: false,
        ignore_points: false,
        ignore_lines: false,
    };
    let mut reader = std::io::BufReader::new(bytes);
    let (models, _materials) =
        tobj::load_obj_buf(&mut reader, &load_options, |_| Ok(Default::default())).map_err(
            |source| {
                let (line, detail) = locate_obj_error(bytes, source);
                MeshError::Obj {
                    path: path.to_owned(),
                    line,
                    error: source,
                    detail,
                }
            },
        )?;
    // The triangles the faces fan into, counted before they are built.
    let triangles: u64 = models
        .iter()
        .map(|m| {
            let m = &m.mesh;
            if m.face_arities.is_empty() {
                (m.indices.len() / 3) as u64
            } else {
                m.face_arities
                    .iter()
                    .map(|&c| u64::from(c.saturating_sub(2)))
                    .sum()
            }
        })
        .sum();
    within_budget(
        path,
        "triangles in one mesh",
        "mesh-triangles",
        triangles,
        options.max_triangles,
    )?;
    let mut mesh = Mesh::default();
    for model in &models {
        let m = &model.mesh;
        let offset = mesh.positions.len() as u32;
        mesh.positions.extend(
            m.positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        if m.face_arities.is_empty() {
            // tobj leaves `face_arities` empty when every face is a triangle.
            mesh.triangles.extend(
                m.indices
                    .chunks_exact(3)
                    .map(|t| [t[0] + offset, t[1] + offset, t[2] + offset]),
            );
        } else {
            let mut start = 0usize;
            for (face, &count) in m.face_arities.iter().enumerate() {
                if count < 3 {
                    return Err(MeshError::FaceTooFewVertices {
                        path: path.to_owned(),
                        face,
                        count,
                    });
                }
                let corners = &m.indices[start..start + count as usize];
                for k in 1..corners.len() - 1 {
                    mesh.triangles.push([
                        corners[0] + offset,
                        corners[k] + offset,
                        corners[k + 1] + offset,
                    ]);
                }
                start += count as usize;
            }
        }
    }
    mesh.check()
        .and_then(|()| mesh.check_within(MAX_COORDINATE))
        .map_err(|problem| MeshError::Data {
            path: path.to_owned(),
            part: String::new(),
            problem,
        })?;
    Ok(mesh)
}

/// Finds the line behind a `tobj` error by re-reading the file (tobj reports no line).
fn locate_obj_error(bytes: &[u8], error: tobj::LoadError) -> (Option<usize>, String) {
    let text = String::from_utf8_lossy(bytes);
    let vertex_count = text
        .lines()
        .filter(|l| l.split_whitespace().next() == Some("v"))
        .count();
    let mut seen_vertices = 0usize;
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let keyword = words.next();
        let rest: Vec<&str> = words.collect();
        match (keyword, error) {
            (Some("v"), tobj::LoadError::PositionParseError) => {
                let ok = rest.len() >= 3 && rest[..3].iter().all(|w| w.parse::<f32>().is_ok());
                if !ok {
                    return (
                        Some(n + 1),
                        format!(" (a vertex needs three numbers: {line:?})"),
                    );
                }
            }
            (Some("f"), tobj::LoadError::FaceParseError) => {
                let bad = rest.iter().find(|w| {
                    w.split('/')
                        .next()
                        .is_none_or(|i| i.parse::<isize>().is_err())
                });
                if let Some(word) = bad {
                    return (Some(n + 1), format!(" (bad vertex index {word:?})"));
                }
            }
            (Some("f"), tobj::LoadError::FaceVertexOutOfBounds) => {
                for word in &rest {
                    let Some(Ok(i)) = word.split('/').next().map(str::parse::<isize>) else {
                        continue;
                    };
                    let valid = if i > 0 {
                        (i as usize) <= vertex_count
                    } else {
                        i < 0 && i.unsigned_abs() <= seen_vertices
                    };
                    if !valid {
                        return (
                            Some(n + 1),
                            format!(
                                " (vertex index {i}; the file has {vertex_count} vertices, and OBJ indices start at 1)"
                            ),
                        );
                    }
                }
            }
            _ => {}
        }
        if keyword == Some("v") {
            seen_vertices += 1;
        }
    }
    (None, String::new())
}

/// One triangle primitive of a glTF file, placed by its node.
#[derive(Clone, Debug)]
pub struct GltfMesh {
    /// The primitive's triangles in its mesh's own coordinates (not yet transformed).
    pub mesh: Mesh,
    /// `world_from_mesh`: the product of the node hierarchy's local transforms, root first.
    pub world_from_mesh: Mat4,
    /// The material's base colour factor (linear RGBA), `None` when the primitive has no
    /// material (glTF's default material is white, `[1, 1, 1, 1]`).
    pub base_color: Option<[f32; 4]>,
    /// Index of the node that instances the mesh.
    pub node: usize,
    /// The node's name, if any.
    pub node_name: Option<String>,
    /// Index of the mesh in the file.
    pub mesh_index: usize,
    /// The mesh's name, if any.
    pub mesh_name: Option<String>,
    /// Index of the primitive in the mesh.
    pub primitive: usize,
}

impl GltfMesh {
    /// The primitive's mesh in world coordinates ([`Mesh::transformed`] by `world_from_mesh`).
    pub fn world_mesh(&self) -> Mesh {
        self.mesh.transformed(&self.world_from_mesh)
    }
}

/// Loads every triangle primitive of every node of a glTF 2.0 (`.gltf`) or binary (`.glb`)
/// file, with its world transform and base colour (see the module doc), within the default
/// budgets.
pub fn load_gltf(path: &Path) -> Result<Vec<GltfMesh>, MeshError> {
    load_gltf_with(path, &LoadOptions::default())
}

/// [`load_gltf`] within the budgets and path rules of `options`.
pub fn load_gltf_with(path: &Path, options: &LoadOptions) -> Result<Vec<GltfMesh>, MeshError> {
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io {
        path: path.to_owned(),
        source,
    })?;
    load_gltf_bytes(path, &bytes, options)
}

/// [`load_gltf_with`] for file content held in memory. `path` names the file in errors, and
/// its folder is where relative buffer URIs are looked up.
pub fn load_gltf_bytes(
    path: &Path,
    bytes: &[u8],
    options: &LoadOptions,
) -> Result<Vec<GltfMesh>, MeshError> {
    let gltf = parse_gltf(path, bytes)?;
    let gltf_error = |source| MeshError::Gltf {
        path: path.to_owned(),
        source,
    };
    let node_count = gltf.document.nodes().len();
    within_budget(
        path,
        "glTF nodes",
        "nodes",
        node_count as u64,
        options.max_nodes,
    )?;
    let base = path.parent();
    check_buffer_uris(path, &gltf.document, options.allow_outside_paths)?;
    let buffers =
        gltf::import_buffers(&gltf.document, base, gltf.blob.clone()).map_err(gltf_error)?;
    let document = &gltf.document;

    let mut is_child = vec![false; document.nodes().len()];
    for node in document.nodes() {
        for child in node.children() {
            // glTF 2.0 §3.5.3: the node hierarchy is a forest, no node has two parents (nor
            // one parent twice). gltf-json does not check it, and a chain of nodes each
            // listing the next twice would instance the last 2^n times.
            if std::mem::replace(&mut is_child[child.index()], true) {
                return Err(MeshError::GltfInvalid {
                    path: path.to_owned(),
                    problem: format!(
                        "node {} is a child more than once (of node {} or another); glTF node hierarchies must be trees",
                        child.index(),
                        node.index()
                    ),
                });
            }
        }
    }
    let mut total_triangles = 0u64;
    let mut out = Vec::new();
    // Explicit stack instead of recursion: a (validated) glTF node graph is a forest, but a
    // deep one must not overflow the call stack.
    let mut stack: Vec<(gltf::Node, Mat4, usize)> = document
        .nodes()
        .filter(|n| !is_child[n.index()])
        .map(|n| (n, Mat4::IDENTITY, 0))
        .collect();
    stack.reverse();
    let node_count = document.nodes().len();
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > node_count {
            // A cycle would make the depth exceed the node count; gltf's validator does not
            // check for cycles.
            return Err(MeshError::GltfPrimitive {
                path: path.to_owned(),
                mesh: node.mesh().map(|m| m.index()).unwrap_or(0),
                primitive: 0,
                problem: format!(
                    "node {} is part of a cycle in the node hierarchy",
                    node.index()
                ),
            });
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if let Some(mesh) = node.mesh() {
            for primitive in mesh.primitives() {
                let triangles = read_primitive(
                    path,
                    &buffers,
                    &mesh,
                    &primitive,
                    options,
                    &mut total_triangles,
                )?;
                let problem = |problem: String| MeshError::GltfPrimitive {
                    path: path.to_owned(),
                    mesh: mesh.index(),
                    primitive: primitive.index(),
                    problem,
                };
                // The placed primitive must stay within the scene-scale range (f32 from here on).
                for p in &triangles.positions {
                    let w = world.transform_point3(*p);
                    if !(w.is_finite() && w.abs().max_element() <= MAX_COORDINATE as f32) {
                        return Err(problem(format!(
                            "node {} places a vertex at ({}, {}, {}), outside the scene-scale range ±{MAX_COORDINATE:e} (see docs/scene-format.md, \"Ranges and budgets\")",
                            node.index(),
                            w.x,
                            w.y,
                            w.z
                        )));
                    }
                }
                let material = primitive.material();
                let base_color = material
                    .index()
                    .map(|_| material.pbr_metallic_roughness().base_color_factor());
                if let Some(c) = base_color
                    && !c.iter().all(|v| (0.0..=1.0).contains(v))
                {
                    return Err(problem(format!(
                        "material {} has baseColorFactor {c:?}; glTF 2.0 requires every component within [0, 1]",
                        material.index().unwrap_or(0)
                    )));
                }
                out.push(GltfMesh {
                    mesh: triangles,
                    world_from_mesh: world,
                    base_color,
                    node: node.index(),
                    node_name: node.name().map(str::to_owned),
                    mesh_index: mesh.index(),
                    mesh_name: mesh.name().map(str::to_owned),
                    primitive: primitive.index(),
                });
            }
        }
        let children: Vec<_> = node.children().collect();
        for child in children.into_iter().rev() {
            stack.push((child, world, depth + 1));
        }
    }
    if out.is_empty() {
        return Err(MeshError::Data {
            path: path.to_owned(),
            part: " (no node instances a mesh)".to_owned(),
            problem: MeshDataError::Empty,
        });
    }
    Ok(out)
}

/// Parses a glTF or GLB document, refusing a GLB whose length header disagrees with the file.
pub fn parse_gltf(path: &Path, bytes: &[u8]) -> Result<gltf::Gltf, MeshError> {
    // gltf 1.4 subtracts the header size from the declared length without a check; a
    // truncated GLB must be refused here, before that arithmetic.
    if bytes.starts_with(b"glTF") {
        let declared = bytes
            .get(8..12)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as u64)
            .unwrap_or(0);
        if bytes.len() < 12 || declared < 12 || declared > bytes.len() as u64 {
            return Err(MeshError::GlbLength {
                path: path.to_owned(),
                declared,
                actual: bytes.len() as u64,
            });
        }
    }
    let gltf_error = |source| MeshError::Gltf {
        path: path.to_owned(),
        source,
    };
    // gltf-json 1.4.1's validator indexes `accessors` with a primitive's POSITION before it
    // checks the index (src/mesh.rs:151: index out of bounds), so a POSITION naming a missing
    // accessor panicked inside `Gltf::from_slice` (found by fuzzing, issue 12). Parse without
    // validation first and refuse that case, then validate; anything else the validator might
    // still panic on is contained here and reported as an invalid file.
    let unvalidated = gltf::Gltf::from_slice_without_validation(bytes).map_err(gltf_error)?;
    let accessors = unvalidated.document.as_json().accessors.len();
    for (m, mesh) in unvalidated.document.as_json().meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &primitive.attributes {
                if index.value() >= accessors {
                    return Err(MeshError::GltfPrimitive {
                        path: path.to_owned(),
                        mesh: m,
                        primitive: p,
                        problem: format!(
                            "attribute {semantic:?} names accessor {}, but the file has {accessors}",
                            index.value()
                        ),
                    });
                }
            }
        }
    }
    drop(unvalidated);
    match std::panic::catch_unwind(|| gltf::Gltf::from_slice(bytes)) {
        Ok(parsed) => parsed.map_err(gltf_error),
        Err(_) => Err(MeshError::GltfInvalid {
            path: path.to_owned(),
            problem: "the gltf crate's validator failed on it (a bug of gltf-json 1.4; see \
                      the README's known limitations)"
                .to_owned(),
        }),
    }
}

/// Refuses buffer URIs that read outside the glTF file's folder tree: absolute paths, any
/// scheme but `data:` (`file://` included), and relative paths whose `..` leave the folder
/// or that resolve (through a link) to a file outside it. Images are never read, so only
/// buffers are checked.
fn check_buffer_uris(
    path: &Path,
    document: &gltf::Document,
    allow_outside: bool,
) -> Result<(), MeshError> {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    for buffer in document.buffers() {
        let gltf::buffer::Source::Uri(uri) = buffer.source() else {
            continue;
        };
        if uri.starts_with("data:") {
            continue;
        }
        let refuse = |why: &'static str| MeshError::OutsidePath {
            path: path.to_owned(),
            buffer: buffer.index(),
            uri: uri.chars().take(200).collect(),
            why,
        };
        // gltf unwraps its own percent-decoding (Scheme::parse): a URI that does not decode
        // to UTF-8 must be refused here, whatever the path rules.
        if percent_decode(uri).is_none() {
            return Err(MeshError::GltfInvalid {
                path: path.to_owned(),
                problem: format!(
                    "buffer {}: the URI `{}` is not valid percent-encoded UTF-8",
                    buffer.index(),
                    uri.chars().take(200).collect::<String>()
                ),
            });
        }
        if allow_outside {
            continue;
        }
        // A scheme is letters, digits, + - . before the first ':' (RFC 3986 §3.1).
        if let Some((scheme, _)) = uri.split_once(':')
            && !scheme.is_empty()
            && scheme
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
        {
            return Err(refuse("has a scheme other than data:"));
        }
        let decoded =
            percent_decode(uri).ok_or_else(|| refuse("is not valid percent-encoded UTF-8"))?;
        let relative = Path::new(&decoded);
        if relative.has_root() || decoded.starts_with('\\') || decoded.contains(':') {
            return Err(refuse("is an absolute path"));
        }
        let mut depth = 0i64;
        for c in relative.components() {
            match c {
                std::path::Component::ParentDir => depth -= 1,
                std::path::Component::Normal(_) => depth += 1,
                _ => {}
            }
            if depth < 0 {
                return Err(refuse("leaves the glTF file's folder"));
            }
        }
        // A link inside the folder may still point outside it.
        if let (Ok(target), Ok(root)) =
            (folder.join(relative).canonicalize(), folder.canonicalize())
            && !target.starts_with(&root)
        {
            return Err(refuse("resolves to a file outside the glTF file's folder"));
        }
    }
    Ok(())
}

/// Decodes `%XX` escapes of a URI path (as the glTF loader does before it opens the file).
fn percent_decode(uri: &str) -> Option<String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = std::str::from_utf8(b.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn read_primitive(
    path: &Path,
    buffers: &[gltf::buffer::Data],
    mesh: &gltf::Mesh,
    primitive: &gltf::Primitive,
    options: &LoadOptions,
    total_triangles: &mut u64,
) -> Result<Mesh, MeshError> {
    let problem = |problem: String| MeshError::GltfPrimitive {
        path: path.to_owned(),
        mesh: mesh.index(),
        primitive: primitive.index(),
        problem,
    };
    // The gltf crate's readers assume the accessor types the specification requires and panic
    // (`unreachable!`, gltf 1.4.1 src/mesh/mod.rs) or slice out of bounds otherwise; check
    // type, shape and extent first.
    use gltf::accessor::{DataType, Dimensions};
    let position_accessor = primitive
        .get(&gltf::Semantic::Positions)
        .ok_or_else(|| problem("no POSITION attribute".to_owned()))?;
    check_accessor(
        &position_accessor,
        buffers,
        "POSITION",
        &[DataType::F32],
        Dimensions::Vec3,
    )
    .map_err(problem)?;
    if let Some(indices) = primitive.indices() {
        check_accessor(
            &indices,
            buffers,
            "indices",
            &[DataType::U8, DataType::U16, DataType::U32],
            Dimensions::Scalar,
        )
        .map_err(problem)?;
    }
    let corners = primitive
        .indices()
        .map_or(position_accessor.count(), |a| a.count()) as u64;
    let triangles = match primitive.mode() {
        gltf::mesh::Mode::Triangles => corners / 3,
        _ => corners.saturating_sub(2),
    };
    within_budget(
        path,
        "triangles in one glTF primitive",
        "mesh-triangles",
        triangles,
        options.max_triangles,
    )?;
    // Every instance of a mesh is read again: the file's total, before it is read.
    *total_triangles += triangles;
    within_budget(
        path,
        "triangles in the glTF file's instances",
        "scene-triangles",
        *total_triangles,
        options.max_total_triangles,
    )?;
    let reader = primitive.reader(|buffer| buffers.get(buffer.index()).map(|d| &d.0[..]));
    let positions: Vec<Vec3> = reader
        .read_positions()
        .ok_or_else(|| problem("no POSITION attribute".to_owned()))?
        .map(Vec3::from)
        .collect();
    let n = positions.len() as u32;
    let indices: Vec<u32> = match reader.read_indices() {
        Some(indices) => indices.into_u32().collect(),
        None => (0..n).collect(),
    };
    use gltf::mesh::Mode;
    let triangles: Vec<[u32; 3]> = match primitive.mode() {
        Mode::Triangles => {
            if !indices.len().is_multiple_of(3) {
                return Err(problem(format!(
                    "TRIANGLES with {} indices, not a multiple of 3",
                    indices.len()
                )));
            }
            indices
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect()
        }
        // glTF 2.0 spec §3.7.2.1: strip triangle i is (i, i+1, i+2) for even i and
        // (i+1, i, i+2) for odd i, so that all keep one winding.
        Mode::TriangleStrip => (0..indices.len().saturating_sub(2))
            .map(|i| {
                if i % 2 == 0 {
                    [indices[i], indices[i + 1], indices[i + 2]]
                } else {
                    [indices[i + 1], indices[i], indices[i + 2]]
                }
            })
            .collect(),
        // Fan triangle i is (i+1, i+2, 0).
        Mode::TriangleFan => (0..indices.len().saturating_sub(2))
            .map(|i| [indices[i + 1], indices[i + 2], indices[0]])
            .collect(),
        other => {
            return Err(problem(format!(
                "mode {other:?} holds no triangles (only TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN cast shadows)"
            )));
        }
    };
    let out = Mesh {
        positions,
        triangles,
    };
    out.check().map_err(|problem| MeshError::Data {
        path: path.to_owned(),
        part: format!(" mesh {} primitive {}", mesh.index(), primitive.index()),
        problem,
    })?;
    Ok(out)
}

/// Checks that an accessor has one of the component types and the shape the specification
/// requires for its use, that it is not sparse, and that its elements lie inside its buffer
/// view and buffer, so that the gltf crate's reader neither panics nor reads out of bounds.
fn check_accessor(
    accessor: &gltf::Accessor,
    buffers: &[gltf::buffer::Data],
    role: &str,
    types: &[gltf::accessor::DataType],
    shape: gltf::accessor::Dimensions,
) -> Result<(), String> {
    let at = format!("{role} accessor {}", accessor.index());
    if !types.contains(&accessor.data_type()) || accessor.dimensions() != shape {
        return Err(format!(
            "{at} is {:?} {:?}; {role} must be {shape:?} of {types:?}",
            accessor.dimensions(),
            accessor.data_type()
        ));
    }
    if accessor.sparse().is_some() {
        return Err(format!("{at} is sparse, which is not supported for {role}"));
    }
    let Some(view) = accessor.view() else {
        return Err(format!("{at} has no buffer view"));
    };
    let element = accessor.size() as u64;
    let stride = view.stride().map_or(element, |s| s as u64);
    if stride < element {
        // gltf's reader asserts stride >= size (a panic in release too, in from_slice).
        return Err(format!(
            "{at}: buffer view {} has a byteStride of {stride}, shorter than the {element}-byte element",
            view.index()
        ));
    }
    let count = accessor.count() as u64;
    if count == 0 {
        // gltf's reader computes count - 1.
        return Err(format!("{at} has no elements"));
    }
    let reach = stride
        .checked_mul(count - 1)
        .and_then(|r| r.checked_add(accessor.offset() as u64))
        .and_then(|r| r.checked_add(element))
        .unwrap_or(u64::MAX);
    if reach > view.length() as u64 {
        return Err(format!(
            "{at}: {count} elements reach byte {reach} of buffer view {}, which has {} bytes",
            view.index(),
            view.length()
        ));
    }
    let buffer_len = buffers
        .get(view.buffer().index())
        .map_or(0, |d| d.0.len() as u64);
    if (view.offset() as u64).saturating_add(view.length() as u64) > buffer_len {
        return Err(format!(
            "buffer view {} ends at byte {} of buffer {}, which has {buffer_len} bytes",
            view.index(),
            view.offset() + view.length(),
            view.buffer().index()
        ));
    }
    Ok(())
}
