//! The viewer's clocks: the scene time (real time, pausable, steppable, looping over the
//! scene's duration) and the frame-rate and stage-time meters behind the window title and
//! `--stats`.
//!
//! Scene time t advances by the real time between redraws while running, a stall counting
//! at most max(0.25 s, twice the frame's render time) ([`real_time_step`]), or by a fixed
//! 1/30 s per frame in `--frames` mode, so a screenshot is reproducible. When the scene has a
//! duration D > 0 the time loops: t ← t mod D, so ← from t = 0 goes to D − 1/30 s. A still scene
//! (D = 0) lets t grow without bound, and ← stops at 0.

/// Seconds per time step (←/→) and per frame in `--frames` mode.
pub const TIME_STEP_S: f64 = 1.0 / 30.0;

/// The scene-time step of a redraw `elapsed_s` seconds after the previous one, whose frame took
/// `render_s` seconds to render: the elapsed time, except that a stall (a window drag, a
/// debugger) far longer than rendering explains, more than max(0.25 s, 2 × `render_s`), counts
/// as that bound, so the animation does not jump. A slow renderer (lavapipe: seconds a frame)
/// still runs in real time.
pub fn real_time_step(elapsed_s: f64, render_s: f64) -> f64 {
    let bound = (2.0 * render_s).max(0.25);
    elapsed_s.clamp(0.0, bound)
}

/// The scene time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeControl {
    /// Scene time, seconds, ≥ 0 (and < `duration` when that is > 0).
    pub time: f64,
    /// Whether time stands still.
    pub paused: bool,
    /// Length of the animation, seconds; > 0 loops the time, 0 does not.
    pub duration: f64,
    /// Scene seconds per real second (the panel's time speed), default 1.
    pub speed: f64,
}

impl TimeControl {
    /// Time starting at `start` seconds (wrapped into the loop) over an animation of `duration`
    /// seconds (0 or not finite: no loop).
    pub fn new(start: f64, duration: f64) -> TimeControl {
        let duration = if duration.is_finite() && duration > 0.0 {
            duration
        } else {
            0.0
        };
        let mut control = TimeControl {
            time: 0.0,
            paused: false,
            duration,
            speed: 1.0,
        };
        control.set(start);
        control
    }

    fn set(&mut self, t: f64) {
        if !t.is_finite() {
            return;
        }
        self.time = if self.duration > 0.0 {
            t.rem_euclid(self.duration)
        } else {
            t.max(0.0)
        };
    }

    /// Advances by `seconds` of real time unless paused.
    pub fn advance(&mut self, seconds: f64) {
        if !self.paused {
            self.set(self.time + seconds * self.speed);
        }
    }

    /// Sets the time to `t` seconds (wrapped into the loop; ignored when not finite).
    pub fn set_time(&mut self, t: f64) {
        self.set(t);
    }

    /// A new animation length (an edited scene), the time wrapped into it.
    pub fn set_duration(&mut self, duration: f64) {
        self.duration = if duration.is_finite() && duration > 0.0 {
            duration
        } else {
            0.0
        };
        self.set(self.time);
    }

    /// Steps by `steps` × [`TIME_STEP_S`], paused or not.
    pub fn step(&mut self, steps: i32) {
        self.set(self.time + f64::from(steps) * TIME_STEP_S);
    }

    /// Pauses or resumes.
    pub fn toggle_pause(&mut self) {
        self.paused = !self.paused;
    }
}

/// Frames per second and mean frame time over the last report interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rate {
    /// Frames per second of wall-clock time.
    pub fps: f64,
    /// Mean time the renderer took per frame (CPU stages to GPU completion), milliseconds.
    pub render_ms: f64,
}

/// Counts frames and reports a [`Rate`] once per `interval_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameMeter {
    interval_s: f64,
    elapsed_s: f64,
    frames: u32,
    render_ms: f64,
}

impl FrameMeter {
    /// A meter reporting every `interval_s` seconds (the title uses 0.5 s).
    pub fn new(interval_s: f64) -> FrameMeter {
        FrameMeter {
            interval_s,
            elapsed_s: 0.0,
            frames: 0,
            render_ms: 0.0,
        }
    }

    /// Records a frame that took `render_ms` in the renderer, `wall_s` seconds after the
    /// previous one; returns the rate when the interval is full (and starts a new one).
    pub fn record(&mut self, render_ms: f64, wall_s: f64) -> Option<Rate> {
        self.elapsed_s += wall_s.max(0.0);
        self.frames += 1;
        self.render_ms += render_ms;
        if self.elapsed_s < self.interval_s || self.elapsed_s <= 0.0 {
            return None;
        }
        let rate = Rate {
            fps: f64::from(self.frames) / self.elapsed_s,
            render_ms: self.render_ms / f64::from(self.frames),
        };
        *self = FrameMeter::new(self.interval_s);
        Some(rate)
    }
}

/// Mean stage times over an interval, for `--stats`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StageMeter {
    sums: Vec<(u32, &'static str, &'static str, f64)>,
    frames: u32,
    planes: usize,
    list_nodes: u32,
}

impl StageMeter {
    /// Adds one frame's statistics.
    pub fn record(&mut self, stats: &gpu::FrameStats) {
        self.frames += 1;
        self.planes = stats.shadow_planes;
        self.list_nodes = stats.list_nodes;
        for s in &stats.stages {
            match self.sums.iter_mut().find(|e| e.0 == s.stage) {
                Some(e) => e.3 += s.ms,
                None => self.sums.push((s.stage, s.name, s.clock, s.ms)),
            }
        }
    }

    /// One line of mean stage times since the last report, then starts over; `None` when no
    /// frame was recorded.
    pub fn report(&mut self) -> Option<String> {
        if self.frames == 0 {
            return None;
        }
        let n = f64::from(self.frames);
        let mut sums = std::mem::take(&mut self.sums);
        sums.sort_by_key(|e| e.0);
        let stages: Vec<String> = sums
            .iter()
            .map(|(stage, name, clock, ms)| format!("{stage} {name} {:.2} ms ({clock})", ms / n))
            .collect();
        let stages = if stages.is_empty() {
            "no stage times".to_string()
        } else {
            stages.join(", ")
        };
        let line = format!(
            "{} frames: {stages}; {} shadow planes, {} list nodes",
            self.frames, self.planes, self.list_nodes
        );
        *self = StageMeter::default();
        Some(line)
    }
}

/// What the window title shows.
#[derive(Debug, Clone, Copy)]
pub struct TitleInfo<'a> {
    /// The scene's name.
    pub scene: &'a str,
    /// The last rate, if one was measured.
    pub rate: Option<Rate>,
    /// The scene time.
    pub time: &'a TimeControl,
    /// `exact` or `paper`.
    pub shadow_mode: &'a str,
    /// `gl16` or `gl8`.
    pub evaluator: &'a str,
    /// Exposure, stops.
    pub exposure: f64,
}

/// The window title: scene, fps, frame ms, scene time and the settings.
pub fn title(info: &TitleInfo<'_>) -> String {
    let rate = match info.rate {
        Some(r) => format!("{:.1} fps, {:.1} ms", r.fps, r.render_ms),
        None => "-- fps".to_string(),
    };
    let paused = if info.time.paused { " (paused)" } else { "" };
    format!(
        "crepuscular view: {} | {rate} | t = {:.2} s{paused} | {} {} | EV {:+.1}",
        info.scene, info.time.time, info.shadow_mode, info.evaluator, info.exposure
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    // Sums of a few multiples of 1/30 in f64: rounding ~1e-15 s; 1e-12 s is ample.
    const EPS: f64 = 1e-12;

    #[test]
    fn time_runs_pauses_and_steps() {
        let mut t = TimeControl::new(0.0, 0.0);
        t.advance(0.25);
        assert!((t.time - 0.25).abs() < EPS);
        t.toggle_pause();
        t.advance(1.0);
        assert!((t.time - 0.25).abs() < EPS, "paused time stands still");
        t.step(3);
        assert!(
            (t.time - (0.25 + 3.0 * TIME_STEP_S)).abs() < EPS,
            "steps work paused"
        );
        t.toggle_pause();
        t.advance(0.5);
        assert!((t.time - (0.75 + 3.0 * TIME_STEP_S)).abs() < EPS);
        t.step(-1000);
        assert_eq!(t.time, 0.0, "a still scene's time stops at 0");
        t.advance(f64::NAN);
        assert_eq!(t.time, 0.0, "NaN is ignored");
    }

    #[test]
    fn real_time_steps_bound_stalls_not_slow_frames() {
        assert_eq!(real_time_step(0.016, 0.01), 0.016);
        assert_eq!(real_time_step(5.0, 0.01), 0.25, "a stall");
        assert_eq!(
            real_time_step(3.0, 2.9),
            3.0,
            "a slow renderer runs in real time"
        );
        assert_eq!(real_time_step(30.0, 2.9), 5.8);
        assert_eq!(real_time_step(-1.0, 0.01), 0.0);
    }

    #[test]
    fn time_loops_over_the_duration() {
        let mut t = TimeControl::new(9.5, 4.0);
        assert!((t.time - 1.5).abs() < EPS);
        t.advance(3.0);
        assert!((t.time - 0.5).abs() < EPS);
        let mut t = TimeControl::new(0.0, 4.0);
        t.step(-1);
        assert!((t.time - (4.0 - TIME_STEP_S)).abs() < EPS);
        assert_eq!(TimeControl::new(1.0, f64::INFINITY).duration, 0.0);
    }

    #[test]
    fn frame_meter_reports_each_interval() {
        let mut m = FrameMeter::new(0.5);
        assert_eq!(m.record(10.0, 0.2), None);
        assert_eq!(m.record(20.0, 0.2), None);
        let r = m.record(30.0, 0.2).expect("0.6 s >= 0.5 s");
        // 3 frames in 0.6 s; mean of 10, 20, 30 ms.
        assert!((r.fps - 5.0).abs() < EPS);
        assert!((r.render_ms - 20.0).abs() < EPS);
        assert_eq!(m.record(5.0, 0.1), None, "a new interval started");
        assert!(m.record(5.0, 0.4).is_some());
    }

    #[test]
    fn stage_meter_means_by_stage() {
        let frame = |a: f64, b: f64| gpu::FrameStats {
            stages: vec![
                gpu::StageTime {
                    stage: 3,
                    name: "scene",
                    ms: b,
                    clock: "gpu",
                },
                gpu::StageTime {
                    stage: 1,
                    name: "silhouettes",
                    ms: a,
                    clock: "cpu",
                },
            ],
            shadow_planes: 12,
            ..Default::default()
        };
        let mut m = StageMeter::default();
        assert_eq!(m.report(), None);
        m.record(&frame(1.0, 4.0));
        m.record(&frame(3.0, 6.0));
        let line = m.report().unwrap();
        assert!(line.starts_with("2 frames: 1 silhouettes 2.00 ms (cpu), 3 scene 5.00 ms (gpu)"));
        assert!(line.contains("12 shadow planes"), "{line}");
        assert_eq!(m.report(), None, "started over");
    }

    #[test]
    fn title_shows_rate_time_and_settings() {
        let mut time = TimeControl::new(1.234, 0.0);
        let info = TitleInfo {
            scene: "sphere-spot",
            rate: Some(Rate {
                fps: 12.34,
                render_ms: 75.0,
            }),
            time: &time,
            shadow_mode: "exact",
            evaluator: "gl16",
            exposure: -0.5,
        };
        let text = title(&info);
        for part in [
            "sphere-spot",
            "12.3 fps",
            "75.0 ms",
            "t = 1.23 s",
            "exact gl16",
            "EV -0.5",
        ] {
            assert!(text.contains(part), "{part} in {text}");
        }
        assert!(!text.contains("paused"));
        time.toggle_pause();
        let text = title(&TitleInfo {
            scene: "sphere-spot",
            rate: None,
            time: &time,
            shadow_mode: "paper",
            evaluator: "gl8",
            exposure: 0.0,
        });
        assert!(
            text.contains("(paused)") && text.contains("-- fps"),
            "{text}"
        );
    }
}
