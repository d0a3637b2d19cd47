//! The lesson slot: the lessons the app offers, the one running with what the app has changed in
//! its scene, the report measured of it, and the last failed read of a lesson file.

use crate::core::{ContactModel, Integrator};
use crate::extent::Extent;
use crate::lesson::{ExactFit, Lesson, LessonError, NoCriticalDamping, SceneOverride};
use crate::simulation::Simulation;
use crate::units::short;

use super::lanes::Lanes;
use crate::tui::report::ReportJob;

/// The lessons, the current one with the app's changes to its scene, and its report.
pub struct Lessons {
    lessons: Vec<Lesson>,
    current: usize,
    /// The extent of each lesson's motion, measured the first time it is shown.
    extents: Vec<Option<Extent>>,
    /// What the app has changed in the current lesson's scene (critical damping), and the
    /// contact model chosen for every lesson with collisions, which a change of lesson keeps.
    changes: SceneOverride,
    /// ω_max of the current lesson's springs.
    omega: Option<f64>,
    /// The last report asked for with `b`, measured or being measured, with the current changes.
    report: Option<ReportJob>,
    /// The last read of a lesson file that failed, with the index of the lesson it was read
    /// for, until the file reads well again (or it is dismissed).
    failed_read: Option<(usize, LessonError)>,
}

/// What reading a lesson's file again changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reload {
    /// The file holds no lesson: the error is kept, the last good lesson stays.
    Failed,
    /// The file holds the lesson as it was; `recovered` if its last read had failed.
    Unchanged { recovered: bool },
    /// The file holds a new lesson, which replaced the old; `current` if it is the one running
    /// (whose run must then restart).
    Replaced { current: bool },
}

impl Lessons {
    pub fn new(lessons: Vec<Lesson>, current: usize, contact: Option<ContactModel>) -> Self {
        Self {
            extents: vec![None; lessons.len()],
            lessons,
            current,
            changes: SceneOverride {
                contact,
                ..SceneOverride::default()
            },
            omega: None,
            report: None,
            failed_read: None,
        }
    }

    pub fn all(&self) -> &[Lesson] {
        &self.lessons
    }

    /// The index of the current lesson in [`Lessons::all`].
    pub fn current(&self) -> usize {
        self.current
    }

    pub fn lesson(&self) -> &Lesson {
        &self.lessons[self.current]
    }

    /// The lesson `by` places after the current one, round the list.
    pub fn after(&self, by: isize) -> usize {
        (self.current as isize + by).rem_euclid(self.lessons.len() as isize) as usize
    }

    pub fn report(&self) -> Option<&ReportJob> {
        self.report.as_ref()
    }

    /// The damper value critical damping has set, while it is on.
    pub fn critical_damping(&self) -> Option<f64> {
        self.changes.spring_damping.map(|(_, damping)| damping)
    }

    /// Whether any force of the running scene dissipates energy.
    pub fn is_damped(&self) -> bool {
        self.lesson().is_damped() || self.critical_damping().is_some_and(|c| c > 0.0)
    }

    /// The lanes of a fresh run of the current lesson with the app's changes, under `methods`.
    pub fn lanes(&self, dt: f64, steps_per_run: u64, methods: &[Integrator]) -> Lanes {
        Lanes::new(self.lesson(), self.changes, dt, steps_per_run, methods)
    }

    /// No change to a lesson but the contact model chosen.
    fn unchanged(&self) -> SceneOverride {
        SceneOverride {
            contact: self.changes.contact,
            ..SceneOverride::default()
        }
    }

    /// The contact model of the current lesson's run, where it has collisions.
    pub fn contact(&self) -> Option<ContactModel> {
        let lesson = self.lesson().contacts.as_ref()?;
        Some(self.changes.contact.unwrap_or(lesson.model))
    }

    /// Switches the current lesson to the next contact model (kept for every lesson with
    /// collisions); the run must then restart. `None` for a lesson without collisions.
    pub fn next_contact(&mut self) -> Option<ContactModel> {
        let next = self.contact()?.next();
        self.changes.contact = Some(next);
        self.report = None; // measured with the other model
        Some(next)
    }

    /// Makes lesson `index` current, as written.
    pub fn select(&mut self, index: usize) {
        self.current = index;
        self.changes = self.unchanged();
    }

    /// Takes in a lesson file read again: the lesson read replaces the one of the same origin, or
    /// the error is kept for it; `None` if no lesson came from that file. A new lesson is
    /// measured anew (its extent, its report), and drops the changes the app made to the old.
    pub fn reload(&mut self, read: Result<Lesson, LessonError>) -> Option<Reload> {
        let origin = match &read {
            Ok(lesson) => &lesson.origin,
            Err(error) => &error.origin,
        };
        let index = self.lessons.iter().position(|l| &l.origin == origin)?;
        let lesson = match read {
            Ok(lesson) => lesson,
            Err(error) => {
                self.failed_read = Some((index, error));
                return Some(Reload::Failed);
            }
        };
        let recovered = self.failed_read.take_if(|(i, _)| *i == index).is_some();
        if self.lessons[index] == lesson {
            return Some(Reload::Unchanged { recovered });
        }
        self.lessons[index] = lesson;
        self.extents[index] = None;
        if self.report.as_ref().is_some_and(|job| job.lesson == index) {
            self.report = None;
        }
        let current = index == self.current;
        if current {
            self.changes = self.unchanged();
        }
        Some(Reload::Replaced { current })
    }

    /// Why the current lesson's file did not read well the last time, if it did not.
    pub fn failed_read(&self) -> Option<&LessonError> {
        self.failed_read
            .as_ref()
            .filter(|(index, _)| *index == self.current)
            .map(|(_, error)| error)
    }

    /// Hides the current lesson's failed read; whether one was shown.
    pub fn dismiss_failed_read(&mut self) -> bool {
        self.failed_read
            .take_if(|(index, _)| *index == self.current)
            .is_some()
    }

    /// What the current lesson's run tells of it: ω_max, and its extent (measured once).
    pub fn enter(&mut self, sim: &dyn Simulation) -> Extent {
        let lesson = &self.lessons[self.current];
        self.omega = sim.highest_frequency();
        *self.extents[self.current].get_or_insert_with(|| Extent::of(lesson))
    }

    /// Starts measuring the report of the current lesson under `methods`, unless the last one
    /// is of the same.
    pub fn open_report(&mut self, methods: Vec<Integrator>) {
        if self
            .report
            .as_ref()
            .is_none_or(|job| job.lesson != self.current || job.methods != methods)
        {
            self.report = Some(ReportJob::start(
                self.lesson(),
                self.changes,
                self.current,
                methods,
            ));
        }
    }

    /// Takes in the report's progress.
    pub fn poll_report(&mut self) {
        if let Some(job) = &mut self.report {
            job.poll();
        }
    }

    /// Switches a single oscillator between critical damping (ζ = 1) and its own damping: the
    /// damping the scene has now, named, or why it cannot. The run must then restart.
    pub fn toggle_critical_damping(&mut self) -> Result<(&'static str, f64), &'static str> {
        let critical = if self.changes.spring_damping.is_some() {
            Ok(SceneOverride::default())
        } else {
            self.lesson().critical_damping()
        };
        self.changes = match critical {
            Ok(changes) => SceneOverride {
                contact: self.changes.contact,
                ..changes
            },
            Err(NoCriticalDamping::NotAnOscillator) => {
                return Err("c sets critical damping on a single oscillator (damped-oscillator)");
            }
            Err(NoCriticalDamping::DragSuffices) => {
                return Err("the drag alone is already at or over critical damping");
            }
        };
        self.report = None; // measured with the other damping
        Ok(match (self.changes.spring_damping, self.lesson().exact) {
            (Some((_, damping)), _) => ("critical damping", damping),
            (None, Some(ExactFit::Harmonic { spring, .. })) => (
                "the lesson's damping",
                self.lesson().springs[spring].damping,
            ),
            (None, _) => ("the lesson's damping", 0.0),
        })
    }

    /// The lesson's text (or its summary when it has none) with its placeholders filled from the
    /// running scene at `dt`: `{dt}`, `{omega}`, `{omega_dt}`, `{zeta}`, `{duration}`. A
    /// placeholder that does not apply (ω without springs, ζ without a single oscillator) reads
    /// "—".
    pub fn text(&self, dt: f64) -> String {
        let lesson = self.lesson();
        let text = if lesson.text.is_empty() {
            &lesson.summary
        } else {
            &lesson.text
        };
        let or_dash = |x: Option<f64>| x.map_or_else(|| "—".to_owned(), short);
        text.replace("{dt}", &short(dt))
            .replace("{omega}", &or_dash(self.omega))
            .replace("{omega_dt}", &or_dash(self.omega.map(|w| w * dt)))
            .replace("{zeta}", &or_dash(lesson.damping_ratio(self.changes)))
            .replace("{duration}", &short(lesson.duration))
    }

    /// ω·dt at `dt` with its name (ω_max·dt for more than one movable body), for a lesson with
    /// springs.
    pub fn omega_dt(&self, dt: f64) -> Option<(&'static str, f64)> {
        let omega = self.omega?;
        let name = if self.lesson().movable_bodies() == 1 {
            "ω·dt"
        } else {
            "ω_max·dt"
        };
        Some((name, omega * dt))
    }
}
