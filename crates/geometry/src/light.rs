//! Where a light's rays come from, as silhouettes and shadow volumes see it: a point S (point
//! and spot lights) or a direction (the sun, a light at infinity).
//!
//! In homogeneous coordinates the light is L = (ℓ, w): (S, 1) for a point light and (−t, 0)
//! for a directional light whose light travels along the unit vector t (ℓ = −t points toward
//! the light). Every predicate of [`crate::silhouette`] and [`crate::shadow`] is written once
//! in terms of L where it can be: a triangle with plane n·p = d faces the light when
//! n·ℓ > d·w, and a point P extruded away from the light goes to the point at infinity
//! (w·P − ℓ, 0), that is (P − S, 0) or (t, 0). A directional light's shadow plane is therefore
//! a triangle in projective space, A, B and the single far vertex (t, 0).

use glam::{DVec3, DVec4};

/// A light as the shadow geometry sees it (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightSource {
    /// A point light at S (world units): point and spot lights.
    Point(DVec3),
    /// A light at infinity whose light travels along this unit vector t (the sun).
    Directional(DVec3),
}

impl From<DVec3> for LightSource {
    fn from(position: DVec3) -> LightSource {
        LightSource::Point(position)
    }
}

impl Default for LightSource {
    fn default() -> Self {
        LightSource::Point(DVec3::ZERO)
    }
}

impl LightSource {
    /// L = (ℓ, w): (S, 1) or (−t, 0).
    #[inline]
    pub fn homogeneous(&self) -> DVec4 {
        match *self {
            LightSource::Point(s) => s.extend(1.0),
            LightSource::Directional(t) => (-t).extend(0.0),
        }
    }

    /// The point light's position, or `None` for a directional light.
    #[inline]
    pub fn point(&self) -> Option<DVec3> {
        match *self {
            LightSource::Point(s) => Some(s),
            LightSource::Directional(_) => None,
        }
    }

    /// Whether this is a light at infinity.
    #[inline]
    pub fn is_directional(&self) -> bool {
        matches!(self, LightSource::Directional(_))
    }

    /// The (unnormalised) direction from `x` toward the light: S − x, or −t.
    #[inline]
    pub fn toward(&self, x: DVec3) -> DVec3 {
        match *self {
            LightSource::Point(s) => s - x,
            LightSource::Directional(t) => -t,
        }
    }

    /// The direction in which the light leaves `x` going away from the light (the extrusion
    /// direction of a shadow volume at `x`): x − S, or t.
    #[inline]
    pub fn away(&self, x: DVec3) -> DVec3 {
        -self.toward(x)
    }

    /// Whether the plane n·p = d (`plane` = [n.x, n.y, n.z, d]) has the light strictly on its
    /// positive side: n·ℓ > d·w.
    #[inline]
    pub fn above(&self, plane: [f64; 4]) -> bool {
        let [x, y, z, d] = plane;
        match *self {
            LightSource::Point(s) => x * s.x + y * s.y + z * s.z > d,
            LightSource::Directional(t) => -(x * t.x + y * t.y + z * t.z) > 0.0,
        }
    }

    /// The same light for f64 bit-pattern hashing: the four components of L.
    pub fn bits(&self) -> [u64; 4] {
        self.homogeneous().to_array().map(f64::to_bits)
    }
}
