//! Citations of the project's own documents resolve.
//!
//! Code comments and docs cite the mathematics and the design by section, as in
//! "docs/math.md §7a" or "docs/architecture.md §5, §6" (lists with `,`, `/`, `and`, and ranges
//! with `–` such as "§3–§4" count; a citation may wrap onto the next comment line). This test
//! scans every `*.rs`, `*.wgsl`, `*.md` and `*.toml` file under `crates/`, `docs/`, `scenes/`
//! and `testdata/`, and the README, skipping `target/`, and fails on
//!
//! * a cited section that the cited document has no heading for (headings are numbered
//!   `## 7.` or `### 7a.`; a section sign that follows no document name, such as the paper's
//!   §5.1.5, is not a citation of ours);
//! * a repository path cited in the text (`crates/…`, `docs/…`, `scenes/…`, `testdata/…`,
//!   `assets/…`) that does not exist;
//! * the old, upper-case names of the two documents, or their file names without `docs/`, so
//!   the old form of citation cannot come back.
//!
//! The workspace root is found by walking up from this crate's manifest directory.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The cited documents, relative to the workspace root.
const DOCS: [&str; 2] = ["docs/math.md", "docs/architecture.md"];

/// The old names of the documents, which must not appear any more (built here so that this
/// file does not contain them).
const OLD_NAMES: [&str; 2] = [concat!("MATH", ".md"), concat!("ARCHITECTURE", ".md")];

/// Directories scanned, relative to the workspace root (and the README beside them).
const SCANNED: [&str; 4] = ["crates", "docs", "scenes", "testdata"];

/// File extensions scanned.
const EXTENSIONS: [&str; 4] = ["rs", "wgsl", "md", "toml"];

/// Repository paths cited in text start with one of these.
const PATH_ROOTS: [&str; 5] = ["crates/", "docs/", "scenes/", "testdata/", "assets/"];

/// Paths that appear as examples (an error message for a mistyped mesh name, a scene saved by a
/// user, a test's stand-in file name) and name no file of the repository.
const EXAMPLE_PATHS: [&str; 3] = ["scenes/my.toml", "scenes/bunyn.obj", "scenes/example.toml"];

fn workspace_root() -> PathBuf {
    let mut dir = Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf();
    loop {
        let manifest = dir.join("Cargo.toml");
        if fs::read_to_string(&manifest).is_ok_and(|s| s.contains("[workspace]")) {
            return dir;
        }
        assert!(
            dir.pop(),
            "no workspace Cargo.toml above {}",
            env!("CARGO_MANIFEST_DIR")
        );
    }
}

fn collect_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<_> = entries.filter_map(Result::ok).map(|e| e.path()).collect();
    entries.sort();
    for path in entries {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if path.is_dir() {
            if name != "target" && !name.starts_with('.') {
                collect_files(&path, out);
            }
        } else if path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| EXTENSIONS.contains(&e))
        {
            out.push(path);
        }
    }
}

/// Skips spaces, and one line break followed by a comment marker (`//!`, `///`, `//`), so that
/// a citation wrapped onto the next comment line is still read.
fn skip_gap(s: &str) -> &str {
    let t = s.trim_start_matches([' ', '\t']);
    match t.strip_prefix('\n') {
        Some(next) => {
            let next = next.trim_start_matches([' ', '\t']);
            let next = ["//!", "///", "//"]
                .iter()
                .find_map(|m| next.strip_prefix(m))
                .unwrap_or(next);
            next.trim_start_matches([' ', '\t'])
        }
        None => t,
    }
}

/// A section number at the start of `s` — digits and an optional lower-case letter ("7a") —
/// and the rest. Dotted numbers ("5.1.4") are taken whole, so that they match no heading.
fn section_id(s: &str) -> Option<(&str, &str)> {
    let b = s.as_bytes();
    let mut end = b.iter().take_while(|c| c.is_ascii_digit()).count();
    if end == 0 {
        return None;
    }
    if end < b.len()
        && b[end].is_ascii_lowercase()
        && !b.get(end + 1).is_some_and(|c| c.is_ascii_alphabetic())
    {
        end += 1;
    }
    while end + 1 < b.len() && b[end] == b'.' && b[end + 1].is_ascii_digit() {
        end += 1;
        while end < b.len() && b[end].is_ascii_digit() {
            end += 1;
        }
    }
    Some((&s[..end], &s[end..]))
}

/// The sections cited right after a document name: `Ok(empty)` for a bare mention of the
/// file, `Err` for a section sign without a number.
fn cited_sections(after_name: &str) -> Result<Vec<&str>, String> {
    let mut ids = Vec::new();
    let Some(mut rest) = skip_gap(after_name).strip_prefix('§') else {
        return Ok(ids);
    };
    loop {
        let Some((id, tail)) = section_id(rest) else {
            let context: String = rest.chars().take(20).collect();
            return Err(format!(
                "a section sign without a section number: `§{context}`"
            ));
        };
        ids.push(id);
        let gap = skip_gap(tail);
        let next = if let Some(x) = gap.strip_prefix(['–', '-']) {
            // A range: "§3–§4" or "§3–4".
            let x = skip_gap(x);
            Some(x.strip_prefix('§').unwrap_or(x))
                .filter(|x| x.starts_with(|c: char| c.is_ascii_digit()))
        } else if let Some(x) = gap
            .strip_prefix([',', '/', '&'])
            .or_else(|| gap.strip_prefix("and "))
        {
            skip_gap(x).strip_prefix('§')
        } else {
            None
        };
        match next {
            Some(x) => rest = x,
            None => return Ok(ids),
        }
    }
}

/// The section numbers of a document's headings (`## 7. Title`, `### 7a. Title`), with the
/// numbers that occur more than once.
fn headings(text: &str) -> (BTreeSet<String>, Vec<String>) {
    let (mut ids, mut duplicates) = (BTreeSet::new(), Vec::new());
    for line in text.lines() {
        let Some(title) = line.strip_prefix('#') else {
            continue;
        };
        let title = title.trim_start_matches('#').trim_start();
        if let Some((id, rest)) = section_id(title)
            && rest.starts_with('.')
            && !ids.insert(id.to_string())
        {
            duplicates.push(id.to_string());
        }
    }
    (ids, duplicates)
}

fn line_of(text: &str, byte: usize) -> usize {
    text[..byte].matches('\n').count() + 1
}

/// Repository paths cited in `text`: (byte offset, path).
fn cited_paths(text: &str) -> Vec<(usize, &str)> {
    let is_path_char = |c: char| c.is_ascii_alphanumeric() || "_-./".contains(c);
    let mut out = Vec::new();
    for root in PATH_ROOTS {
        for (at, _) in text.match_indices(root) {
            // Only a path that starts here: not the tail of `../assets/…` or `my-docs/…`.
            if text[..at].chars().next_back().is_some_and(is_path_char) {
                continue;
            }
            let len = text[at..]
                .find(|c: char| !is_path_char(c))
                .unwrap_or(text.len() - at);
            // A pattern rather than a file: `scenes/{name}.toml`, `assets/<file>`, `f-####.png`.
            if text[at + len..].starts_with(['{', '<', '*', '#', '$']) {
                continue;
            }
            let path = text[at..at + len].trim_end_matches(['.', ',', '-']);
            if path.contains("NAME") || EXAMPLE_PATHS.contains(&path) {
                continue;
            }
            out.push((at, path));
        }
    }
    out
}

#[test]
fn every_cited_section_and_path_exists() {
    let root = workspace_root();
    let mut files = vec![root.join("README.md")];
    for dir in SCANNED {
        collect_files(&root.join(dir), &mut files);
    }

    let mut failures = Vec::new();
    let mut sections: BTreeMap<&str, BTreeSet<String>> = BTreeMap::new();
    for doc in DOCS {
        match fs::read_to_string(root.join(doc)) {
            Ok(text) => {
                let (ids, duplicates) = headings(&text);
                if ids.len() < 5 {
                    failures.push(format!("{doc}: only {} numbered headings", ids.len()));
                }
                for id in duplicates {
                    failures.push(format!("{doc}: more than one heading numbered {id}"));
                }
                sections.insert(doc, ids);
            }
            Err(e) => failures.push(format!("{doc}: cannot be read: {e}")),
        }
    }

    let (mut section_citations, mut path_citations) = (0usize, 0usize);
    for file in &files {
        let Ok(text) = fs::read_to_string(file) else {
            continue;
        };
        let name = file
            .strip_prefix(&root)
            .unwrap_or(file)
            .display()
            .to_string();
        let at = |byte: usize| format!("{name}:{}", line_of(&text, byte));

        for old in OLD_NAMES {
            for (i, _) in text.match_indices(old) {
                failures.push(format!(
                    "{}: `{old}` is the old name: cite `{}` with its section",
                    at(i),
                    if old.starts_with('M') {
                        DOCS[0]
                    } else {
                        DOCS[1]
                    }
                ));
            }
        }
        for doc in DOCS {
            let file_name = doc.strip_prefix("docs/").unwrap();
            for (i, _) in text.match_indices(file_name) {
                if !text[..i].ends_with("docs/") {
                    failures.push(format!("{}: cite `{doc}`, not `{file_name}`", at(i)));
                }
            }
            for (i, _) in text.match_indices(doc) {
                match cited_sections(&text[i + doc.len()..]) {
                    Ok(ids) => {
                        for id in ids {
                            section_citations += 1;
                            if !sections.get(doc).is_some_and(|s| s.contains(id)) {
                                failures.push(format!("{}: `{doc} §{id}`: no such section", at(i)));
                            }
                        }
                    }
                    Err(e) => failures.push(format!("{}: `{doc}`: {e}", at(i))),
                }
            }
        }
        for (i, path) in cited_paths(&text) {
            path_citations += 1;
            if !root.join(path).exists() {
                failures.push(format!("{}: cites `{path}`, which does not exist", at(i)));
            }
        }
    }

    println!(
        "{} files: {section_citations} section citations, {path_citations} path citations",
        files.len()
    );
    assert!(
        failures.is_empty(),
        "{} broken citations:\n{}",
        failures.len(),
        failures.join("\n")
    );
    // Guards against a scan that finds nothing (a wrong root, a renamed directory).
    assert!(files.len() > 50, "only {} files scanned", files.len());
    assert!(
        section_citations > 40,
        "only {section_citations} section citations found"
    );
    assert!(
        path_citations > 20,
        "only {path_citations} path citations found"
    );
}

#[test]
fn citation_parser_reads_lists_ranges_and_wrapped_lines() {
    assert_eq!(cited_sections(" §7a, and more"), Ok(vec!["7a"]));
    assert_eq!(cited_sections(" §5/§9: the sum"), Ok(vec!["5", "9"]));
    assert_eq!(cited_sections(" §1, §3, §7a)."), Ok(vec!["1", "3", "7a"]));
    assert_eq!(cited_sections(" §3–§4, §7"), Ok(vec!["3", "4", "7"]));
    assert_eq!(cited_sections(" §3–4"), Ok(vec!["3", "4"]));
    assert_eq!(cited_sections(" §8, 8 239 cases"), Ok(vec!["8"]));
    assert_eq!(cited_sections("\n    // §8: median"), Ok(vec!["8"]));
    assert_eq!(cited_sections("\n//!   §6: ≤ 1%"), Ok(vec!["6"]));
    assert_eq!(cited_sections(" §9's reference"), Ok(vec!["9"]));
    // The paper's dotted sections never match a heading of ours.
    assert_eq!(cited_sections(" §5.1.5"), Ok(vec!["5.1.5"]));
    assert_eq!(cited_sections(" predicts"), Ok(vec![]));
    assert!(cited_sections(" §x").is_err());

    let (ids, duplicates) = headings("# Title\n## 7. A\n### 7a. B\n#### Not numbered\n## 10. C\n");
    assert_eq!(ids, BTreeSet::from(["10", "7", "7a"].map(String::from)));
    assert!(duplicates.is_empty());
    assert_eq!(headings("## 5. A\n## 5. B\n").1, vec!["5".to_string()]);

    let text = "see crates/cpu/tests/walk_consistency.rs, ../assets/bunny.obj, \
                scenes/{name}.toml and docs/math.md.";
    let paths: Vec<&str> = cited_paths(text).into_iter().map(|(_, p)| p).collect();
    assert_eq!(
        paths,
        ["crates/cpu/tests/walk_consistency.rs", "docs/math.md"]
    );
}
