//! The extinction field of a frame — one global medium and any number of bounded convex media —
//! and the exact optical depths and medium segments along any ray or segment.
//!
//! **Rule for several media** (the one both CPU renderers implement, and the GPU mirrors):
//! a point X belongs to the *first* listed bounded medium whose shape contains it; if none does,
//! it belongs to the global medium (or to clear space when there is no global medium). So a
//! bounded medium **replaces** the global medium inside it (it does not add to it), and where
//! bounded media overlap, the earlier one in the list wins. Built-in scenes do not overlap
//! bounded media; the rule only makes overlapping input well defined.
//!
//! The extinction field is then kt(X) = kt · ρ(X) of the medium owning X (ρ = 1 for a
//! homogeneous medium, the density of a height fog otherwise: docs/math.md §12), and the optical
//! depth of a segment [A, B] is τ(A, B) = Σ over its medium pieces of kt · length (homogeneous)
//! or kt · column (height fog, closed form), per RGB channel, computed exactly from the shapes'
//! ray intervals ([`scatter::ConvexShape::ray_interval`]).

use glam::DVec3;
use scatter::{ConvexShape, Medium};

/// Which medium owns a piece of a ray.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MediumId {
    /// The global medium (fills everything outside the bounded media).
    Global,
    /// The bounded medium at this index of [`MediaField::bounded`].
    Bounded(usize),
}

/// A piece of a ray `origin + x·dir` owned by one medium: x ∈ [`x_a`, `x_b`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Start, distance along the ray (scene units).
    pub x_a: f64,
    /// End, distance along the ray (scene units, may be +∞).
    pub x_b: f64,
    /// The owner.
    pub medium: MediumId,
}

/// A bounded medium: a convex shape filled with a medium (homogeneous or a height fog).
#[derive(Clone, Debug)]
pub struct BoundedMedium {
    /// The region, world units.
    pub shape: ConvexShape,
    /// What fills it.
    pub medium: Medium,
}

/// The media of a frame.
#[derive(Clone, Debug, Default)]
pub struct MediaField {
    /// The medium filling all space outside the bounded media; `None` is clear space.
    pub global: Option<Medium>,
    /// Bounded media, in priority order (the first containing a point owns it).
    pub bounded: Vec<BoundedMedium>,
}

impl MediaField {
    /// The medium of an owner, or `None` for clear space.
    pub fn medium(&self, id: MediumId) -> Option<&Medium> {
        match id {
            MediumId::Global => self.global.as_ref(),
            MediumId::Bounded(i) => Some(&self.bounded[i].medium),
        }
    }

    /// Whether the field has no medium at all (nothing to integrate).
    pub fn is_empty(&self) -> bool {
        self.global.is_none() && self.bounded.is_empty()
    }

    /// Appends to `out` the pieces of the ray `origin + x·dir` (|dir| = 1) for x in
    /// [`x0`, `x1`], in increasing x, each owned by one medium. Pieces of clear space (no global
    /// medium) are left out; pieces of zero length are left out. `x1` may be +∞.
    pub fn pieces(&self, origin: DVec3, dir: DVec3, x0: f64, x1: f64, out: &mut Vec<Piece>) {
        self.for_each_piece(origin, dir, x0, x1, |p| out.push(p));
    }

    /// Calls `f` with each piece of [`MediaField::pieces`], in order, without allocating when
    /// there are at most 16 bounded media.
    pub fn for_each_piece(
        &self,
        origin: DVec3,
        dir: DVec3,
        x0: f64,
        x1: f64,
        mut f: impl FnMut(Piece),
    ) {
        if !(x1 > x0) {
            return;
        }
        const EMPTY: (f64, f64) = (f64::INFINITY, f64::NEG_INFINITY);
        let n = self.bounded.len();
        let mut stack_ivs = [EMPTY; 16];
        let mut heap_ivs;
        let ivs: &mut [(f64, f64)] = if n <= 16 {
            &mut stack_ivs[..n]
        } else {
            heap_ivs = vec![EMPTY; n];
            &mut heap_ivs
        };
        // Intervals of every bounded medium, clipped to [x0, x1].
        let mut any = false;
        for (iv, b) in ivs.iter_mut().zip(&self.bounded) {
            if let Some((a, c)) = b.shape.ray_interval(origin, dir) {
                let (a, c) = (a.max(x0), c.min(x1));
                if c > a {
                    any = true;
                    *iv = (a, c);
                }
            }
        }
        if !any {
            if self.global.is_some() {
                f(Piece {
                    x_a: x0,
                    x_b: x1,
                    medium: MediumId::Global,
                });
            }
            return;
        }
        // Sweep the breakpoints in order; each elementary interval is owned by the first
        // medium whose interval covers it.
        let mut stack_cuts = [0.0f64; 34];
        let mut heap_cuts;
        let cuts: &mut [f64] = if n <= 16 {
            &mut stack_cuts[..2 * n + 2]
        } else {
            heap_cuts = vec![0.0; 2 * n + 2];
            &mut heap_cuts
        };
        let mut m = 0;
        for v in std::iter::once(x0)
            .chain(
                ivs.iter()
                    .filter(|iv| iv.1 > iv.0)
                    .flat_map(|iv| [iv.0, iv.1]),
            )
            .chain(std::iter::once(x1))
        {
            cuts[m] = v;
            m += 1;
        }
        let cuts = &mut cuts[..m];
        cuts.sort_unstable_by(f64::total_cmp);
        let mut pending: Option<Piece> = None;
        for i in 0..m - 1 {
            let (a, c) = (cuts[i], cuts[i + 1]);
            if !(c > a) {
                continue;
            }
            let owner = ivs
                .iter()
                .position(|&(s, e)| s <= a && c <= e)
                .map(MediumId::Bounded)
                .or(self.global.as_ref().map(|_| MediumId::Global));
            let Some(medium) = owner else {
                if let Some(p) = pending.take() {
                    f(p);
                }
                continue;
            };
            match &mut pending {
                Some(last) if last.medium == medium && last.x_b == a => last.x_b = c,
                _ => {
                    if let Some(p) = pending.take() {
                        f(p);
                    }
                    pending = Some(Piece {
                        x_a: a,
                        x_b: c,
                        medium,
                    });
                }
            }
        }
        if let Some(p) = pending {
            f(p);
        }
    }

    /// The optical depth per channel of the piece `p` of the ray `origin + x·dir` (|dir| = 1):
    /// kt · length for a homogeneous medium, kt · its column for a height fog
    /// ([`scatter::HeightFog::column`]); 0 for clear space.
    pub fn piece_depth(&self, origin: DVec3, dir: DVec3, p: &Piece) -> [f64; 3] {
        self.medium(p.medium).map_or([0.0; 3], |m| {
            m.optical_depth(origin + p.x_a * dir, dir, p.x_b - p.x_a)
        })
    }

    /// The optical depth τ per RGB channel of the segment [`a`, `b`] (exact, see the module
    /// documentation).
    pub fn optical_depth(&self, a: DVec3, b: DVec3) -> [f64; 3] {
        let d = b - a;
        let len = d.length();
        if !(len > 0.0) {
            return [0.0; 3];
        }
        let dir = d / len;
        let mut tau = [0.0; 3];
        self.for_each_piece(a, dir, 0.0, len, |p| {
            let t = self.piece_depth(a, dir, &p);
            for c in 0..3 {
                tau[c] += t[c];
            }
        });
        tau
    }

    /// The optical depth per channel of the path from `x` toward a light at infinity in the
    /// direction `toward` (unit): the bounded media it crosses, exactly, and the global medium
    /// only when it is a height fog (its column toward the sun is finite, ρ(X) H / toward_y).
    /// A homogeneous global medium does not attenuate it (the convention for directional
    /// lights, docs/scene-format.md: the global medium is a layer much thinner along the sun's
    /// path than along the view).
    pub fn sun_optical_depth(&self, x: DVec3, toward: DVec3) -> [f64; 3] {
        let mut tau = [0.0; 3];
        let global_fog = self.global.as_ref().is_some_and(|g| !g.is_homogeneous());
        if self.bounded.is_empty() && !global_fog {
            return tau;
        }
        self.for_each_piece(x, toward, 0.0, f64::INFINITY, |p| {
            if p.medium == MediumId::Global && !global_fog {
                return;
            }
            // kt = 0 over an unbounded piece adds nothing (Medium::optical_depth: not 0 · ∞).
            let t = self.piece_depth(x, toward, &p);
            for c in 0..3 {
                tau[c] += t[c];
            }
        });
        tau
    }

    /// Whether a medium of the field is a height fog.
    pub fn has_height_fog(&self) -> bool {
        self.global
            .iter()
            .chain(self.bounded.iter().map(|b| &b.medium))
            .any(|m| !m.is_homogeneous())
    }

    /// The optical depth of the ray `origin + x·dir` from x = 0 to `x`, per channel.
    pub fn optical_depth_along(&self, origin: DVec3, dir: DVec3, x: f64) -> [f64; 3] {
        self.optical_depth(origin, origin + x * dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use scatter::Phase;

    fn medium(kt: f64) -> Medium {
        Medium::new([kt; 3], [1.0; 3], Phase::Isotropic, [0.0; 3]).unwrap()
    }

    //   x: 0    1    2    3    4    5    6    7    8
    //      |----global----|==A(box 2..5)==|--global--|
    //                          |##B(sphere 4..6)##|
    // A is listed first, so A owns [3, 5] (its part of the overlap [4, 5]) and B owns [5, 6].
    fn field() -> MediaField {
        MediaField {
            global: Some(medium(0.1)),
            bounded: vec![
                BoundedMedium {
                    shape: ConvexShape::aabb(
                        DVec3::new(3.0, -1.0, -1.0),
                        DVec3::new(5.0, 1.0, 1.0),
                    )
                    .unwrap(),
                    medium: medium(1.0),
                },
                BoundedMedium {
                    shape: ConvexShape::sphere(DVec3::new(5.0, 0.0, 0.0), 1.0).unwrap(),
                    medium: medium(2.0),
                },
            ],
        }
    }

    #[test]
    fn pieces_follow_the_first_listed_rule() {
        let mut out = Vec::new();
        field().pieces(DVec3::ZERO, DVec3::X, 0.0, 8.0, &mut out);
        let got: Vec<(f64, f64, MediumId)> = out.iter().map(|p| (p.x_a, p.x_b, p.medium)).collect();
        assert_eq!(
            got,
            vec![
                (0.0, 3.0, MediumId::Global),
                (3.0, 5.0, MediumId::Bounded(0)),
                (5.0, 6.0, MediumId::Bounded(1)),
                (6.0, 8.0, MediumId::Global),
            ]
        );
    }

    #[test]
    fn optical_depth_sums_the_pieces() {
        let f = field();
        // 3·0.1 + 2·1 + 1·2 + 2·0.1 = 4.5; a few f64 additions of exact binary values plus the
        // sphere's root (exact here): 1e-12.
        let tau = f.optical_depth(DVec3::ZERO, DVec3::new(8.0, 0.0, 0.0));
        assert!((tau[0] - 4.5).abs() < 1e-12, "{tau:?}");
        // Symmetric in its end points.
        let back = f.optical_depth(DVec3::new(8.0, 0.0, 0.0), DVec3::ZERO);
        assert!((back[1] - 4.5).abs() < 1e-12);
        // Without a global medium, the gaps are clear.
        let clear = MediaField {
            global: None,
            bounded: f.bounded.clone(),
        };
        let tau = clear.optical_depth(DVec3::ZERO, DVec3::new(8.0, 0.0, 0.0));
        assert!((tau[2] - 4.0).abs() < 1e-12);
        let mut out = Vec::new();
        clear.pieces(DVec3::ZERO, DVec3::X, 0.0, f64::INFINITY, &mut out);
        assert_eq!(out.len(), 2);
        assert!(MediaField::default().is_empty());
    }

    #[test]
    fn a_ray_missing_every_bounded_medium_is_one_global_piece_to_infinity() {
        let mut out = Vec::new();
        field().pieces(
            DVec3::new(0.0, 5.0, 0.0),
            DVec3::X,
            0.0,
            f64::INFINITY,
            &mut out,
        );
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].medium, MediumId::Global);
        assert!(out[0].x_b.is_infinite());
    }
}
