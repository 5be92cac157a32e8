//! The pinhole camera and the one pixel/ray/clip convention every renderer uses.
//!
//! Conventions (the same for the reference, analytic CPU and GPU renderers):
//!
//! * **World**: right-handed, metres. Scenes use +Y up, but `up` is the camera's own setting.
//! * **View space** (`view_from_world`): the camera at the origin looking along −Z, +X to the
//!   right of the image, +Y to its top (`glam::DMat4::look_at_rh`).
//! * **Clip space** (`clip_from_view`): right-handed perspective with depth in [0, 1], near → 0,
//!   far → 1 (wgpu, Vulkan, Metal, D3D; `glam::DMat4::perspective_rh`). Shadow planes reach
//!   infinity (w = 0), so [`Camera::clip_from_view_infinite`] (far plane at infinity,
//!   `perspective_infinite_rh`) is also given. NDC x and y are in [−1, 1], +y up.
//! * **Pixels**: an image of W × H pixels, pixel (i, j) covers [i, i+1) × [j, j+1) with
//!   (0, 0) the top-left corner, x to the right, y down (wgpu's framebuffer coordinates). The
//!   primary ray of pixel (i, j) goes through its centre (i + ½, j + ½), i.e. through
//!   NDC (2(i + ½)/W − 1, 1 − 2(j + ½)/H).
//! * **Field of view**: `fov_y` is the full vertical angle. The horizontal extent follows the
//!   aspect W/H of the image being rendered, which may differ from the scene's `resolution`
//!   when a renderer is asked for another size.
//!
//! A primary ray is O + s·ω, O the camera position and, with a = tan(fov_y/2),
//! ω = normalize(ndc_x · a · W/H · right + ndc_y · a · up' + forward), where (right, up',
//! forward) is the camera's orthonormal basis. This is exactly the inverse of
//! `clip_from_world` (tested).

use glam::{DMat4, DVec2, DVec3, DVec4};

/// A ray: origin and unit direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// Origin, metres (world space).
    pub origin: DVec3,
    /// Unit direction (world space).
    pub direction: DVec3,
}

impl Ray {
    /// The point at distance `s` (metres) along the ray.
    pub fn at(&self, s: f64) -> DVec3 {
        self.origin + s * self.direction
    }
}

/// Why camera parameters are not acceptable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// A parameter is NaN or infinite.
    #[error("{field} is not finite")]
    NonFinite {
        /// The parameter.
        field: &'static str,
    },
    /// `look_at` equals `position`: no viewing direction.
    #[error("look_at equals position, so there is no viewing direction")]
    NoDirection,
    /// `up` has zero length or is parallel to the viewing direction.
    #[error("up vector is zero or parallel to the viewing direction")]
    BadUp,
    /// `fov_y` is not in (0°, 180°).
    #[error("vertical field of view {fov_y_deg}° is not in (0°, 180°)")]
    BadFov {
        /// The rejected angle, degrees.
        fov_y_deg: f64,
    },
    /// A resolution component is zero.
    #[error("resolution {width}×{height} has a zero side")]
    BadResolution {
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
    },
    /// The clip planes are not 0 < near < far.
    #[error("clip planes must satisfy 0 < near < far (near = {near}, far = {far})")]
    BadClip {
        /// Near plane distance, metres.
        near: f64,
        /// Far plane distance, metres.
        far: f64,
    },
}

/// A pinhole camera. Built by [`Camera::new`], which validates; the fields are read by the
/// accessors.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    position: DVec3,
    look_at: DVec3,
    up: DVec3,
    fov_y_deg: f64,
    resolution: [u32; 2],
    near: f64,
    far: f64,
}

impl Camera {
    /// Default vertical field of view, degrees.
    pub const DEFAULT_FOV_Y_DEG: f64 = 45.0;
    /// Default image size, pixels (the paper's 800 × 600).
    pub const DEFAULT_RESOLUTION: [u32; 2] = [800, 600];
    /// Default near clip distance, metres.
    pub const DEFAULT_NEAR: f64 = 0.05;
    /// Default far clip distance, metres.
    pub const DEFAULT_FAR: f64 = 1000.0;

    /// A camera at `position` (m) looking at `look_at` (m) with `up` as the image's up
    /// direction (any length > 0, not parallel to the view), full vertical field of view
    /// `fov_y_deg` (degrees, in (0, 180)), default image size `resolution` (pixels), and clip
    /// distances `near`, `far` (m, 0 < near < far).
    pub fn new(
        position: DVec3,
        look_at: DVec3,
        up: DVec3,
        fov_y_deg: f64,
        resolution: [u32; 2],
        near: f64,
        far: f64,
    ) -> Result<Camera, CameraError> {
        for (field, ok) in [
            ("position", position.is_finite()),
            ("look_at", look_at.is_finite()),
            ("up", up.is_finite()),
            ("fov_y", fov_y_deg.is_finite()),
            ("near", near.is_finite()),
            ("far", far.is_finite()),
        ] {
            if !ok {
                return Err(CameraError::NonFinite { field });
            }
        }
        let forward = look_at - position;
        if forward.length_squared() == 0.0 {
            return Err(CameraError::NoDirection);
        }
        let forward = forward.normalize();
        if up.length_squared() == 0.0 || forward.cross(up.normalize()).length() < 1e-9 {
            return Err(CameraError::BadUp);
        }
        if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) {
            return Err(CameraError::BadFov { fov_y_deg });
        }
        if resolution[0] == 0 || resolution[1] == 0 {
            return Err(CameraError::BadResolution {
                width: resolution[0],
                height: resolution[1],
            });
        }
        if !(near > 0.0 && near < far) {
            return Err(CameraError::BadClip { near, far });
        }
        Ok(Camera {
            position,
            look_at,
            up,
            fov_y_deg,
            resolution,
            near,
            far,
        })
    }

    /// The same camera moved to `position`, still looking at the same point. Fails like
    /// [`Camera::new`] if the new position makes the view degenerate.
    pub fn with_position(&self, position: DVec3) -> Result<Camera, CameraError> {
        Camera::new(
            position,
            self.look_at,
            self.up,
            self.fov_y_deg,
            self.resolution,
            self.near,
            self.far,
        )
    }

    /// Camera position O, metres.
    pub fn position(&self) -> DVec3 {
        self.position
    }
    /// The point looked at, metres.
    pub fn look_at(&self) -> DVec3 {
        self.look_at
    }
    /// The up vector as given (not normalized).
    pub fn up(&self) -> DVec3 {
        self.up
    }
    /// Full vertical field of view, degrees.
    pub fn fov_y_deg(&self) -> f64 {
        self.fov_y_deg
    }
    /// The scene's image size [width, height], pixels; renderers may render another size.
    pub fn resolution(&self) -> [u32; 2] {
        self.resolution
    }
    /// Near clip distance, metres.
    pub fn near(&self) -> f64 {
        self.near
    }
    /// Far clip distance, metres (for [`Camera::clip_from_view`]).
    pub fn far(&self) -> f64 {
        self.far
    }

    /// Unit viewing direction (forward).
    pub fn forward(&self) -> DVec3 {
        (self.look_at - self.position).normalize()
    }

    /// The orthonormal camera basis (right, up, forward) in world space.
    pub fn basis(&self) -> (DVec3, DVec3, DVec3) {
        let f = self.forward();
        let r = f.cross(self.up).normalize();
        let u = r.cross(f);
        (r, u, f)
    }

    /// World → view matrix (camera at the origin looking along −Z, +Y up).
    pub fn view_from_world(&self) -> DMat4 {
        let (_, u, f) = self.basis();
        DMat4::look_to_rh(self.position, f, u)
    }

    /// View → world matrix.
    pub fn world_from_view(&self) -> DMat4 {
        self.view_from_world().inverse()
    }

    /// View → clip perspective for an image of aspect `width / height`, depth [0, 1] between
    /// `near` and `far`.
    pub fn clip_from_view(&self, width: u32, height: u32) -> DMat4 {
        DMat4::perspective_rh(
            self.fov_y_deg.to_radians(),
            aspect(width, height),
            self.near,
            self.far,
        )
    }

    /// View → clip perspective with the far plane at infinity (depth 1 at infinity), for
    /// drawing shadow planes whose far edge is a point at infinity (w = 0).
    pub fn clip_from_view_infinite(&self, width: u32, height: u32) -> DMat4 {
        DMat4::perspective_infinite_rh(
            self.fov_y_deg.to_radians(),
            aspect(width, height),
            self.near,
        )
    }

    /// World → clip: `clip_from_view(width, height) * view_from_world()`.
    pub fn clip_from_world(&self, width: u32, height: u32) -> DMat4 {
        self.clip_from_view(width, height) * self.view_from_world()
    }

    /// World → clip with the far plane at infinity.
    pub fn clip_from_world_infinite(&self, width: u32, height: u32) -> DMat4 {
        self.clip_from_view_infinite(width, height) * self.view_from_world()
    }

    /// The ray through the continuous pixel position (`px`, `py`) of a `width` × `height`
    /// image, (0, 0) being the top-left corner of the image.
    pub fn ray_through(&self, px: f64, py: f64, width: u32, height: u32) -> Ray {
        let ndc_x = 2.0 * px / f64::from(width.max(1)) - 1.0;
        let ndc_y = 1.0 - 2.0 * py / f64::from(height.max(1));
        let a = (0.5 * self.fov_y_deg.to_radians()).tan();
        let (r, u, f) = self.basis();
        let d = ndc_x * a * aspect(width, height) * r + ndc_y * a * u + f;
        Ray {
            origin: self.position,
            direction: d.normalize(),
        }
    }

    /// The primary ray of pixel (`x`, `y`): through its centre (x + ½, y + ½).
    pub fn primary_ray(&self, x: u32, y: u32, width: u32, height: u32) -> Ray {
        self.ray_through(f64::from(x) + 0.5, f64::from(y) + 0.5, width, height)
    }

    /// The continuous pixel position of a world point, and its view depth (metres along
    /// forward), or `None` if the point is not in front of the camera.
    pub fn project(&self, point: DVec3, width: u32, height: u32) -> Option<(DVec2, f64)> {
        let view = self.view_from_world().transform_point3(point);
        let depth = -view.z;
        if depth <= 0.0 {
            return None;
        }
        let clip = self.clip_from_view(width, height) * DVec4::new(view.x, view.y, view.z, 1.0);
        let ndc = DVec2::new(clip.x / clip.w, clip.y / clip.w);
        let px = (ndc.x + 1.0) * 0.5 * f64::from(width);
        let py = (1.0 - ndc.y) * 0.5 * f64::from(height);
        Some((DVec2::new(px, py), depth))
    }
}

fn aspect(width: u32, height: u32) -> f64 {
    f64::from(width.max(1)) / f64::from(height.max(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera::new(
            DVec3::new(1.0, 2.0, 8.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::Y,
            60.0,
            [800, 600],
            0.1,
            100.0,
        )
        .unwrap()
    }

    // Directions are unit vectors computed with a handful of f64 operations; 1e-12 is far above
    // their rounding (~1e-15) and far below any convention error (≥ 1e-3 for a half-pixel shift).
    const EPS: f64 = 1e-12;

    #[test]
    fn centre_ray_is_the_look_direction() {
        let c = camera();
        // Even size: the image centre is the corner shared by the four middle pixels.
        let r = c.ray_through(400.0, 300.0, 800, 600);
        assert!((r.direction - c.forward()).length() < EPS);
        assert_eq!(r.origin, c.position());
        // Odd size: the centre pixel's ray is the look direction.
        let r = c.primary_ray(400, 300, 801, 601);
        assert!((r.direction - c.forward()).length() < EPS);
    }

    #[test]
    fn corner_rays_match_fov_and_aspect() {
        let c = camera();
        let (right, up, f) = c.basis();
        let (w, h) = (800, 600);
        let tan_half = (30.0f64).to_radians().tan();
        // Top-left corner of the image (not a pixel centre).
        let d = c.ray_through(0.0, 0.0, w, h).direction;
        let (x, y, z) = (d.dot(right), d.dot(up), d.dot(f));
        assert!(
            (y / z - tan_half).abs() < EPS,
            "vertical half-angle is fov_y / 2"
        );
        assert!(
            (x / z + tan_half * 800.0 / 600.0).abs() < EPS,
            "horizontal follows the aspect"
        );
        // Bottom-right corner.
        let d = c.ray_through(800.0, 600.0, w, h).direction;
        assert!((d.dot(up) / d.dot(f) + tan_half).abs() < EPS);
        assert!((d.dot(right) / d.dot(f) - tan_half * 800.0 / 600.0).abs() < EPS);
        // The top-left pixel's ray is half a pixel in from the corner.
        let d = c.primary_ray(0, 0, w, h).direction;
        let ndc_y = 1.0 - 1.0 / 600.0;
        assert!((d.dot(up) / d.dot(f) - ndc_y * tan_half).abs() < EPS);
    }

    #[test]
    fn projection_inverts_ray_generation() {
        let c = camera();
        for &(px, py) in &[(0.5, 0.5), (123.25, 456.75), (799.5, 0.5), (400.0, 300.0)] {
            let ray = c.ray_through(px, py, 800, 600);
            let p = ray.at(7.0);
            let (pix, depth) = c.project(p, 800, 600).unwrap();
            // Pixel positions of order 1e3 after a 4×4 matrix product: 1e-9 px is ample.
            assert!(
                (pix - DVec2::new(px, py)).length() < 1e-9,
                "{pix} vs ({px}, {py})"
            );
            assert!((depth - 7.0 * ray.direction.dot(c.forward())).abs() < 1e-9);
            // clip_from_world maps it into the depth range [0, 1].
            let clip = c.clip_from_world(800, 600) * p.extend(1.0);
            let z = clip.z / clip.w;
            assert!(z > 0.0 && z < 1.0);
            let clip = c.clip_from_world_infinite(800, 600) * p.extend(1.0);
            assert!(((clip.x / clip.w) - (2.0 * px / 800.0 - 1.0)).abs() < 1e-9);
        }
        assert!(c.project(c.position() - c.forward(), 800, 600).is_none());
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let p = DVec3::ZERO;
        let t = DVec3::NEG_Z;
        assert_eq!(
            Camera::new(p, p, DVec3::Y, 45.0, [8, 6], 0.1, 10.0),
            Err(CameraError::NoDirection)
        );
        assert_eq!(
            Camera::new(p, t, DVec3::ZERO, 45.0, [8, 6], 0.1, 10.0),
            Err(CameraError::BadUp)
        );
        assert_eq!(
            Camera::new(p, t, DVec3::Z, 45.0, [8, 6], 0.1, 10.0),
            Err(CameraError::BadUp)
        );
        assert!(matches!(
            Camera::new(p, t, DVec3::Y, 180.0, [8, 6], 0.1, 10.0),
            Err(CameraError::BadFov { .. })
        ));
        assert!(matches!(
            Camera::new(p, t, DVec3::Y, 45.0, [0, 6], 0.1, 10.0),
            Err(CameraError::BadResolution { .. })
        ));
        assert!(matches!(
            Camera::new(p, t, DVec3::Y, 45.0, [8, 6], 1.0, 1.0),
            Err(CameraError::BadClip { .. })
        ));
        assert!(matches!(
            Camera::new(p, t, DVec3::Y, f64::NAN, [8, 6], 0.1, 10.0),
            Err(CameraError::NonFinite { field: "fov_y" })
        ));
    }
}
