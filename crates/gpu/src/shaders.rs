//! Every WGSL source of the renderer, as the pipelines compile it (generated constant preludes
//! included), so that one test can parse and validate each with naga and check that no `.wgsl`
//! file beside the Rust code is left out.

/// (file name, complete source) of every shader module the renderer creates.
pub fn all() -> Vec<(&'static str, String)> {
    vec![
        ("tonemap.wgsl", include_str!("tonemap.wgsl").to_string()),
        ("gamma.wgsl", crate::gamma::library_wgsl()),
        ("gamma_batch.wgsl", crate::gamma::batch_wgsl()),
        ("world.wgsl", crate::scene_pass::scene_wgsl()),
        ("passes.wgsl", crate::scene_pass::scene_wgsl()),
        ("planes_exact.wgsl", crate::planes_exact::exact_wgsl()),
        ("planes_paper.wgsl", crate::planes_paper::paper_wgsl()),
        (
            "planes_compute.wgsl",
            crate::planes_compute::compute_wgsl(crate::HdrFormat::Rgba32Float),
        ),
        (
            "march.wgsl",
            crate::march::march_wgsl(crate::HdrFormat::Rgba32Float),
        ),
        ("march_shadow.wgsl", crate::march::shadow_wgsl().to_string()),
    ]
}

#[cfg(test)]
mod tests {
    use wgpu::naga;

    #[test]
    fn every_wgsl_file_parses_and_validates() {
        let sources = super::all();
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut files: Vec<String> = std::fs::read_dir(&dir)
            .expect("src/ is readable")
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|name| name.ends_with(".wgsl"))
            .collect();
        files.sort();
        assert!(
            !files.is_empty(),
            "found no .wgsl file in {}",
            dir.display()
        );
        for file in &files {
            assert!(
                sources.iter().any(|(name, _)| name == file),
                "{file} is not registered in shaders::all(), so it is not validated"
            );
        }
        for (name, source) in &sources {
            let module = naga::front::wgsl::parse_str(source)
                .unwrap_or_else(|err| panic!("{name}: {}", err.emit_to_string(source)));
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .unwrap_or_else(|err| panic!("{name}: {}", err.emit_to_string(source)));
        }
    }
}
