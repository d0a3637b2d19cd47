//! The application state and everything that changes it: `update` for input, `tick` for time.
//! No terminal here, so tests drive it directly.

use std::time::Duration;

use crate::core::{Integrator, VerletStart};
use crate::lesson::{ExactFit, Lesson, View};
use crate::run::{Simulation, simulate};

use super::history::LaneHistory;
use super::input::{Action, action_for};
use super::report::ReportJob;
use super::view::{self, Bounds};

/// The longest wall-clock interval one tick may simulate: after a stall the simulation resumes
/// instead of racing to catch up.
pub const MAX_TICK: Duration = Duration::from_millis(100);
/// The most body-steps one tick may take, so that a tiny dt slows the simulation, not the screen.
const MAX_BODY_STEPS_PER_TICK: u64 = 3_000_000;
/// dt may be doubled or halved this many times from the lesson's.
const MAX_DT_DOUBLINGS: i32 = 10;
const SPEEDS: std::ops::RangeInclusive<i32> = -6..=6;

/// How the canvases draw points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Markers {
    Braille,
    HalfBlock,
    Ascii,
}

impl Markers {
    fn next(self) -> Self {
        match self {
            Self::Braille => Self::HalfBlock,
            Self::HalfBlock => Self::Ascii,
            Self::Ascii => Self::Braille,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Braille => "Braille",
            Self::HalfBlock => "half-block",
            Self::Ascii => "ASCII",
        }
    }
}

/// A window over the panes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Overlay {
    Help,
    Picker {
        selected: usize,
    },
    /// Speed against error for the current lesson.
    Report,
}

/// A body held by the mouse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grab {
    pub body: usize,
    pub lane: usize,
    pub target: [f64; 3],
}

/// How the app starts.
#[derive(Clone, Debug)]
pub struct Options {
    pub ascii: bool,
    /// Which of Euler, Euler-Cromer, Verlet show a pane.
    pub panes: [bool; 3],
}

impl Default for Options {
    fn default() -> Self {
        Self {
            ascii: false,
            panes: [true; 3],
        }
    }
}

pub struct App {
    pub lessons: Vec<Lesson>,
    pub current: usize,
    pub sim: Box<dyn Simulation>,
    pub histories: Vec<LaneHistory>,
    /// Steps taken since the run (re)started.
    pub steps: u64,
    /// Steps in the lesson's duration at the current dt; the run pauses when it gets there.
    pub steps_per_run: u64,
    /// Counts restarts: t only ever decreases when this grows.
    pub generation: u64,
    /// dt = lesson dt · 2^dt_doublings.
    pub dt_doublings: i32,
    /// Speed = 2^speed_doublings simulated seconds per second.
    pub speed_doublings: i32,
    accumulator: f64,
    /// Whether the last tick hit the step budget (the shown speed is then not reached).
    pub throttled: bool,
    pub panes: [bool; 3],
    pub paused: bool,
    pub trails: bool,
    pub exact: bool,
    pub text: bool,
    pub text_scroll: u16,
    pub markers: Markers,
    pub overlay: Option<Overlay>,
    /// Yaw and pitch of the 3-D view, radians.
    pub rotation: (f64, f64),
    pub grab: Option<Grab>,
    /// Where the canvases map scene coordinates, fixed at each restart so panes stay comparable.
    pub bounds: Bounds,
    pub omega: Option<f64>,
    pub size: (u16, u16),
    pub message: Option<String>,
    /// The lesson's own damping while `c` has set critical damping.
    pub own_damping: Option<f64>,
    /// The last report asked for with `b`, measured or being measured.
    pub report: Option<ReportJob>,
    pub quit: bool,
}

impl App {
    pub fn new(lessons: Vec<Lesson>, current: usize, options: Options, size: (u16, u16)) -> Self {
        let (sim, histories, steps_per_run) = fresh_run(&lessons[current], lessons[current].dt);
        let mut app = Self {
            lessons,
            current,
            sim,
            histories,
            steps: 0,
            steps_per_run,
            generation: 0,
            dt_doublings: 0,
            speed_doublings: 0,
            accumulator: 0.0,
            throttled: false,
            panes: if options.panes.contains(&true) {
                options.panes
            } else {
                [true; 3]
            },
            paused: false,
            trails: true,
            exact: true,
            text: true,
            text_scroll: 0,
            markers: if options.ascii {
                Markers::Ascii
            } else {
                Markers::Braille
            },
            overlay: None,
            rotation: (0.5, 0.35),
            grab: None,
            bounds: Bounds::default(),
            omega: None,
            size,
            message: None,
            own_damping: None,
            report: None,
            quit: false,
        };
        app.enter_lesson();
        app
    }

    /// What depends on the lesson but not on dt: the canvas bounds and ω_max.
    fn enter_lesson(&mut self) {
        self.bounds = view::bounds(self.lesson());
        self.omega = self.sim.highest_frequency();
    }

    pub fn lesson(&self) -> &Lesson {
        &self.lessons[self.current]
    }

    pub fn dt(&self) -> f64 {
        self.lesson().dt * f64::powi(2.0, self.dt_doublings)
    }

    pub fn speed(&self) -> f64 {
        f64::powi(2.0, self.speed_doublings)
    }

    /// Simulated time of the run.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt()
    }

    pub fn integrators(&self) -> &[Integrator] {
        self.sim.lanes()
    }

    /// Starts the current lesson again at the current dt.
    pub fn restart(&mut self) {
        let dt = self.dt();
        (self.sim, self.histories, self.steps_per_run) = fresh_run(&self.lessons[self.current], dt);
        self.steps = 0;
        self.accumulator = 0.0;
        self.grab = None;
        self.generation += 1;
    }

    /// Sets the oscillator's spring damper to c = 2√(k·m) − drag (ζ = 1), or back to its own.
    fn toggle_critical_damping(&mut self) {
        let lesson = &mut self.lessons[self.current];
        let Some(ExactFit::Harmonic { body, spring }) = lesson.exact else {
            self.message =
                Some("c sets critical damping on a single oscillator (damped-oscillator)".into());
            return;
        };
        let mass = lesson.bodies[body].mass.unwrap_or(1.0);
        let critical = 2.0 * (lesson.springs[spring].stiffness * mass).sqrt();
        if self.own_damping.is_none() && lesson.drag >= critical {
            self.message = Some("the drag alone is already at or over critical damping".into());
            return;
        }
        let spring = &mut lesson.springs[spring];
        let damping = match self.own_damping.take() {
            Some(own) => own,
            None => {
                self.own_damping = Some(spring.damping);
                critical - lesson.drag
            }
        };
        spring.damping = damping;
        self.report = None; // measured with the other damping
        let state = if self.own_damping.is_some() {
            "critical damping"
        } else {
            "the lesson's damping"
        };
        self.restart();
        self.message = Some(format!(
            "{state}: c = {} N·s/m; the run restarted",
            view::short(damping)
        ));
    }

    fn switch_lesson(&mut self, index: usize) {
        if let Some(own) = self.own_damping.take()
            && let Some(ExactFit::Harmonic { spring, .. }) = self.lessons[self.current].exact
        {
            self.lessons[self.current].springs[spring].damping = own;
        }
        self.current = index;
        self.dt_doublings = 0;
        self.text_scroll = 0;
        self.restart();
        self.enter_lesson();
        self.paused = false;
        self.message = Some(format!("lesson: {}", self.lesson().title));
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
                view::short(self.lesson().duration)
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
        let budget = (MAX_BODY_STEPS_PER_TICK / (3 * self.sim.body_count() as u64).max(1)).max(1);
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

    /// Whether the app has nothing to do until the next input.
    pub fn is_idle(&self) -> bool {
        self.paused && !self.report.as_ref().is_some_and(ReportJob::is_running)
    }

    /// Handles one terminal event.
    pub fn update(&mut self, event: &ratatui::crossterm::event::Event) {
        use ratatui::crossterm::event::{Event, MouseButton, MouseEventKind};
        match event {
            Event::Resize(w, h) => self.size = (*w, *h),
            Event::Mouse(mouse) => match mouse.kind {
                MouseEventKind::Down(MouseButton::Left) => self.press(mouse.column, mouse.row),
                MouseEventKind::Drag(MouseButton::Left) => self.drag(mouse.column, mouse.row),
                MouseEventKind::Up(MouseButton::Left) => self.release(),
                MouseEventKind::ScrollDown => self.scroll_text(3),
                MouseEventKind::ScrollUp => self.scroll_text(-3),
                _ => {}
            },
            Event::Key(key) => {
                if let Some(action) = action_for(key, self.overlay) {
                    self.apply(action);
                }
            }
            _ => {}
        }
    }

    pub fn apply(&mut self, action: Action) {
        self.message = None;
        match action {
            Action::Quit => self.quit = true,
            Action::Escape => match self.overlay {
                Some(_) => self.overlay = None,
                None => self.quit = true,
            },
            Action::TogglePane(lane) => {
                let mut panes = self.panes;
                panes[lane] = !panes[lane];
                if panes.contains(&true) {
                    self.panes = panes;
                } else {
                    self.message = Some("at least one pane stays on".into());
                }
            }
            Action::NextLesson => self.switch_lesson((self.current + 1) % self.lessons.len()),
            Action::PreviousLesson => {
                self.switch_lesson((self.current + self.lessons.len() - 1) % self.lessons.len())
            }
            Action::OpenReport => {
                if self
                    .report
                    .as_ref()
                    .is_none_or(|job| job.lesson != self.current)
                {
                    self.report = Some(ReportJob::start(self.lesson(), self.current));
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
            Action::ScaleDt(doubling) => {
                let next = self.dt_doublings + doubling;
                if next.abs() > MAX_DT_DOUBLINGS {
                    self.message = Some(format!(
                        "dt stays within 2^±{MAX_DT_DOUBLINGS} of the lesson's"
                    ));
                } else {
                    self.dt_doublings = next;
                    self.restart();
                    self.message = Some(format!(
                        "dt = {} s{}; the run restarted",
                        view::short(self.dt()),
                        self.omega_dt_text()
                    ));
                }
            }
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
            Action::ToggleText => self.text = !self.text,
            Action::ToggleCriticalDamping => self.toggle_critical_damping(),
            Action::ScrollText(lines) => self.scroll_text(lines),
            Action::CycleMarkers => {
                self.markers = self.markers.next();
                self.message = Some(format!("markers: {}", self.markers.name()));
            }
            Action::ToggleHelp => {
                self.overlay = if self.overlay == Some(Overlay::Help) {
                    None
                } else {
                    Some(Overlay::Help)
                }
            }
            Action::Rotate(yaw, pitch) => {
                if self.sim.dimensions() == 3 {
                    self.rotation.0 += yaw;
                    self.rotation.1 = (self.rotation.1 + pitch).clamp(-1.5, 1.5);
                }
            }
        }
    }

    /// ` (ω·dt = 0.10)`, or nothing for a lesson without springs.
    pub fn omega_dt_text(&self) -> String {
        match self.omega {
            Some(omega) => {
                let name = if self.lesson().movable_bodies() == 1 {
                    "ω·dt"
                } else {
                    "ω_max·dt"
                };
                format!(" ({name} = {:.3})", omega * self.dt())
            }
            None => String::new(),
        }
    }

    fn scroll_text(&mut self, lines: i64) {
        let last = view::text_scroll_limit(self) as i64;
        self.text_scroll = (self.text_scroll as i64 + lines).clamp(0, last) as u16;
    }

    fn press(&mut self, column: u16, row: u16) {
        if self.overlay.is_some() {
            return;
        }
        let screen = view::Screen::layout(self);
        let Some((lane, point)) = screen.canvas_point(self, column, row) else {
            return;
        };
        let Some(body) = view::nearest_body(self, &screen, lane, column, row) else {
            return;
        };
        let (position, _) = self.sim.body(lane, body);
        let target = view::unproject(self, point, position);
        self.grab = Some(Grab { body, lane, target });
        self.tether();
    }

    fn drag(&mut self, column: u16, row: u16) {
        let Some(grab) = self.grab else { return };
        let screen = view::Screen::layout(self);
        let Some(point) = screen.canvas_point_in(self, grab.lane, column, row) else {
            return;
        };
        let (position, _) = self.sim.body(grab.lane, grab.body);
        self.grab = Some(Grab {
            target: view::unproject(self, point, position),
            ..grab
        });
        self.tether();
    }

    fn release(&mut self) {
        self.grab = None;
        self.sim.set_tether(None);
    }

    /// A stiff, well damped spring to the cursor: ω·dt = 0.5 and damping ratio 0.7 for the held
    /// body alone, inside every integrator's stability limit.
    fn tether(&mut self) {
        let Some(grab) = self.grab else { return };
        let mass = self.sim.mass(grab.body);
        let omega = 0.5 / self.dt();
        self.sim.set_tether(Some((
            grab.body,
            grab.target,
            mass * omega * omega,
            2.0 * 0.7 * mass * omega,
        )));
    }

    /// Whether the view plots positions against each other (so springs can be drawn).
    pub fn is_spatial(&self) -> bool {
        self.lesson().view == View::Xy
    }
}

/// A run of the lesson at `dt` under the three integrators, with empty histories, and the steps
/// of the lesson's duration.
fn fresh_run(lesson: &Lesson, dt: f64) -> (Box<dyn Simulation>, Vec<LaneHistory>, u64) {
    let sim = simulate(lesson, &Integrator::all(VerletStart::Taylor), dt);
    let steps_per_run = crate::run::steps_for(lesson.duration, dt)
        .unwrap_or(crate::run::MAX_STEPS)
        .max(1);
    let histories = (0..3)
        .map(|lane| LaneHistory::new(sim.as_ref(), lane, steps_per_run))
        .collect();
    (sim, histories, steps_per_run)
}
