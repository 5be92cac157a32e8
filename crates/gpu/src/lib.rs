//! The wgpu real-time renderer. Not built yet: the GPU issue fills this crate.
