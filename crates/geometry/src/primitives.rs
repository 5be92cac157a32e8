//! Procedural meshes: UV sphere, box, cylinder, pen, torus, slab and an open cone.
//!
//! Every primitive except [`cone_open`] is a closed, edge-connected 2-manifold with shared
//! vertices (no duplicated seam vertices), counter-clockwise triangles seen from outside
//! (outward front faces). All are centred on or based at the origin with their axis along +Z:
//!
//! | primitive | vertices | triangles | genus |
//! |---|---|---|---|
//! | [`uv_sphere`]`(r, s, k)` | s(k−1) + 2 | 2s(k−1) | 0 |
//! | [`cuboid`]`(half)` | 8 | 12 | 0 |
//! | [`slab`]`(w, d, t)` | 8 | 12 | 0 |
//! | [`cylinder`]`(r, hh, s)` | 2s + 2 | 4s | 0 |
//! | [`pen`]`(r, body, tip, s)` | 2s + 2 | 4s | 0 |
//! | [`torus`]`(R, r, M, m)` | Mm | 2Mm | 1 |
//! | [`cone_open`]`(half_angle, length, s)` | s + 1 | s | open (one boundary loop of s edges) |
//!
//! A UV sphere's latitude bands are isosceles trapezoids, so both triangles of a band quad are
//! coplanar: a light on the sphere's axis sees a silhouette of exactly one latitude circle,
//! `segments` edges. `uv_sphere(r, 32, k)` thus gives the 32-edge silhouette of the paper's
//! Fig. 7 (Biri et al. 2006, §6) for a light on its axis.
//!
//! The open cone is the paper's spot-light builder ("the spot light is obtained by adding a
//! cone above our point light", §6): its front faces point inward, toward its axis, so a point
//! light on the axis strictly between apex and rim faces every triangle and the rim is the
//! silhouette (see `silhouette` for the rule on open meshes).

use std::f32::consts::TAU;

use glam::Vec3;

use crate::mesh::Mesh;

/// A primitive parameter out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{primitive}: parameter `{parameter}` = {value} must be {requirement}")]
pub struct PrimitiveError {
    /// The primitive being built.
    pub primitive: &'static str,
    /// The parameter's name.
    pub parameter: &'static str,
    /// The value given.
    pub value: f64,
    /// What the value must be.
    pub requirement: &'static str,
}

fn positive(
    primitive: &'static str,
    parameter: &'static str,
    v: f32,
) -> Result<(), PrimitiveError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(PrimitiveError {
            primitive,
            parameter,
            value: v as f64,
            requirement: "finite and > 0",
        })
    }
}

fn at_least(
    primitive: &'static str,
    parameter: &'static str,
    v: u32,
    min: u32,
    requirement: &'static str,
) -> Result<(), PrimitiveError> {
    if v >= min && v <= 1 << 20 {
        Ok(())
    } else {
        Err(PrimitiveError {
            primitive,
            parameter,
            value: v as f64,
            requirement,
        })
    }
}

fn ring(radius: f32, z: f32, segments: u32) -> impl Iterator<Item = Vec3> {
    (0..segments).map(move |j| {
        let phi = TAU * j as f32 / segments as f32;
        Vec3::new(radius * phi.cos(), radius * phi.sin(), z)
    })
}

/// Side quads between two rings of `s` vertices starting at `lower` and `upper` (`upper` above
/// `lower` along +Z, both counter-clockwise seen from +Z), outward-facing.
fn ring_band(triangles: &mut Vec<[u32; 3]>, lower: u32, upper: u32, s: u32) {
    for j in 0..s {
        let k = (j + 1) % s;
        triangles.push([lower + j, lower + k, upper + k]);
        triangles.push([lower + j, upper + k, upper + j]);
    }
}

/// A fan from `centre` to a ring of `s` vertices starting at `first`; `up` gives a fan whose
/// front faces +Z, otherwise −Z.
fn fan(triangles: &mut Vec<[u32; 3]>, centre: u32, first: u32, s: u32, up: bool) {
    for j in 0..s {
        let k = (j + 1) % s;
        if up {
            triangles.push([centre, first + j, first + k]);
        } else {
            triangles.push([centre, first + k, first + j]);
        }
    }
}

/// A UV sphere of `radius` centred at the origin, poles on ±Z: `segments` ≥ 3 vertices per
/// latitude circle and `rings` ≥ 2 latitude bands (so `rings − 1` circles plus two poles).
pub fn uv_sphere(radius: f32, segments: u32, rings: u32) -> Result<Mesh, PrimitiveError> {
    positive("uv_sphere", "radius", radius)?;
    at_least("uv_sphere", "segments", segments, 3, "between 3 and 2^20")?;
    at_least("uv_sphere", "rings", rings, 2, "between 2 and 2^20")?;
    let mut positions = vec![Vec3::new(0.0, 0.0, radius)];
    for i in 1..rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        positions.extend(ring(radius * theta.sin(), radius * theta.cos(), segments));
    }
    positions.push(Vec3::new(0.0, 0.0, -radius));
    let south = positions.len() as u32 - 1;
    let circle = |i: u32| 1 + (i - 1) * segments;
    let mut triangles = Vec::with_capacity((2 * segments * (rings - 1)) as usize);
    fan(&mut triangles, 0, circle(1), segments, true);
    for i in 1..rings - 1 {
        // Circle i is above circle i + 1.
        ring_band(&mut triangles, circle(i + 1), circle(i), segments);
    }
    fan(&mut triangles, south, circle(rings - 1), segments, false);
    Ok(Mesh {
        positions,
        triangles,
    })
}

/// A box centred at the origin with the given half extents (world units, each > 0): 8 shared
/// vertices, 12 triangles. (`box` is a Rust keyword, hence the name.)
pub fn cuboid(half_extents: Vec3) -> Result<Mesh, PrimitiveError> {
    positive("cuboid", "half_extents.x", half_extents.x)?;
    positive("cuboid", "half_extents.y", half_extents.y)?;
    positive("cuboid", "half_extents.z", half_extents.z)?;
    // Vertex i has bit a set when its coordinate on axis a is +half.
    let positions = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            ) * half_extents
        })
        .collect();
    let mut triangles = Vec::with_capacity(12);
    for a in 0..3 {
        let (u, v) = ((a + 1) % 3, (a + 2) % 3);
        for side in [0u32, 1] {
            let corner = |cu: u32, cv: u32| (side << a) | (cu << u) | (cv << v);
            // (−,−), (+,−), (+,+), (−,+) is counter-clockwise about e_u × e_v = e_a.
            let mut quad = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
            if side == 0 {
                quad.reverse();
            }
            triangles.push([quad[0], quad[1], quad[2]]);
            triangles.push([quad[0], quad[2], quad[3]]);
        }
    }
    Ok(Mesh {
        positions,
        triangles,
    })
}

/// A thin slab: a box `width` (x) by `depth` (y) by `thickness` (z), centred at the origin.
pub fn slab(width: f32, depth: f32, thickness: f32) -> Result<Mesh, PrimitiveError> {
    positive("slab", "width", width)?;
    positive("slab", "depth", depth)?;
    positive("slab", "thickness", thickness)?;
    cuboid(0.5 * Vec3::new(width, depth, thickness))
}

/// A closed cylinder of `radius` around Z, from z = −`half_height` to +`half_height`, with
/// `segments` ≥ 3 sides and flat caps fanned from a centre vertex.
pub fn cylinder(radius: f32, half_height: f32, segments: u32) -> Result<Mesh, PrimitiveError> {
    positive("cylinder", "radius", radius)?;
    positive("cylinder", "half_height", half_height)?;
    at_least("cylinder", "segments", segments, 3, "between 3 and 2^20")?;
    let mut positions = vec![
        Vec3::new(0.0, 0.0, -half_height),
        Vec3::new(0.0, 0.0, half_height),
    ];
    positions.extend(ring(radius, -half_height, segments));
    positions.extend(ring(radius, half_height, segments));
    let (bottom, top) = (2, 2 + segments);
    let mut triangles = Vec::with_capacity(4 * segments as usize);
    fan(&mut triangles, 0, bottom, segments, false);
    ring_band(&mut triangles, bottom, top, segments);
    fan(&mut triangles, 1, top, segments, true);
    Ok(Mesh {
        positions,
        triangles,
    })
}

/// A "pen": a cylinder of `radius` from z = 0 (flat cap) to z = `body_length`, ending in a cone
/// tip whose apex is at z = `body_length + tip_length`; `segments` ≥ 3 sides.
pub fn pen(
    radius: f32,
    body_length: f32,
    tip_length: f32,
    segments: u32,
) -> Result<Mesh, PrimitiveError> {
    positive("pen", "radius", radius)?;
    positive("pen", "body_length", body_length)?;
    positive("pen", "tip_length", tip_length)?;
    at_least("pen", "segments", segments, 3, "between 3 and 2^20")?;
    let mut positions = vec![Vec3::ZERO];
    positions.extend(ring(radius, 0.0, segments));
    positions.extend(ring(radius, body_length, segments));
    positions.push(Vec3::new(0.0, 0.0, body_length + tip_length));
    let (bottom, top, apex) = (1, 1 + segments, 1 + 2 * segments);
    let mut triangles = Vec::with_capacity(4 * segments as usize);
    fan(&mut triangles, 0, bottom, segments, false);
    ring_band(&mut triangles, bottom, top, segments);
    fan(&mut triangles, apex, top, segments, true);
    Ok(Mesh {
        positions,
        triangles,
    })
}

/// A torus around Z in the XY plane: tube centre circle of `major_radius`, tube radius
/// `minor_radius` (< `major_radius`), `major_segments` ≥ 3 around Z and `minor_segments` ≥ 3
/// around the tube.
pub fn torus(
    major_radius: f32,
    minor_radius: f32,
    major_segments: u32,
    minor_segments: u32,
) -> Result<Mesh, PrimitiveError> {
    positive("torus", "major_radius", major_radius)?;
    positive("torus", "minor_radius", minor_radius)?;
    if minor_radius >= major_radius {
        return Err(PrimitiveError {
            primitive: "torus",
            parameter: "minor_radius",
            value: minor_radius as f64,
            requirement: "smaller than major_radius (else the tube self-intersects)",
        });
    }
    at_least(
        "torus",
        "major_segments",
        major_segments,
        3,
        "between 3 and 2^20",
    )?;
    at_least(
        "torus",
        "minor_segments",
        minor_segments,
        3,
        "between 3 and 2^20",
    )?;
    let (big, small) = (major_segments, minor_segments);
    let mut positions = Vec::with_capacity((big * small) as usize);
    for i in 0..big {
        let phi = TAU * i as f32 / big as f32;
        for j in 0..small {
            let psi = TAU * j as f32 / small as f32;
            let rho = major_radius + minor_radius * psi.cos();
            positions.push(Vec3::new(
                rho * phi.cos(),
                rho * phi.sin(),
                minor_radius * psi.sin(),
            ));
        }
    }
    let index = |i: u32, j: u32| (i % big) * small + (j % small);
    let mut triangles = Vec::with_capacity((2 * big * small) as usize);
    for i in 0..big {
        for j in 0..small {
            // ∂/∂φ × ∂/∂ψ points out of the tube, so (i,j) (i+1,j) (i+1,j+1) is outward CCW.
            triangles.push([index(i, j), index(i + 1, j), index(i + 1, j + 1)]);
            triangles.push([index(i, j), index(i + 1, j + 1), index(i, j + 1)]);
        }
    }
    Ok(Mesh {
        positions,
        triangles,
    })
}

/// A cone open at its base: apex at the origin, axis +Z, rim circle at z = `length` of radius
/// `length · tan(half_angle)` (`half_angle` in radians, in (0, π/2)), `segments` ≥ 3 sides.
///
/// Front faces point inward, toward the axis: a point light on the axis at 0 < z < `length`
/// faces every triangle, and the rim (`segments` boundary edges) is its silhouette, so the
/// cone turns a point light into a spot light of that half angle (for a light at the apex;
/// slightly wider for a light in front of it). A light exactly at the apex lies in every
/// triangle's plane and has no defined silhouette: keep it strictly inside.
pub fn cone_open(half_angle: f32, length: f32, segments: u32) -> Result<Mesh, PrimitiveError> {
    if !(half_angle.is_finite() && half_angle > 0.0 && half_angle < std::f32::consts::FRAC_PI_2) {
        return Err(PrimitiveError {
            primitive: "cone_open",
            parameter: "half_angle",
            value: half_angle as f64,
            requirement: "in (0, π/2) radians",
        });
    }
    positive("cone_open", "length", length)?;
    at_least("cone_open", "segments", segments, 3, "between 3 and 2^20")?;
    let mut positions = vec![Vec3::ZERO];
    positions.extend(ring(length * half_angle.tan(), length, segments));
    let mut triangles = Vec::with_capacity(segments as usize);
    // Seen from the axis (inside), apex → rim_j → rim_{j+1} is counter-clockwise.
    for j in 0..segments {
        triangles.push([0, 1 + j, 1 + (j + 1) % segments]);
    }
    Ok(Mesh {
        positions,
        triangles,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed volume by the divergence theorem; positive for outward CCW triangles.
    fn signed_volume(mesh: &Mesh) -> f64 {
        (0..mesh.triangles.len())
            .map(|t| {
                let [a, b, c] = mesh.corners(t).map(|p| p.as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    #[test]
    fn closed_primitives_have_positive_volume_near_the_analytic_one() {
        use std::f64::consts::PI;
        // (mesh, analytic volume of the smooth shape, relative tolerance). Polygonal shapes are
        // inscribed, so their volume is smaller; the tolerance bounds the chord deficit at
        // these resolutions (about (2π/s)²/6 per angular direction).
        let cases = [
            (uv_sphere(1.0, 64, 32).unwrap(), 4.0 / 3.0 * PI, 0.01),
            (cuboid(Vec3::new(1.0, 2.0, 3.0)).unwrap(), 48.0, 1e-6),
            (slab(4.0, 2.0, 0.1).unwrap(), 0.8, 1e-6),
            (cylinder(1.0, 1.0, 128).unwrap(), 2.0 * PI, 0.001),
            (
                pen(1.0, 2.0, 1.0, 128).unwrap(),
                PI * (2.0 + 1.0 / 3.0),
                0.001,
            ),
            (
                torus(2.0, 0.5, 128, 64).unwrap(),
                2.0 * PI * PI * 2.0 * 0.25,
                0.003,
            ),
        ];
        for (i, (mesh, exact, tol)) in cases.iter().enumerate() {
            let v = signed_volume(mesh);
            assert!(
                v > 0.0,
                "case {i}: volume {v} should be positive (outward faces)"
            );
            assert!(
                ((v - exact) / exact).abs() < *tol,
                "case {i}: {v} vs {exact}"
            );
        }
    }

    #[test]
    fn closed_primitives_are_shared_vertex_manifolds_of_the_right_genus() {
        let cases = [
            (uv_sphere(1.0, 32, 16).unwrap(), 0),
            (uv_sphere(0.5, 3, 2).unwrap(), 0),
            (cuboid(Vec3::ONE).unwrap(), 0),
            (slab(1.0, 1.0, 0.01).unwrap(), 0),
            (cylinder(1.0, 1.0, 5).unwrap(), 0),
            (pen(1.0, 2.0, 1.0, 7).unwrap(), 0),
            (torus(2.0, 0.5, 9, 5).unwrap(), 1),
        ];
        for (i, (mesh, genus)) in cases.iter().enumerate() {
            // Shared vertices: no two vertices at the same position.
            assert_eq!(
                mesh.weld_exact().positions.len(),
                mesh.positions.len(),
                "case {i}"
            );
            let topo = crate::Topology::new(mesh).unwrap();
            assert!(topo.is_closed(), "case {i}");
            assert_eq!(topo.components.len(), 1, "case {i}");
            assert_eq!(topo.components[0].genus, Some(*genus), "case {i}");
            topo.validate(mesh, true).unwrap();
            topo.check_manifold_vertices(mesh).unwrap();
        }
        let cone = cone_open(0.3, 1.0, 12).unwrap();
        let topo = crate::Topology::new(&cone).unwrap();
        assert_eq!(topo.boundary_half_edges.len(), 12);
        assert_eq!(topo.components[0].genus, Some(0)); // a disc
        assert_eq!(topo.components[0].boundary_loops, 1);
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = uv_sphere(-1.0, 32, 16).unwrap_err();
        assert_eq!(e.parameter, "radius");
        let e = torus(1.0, 2.0, 8, 8).unwrap_err();
        assert_eq!(e.parameter, "minor_radius");
        let e = cone_open(2.0, 1.0, 8).unwrap_err();
        assert_eq!(e.parameter, "half_angle");
        let e = cylinder(1.0, 1.0, 2).unwrap_err();
        assert_eq!(e.parameter, "segments");
        assert!(e.to_string().contains("segments"));
        assert!(pen(1.0, f32::NAN, 1.0, 8).is_err());
    }

    #[test]
    fn counts_match_the_table() {
        let (s, k) = (12u32, 7u32);
        let m = uv_sphere(1.0, s, k).unwrap();
        assert_eq!(m.positions.len() as u32, s * (k - 1) + 2);
        assert_eq!(m.triangles.len() as u32, 2 * s * (k - 1));
        let m = torus(2.0, 1.0, 9, 5).unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (45, 90));
        let m = cone_open(0.5, 1.0, 10).unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (11, 10));
        let m = pen(1.0, 2.0, 1.0, 10).unwrap();
        assert_eq!((m.positions.len(), m.triangles.len()), (22, 40));
    }

    #[test]
    fn open_cone_faces_a_light_on_its_axis() {
        let m = cone_open(0.4, 2.0, 16).unwrap();
        let light = glam::DVec3::new(0.0, 0.0, 0.1);
        for t in 0..m.triangles.len() {
            let n = m.triangle_normal_f64(t);
            let a = m.corners(t)[0].as_dvec3();
            assert!(n.dot(light - a) > 0.0, "triangle {t} should face the light");
        }
    }
}
