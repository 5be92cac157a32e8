//! Source positions for scene files: byte offsets to `line:column`, key paths to spans and back.
//!
//! The TOML text is parsed once into the `toml` crate's spanned document tree
//! ([`toml::de::DeTable`], every key and value with its byte range). Two queries use it:
//!
//! * [`SourceMap::span_of`]: the byte range of the value at a key path (`media[1].kt[2]`), used to
//!   place semantic errors found after deserialization (NaN, negative kt, |g| ≥ 1). A path that
//!   is not in the file (a defaulted value) falls back to its deepest ancestor that is.
//! * [`SourceMap::path_at`]: the key path of the smallest key or value containing a byte offset,
//!   used to name the field of a deserialization error (wrong type, unknown key), whose message
//!   from serde does not name it.
//!
//! Columns are counted in characters, lines and columns are 1-based.

use std::fmt;
use std::ops::Range;
use std::path::Path;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::{Location, SceneError};

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Seg {
    Key(String),
    Index(usize),
}

/// A dotted key path into a TOML document, displayed as `objects[2].material.diffuse`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct FieldPath(pub Vec<Seg>);

impl FieldPath {
    pub fn root() -> Self {
        FieldPath(Vec::new())
    }

    /// This path extended by a key.
    pub fn key(&self, key: &str) -> Self {
        let mut p = self.0.clone();
        p.push(Seg::Key(key.to_owned()));
        FieldPath(p)
    }

    /// This path extended by an array index.
    pub fn index(&self, i: usize) -> Self {
        let mut p = self.0.clone();
        p.push(Seg::Index(i));
        FieldPath(p)
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.0.iter().enumerate() {
            match s {
                Seg::Key(k) if i == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// A parsed scene file with the positions of its keys and values.
pub(crate) struct SourceMap<'a> {
    pub path: &'a Path,
    text: &'a str,
    root: Spanned<DeTable<'a>>,
}

impl<'a> SourceMap<'a> {
    /// Parses `text` (the content of `path`); a syntax error is returned located.
    pub fn parse(path: &'a Path, text: &'a str) -> Result<Self, SceneError> {
        match DeTable::parse(text) {
            Ok(root) => Ok(SourceMap { path, text, root }),
            Err(e) => {
                let offset = e.span().map(|s| s.start).unwrap_or(0);
                Err(SceneError::Parse {
                    at: location(path, text, offset),
                    field: None,
                    message: e.message().trim_end().to_owned(),
                })
            }
        }
    }

    /// The parsed document, to deserialize from.
    pub fn document(&self) -> Spanned<DeTable<'a>> {
        self.root.clone()
    }

    /// The location of a byte offset.
    pub fn location(&self, offset: usize) -> Location {
        location(self.path, self.text, offset)
    }

    /// Converts a deserialization error into a located [`SceneError::Parse`] naming the field.
    pub fn deserialize_error(&self, e: toml::de::Error) -> SceneError {
        let offset = e.span().map(|s| s.start).unwrap_or(0);
        let field = e
            .span()
            .and_then(|s| self.path_at(s.start))
            .map(|p| p.to_string());
        SceneError::Parse {
            at: self.location(offset),
            field,
            message: e.message().trim_end().to_owned(),
        }
    }

    /// A semantic error at the value of `field`.
    pub fn invalid(&self, field: &FieldPath, message: impl Into<String>) -> SceneError {
        SceneError::Invalid {
            at: self.location(self.span_of(field).start),
            field: field.to_string(),
            message: message.into(),
        }
    }

    /// The location of the value at `field` (or of its deepest ancestor present in the file).
    pub fn location_of(&self, field: &FieldPath) -> Location {
        self.location(self.span_of(field).start)
    }

    /// The byte range of the value at `path`, or of its deepest ancestor present in the file.
    pub fn span_of(&self, path: &FieldPath) -> Range<usize> {
        let mut span = self.root.span();
        let mut table: Option<&DeTable<'a>> = Some(self.root.get_ref());
        let mut value: Option<&DeValue<'a>> = None;
        for seg in &path.0 {
            let next = match seg {
                Seg::Key(k) => table.and_then(|t| t.get(k.as_str())),
                Seg::Index(i) => value.and_then(|v| v.as_array()).and_then(|a| a.get(*i)),
            };
            let Some(next) = next else { break };
            span = next.span();
            value = Some(next.get_ref());
            table = next.get_ref().as_table();
        }
        span
    }

    /// The key path of the smallest key or value whose span contains `offset`.
    pub fn path_at(&self, offset: usize) -> Option<FieldPath> {
        let mut best: Option<(usize, FieldPath)> = None;
        walk_table(self.root.get_ref(), &FieldPath::root(), offset, &mut best);
        best.map(|(_, p)| p)
    }
}

fn consider(
    span: Range<usize>,
    path: &FieldPath,
    offset: usize,
    best: &mut Option<(usize, FieldPath)>,
) {
    // An empty span (end of input) contains the offset at its start.
    let contains = span.contains(&offset) || (span.is_empty() && span.start == offset);
    if !contains {
        return;
    }
    let len = span.end - span.start;
    match best {
        // `<=`: on equal spans the later (deeper) candidate wins.
        Some((l, _)) if len > *l => {}
        _ => *best = Some((len, path.clone())),
    }
}

fn walk_table(
    table: &DeTable<'_>,
    path: &FieldPath,
    offset: usize,
    best: &mut Option<(usize, FieldPath)>,
) {
    for (key, value) in table.iter() {
        let p = path.key(key.get_ref());
        consider(key.span(), &p, offset, best);
        consider(value.span(), &p, offset, best);
        walk_value(value.get_ref(), &p, offset, best);
    }
}

fn walk_value(
    value: &DeValue<'_>,
    path: &FieldPath,
    offset: usize,
    best: &mut Option<(usize, FieldPath)>,
) {
    match value {
        DeValue::Table(t) => walk_table(t, path, offset, best),
        DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                let p = path.index(i);
                consider(item.span(), &p, offset, best);
                walk_value(item.get_ref(), &p, offset, best);
            }
        }
        _ => {}
    }
}

/// `path:line:column` of a byte offset in `text` (1-based; column in characters).
pub(crate) fn location(path: &Path, text: &str, offset: usize) -> Location {
    let offset = offset.min(text.len());
    // Step back to a char boundary so slicing cannot panic on a span inside a multibyte char.
    let mut offset = offset;
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let column = text[line_start..offset].chars().count() + 1;
    Location {
        path: path.to_owned(),
        line,
        column,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn location_counts_lines_and_characters() {
        let text = "a = 1\nb = \"é\"x\n";
        let p = Path::new("f.toml");
        assert_eq!(location(p, text, 0).line, 1);
        let l = location(p, text, text.find('x').unwrap());
        // `b = "é"x`: x is the 8th character of line 2 although it is the 9th byte.
        assert_eq!((l.line, l.column), (2, 8));
    }

    #[test]
    fn span_and_path_agree() {
        let text = "[camera]\nposition = [1, 2, 3]\n\n[[lights]]\nintensity = [1, nan, 3]\n";
        let p = Path::new("f.toml");
        let map = SourceMap::parse(p, text).unwrap();
        let field = FieldPath::root()
            .key("lights")
            .index(0)
            .key("intensity")
            .index(1);
        let span = map.span_of(&field);
        assert_eq!(&text[span.clone()], "nan");
        assert_eq!(
            map.path_at(span.start).unwrap().to_string(),
            "lights[0].intensity[1]"
        );
        let loc = map.location_of(&field);
        assert_eq!((loc.line, loc.column), (5, 17));
        // A path not present in the file falls back to its ancestor.
        let missing = FieldPath::root().key("camera").key("fov_y");
        let span = map.span_of(&missing);
        assert!(
            text[span.clone()].contains("camera"),
            "fallback should be the camera table: {:?}",
            &text[span]
        );
    }
}
