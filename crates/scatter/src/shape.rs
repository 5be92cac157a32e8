//! Convex bounded media: box, sphere and convex polyhedron, with exact ray intervals.
//!
//! A bounded medium M fills a convex shape. Two quantities are needed (docs/math.md §6): the view
//! ray's interval inside M, and for each point X of that interval the length
//! r_M(X) = |[X, S] ∩ M| of the light path from the light S to X that lies inside M. Both come
//! from one routine, [`ConvexShape::ray_interval`]: a slab test for the box, the stable quadratic
//! for the sphere, and the intersection of half-spaces (Cyrus–Beck clipping) for the polyhedron.

use glam::DVec3;

use crate::ScatterError;

/// A convex region of space. The enum is open for pattern matching; the validated constructors
/// ([`ConvexShape::aabb`], [`ConvexShape::sphere`], [`ConvexShape::polyhedron`]) reject NaN,
/// infinite or degenerate input.
#[derive(Clone, Debug, PartialEq)]
pub enum ConvexShape {
    /// Axis-aligned box.
    Box {
        /// Lower corner, scene units.
        min: DVec3,
        /// Upper corner, scene units (≥ `min` componentwise).
        max: DVec3,
    },
    /// Ball.
    Sphere {
        /// Centre, scene units.
        center: DVec3,
        /// Radius, scene units (> 0).
        radius: f64,
    },
    /// Intersection of half-spaces n·x ≤ offset.
    Polyhedron {
        /// `(n, offset)`: outward unit normal and offset; a point x is inside when
        /// n·x ≤ offset for every plane.
        planes: Vec<(DVec3, f64)>,
    },
}

fn check_vec(field: &'static str, v: DVec3) -> Result<(), ScatterError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ScatterError::InvalidVector {
            field,
            x: v.x,
            y: v.y,
            z: v.z,
            requirement: "finite",
        })
    }
}

impl ConvexShape {
    /// A box from its corners; NaN/infinite corners or `min > max` on an axis are errors.
    /// A flat box (`min == max` on an axis) is allowed and has zero volume.
    pub fn aabb(min: DVec3, max: DVec3) -> Result<ConvexShape, ScatterError> {
        check_vec("min", min)?;
        check_vec("max", max)?;
        for axis in 0..3 {
            if min[axis] > max[axis] {
                return Err(ScatterError::InvertedBox {
                    axis,
                    min: min[axis],
                    max: max[axis],
                });
            }
        }
        Ok(ConvexShape::Box { min, max })
    }

    /// A sphere; a non-finite centre or a radius that is not finite and > 0 is an error.
    pub fn sphere(center: DVec3, radius: f64) -> Result<ConvexShape, ScatterError> {
        check_vec("center", center)?;
        if !(radius.is_finite() && radius > 0.0) {
            return Err(ScatterError::InvalidValue {
                field: "radius",
                value: radius,
                requirement: "finite and > 0",
            });
        }
        Ok(ConvexShape::Sphere { center, radius })
    }

    /// A convex polyhedron from planes `(normal, offset)` with the inside where
    /// normal·x ≤ offset. Normals need not be unit: each plane is rescaled to a unit normal.
    /// Fewer than 4 planes (never bounded), a zero or non-finite normal or a non-finite offset is
    /// an error. Boundedness and non-emptiness beyond that are the caller's responsibility (an
    /// empty polyhedron simply never intersects anything).
    pub fn polyhedron(planes: &[(DVec3, f64)]) -> Result<ConvexShape, ScatterError> {
        if planes.len() < 4 {
            return Err(ScatterError::TooFewPlanes {
                count: planes.len(),
            });
        }
        let mut out = Vec::with_capacity(planes.len());
        for (index, &(n, offset)) in planes.iter().enumerate() {
            if !n.is_finite() {
                return Err(ScatterError::InvalidPlane {
                    index,
                    reason: "normal is not finite",
                });
            }
            if !offset.is_finite() {
                return Err(ScatterError::InvalidPlane {
                    index,
                    reason: "offset is not finite",
                });
            }
            let len = n.length();
            if !(len > 0.0 && len.is_finite()) {
                return Err(ScatterError::InvalidPlane {
                    index,
                    reason: "normal is zero",
                });
            }
            out.push((n / len, offset / len));
        }
        Ok(ConvexShape::Polyhedron { planes: out })
    }

    /// The shape moved by `offset`.
    pub fn translated(&self, offset: DVec3) -> ConvexShape {
        match self {
            ConvexShape::Box { min, max } => ConvexShape::Box {
                min: *min + offset,
                max: *max + offset,
            },
            ConvexShape::Sphere { center, radius } => ConvexShape::Sphere {
                center: *center + offset,
                radius: *radius,
            },
            ConvexShape::Polyhedron { planes } => ConvexShape::Polyhedron {
                planes: planes
                    .iter()
                    .map(|&(n, d)| (n, d + n.dot(offset)))
                    .collect(),
            },
        }
    }

    /// The shape rotated about the origin by the rotation matrix `r`. A rotated box becomes a
    /// polyhedron of its six planes (rotating the half-space n·x ≤ d gives (Rn)·x ≤ d).
    pub fn rotated(&self, r: glam::DMat3) -> ConvexShape {
        match self {
            ConvexShape::Box { min, max } => ConvexShape::Polyhedron {
                planes: [
                    (DVec3::X, max.x),
                    (DVec3::NEG_X, -min.x),
                    (DVec3::Y, max.y),
                    (DVec3::NEG_Y, -min.y),
                    (DVec3::Z, max.z),
                    (DVec3::NEG_Z, -min.z),
                ]
                .into_iter()
                .map(|(n, d)| (r * n, d))
                .collect(),
            },
            ConvexShape::Sphere { center, radius } => ConvexShape::Sphere {
                center: r * *center,
                radius: *radius,
            },
            ConvexShape::Polyhedron { planes } => ConvexShape::Polyhedron {
                planes: planes.iter().map(|&(n, d)| (r * n, d)).collect(),
            },
        }
    }

    /// A sphere that contains the shape (`None` for a polyhedron, whose planes do not say
    /// its extent).
    pub fn bounding_sphere(&self) -> Option<(DVec3, f64)> {
        match self {
            ConvexShape::Box { min, max } => {
                Some((0.5 * (*min + *max), 0.5 * (*max - *min).length()))
            }
            ConvexShape::Sphere { center, radius } => Some((*center, *radius)),
            ConvexShape::Polyhedron { .. } => None,
        }
    }

    /// The parameter interval `(t_near, t_far)`, `0 <= t_near <= t_far`, of the ray
    /// `origin + t·dir` (t ≥ 0, in units of |dir|) that lies inside the shape, or `None` when the
    /// ray misses it. An origin inside gives `t_near = 0`. `t_far` may be infinite for an
    /// unbounded polyhedron.
    pub fn ray_interval(&self, origin: DVec3, dir: DVec3) -> Option<(f64, f64)> {
        let (t0, t1) = self.line_interval(origin, dir)?;
        let t0 = t0.max(0.0);
        if t1 >= t0 { Some((t0, t1)) } else { None }
    }

    /// The interval of the whole line `origin + t·dir`, t ∈ ℝ, inside the shape.
    fn line_interval(&self, origin: DVec3, dir: DVec3) -> Option<(f64, f64)> {
        match self {
            ConvexShape::Box { min, max } => {
                let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
                for axis in 0..3 {
                    let (o, d) = (origin[axis], dir[axis]);
                    if d == 0.0 {
                        if o < min[axis] || o > max[axis] {
                            return None;
                        }
                        continue;
                    }
                    let inv = 1.0 / d;
                    let (a, b) = ((min[axis] - o) * inv, (max[axis] - o) * inv);
                    let (a, b) = if a <= b { (a, b) } else { (b, a) };
                    t0 = t0.max(a);
                    t1 = t1.min(b);
                }
                (t0 <= t1).then_some((t0, t1))
            }
            ConvexShape::Sphere { center, radius } => {
                let oc = origin - *center;
                let a = dir.length_squared();
                if a.is_nan() || a <= 0.0 {
                    return (oc.length_squared() <= radius * radius)
                        .then_some((f64::NEG_INFINITY, f64::INFINITY));
                }
                let b = dir.dot(oc);
                // Discriminant as r² − |oc⊥|² (perpendicular distance), which keeps precision
                // for rays starting far away.
                let perp = oc - dir * (b / a);
                let disc = radius * radius - perp.length_squared();
                if disc < 0.0 {
                    return None;
                }
                let s = (disc * a).sqrt();
                // Stable roots: q = −(b + sign(b)·s).
                let q = -(b + s.copysign(b));
                if q == 0.0 {
                    return Some((0.0, 0.0));
                }
                let (r1, r2) = (q / a, (oc.length_squared() - radius * radius) / q);
                Some((r1.min(r2), r1.max(r2)))
            }
            ConvexShape::Polyhedron { planes } => {
                let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
                for &(n, offset) in planes {
                    let dn = n.dot(dir);
                    let dist = offset - n.dot(origin);
                    if dn == 0.0 {
                        if dist < 0.0 {
                            return None;
                        }
                        continue;
                    }
                    let t = dist / dn;
                    if dn > 0.0 {
                        t1 = t1.min(t);
                    } else {
                        t0 = t0.max(t);
                    }
                }
                (t0 <= t1).then_some((t0, t1))
            }
        }
    }

    /// Whether `p` is inside or on the boundary.
    pub fn contains(&self, p: DVec3) -> bool {
        match self {
            ConvexShape::Box { min, max } => p.cmpge(*min).all() && p.cmple(*max).all(),
            ConvexShape::Sphere { center, radius } => {
                (p - *center).length_squared() <= radius * radius
            }
            ConvexShape::Polyhedron { planes } => planes.iter().all(|&(n, o)| n.dot(p) <= o),
        }
    }

    /// Length of the segment [from, to] that lies inside the shape, |[from, to] ∩ M|. For a
    /// point X of a bounded medium and the light S this is the in-medium light path r_M(X) of
    /// docs/math.md §6.
    pub fn segment_length_inside(&self, from: DVec3, to: DVec3) -> f64 {
        let dir = to - from;
        let len = dir.length();
        if len.is_nan() || len <= 0.0 {
            return 0.0;
        }
        match self.line_interval(from, dir) {
            Some((t0, t1)) => (t1.min(1.0) - t0.max(0.0)).max(0.0) * len,
            None => 0.0,
        }
    }

    /// The paper's constant in-medium light path R for a light at `light` (docs/math.md §6): the
    /// mean of r_M(X) = |[X, S] ∩ M| over the medium's volume, on a 12³ grid of cell centres
    /// of the bounding box (those inside the shape). `None` for a polyhedron, whose extent is
    /// not stored (renderers then take r_M at the middle of each evaluated segment).
    pub fn mean_light_path(&self, light: DVec3) -> Option<f64> {
        let (lo, hi) = match self {
            ConvexShape::Box { min, max } => (*min, *max),
            ConvexShape::Sphere { center, radius } => (
                *center - DVec3::splat(*radius),
                *center + DVec3::splat(*radius),
            ),
            ConvexShape::Polyhedron { .. } => return None,
        };
        const N: usize = 12;
        let (mut sum, mut count) = (0.0, 0usize);
        for i in 0..N {
            for j in 0..N {
                for k in 0..N {
                    let f = DVec3::new(i as f64, j as f64, k as f64) + DVec3::splat(0.5);
                    let x = lo + (hi - lo) * f / N as f64;
                    if self.contains(x) {
                        sum += self.segment_length_inside(x, light);
                        count += 1;
                    }
                }
            }
        }
        (count > 0).then(|| sum / count as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_reject_bad_input() {
        assert!(matches!(
            ConvexShape::aabb(DVec3::ONE, DVec3::ZERO),
            Err(ScatterError::InvertedBox { axis: 0, .. })
        ));
        assert!(ConvexShape::aabb(DVec3::splat(f64::NAN), DVec3::ONE).is_err());
        assert!(matches!(
            ConvexShape::sphere(DVec3::ZERO, -1.0),
            Err(ScatterError::InvalidValue {
                field: "radius",
                ..
            })
        ));
        assert!(ConvexShape::sphere(DVec3::ZERO, f64::NAN).is_err());
        assert!(matches!(
            ConvexShape::polyhedron(&[(DVec3::X, 1.0); 3]),
            Err(ScatterError::TooFewPlanes { count: 3 })
        ));
        let mut planes = vec![(DVec3::X, 1.0); 4];
        planes[2].0 = DVec3::ZERO;
        assert!(matches!(
            ConvexShape::polyhedron(&planes),
            Err(ScatterError::InvalidPlane { index: 2, .. })
        ));
        planes[2] = (DVec3::Y, f64::INFINITY);
        assert!(matches!(
            ConvexShape::polyhedron(&planes),
            Err(ScatterError::InvalidPlane { index: 2, .. })
        ));
    }

    #[test]
    fn unit_shapes_give_known_intervals() {
        let b = ConvexShape::aabb(DVec3::splat(-1.0), DVec3::splat(1.0)).unwrap();
        let s = ConvexShape::sphere(DVec3::ZERO, 1.0).unwrap();
        // Cube as 6 planes with non-unit normals (rescaled by the constructor).
        let p = ConvexShape::polyhedron(&[
            (DVec3::X * 2.0, 2.0),
            (-DVec3::X, 1.0),
            (DVec3::Y, 1.0),
            (-DVec3::Y, 1.0),
            (DVec3::Z, 1.0),
            (-DVec3::Z * 3.0, 3.0),
        ])
        .unwrap();
        let o = DVec3::new(-3.0, 0.0, 0.0);
        for shape in [&b, &s, &p] {
            let (t0, t1) = shape.ray_interval(o, DVec3::X).unwrap();
            // Exact in binary floating point: 2 and 4 are representable and the formulas
            // involve one rounding each.
            assert!(
                (t0 - 2.0).abs() < 1e-14 && (t1 - 4.0).abs() < 1e-14,
                "{t0} {t1}"
            );
            assert!(shape.ray_interval(o, -DVec3::X).is_none());
            assert!(shape.contains(DVec3::ZERO));
            assert!(!shape.contains(o));
            let (t0, t1) = shape.ray_interval(DVec3::ZERO, DVec3::Y).unwrap();
            assert!(t0 == 0.0 && (t1 - 1.0).abs() < 1e-14);
        }
        // A ray missing the sphere but hitting the box corner region.
        let o = DVec3::new(-3.0, 0.95, 0.95);
        assert!(s.ray_interval(o, DVec3::X).is_none());
        assert!(b.ray_interval(o, DVec3::X).is_some());
    }

    #[test]
    fn mean_light_path_of_a_sphere_from_its_centre_is_three_quarters_of_the_radius() {
        // From the centre, r_M(X) = |X − c|, whose mean over a ball is 3R/4; the 12³ grid's
        // midpoint rule is within ~1% of it (cells straddling the surface).
        let ball = ConvexShape::sphere(DVec3::ZERO, 2.0).unwrap();
        let r = ball.mean_light_path(DVec3::ZERO).unwrap();
        assert!((r - 1.5).abs() < 0.02 * 1.5, "{r}");
        // A light far outside: r_M is the chord towards the light, between 0 and the diameter.
        let far = ball.mean_light_path(DVec3::new(100.0, 0.0, 0.0)).unwrap();
        assert!(far > 0.0 && far < 4.0, "{far}");
        let cube: Vec<(DVec3, f64)> = [DVec3::X, DVec3::Y, DVec3::Z]
            .into_iter()
            .flat_map(|n| [(n, 1.0), (-n, 1.0)])
            .collect();
        let poly = ConvexShape::polyhedron(&cube).unwrap();
        assert_eq!(poly.mean_light_path(DVec3::ZERO), None);
    }
}
