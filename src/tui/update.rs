//! The only code that changes the app: an [`Action`] applied, time passing, a step taken.

use std::time::Duration;

use ratatui::crossterm::event::Event;

use crate::lesson::{NoCriticalDamping, SceneOverride};
use crate::simulation::Hold;
use crate::units::short;

use super::app::{App, Grab, Overlay, fresh_run};
use super::camera::point_at;
use super::input::{Action, action_for, help_rows};
use super::layout::{PaneRects, has_room_for_text, scroll_limit};
use super::report::ReportJob;

/// The longest wall-clock interval one tick may simulate: after a stall the simulation resumes
/// instead of racing to catch up.
pub const MAX_TICK: Duration = Duration::from_millis(100);
/// The most force evaluations of one body one tick may take (a step of RK4 takes four), so that
/// a tiny dt slows the simulation, not the screen.
const MAX_BODY_EVALUATIONS_PER_TICK: u64 = 3_000_000;
/// dt may be doubled or halved this many times from the lesson's.
const MAX_DT_DOUBLINGS: i32 = 10;
/// Speeds from 1/64 to 1024 simulated seconds per second: at ×1024 the oscillator (period π s)
/// runs 10⁴ periods in half a minute.
const SPEEDS: std::ops::RangeInclusive<i32> = -6..=10;

impl App {
    /// Handles one terminal event: what it means in the current mode, applied.
    pub fn update(&mut self, event: &Event) {
        if let Some(action) = action_for(event, self.mode(), self.panes.len()) {
            self.apply(action);
        }
    }

    pub fn apply(&mut self, action: Action) {
        // A key or a release clears the last message; a press, a drag and a resize leave it.
        if !matches!(
            action,
            Action::Press { .. } | Action::Drag { .. } | Action::Resize { .. }
        ) {
            self.message = None;
        }
        match action {
            Action::Quit => self.quit = true,
            Action::Escape => match self.overlay {
                Some(_) => self.overlay = None,
                None => self.quit = true,
            },
            Action::TogglePane(lane) => self.toggle_pane(lane),
            Action::NextLesson => self.switch_lesson((self.current + 1) % self.lessons.len()),
            Action::PreviousLesson => {
                self.switch_lesson((self.current + self.lessons.len() - 1) % self.lessons.len())
            }
            Action::OpenReport => {
                if self.report.as_ref().is_none_or(|job| {
                    job.lesson != self.current || job.methods != self.shown_methods()
                }) {
                    let methods = self.shown_methods();
                    self.report = Some(ReportJob::start(
                        self.lesson(),
                        self.changes,
                        self.current,
                        methods,
                    ));
                }
                self.overlay = Some(Overlay::Report);
            }
            Action::OpenPicker => {
                self.overlay = Some(Overlay::Picker {
                    selected: self.current,
                })
            }
            Action::PickerMove(delta) => {
                if let Some(Overlay::Picker { selected }) = &mut self.overlay {
                    let n = self.lessons.len() as i64;
                    *selected = (*selected as i64 + delta).rem_euclid(n) as usize;
                }
            }
            Action::PickerChoose => {
                if let Some(Overlay::Picker { selected }) = self.overlay {
                    self.overlay = None;
                    self.switch_lesson(selected);
                }
            }
            Action::TogglePause => self.paused = !self.paused,
            Action::StepOnce => {
                self.paused = true;
                self.step();
            }
            Action::ScaleDt(doubling) => self.scale_dt(doubling),
            Action::ScaleSpeed(doubling) => {
                self.speed_doublings =
                    (self.speed_doublings + doubling).clamp(*SPEEDS.start(), *SPEEDS.end());
            }
            Action::Reset => {
                self.restart();
                self.paused = false;
                self.message = Some("reset".into());
            }
            Action::ToggleTrails => self.trails = !self.trails,
            Action::ToggleExact => {
                self.exact = !self.exact;
                if self.lesson().exact.is_none() {
                    self.message = Some("this lesson has no exact solution".into());
                }
            }
            Action::ToggleText if !has_room_for_text(self.size.0, self.shown_lanes().len()) => {
                self.window_scroll = 0;
                self.overlay = Some(Overlay::Text);
            }
            Action::ToggleText => self.text = !self.text,
            Action::ToggleLogEnergy => self.toggle_log_energy(),
            Action::ToggleFit => self.toggle_fit(),
            Action::CycleFocus => self.cycle_focus(),
            Action::ScrollWindow(lines) => self.scroll_window(lines),
            Action::ToggleCriticalDamping => self.toggle_critical_damping(),
            Action::ScrollText(lines) => self.scroll_text(lines),
            Action::CycleMarkers => {
                self.markers = self.markers.next();
                self.message = Some(format!("markers: {}", self.markers.name()));
            }
            Action::ToggleHelp => {
                self.overlay = match self.overlay {
                    Some(Overlay::Help { .. }) => None,
                    _ => Some(Overlay::Help { scroll: 0 }),
                }
            }
            Action::Rotate(yaw, pitch) => self.camera.turn(yaw, pitch),
            Action::Press { column, row } => self.press(column, row),
            Action::Drag { column, row } => self.drag(column, row),
            Action::Release => self.hold(None),
            Action::Resize { width, height } => self.size = (width, height),
            // The frame loop suspends the process; there is nothing to change here.
            Action::Suspend => {}
        }
    }

    /// `e`: the energy plots switch between the energies and log₁₀ of the error; where no pane
    /// has room for its plot (five panes at 80×24), a message says so rather than nothing
    /// happening.
    fn toggle_log_energy(&mut self) {
        self.log_energy = !self.log_energy;
        let screen = self.screen();
        let plotted = screen
            .panes
            .iter()
            .any(|&(_, outer)| PaneRects::new(outer).has_chart());
        if !screen.too_small && !plotted {
            let plots = if self.log_energy {
                "log₁₀|ΔE/E₀|"
            } else {
                "energies"
            };
            self.message = Some(format!(
                "energy plots: {plots}; no pane has room for one (fewer panes, or taller)"
            ));
        }
    }

    /// One step of every lane, recorded in the histories; pauses at the end of the lesson's
    /// duration (space runs on).
    pub fn step(&mut self) {
        self.sim.step();
        self.steps += 1;
        for (lane, history) in self.histories.iter_mut().enumerate() {
            if self.sim.diverged_at(lane).is_none() {
                history.record(self.sim.as_ref(), lane, self.steps);
            }
        }
        if self.steps == self.steps_per_run {
            self.paused = true;
            self.message = Some(format!(
                "the lesson's {} s are over: space runs on, r starts again",
                short(self.lesson().duration)
            ));
        }
    }

    /// Advances the simulation by the steps that `elapsed` wall-clock time owes it, and takes in
    /// the report's progress.
    pub fn tick(&mut self, elapsed: Duration) {
        if let Some(job) = &mut self.report {
            job.poll();
        }
        if self.paused {
            return;
        }
        let dt = self.dt();
        self.accumulator += elapsed.min(MAX_TICK).as_secs_f64() * self.speed();
        let owed = (self.accumulator / dt).floor() as u64;
        let evaluations: u64 = (0..self.sim.lane_count())
            .map(|lane| u64::from(self.sim.method(lane).force_evaluations()))
            .sum();
        let per_step = evaluations * self.sim.body_count() as u64;
        let budget = (MAX_BODY_EVALUATIONS_PER_TICK / per_step.max(1)).max(1);
        self.throttled = owed > budget;
        let steps = owed.min(budget);
        self.accumulator = if self.throttled {
            0.0
        } else {
            self.accumulator - steps as f64 * dt
        };
        for _ in 0..steps {
            self.step();
            if self.paused {
                self.accumulator = 0.0;
                break;
            }
        }
    }

    /// Starts the current lesson again at the current dt.
    fn restart(&mut self) {
        let dt = self.dt();
        (self.sim, self.histories, self.steps_per_run) =
            fresh_run(&self.lessons[self.current], self.changes, dt);
        self.steps = 0;
        self.accumulator = 0.0;
        self.grab = None;
        self.generation += 1;
    }

    fn switch_lesson(&mut self, index: usize) {
        self.current = index;
        self.changes = SceneOverride::default();
        self.dt_doublings = 0;
        self.text_scroll = 0;
        self.restart();
        self.enter_lesson();
        self.paused = false;
        self.message = Some(format!("lesson: {}", self.lesson().title));
    }

    fn toggle_pane(&mut self, lane: usize) {
        let mut panes = self.panes.clone();
        panes[lane] = !panes[lane];
        if panes.contains(&true) {
            self.panes = panes;
        } else {
            self.message = Some("at least one pane stays on".into());
        }
    }

    fn scale_dt(&mut self, doubling: i32) {
        let next = self.dt_doublings + doubling;
        if next.abs() > MAX_DT_DOUBLINGS {
            self.message = Some(format!(
                "dt stays within 2^±{MAX_DT_DOUBLINGS} of the lesson's"
            ));
            return;
        }
        self.dt_doublings = next;
        self.restart();
        self.message = Some(format!(
            "dt = {} s{}; the run restarted",
            short(self.dt()),
            self.omega_dt_text()
        ));
    }

    /// Switches a single oscillator between critical damping (ζ = 1) and its own damping.
    fn toggle_critical_damping(&mut self) {
        let critical = if self.changes.spring_damping.is_some() {
            Ok(SceneOverride::default())
        } else {
            self.lesson().critical_damping()
        };
        self.changes = match critical {
            Ok(changes) => changes,
            Err(NoCriticalDamping::NotAnOscillator) => {
                self.message = Some(
                    "c sets critical damping on a single oscillator (damped-oscillator)".into(),
                );
                return;
            }
            Err(NoCriticalDamping::DragSuffices) => {
                self.message = Some("the drag alone is already at or over critical damping".into());
                return;
            }
        };
        self.report = None; // measured with the other damping
        let (state, damping) = match (self.changes.spring_damping, self.lesson().exact) {
            (Some((_, damping)), _) => ("critical damping", damping),
            (None, Some(crate::lesson::ExactFit::Harmonic { spring, .. })) => (
                "the lesson's damping",
                self.lesson().springs[spring].damping,
            ),
            (None, _) => ("the lesson's damping", 0.0),
        };
        self.restart();
        self.message = Some(format!(
            "{state}: c = {} N·s/m; the run restarted",
            short(damping)
        ));
    }

    /// `z`: the view fitted to where every shown pane's bodies are now, or the lesson's again.
    fn toggle_fit(&mut self) {
        let lesson_extent = self.extents[self.current].unwrap_or_default();
        if self.fitted {
            self.fitted = false;
            self.camera.extent = lesson_extent;
            self.message = Some("view: the lesson's extent".into());
            return;
        }
        let sim = self.sim.as_ref();
        let spatial = self.camera.is_spatial();
        let lanes = self.shown_lanes();
        // Where the bodies are now, and where their trails have been.
        let now = lanes.iter().flat_map(|&lane| {
            (0..sim.body_count())
                .filter(move |&b| !sim.is_fixed(b) || spatial)
                .map(move |b| sim.body(lane, b))
        });
        let trails = lanes.iter().flat_map(|&lane| {
            let trail = &self.histories[lane].trail;
            (0..trail.bodies.len()).flat_map(move |k| trail.of(k).map(|p| (p.position, p.velocity)))
        });
        let states = now.chain(trails);
        match crate::extent::Extent::around(states, lesson_extent.window) {
            Some(fit) => {
                self.fitted = true;
                self.camera.extent = fit;
                self.message = Some("view: fitted to every pane's bodies (z: back)".into());
            }
            None => self.message = Some("no body has a finite position to fit".into()),
        }
    }

    /// `f`: the next shown pane large, and after the last, none.
    fn cycle_focus(&mut self) {
        let lanes = self.shown_lanes();
        self.focus = match self.focus.and_then(|f| lanes.iter().position(|&l| l == f)) {
            None => lanes.first().copied(),
            Some(i) => lanes.get(i + 1).copied(),
        };
        if lanes.len() < 2 {
            self.focus = None;
            self.message = Some("one pane: nothing to focus".into());
        }
    }

    fn scroll_window(&mut self, lines: i64) {
        let last = match self.overlay {
            Some(Overlay::Help { .. }) => {
                // The help window is as tall as its lines and borders allow.
                let rows = help_rows() as i64;
                rows - (rows + 2).min(self.size.1 as i64) + 2
            }
            Some(Overlay::Text) => u16::MAX as i64,
            _ => return,
        };
        let scroll = match &mut self.overlay {
            Some(Overlay::Help { scroll }) => scroll,
            _ => &mut self.window_scroll,
        };
        *scroll = (*scroll as i64 + lines).clamp(0, last.max(0)) as u16;
    }

    fn scroll_text(&mut self, lines: i64) {
        let last = self.text_scroll_limit() as i64;
        self.text_scroll = (self.text_scroll as i64 + lines).clamp(0, last) as u16;
    }

    /// How far the lesson text can scroll in its panel, if the panel is shown.
    pub(super) fn text_scroll_limit(&self) -> u16 {
        self.screen()
            .text
            .map_or(0, |area| scroll_limit(&self.lesson_text(), area))
    }

    /// Grabs the movable body drawn nearest to the cell, if any is near.
    fn press(&mut self, column: u16, row: u16) {
        if self.overlay.is_some() {
            return;
        }
        let Some((lane, canvas)) = self.screen().canvas_at(column, row) else {
            return;
        };
        let (sim, t) = (self.sim.as_ref(), self.time());
        let movable = (0..sim.body_count())
            .filter(|&b| !sim.is_fixed(b))
            .map(|b| {
                let (r, v) = sim.body(lane, b);
                (b, r, v)
            });
        let Some(body) = self.camera.nearest(canvas, t, (column, row), movable) else {
            return;
        };
        if self.paused {
            self.message = Some(
                "paused: the held body follows the cursor once the run goes on (space)".into(),
            );
        }
        self.grab = Some(Grab {
            body,
            lane,
            target: self.target_at(lane, canvas, body, (column, row)),
        });
        self.hold(self.grab);
    }

    /// Moves the held body's target to the cell, if it is on the body's canvas.
    fn drag(&mut self, column: u16, row: u16) {
        let Some(grab) = self.grab else { return };
        let Some(canvas) = self.screen().canvas_of(grab.lane, column, row) else {
            return;
        };
        self.grab = Some(Grab {
            target: self.target_at(grab.lane, canvas, grab.body, (column, row)),
            ..grab
        });
        self.hold(self.grab);
    }

    /// The scene point under a cell of a lane's canvas, at the depth of `body`.
    fn target_at(
        &self,
        lane: usize,
        canvas: ratatui::layout::Rect,
        body: usize,
        cell: (u16, u16),
    ) -> [f64; 3] {
        let bounds = self.camera.bounds(canvas, self.time());
        let (position, _) = self.sim.body(lane, body);
        self.camera
            .unproject(point_at(bounds, canvas, cell), position)
    }

    /// Ties the grabbed body to its target in every lane, or lets go.
    fn hold(&mut self, grab: Option<Grab>) {
        self.grab = grab;
        self.sim.set_hold(grab.map(|g| Hold {
            body: g.body,
            target: g.target,
        }));
    }
}
