//! Everything the viewer knows between frames, without a window: the scene, its time, the
//! camera controller, the renderer settings the keys toggle, and the frame to draw next.
//!
//! The window code (`view.rs`) turns winit events into calls here and draws
//! [`ViewState::frame`] with [`ViewState::render_options`]; the tests drive the same calls.

use std::path::{Path, PathBuf};

use gpu::gamma::GpuMethod;
use gpu::{RenderOptions, ShadowMode};

use super::clock::TimeControl;
use super::input::{Action, Drag, DragKind, HeldMovement};
use super::orbit::ViewCamera;

/// The smallest resolution scale.
pub const MIN_SCALE: f64 = 0.125;

/// What the window code must do after an action.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// Nothing beyond redrawing.
    None,
    /// Close the window and exit.
    Quit,
    /// Save the last presented frame.
    Screenshot,
    /// Print the current camera.
    PrintCamera,
    /// Print the controls.
    Help,
}

/// The viewer's state.
#[derive(Debug, Clone)]
pub struct ViewState {
    /// The scene shown.
    pub scene: scene::Scene,
    /// Its time.
    pub time: TimeControl,
    /// The camera: the scene's, or the user's orbit.
    pub camera: ViewCamera,
    /// Held WASD keys.
    pub held: HeldMovement,
    /// The mouse drag in progress.
    pub drag: Drag,
    /// Stage-5 mode, toggled by M.
    pub shadow_mode: ShadowMode,
    /// Γ evaluator, cycled by E (gl16 → gl8 → taylor4).
    pub method: GpuMethod,
    /// March mode's steps, shadow-map size and taps (`--march-steps` …).
    pub march: gpu::MarchOptions,
    /// Exposure, stops (starts at the scene's).
    pub exposure: f64,
    /// The GPU renderer's resolution scale (the panel's), in [`MIN_SCALE`, 1]: frames are
    /// rendered at this fraction of the window's size per axis and stretched over it.
    pub resolution_scale: f64,
    /// Which lights are on (the panel's switches); an off light is left out of the frame.
    lights_on: Vec<bool>,
    dirty: bool,
}

impl ViewState {
    /// The state at time `start` of `scene`, drawn with `shadow_mode` and `method`.
    pub fn new(
        scene: scene::Scene,
        start: f64,
        shadow_mode: ShadowMode,
        method: GpuMethod,
    ) -> ViewState {
        let lights = scene.lights.len();
        ViewState {
            time: TimeControl::new(start, scene.duration),
            exposure: scene.tone_mapping.exposure,
            scene,
            camera: ViewCamera::new(),
            held: HeldMovement::default(),
            drag: Drag::default(),
            shadow_mode,
            method,
            march: gpu::MarchOptions::default(),
            resolution_scale: 1.0,
            lights_on: vec![true; lights],
            dirty: true,
        }
    }

    /// Replaces the scene by an edited one (the panel, [`super::edit::apply`]): the time keeps
    /// running over its animation, the light switches are kept for the lights that remain.
    pub fn replace_scene(&mut self, scene: scene::Scene) {
        self.lights_on.resize(scene.lights.len(), true);
        self.time.set_duration(scene.duration);
        self.scene = scene;
        self.dirty = true;
    }

    /// Sets the resolution scale, clamped to [`MIN_SCALE`, 1] (not finite: unchanged).
    pub fn set_resolution_scale(&mut self, scale: f64) {
        if scale.is_finite() {
            self.resolution_scale = scale.clamp(MIN_SCALE, 1.0);
            self.dirty = true;
        }
    }

    /// The size frames are rendered at in a `width` × `height` window: the resolution scale
    /// of it, rounded, at least 1 × 1.
    pub fn render_size(&self, width: u32, height: u32) -> (u32, u32) {
        let scaled =
            |n: u32| ((f64::from(n) * self.resolution_scale).round() as u32).clamp(1, n.max(1));
        (scaled(width), scaled(height))
    }

    /// Switches light `i` on or off (no effect for a light that does not exist).
    pub fn set_light_on(&mut self, i: usize, on: bool) {
        if let Some(slot) = self.lights_on.get_mut(i) {
            *slot = on;
            self.dirty = true;
        }
    }

    /// Which lights are on, in scene order.
    pub fn lights_on(&self) -> &[bool] {
        &self.lights_on
    }

    /// The scene's own camera at the current time.
    pub fn scene_camera(&self) -> scene::Camera {
        self.scene.camera_at(self.time.time)
    }

    /// Applies a key's action.
    pub fn apply(&mut self, action: Action) -> Effect {
        self.dirty = true;
        match action {
            Action::TogglePause => self.time.toggle_pause(),
            Action::StepTime(steps) => self.time.step(steps),
            Action::ToggleShadowMode => {
                self.shadow_mode = self.shadow_mode.next();
            }
            Action::ToggleEvaluator => {
                self.method = match self.method {
                    GpuMethod::Gl16 => GpuMethod::Gl8,
                    GpuMethod::Gl8 => GpuMethod::Taylor4,
                    GpuMethod::Taylor4 => GpuMethod::Gl16,
                }
            }
            Action::Exposure(stops) => self.exposure += stops,
            Action::ResetCamera => {
                self.camera.reset();
                self.held.clear();
            }
            Action::PrintCamera => return Effect::PrintCamera,
            Action::Screenshot => return Effect::Screenshot,
            Action::Help => return Effect::Help,
            // The window code toggles the panel.
            Action::TogglePanel => {}
            Action::Quit => return Effect::Quit,
        }
        Effect::None
    }

    /// A drag of (`dx`, `dy`) pixels in an image `height` pixels tall.
    pub fn drag_moved(&mut self, kind: DragKind, dx: f64, dy: f64, height: u32) {
        let scene_camera = self.scene_camera();
        let orbit = self.camera.orbit_mut(&scene_camera);
        match kind {
            DragKind::Orbit => orbit.drag_orbit(dx, dy),
            DragKind::Pan => orbit.drag_pan(dx, dy, height),
        }
        self.dirty = true;
    }

    /// A scroll of `lines` wheel lines (positive: closer).
    pub fn wheel(&mut self, lines: f64) {
        let scene_camera = self.scene_camera();
        self.camera.orbit_mut(&scene_camera).dolly(lines);
        self.dirty = true;
    }

    /// Advances `seconds` of scene time (unless paused) and of WASD movement.
    pub fn tick(&mut self, seconds: f64) {
        self.time.advance(seconds);
        if self.held.any() {
            let (forward, right) = self.held.axes();
            let scene_camera = self.scene_camera();
            self.camera
                .orbit_mut(&scene_camera)
                .fly(forward, right, seconds);
            self.dirty = true;
        }
    }

    /// Whether the next redraw would show something new (time runs, keys are held, or
    /// something changed since the last frame).
    pub fn needs_redraw(&self) -> bool {
        !self.time.paused || self.held.any() || self.dirty
    }

    /// Whether something changed since the last frame (a camera move, a key, a resize),
    /// leaving aside the running time and held keys.
    pub fn needs_redraw_now(&self) -> bool {
        self.dirty
    }

    /// Marks the current state as drawn.
    pub fn drawn(&mut self) {
        self.dirty = false;
    }

    /// Asks for a redraw (a resize, an exposed window).
    pub fn invalidate(&mut self) {
        self.dirty = true;
    }

    /// The frame to draw at `width` × `height`: the scene at the current time, seen by the
    /// current camera, with the current exposure.
    pub fn frame(&self, width: u32, height: u32) -> scene::Frame {
        let mut frame = self.scene.frame(self.time.time);
        if self.lights_on.contains(&false) {
            let mut on = self.lights_on.iter();
            frame.lights.retain(|_| on.next().copied().unwrap_or(true));
        }
        frame.camera = self.camera.camera(&frame.camera, width, height);
        frame.tone_mapping.exposure = self.exposure;
        frame
    }

    /// The renderer options of the current settings.
    pub fn render_options(&self) -> RenderOptions {
        RenderOptions {
            shadow_mode: self.shadow_mode,
            method: self.method,
            work: false,
            march: self.march,
            // The renderer grows the exact mode's pool itself ([`gpu::Renderer::render_complete`]).
            ..RenderOptions::default()
        }
    }
}

/// The path a screenshot key press writes: `chosen` when given, else the first
/// `view-NNN.png` in `dir` for which `exists` is false (NNN from 001).
pub fn screenshot_path(
    chosen: Option<&Path>,
    dir: &Path,
    exists: impl Fn(&Path) -> bool,
) -> PathBuf {
    if let Some(path) = chosen {
        return path.to_path_buf();
    }
    (1u32..)
        .map(|n| dir.join(format!("view-{n:03}.png")))
        .find(|p| !exists(p))
        .expect("some number is free")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> ViewState {
        let scene = scene::builtin::load("sphere-spot").expect("built-in scene");
        ViewState::new(scene, 0.0, ShadowMode::Exact, GpuMethod::Gl16)
    }

    #[test]
    fn keys_toggle_the_settings() {
        let mut s = state();
        assert_eq!(s.apply(Action::ToggleShadowMode), Effect::None);
        assert_eq!(s.render_options().shadow_mode, ShadowMode::Paper);
        s.apply(Action::ToggleShadowMode);
        assert_eq!(s.render_options().shadow_mode, ShadowMode::Compute);
        s.apply(Action::ToggleShadowMode);
        assert_eq!(s.render_options().shadow_mode, ShadowMode::March);
        s.apply(Action::ToggleShadowMode);
        assert_eq!(s.render_options().shadow_mode, ShadowMode::Exact);
        s.apply(Action::ToggleEvaluator);
        assert_eq!(s.render_options().method, GpuMethod::Gl8);
        s.apply(Action::ToggleEvaluator);
        assert_eq!(s.render_options().method, GpuMethod::Taylor4);
        s.apply(Action::ToggleEvaluator);
        assert_eq!(s.render_options().method, GpuMethod::Gl16);
        let ev = s.exposure;
        s.apply(Action::Exposure(0.5));
        s.apply(Action::Exposure(0.5));
        assert_eq!(s.frame(80, 60).tone_mapping.exposure, ev + 1.0);
        assert_eq!(s.apply(Action::Quit), Effect::Quit);
        assert_eq!(s.apply(Action::Screenshot), Effect::Screenshot);
        assert_eq!(s.apply(Action::PrintCamera), Effect::PrintCamera);
    }

    #[test]
    fn camera_moves_reach_the_frame_and_reset_restores_it() {
        let mut s = state();
        let scene_camera = s.frame(80, 60).camera;
        s.drag_moved(DragKind::Orbit, 50.0, 10.0, 60);
        let orbited = s.frame(80, 60).camera;
        assert!((orbited.position() - scene_camera.position()).length() > 0.1);
        assert_eq!(orbited.look_at(), scene_camera.look_at());
        s.wheel(3.0);
        let closer = s.frame(80, 60).camera;
        let d = |c: &scene::Camera| (c.position() - c.look_at()).length();
        assert!(d(&closer) < d(&orbited));
        s.drag_moved(DragKind::Pan, 10.0, 0.0, 60);
        assert_ne!(s.frame(80, 60).camera.look_at(), scene_camera.look_at());
        s.apply(Action::ResetCamera);
        assert_eq!(s.frame(80, 60).camera, scene_camera);
    }

    #[test]
    fn held_keys_fly_and_keep_redrawing_while_paused() {
        let mut s = state();
        s.apply(Action::TogglePause);
        s.drawn();
        assert!(!s.needs_redraw(), "paused and unchanged: no redraw");
        s.held.set(super::super::input::Movement::Forward, true);
        assert!(s.needs_redraw());
        let before = s.frame(80, 60).camera.position();
        s.tick(0.1);
        let after = s.frame(80, 60).camera.position();
        assert!((after - before).length() > 0.0);
        assert_eq!(s.time.time, 0.0, "paused time did not move");
        s.held.clear();
        s.drawn();
        s.apply(Action::StepTime(1));
        assert!(s.needs_redraw(), "a step is drawn");
    }

    #[test]
    fn resolution_scale_is_clamped_and_rounds_the_size() {
        let mut s = state();
        assert_eq!(s.render_size(800, 600), (800, 600));
        s.set_resolution_scale(0.5);
        assert_eq!(s.render_size(801, 600), (401, 300));
        s.set_resolution_scale(0.0);
        assert_eq!(s.resolution_scale, MIN_SCALE);
        assert_eq!(s.render_size(4, 4), (1, 1));
        s.set_resolution_scale(f64::NAN);
        assert_eq!(s.resolution_scale, MIN_SCALE);
        s.set_resolution_scale(3.0);
        assert_eq!(s.render_size(80, 60), (80, 60));
    }

    #[test]
    fn screenshot_paths_take_the_first_free_number() {
        let dir = Path::new("/shots");
        let taken = |p: &Path| p.ends_with("view-001.png") || p.ends_with("view-002.png");
        assert_eq!(screenshot_path(None, dir, taken), dir.join("view-003.png"));
        let chosen = Path::new("out.png");
        assert_eq!(screenshot_path(Some(chosen), dir, taken), chosen);
    }
}
