//! `crepuscular mesh-info` on the shipped assets, with and without a light, and on bad input.

use std::path::PathBuf;
use std::process::Command;

fn asset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name)
}

fn mesh_info(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_crepuscular"))
        .arg("mesh-info")
        .args(args)
        .output()
        .unwrap()
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = mesh_info(args);
    assert!(
        out.status.success(),
        "mesh-info {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn assets_report_their_stated_topology() {
    // (file, vertices, triangles, components, boundary edges, genus of every component, closed)
    type Case = (&'static str, u64, u64, usize, u64, Option<u64>, bool);
    let cases: [Case; 3] = [
        ("bunny.obj", 1839, 3674, 1, 0, Some(0), true),
        ("nut.obj", 523, 1046, 1, 0, Some(1), true),
        ("ant.obj", 486, 912, 15, 0, Some(0), true),
    ];
    for (name, v, t, components, boundary, genus, closed) in cases {
        let path = asset(name);
        let r = json(&[path.to_str().unwrap(), "--json"]);
        assert_eq!(r["vertices"], v, "{name}");
        assert_eq!(r["triangles"], t, "{name}");
        assert_eq!(r["components"], components as u64, "{name}");
        assert_eq!(r["boundary_edges"], boundary, "{name}");
        assert_eq!(r["non_manifold_edges"], 0, "{name}");
        let g = r["genus"].as_array().unwrap();
        assert_eq!(g.len(), components, "{name}");
        assert!(g.iter().all(|x| x.as_u64() == genus), "{name}: {g:?}");
        assert_eq!(r["closed"], closed, "{name}");
        assert!(
            r.get("silhouette_edges").is_none(),
            "no light, no silhouette"
        );
    }
    let path = asset("teapot-open.obj");
    let r = json(&[path.to_str().unwrap(), "--json"]);
    assert_eq!(r["boundary_edges"], 96);
    assert_eq!(r["closed"], false);
    assert_eq!(r["non_manifold_edges"], 0);
}

#[test]
fn light_adds_silhouette_loops_and_planes() {
    for name in ["bunny.obj", "nut.obj", "ant.obj", "teapot-open.obj"] {
        let path = asset(name);
        let r = json(&[path.to_str().unwrap(), "--light", "-30,40,25", "--json"]);
        let edges = r["silhouette_edges"].as_u64().unwrap();
        let loops = r["loops"].as_u64().unwrap();
        assert!(
            edges >= 3 && loops >= 1,
            "{name}: {edges} edges, {loops} loops"
        );
        assert!(loops <= edges);
        assert_eq!(r["shadow_planes"], edges, "{name}: one plane per edge");
        // Loops close on closed meshes, and also on open ones (boundary of the lit region).
        assert_eq!(r["open_loops"], 0, "{name}");
    }
    // The text form says the same.
    let path = asset("bunny.obj");
    let out = mesh_info(&[path.to_str().unwrap(), "--light", "3,2,-1"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for line in [
        "vertices:              1839",
        "closed:                yes",
        "silhouette edges:",
        "shadow planes:",
    ] {
        assert!(text.contains(line), "{text}\nshould contain {line:?}");
    }
}

#[test]
fn weld_is_explicit() {
    // A tetrahedron whose faces each have their own three vertices: 12 vertices, 4 components
    // and 12 boundary edges as stored; one closed genus-0 component once welded.
    let p = ["0 0 0", "1 0 0", "0 1 0", "0 0 1"];
    let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let mut obj = String::new();
    for f in faces {
        for i in f {
            obj += &format!("v {}\n", p[i]);
        }
    }
    for k in 0..4 {
        obj += &format!("f {} {} {}\n", 3 * k + 1, 3 * k + 2, 3 * k + 3);
    }
    let dir = std::env::temp_dir().join(format!("crepuscular-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("split-tetrahedron.obj");
    std::fs::write(&path, obj).unwrap();
    let r = json(&[path.to_str().unwrap(), "--json"]);
    assert_eq!(
        (r["vertices"].as_u64(), r["components"].as_u64()),
        (Some(12), Some(4))
    );
    assert_eq!(r["boundary_edges"], 12);
    assert_eq!(r["closed"], false);
    let r = json(&[path.to_str().unwrap(), "--json", "--weld"]);
    assert_eq!(
        (r["vertices"].as_u64(), r["components"].as_u64()),
        (Some(4), Some(1))
    );
    assert_eq!(r["boundary_edges"], 0);
    assert_eq!(r["genus"], serde_json::json!([0]));
    assert_eq!(r["closed"], true);
}

#[test]
fn malformed_input_exits_non_zero_with_a_message() {
    let dir = std::env::temp_dir().join(format!("crepuscular-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        (
            "index.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n",
            "out of bounds",
        ),
        (
            "nan.obj",
            "v 0 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
            "non-finite",
        ),
        ("broken.glb", "glTF\u{2}\0\0\0\u{ff}\0\0\0", "GLB header"),
        ("mesh.txt", "v 0 0 0\n", "unknown mesh format"),
    ];
    for (name, contents, what) in cases {
        let path = dir.join(name);
        std::fs::write(&path, contents).unwrap();
        let out = mesh_info(&[path.to_str().unwrap()]);
        assert!(!out.status.success(), "{name} should fail");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains(name) && stderr.contains(what),
            "{name}: {stderr}"
        );
    }
    let out = mesh_info(&["/no/such/mesh.obj"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/no/such/mesh.obj"));
    let path = asset("bunny.obj");
    let out = mesh_info(&[path.to_str().unwrap(), "--light", "1,2"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("three numbers"));
}

#[test]
fn non_manifold_meshes_are_reported_not_refused() {
    // Three triangles on the edge 1–2 (a book of three pages), plus a flipped neighbour.
    let obj = "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 0 1\nv 0.5 -1 0\nv 2 0 0\n\
               f 1 2 3\nf 2 1 4\nf 1 2 5\nf 2 6 3\nf 2 6 4\n";
    let dir = std::env::temp_dir().join(format!("crepuscular-cli-nm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("book.obj");
    std::fs::write(&path, obj).unwrap();
    let r = json(&[path.to_str().unwrap(), "--json", "--light", "0,0,5"]);
    assert_eq!(r["non_manifold_edges"], 1);
    assert_eq!(r["genus"], serde_json::json!([null]));
    assert_eq!(r["closed"], false);
    let why = r["silhouette_error"].as_str().unwrap();
    assert!(why.contains("shared by 3 triangles"), "{why}");
    assert!(r.get("silhouette_edges").is_none());
}
