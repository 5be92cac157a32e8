//! Shared helpers of the renderer tests: render both ways, compare, and on failure write
//! `*-actual.png`, `*-reference.png` and `*-difference.png` under `target/test-output/`.

#![allow(dead_code)]

use std::path::PathBuf;

use cpu::diff::{self, DiffMetrics};
use cpu::image::{Image, write_png_srgb8};
use cpu::{AnalyticOptions, ReferenceOptions, ReferenceOutput, World};
use crepuscular_cpu as cpu;

/// Where failing tests write their pictures (never into git: `target/` is ignored).
pub fn output_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output/cpu");
    std::fs::create_dir_all(&dir).expect("create target/test-output/cpu");
    dir
}

pub fn reference(world: &World, w: usize, h: usize, spp: u32) -> ReferenceOutput {
    cpu::reference::render(world, w, h, &ReferenceOptions { spp, seed: 7 }, &|_| {})
}

/// The reference at `spp`, doubled until its estimated relative RMSE is below `target` (at
/// most 4096 spp).
pub fn reference_to_noise(
    world: &World,
    w: usize,
    h: usize,
    spp: u32,
    target: f64,
) -> ReferenceOutput {
    let mut spp = spp;
    loop {
        let out = reference(world, w, h, spp);
        if out.relative_noise <= target || spp >= 4096 {
            return out;
        }
        spp *= 2;
    }
}

pub fn analytic(world: &World, w: usize, h: usize) -> Image {
    cpu::analytic::render(world, w, h, &AnalyticOptions::default()).0
}

/// Writes the pictures of a failed comparison and returns their paths for the message.
pub fn write_failure(
    name: &str,
    actual: &Image,
    reference: &Image,
    tm: &scene::ToneMapping,
) -> String {
    let dir = output_dir();
    let encode = |img: &Image| img.to_rgb8(|p| tm.encode_u8(p));
    let a = dir.join(format!("{name}-actual.png"));
    let r = dir.join(format!("{name}-reference.png"));
    let d = dir.join(format!("{name}-difference.png"));
    write_png_srgb8(&a, actual.width, actual.height, &encode(actual)).unwrap();
    write_png_srgb8(&r, reference.width, reference.height, &encode(reference)).unwrap();
    let (bytes, _) = diff::false_colour(actual, reference, None).unwrap();
    write_png_srgb8(&d, actual.width, actual.height, &bytes).unwrap();
    format!("wrote {}, {}, {}", a.display(), r.display(), d.display())
}

/// Compares `actual` with `reference`; panics with the metrics and the written pictures'
/// paths when the relative RMSE exceeds `tolerance`.
pub fn assert_close(
    name: &str,
    actual: &Image,
    reference: &ReferenceOutput,
    tolerance: f64,
    tm: &scene::ToneMapping,
) -> DiffMetrics {
    let m = diff::compare(actual, &reference.image).unwrap();
    println!(
        "{name}: relative RMSE {:.3e} (reference noise {:.3e}, spp {}), max abs {:.3e}",
        m.relative_rmse, reference.relative_noise, reference.spp, m.max_abs
    );
    if m.relative_rmse.is_nan() || m.relative_rmse > tolerance {
        let paths = write_failure(name, actual, &reference.image, tm);
        panic!(
            "{name}: relative RMSE {} > {tolerance} (reference noise {}, spp {}); {paths}",
            m.relative_rmse, reference.relative_noise, reference.spp
        );
    }
    m
}
