//! The window drawn by the analytic CPU renderer (`view --renderer cpu`, and the default when
//! the only GPU adapter is a software rasterizer or there is none): each frame is rendered by
//! [`cpu::analytic::render`], tone-mapped by the scene's operator into 8-bit sRGB, and copied
//! into the window with `softbuffer` (no GPU or Vulkan driver involved).
//!
//! **Progressive** (`--progressive`): while something changes (the time runs, a key is held,
//! the camera is dragged), frames are rendered at 1/[`COARSE`] of the window's size in each
//! direction and drawn with nearest-neighbour pixels, 16 times less work; once nothing changes,
//! one full-resolution frame follows.

use std::num::NonZeroU32;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, anyhow};
use winit::window::Window;

/// The coarse frames' reduction per axis.
pub const COARSE: u32 = 4;

/// A window surface fed by the CPU renderer.
pub struct CpuView {
    // Declared before `_context`: the surface must be dropped first.
    surface: softbuffer::Surface<Arc<Window>, Arc<Window>>,
    _context: softbuffer::Context<Arc<Window>>,
    /// The last frame drawn at full resolution (for screenshots), with its size.
    pub last_full: Option<cpu::Image>,
    /// Whether the last frame drawn was a coarse one (a full one is owed).
    pub owes_full: bool,
}

impl CpuView {
    /// A surface for `window`.
    pub fn new(window: &Arc<Window>) -> anyhow::Result<CpuView> {
        let context = softbuffer::Context::new(Arc::clone(window))
            .map_err(|e| anyhow!("cannot draw into the window without a GPU: {e}"))?;
        let surface = softbuffer::Surface::new(&context, Arc::clone(window))
            .map_err(|e| anyhow!("cannot make a software surface for the window: {e}"))?;
        Ok(CpuView {
            surface,
            _context: context,
            last_full: None,
            owes_full: false,
        })
    }

    /// Renders `frame` at `width` × `height` (or 1/[`COARSE`] of it when `coarse`) with the
    /// analytic renderer and `method`, presents it, and returns the render time in ms.
    pub fn draw(
        &mut self,
        frame: &scene::Frame,
        width: u32,
        height: u32,
        method: scatter::Method,
        coarse: bool,
    ) -> anyhow::Result<f64> {
        let (Some(w), Some(h)) = (NonZeroU32::new(width), NonZeroU32::new(height)) else {
            return Ok(0.0);
        };
        let start = Instant::now();
        let (rw, rh) = if coarse {
            (width.div_ceil(COARSE), height.div_ceil(COARSE))
        } else {
            (width, height)
        };
        let image = render(frame, rw, rh, method)?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        self.surface
            .resize(w, h)
            .map_err(|e| anyhow!("cannot resize the window's buffer: {e}"))?;
        let mut buffer = self
            .surface
            .buffer_mut()
            .map_err(|e| anyhow!("cannot get the window's buffer: {e}"))?;
        pack(&image, &frame.tone_mapping, width, height, &mut buffer);
        buffer
            .present()
            .map_err(|e| anyhow!("cannot present the window's buffer: {e}"))
            .context("drawing the CPU renderer's frame")?;
        self.owes_full = coarse;
        if !coarse {
            self.last_full = Some(image);
        }
        Ok(ms)
    }
}

/// `frame` rendered at `width` × `height` by the analytic renderer with `method`.
pub fn render(
    frame: &scene::Frame,
    width: u32,
    height: u32,
    method: scatter::Method,
) -> anyhow::Result<cpu::Image> {
    let world = cpu::World::try_new(frame).map_err(|e| anyhow!("{e}"))?;
    let options = cpu::AnalyticOptions {
        method,
        ..Default::default()
    };
    Ok(cpu::analytic::render(&world, width as usize, height as usize, &options).0)
}

/// Tone-maps `image` and writes it into `out`, a `width` × `height` buffer of 0x00RRGGBB
/// pixels, scaling by nearest neighbour when the sizes differ.
pub fn pack(
    image: &cpu::Image,
    tone_mapping: &scene::ToneMapping,
    width: u32,
    height: u32,
    out: &mut [u32],
) {
    let rgb = image.to_rgb8(|p| tone_mapping.encode_u8(p));
    let (iw, ih) = (image.width.max(1), image.height.max(1));
    for y in 0..height as usize {
        let sy = (y * ih / height as usize).min(ih - 1);
        for x in 0..width as usize {
            let sx = (x * iw / width as usize).min(iw - 1);
            let i = 3 * (sy * image.width + sx);
            let pixel = if i + 2 < rgb.len() {
                (u32::from(rgb[i]) << 16) | (u32::from(rgb[i + 1]) << 8) | u32::from(rgb[i + 2])
            } else {
                0
            };
            out[y * width as usize + x] = pixel;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pack_tone_maps_and_scales_by_nearest_neighbour() {
        let mut image = cpu::Image::new(2, 1);
        image.rgb[0] = [0.0, 0.0, 0.0];
        image.rgb[1] = [100.0, 0.0, 0.0];
        let tm = scene::ToneMapping::default();
        let mut out = vec![7u32; 4 * 2];
        pack(&image, &tm, 4, 2, &mut out);
        let red = u32::from(tm.encode_u8([100.0, 0.0, 0.0])[0]) << 16;
        assert!(red > 0);
        // Each source pixel covers a 2 × 2 block.
        assert_eq!(out, vec![0, 0, red, red, 0, 0, red, red]);
    }
}
