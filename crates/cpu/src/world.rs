//! A frame prepared for ray casting: the drawn triangles and the shadow casters in BVHs, the
//! media field, the lights, and the parts of the radiance model (crate documentation) that are
//! closed forms shared by both renderers — primary hits, media pieces, the ambient fog term
//! and Blinn–Phong surface radiance with exact hard shadows, medium attenuation and a soft
//! spot's emission factor ([`WorldLight::emission_toward`]).

use std::sync::Arc;

use glam::DVec3;
use scene::{Frame, Material};

use crate::media::{BoundedMedium, MediaField, Piece};
use crate::rays::Triangles;

/// Relative offset used to leave a surface along a shadow ray or to stop short of it: rays
/// start `SURFACE_EPS · (1 + |P|)` away from the point they leave, which is far above f32
/// vertex rounding (~6e−8 relative) and far below any feature of the built-in scenes.
pub const SURFACE_EPS: f64 = 1e-5;

/// One light of a prepared frame.
#[derive(Debug)]
pub struct WorldLight {
    /// Position S, world units (zero for a directional light).
    pub position: DVec3,
    /// The light as the shadow geometry sees it: the point S, or the unit direction t in
    /// which a directional light's light travels.
    pub source: geometry::LightSource,
    /// RGB radiant intensity I (W/sr) of a point or spot light; the irradiance E (W/m²) of a
    /// directional light.
    pub intensity: [f64; 3],
    /// The spot's cone when it has a soft edge (`soft_edge` > 0): the light emits
    /// I · [`scene::FrameSpot::falloff`] toward each direction (crate documentation). `None`
    /// for point lights and hard spots, whose emission is I inside the cone mesh.
    pub soft_spot: Option<scene::FrameSpot>,
    /// The spot's open-cone caster, if the light is a spot (shadows only this light).
    pub(crate) cone: Option<Triangles>,
    /// The cone caster for silhouettes (analytic renderer).
    pub(crate) cone_caster: Option<geometry::silhouette::Caster>,
}

impl WorldLight {
    /// The emission factor f toward the point `x`: [`scene::FrameSpot::falloff`] of the unit
    /// direction S→X for a soft spot; 1 for a point light or a hard spot (whose boundary is
    /// the cone mesh alone, through V_S).
    pub fn emission_toward(&self, x: DVec3) -> f64 {
        match &self.soft_spot {
            None => 1.0,
            Some(spot) => spot.falloff((x - self.position).normalize_or_zero()),
        }
    }
}

/// The closest drawn surface along a ray.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    /// Distance along the ray.
    pub t: f64,
    /// The hit point.
    pub point: DVec3,
    /// Unit geometric normal, turned toward the ray's origin.
    pub normal: DVec3,
    /// The surface material.
    pub material: Material,
}

/// A shadow caster as the analytic renderer uses it: the caster, whether it is drawn, and for
/// the lights it contains (`geometry::ShadowSides`), the reversed caster whose front faces are
/// its back faces.
pub(crate) struct ShadowCaster {
    caster: geometry::silhouette::Caster,
    drawn: bool,
    /// Its owner tag in [`World::casters`] (the index among the frame's casters).
    owner: usize,
    /// [`geometry::silhouette::Caster::reversed`], built when a light needs it.
    reversed: Option<geometry::silhouette::Caster>,
}

/// A frame prepared for the CPU renderers.
pub struct World {
    /// The camera.
    pub camera: scene::Camera,
    /// The media.
    pub media: MediaField,
    /// The lights.
    pub lights: Vec<WorldLight>,
    /// Drawn triangles.
    pub(crate) visible: Option<Triangles>,
    /// Materials of the drawn objects, indexed by [`Triangles::owner`].
    pub(crate) materials: Vec<Material>,
    /// Shadow casters shared by every light (objects with `casts_shadow`).
    pub(crate) casters: Option<Triangles>,
    /// Casters for silhouettes (objects with `casts_shadow` and a valid mesh).
    pub(crate) shadow_casters: Vec<ShadowCaster>,
    /// Per owner tag of [`World::casters`], the sides that count for each light
    /// (`sides[owner][light]`, [`geometry::ShadowSides`]); `None` for a caster without
    /// silhouettes, which has no flip surfaces and so counts in no shadow count either (it
    /// casts surface shadows only, through the shadow rays).
    caster_sides: Vec<Option<Vec<geometry::ShadowSides>>>,
    /// Things of the frame the CPU renderers do not reproduce, and say so.
    pub notes: Vec<String>,
}

impl World {
    /// Prepares a frame: builds the BVHs of drawn objects and of shadow casters.
    ///
    /// # Panics
    /// When a BVH cannot be built (see [`World::try_new`], which returns the reason instead).
    /// Scenes from the scene loader are within the scene-scale range, where this is only a
    /// mesh whose tree obvhs cannot traverse (README, known limitations).
    pub fn new(frame: &Frame) -> World {
        World::try_new(frame).unwrap_or_else(|e| panic!("{e}"))
    }

    /// [`World::new`], or why a BVH cannot be built for the frame's meshes.
    pub fn try_new(frame: &Frame) -> Result<World, String> {
        let mut notes = Vec::new();
        let drawn: Vec<(Arc<geometry::Mesh>, u32)> = frame
            .objects
            .iter()
            .filter(|o| o.visible)
            .enumerate()
            .map(|(i, o)| (Arc::clone(&o.mesh), i as u32))
            .collect();
        let materials = frame
            .objects
            .iter()
            .filter(|o| o.visible)
            .map(|o| o.material)
            .collect();
        let casters_owned: Vec<(Arc<geometry::Mesh>, u32)> = frame
            .objects
            .iter()
            .filter(|o| o.casts_shadow)
            .enumerate()
            .map(|(i, o)| (Arc::clone(&o.mesh), i as u32))
            .collect();
        let mut shadow_casters = Vec::new();
        let sources = || frame.lights.iter().map(|l| l.source());
        let mut caster_sides = vec![None; casters_owned.len()];
        for (owner, o) in frame.objects.iter().filter(|o| o.casts_shadow).enumerate() {
            match geometry::silhouette::Caster::new(&o.mesh, glam::Mat4::IDENTITY) {
                Ok(c) => {
                    // A light inside the caster: its back faces bound (part of) its shadow.
                    let sides: Vec<_> = sources().map(|l| c.shadow_sides(l)).collect();
                    let mut reversed = None;
                    caster_sides[owner] = Some(vec![geometry::ShadowSides::Front; sides.len()]);
                    if sides.iter().any(|s| s.back()) {
                        match c.reversed() {
                            Ok(r) => {
                                reversed = Some(r);
                                caster_sides[owner] = Some(sides);
                            }
                            Err(e) => notes.push(format!(
                                "object '{}': its reversed mesh is not usable for silhouettes \
                                 ({e}); the analytic renderer draws no shadow of it for the \
                                 lights inside it",
                                o.name
                            )),
                        }
                    }
                    shadow_casters.push(ShadowCaster {
                        caster: c,
                        drawn: o.visible,
                        owner,
                        reversed,
                    })
                }
                Err(e) => notes.push(format!(
                    "object '{}': not usable for silhouettes ({e}); the analytic renderer \
                     draws no volumetric shadow for it",
                    o.name
                )),
            }
        }
        let lights = frame
            .lights
            .iter()
            .map(|l| {
                let cone_mesh = l.spot.as_ref().map(|s| Arc::clone(&s.caster));
                let cone_caster = cone_mesh.as_ref().and_then(|m| {
                    geometry::silhouette::Caster::new(m, glam::Mat4::IDENTITY)
                        .map_err(|e| {
                            notes.push(format!(
                                "light '{}': spot cone not usable for silhouettes ({e})",
                                l.name
                            ))
                        })
                        .ok()
                });
                Ok(WorldLight {
                    position: l.position,
                    source: l.source(),
                    intensity: l.intensity.to_array(),
                    soft_spot: l.spot.clone().filter(scene::FrameSpot::has_soft_edge),
                    cone: match cone_mesh.as_ref() {
                        Some(m) => Triangles::new(&[(Arc::clone(m), 0)])
                            .map_err(|e| format!("light '{}': spot cone: {e}", l.name))?,
                        None => None,
                    },
                    cone_caster,
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        let visible = Triangles::new(&drawn).map_err(|e| format!("the drawn objects: {e}"))?;
        let casters =
            Triangles::new(&casters_owned).map_err(|e| format!("the shadow casters: {e}"))?;
        Ok(World {
            camera: frame.camera.clone(),
            media: MediaField {
                global: frame.medium.clone(),
                bounded: frame
                    .media
                    .iter()
                    .map(|m| BoundedMedium {
                        shape: m.shape.clone(),
                        medium: m.medium.clone(),
                    })
                    .collect(),
            },
            lights,
            visible,
            materials,
            casters,
            shadow_casters,
            caster_sides,
            notes,
        })
    }

    /// The closest drawn surface hit by the ray `origin + t·dir` (|dir| = 1), t > 0.
    pub fn closest_hit(&self, origin: DVec3, dir: DVec3) -> Option<SurfaceHit> {
        let tris = self.visible.as_ref()?;
        let (t, tri) = tris.closest(origin, dir, 0.0, f64::INFINITY)?;
        let mut normal = tris.normal(tri);
        if normal.dot(dir) > 0.0 {
            normal = -normal;
        }
        Some(SurfaceHit {
            t,
            point: origin + t * dir,
            normal,
            material: self.materials[tris.owner(tri) as usize],
        })
    }

    /// Whether the segment from `x` to light `light` is blocked by a caster of that light
    /// (V_S(X) = 0); for a directional light, the ray from `x` toward it. `x` is a point in
    /// space (not on a surface).
    pub fn occluded(&self, light: usize, x: DVec3) -> bool {
        let l = &self.lights[light];
        if let geometry::LightSource::Directional(t) = l.source {
            return self
                .casters
                .as_ref()
                .is_some_and(|c| c.occluded(x, -t, 0.0, f64::INFINITY));
        }
        let v = l.position - x;
        let dist = v.length();
        if !(dist > 0.0) {
            return false;
        }
        let dir = v / dist;
        // Stop short of the light by a relative epsilon: the spot's cone passes close to it.
        let tmax = dist * (1.0 - 1e-9);
        self.casters
            .as_ref()
            .is_some_and(|c| c.occluded(x, dir, 0.0, tmax))
            || l.cone
                .as_ref()
                .is_some_and(|c| c.occluded(x, dir, 0.0, tmax))
    }

    /// Shadow ray from a surface point: leaves the surface along its (viewer-side) normal.
    pub fn surface_occluded(&self, light: usize, hit: &SurfaceHit) -> bool {
        let eps = SURFACE_EPS * (1.0 + hit.point.abs().max_element());
        self.occluded(light, hit.point + eps * hit.normal)
    }

    /// The number of shadow volumes containing the point `x` for light `light`: the number of
    /// light-facing triangles of the casters with silhouettes (those with flip surfaces)
    /// crossed by the segment [x, S] (see [`crate::analytic`]),
    /// and of back faces for the casters around the light ([`geometry::ShadowSides`],
    /// docs/math.md §5a); for a directional light, by the ray from `x` toward it.
    pub fn shadow_count(&self, light: usize, x: DVec3) -> u32 {
        let l = &self.lights[light];
        if let geometry::LightSource::Directional(t) = l.source {
            return self.count_crossings(light, x, -t, f64::INFINITY);
        }
        let v = l.position - x;
        let dist = v.length();
        if !(dist > 0.0) {
            return 0;
        }
        let dir = v / dist;
        let tmax = dist * (1.0 - 1e-9);
        self.count_crossings(light, x, dir, tmax)
    }

    /// The caster triangles the ray `o + t·d`, 0 < t < tmax, crosses that count for light
    /// `light`: light-facing ones, and for the casters around the light its back faces
    /// ([`geometry::ShadowSides`]); plus the spot cone's light-facing ones.
    fn count_crossings(&self, light: usize, o: DVec3, d: DVec3, tmax: f64) -> u32 {
        let l = &self.lights[light];
        let casters = self.casters.as_ref().map_or(0, |tris| {
            tris.count_where(o, d, tmax, l.source, |owner, facing| {
                self.caster_sides
                    .get(owner as usize)
                    .and_then(Option::as_ref)
                    .is_some_and(|s| s[light].counts(facing))
            })
        });
        let cone = l.cone.as_ref().map_or(0, |tris| {
            tris.count_where(o, d, tmax, l.source, |_, facing| facing)
        });
        casters + cone
    }

    /// The shadow count of the points at infinity in direction `dir` (|dir| = 1): a point
    /// S + t·dir, t → ∞, lies in the shadow volumes of the caster triangles that count
    /// ([`World::shadow_count`]) and that the ray from S in direction `dir` crosses (1 for a
    /// closed caster around the light). This is the count of a view ray that hits
    /// nothing, beyond its last shadow-plane crossing.
    ///
    /// For a directional light it is 0: the ray from a point at infinity toward the light
    /// stays infinitely far from every caster (unless `dir` is exactly the light's direction,
    /// a measure-zero event that is not counted).
    pub fn shadow_count_at_infinity(&self, light: usize, dir: DVec3) -> u32 {
        let l = &self.lights[light];
        if l.source.is_directional() {
            return 0;
        }
        self.count_crossings(light, l.position, dir, f64::INFINITY)
    }

    /// The surface radiance at a hit seen from direction `-dir`: Σ_lights
    /// `Material::reflect(n, l, v)` · I · f(P) · T(S, P) / r², for lights not shadowed at P
    /// (f: [`WorldLight::emission_toward`]).
    pub fn surface_radiance(&self, hit: &SurfaceHit, dir: DVec3) -> [f64; 3] {
        let mut out = [0.0; 3];
        let v = -dir;
        for (i, light) in self.lights.iter().enumerate() {
            if let geometry::LightSource::Directional(t) = light.source {
                // E · f(n, −t, v) · T_sun(P): no falloff; bounded media and a global height
                // fog attenuate the sun's path (MediaField::sun_optical_depth).
                let f = hit.material.reflect(hit.normal, -t, v);
                if f == DVec3::ZERO || self.surface_occluded(i, hit) {
                    continue;
                }
                let tau = self.media.sun_optical_depth(hit.point, -t);
                for c in 0..3 {
                    out[c] += f[c] * light.intensity[c] * (-tau[c]).exp();
                }
                continue;
            }
            let to_light = light.position - hit.point;
            let r2 = to_light.length_squared();
            if !(r2 > 0.0) {
                continue;
            }
            let l = to_light / r2.sqrt();
            let emission = light.emission_toward(hit.point);
            if !(emission > 0.0) {
                continue;
            }
            let f = hit.material.reflect(hit.normal, l, v);
            if f == DVec3::ZERO || self.surface_occluded(i, hit) {
                continue;
            }
            let tau = self.media.optical_depth(hit.point, light.position);
            for c in 0..3 {
                out[c] += f[c] * emission * light.intensity[c] * (-tau[c]).exp() / r2;
            }
        }
        out
    }

    /// The media pieces of the view ray from the camera up to `x_end` (∞ for a miss), with the
    /// optical depth from the camera to each piece's start.
    pub fn view_pieces(&self, origin: DVec3, dir: DVec3, x_end: f64) -> Vec<(Piece, [f64; 3])> {
        let mut out = Vec::new();
        let mut tau = [0.0; 3];
        // Gaps between pieces are clear space (no global medium): τ does not change there.
        self.media.for_each_piece(origin, dir, 0.0, x_end, |p| {
            out.push((p, tau));
            let t = self.media.piece_depth(origin, dir, &p);
            for c in 0..3 {
                tau[c] += t[c];
            }
        });
        out
    }

    /// The ambient fog term Σ_pieces A · T(O, x_a) · (1 − e^{−τ_piece}) of a view ray, τ_piece
    /// the piece's optical depth (the ambient radiance scattered in where light is extinguished:
    /// ∫ σt A T dx over the piece, for any density).
    pub fn ambient_fog(&self, origin: DVec3, dir: DVec3, pieces: &[(Piece, [f64; 3])]) -> [f64; 3] {
        let mut out = [0.0; 3];
        for (p, tau) in pieces {
            let Some(m) = self.media.medium(p.medium) else {
                continue;
            };
            let a = m.ambient();
            if a == [0.0; 3] {
                continue;
            }
            let depth = self.media.piece_depth(origin, dir, p);
            for c in 0..3 {
                if a[c] == 0.0 {
                    continue;
                }
                let absorbed = if depth[c].is_infinite() {
                    1.0
                } else {
                    -(-depth[c]).exp_m1()
                };
                out[c] += a[c] * (-tau[c]).exp() * absorbed;
            }
        }
        out
    }

    /// Optical depth from the camera to the end of the last piece (the surface's
    /// transmittance exponent), per channel, for the view ray `origin + x·dir`.
    pub fn view_depth(
        origin: DVec3,
        dir: DVec3,
        pieces: &[(Piece, [f64; 3])],
        media: &MediaField,
    ) -> [f64; 3] {
        match pieces.last() {
            None => [0.0; 3],
            Some((p, tau)) => {
                let t = media.piece_depth(origin, dir, p);
                std::array::from_fn(|c| tau[c] + t[c])
            }
        }
    }

    /// The primary ray through the centre of pixel (x, y) of a width×height image and what both
    /// renderers compute first along it: the visible hit, the media pieces up to it, and the
    /// closed-form terms of the radiance model (ambient fog plus the attenuated surface
    /// radiance). The in-scattering sum is each renderer's own.
    pub fn pixel_ray(&self, x: usize, y: usize, width: usize, height: usize) -> PixelRay {
        let ray = self
            .camera
            .primary_ray(x as u32, y as u32, width as u32, height as u32);
        let (origin, dir) = (ray.origin, ray.direction);
        let hit = self.closest_hit(origin, dir);
        let x_end = hit.map_or(f64::INFINITY, |h| h.t);
        let pieces = self.view_pieces(origin, dir, x_end);
        let mut base = self.ambient_fog(origin, dir, &pieces);
        if let Some(hit) = &hit {
            let surf = self.surface_radiance(hit, dir);
            let tau = World::view_depth(origin, dir, &pieces, &self.media);
            for c in 0..3 {
                base[c] += surf[c] * (-tau[c]).exp();
            }
        }
        PixelRay {
            origin,
            dir,
            hit,
            x_end,
            pieces,
            base,
        }
    }
}

/// A pixel's primary ray with its hit, media pieces and closed-form radiance terms
/// ([`World::pixel_ray`]).
#[derive(Debug)]
pub struct PixelRay {
    /// Camera position O.
    pub origin: DVec3,
    /// Unit view direction ω.
    pub dir: DVec3,
    /// The visible surface point, if any.
    pub hit: Option<SurfaceHit>,
    /// Distance to the hit, or infinity when the ray hits nothing.
    pub x_end: f64,
    /// The media pieces along [0, x_end], each with the optical depth in front of it.
    pub pieces: Vec<(Piece, [f64; 3])>,
    /// Ambient fog plus the surface radiance attenuated along the view ray.
    pub base: [f64; 3],
}

impl World {
    /// The flip surfaces of light `light` ([`geometry::flip_surfaces`] of every caster): the
    /// shadow planes of its silhouette, plus the light-facing triangles of casters that are not
    /// drawn (the spot's open cone); for a caster around the light, those of its reversed
    /// caster in place of its own or beside them ([`geometry::ShadowSides`]). Casters whose
    /// mesh is not a valid edge-manifold are skipped and reported in [`World::notes`] by
    /// [`World::new`].
    pub fn flip_surfaces(&self, light: usize) -> Vec<crate::flips::Flip> {
        let s = self.lights[light].source;
        let mut out = Vec::new();
        let mut add = |caster: &geometry::silhouette::Caster, drawn: bool, id: u32| {
            geometry::flip_surfaces(caster, &caster.silhouette(s), id, drawn, &mut out);
        };
        for (i, c) in self.shadow_casters.iter().enumerate() {
            let sides = self.caster_sides[c.owner]
                .as_ref()
                .map_or(geometry::ShadowSides::Front, |s| s[light]);
            if sides.front() {
                add(&c.caster, c.drawn, i as u32);
            }
            if let (true, Some(reversed)) = (sides.back(), &c.reversed) {
                // Tagged apart from the forward casters' planes.
                add(reversed, c.drawn, (self.shadow_casters.len() + i) as u32);
            }
        }
        if let Some(cone) = &self.lights[light].cone_caster {
            add(cone, false, u32::MAX);
        }
        out
    }
}
