//! The viewer's egui panel (Tab or F2): the scene's media and lights, the render settings,
//! the camera, the stage times, and "save scene as…".
//!
//! [`ui`] draws the panel from the viewer's state and returns what the user asked for as
//! [`Request`]s; the window code applies them after the frame, scene values through
//! [`super::edit::apply`] (the path the tests drive), so every change is drawn from the next
//! frame on and a value the scene loader would refuse is refused here with its message.
//!
//! The panel is drawn by `egui-wgpu` into the window's surface texture after the tone-map
//! pass, in the surface's 8-bit sRGB format: it never passes through the HDR target, the
//! exposure or the tone mapper, and so is never part of a `--screenshot` (only of
//! `--screenshot-ui`).

use std::collections::VecDeque;
use std::path::PathBuf;

use gpu::ShadowMode;
use gpu::gamma::GpuMethod;

use super::edit::{Edit, MediumId, PhaseName, SceneSource, tonemap_name};
use super::state::ViewState;

/// The panel's width, egui points.
pub const WIDTH: f32 = 300.0;

/// Seconds of frame times the graph shows.
const HISTORY_S: f64 = 5.0;

/// What the user asked for in the panel.
#[derive(Debug, Clone, PartialEq)]
pub enum Request {
    /// A scene value or the exposure ([`super::edit::apply`]).
    Edit(Edit),
    /// Stage-5 mode.
    ShadowMode(ShadowMode),
    /// Γ evaluator.
    Method(GpuMethod),
    /// Pause (true) or run the time.
    Paused(bool),
    /// Jump to this scene time, seconds.
    Time(f64),
    /// Scene seconds per real second.
    Speed(f64),
    /// The resolution scale (frames rendered at this fraction of the window per axis).
    Scale(f64),
    /// Print the camera as a `[camera]` table (the C key) and copy it to the clipboard.
    CopyCamera,
    /// Write the edited scene here.
    SaveAs(PathBuf),
}

/// What the panel keeps between frames: its message line, the save path, the stage times.
#[derive(Debug, Clone, Default)]
pub struct PanelModel {
    /// The last refusal or save result, and whether it is an error.
    pub message: Option<(String, bool)>,
    /// The "save scene as…" path being typed.
    pub save_path: String,
    /// Whether kt's three channels move together.
    pub linked_kt: bool,
    /// The last frame's stages: (stage number, name, ms).
    pub stages: Vec<(u32, &'static str, f64)>,
    /// (wall-clock seconds, frame ms) of the last [`HISTORY_S`] seconds.
    pub history: VecDeque<(f64, f64)>,
    /// Where the panel was drawn in the last frame, egui points.
    pub rect: Option<egui::Rect>,
}

impl PanelModel {
    /// A model for a scene called `name`.
    pub fn new(name: &str) -> PanelModel {
        PanelModel {
            save_path: format!("{name}-edited.toml"),
            linked_kt: true,
            ..PanelModel::default()
        }
    }

    /// Records a frame of `ms` that ended at `now` seconds, with its stage times.
    pub fn record(&mut self, now: f64, ms: f64, stats: Option<&gpu::FrameStats>) {
        self.history.push_back((now, ms));
        while self
            .history
            .front()
            .is_some_and(|(t, _)| now - t > HISTORY_S)
        {
            self.history.pop_front();
        }
        if let Some(stats) = stats {
            self.stages = stats
                .stages
                .iter()
                .map(|s| (s.stage, s.name, s.ms))
                .collect();
            self.stages.sort_by_key(|s| s.0);
        }
    }
}

fn drag3(ui: &mut egui::Ui, label: &str, v: [f64; 3], speed: f64) -> Option<[f64; 3]> {
    let mut out = v;
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label(label);
        for c in out.iter_mut() {
            changed |= ui
                .add(egui::DragValue::new(c).speed(speed).max_decimals(4))
                .changed();
        }
    });
    changed.then_some(out)
}

fn drag1(ui: &mut egui::Ui, label: &str, v: f64, speed: f64, suffix: &str) -> Option<f64> {
    let mut out = v;
    let changed = ui
        .horizontal(|ui| {
            ui.label(label);
            ui.add(
                egui::DragValue::new(&mut out)
                    .speed(speed)
                    .max_decimals(4)
                    .suffix(suffix),
            )
            .changed()
        })
        .inner;
    changed.then_some(out)
}

fn medium_ui(
    ui: &mut egui::Ui,
    id: MediumId,
    medium: &scatter::Medium,
    linked: &mut bool,
    out: &mut Vec<Request>,
) {
    let kt = medium.kt();
    ui.checkbox(linked, "link kt channels");
    if *linked {
        let mut k = kt.iter().copied().fold(0.0_f64, f64::max);
        if ui
            .add(
                egui::Slider::new(&mut k, 0.0..=2.0)
                    .text("kt (1/m)")
                    .logarithmic(true)
                    .smallest_positive(1e-3),
            )
            .changed()
        {
            out.push(Request::Edit(Edit::Kt(id, [k; 3])));
        }
    }
    if let Some(v) = drag3(ui, "kt", kt, 0.002) {
        out.push(Request::Edit(Edit::Kt(id, v)));
    }
    if let Some(v) = drag3(ui, "albedo", medium.albedo(), 0.005) {
        out.push(Request::Edit(Edit::Albedo(id, v)));
    }
    let phase = medium.phase();
    let current = PhaseName::of(&phase);
    egui::ComboBox::from_id_salt(("phase", format!("{id:?}")))
        .selected_text(current.name())
        .show_ui(ui, |ui| {
            for p in PhaseName::ALL {
                if ui.selectable_label(p == current, p.name()).clicked() && p != current {
                    out.push(Request::Edit(Edit::Phase(id, p)));
                }
            }
        });
    if let scatter::Phase::HenyeyGreenstein { g } = phase
        && let Some(g) = drag1(ui, "g", g, 0.005, "")
    {
        out.push(Request::Edit(Edit::G(id, g)));
    }
    if let Some(v) = drag3(ui, "ambient", medium.ambient(), 0.001) {
        out.push(Request::Edit(Edit::Ambient(id, v)));
    }
}

fn light_ui(
    ui: &mut egui::Ui,
    i: usize,
    light: &scene::Light,
    state: &ViewState,
    out: &mut Vec<Request>,
) {
    let t = state.time.time;
    let mut on = state.lights_on().get(i).copied().unwrap_or(true);
    if ui.checkbox(&mut on, "on").changed() {
        out.push(Request::Edit(Edit::LightOn(i, on)));
    }
    let rgb = light.intensity.sample(t);
    let strength = rgb.max_element();
    let unit = if light.is_directional() {
        " W/m²"
    } else {
        " W/sr"
    };
    if let Some(s) = drag1(ui, "strength", strength, (strength * 0.01).max(0.01), unit) {
        let colour = if strength > 0.0 {
            rgb / strength
        } else {
            glam::DVec3::ONE
        };
        out.push(Request::Edit(Edit::LightStrength(
            i,
            (colour * s).to_array(),
        )));
    }
    let colour = if strength > 0.0 {
        rgb / strength
    } else {
        glam::DVec3::ONE
    };
    let mut c = colour.as_vec3().to_array();
    ui.horizontal(|ui| {
        ui.label("colour");
        if ui.color_edit_button_rgb(&mut c).changed() {
            out.push(Request::Edit(Edit::LightColour(i, c.map(f64::from))));
        }
    });
    if !light.is_directional()
        && let Some(p) = drag3(ui, "position", light.position.sample(t).to_array(), 0.02)
    {
        out.push(Request::Edit(Edit::LightPosition(i, p)));
    }
    let direction = light
        .directional
        .as_ref()
        .map(|d| d.sample(t))
        .or_else(|| light.spot.as_ref().map(|s| s.direction().sample(t)));
    if let Some(d) = direction
        && let Some(d) = drag3(ui, "direction", d.to_array(), 0.01)
    {
        out.push(Request::Edit(Edit::LightDirection(i, d)));
    }
    if let Some(spot) = &light.spot {
        if let Some(a) = drag1(ui, "cone angle", spot.cone_angle_deg(), 0.1, "°") {
            out.push(Request::Edit(Edit::ConeAngle(i, a)));
        }
        if let Some(a) = drag1(ui, "soft edge", spot.soft_edge_deg(), 0.05, "°") {
            out.push(Request::Edit(Edit::SoftEdge(i, a)));
        }
    }
}

fn stages_ui(ui: &mut egui::Ui, model: &PanelModel) {
    let total: f64 = model.stages.iter().map(|s| s.2).sum();
    if model.stages.is_empty() {
        ui.label("no stage times yet");
    }
    for (stage, name, ms) in &model.stages {
        let share = if total > 0.0 { ms / total } else { 0.0 };
        ui.horizontal(|ui| {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(90.0, 12.0), egui::Sense::hover());
            ui.painter()
                .rect_filled(rect, 0.0, egui::Color32::from_gray(50));
            let mut bar = rect;
            bar.set_width(rect.width() * share as f32);
            ui.painter()
                .rect_filled(bar, 0.0, egui::Color32::from_rgb(230, 170, 60));
            ui.label(format!(
                "{stage} {name}: {ms:.2} ms ({:.0}%)",
                share * 100.0
            ));
        });
    }
    let (rect, _) = ui.allocate_exact_size(egui::vec2(WIDTH - 30.0, 50.0), egui::Sense::hover());
    ui.painter()
        .rect_filled(rect, 0.0, egui::Color32::from_gray(30));
    let max_ms = model.history.iter().map(|h| h.1).fold(1.0_f64, f64::max);
    if let Some(&(now, _)) = model.history.back() {
        for &(t, ms) in &model.history {
            let x = rect.right() - ((now - t) / HISTORY_S) as f32 * rect.width();
            let h = (ms / max_ms) as f32 * rect.height();
            let bar = egui::Rect::from_min_max(
                egui::pos2(x - 1.0, rect.bottom() - h),
                egui::pos2(x + 1.0, rect.bottom()),
            );
            ui.painter()
                .rect_filled(bar, 0.0, egui::Color32::from_rgb(120, 190, 240));
        }
    }
    ui.label(format!(
        "frame times, last {HISTORY_S:.0} s (top = {max_ms:.0} ms)"
    ));
}

/// Draws the panel and returns the requests of this frame.
pub fn ui(
    ui: &mut egui::Ui,
    state: &ViewState,
    source: Result<&SceneSource, &str>,
    model: &mut PanelModel,
) -> Vec<Request> {
    let mut out = Vec::new();
    let response = egui::Panel::left("crepuscular-panel")
        .exact_size(WIDTH)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                ui.heading(&state.scene.name);
                if let Some((message, error)) = &model.message {
                    let colour = if *error {
                        egui::Color32::from_rgb(255, 110, 90)
                    } else {
                        egui::Color32::from_rgb(140, 220, 140)
                    };
                    ui.colored_label(colour, message);
                }
                if let Err(why) = source {
                    ui.label(format!("scene values: {why}"));
                }
                let editable = source.is_ok();
                egui::CollapsingHeader::new("Medium")
                    .default_open(true)
                    .show(ui, |ui| {
                        ui.add_enabled_ui(editable, |ui| {
                            if let Some(m) = &state.scene.medium {
                                ui.label("global");
                                medium_ui(ui, MediumId::Global, m, &mut model.linked_kt, &mut out);
                            }
                            for (i, m) in state.scene.media.iter().enumerate() {
                                ui.separator();
                                ui.label(&m.name);
                                ui.push_id(i, |ui| {
                                    medium_ui(
                                        ui,
                                        MediumId::Bounded(i),
                                        &m.medium,
                                        &mut model.linked_kt,
                                        &mut out,
                                    );
                                });
                            }
                        });
                    });
                egui::CollapsingHeader::new("Lights").show(ui, |ui| {
                    ui.add_enabled_ui(editable, |ui| {
                        for (i, light) in state.scene.lights.iter().enumerate() {
                            ui.push_id(("light", i), |ui| {
                                ui.label(&light.name);
                                light_ui(ui, i, light, state, &mut out);
                            });
                            ui.separator();
                        }
                    });
                });
                egui::CollapsingHeader::new("Render")
                    .default_open(true)
                    .show(ui, |ui| render_ui(ui, state, &mut out));
                egui::CollapsingHeader::new("Camera").show(ui, |ui| {
                    let fov = state.scene.camera.fov_y_deg();
                    ui.add_enabled_ui(editable, |ui| {
                        if let Some(f) = drag1(ui, "fov y", fov, 0.2, "°") {
                            out.push(Request::Edit(Edit::FovY(f)));
                        }
                    });
                    if ui.button("copy as scene-file TOML").clicked() {
                        out.push(Request::CopyCamera);
                    }
                });
                egui::CollapsingHeader::new("Stages")
                    .default_open(true)
                    .show(ui, |ui| stages_ui(ui, model));
                ui.separator();
                ui.add_enabled_ui(editable, |ui| {
                    ui.text_edit_singleline(&mut model.save_path);
                    if ui.button("save scene as…").clicked() {
                        out.push(Request::SaveAs(PathBuf::from(model.save_path.trim())));
                    }
                });
            });
        });
    model.rect = Some(response.response.rect);
    out
}

fn render_ui(ui: &mut egui::Ui, state: &ViewState, out: &mut Vec<Request>) {
    let mode = state.shadow_mode;
    egui::ComboBox::from_label("shadow mode")
        .selected_text(mode.name())
        .show_ui(ui, |ui| {
            for m in ShadowMode::ALL {
                if ui.selectable_label(m == mode, m.name()).clicked() {
                    out.push(Request::ShadowMode(m));
                }
            }
        });
    let method = state.method;
    egui::ComboBox::from_label("evaluator")
        .selected_text(method.name())
        .show_ui(ui, |ui| {
            for m in [GpuMethod::Gl16, GpuMethod::Gl8, GpuMethod::Taylor4] {
                if ui.selectable_label(m == method, m.name()).clicked() {
                    out.push(Request::Method(m));
                }
            }
        });
    if let Some(ev) = drag1(ui, "exposure", state.exposure, 0.05, " EV") {
        out.push(Request::Edit(Edit::Exposure(ev)));
    }
    let op = state.scene.tone_mapping.operator;
    egui::ComboBox::from_label("tone mapper")
        .selected_text(tonemap_name(op))
        .show_ui(ui, |ui| {
            for o in [
                scene::ToneMap::Aces,
                scene::ToneMap::Reinhard,
                scene::ToneMap::Clamp,
            ] {
                if ui.selectable_label(o == op, tonemap_name(o)).clicked() {
                    out.push(Request::Edit(Edit::ToneMap(o)));
                }
            }
        });
    let mut paused = state.time.paused;
    if ui.checkbox(&mut paused, "paused").changed() {
        out.push(Request::Paused(paused));
    }
    let mut t = state.time.time;
    let changed = if state.time.duration > 0.0 {
        ui.add(egui::Slider::new(&mut t, 0.0..=state.time.duration).text("time (s)"))
            .changed()
    } else {
        ui.add(
            egui::DragValue::new(&mut t)
                .speed(0.01)
                .range(0.0..=f64::MAX)
                .prefix("time "),
        )
        .changed()
    };
    if changed {
        out.push(Request::Time(t));
    }
    let mut speed = state.time.speed;
    if ui
        .add(egui::Slider::new(&mut speed, -4.0..=4.0).text("speed"))
        .changed()
    {
        out.push(Request::Speed(speed));
    }
    let mut scale = state.resolution_scale;
    if ui
        .add(egui::Slider::new(&mut scale, super::state::MIN_SCALE..=1.0).text("resolution scale"))
        .changed()
    {
        out.push(Request::Scale(scale));
    }
}
