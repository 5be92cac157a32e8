//! Robustness: every number of several built-in scene files, replaced in turn by bad values,
//! gives either a valid scene or a located error — never a panic — and a NaN is always reported
//! at exactly the line and column where it was written.

use std::path::PathBuf;

use scene::{Scene, SceneError};

/// Byte ranges of the number literals of a TOML text (outside comments and strings).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let (mut i, mut in_str, mut in_comment) = (0, false, false);
    while i < b.len() {
        let c = b[i];
        if in_comment {
            in_comment = c != b'\n';
        } else if in_str {
            in_str = c != b'"';
        } else if c == b'#' {
            in_comment = true;
        } else if c == b'"' {
            in_str = true;
        } else if (c.is_ascii_digit() || c == b'-')
            && (i == 0 || matches!(b[i - 1], b' ' | b'[' | b'=' | b','))
        {
            let start = i;
            while i < b.len()
                && (b[i].is_ascii_alphanumeric() || matches!(b[i], b'.' | b'-' | b'+' | b'_'))
            {
                i += 1;
            }
            out.push((start, i));
            continue;
        }
        i += 1;
    }
    out
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    (line, col)
}

#[test]
fn bad_values_anywhere_never_panic() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut loads = 0;
    for name in ["sphere-spot", "stacked-planes", "three-media", "bunny-fog"] {
        let path = dir.join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        let nums = numbers(&text);
        assert!(nums.len() > 20, "{name}: found only {} numbers", nums.len());
        for &(a, b) in &nums {
            for bad in ["nan", "-inf", "1e400", "-1", "0", "\"x\"", "[]", "{}"] {
                let mutated = format!("{}{}{}", &text[..a], bad, &text[b..]);
                loads += 1;
                match Scene::from_toml_str(&mutated, &path) {
                    Ok(_) => {}
                    Err(e @ SceneError::UnknownScene { .. }) | Err(e @ SceneError::Io { .. }) => {
                        panic!("{name}: unexpected error kind {e}")
                    }
                    Err(e) => {
                        let at = e
                            .location()
                            .unwrap_or_else(|| panic!("{name}: no location: {e}"));
                        if bad == "nan" {
                            // ASCII files: the byte column is the character column.
                            assert_eq!((at.line, at.column), line_col(&text, a), "{name}: {e}");
                        }
                    }
                }
            }
        }
    }
    assert!(loads > 1000, "only {loads} mutations tried");
}
