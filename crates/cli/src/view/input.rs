//! Input → action mapping of the viewer, without a window: which key does what, which mouse
//! button drags what, and the held movement keys.
//!
//! Letter keys are matched by the character they type (`M` toggles the shadow mode on every
//! layout); the movement keys W A S D by their position on the keyboard (so they are Z Q S D on
//! AZERTY), and a key in a movement position moves, whatever it types.

use winit::event::MouseButton;
use winit::keyboard::{Key, KeyCode, NamedKey, PhysicalKey};

/// Exposure change per `+`/`-` press, photographic stops.
pub const EXPOSURE_STEP_STOPS: f64 = 0.5;

/// What a key press asks for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    /// Space: pause or resume the scene's time.
    TogglePause,
    /// ←/→: step the time by this many steps (−1 or +1).
    StepTime(i32),
    /// M: shadow-plane mode exact → paper → compute.
    ToggleShadowMode,
    /// E: next Γ evaluator (gl16 → gl8 → taylor4).
    ToggleEvaluator,
    /// +/-: change the exposure by this many stops.
    Exposure(f64),
    /// R: back to the scene's camera.
    ResetCamera,
    /// C: print the current camera as a scene-file `[camera]` table.
    PrintCamera,
    /// P: save a screenshot.
    Screenshot,
    /// Tab or F2: show or hide the panel.
    TogglePanel,
    /// H or F1: print the controls.
    Help,
    /// Esc or Q: quit.
    Quit,
}

/// The controls, as printed on start and by `H` (the README has the same table).
pub const CONTROLS: &str = "\
controls:
  left drag          orbit about the target
  right/shift drag   pan (the scene follows the cursor)
  wheel              dolly toward / away from the target
  W A S D            move target and eye (by key position: Z Q S D on AZERTY)
  Space              pause / resume time
  Left / Right       step time by 1/30 s
  M                  shadow mode exact -> paper -> compute
  E                  evaluator gl16 -> gl8 -> taylor4 (the paper's)
  + / -              exposure +/- 0.5 stop
  R                  reset camera (follow the scene's camera again)
  C                  print the camera as a scene-file [camera] table
  P                  save a screenshot (the --screenshot path, else view-NNN.png)
  Tab / F2           show / hide the panel (media, lights, render settings, camera,
                     stage times, save scene as...; GPU renderer only)
  H / F1             print these controls
  Esc / Q            quit";

/// The action of a pressed key (`logical`: what it types; `physical`: where it is), or `None`.
/// `repeat` is true for auto-repeated presses, which only repeat the stepping actions (time
/// steps, exposure), never the toggles.
pub fn action_for_key(logical: &Key, physical: PhysicalKey, repeat: bool) -> Option<Action> {
    if movement_for_key(physical).is_some() {
        return None;
    }
    let action = match logical {
        Key::Named(NamedKey::Space) => Action::TogglePause,
        Key::Named(NamedKey::ArrowLeft) => Action::StepTime(-1),
        Key::Named(NamedKey::ArrowRight) => Action::StepTime(1),
        Key::Named(NamedKey::Escape) => Action::Quit,
        Key::Named(NamedKey::F1) => Action::Help,
        Key::Named(NamedKey::Tab | NamedKey::F2) => Action::TogglePanel,
        Key::Character(c) => match c.as_str() {
            "m" | "M" => Action::ToggleShadowMode,
            "e" | "E" => Action::ToggleEvaluator,
            "+" | "=" => Action::Exposure(EXPOSURE_STEP_STOPS),
            "-" | "_" => Action::Exposure(-EXPOSURE_STEP_STOPS),
            "r" | "R" => Action::ResetCamera,
            "c" | "C" => Action::PrintCamera,
            "p" | "P" => Action::Screenshot,
            "h" | "H" | "?" => Action::Help,
            "q" | "Q" => Action::Quit,
            _ => return None,
        },
        _ => return None,
    };
    let repeats = matches!(action, Action::StepTime(_) | Action::Exposure(_));
    (!repeat || repeats).then_some(action)
}

/// A movement key: which of the four it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Movement {
    /// W position.
    Forward,
    /// S position.
    Back,
    /// A position.
    Left,
    /// D position.
    Right,
}

/// The movement of a key position, or `None`.
pub fn movement_for_key(physical: PhysicalKey) -> Option<Movement> {
    match physical {
        PhysicalKey::Code(KeyCode::KeyW) => Some(Movement::Forward),
        PhysicalKey::Code(KeyCode::KeyS) => Some(Movement::Back),
        PhysicalKey::Code(KeyCode::KeyA) => Some(Movement::Left),
        PhysicalKey::Code(KeyCode::KeyD) => Some(Movement::Right),
        _ => None,
    }
}

/// The movement keys held down.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct HeldMovement {
    forward: bool,
    back: bool,
    left: bool,
    right: bool,
}

impl HeldMovement {
    /// Records a press (`pressed`) or release of `movement`.
    pub fn set(&mut self, movement: Movement, pressed: bool) {
        match movement {
            Movement::Forward => self.forward = pressed,
            Movement::Back => self.back = pressed,
            Movement::Left => self.left = pressed,
            Movement::Right => self.right = pressed,
        }
    }

    /// Releases every key (the window lost focus: releases will not arrive).
    pub fn clear(&mut self) {
        *self = HeldMovement::default();
    }

    /// (forward, right), each −1, 0 or 1; opposite keys cancel.
    pub fn axes(&self) -> (f64, f64) {
        let axis = |plus: bool, minus: bool| f64::from(u8::from(plus)) - f64::from(u8::from(minus));
        (axis(self.forward, self.back), axis(self.right, self.left))
    }

    /// Whether any movement key is held.
    pub fn any(&self) -> bool {
        self.axes() != (0.0, 0.0)
    }
}

/// What a mouse drag does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DragKind {
    /// Left button: orbit.
    Orbit,
    /// Right or middle button, or shift + left: pan.
    Pan,
}

/// The drag in progress and the last cursor position.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Drag {
    kind: Option<DragKind>,
    button: Option<MouseButton>,
    last: Option<(f64, f64)>,
}

impl Drag {
    /// A button went down (`pressed`) or up; `shift` is the shift modifier's state.
    pub fn button(&mut self, button: MouseButton, pressed: bool, shift: bool) {
        if pressed {
            let kind = match button {
                MouseButton::Left if shift => DragKind::Pan,
                MouseButton::Left => DragKind::Orbit,
                MouseButton::Right | MouseButton::Middle => DragKind::Pan,
                _ => return,
            };
            self.kind = Some(kind);
            self.button = Some(button);
        } else if self.button == Some(button) {
            self.kind = None;
            self.button = None;
        }
    }

    /// Ends any drag (the cursor left the window or focus was lost).
    pub fn cancel(&mut self) {
        self.kind = None;
        self.button = None;
        self.last = None;
    }

    /// The cursor moved to (`x`, `y`) pixels: the drag's kind and its (dx, dy) since the last
    /// position, when a drag is in progress.
    pub fn moved(&mut self, x: f64, y: f64) -> Option<(DragKind, f64, f64)> {
        let last = self.last.replace((x, y));
        let (kind, (lx, ly)) = (self.kind?, last?);
        Some((kind, x - lx, y - ly))
    }
}

/// Wheel lines of a scroll (pixel deltas, from touchpads, count 40 px a line).
pub fn wheel_lines(delta: winit::event::MouseScrollDelta) -> f64 {
    match delta {
        winit::event::MouseScrollDelta::LineDelta(_, y) => f64::from(y),
        winit::event::MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch(s: &str) -> Key {
        Key::Character(s.into())
    }
    const OTHER: PhysicalKey = PhysicalKey::Code(KeyCode::KeyX);

    #[test]
    fn every_documented_key_has_its_action() {
        let cases = [
            (Key::Named(NamedKey::Space), Action::TogglePause),
            (Key::Named(NamedKey::ArrowLeft), Action::StepTime(-1)),
            (Key::Named(NamedKey::ArrowRight), Action::StepTime(1)),
            (ch("m"), Action::ToggleShadowMode),
            (ch("E"), Action::ToggleEvaluator),
            (ch("+"), Action::Exposure(EXPOSURE_STEP_STOPS)),
            (ch("="), Action::Exposure(EXPOSURE_STEP_STOPS)),
            (ch("-"), Action::Exposure(-EXPOSURE_STEP_STOPS)),
            (ch("r"), Action::ResetCamera),
            (ch("c"), Action::PrintCamera),
            (ch("p"), Action::Screenshot),
            (ch("h"), Action::Help),
            (Key::Named(NamedKey::Escape), Action::Quit),
            (ch("q"), Action::Quit),
        ];
        for (key, action) in cases {
            assert_eq!(action_for_key(&key, OTHER, false), Some(action), "{key:?}");
        }
        assert_eq!(action_for_key(&ch("x"), OTHER, false), None);
        assert_eq!(
            action_for_key(&Key::Named(NamedKey::Tab), OTHER, false),
            Some(Action::TogglePanel)
        );
        assert_eq!(
            action_for_key(&Key::Named(NamedKey::F2), OTHER, false),
            Some(Action::TogglePanel)
        );
        assert_eq!(
            action_for_key(&Key::Named(NamedKey::F3), OTHER, false),
            None
        );
    }

    #[test]
    fn controls_text_lists_every_key() {
        for key in [
            "Space",
            "Left / Right",
            "M ",
            "E ",
            "+ / -",
            "R ",
            "Esc / Q",
            "W A S D",
            "Tab / F2",
        ] {
            assert!(CONTROLS.contains(key), "{key}");
        }
    }

    #[test]
    fn repeats_step_but_do_not_toggle() {
        assert_eq!(
            action_for_key(&Key::Named(NamedKey::ArrowRight), OTHER, true),
            Some(Action::StepTime(1))
        );
        assert_eq!(
            action_for_key(&ch("-"), OTHER, true),
            Some(Action::Exposure(-EXPOSURE_STEP_STOPS))
        );
        assert_eq!(
            action_for_key(&Key::Named(NamedKey::Space), OTHER, true),
            None
        );
        assert_eq!(action_for_key(&ch("m"), OTHER, true), None);
    }

    #[test]
    fn movement_positions_win_over_what_they_type() {
        // AZERTY: the A position types "q"; it moves left and does not quit.
        let a = PhysicalKey::Code(KeyCode::KeyA);
        assert_eq!(action_for_key(&ch("q"), a, false), None);
        assert_eq!(movement_for_key(a), Some(Movement::Left));
        // The Q position (typing "a" on AZERTY, "q" on QWERTY) is not a movement key.
        assert_eq!(
            action_for_key(&ch("q"), PhysicalKey::Code(KeyCode::KeyQ), false),
            Some(Action::Quit)
        );
    }

    #[test]
    fn held_movement_combines_and_cancels() {
        let mut held = HeldMovement::default();
        assert!(!held.any());
        held.set(Movement::Forward, true);
        held.set(Movement::Left, true);
        assert_eq!(held.axes(), (1.0, -1.0));
        held.set(Movement::Back, true);
        assert_eq!(held.axes(), (0.0, -1.0));
        held.set(Movement::Left, false);
        held.set(Movement::Right, true);
        assert_eq!(held.axes(), (0.0, 1.0));
        held.clear();
        assert!(!held.any());
    }

    #[test]
    fn drags_report_deltas_only_while_a_button_is_down() {
        let mut drag = Drag::default();
        assert_eq!(drag.moved(10.0, 10.0), None);
        drag.button(MouseButton::Left, true, false);
        assert_eq!(drag.moved(13.0, 8.0), Some((DragKind::Orbit, 3.0, -2.0)));
        // Another button's release does not end the drag.
        drag.button(MouseButton::Right, false, false);
        assert_eq!(drag.moved(14.0, 8.0), Some((DragKind::Orbit, 1.0, 0.0)));
        drag.button(MouseButton::Left, false, false);
        assert_eq!(drag.moved(20.0, 20.0), None);
        drag.button(MouseButton::Left, true, true);
        assert_eq!(drag.moved(21.0, 22.0), Some((DragKind::Pan, 1.0, 2.0)));
        drag.cancel();
        drag.button(MouseButton::Middle, true, false);
        assert_eq!(
            drag.moved(0.0, 0.0),
            None,
            "no last position after a cancel"
        );
        assert_eq!(drag.moved(5.0, 0.0), Some((DragKind::Pan, 5.0, 0.0)));
    }

    #[test]
    fn wheel_pixels_count_as_lines() {
        use winit::dpi::PhysicalPosition;
        use winit::event::MouseScrollDelta;
        assert_eq!(wheel_lines(MouseScrollDelta::LineDelta(0.0, -2.0)), -2.0);
        assert_eq!(
            wheel_lines(MouseScrollDelta::PixelDelta(PhysicalPosition::new(
                0.0, 80.0
            ))),
            2.0
        );
    }
}
