//! The shipped OBJ assets load with the vertex and triangle counts their attribution states.

use std::path::PathBuf;

fn asset(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets")
        .join(name)
}

#[test]
fn assets_load_with_stated_counts() {
    for (name, vertices, triangles) in [
        ("bunny.obj", 1839, 3674),
        ("nut.obj", 523, 1046),
        ("ant.obj", 486, 912),
        ("teapot-open.obj", 1177, 2256),
    ] {
        let mesh = geometry::load_obj(&asset(name)).unwrap();
        assert_eq!(mesh.positions.len(), vertices, "{name}");
        assert_eq!(mesh.triangles.len(), triangles, "{name}");
        assert!(!mesh.bounds().is_empty());
    }
}
