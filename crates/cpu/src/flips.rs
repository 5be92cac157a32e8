//! The surfaces across which a view ray changes its shadow count for one light ("flip
//! surfaces"), their exact ray crossings, and a screen-space binning of them so each pixel
//! tests only the few that can cover it.
//!
//! Two kinds, both oriented by a normal `n` that points to the **lit** side:
//! * **shadow planes**: for a silhouette edge A→B of a caster seen from the light S, the
//!   semi-infinite quad {S + λ(P − S) : P ∈ [A, B], λ ≥ 1} (its far edge at infinity, w = 0);
//! * **front caps of undrawn casters**: a light-facing triangle of a caster that is not drawn
//!   (a spot's open cone): a view ray may pass through it, and crossing it from the light's side
//!   enters shadow. (A drawn caster cannot be crossed before the visible point: the view ray
//!   stops at the first drawn surface.)
//!
//! A crossing at distance x along the ray with ω·n < 0 goes from the lit to the shadowed side:
//! walking toward the camera, the count decreases there; with ω·n > 0 it increases.
//!
//! **Binning.** Each flip surface is a convex polygon in homogeneous coordinates (the quad has
//! two vertices at infinity, w = 0). It is taken to view space, clipped to the half-space in
//! front of the camera (depth ≥ 0, Sutherland–Hodgman on homogeneous coordinates, which is exact
//! through points at infinity), projected, and its bounding rectangle (grown by one pixel for
//! rounding; a vertex on the camera plane extends it to the screen's edge in its direction)
//! marks the screen tiles it may cover. A pixel's ray can cross the surface only if the pixel's
//! tile is marked, so the per-pixel test over the tile's list is exact.

use glam::DVec3;

/// A surface whose crossing flips the shadow count, with its lit-side normal.
#[derive(Clone, Copy, Debug)]
pub enum Flip {
    /// A shadow plane (`geometry`): the semi-infinite quad behind a silhouette edge.
    Quad(geometry::shadow::ShadowPlane),
    /// A light-facing triangle of an undrawn caster.
    Tri {
        /// Corners, world units.
        p: [DVec3; 3],
        /// The light S (the triangle faces it).
        light: DVec3,
    },
}

impl Flip {
    /// The crossing distance x > 0 of the ray `o + x·w`, and +1 when it enters shadow (walking
    /// away from the camera) or −1 when it leaves, or `None`.
    #[inline]
    pub fn crossing(&self, o: DVec3, w: DVec3) -> Option<(f64, i32)> {
        // geometry's predicates: watertight across planes (and triangles) sharing an edge line.
        let (x, sign) = match self {
            Flip::Quad(plane) => {
                let (x, entering) = geometry::shadow::crossing(plane, o, w)?;
                (x, if entering { 1 } else { -1 })
            }
            Flip::Tri { p, light } => {
                // The triangle's front (its winding normal) faces the light: moving along the
                // normal goes from the shadowed back to the lit front, i.e. leaves shadow.
                let (x, along_normal) = geometry::shadow::triangle_crossing(*light, *p, o, w)?;
                (x, if along_normal { -1 } else { 1 })
            }
        };
        (x > 0.0 && x.is_finite()).then_some((x, sign))
    }

    /// The surface as a homogeneous polygon (xyz, w): w = 1 for points, w = 0 for the quad's
    /// far vertices (directions).
    fn polygon(&self) -> ([(DVec3, f64); 4], usize) {
        match *self {
            Flip::Quad(q) => {
                let (a, b, s) = (q.a, q.b, q.light);
                ([(a, 1.0), (b, 1.0), (b - s, 0.0), (a - s, 0.0)], 4)
            }
            Flip::Tri { p, .. } => ([(p[0], 1.0), (p[1], 1.0), (p[2], 1.0), (p[2], 1.0)], 3),
        }
    }
}

/// Screen tiles with the flip surfaces that may cover each.
#[derive(Debug)]
pub struct Bins {
    tile: usize,
    tiles_x: usize,
    tiles_y: usize,
    /// `lists[ty * tiles_x + tx]` = the surfaces of that tile.
    lists: Vec<Vec<Flip>>,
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
    fn pixel_rect(&self, flip: &Flip) -> Option<(f64, f64, f64, f64)> {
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
        for v in &out[..m] {
            // NDC of the vertex; on the camera plane (z = 0) its image is at infinity in the
            // direction (x, y), or anywhere when it is the camera position itself.
            let (nx, ny) = if v[2] > 0.0 {
                (v[0] / (v[2] * sx), v[1] / (v[2] * sy))
            } else if v[0] == 0.0 && v[1] == 0.0 {
                return Some((0.0, self.width as f64, 0.0, self.height as f64));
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
            x0 = x0.min(px);
            x1 = x1.max(px);
            y0 = y0.min(py);
            y1 = y1.max(py);
        }
        if x0.is_nan() || y0.is_nan() || x1.is_nan() || y1.is_nan() {
            return Some((0.0, self.width as f64, 0.0, self.height as f64));
        }
        Some((x0 - 1.0, x1 + 1.0, y0 - 1.0, y1 + 1.0))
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
            let Some((x0, x1, y0, y1)) = screen.pixel_rect(flip) else {
                continue;
            };
            if x1 < 0.0 || y1 < 0.0 || x0 > screen.width as f64 || y0 > screen.height as f64 {
                continue;
            }
            let clamp_x = |v: f64| (v.max(0.0) / tile as f64).min((tiles_x - 1) as f64) as usize;
            let clamp_y = |v: f64| (v.max(0.0) / tile as f64).min((tiles_y - 1) as f64) as usize;
            for ty in clamp_y(y0)..=clamp_y(y1) {
                for tx in clamp_x(x0)..=clamp_x(x1) {
                    lists[ty * tiles_x + tx].push(*flip);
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
    pub fn at(&self, x: usize, y: usize) -> &[Flip] {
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
