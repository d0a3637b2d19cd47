//! The application state, read through accessors. Only [`update`](super::update) changes it; the
//! view draws from a shared reference. No terminal here, so tests drive it directly.

use crate::core::{Integrator, VerletStart};
use crate::extent::Extent;
use crate::lesson::{Lesson, SceneOverride, simulate};
use crate::simulation::Simulation;
use crate::units::short;

use super::camera::Camera;
use super::history::LaneHistory;
use super::input::Mode;
use super::layout::Screen;
use super::report::ReportJob;

/// How the canvases draw points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Markers {
    Braille,
    HalfBlock,
    Ascii,
}

impl Markers {
    pub(super) fn next(self) -> Self {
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
    /// The keys, scrolled by `scroll` lines.
    Help {
        scroll: u16,
    },
    /// The lesson text, when the terminal is too narrow to show it beside the panes.
    Text,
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
#[derive(Clone, Debug, Default)]
pub struct Options {
    pub ascii: bool,
    /// The methods that show a pane; none named means the three the lessons are written for.
    pub panes: Vec<Integrator>,
}

pub struct App {
    pub(super) lessons: Vec<Lesson>,
    pub(super) current: usize,
    /// The extent of each lesson's motion, measured the first time it is shown.
    pub(super) extents: Vec<Option<Extent>>,
    pub(super) sim: Box<dyn Simulation>,
    pub(super) histories: Vec<LaneHistory>,
    /// Steps taken since the run (re)started.
    pub(super) steps: u64,
    /// Steps in the lesson's duration at the current dt; the run pauses when it gets there.
    pub(super) steps_per_run: u64,
    /// Counts restarts: t only ever decreases when this grows.
    pub(super) generation: u64,
    /// dt = lesson dt · 2^dt_doublings.
    pub(super) dt_doublings: i32,
    /// Speed = 2^speed_doublings simulated seconds per second.
    pub(super) speed_doublings: i32,
    /// Simulated seconds owed to the run by wall-clock time.
    pub(super) accumulator: f64,
    /// Whether the last tick hit the step budget (the shown speed is then not reached).
    pub(super) throttled: bool,
    /// Per lane, whether its pane is shown.
    pub(super) panes: Vec<bool>,
    pub(super) paused: bool,
    pub(super) trails: bool,
    pub(super) exact: bool,
    pub(super) text: bool,
    pub(super) text_scroll: u16,
    /// Whether the energy plots show log₁₀ of the energy error instead of the energies.
    pub(super) log_energy: bool,
    /// The lane whose pane is drawn large, if one is.
    pub(super) focus: Option<usize>,
    /// Whether the view is fitted to where the bodies are now (`z`) instead of the lesson's extent.
    pub(super) fitted: bool,
    pub(super) markers: Markers,
    pub(super) overlay: Option<Overlay>,
    /// How far the lesson-text window is scrolled.
    pub(super) window_scroll: u16,
    pub(super) camera: Camera,
    pub(super) grab: Option<Grab>,
    /// ω_max of the current lesson's springs.
    pub(super) omega: Option<f64>,
    pub(super) size: (u16, u16),
    pub(super) message: Option<String>,
    /// What the app has changed in the current lesson's scene (critical damping).
    pub(super) changes: SceneOverride,
    /// The last report asked for with `b`, measured or being measured.
    pub(super) report: Option<ReportJob>,
    pub(super) quit: bool,
}

impl App {
    pub fn new(lessons: Vec<Lesson>, current: usize, options: Options, size: (u16, u16)) -> Self {
        let lesson = &lessons[current];
        let changes = SceneOverride::default();
        let (sim, histories, steps_per_run) = fresh_run(lesson, changes, lesson.dt);
        let named = if options.panes.is_empty() {
            Integrator::all(VerletStart::Taylor).to_vec()
        } else {
            options.panes
        };
        let shown: Vec<bool> = Integrator::EVERY
            .iter()
            .map(|m| named.contains(m))
            .collect();
        let mut app = Self {
            extents: vec![None; lessons.len()],
            camera: Camera::new(lesson.view, lesson.dimensions, Extent::default()),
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
            panes: shown,
            paused: false,
            trails: true,
            exact: true,
            text: true,
            text_scroll: 0,
            log_energy: false,
            focus: None,
            fitted: false,
            markers: if options.ascii {
                Markers::Ascii
            } else {
                Markers::Braille
            },
            overlay: None,
            window_scroll: 0,
            grab: None,
            omega: None,
            size,
            message: None,
            changes,
            report: None,
            quit: false,
        };
        app.enter_lesson();
        app
    }

    pub fn lessons(&self) -> &[Lesson] {
        &self.lessons
    }

    /// The index of the current lesson in [`App::lessons`].
    pub fn current(&self) -> usize {
        self.current
    }

    pub fn lesson(&self) -> &Lesson {
        &self.lessons[self.current]
    }

    pub fn sim(&self) -> &dyn Simulation {
        self.sim.as_ref()
    }

    pub fn histories(&self) -> &[LaneHistory] {
        &self.histories
    }

    pub fn dt(&self) -> f64 {
        self.lesson().dt * f64::powi(2.0, self.dt_doublings)
    }

    pub fn speed(&self) -> f64 {
        f64::powi(2.0, self.speed_doublings)
    }

    /// Steps taken since the run (re)started.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Steps in the lesson's duration at the current dt.
    pub fn steps_per_run(&self) -> u64 {
        self.steps_per_run
    }

    /// Counts restarts: t only ever decreases when this grows.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Simulated time of the run.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt()
    }

    /// Per lane, whether its pane is shown.
    pub fn panes(&self) -> &[bool] {
        &self.panes
    }

    /// The lanes whose panes are shown.
    pub fn shown_lanes(&self) -> Vec<usize> {
        (0..self.panes.len()).filter(|&l| self.panes[l]).collect()
    }

    /// The methods of the shown panes, in pane order.
    pub fn shown_methods(&self) -> Vec<Integrator> {
        self.shown_lanes()
            .into_iter()
            .map(|lane| self.sim.method(lane))
            .collect()
    }

    pub fn paused(&self) -> bool {
        self.paused
    }

    pub fn message(&self) -> Option<&str> {
        self.message.as_deref()
    }

    pub fn overlay(&self) -> Option<Overlay> {
        self.overlay
    }

    pub fn grab(&self) -> Option<Grab> {
        self.grab
    }

    pub fn report(&self) -> Option<&ReportJob> {
        self.report.as_ref()
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    pub fn markers(&self) -> Markers {
        self.markers
    }

    pub fn log_energy(&self) -> bool {
        self.log_energy
    }

    /// The lane whose pane is drawn large, if one is.
    pub fn focus(&self) -> Option<usize> {
        self.focus
    }

    pub fn size(&self) -> (u16, u16) {
        self.size
    }

    pub fn quit(&self) -> bool {
        self.quit
    }

    /// The damper value critical damping has set, while it is on.
    pub fn critical_damping(&self) -> Option<f64> {
        self.changes.spring_damping.map(|(_, damping)| damping)
    }

    /// Whether any force of the running scene dissipates energy.
    pub fn is_damped(&self) -> bool {
        self.lesson().is_damped() || self.critical_damping().is_some_and(|c| c > 0.0)
    }

    /// Whether the app has nothing to do until the next input.
    pub fn is_idle(&self) -> bool {
        self.paused && !self.report.as_ref().is_some_and(ReportJob::is_running)
    }

    /// Which keys apply now.
    pub fn mode(&self) -> Mode {
        match self.overlay {
            Some(Overlay::Picker { .. }) => Mode::Picker,
            Some(Overlay::Report) => Mode::Report,
            Some(Overlay::Help { .. } | Overlay::Text) => Mode::Window,
            None => Mode::Panes,
        }
    }

    /// The screen's layout at the app's size.
    pub fn screen(&self) -> Screen {
        let (width, height) = self.size;
        Screen::new(
            ratatui::layout::Rect::new(0, 0, width, height),
            self.text,
            &self.shown_lanes(),
            self.focus,
        )
    }

    /// The lesson's text (or its summary when it has none) with its placeholders filled from the
    /// running scene: `{dt}`, `{omega}`, `{omega_dt}`, `{zeta}`, `{duration}`. A placeholder that
    /// does not apply (ω without springs, ζ without a single oscillator) reads "—".
    pub fn lesson_text(&self) -> String {
        let lesson = self.lesson();
        let text = if lesson.text.is_empty() {
            &lesson.summary
        } else {
            &lesson.text
        };
        let or_dash = |x: Option<f64>| x.map_or_else(|| "—".to_owned(), short);
        text.replace("{dt}", &short(self.dt()))
            .replace("{omega}", &or_dash(self.omega))
            .replace("{omega_dt}", &or_dash(self.omega.map(|w| w * self.dt())))
            .replace("{zeta}", &or_dash(lesson.damping_ratio(self.changes)))
            .replace("{duration}", &short(lesson.duration))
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

    /// What depends on the lesson but not on dt: the camera over the lesson's extent, and ω_max.
    pub(super) fn enter_lesson(&mut self) {
        let lesson = &self.lessons[self.current];
        let extent = *self.extents[self.current].get_or_insert_with(|| Extent::of(lesson));
        self.fitted = false;
        self.camera = Camera {
            extent,
            view: lesson.view,
            dimensions: lesson.dimensions,
            ..self.camera
        };
        self.omega = self.sim.highest_frequency();
    }
}

/// A run of the lesson's scene with `changes` at `dt` under every method, with empty histories,
/// and the steps of the lesson's duration.
pub(super) fn fresh_run(
    lesson: &Lesson,
    changes: SceneOverride,
    dt: f64,
) -> (Box<dyn Simulation>, Vec<LaneHistory>, u64) {
    // One lane a method, in pane order; the references' panes open hidden, but run all the same,
    // so that showing one shows it at the same step as the others.
    let sim = simulate(lesson, changes, &Integrator::EVERY, dt);
    let steps_per_run = crate::run::steps_for(lesson.duration, dt)
        .unwrap_or(crate::run::MAX_STEPS)
        .max(1);
    let histories = (0..sim.lane_count())
        .map(|lane| LaneHistory::new(sim.as_ref(), lane, steps_per_run))
        .collect();
    (sim, histories, steps_per_run)
}
