//! The viewer's camera controller: an orbit camera about a target point (left-drag orbits,
//! right- or shift-drag pans, the wheel dollies, WASD moves target and eye together), and the
//! switch between following the scene's own (possibly animated) camera and the user's.
//!
//! State: target T (metres), distance d > 0 (metres), yaw ψ and pitch φ (radians) measured in
//! an orthonormal frame (e₁, e₂, û) with û the scene camera's up vector (e₁ × e₂ = û). The eye is
//!
//! O = T + d · (cos φ (cos ψ e₁ + sin ψ e₂) + sin φ û),
//!
//! looking at T with up û, so the image's up stays the scene's up. |φ| ≤ 89.5° keeps the view
//! direction away from û (where `scene::Camera::new` would reject the up vector), and
//! d ∈ [4·near, far/2] keeps the target in front of the near plane and the scene inside the far
//! one. Every operation that would leave a non-finite state is refused (the state is kept), so
//! every state yields a camera the renderers accept.
//!
//! Mouse conventions ("grab the scene"): dragging right turns the scene to the right (the eye
//! yaws the other way), dragging down tilts the scene's near side down (the eye rises);
//! panning moves the scene with the cursor, exactly one pixel per pixel at the target's depth
//! (m per pixel = 2 d tan(fov_y/2) / H, the height of the view frustum at depth d over the image
//! height).

use glam::DVec3;
use scene::Camera;
use scene::camera::CameraError;

/// Radians of yaw or pitch per pixel of mouse drag (a full turn is ~1257 px).
pub const ORBIT_RADIANS_PER_PIXEL: f64 = 0.005;
/// The distance is multiplied by this per wheel line (scroll up = closer).
pub const DOLLY_FACTOR_PER_LINE: f64 = 0.9;
/// WASD speed, in target distances per second.
pub const FLY_DISTANCES_PER_SECOND: f64 = 0.75;
/// Largest |pitch|, radians (89.5°): the view never lines up with the up vector.
pub const MAX_PITCH: f64 = 89.5 * std::f64::consts::PI / 180.0;

/// An orbit camera about a target point.
#[derive(Debug, Clone, PartialEq)]
pub struct Orbit {
    /// The point looked at and orbited about, metres (world space).
    pub target: DVec3,
    /// Distance from the eye to the target, metres, in [`Orbit::min_distance`, `far`/2].
    pub distance: f64,
    /// Angle about the up vector, radians, from e₁ toward e₂.
    pub yaw: f64,
    /// Elevation above the plane perpendicular to up, radians, |pitch| ≤ [`MAX_PITCH`].
    pub pitch: f64,
    up: DVec3,
    e1: DVec3,
    e2: DVec3,
    fov_y_deg: f64,
    near: f64,
    far: f64,
}

impl Orbit {
    /// The orbit that reproduces `camera`'s eye and target (its pitch clamped to
    /// ±[`MAX_PITCH`], its distance to the allowed range), with its up vector, field of view
    /// and clip planes.
    pub fn from_camera(camera: &Camera) -> Orbit {
        let up = camera.up().normalize();
        // Any unit vector not parallel to up, made perpendicular, starts the frame.
        let seed = if up.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        let e1 = (seed - seed.dot(up) * up).normalize();
        let e2 = up.cross(e1);
        let offset = camera.position() - camera.look_at();
        let distance = offset.length();
        let mut orbit = Orbit {
            target: camera.look_at(),
            distance,
            yaw: offset.dot(e2).atan2(offset.dot(e1)),
            pitch: (offset.dot(up) / distance).clamp(-1.0, 1.0).asin(),
            up,
            e1,
            e2,
            fov_y_deg: camera.fov_y_deg(),
            near: camera.near(),
            far: camera.far(),
        };
        orbit.pitch = orbit.pitch.clamp(-MAX_PITCH, MAX_PITCH);
        orbit.distance = orbit.clamp_distance(distance);
        orbit
    }

    /// Smallest allowed distance, metres: 4 near-plane distances.
    pub fn min_distance(&self) -> f64 {
        4.0 * self.near
    }

    fn clamp_distance(&self, d: f64) -> f64 {
        d.clamp(
            self.min_distance(),
            (0.5 * self.far).max(self.min_distance()),
        )
    }

    /// The eye position O, metres.
    pub fn position(&self) -> DVec3 {
        self.target + self.distance * self.direction_from_target()
    }

    fn direction_from_target(&self) -> DVec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        cp * (cy * self.e1 + sy * self.e2) + sp * self.up
    }

    /// The view's (right, up') unit vectors: right is horizontal, up' is up tilted with the view.
    fn screen_axes(&self) -> (DVec3, DVec3) {
        let forward = -self.direction_from_target();
        let right = forward.cross(self.up).normalize();
        (right, right.cross(forward))
    }

    /// Applies `change` to a copy and keeps it only if the result is finite.
    fn try_update(&mut self, change: impl FnOnce(&mut Orbit)) {
        let mut next = self.clone();
        change(&mut next);
        let finite = next.target.is_finite()
            && next.distance.is_finite()
            && next.yaw.is_finite()
            && next.pitch.is_finite();
        if finite {
            *self = next;
        }
    }

    /// Orbits by a mouse drag of (`dx`, `dy`) pixels (x right, y down).
    pub fn drag_orbit(&mut self, dx: f64, dy: f64) {
        self.try_update(|o| {
            o.yaw = (o.yaw - dx * ORBIT_RADIANS_PER_PIXEL).rem_euclid(std::f64::consts::TAU);
            o.pitch = (o.pitch + dy * ORBIT_RADIANS_PER_PIXEL).clamp(-MAX_PITCH, MAX_PITCH);
        });
    }

    /// Pans by a mouse drag of (`dx`, `dy`) pixels in an image `height` pixels tall: the point
    /// at the target's depth under the cursor stays under the cursor.
    pub fn drag_pan(&mut self, dx: f64, dy: f64, height: u32) {
        self.try_update(|o| {
            let metres_per_pixel = 2.0 * o.distance * (0.5 * o.fov_y_deg.to_radians()).tan()
                / f64::from(height.max(1));
            let (right, up) = o.screen_axes();
            o.target += metres_per_pixel * (-dx * right + dy * up);
        });
    }

    /// Dollies by `lines` wheel lines (positive: closer), within the allowed distances.
    pub fn dolly(&mut self, lines: f64) {
        self.try_update(|o| {
            o.distance = o.clamp_distance(o.distance * DOLLY_FACTOR_PER_LINE.powf(lines));
        });
    }

    /// Moves target and eye together for `seconds` with the held keys' `forward` and `right`
    /// (each −1, 0 or 1): forward along the view projected on the plane perpendicular to up,
    /// right along the view's right, at [`FLY_DISTANCES_PER_SECOND`].
    pub fn fly(&mut self, forward: f64, right: f64, seconds: f64) {
        self.try_update(|o| {
            let (r, _) = o.screen_axes();
            let ahead = o.up.cross(r);
            let step = FLY_DISTANCES_PER_SECOND * o.distance * seconds;
            o.target += step * (forward * ahead + right * r);
        });
    }

    /// The camera of this orbit for a `width` × `height` image.
    pub fn camera(&self, width: u32, height: u32) -> Result<Camera, CameraError> {
        Camera::new(
            self.position(),
            self.target,
            self.up,
            self.fov_y_deg,
            [width.max(1), height.max(1)],
            self.near,
            self.far,
        )
    }
}

/// Whose camera the viewer shows.
#[derive(Debug, Clone, Default)]
pub struct ViewCamera {
    orbit: Option<Orbit>,
}

impl ViewCamera {
    /// Starts by following the scene's camera.
    pub fn new() -> ViewCamera {
        ViewCamera::default()
    }

    /// Whether the user has taken over the camera.
    pub fn is_free(&self) -> bool {
        self.orbit.is_some()
    }

    /// The user's orbit, taking over from `scene_camera` (the scene's camera at the current
    /// time) on the first call after a start or reset.
    pub fn orbit_mut(&mut self, scene_camera: &Camera) -> &mut Orbit {
        self.orbit
            .get_or_insert_with(|| Orbit::from_camera(scene_camera))
    }

    /// Back to following the scene's camera.
    pub fn reset(&mut self) {
        self.orbit = None;
    }

    /// Sets the orbit camera's field of view (the scene's camera is edited in the scene).
    pub fn set_fov_y(&mut self, fov_y_deg: f64) {
        if let Some(o) = self.orbit.as_mut() {
            o.fov_y_deg = fov_y_deg;
        }
    }

    /// The camera to render a `width` × `height` image with: the user's orbit when free (or the
    /// scene camera should the orbit fail to make one), otherwise `scene_camera`.
    pub fn camera(&self, scene_camera: &Camera, width: u32, height: u32) -> Camera {
        self.orbit
            .as_ref()
            .and_then(|o| o.camera(width, height).ok())
            .unwrap_or_else(|| scene_camera.clone())
    }
}

/// `camera` as the `[camera]` table of a scene file (position, look_at, up, fov_y, near, far).
pub fn camera_toml(camera: &Camera) -> String {
    let v = |p: DVec3| format!("[{:.4}, {:.4}, {:.4}]", p.x, p.y, p.z);
    format!(
        "[camera]\nposition = {}\nlook_at = {}\nup = {}\nfov_y = {}\nnear = {}\nfar = {}\n",
        v(camera.position()),
        v(camera.look_at()),
        v(camera.up()),
        camera.fov_y_deg(),
        camera.near(),
        camera.far()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene_camera() -> Camera {
        Camera::new(
            DVec3::new(2.0, 3.0, 9.0),
            DVec3::new(0.5, 1.0, 0.0),
            DVec3::Y,
            50.0,
            [800, 600],
            0.1,
            200.0,
        )
        .unwrap()
    }

    // Positions of order 10 m through a handful of trigonometric f64 operations: rounding is
    // ~1e-14 m; 1e-9 m is far below any convention error (≥ 1e-3 m for a wrong sign or axis).
    const EPS: f64 = 1e-9;

    #[test]
    fn orbit_reproduces_the_scene_camera() {
        let c = scene_camera();
        let o = Orbit::from_camera(&c);
        assert!((o.position() - c.position()).length() < EPS);
        assert!((o.target - c.look_at()).length() < EPS);
        let back = o.camera(800, 600).unwrap();
        assert!((back.forward() - c.forward()).length() < EPS);
        assert_eq!(back.fov_y_deg(), c.fov_y_deg());
        assert_eq!((back.near(), back.far()), (c.near(), c.far()));
    }

    #[test]
    fn orbit_works_for_a_tilted_up_vector() {
        let up = DVec3::new(0.0, 0.0, 2.0); // Z-up scene, not unit length
        let c = Camera::new(
            DVec3::new(5.0, -4.0, 3.0),
            DVec3::ZERO,
            up,
            45.0,
            [64, 48],
            0.05,
            100.0,
        )
        .unwrap();
        let mut o = Orbit::from_camera(&c);
        assert!((o.position() - c.position()).length() < EPS);
        // Orbiting about Z keeps the eye's height along Z and its distance to the target.
        o.drag_orbit(300.0, 0.0);
        assert!((o.position().z - 3.0).abs() < EPS);
        assert!((o.position().length() - c.position().length()).abs() < EPS);
        let cam = o.camera(64, 48).unwrap();
        let (_, image_up, _) = cam.basis();
        assert!(image_up.z > 0.0, "the image's up stays the scene's up");
    }

    #[test]
    fn dragging_right_turns_the_scene_right() {
        let c = scene_camera();
        let mut o = Orbit::from_camera(&c);
        // A point between the eye and the target, on the view axis: it projects to the centre.
        let near_point = c.look_at() + 0.5 * (c.position() - c.look_at());
        let before = c.project(near_point, 800, 600).unwrap().0;
        o.drag_orbit(40.0, 0.0);
        let after = o
            .camera(800, 600)
            .unwrap()
            .project(near_point, 800, 600)
            .unwrap()
            .0;
        assert!(after.x > before.x + 1.0, "{before} -> {after}");
        // Dragging down lifts the eye.
        let height = o.position().y;
        o.drag_orbit(0.0, 40.0);
        assert!(o.position().y > height);
    }

    #[test]
    fn pitch_stops_short_of_the_pole_and_the_camera_stays_valid() {
        let mut o = Orbit::from_camera(&scene_camera());
        for _ in 0..100 {
            o.drag_orbit(13.0, 500.0);
            assert!(o.pitch <= MAX_PITCH);
            o.camera(800, 600).expect("a camera the renderers accept");
        }
        assert_eq!(o.pitch, MAX_PITCH);
        for _ in 0..100 {
            o.drag_orbit(-7.0, -500.0);
            o.camera(800, 600).expect("a camera the renderers accept");
        }
        assert_eq!(o.pitch, -MAX_PITCH);
    }

    #[test]
    fn pan_moves_the_scene_with_the_cursor() {
        let c = scene_camera();
        let mut o = Orbit::from_camera(&c);
        let old_target = o.target;
        let (dx, dy) = (37.0, -21.0);
        o.drag_pan(dx, dy, 600);
        let cam = o.camera(800, 600).unwrap();
        let (pixel, _) = cam.project(old_target, 800, 600).unwrap();
        // Projection of a point at ~9 m through f64 matrices: 1e-6 px is ample for rounding and
        // far below a wrong scale (a pan off by 1% would miss by 0.4 px).
        assert!((pixel.x - (400.0 + dx)).abs() < 1e-6, "{pixel}");
        assert!((pixel.y - (300.0 + dy)).abs() < 1e-6, "{pixel}");
        assert!((o.distance - Orbit::from_camera(&c).distance).abs() < EPS);
    }

    #[test]
    fn dolly_scales_the_distance_and_stays_in_range() {
        let mut o = Orbit::from_camera(&scene_camera());
        let d0 = o.distance;
        o.dolly(2.0);
        assert!((o.distance - d0 * 0.81).abs() < EPS);
        o.dolly(-2.0);
        assert!((o.distance - d0).abs() < EPS);
        o.dolly(1e4);
        assert_eq!(o.distance, o.min_distance());
        o.dolly(-1e4);
        assert_eq!(o.distance, 100.0);
        o.camera(800, 600).expect("far dolly still valid");
        o.dolly(f64::INFINITY);
        assert_eq!(o.distance, o.min_distance(), "clamped, never infinite");
        o.dolly(f64::NAN);
        assert_eq!(o.distance, o.min_distance(), "a NaN step is refused");
    }

    #[test]
    fn fly_moves_eye_and_target_horizontally() {
        let c = scene_camera();
        let mut o = Orbit::from_camera(&c);
        let (eye, target) = (o.position(), o.target);
        o.fly(1.0, 0.0, 1.0);
        let moved = o.target - target;
        assert!(
            (o.position() - eye - moved).length() < EPS,
            "eye moves with target"
        );
        assert!(moved.y.abs() < EPS, "forward is horizontal");
        assert!(moved.dot(c.forward()) > 0.0, "forward is ahead");
        assert!((moved.length() - FLY_DISTANCES_PER_SECOND * o.distance).abs() < EPS);
        let target = o.target;
        o.fly(0.0, 1.0, 0.5);
        let (right, _, _) = c.basis();
        assert!(
            (o.target - target).dot(right) > 0.0,
            "right is to the right"
        );
        o.fly(f64::NAN, 0.0, 1.0);
        assert!(o.target.is_finite());
    }

    #[test]
    fn view_camera_follows_the_scene_until_taken_over() {
        let c = scene_camera();
        let mut view = ViewCamera::new();
        assert_eq!(view.camera(&c, 800, 600), c);
        view.orbit_mut(&c).drag_orbit(100.0, 0.0);
        assert!(view.is_free());
        let moved = view.camera(&c, 800, 600);
        assert!((moved.position() - c.position()).length() > 0.1);
        // A different scene camera (animation) no longer drives the view.
        let other = c.with_position(DVec3::new(-3.0, 2.0, 5.0)).unwrap();
        assert_eq!(view.camera(&other, 800, 600), moved);
        view.reset();
        assert_eq!(view.camera(&other, 800, 600), other);
    }

    #[test]
    fn camera_toml_names_the_scene_file_keys() {
        let text = camera_toml(&scene_camera());
        assert!(text.starts_with("[camera]\n"));
        assert!(
            text.contains("position = [2.0000, 3.0000, 9.0000]"),
            "{text}"
        );
        assert!(
            text.contains("look_at = [0.5000, 1.0000, 0.0000]"),
            "{text}"
        );
        assert!(text.contains("fov_y = 50"), "{text}");
    }
}
