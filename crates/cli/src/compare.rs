//! `bench --compare`: every GPU mode's error against the reference renderer and its frame time,
//! on the same frame, and what they imply: the time the march mode needs to reach the exact
//! method's error (time at equal error), and the error it reaches in the exact method's time
//! (error at equal time). "The exact method" is the faster of the exact and compute modes.
//!
//! The reference image is rendered once per scene, size, time and sample count and cached under
//! the target folder (`$CARGO_TARGET_DIR` or `target/`, in `crepuscular-compare/`), or taken
//! from `--reference FILE.exr`.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use cpu::Image;
use gpu::{GpuContext, MarchOptions, RenderOptions, Renderer, ShadowMode};
use serde::Serialize;

/// What `--compare` times, and against what.
pub struct CompareConfig {
    /// Image size, pixels.
    pub size: (u32, u32),
    /// Timed frames per setting (after one frame that gives the image).
    pub frames: u32,
    /// Γ evaluator of the exact modes.
    pub method: gpu::gamma::GpuMethod,
    /// Scene time, seconds.
    pub time: f64,
    /// March steps to try.
    pub steps: Vec<u32>,
    /// Shadow-map sides to try.
    pub maps: Vec<u32>,
    /// Taps per lookup of every march setting: 2×2 PCF (true) or one.
    pub pcf: bool,
}

/// One mode and setting: its time and its error.
#[derive(Serialize, Debug, Clone)]
pub struct CompareRecord {
    /// `paper`, `exact`, `compute` or `march`.
    pub mode: String,
    /// March steps per light (march only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps: Option<u32>,
    /// Shadow-map side, texels (march only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub map_size: Option<u32>,
    /// Mean frame time over the timed frames, ms (CPU stages, submission and the GPU's work,
    /// waited for).
    pub frame_ms: f64,
    /// Relative RMSE of the image against the reference.
    pub relative_rmse: f64,
}

/// A derived comparison: a march setting against the exact method.
#[derive(Serialize, Debug, Clone)]
pub struct Derived {
    /// The march record's index in `records`.
    pub record: usize,
    /// Its steps.
    pub steps: u32,
    /// Its shadow-map side.
    pub map_size: u32,
    /// Its frame time, ms.
    pub frame_ms: f64,
    /// Its relative RMSE.
    pub relative_rmse: f64,
    /// Its frame time over the exact method's.
    pub time_ratio: f64,
    /// Its error over the exact method's.
    pub error_ratio: f64,
}

/// The report of one scene.
#[derive(Serialize, Debug, Clone)]
pub struct CompareReport {
    /// Scene name.
    pub scene: String,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Scene time, seconds.
    pub time: f64,
    /// The adapter, as wgpu names it.
    pub adapter: String,
    /// Where the reference came from (the cache file or `--reference`).
    pub reference: String,
    /// The reference's own estimated relative RMSE (when rendered here; a floor under every
    /// error below).
    pub reference_noise: Option<f64>,
    /// Timed frames per setting.
    pub frames: u32,
    /// Every mode and setting, in the order timed.
    pub records: Vec<CompareRecord>,
    /// The index in `records` of the exact method: the faster of exact and compute.
    pub exact_method: usize,
    /// The fastest march setting whose error is at most the exact method's; None when no
    /// setting reaches it.
    pub equal_error: Option<Derived>,
    /// The march setting with the lowest error among those no slower than the exact method;
    /// None when every setting is slower.
    pub equal_time: Option<Derived>,
}

/// The folder of cached reference images.
fn cache_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target"));
    target.join("crepuscular-compare")
}

/// Bump when the reference renderer's output changes, so that cached references are redrawn.
const REFERENCE_VERSION: u32 = 1;

/// FNV-1a, 64 bits, over whatever is written to it: a hash that is stable across Rust releases
/// (std's is not).
struct Fnv(u64);

impl std::fmt::Write for Fnv {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        for &b in s.as_bytes() {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
        Ok(())
    }
}

/// The cache key of a frame: the scene's name (its plain characters) and a hash of the whole
/// frame (camera, lights, media and every mesh's world triangles), so that an edited scene
/// file, mesh or built-in scene gets a new reference.
fn frame_key(name: &str, frame: &scene::Frame) -> String {
    use std::fmt::Write;
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    let _ = write!(h, "{REFERENCE_VERSION} {frame:?}");
    let name: String = name
        .chars()
        .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
        .collect();
    format!("{name}-{:016x}", h.0)
}

/// The reference image of `frame` (cached), its source and its estimated noise.
pub fn reference_image(
    name: &str,
    frame: &scene::Frame,
    size: (u32, u32),
    time: f64,
    spp: u32,
) -> anyhow::Result<(Image, String, Option<f64>)> {
    let (w, h) = size;
    let key = format!("{}-{w}x{h}-t{time}-spp{spp}", frame_key(name, frame));
    let dir = cache_dir();
    let path = dir.join(format!("{key}.exr"));
    let noise_path = dir.join(format!("{key}.noise"));
    if path.is_file() {
        match Image::read(&path) {
            Ok(image) if image.width == w as usize && image.height == h as usize => {
                let noise = std::fs::read_to_string(&noise_path)
                    .ok()
                    .and_then(|s| s.trim().parse().ok());
                return Ok((image, path.display().to_string(), noise));
            }
            Ok(_) => eprintln!(
                "note: the cached reference {} has the wrong size; rendering it again",
                path.display()
            ),
            Err(e) => eprintln!(
                "note: cannot read the cached reference {} ({e}); rendering it again",
                path.display()
            ),
        }
    }
    let world = cpu::World::try_new(frame).map_err(anyhow::Error::msg)?;
    let t0 = std::time::Instant::now();
    let out = crate::reference::render_with_progress(
        &world,
        w as usize,
        h as usize,
        &cpu::ReferenceOptions { spp, seed: 0 },
    )?;
    eprintln!(
        "reference {w}x{h} at {} spp: {:.1} s, estimated relative RMSE {:.2e}",
        out.spp,
        t0.elapsed().as_secs_f64(),
        out.relative_noise
    );
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    // Written under a temporary name and renamed, so that an interrupted run leaves no
    // truncated reference behind.
    std::fs::write(&noise_path, format!("{}\n", out.relative_noise))
        .with_context(|| format!("cannot write {}", noise_path.display()))?;
    let partial = dir.join(format!("{key}.partial.exr"));
    out.image
        .write_exr(&partial)
        .with_context(|| format!("cannot write {}", partial.display()))?;
    std::fs::rename(&partial, &path)
        .with_context(|| format!("cannot rename {} to {}", partial.display(), path.display()))?;
    Ok((
        out.image,
        path.display().to_string(),
        Some(out.relative_noise),
    ))
}

/// Times every mode and march setting on `frame` and measures its error against `reference`.
#[allow(clippy::too_many_arguments)]
pub fn compare_scene(
    context: &GpuContext,
    renderer: &mut Renderer,
    name: &str,
    frame: &scene::Frame,
    config: &CompareConfig,
    reference: &Image,
    reference_source: String,
    reference_noise: Option<f64>,
) -> anyhow::Result<CompareReport> {
    let (w, h) = config.size;
    if reference.width != w as usize || reference.height != h as usize {
        bail!(
            "the reference is {}x{}, the comparison {w}x{h}",
            reference.width,
            reference.height
        );
    }
    let mut settings: Vec<(ShadowMode, Option<MarchOptions>)> = vec![
        (ShadowMode::Paper, None),
        (ShadowMode::Exact, None),
        (ShadowMode::Compute, None),
    ];
    for &steps in &config.steps {
        for &map_size in &config.maps {
            settings.push((
                ShadowMode::March,
                Some(MarchOptions {
                    steps,
                    map_size,
                    pcf: config.pcf,
                }),
            ));
        }
    }
    let mut records = Vec::with_capacity(settings.len());
    for (mode, march) in settings {
        let options = RenderOptions {
            shadow_mode: mode,
            method: config.method,
            march: march.unwrap_or_default(),
            ..RenderOptions::default()
        };
        let what = match march {
            Some(m) => format!("march {} steps, {}² maps", m.steps, m.map_size),
            None => mode.name().to_string(),
        };
        let (rgb, _) = renderer
            .render(context, frame, w, h, &options)
            .with_context(|| format!("{name}: rendering {what}"))?;
        let image = Image::from_pixels(w as usize, h as usize, rgb)?;
        let error = cpu::diff::compare(&image, reference)?.relative_rmse;
        let mut total = 0.0;
        for _ in 0..config.frames {
            let stats = renderer
                .render_frame(context, frame, w, h, &options)
                .with_context(|| format!("{name}: timing {what}"))?;
            total += stats.frame_ms;
        }
        records.push(CompareRecord {
            mode: mode.name().to_string(),
            steps: march.map(|m| m.steps),
            map_size: march.map(|m| m.map_size),
            frame_ms: total / f64::from(config.frames.max(1)),
            relative_rmse: error,
        });
    }
    let (equal_error, equal_time, exact_method) = derive(&records);
    Ok(CompareReport {
        scene: name.to_string(),
        width: w,
        height: h,
        time: config.time,
        adapter: context.adapter_description(),
        reference: reference_source,
        reference_noise,
        frames: config.frames,
        records,
        exact_method,
        equal_error,
        equal_time,
    })
}

/// (equal error, equal time, the exact method's index) from the records.
pub fn derive(records: &[CompareRecord]) -> (Option<Derived>, Option<Derived>, usize) {
    let exact = records
        .iter()
        .enumerate()
        .filter(|(_, r)| r.mode == "exact" || r.mode == "compute")
        .min_by(|a, b| a.1.frame_ms.total_cmp(&b.1.frame_ms))
        .map(|(i, _)| i)
        .unwrap_or(0);
    let e = &records[exact];
    // A record whose time or error is not a positive finite number takes part in nothing.
    let usable = |r: &CompareRecord| r.frame_ms.is_finite() && r.relative_rmse.is_finite();
    let derived = |i: usize| {
        let r = &records[i];
        Derived {
            record: i,
            steps: r.steps.unwrap_or(0),
            map_size: r.map_size.unwrap_or(0),
            frame_ms: r.frame_ms,
            relative_rmse: r.relative_rmse,
            time_ratio: r.frame_ms / e.frame_ms,
            error_ratio: r.relative_rmse / e.relative_rmse,
        }
    };
    let march = || {
        records
            .iter()
            .enumerate()
            .filter(|(_, r)| r.mode == "march")
    };
    let equal_error = march()
        .filter(|(_, r)| usable(r) && r.relative_rmse <= e.relative_rmse)
        .min_by(|a, b| a.1.frame_ms.total_cmp(&b.1.frame_ms))
        .map(|(i, _)| derived(i));
    let equal_time = march()
        .filter(|(_, r)| usable(r) && r.frame_ms <= e.frame_ms)
        .min_by(|a, b| a.1.relative_rmse.total_cmp(&b.1.relative_rmse))
        .map(|(i, _)| derived(i));
    (equal_error, equal_time, exact)
}

/// Prints a report as a table.
pub fn print_table(r: &CompareReport) {
    out!(
        "compare {} {}x{} t={} s on {} ({} timed frames each)",
        r.scene,
        r.width,
        r.height,
        r.time,
        r.adapter,
        r.frames
    );
    match r.reference_noise {
        Some(n) => out!(
            "  reference {} (its own estimated relative RMSE {n:.2e})",
            r.reference
        ),
        None => out!("  reference {}", r.reference),
    }
    out!(
        "  {:<8} {:>6} {:>6} {:>11} {:>10}",
        "mode",
        "steps",
        "map",
        "frame ms",
        "rel RMSE"
    );
    for rec in &r.records {
        let opt = |v: Option<u32>| v.map_or(String::new(), |v| v.to_string());
        out!(
            "  {:<8} {:>6} {:>6} {:>11.2} {:>10.3e}",
            rec.mode,
            opt(rec.steps),
            opt(rec.map_size),
            rec.frame_ms,
            rec.relative_rmse
        );
    }
    let e = &r.records[r.exact_method];
    out!(
        "  the exact method: {} at {:.2} ms, relative RMSE {:.3e}",
        e.mode,
        e.frame_ms,
        e.relative_rmse
    );
    match &r.equal_error {
        Some(d) => out!(
            "  equal error: march {} steps, {}² maps reaches it at {:.2} ms, {:.2}x the exact \
             method's time",
            d.steps,
            d.map_size,
            d.frame_ms,
            d.time_ratio
        ),
        None => out!("  equal error: no march setting tried reaches the exact method's error"),
    }
    match &r.equal_time {
        Some(d) => out!(
            "  equal time: march {} steps, {}² maps, {:.2} ms, has relative RMSE {:.3e}, {:.2}x \
             the exact method's",
            d.steps,
            d.map_size,
            d.frame_ms,
            d.relative_rmse,
            d.error_ratio
        ),
        None => out!("  equal time: every march setting tried is slower than the exact method"),
    }
}

/// A crop rectangle of the strip picture: x, y (top left), width, height, pixels.
pub type Crop = (u32, u32, u32, u32);

/// Parses `X,Y,W,H`.
pub fn parse_crop(s: &str) -> Result<Crop, String> {
    let v: Vec<u32> = s
        .split(',')
        .map(|p| p.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("'{s}': {e} (expected X,Y,W,H in pixels)"))?;
    match v[..] {
        [x, y, w, h] if w > 0 && h > 0 => Ok((x, y, w, h)),
        _ => Err(format!(
            "'{s}': expected X,Y,W,H in pixels, W and H at least 1"
        )),
    }
}

fn crop_image(image: &Image, (x, y, w, h): Crop) -> Image {
    let mut out = Image::new(w as usize, h as usize);
    for j in 0..h as usize {
        for i in 0..w as usize {
            out.set(i, j, image.get(x as usize + i, y as usize + j));
        }
    }
    out
}

/// Writes the strip picture of a comparison: crops at the same place of march 16, march 64
/// (1024² maps), the exact method and the reference, tone-mapped, with false-colour |ΔY|
/// images against the reference under the first three (one scale for all three: the 99th
/// percentile of |ΔY| in them, brighter ones saturate). `crop` defaults to the centre half of
/// each side.
#[allow(clippy::too_many_arguments)]
pub fn write_strip(
    path: &Path,
    context: &GpuContext,
    renderer: &mut Renderer,
    frame: &scene::Frame,
    config: &CompareConfig,
    report: &CompareReport,
    reference: &Image,
    crop: Option<Crop>,
) -> anyhow::Result<()> {
    let (w, h) = config.size;
    let crop = crop.unwrap_or((w / 4, h / 4, (w / 2).max(1), (h / 2).max(1)));
    let (cx, cy, cw, ch) = crop;
    if u64::from(cx) + u64::from(cw) > u64::from(w) || u64::from(cy) + u64::from(ch) > u64::from(h)
    {
        bail!("--strip-crop {cx},{cy},{cw},{ch} leaves the {w}x{h} image");
    }
    let exact_mode = ShadowMode::parse(&report.records[report.exact_method].mode)?;
    let mut columns = Vec::new();
    for (mode, steps) in [
        (ShadowMode::March, 16),
        (ShadowMode::March, 64),
        (exact_mode, 0),
    ] {
        let options = RenderOptions {
            shadow_mode: mode,
            method: config.method,
            march: MarchOptions {
                steps: steps.max(1),
                map_size: 1024,
                pcf: config.pcf,
            },
            ..RenderOptions::default()
        };
        let (rgb, _) = renderer.render(context, frame, w, h, &options)?;
        columns.push(crop_image(
            &Image::from_pixels(w as usize, h as usize, rgb)?,
            crop,
        ));
    }
    let reference = crop_image(reference, crop);
    // One scale for the three: the 99th percentile of their |ΔY| (a few pixels, such as the
    // lamp's, would make the largest one a black picture).
    let mut deltas: Vec<f64> = columns
        .iter()
        .flat_map(|c| {
            c.rgb
                .iter()
                .zip(&reference.rgb)
                .map(|(&a, &b)| (cpu::diff::luminance(a) - cpu::diff::luminance(b)).abs())
        })
        .filter(|d| d.is_finite())
        .collect();
    deltas.sort_by(f64::total_cmp);
    let scale = deltas
        .get((deltas.len() as f64 * 0.99) as usize)
        .copied()
        .unwrap_or(0.0);
    let diffs: Vec<Vec<u8>> = columns
        .iter()
        .map(|c| cpu::diff::false_colour(c, &reference, Some(scale)).map(|(b, _)| b))
        .collect::<Result<_, _>>()?;
    columns.push(reference);
    let tone = |image: &Image| image.to_rgb8(|p| frame.tone_mapping.encode_u8(p));
    let tops: Vec<Vec<u8>> = columns.iter().map(tone).collect();
    // Cells magnified to at least 200 pixels across, 4-pixel gaps.
    let k = (200 / cw).max(1) as usize;
    let (cell_w, cell_h, gap) = (cw as usize * k, ch as usize * k, 4usize);
    let width = 4 * cell_w + 3 * gap;
    let height = 2 * cell_h + gap;
    let mut out = vec![24u8; width * height * 3];
    let mut blit = |bytes: &[u8], col: usize, row: usize| {
        for y in 0..cell_h {
            for x in 0..cell_w {
                let src = ((y / k) * cw as usize + x / k) * 3;
                let dst = ((row * (cell_h + gap) + y) * width + col * (cell_w + gap) + x) * 3;
                out[dst..dst + 3].copy_from_slice(&bytes[src..src + 3]);
            }
        }
    };
    for (col, bytes) in tops.iter().enumerate() {
        blit(bytes, col, 0);
    }
    for (col, bytes) in diffs.iter().enumerate() {
        blit(bytes, col, 1);
    }
    cpu::image::write_png_srgb8(path, width, height, &out)?;
    eprintln!(
        "wrote {} (march 16, march 64, {}, reference; |ΔY| under them, full brightness = \
         {scale:.3e}, the 99th percentile)",
        path.display(),
        exact_mode.name()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(mode: &str, steps: Option<u32>, ms: f64, e: f64) -> CompareRecord {
        CompareRecord {
            mode: mode.to_string(),
            steps,
            map_size: steps.map(|_| 1024),
            frame_ms: ms,
            relative_rmse: e,
        }
    }

    #[test]
    fn derived_figures_pick_the_right_records() {
        let records = vec![
            record("paper", None, 5.0, 0.05),
            record("exact", None, 10.0, 0.002),
            record("compute", None, 8.0, 0.003),
            record("march", Some(8), 2.0, 0.05),
            record("march", Some(16), 6.0, 0.01),
            record("march", Some(64), 20.0, 0.0025),
            record("march", Some(128), 40.0, 0.001),
        ];
        let (equal_error, equal_time, exact) = derive(&records);
        // compute is the faster exact method; its error 0.003 is first reached by 64 steps.
        assert_eq!(exact, 2);
        let ee = equal_error.expect("64 steps reaches 0.003");
        assert_eq!((ee.record, ee.steps), (5, 64));
        assert!((ee.time_ratio - 20.0 / 8.0).abs() < 1e-12);
        // Within 8 ms: 8 and 16 steps; 16 has the lower error.
        let et = equal_time.expect("two settings are faster");
        assert_eq!((et.record, et.steps), (4, 16));
        assert!((et.error_ratio - 0.01 / 0.003).abs() < 1e-12);
    }

    #[test]
    fn nothing_derived_when_no_setting_qualifies() {
        let records = vec![
            record("exact", None, 1.0, 0.001),
            record("compute", None, 2.0, 0.001),
            record("march", Some(8), 3.0, 0.05),
        ];
        let (equal_error, equal_time, exact) = derive(&records);
        assert_eq!(exact, 0);
        assert!(equal_error.is_none() && equal_time.is_none());
    }

    #[test]
    fn crops_parse_or_say_what_is_wrong() {
        assert_eq!(parse_crop("1, 2,3,4"), Ok((1, 2, 3, 4)));
        for bad in ["1,2,3", "0,0,0,5", "a,b,c,d", "1,2,3,4,5", "-1,0,2,2"] {
            let e = parse_crop(bad).expect_err(bad);
            assert!(e.contains("X,Y,W,H"), "{bad}: {e}");
        }
    }

    #[test]
    fn frame_keys_change_with_the_frame_and_keep_plain_names() {
        let scene = scene::builtin::load("stacked-planes").unwrap();
        let a = frame_key("stacked planes/../x", &scene.frame(0.0));
        assert!(a.starts_with("stackedplanesx-"), "{a}");
        assert_eq!(a, frame_key("stacked planes/../x", &scene.frame(0.0)));
        let mut moved = scene.frame(0.0);
        moved.lights[0].position.x += 1e-3;
        assert_ne!(a, frame_key("stacked planes/../x", &moved));
    }
}
