//! The only code that changes the app: an [`Action`] applied, time passing, a step taken. Each
//! part keeps its own invariants; what is here ties them together and says what happened.

use std::time::{Duration, Instant};

use ratatui::crossterm::event::Event;
use ratatui::layout::Rect;

use crate::units::short;

use super::clock::{DtRefusal, MAX_DT_DOUBLINGS};
use super::lessons::Reload;
use super::{App, Grab, Overlay};
use crate::lesson::{Lesson, LessonError};
use crate::tui::camera::point_at;
use crate::tui::input::{Action, action_for};
use crate::tui::layout::{PaneRects, has_room_for_text};

/// Body evaluations between two looks at the clock in a tick: some tens of microseconds of
/// stepping, far inside the tick's half frame.
const CLOCK_READ_EVERY: u64 = 10_000;

impl App {
    /// Handles one terminal event: what it means in the current mode, applied.
    pub fn update(&mut self, event: &Event) {
        if let Some(action) = action_for(event, self.mode(), self.panes.shown().len()) {
            self.apply(action);
        }
    }

    pub fn apply(&mut self, action: Action) {
        // A key or a release clears the last message; a press, a drag and a resize leave it.
        if !matches!(
            action,
            Action::Press { .. } | Action::Drag { .. } | Action::Resize { .. }
        ) {
            self.windows.clear_message();
        }
        match action {
            Action::Quit => self.quit = true,
            Action::Escape => {
                if !self.windows.close() && !self.lessons.dismiss_failed_read() {
                    self.quit = true;
                }
            }
            Action::TogglePane(lane) => {
                if !self.panes.toggle(lane) {
                    self.windows.say("at least one pane stays on");
                }
            }
            Action::NextMethodSet => {
                let set = self.panes.next_set();
                // A run paused at the lesson's end goes on from the start; a pause stays.
                let over = self.clock.is_over();
                self.restart();
                if over {
                    self.clock.resume();
                }
                let n = set.methods().len();
                self.windows.say(format!(
                    "methods: {} (keys 1-{n}); the run restarted",
                    set.name()
                ));
            }
            Action::NextLesson => self.switch_lesson(self.lessons.after(1)),
            Action::PreviousLesson => self.switch_lesson(self.lessons.after(-1)),
            Action::OpenReport => {
                self.lessons.open_report(self.shown_methods());
                self.windows.open(Overlay::Report);
            }
            Action::OpenPicker => self.windows.open(Overlay::Picker {
                selected: self.lessons.current(),
            }),
            Action::PickerMove(delta) => self.windows.picker_move(delta, self.lessons.all().len()),
            Action::PickerChoose => {
                if let Some(index) = self.windows.picker_choose() {
                    self.switch_lesson(index);
                }
            }
            Action::TogglePause => self.clock.toggle_pause(),
            Action::StepOnce => {
                self.clock.pause();
                self.step();
            }
            Action::ScaleDt(doubling) => self.scale_dt(doubling),
            Action::ScaleSpeed(doubling) => self.clock.scale_speed(doubling),
            Action::Reset => {
                self.restart();
                self.clock.resume();
                self.windows.say("reset");
            }
            Action::ToggleTrails => self.panes.toggle_trails(),
            Action::ToggleExact => {
                self.panes.toggle_exact();
                if self.lesson().exact.is_none() {
                    self.windows.say("this lesson has no exact solution");
                }
            }
            Action::ToggleText if !has_room_for_text(self.size.0, self.shown_lanes().len()) => {
                self.windows.open_text_window();
            }
            Action::ToggleText => self.windows.toggle_text(),
            Action::ToggleLogEnergy => self.toggle_log_energy(),
            Action::ToggleFit => self.toggle_fit(),
            Action::CycleFocus => {
                if !self.panes.cycle_focus() {
                    self.windows.say("one pane: nothing to focus");
                }
            }
            Action::ScrollWindow(lines) => {
                let methods = self.panes.set().methods();
                self.windows.scroll_window(lines, self.size, methods);
            }
            Action::ToggleCriticalDamping => self.toggle_critical_damping(),
            Action::NextContactModel => self.next_contact_model(),
            Action::ScrollText(lines) => {
                let last = self.text_scroll_limit();
                self.windows.scroll_text(lines, last);
            }
            Action::CycleMarkers => {
                let markers = self.panes.cycle_markers();
                self.windows.say(format!("markers: {}", markers.name()));
            }
            Action::ToggleHelp => self.windows.toggle_help(),
            Action::Rotate(yaw, pitch) => self.camera.turn(yaw, pitch),
            Action::Press { column, row } => self.press(column, row),
            Action::Drag { column, row } => self.drag(column, row),
            Action::Release => self.lanes.hold(None),
            Action::Resize { width, height } => self.size = (width, height),
            // The frame loop suspends the process; there is nothing to change here.
            Action::Suspend => {}
            Action::LessonFile(read) => self.reload(*read),
        }
    }

    /// A lesson file read again. A new lesson replaces the old and, if it is the one running,
    /// its run restarts with the keys' state kept where it still applies: the set of methods and
    /// the panes (unless the file's `panes` changed), how they draw, the speed, a pause (unless the run had reached its end), dt as doubled or halved
    /// (unless the file's dt changed), the 3-D rotation; the view's fit, critical damping and a
    /// held body go (docs/guide.md). A failed read is drawn over the panes, and the last good
    /// lesson runs on.
    fn reload(&mut self, read: Result<Lesson, LessonError>) {
        let origin = match &read {
            Ok(lesson) => lesson.origin.clone(),
            Err(error) => error.origin.clone(),
        };
        let panes = self.lesson().panes.clone();
        match self.lessons.reload(read) {
            None | Some(Reload::Failed | Reload::Unchanged { recovered: false }) => {}
            Some(Reload::Unchanged { recovered: true }) => self.windows.say(format!(
                "{origin} reads well again: the lesson is as it was"
            )),
            Some(Reload::Replaced { current: false }) => self.windows.say(format!(
                "{origin} read again: the new lesson shows when chosen"
            )),
            Some(Reload::Replaced { current: true }) => {
                let over = self.clock.is_over();
                let dt_reset = self.clock.reload(self.lessons.lesson());
                let panes_reset = self.lesson().panes != panes;
                if panes_reset {
                    self.panes.show(&self.lessons.lesson().panes.clone());
                }
                self.restart();
                self.enter_lesson();
                if over {
                    self.clock.resume();
                }
                if self.overlay() == Some(Overlay::Report) {
                    self.lessons.open_report(self.shown_methods());
                }
                let dt = if dt_reset {
                    format!("; dt is the file's new {} s", short(self.dt()))
                } else {
                    String::new()
                };
                let panes = if panes_reset {
                    "; the panes are the file's new ones"
                } else {
                    ""
                };
                self.windows
                    .say(format!("{origin} reloaded: the run restarted{dt}{panes}"));
            }
        }
    }

    /// One step of every lane, recorded in the histories; pauses at the end of the lesson's
    /// duration (space runs on).
    pub fn step(&mut self) {
        let over = self.clock.count_step();
        self.lanes.step(self.clock.steps());
        if over {
            self.windows.say(format!(
                "the lesson's {} s are over: space runs on, r starts again",
                short(self.lesson().duration)
            ));
        }
    }

    /// Advances the simulation by the steps that `elapsed` wall-clock time owes it, and takes in
    /// the report's progress.
    pub fn tick(&mut self, elapsed: Duration) {
        self.tick_until(elapsed, None);
    }

    /// [`App::tick`], stopping once `deadline` has passed, so that a tick fits its frame whatever
    /// a step costs on this machine: what it still owed is forgiven and the clock shows as
    /// throttled, as at the step budget. The clock is read every [`CLOCK_READ_EVERY`] body
    /// evaluations (every step on a big scene), not at every step: on a small one a read costs
    /// about as much as the step.
    pub fn tick_until(&mut self, elapsed: Duration, deadline: Option<Instant>) {
        self.lessons.poll_report();
        if self.clock.paused() {
            return;
        }
        let steps = self.clock.owed_steps(elapsed, self.lanes.steps_per_tick());
        let read_every = self.lanes.steps_of(CLOCK_READ_EVERY);
        for taken in 0..steps {
            if taken.is_multiple_of(read_every)
                && deadline.is_some_and(|deadline| Instant::now() >= deadline)
            {
                self.clock.throttle();
                break;
            }
            self.step();
            if self.clock.paused() {
                self.clock.forgive();
                break;
            }
        }
    }

    /// `e`: the energy plots switch between the energies and log₁₀ of the error; where no pane
    /// has room for its plot (five panes at 80×24), a message says so rather than nothing
    /// happening.
    fn toggle_log_energy(&mut self) {
        let log = self.panes.toggle_log_energy();
        let screen = self.screen();
        let plotted = screen
            .panes
            .iter()
            .any(|&(_, outer)| PaneRects::new(outer).has_chart());
        if !screen.too_small && !plotted {
            let plots = if log {
                "log₁₀|ΔE/E₀|"
            } else {
                "energies"
            };
            self.windows.say(format!(
                "energy plots: {plots}; no pane has room for one (fewer panes, or taller)"
            ));
        }
    }

    /// Starts the current lesson again at the current dt, under the current set of methods.
    fn restart(&mut self) {
        self.clock.restart();
        self.lanes = self.lessons.lanes(
            self.clock.dt(),
            self.clock.steps_per_run(),
            self.panes.set().methods(),
        );
    }

    /// Another lesson, opened with the panes it is written for.
    fn switch_lesson(&mut self, index: usize) {
        self.lessons.select(index);
        self.clock.enter(self.lessons.lesson());
        self.windows.rewind_text();
        self.panes.show(&self.lessons.lesson().panes.clone());
        self.restart();
        self.enter_lesson();
        self.clock.resume();
        self.windows.say(format!("lesson: {}", self.lesson().title));
    }

    fn scale_dt(&mut self, doubling: i32) {
        match self.clock.scale_dt(doubling) {
            Ok(()) => {}
            Err(DtRefusal::Doublings) => {
                return self.windows.say(format!(
                    "dt stays within 2^±{MAX_DT_DOUBLINGS} of the lesson's"
                ));
            }
            Err(DtRefusal::NotFinite(dt)) => {
                return self.windows.say(format!(
                    "dt stays {} s: {} would be {dt} s",
                    short(self.dt()),
                    if doubling > 0 {
                        "twice that"
                    } else {
                        "half of that"
                    },
                ));
            }
        }
        self.restart();
        self.windows.say(format!(
            "dt = {} s{}; the run restarted",
            short(self.dt()),
            self.omega_dt_text()
        ));
    }

    /// Switches a single oscillator between critical damping (ζ = 1) and its own damping.
    fn toggle_critical_damping(&mut self) {
        match self.lessons.toggle_critical_damping() {
            Ok((state, damping)) => {
                self.restart();
                self.windows.say(format!(
                    "{state}: c = {} N·s/m; the run restarted",
                    short(damping)
                ));
            }
            Err(why) => self.windows.say(why),
        }
    }

    /// Switches a lesson with collisions to the next contact model.
    fn next_contact_model(&mut self) {
        match self.lessons.next_contact() {
            Some(model) => {
                self.restart();
                self.windows.say(format!(
                    "contact model: {} ({}); the run restarted",
                    model.name(),
                    model.summary()
                ));
            }
            None => self
                .windows
                .say("k switches the contact model of a lesson with collisions (bouncing-ball)"),
        }
    }

    /// `z`: the view fitted to where every shown pane's bodies are now, or the lesson's again.
    fn toggle_fit(&mut self) {
        if self.camera.is_fitted() {
            self.camera.fit(None);
            self.windows.say("view: the lesson's extent");
            return;
        }
        let window = self.camera.lesson_extent().window;
        let spatial = self.camera.is_spatial();
        match self
            .lanes
            .extent_around(&self.shown_lanes(), spatial, window)
        {
            Some(fit) => {
                self.camera.fit(Some(fit));
                self.windows
                    .say("view: fitted to every pane's bodies (z: back)");
            }
            None => self.windows.say("no body has a finite position to fit"),
        }
    }

    /// Grabs the movable body drawn nearest to the cell, if any is near.
    fn press(&mut self, column: u16, row: u16) {
        if self.overlay().is_some() {
            return;
        }
        let Some((lane, canvas)) = self.screen().canvas_at(column, row) else {
            return;
        };
        let (sim, t) = (self.sim(), self.time());
        let movable = (0..sim.body_count())
            .filter(|&b| !sim.is_fixed(b))
            .map(|b| {
                let (r, v) = sim.body(lane, b);
                (b, r, v)
            });
        let Some(body) = self.camera.nearest(canvas, t, (column, row), movable) else {
            return;
        };
        if self.paused() {
            self.windows
                .say("paused: the held body follows the cursor once the run goes on (space)");
        }
        let grab = Grab {
            body,
            lane,
            target: self.target_at(lane, canvas, body, (column, row)),
        };
        self.lanes.hold(Some(grab));
    }

    /// Moves the held body's target to the cell, if it is on the body's canvas.
    fn drag(&mut self, column: u16, row: u16) {
        let Some(grab) = self.grab() else { return };
        let Some(canvas) = self.screen().canvas_of(grab.lane, column, row) else {
            return;
        };
        let grab = Grab {
            target: self.target_at(grab.lane, canvas, grab.body, (column, row)),
            ..grab
        };
        self.lanes.hold(Some(grab));
    }

    /// The scene point under a cell of a lane's canvas, at the depth of `body`.
    fn target_at(&self, lane: usize, canvas: Rect, body: usize, cell: (u16, u16)) -> [f64; 3] {
        let bounds = self.camera.bounds(canvas, self.time());
        let (position, _) = self.sim().body(lane, body);
        self.camera
            .unproject(point_at(bounds, canvas, cell), position)
    }
}
