//! A screen-space binning of a light's flip surfaces, so that each pixel tests only the few
//! that can cover it. The surfaces themselves (shadow planes and the front caps of undrawn
//! casters, their crossings and their camera-prepared form) are stage 2 of the method and live
//! in [`geometry::flips`], which the GPU frame data builds from too; [`Flip`] is that type.
//!
//! **Binning.** Each flip surface is a convex polygon in homogeneous coordinates (the quad has
//! two vertices at infinity, w = 0). It is taken to view space, clipped to the half-space in
//! front of the camera (depth ≥ 0, Sutherland–Hodgman on homogeneous coordinates, which is exact
//! through points at infinity), projected, and its bounding rectangle (grown by one pixel for
//! rounding; a vertex on the camera plane extends it to the screen's edge in its direction)
//! bounds the tiles it may cover; of those, a tile is kept unless one edge of the projected
//! polygon separates it (a separating-axis test, with the same one-pixel margin). A pixel's ray can cross the surface only if the pixel's
//! tile is marked, so the per-pixel test over the tile's list is exact.

use glam::DVec3;

pub use geometry::flips::FlipSurface as Flip;
pub use geometry::shadow::CameraFlip;

/// Screen tiles with the flip surfaces that may cover each, prepared for the camera origin.
#[derive(Debug)]
pub struct Bins {
    tile: usize,
    tiles_x: usize,
    tiles_y: usize,
    /// `lists[ty * tiles_x + tx]` = the surfaces of that tile.
    lists: Vec<Vec<CameraFlip>>,
}

/// The camera's view of the screen, for binning.
#[derive(Clone, Copy, Debug)]
pub struct ScreenFrame {
    /// Camera position O.
    pub origin: DVec3,
    /// Unit right, up, forward.
    pub basis: (DVec3, DVec3, DVec3),
    /// tan(fov_y / 2).
    pub tan_half_fov: f64,
    /// Image size, pixels.
    pub width: usize,
    /// Image size, pixels.
    pub height: usize,
}

impl ScreenFrame {
    /// The screen frame of `camera` for a `width` × `height` image.
    pub fn new(camera: &scene::Camera, width: usize, height: usize) -> ScreenFrame {
        ScreenFrame {
            origin: camera.position(),
            basis: camera.basis(),
            tan_half_fov: (0.5 * camera.fov_y_deg().to_radians()).tan(),
            width,
            height,
        }
    }

    /// The pixel rectangle [x0, x1) × [y0, y1) that may contain the surface's projection, or
    /// `None` when it lies entirely behind the camera.
    fn pixel_rect(&self, flip: &Flip) -> Option<Footprint> {
        let (r, u, f) = self.basis;
        let (poly, n) = flip.polygon();
        // View coordinates (x right, y up, z = depth forward) and w.
        let mut input = [[0.0f64; 4]; 8];
        for (k, &(p, w)) in poly[..n].iter().enumerate() {
            let q = if w == 1.0 { p - self.origin } else { p };
            input[k] = [q.dot(r), q.dot(u), q.dot(f), w];
        }
        // Clip to z ≥ 0 (Sutherland–Hodgman, one plane).
        let mut out = [[0.0f64; 4]; 8];
        let mut m = 0;
        for k in 0..n {
            let (p, q) = (input[k], input[(k + 1) % n]);
            let (pin, qin) = (p[2] >= 0.0, q[2] >= 0.0);
            if pin {
                out[m] = p;
                m += 1;
            }
            if pin != qin {
                let t = p[2] / (p[2] - q[2]);
                out[m] = std::array::from_fn(|c| p[c] + t * (q[c] - p[c]));
                out[m][2] = 0.0;
                m += 1;
            }
        }
        if m == 0 {
            return None;
        }
        let aspect = self.width as f64 / self.height as f64;
        let (sx, sy) = (self.tan_half_fov * aspect, self.tan_half_fov);
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        let mut polygon = [[0.0f64; 2]; 8];
        for (k, v) in out[..m].iter().enumerate() {
            // NDC of the vertex; on the camera plane (z = 0) its image is at infinity in the
            // direction (x, y), or anywhere when it is the camera position itself.
            let (nx, ny) = if v[2] > 0.0 {
                (v[0] / (v[2] * sx), v[1] / (v[2] * sy))
            } else if v[0] == 0.0 && v[1] == 0.0 {
                return Some(Footprint::everywhere(self));
            } else {
                (
                    if v[0] == 0.0 {
                        0.0
                    } else {
                        v[0].signum() * f64::INFINITY
                    },
                    if v[1] == 0.0 {
                        0.0
                    } else {
                        v[1].signum() * f64::INFINITY
                    },
                )
            };
            let px = (nx + 1.0) * 0.5 * self.width as f64;
            let py = (1.0 - ny) * 0.5 * self.height as f64;
            polygon[k] = [px, py];
            x0 = x0.min(px);
            x1 = x1.max(px);
            y0 = y0.min(py);
            y1 = y1.max(py);
        }
        if x0.is_nan() || y0.is_nan() || x1.is_nan() || y1.is_nan() {
            return Some(Footprint::everywhere(self));
        }
        let finite = polygon[..m]
            .iter()
            .all(|p| p[0].is_finite() && p[1].is_finite());
        Some(Footprint {
            rect: (x0 - 1.0, x1 + 1.0, y0 - 1.0, y1 + 1.0),
            polygon: if finite { Some((polygon, m)) } else { None },
        })
    }
}

/// The screen footprint of a flip surface: a bounding rectangle in pixels (grown by one pixel)
/// and, when every projected vertex is finite, the projected convex polygon.
struct Footprint {
    rect: (f64, f64, f64, f64),
    polygon: Option<([[f64; 2]; 8], usize)>,
}

impl Footprint {
    fn everywhere(screen: &ScreenFrame) -> Footprint {
        Footprint {
            rect: (0.0, screen.width as f64, 0.0, screen.height as f64),
            polygon: None,
        }
    }

    /// Whether the polygon may overlap the rectangle [x0, x1] × [y0, y1] (separating axes:
    /// the rectangle's axes are covered by the bounding rectangle, and here each polygon edge's
    /// normal). `margin` (pixels) grows the polygon for rounding. Conservative for degenerate
    /// polygons (no edge test).
    fn overlaps(&self, x0: f64, x1: f64, y0: f64, y1: f64, margin: f64) -> bool {
        let Some((poly, m)) = &self.polygon else {
            return true;
        };
        let m = *m;
        if m < 3 {
            return true;
        }
        let mut area = 0.0;
        for k in 0..m {
            let (p, q) = (poly[k], poly[(k + 1) % m]);
            area += p[0] * q[1] - q[0] * p[1];
        }
        if !(area.abs() > 1e-9) {
            return true;
        }
        let orient = area.signum();
        let corners = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
        for k in 0..m {
            let (p, q) = (poly[k], poly[(k + 1) % m]);
            let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
            let len = (ex * ex + ey * ey).sqrt();
            if !(len > 0.0) {
                continue;
            }
            // Outward distance of each corner from the edge's line (positive = outside).
            let outside = corners.iter().all(|c| {
                let cross = ex * (c[1] - p[1]) - ey * (c[0] - p[0]);
                -orient * cross / len > margin
            });
            if outside {
                return false;
            }
        }
        true
    }
}

impl Bins {
    /// Bins `flips` into square tiles of `tile` pixels.
    pub fn new(screen: &ScreenFrame, flips: &[Flip], tile: usize) -> Bins {
        let tile = tile.max(1);
        let tiles_x = screen.width.div_ceil(tile);
        let tiles_y = screen.height.div_ceil(tile);
        let mut lists = vec![Vec::new(); tiles_x * tiles_y];
        for flip in flips {
            let Some(footprint) = screen.pixel_rect(flip) else {
                continue;
            };
            let (x0, x1, y0, y1) = footprint.rect;
            let prepared = flip.prepared(screen.origin);
            if x1 < 0.0 || y1 < 0.0 || x0 > screen.width as f64 || y0 > screen.height as f64 {
                continue;
            }
            let clamp_x = |v: f64| (v.max(0.0) / tile as f64).min((tiles_x - 1) as f64) as usize;
            let clamp_y = |v: f64| (v.max(0.0) / tile as f64).min((tiles_y - 1) as f64) as usize;
            for ty in clamp_y(y0)..=clamp_y(y1) {
                for tx in clamp_x(x0)..=clamp_x(x1) {
                    let (tx0, ty0) = ((tx * tile) as f64, (ty * tile) as f64);
                    if footprint.overlaps(tx0, tx0 + tile as f64, ty0, ty0 + tile as f64, 1.0) {
                        lists[ty * tiles_x + tx].push(prepared);
                    }
                }
            }
        }
        Bins {
            tile,
            tiles_x,
            tiles_y,
            lists,
        }
    }

    /// The surfaces that may cover pixel (`x`, `y`).
    #[inline]
    pub fn at(&self, x: usize, y: usize) -> &[CameraFlip] {
        let (tx, ty) = (
            (x / self.tile).min(self.tiles_x - 1),
            (y / self.tile).min(self.tiles_y - 1),
        );
        &self.lists[ty * self.tiles_x + tx]
    }

    /// Total number of (tile, surface) entries: a measure of the binning's work.
    pub fn entries(&self) -> usize {
        self.lists.iter().map(Vec::len).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn binning_never_loses_a_crossing() {
        // Random shadow-plane quads and undrawn-cap triangles around and behind a camera,
        // some passing through the camera plane: every crossing that the brute-force test over
        // all surfaces finds for a pixel's primary ray is also in that pixel's tile list.
        let camera = scene::Camera::new(
            DVec3::new(0.0, 1.0, 4.0),
            DVec3::new(0.3, 0.8, 0.0),
            DVec3::Y,
            55.0,
            [64, 48],
            0.05,
            100.0,
        )
        .unwrap();
        let (w, h) = (64usize, 48usize);
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
        let mut v = |s: f64| {
            DVec3::new(
                rng.random_range(-s..s),
                rng.random_range(-s..s),
                rng.random_range(-s..s),
            )
        };
        let mut flips = Vec::new();
        for _ in 0..200 {
            let light = DVec3::new(0.0, 3.0, 0.0) + v(3.0);
            let (a, b) = (light + v(2.0), light + v(2.0));
            let n = (a - light).cross(b - light).normalize();
            flips.push(Flip::Plane(geometry::shadow::ShadowPlane {
                a,
                b,
                light: light.into(),
                normal: n,
                vertices: [0, 1],
                caster: 0,
            }));
            let p0 = DVec3::new(0.0, 1.0, 2.0) + v(4.0);
            flips.push(Flip::Cap {
                p: [p0, p0 + v(1.5), p0 + v(1.5)],
                light: light.into(),
            });
        }
        let screen = ScreenFrame::new(&camera, w, h);
        let bins = Bins::new(&screen, &flips, 8);
        let mut total = 0;
        for y in 0..h {
            for x in 0..w {
                let ray = camera.primary_ray(x as u32, y as u32, w as u32, h as u32);
                let all: Vec<(f64, i32)> = flips
                    .iter()
                    .filter_map(|f| f.crossing(ray.origin, ray.direction))
                    .collect();
                let mut binned: Vec<(f64, i32)> = bins
                    .at(x, y)
                    .iter()
                    .filter_map(|f| f.crossing(ray.direction))
                    .collect();
                assert_eq!(all.len(), binned.len(), "pixel ({x}, {y})");
                // Same crossings, same signs; distances agree to f64 rounding of the two
                // algebraically equal forms (relative 1e-9 is far below any geometric scale).
                let mut all = all;
                all.sort_by(|a, b| a.0.total_cmp(&b.0));
                binned.sort_by(|a, b| a.0.total_cmp(&b.0));
                for (p, q) in all.iter().zip(&binned) {
                    assert_eq!(p.1, q.1);
                    assert!((p.0 - q.0).abs() <= 1e-9 * p.0.max(1.0), "{p:?} {q:?}");
                }
                total += all.len();
            }
        }
        assert!(total > 1000, "the random surfaces cross few rays ({total})");
        // The binning must actually cull: fewer entries than every surface in every tile.
        assert!(bins.entries() < flips.len() * (w / 8) * (h / 8) / 2);
    }
}
