//! The CPU renderers (reference and analytic). Not built yet: the CPU-renderer issue fills this crate.
