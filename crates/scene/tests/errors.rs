//! Every class of bad scene file gives `file:line:column: field: message`, never a panic.
//!
//! Each test writes a small scene whose offending token sits at a known line and column, and
//! checks the error's location, its field path and the words of its message.

use scene::{Scene, SceneError};

const CAMERA: &str = "[camera]\nposition = [0, 1, 5]\nlook_at = [0, 1, 0]\n";

fn load(text: &str) -> SceneError {
    match Scene::from_toml_str(text, "dir/bad.toml") {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e,
    }
}

/// Asserts the error is at `line:column` (1-based), its field path (if any) and that its
/// display starts with `dir/bad.toml:line:column:` and contains every word of `words`.
fn check(e: &SceneError, line: usize, column: usize, field: Option<&str>, words: &[&str]) {
    let shown = e.to_string();
    let at = e
        .location()
        .unwrap_or_else(|| panic!("no location in `{shown}`"));
    assert_eq!(
        (at.line, at.column),
        (line, column),
        "wrong place in `{shown}`"
    );
    assert!(
        shown.starts_with(&format!("dir/bad.toml:{line}:{column}: ")),
        "`{shown}` does not start with file:line:column"
    );
    if let Some(f) = field {
        assert_eq!(e.field(), Some(f), "wrong field in `{shown}`");
        assert!(shown.contains(f), "`{shown}` does not name the field {f}");
    }
    for w in words {
        assert!(shown.contains(w), "`{shown}` lacks `{w}`");
    }
}

#[test]
fn syntax_error() {
    // A missing comma: the parser stops at the second number of `0.1 0.1`.
    let text = format!("{CAMERA}[medium]\nkt = [0.1, 0.1 0.1]\n");
    let e = load(&text);
    check(&e, 5, 12, None, &[]);
    assert!(matches!(e, SceneError::Parse { .. }));
    // An unterminated table header.
    let text = format!("{CAMERA}[medium\nkt = [0.1, 0.1, 0.1]\n");
    let e = load(&text);
    println!("{e}");
    check(&e, 4, 8, None, &[]);
}

#[test]
fn unknown_key() {
    let text = format!("{CAMERA}fov = 40\n");
    let e = load(&text);
    println!("{e}");
    check(&e, 4, 1, Some("camera.fov"), &["unknown field", "fov"]);
}

#[test]
fn unknown_key_in_array_of_tables() {
    let text = format!(
        "{CAMERA}\n[[lights]]\nposition = [0, 3, 0]\nintensity = [1, 1, 1]\n\n[[lights]]\nposition = [0, 3, 0]\ncolour = [1, 1, 1]\n"
    );
    let e = load(&text);
    println!("{e}");
    check(
        &e,
        11,
        1,
        Some("lights[1].colour"),
        &["unknown field", "colour"],
    );
}

#[test]
fn wrong_type() {
    let text = format!("{CAMERA}fov_y = \"wide\"\n");
    let e = load(&text);
    println!("{e}");
    check(&e, 4, 9, Some("camera.fov_y"), &["invalid type"]);
}

#[test]
fn nan_literal() {
    let text = format!("{CAMERA}\n[[lights]]\nposition = [0, 3, 0]\nintensity = [1, nan, 1]\n");
    let e = load(&text);
    println!("{e}");
    check(&e, 7, 17, Some("lights[0].intensity[1]"), &["NaN"]);
}

#[test]
fn negative_kt() {
    let text = format!("{CAMERA}\n[medium]\nkt = [0.1, 0.1, -0.2]\n");
    let e = load(&text);
    println!("{e}");
    check(&e, 6, 17, Some("medium.kt[2]"), &["kt", ">= 0", "-0.2"]);
}

#[test]
fn g_out_of_range() {
    let text = format!(
        "{CAMERA}\n[medium]\nkt = [0.1, 0.1, 0.1]\nphase = \"henyey-greenstein\"\ng = 1.0\n"
    );
    let e = load(&text);
    println!("{e}");
    check(&e, 8, 5, Some("medium.g"), &["|g| < 1"]);
}

#[test]
fn missing_mesh_file() {
    let text = format!("{CAMERA}\n[[objects]]\nmesh = \"no-such.obj\"\n");
    let e = load(&text);
    println!("{e}");
    check(
        &e,
        6,
        8,
        Some("objects[0].mesh"),
        &["no-such.obj", "cannot read"],
    );
}
