//! Scene model and scene files. Not built yet: the scene issue fills this crate.
