//! OBJ and glTF loading: a valid glTF node hierarchy, and malformed files that must give a
//! clear error naming the file and the problem, never a panic.

use std::path::{Path, PathBuf};

use geometry::{
    LoadOptions, MeshDataError, MeshError, load_gltf, load_gltf_with, load_obj, load_obj_with,
};
use glam::{Mat4, Vec3};

/// A file in a per-process temporary folder.
fn temp_file(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("crepuscular-geometry-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

/// Asserts the error's message names the file and contains `what`.
fn assert_names(err: &MeshError, path: &Path, what: &str) {
    let msg = err.to_string();
    let file = path.file_name().unwrap().to_str().unwrap();
    assert!(msg.contains(file), "{msg:?} should name {file}");
    assert!(msg.contains(what), "{msg:?} should mention {what:?}");
}

#[test]
fn malformed_obj_files_give_clear_errors() {
    let cases: &[(&str, &str, &str)] = &[
        // (file name, contents, expected words in the message)
        (
            "truncated.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1",
            ":3: OBJ position parse error",
        ),
        (
            "out-of-range.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
            ":4: OBJ face vertex index out of bounds",
        ),
        (
            "zero-index.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
            "OBJ indices start at 1",
        ),
        (
            "nan.obj",
            "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            "vertex 0 has a non-finite position",
        ),
        ("empty.obj", "# nothing here\n", "no triangles"),
        (
            "only-vertices.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\n",
            "no triangles",
        ),
        (
            "two-index-face.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
            "face 0 has 2 vertex index(es)",
        ),
        (
            "bad-token.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n",
            ":4: OBJ face parse error",
        ),
    ];
    for &(name, text, what) in cases {
        let path = temp_file(name, text.as_bytes());
        let err = load_obj(&path).expect_err(name);
        assert_names(&err, &path, what);
    }
    let missing = std::env::temp_dir().join("crepuscular-no-such-file.obj");
    let err = load_obj(&missing).unwrap_err();
    assert!(matches!(err, MeshError::Io { .. }));
    assert_names(&err, &missing, "cannot read");

    // Polygons are fanned, and the file's vertices are kept as they are (no welding).
    let path = temp_file(
        "quad.obj",
        b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 0\nf 1 2 3 4\nf 5 2 1\n",
    );
    let mesh = load_obj(&path).unwrap();
    assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3], [4, 1, 0]]);
    assert_eq!(mesh.positions.len(), 5);
}

/// A binary glTF from a JSON chunk and a BIN chunk.
fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut j = json.as_bytes().to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + 8 + b.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes()); // "JSON"
    out.extend_from_slice(&j);
    out.extend_from_slice(&(b.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x004E_4942u32.to_le_bytes()); // "BIN\0"
    out.extend_from_slice(&b);
    out
}

/// Positions then u32 indices, and the JSON describing them; `mode` 4 = TRIANGLES.
fn triangle_file(positions: &[[f32; 3]], indices: &[u32], mode: u32, nodes: &str) -> Vec<u8> {
    triangle_file_edited(positions, indices, mode, nodes, |j| j)
}

/// [`triangle_file`] with its JSON passed through `edit` first.
fn triangle_file_edited(
    positions: &[[f32; 3]],
    indices: &[u32],
    mode: u32,
    nodes: &str,
    edit: impl Fn(String) -> String,
) -> Vec<u8> {
    let mut bin = Vec::new();
    for p in positions {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    let pos_len = bin.len();
    for i in indices {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let json = format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "scene": 0,
  "scenes": [{{"nodes": [0, 2]}}],
  {nodes},
  "meshes": [{{"name": "tri", "primitives": [
      {{"attributes": {{"POSITION": 0}}, "indices": 1, "mode": {mode}, "material": 0}},
      {{"attributes": {{"POSITION": 0}}, "indices": 1, "mode": {mode}}}
  ]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorFactor": [0.5, 0.25, 1.0, 1.0]}}}}],
  "buffers": [{{"byteLength": {total}}}],
  "bufferViews": [
      {{"buffer": 0, "byteOffset": 0, "byteLength": {pos_len}}},
      {{"buffer": 0, "byteOffset": {pos_len}, "byteLength": {idx_len}}}
  ],
  "accessors": [
      {{"bufferView": 0, "componentType": 5126, "count": {np}, "type": "VEC3",
        "min": [0, 0, 0], "max": [1, 1, 1]}},
      {{"bufferView": 1, "componentType": 5125, "count": {ni}, "type": "SCALAR"}}
  ]
}}"#,
        total = bin.len(),
        idx_len = bin.len() - pos_len,
        np = positions.len(),
        ni = indices.len(),
    );
    glb(&edit(json), &bin)
}

const HIERARCHY: &str = r#""nodes": [
      {"name": "parent", "translation": [1, 0, 0], "children": [1]},
      {"name": "child", "scale": [2, 2, 2], "mesh": 0},
      {"name": "plain", "mesh": 0}
  ]"#;

const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

#[test]
fn gltf_meshes_come_with_their_node_transforms_and_colours() {
    let path = temp_file(
        "hierarchy.glb",
        &triangle_file(&TRIANGLE, &[0, 1, 2], 4, HIERARCHY),
    );
    let meshes = load_gltf(&path).unwrap();
    // Two nodes instance the mesh, which has two primitives.
    assert_eq!(meshes.len(), 4);
    let child: Vec<_> = meshes.iter().filter(|m| m.node == 1).collect();
    assert_eq!(child.len(), 2);
    let expected = Mat4::from_translation(Vec3::X) * Mat4::from_scale(Vec3::splat(2.0));
    for m in &child {
        assert!(m.world_from_mesh.abs_diff_eq(expected, 1e-6)); // exact in f32 here
        assert_eq!(m.node_name.as_deref(), Some("child"));
        assert_eq!(m.mesh_name.as_deref(), Some("tri"));
        assert_eq!(m.mesh.triangles, vec![[0, 1, 2]]);
        assert_eq!(m.world_mesh().positions[2], Vec3::new(1.0, 2.0, 0.0));
    }
    assert_eq!(child[0].base_color, Some([0.5, 0.25, 1.0, 1.0]));
    assert_eq!(child[1].base_color, None);
    let plain = meshes.iter().find(|m| m.node == 2).unwrap();
    assert_eq!(plain.world_from_mesh, Mat4::IDENTITY);

    // Strips and fans become triangles with one winding.
    let quad = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    let strip = temp_file(
        "strip.glb",
        &triangle_file(&quad, &[0, 1, 2, 3], 5, HIERARCHY),
    );
    let m = &load_gltf(&strip).unwrap()[0].mesh;
    assert_eq!(m.triangles, vec![[0, 1, 2], [2, 1, 3]]);
    for t in 0..2 {
        assert!(m.triangle_normal_f64(t).z > 0.0);
    }
}

#[test]
fn malformed_gltf_files_give_clear_errors() {
    let good = triangle_file(&TRIANGLE, &[0, 1, 2], 4, HIERARCHY);

    let path = temp_file("truncated.glb", &good[..good.len() / 2]);
    let err = load_gltf(&path).unwrap_err();
    assert!(matches!(err, MeshError::GlbLength { .. }), "{err}");
    assert_names(&err, &path, "truncated");

    let path = temp_file("tiny.glb", b"glTF\x02\0\0\0\x04\0\0\0");
    assert_names(
        &load_gltf(&path).unwrap_err(),
        &path,
        "GLB header says 4 bytes",
    );

    let text = r#"{"asset": {"version": "2.0"}, "nodes": [{"mesh": 0}], "meshes": [{"primi"#;
    let path = temp_file("truncated.gltf", text.as_bytes());
    let err = load_gltf(&path).unwrap_err();
    assert!(matches!(err, MeshError::Gltf { .. }), "{err}");
    assert_names(&err, &path, "glTF");

    let path = temp_file(
        "out-of-range.glb",
        &triangle_file(&TRIANGLE, &[0, 1, 5], 4, HIERARCHY),
    );
    let err = load_gltf(&path).unwrap_err();
    assert!(matches!(
        err,
        MeshError::Data {
            problem: MeshDataError::IndexOutOfRange { index: 5, .. },
            ..
        }
    ));
    assert_names(
        &err,
        &path,
        "mesh 0 primitive 0: triangle 0 refers to vertex 5",
    );

    let nan = [[f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
    let path = temp_file("nan.glb", &triangle_file(&nan, &[0, 1, 2], 4, HIERARCHY));
    assert_names(
        &load_gltf(&path).unwrap_err(),
        &path,
        "vertex 0 has a non-finite position",
    );

    let path = temp_file(
        "two-index.glb",
        &triangle_file(&TRIANGLE, &[0, 1, 2, 0, 1], 4, HIERARCHY),
    );
    assert_names(&load_gltf(&path).unwrap_err(), &path, "not a multiple of 3");

    let path = temp_file(
        "lines.glb",
        &triangle_file(&TRIANGLE, &[0, 1, 1, 2], 1, HIERARCHY),
    );
    assert_names(&load_gltf(&path).unwrap_err(), &path, "holds no triangles");

    let no_nodes = r#""nodes": []"#;
    let path = temp_file(
        "no-nodes.glb",
        &triangle_file(&TRIANGLE, &[0, 1, 2], 4, no_nodes),
    );
    // The scene refers to nodes that do not exist: the validator says so; either way an error.
    assert_names(&load_gltf(&path).unwrap_err(), &path, "");

    let empty = r#""nodes": [{"name": "parent"}, {"name": "a"}, {"name": "b"}]"#;
    let path = temp_file("empty.glb", &triangle_file(&TRIANGLE, &[0, 1, 2], 4, empty));
    assert_names(
        &load_gltf(&path).unwrap_err(),
        &path,
        "no node instances a mesh",
    );

    let missing = std::env::temp_dir().join("crepuscular-no-such-file.glb");
    assert!(matches!(
        load_gltf(&missing).unwrap_err(),
        MeshError::Io { .. }
    ));
}

// ---- issue 12: inputs that used to panic, allocate without bound or load wrongly ----------

/// P3: a float VEC3 accessor as indices reached `unreachable!()` inside gltf 1.4.1
/// (src/mesh/mod.rs:396). It is refused before the reader runs, naming the accessor.
#[test]
fn float_index_accessor_is_an_error_not_a_panic() {
    let bytes = triangle_file_edited(&TRIANGLE, &[0, 1, 2], 4, HIERARCHY, |j| {
        j.replace(
            r#""componentType": 5125, "count": 3, "type": "SCALAR""#,
            r#""componentType": 5126, "count": 1, "type": "VEC3""#,
        )
    });
    let path = temp_file("float-indices.glb", &bytes);
    let err = load_gltf(&path).unwrap_err();
    assert_names(&err, &path, "indices accessor 1 is Vec3 F32");
    // A POSITION accessor of the wrong type too.
    let bytes = triangle_file_edited(&TRIANGLE, &[0, 1, 2], 4, HIERARCHY, |j| {
        j.replace(
            r#""componentType": 5126, "count": 3, "type": "VEC3""#,
            r#""componentType": 5125, "count": 3, "type": "VEC3""#,
        )
    });
    let path = temp_file("int-positions.glb", &bytes);
    assert_names(&load_gltf(&path).unwrap_err(), &path, "POSITION accessor 0");
    // And an accessor that claims more elements than its buffer view holds.
    let bytes = triangle_file_edited(&TRIANGLE, &[0, 1, 2], 4, HIERARCHY, |j| {
        j.replace(
            r#""count": 3, "type": "SCALAR""#,
            r#""count": 300, "type": "SCALAR""#,
        )
    });
    let path = temp_file("long-accessor.glb", &bytes);
    assert_names(
        &load_gltf(&path).unwrap_err(),
        &path,
        "300 elements reach byte",
    );
}

/// P2: a vertex at 1e30 (OBJ) or a node placing one at 1e25 (glTF) reached the f32 BVH and
/// panicked inside obvhs; both are refused at load with the scene-scale range.
#[test]
fn coordinates_beyond_the_scene_scale_range_are_refused() {
    let path = temp_file("far.obj", b"v 0 0 0\nv 1 0 0\nv 0 1e30 0\nf 1 2 3\n");
    let err = load_obj(&path).unwrap_err();
    assert_names(&err, &path, "vertex 2");
    assert!(err.to_string().contains("scene-scale range"), "{err}");
    // Just inside the range loads.
    let path = temp_file("near.obj", b"v 0 0 0\nv 1 0 0\nv 0 1e6 0\nf 1 2 3\n");
    assert!(load_obj(&path).is_ok());

    let far_node = r#""nodes": [{"translation": [0, 1e25, 0], "mesh": 0}]"#;
    let bytes = triangle_file_edited(&TRIANGLE, &[0, 1, 2], 4, far_node, |j| {
        j.replace(r#"[0, 2]}]"#, r#"[0]}]"#)
    });
    let path = temp_file("far-node.glb", &bytes);
    let err = load_gltf(&path).unwrap_err();
    assert_names(&err, &path, "node 0 places a vertex");
    assert!(err.to_string().contains("scene-scale range"), "{err}");
}

/// A base colour outside [0, 1] was accepted and drove the GPU to negative radiance.
#[test]
fn base_colour_outside_the_unit_range_is_refused() {
    let bytes = triangle_file_edited(&TRIANGLE, &[0, 1, 2], 4, HIERARCHY, |j| {
        j.replace("[0.5, 0.25, 1.0, 1.0]", "[0.5, -0.25, 3.0, 1.0]")
    });
    let path = temp_file("colour.glb", &bytes);
    assert_names(&load_gltf(&path).unwrap_err(), &path, "baseColorFactor");
}

/// A UTF-8 byte-order mark used to drop the first vertex; CR-only line ends gave a
/// misleading "color parse error". Both now load as the plain file does.
#[test]
fn obj_with_a_byte_order_mark_or_cr_line_ends_loads_whole() {
    let plain = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    let expected = load_obj(&temp_file("plain.obj", plain)).unwrap();
    assert_eq!(expected.positions.len(), 4);
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend_from_slice(plain);
    assert_eq!(load_obj(&temp_file("bom.obj", &bom)).unwrap(), expected);
    let cr: Vec<u8> = plain
        .iter()
        .map(|&b| if b == b'\n' { b'\r' } else { b })
        .collect();
    assert_eq!(load_obj(&temp_file("cr.obj", &cr)).unwrap(), expected);
    let crlf = String::from_utf8(plain.to_vec())
        .unwrap()
        .replace('\n', "\r\n");
    assert_eq!(
        load_obj(&temp_file("crlf.obj", crlf.as_bytes())).unwrap(),
        expected
    );
}

/// The mesh-triangles and nodes budgets: exactly at the budget loads, one over is an error
/// naming the flag that raises it (and fails before the triangles are built).
#[test]
fn triangle_and_node_budgets_just_under_and_just_over() {
    let quad = temp_file(
        "quad.obj",
        b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n",
    );
    let at = |n: u64| LoadOptions {
        max_triangles: n,
        ..LoadOptions::default()
    };
    assert_eq!(load_obj_with(&quad, &at(2)).unwrap().triangles.len(), 2);
    let err = load_obj_with(&quad, &at(1)).unwrap_err();
    assert_names(&err, &quad, "--limit mesh-triangles=2");

    let file = temp_file(
        "budget.glb",
        &triangle_file(&TRIANGLE, &[0, 1, 2], 4, HIERARCHY),
    );
    assert!(load_gltf_with(&file, &at(1)).is_ok());
    let bytes = triangle_file(&TRIANGLE, &[0, 1, 2, 0, 2, 1], 4, HIERARCHY);
    let two = temp_file("budget2.glb", &bytes);
    assert_names(
        &load_gltf_with(&two, &at(1)).unwrap_err(),
        &two,
        "--limit mesh-triangles=2",
    );
    let nodes = |n: u64| LoadOptions {
        max_nodes: n,
        ..LoadOptions::default()
    };
    assert!(load_gltf_with(&file, &nodes(3)).is_ok());
    assert_names(
        &load_gltf_with(&file, &nodes(2)).unwrap_err(),
        &file,
        "--limit nodes=3",
    );
}

/// glTF buffer URIs are read only inside the file's own folder tree, unless allowed.
#[test]
fn gltf_buffer_uris_outside_the_folder_are_refused() {
    let dir = std::env::temp_dir().join(format!("crepuscular-uris-{}", std::process::id()));
    let inner = dir.join("scene");
    std::fs::create_dir_all(inner.join("sub")).unwrap();
    let mut bin = Vec::new();
    for p in TRIANGLE {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    std::fs::write(inner.join("tri.bin"), &bin).unwrap();
    std::fs::write(inner.join("sub").join("tri.bin"), &bin).unwrap();
    std::fs::write(dir.join("outside.bin"), &bin).unwrap();
    let write = |name: &str, uri: &str| {
        let json = format!(
            r#"{{"asset": {{"version": "2.0"}}, "nodes": [{{"mesh": 0}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0}}}}]}}],
  "buffers": [{{"byteLength": 36, "uri": "{uri}"}}],
  "bufferViews": [{{"buffer": 0, "byteLength": 36}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
    "min": [0, 0, 0], "max": [1, 1, 0]}}]}}"#
        );
        let path = inner.join(name);
        std::fs::write(&path, json).unwrap();
        path
    };
    // Inside the folder: read.
    for (name, uri) in [
        ("a.gltf", "tri.bin"),
        ("b.gltf", "sub/tri.bin"),
        ("c.gltf", "sub/../tri.bin"),
    ] {
        let path = write(name, uri);
        assert_eq!(load_gltf(&path).unwrap().len(), 1, "{uri}");
    }
    let outside = dir.join("outside.bin");
    let refused = [
        (
            "up.gltf",
            "../outside.bin".to_string(),
            "leaves the glTF file's folder",
        ),
        ("deep.gltf", "sub/../../outside.bin".to_string(), "leaves"),
        ("pct.gltf", "%2e%2e/outside.bin".to_string(), "leaves"),
        ("abs.gltf", outside.display().to_string(), "absolute path"),
        (
            "file.gltf",
            format!("file://{}", outside.display()),
            "scheme",
        ),
        (
            "passwd.gltf",
            "../../../../etc/passwd".to_string(),
            "leaves",
        ),
        ("proc.gltf", "/proc/self/environ".to_string(), "absolute"),
    ];
    for (name, uri, why) in &refused {
        let path = write(name, uri);
        let err = load_gltf(&path).unwrap_err();
        assert!(matches!(err, MeshError::OutsidePath { .. }), "{uri}: {err}");
        assert_names(&err, &path, why);
        assert!(err.to_string().contains("--allow-outside-paths"), "{err}");
    }
    // With the flag, the file outside is read.
    let allowed = LoadOptions {
        allow_outside_paths: true,
        ..LoadOptions::default()
    };
    assert_eq!(
        load_gltf_with(&write("up.gltf", "../outside.bin"), &allowed)
            .unwrap()
            .len(),
        1
    );
}

/// Found by fuzzing (fuzz/regressions/gltf/crash-a7de…): a POSITION naming an accessor that
/// does not exist panicked inside gltf-json 1.4.1's validator (src/mesh.rs:151). It is refused
/// before validation, naming the mesh, the primitive and the accessor.
#[test]
fn a_position_naming_a_missing_accessor_is_an_error_not_a_panic() {
    let bytes = triangle_file_edited(&TRIANGLE, &[0, 1, 2], 4, HIERARCHY, |j| {
        j.replace(
            r#"{"POSITION": 0}, "indices": 1, "mode": 4, "material": 0"#,
            r#"{"POSITION": 7}, "indices": 1, "mode": 4, "material": 0"#,
        )
    });
    let path = temp_file("missing-accessor.glb", &bytes);
    let err = load_gltf(&path).unwrap_err();
    assert_names(&err, &path, "mesh 0 primitive 0: attribute");
    assert!(
        err.to_string()
            .contains("names accessor 7, but the file has 2"),
        "{err}"
    );
}

/// From review: a byteStride shorter than the element, an accessor of no elements, a node
/// listed as a child twice (2^n instances from a chain) and a file whose instances add up past
/// the scene budget are all refused before the gltf crate reads anything.
#[test]
fn strides_empty_accessors_shared_nodes_and_instance_totals_are_refused() {
    let bytes = triangle_file_edited(&TRIANGLE, &[0, 1, 2], 4, HIERARCHY, |j| {
        j.replace(
            r#"{"buffer": 0, "byteOffset": 0, "byteLength": 36}"#,
            r#"{"buffer": 0, "byteOffset": 0, "byteLength": 36, "byteStride": 4}"#,
        )
    });
    let path = temp_file("stride.glb", &bytes);
    assert_names(&load_gltf(&path).unwrap_err(), &path, "byteStride of 4");

    let bytes = triangle_file_edited(&TRIANGLE, &[0, 1, 2], 4, HIERARCHY, |j| {
        j.replace(
            r#""count": 3, "type": "SCALAR""#,
            r#""count": 0, "type": "SCALAR""#,
        )
    });
    let path = temp_file("empty.glb", &bytes);
    assert_names(&load_gltf(&path).unwrap_err(), &path, "has no elements");

    let chain: Vec<String> = (0..30)
        .map(|i| {
            if i < 29 {
                format!(r#"{{"children": [{}, {}]}}"#, i + 1, i + 1)
            } else {
                r#"{"mesh": 0}"#.to_string()
            }
        })
        .collect();
    let nodes = format!(r#""nodes": [{}]"#, chain.join(", "));
    let bytes = triangle_file_edited(&TRIANGLE, &[0, 1, 2], 4, &nodes, |j| {
        j.replace("[0, 2]}]", "[0]}]")
    });
    let path = temp_file("dag.glb", &bytes);
    assert_names(
        &load_gltf(&path).unwrap_err(),
        &path,
        "node 1 is a child more than once",
    );

    // Two instances (child, plain) of a two-primitive mesh of one triangle each: 4 in all.
    let path = temp_file(
        "instances.glb",
        &triangle_file(&TRIANGLE, &[0, 1, 2], 4, HIERARCHY),
    );
    let total = |n: u64| LoadOptions {
        max_total_triangles: n,
        ..LoadOptions::default()
    };
    assert!(
        load_gltf_with(&path, &total(4)).is_ok(),
        "2 instances x 2 primitives"
    );
    assert_names(
        &load_gltf_with(&path, &total(3)).unwrap_err(),
        &path,
        "--limit scene-triangles=4",
    );
}

/// A URI that is not valid percent-encoded UTF-8 made gltf unwrap inside `import_buffers`,
/// with `--allow-outside-paths` too.
#[test]
fn a_bad_percent_escape_is_refused_even_when_outside_paths_are_allowed() {
    let json = r#"{"asset": {"version": "2.0"}, "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "buffers": [{"byteLength": 36, "uri": "%ff.bin"}],
  "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
    "min": [0, 0, 0], "max": [1, 1, 0]}]}"#;
    let path = temp_file("escape.gltf", json.as_bytes());
    let allowed = LoadOptions {
        allow_outside_paths: true,
        ..LoadOptions::default()
    };
    for options in [LoadOptions::default(), allowed] {
        assert_names(
            &load_gltf_with(&path, &options).unwrap_err(),
            &path,
            "not valid percent-encoded UTF-8",
        );
    }
}
