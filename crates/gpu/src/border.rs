//! The numbers and codes that cross the Rust/WGSL border, defined once, here. The WGSL sees
//! them through [`wgsl`], a prelude of `const` declarations that [`crate::gamma::library_wgsl`]
//! puts in front of every shader; no WGSL file declares them itself (the test below fails if
//! one does), so a change here reaches both sides.

use crate::frame_data::MAX_BOUNDED_MEDIA;

/// `PhaseUniform::kind` ([`crate::gamma::PhaseUniform`]): isotropic.
pub const PHASE_ISOTROPIC: u32 = 0;
/// Rayleigh.
pub const PHASE_RAYLEIGH: u32 = 1;
/// Henyey–Greenstein (with its g).
pub const PHASE_HG: u32 = 2;
/// The hazy Mie approximation.
pub const PHASE_HAZY: u32 = 3;
/// The murky Mie approximation.
pub const PHASE_MURKY: u32 = 4;

/// `ShapeUniform::kind` ([`crate::gamma::ShapeUniform`]): no boundary (the global medium).
pub const SHAPE_UNBOUNDED: u32 = 0;
/// A ball.
pub const SHAPE_SPHERE: u32 = 1;
/// An intersection of half-spaces (a box or a convex polyhedron).
pub const SHAPE_PLANES: u32 = 2;
/// The largest number of half-spaces of a GPU convex medium.
pub const MAX_SHAPE_PLANES: usize = 32;

/// Medium slots of a frame: slot 0 the global medium, then the bounded media.
pub const MAX_MEDIA: usize = MAX_BOUNDED_MEDIA + 1;
/// Breakpoints of a view ray's media pieces: two per bounded medium and the ray's two ends.
pub const MAX_BREAKS: usize = 2 * MAX_BOUNDED_MEDIA + 2;
/// Media pieces of a view ray: the intervals between its breakpoints.
pub const MAX_PIECES: usize = MAX_BREAKS - 1;
/// A background ray's in-scattering ends at FAR_FACTOR (1 + |OS|) from the camera, as in the
/// analytic CPU renderer (crates/cpu `analytic`), where the neglected tail is below 1e−6.
pub const FAR_FACTOR: f32 = 1.0e6;

/// The evaluator codes of [`crate::gamma::GpuMethod::code`], read by the renderer's shaders
/// (`FrameParams.counts.w`) and the batch shader (`BatchParams.method`): 16-node
/// Gauss–Legendre.
pub const EVAL_GL16: u32 = 0;
/// 8-node Gauss–Legendre.
pub const EVAL_GL8: u32 = 1;
/// The paper's Taylor-4 (where its assumptions hold; gl16 elsewhere).
pub const EVAL_TAYLOR4: u32 = 2;

/// Crossings the exact mode's resolve sorts and walks per pixel; a pixel with more is
/// counted (`FrameStats::pixel_overflow`).
pub const MAX_PIXEL_CROSSINGS: u32 = 64;
/// Crossings the compute mode keeps per pixel and light; more are counted.
pub const MAX_CROSSINGS: u32 = 64;
/// Screen tile side of the compute mode's binning, pixels; also the side of its shading
/// workgroups (one per tile).
pub const TILE: u32 = 16;
/// Invocations per workgroup of the compute mode's binning passes (one per flip surface).
pub const BIN_GROUP: u32 = 64;
/// Words of counters at the head of the compute mode's work buffer.
pub const WORK_HEADER: u32 = 16;
/// Words per pixel of the compute mode's work records: surfaces tested, crossings, Γ
/// evaluations.
pub const WORK_PER_PIXEL: u32 = 3;

/// March mode's shadow-map kinds (`MarchLight::info`, [`crate::march`]): a six-face cube
/// (+X, −X, +Y, −Y, +Z, −Z) of a point light.
pub const MAP_CUBE: u32 = 0;
/// One perspective map of a spot light.
pub const MAP_PERSPECTIVE: u32 = 1;
/// One orthographic map of a directional light.
pub const MAP_ORTHO: u32 = 2;

/// The prelude of WGSL `const` declarations of the values above.
pub fn wgsl() -> String {
    let u = |name: &str, v: u32| format!("const {name}: u32 = {v}u;\n");
    let mut s = String::from("// Border constants (crates/gpu/src/border.rs).\n");
    for (name, v) in [
        ("PHASE_ISOTROPIC", PHASE_ISOTROPIC),
        ("PHASE_RAYLEIGH", PHASE_RAYLEIGH),
        ("PHASE_HG", PHASE_HG),
        ("PHASE_HAZY", PHASE_HAZY),
        ("PHASE_MURKY", PHASE_MURKY),
        ("SHAPE_UNBOUNDED", SHAPE_UNBOUNDED),
        ("SHAPE_SPHERE", SHAPE_SPHERE),
        ("SHAPE_PLANES", SHAPE_PLANES),
        ("MAX_SHAPE_PLANES", MAX_SHAPE_PLANES as u32),
        ("MAX_MEDIA", MAX_MEDIA as u32),
        ("MAX_BREAKS", MAX_BREAKS as u32),
        ("MAX_PIECES", MAX_PIECES as u32),
        ("MAX_PIXEL_CROSSINGS", MAX_PIXEL_CROSSINGS),
        ("MAX_CROSSINGS", MAX_CROSSINGS),
        ("TILE", TILE),
        ("BIN_GROUP", BIN_GROUP),
        ("WORK_HEADER", WORK_HEADER),
        ("WORK_PER_PIXEL", WORK_PER_PIXEL),
        ("EVAL_GL16", EVAL_GL16),
        ("EVAL_GL8", EVAL_GL8),
        ("EVAL_TAYLOR4", EVAL_TAYLOR4),
        ("MAP_CUBE", MAP_CUBE),
        ("MAP_PERSPECTIVE", MAP_PERSPECTIVE),
        ("MAP_ORTHO", MAP_ORTHO),
    ] {
        s.push_str(&u(name, v));
    }
    s.push_str(&format!("const FAR_FACTOR: f32 = {FAR_FACTOR:?};\n"));
    s
}

#[cfg(test)]
mod tests {
    /// The names [`super::wgsl`] declares.
    fn names() -> Vec<String> {
        super::wgsl()
            .lines()
            .filter_map(|l| l.strip_prefix("const "))
            .map(|l| l.split(':').next().unwrap_or("").to_string())
            .collect()
    }

    #[test]
    fn no_wgsl_file_declares_a_border_constant_itself() {
        let names = names();
        assert_eq!(names.len(), 25, "{names:?}");
        let files = [
            ("gamma.wgsl", include_str!("gamma.wgsl")),
            ("gamma_batch.wgsl", include_str!("gamma_batch.wgsl")),
            ("world.wgsl", include_str!("world.wgsl")),
            ("passes.wgsl", include_str!("passes.wgsl")),
            ("planes_exact.wgsl", include_str!("planes_exact.wgsl")),
            ("planes_paper.wgsl", include_str!("planes_paper.wgsl")),
            ("planes_compute.wgsl", include_str!("planes_compute.wgsl")),
            ("march.wgsl", include_str!("march.wgsl")),
            ("march_shadow.wgsl", include_str!("march_shadow.wgsl")),
            ("tonemap.wgsl", include_str!("tonemap.wgsl")),
        ];
        for (file, text) in files {
            for line in text.lines() {
                let decl = line.trim_start().strip_prefix("const ");
                if let Some(decl) = decl {
                    let name = decl.split(':').next().unwrap_or("").trim();
                    assert!(
                        !names.iter().any(|n| n == name),
                        "{file} declares the border constant {name}: it comes from border.rs"
                    );
                }
            }
        }
    }

    #[test]
    fn the_prelude_matches_the_rust_values() {
        let s = super::wgsl();
        assert!(s.contains("const MAX_MEDIA: u32 = 9u;"), "{s}");
        assert!(s.contains("const MAX_BREAKS: u32 = 18u;"), "{s}");
        assert!(s.contains("const FAR_FACTOR: f32 = 1000000.0;"), "{s}");
    }
}
