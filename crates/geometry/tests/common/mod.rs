//! A test oracle shared by the shadow-plane tests: every crossing of a ray with a set of
//! shadow planes, sorted along the ray, by the exact predicate [`geometry::shadow::crossing`].

use geometry::ShadowPlane;
use glam::DVec3;

/// How a ray crosses a shadow plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// Ray parameter of the crossing point O + tD.
    pub t: f64,
    /// Index of the plane in the slice given to [`plane_crossings`].
    pub plane: u32,
    /// True when the ray enters shadow here (it runs against the plane normal).
    pub entering: bool,
}

/// All crossings of the ray `origin + t·direction`, `t_min ≤ t ≤ t_max`, with the planes'
/// semi-infinite quads, sorted by t (ties by plane index), written to `out` (cleared first).
/// `direction` need not be unit length; t is in units of it.
pub fn plane_crossings(
    planes: &[ShadowPlane],
    origin: DVec3,
    direction: DVec3,
    t_min: f64,
    t_max: f64,
    out: &mut Vec<Crossing>,
) {
    out.clear();
    for (i, p) in planes.iter().enumerate() {
        if let Some((t, entering)) = geometry::shadow::crossing(p, origin, direction)
            && t >= t_min
            && t <= t_max
        {
            out.push(Crossing {
                t,
                plane: i as u32,
                entering,
            });
        }
    }
    out.sort_by(|x, y| x.t.total_cmp(&y.t).then(x.plane.cmp(&y.plane)));
}
