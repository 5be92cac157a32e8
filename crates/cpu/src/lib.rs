//! The CPU renderers of crepuscular (work in progress: image I/O and diff metrics first).

pub mod diff;
pub mod image;
