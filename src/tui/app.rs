//! The application state, made of parts that each keep their own invariants: the lesson slot,
//! the lanes of the run, its clock, the panes, the windows and the camera. Only its `update`
//! module changes it, through the parts' methods; the view draws from a shared reference, through
//! the read methods here. No terminal here, so tests drive it directly.

mod clock;
mod lanes;
mod lessons;
mod panes;
mod update;
mod windows;

use ratatui::layout::Rect;

use crate::core::{ContactModel, Integrator};
use crate::extent::Extent;
use crate::lesson::{Lesson, LessonError};
use crate::palette::Theme;
use crate::simulation::Simulation;

use super::camera::Camera;
use super::history::LaneHistory;
use super::input::Mode;
use super::layout::{Screen, scroll_limit};
use super::report::ReportJob;
use clock::Clock;
pub use lanes::Grab;
use lanes::Lanes;
use lessons::Lessons;
use panes::Panes;
pub use panes::{Markers, MethodSet};
pub use windows::Overlay;
use windows::Windows;

/// How the app starts.
#[derive(Clone, Debug, Default)]
pub struct Options {
    pub ascii: bool,
    /// The methods that show a pane in the lesson the app opens with; none named means the
    /// lesson's own panes (`[sim] panes`, or the three).
    pub panes: Vec<Integrator>,
    /// The background the colours are chosen for.
    pub theme: Theme,
    /// The contact model of the lessons with collisions, instead of each lesson's own.
    pub contact: Option<ContactModel>,
}

/// The app's state, part by part.
pub struct App {
    lessons: Lessons,
    lanes: Lanes,
    clock: Clock,
    panes: Panes,
    windows: Windows,
    camera: Camera,
    /// The terminal's size.
    size: (u16, u16),
    theme: Theme,
    quit: bool,
}

impl App {
    pub fn new(lessons: Vec<Lesson>, current: usize, options: Options, size: (u16, u16)) -> Self {
        let lessons = Lessons::new(lessons, current, options.contact);
        let lesson = lessons.lesson();
        let clock = Clock::new(lesson);
        let markers = if options.ascii {
            Markers::Ascii
        } else {
            Markers::Braille
        };
        let named = if options.panes.is_empty() {
            &lesson.panes
        } else {
            &options.panes
        };
        let panes = Panes::new(named, markers);
        let lanes = lessons.lanes(clock.dt(), clock.steps_per_run(), panes.set().methods());
        let mut app = Self {
            camera: Camera::new(lesson.view, lesson.dimensions, Extent::default()),
            lessons,
            lanes,
            clock,
            panes,
            windows: Windows::new(),
            size,
            theme: options.theme,
            quit: false,
        };
        app.enter_lesson();
        app
    }

    pub fn lessons(&self) -> &[Lesson] {
        self.lessons.all()
    }

    /// The index of the current lesson in [`App::lessons`].
    pub fn current(&self) -> usize {
        self.lessons.current()
    }

    pub fn lesson(&self) -> &Lesson {
        self.lessons.lesson()
    }

    pub fn sim(&self) -> &dyn Simulation {
        self.lanes.sim()
    }

    pub fn histories(&self) -> &[LaneHistory] {
        self.lanes.histories()
    }

    pub fn grab(&self) -> Option<Grab> {
        self.lanes.grab()
    }

    pub fn dt(&self) -> f64 {
        self.clock.dt()
    }

    pub fn speed(&self) -> f64 {
        self.clock.speed()
    }

    /// The speed as a power of two.
    pub fn speed_doublings(&self) -> i32 {
        self.clock.speed_doublings()
    }

    /// Whether the last tick hit the step budget or ran out of time (the shown speed is then not
    /// reached).
    pub fn throttled(&self) -> bool {
        self.clock.throttled()
    }

    /// Steps taken since the run (re)started.
    pub fn steps(&self) -> u64 {
        self.clock.steps()
    }

    /// Steps in the lesson's duration at the current dt.
    pub fn steps_per_run(&self) -> u64 {
        self.clock.steps_per_run()
    }

    /// Counts restarts: t only ever decreases when this grows.
    pub fn generation(&self) -> u64 {
        self.clock.generation()
    }

    /// Simulated time of the run.
    pub fn time(&self) -> f64 {
        self.clock.time()
    }

    pub fn paused(&self) -> bool {
        self.clock.paused()
    }

    /// The set of methods that runs, a lane each.
    pub fn method_set(&self) -> MethodSet {
        self.panes.set()
    }

    /// Per lane, whether its pane is shown.
    pub fn panes(&self) -> &[bool] {
        self.panes.shown()
    }

    /// The lanes whose panes are shown.
    pub fn shown_lanes(&self) -> Vec<usize> {
        self.panes.lanes()
    }

    /// The methods of the shown panes, in pane order.
    pub fn shown_methods(&self) -> Vec<Integrator> {
        self.shown_lanes()
            .into_iter()
            .map(|lane| self.sim().method(lane))
            .collect()
    }

    /// The lane whose pane is drawn large, if one is.
    pub fn focus(&self) -> Option<usize> {
        self.panes.focus()
    }

    pub fn markers(&self) -> Markers {
        self.panes.markers()
    }

    pub fn trails(&self) -> bool {
        self.panes.trails()
    }

    /// Whether the panes draw the exact solution.
    pub fn exact(&self) -> bool {
        self.panes.exact()
    }

    pub fn log_energy(&self) -> bool {
        self.panes.log_energy()
    }

    pub fn message(&self) -> Option<&str> {
        self.windows.message()
    }

    pub fn overlay(&self) -> Option<Overlay> {
        self.windows.overlay()
    }

    /// How far the lesson-text panel is scrolled.
    pub fn text_scroll(&self) -> u16 {
        self.windows.text_scroll()
    }

    /// How far the lesson-text window is scrolled.
    pub fn window_scroll(&self) -> u16 {
        self.windows.window_scroll()
    }

    /// Which keys apply now.
    pub fn mode(&self) -> Mode {
        self.windows.mode()
    }

    pub fn report(&self) -> Option<&ReportJob> {
        self.lessons.report()
    }

    /// Why the running lesson's file did not read well when it was last saved (the last good
    /// lesson runs on), until it reads well again or `Esc` hides it.
    pub fn failed_read(&self) -> Option<&LessonError> {
        self.lessons.failed_read()
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    pub fn size(&self) -> (u16, u16) {
        self.size
    }

    /// The background the colours are chosen for.
    pub fn theme(&self) -> Theme {
        self.theme
    }

    pub fn quit(&self) -> bool {
        self.quit
    }

    /// The damper value critical damping has set, while it is on.
    pub fn critical_damping(&self) -> Option<f64> {
        self.lessons.critical_damping()
    }

    /// The contact model of the running lesson, where it has collisions.
    pub fn contact(&self) -> Option<ContactModel> {
        self.lessons.contact()
    }

    /// Whether any force of the running scene dissipates energy.
    pub fn is_damped(&self) -> bool {
        self.lessons.is_damped()
    }

    /// Whether the app has nothing to do until the next input.
    pub fn is_idle(&self) -> bool {
        self.paused() && !self.report().is_some_and(ReportJob::is_running)
    }

    /// The screen's layout at the app's size.
    pub fn screen(&self) -> Screen {
        let (width, height) = self.size;
        self.screen_in(Rect::new(0, 0, width, height))
    }

    /// The screen's layout over `area`.
    pub fn screen_in(&self, area: Rect) -> Screen {
        Screen::new(area, self.windows.text(), &self.shown_lanes(), self.focus())
    }

    /// The lesson's text (or its summary when it has none) with its placeholders filled from the
    /// running scene: `{dt}`, `{omega}`, `{omega_dt}`, `{zeta}`, `{duration}`.
    pub fn lesson_text(&self) -> String {
        self.lessons.text(self.dt())
    }

    /// How far the lesson text can scroll in its panel, if the panel is shown.
    pub fn text_scroll_limit(&self) -> u16 {
        self.screen()
            .text
            .map_or(0, |area| scroll_limit(&self.lesson_text(), area))
    }

    /// ω·dt with its name (ω_max·dt for more than one movable body), for a lesson with springs.
    pub fn omega_dt(&self) -> Option<(&'static str, f64)> {
        self.lessons.omega_dt(self.dt())
    }

    /// ` (ω·dt = 0.100)`, or nothing for a lesson without springs.
    pub fn omega_dt_text(&self) -> String {
        self.omega_dt().map_or_else(String::new, |(name, x)| {
            let x = crate::units::ratio_within(x, usize::MAX).unwrap_or_default();
            format!(" ({name} = {x})")
        })
    }

    /// What depends on the lesson but not on dt: the camera over the lesson's extent, and ω_max.
    fn enter_lesson(&mut self) {
        let extent = self.lessons.enter(self.lanes.sim());
        let lesson = self.lessons.lesson();
        self.camera.enter(lesson.view, lesson.dimensions, extent);
    }
}
