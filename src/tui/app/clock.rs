//! The run's clock: the steps taken, dt and the speed as doublings, the wall-clock time owed,
//! and whether time runs at all.

use std::ops::RangeInclusive;
use std::time::Duration;

use crate::lesson::Lesson;

/// The longest wall-clock interval one tick may simulate: after a stall the simulation resumes
/// instead of racing to catch up.
const MAX_TICK: Duration = Duration::from_millis(100);
/// dt may be doubled or halved this many times from the lesson's.
pub const MAX_DT_DOUBLINGS: i32 = 10;
/// Speeds from 1/64 to 1024 simulated seconds per second: at ×1024 the oscillator (period π s)
/// runs 10⁴ periods in half a minute.
const SPEEDS: RangeInclusive<i32> = -6..=10;

/// Why dt was not doubled or halved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DtRefusal {
    /// It would leave 2^±[`MAX_DT_DOUBLINGS`] of the lesson's dt.
    Doublings,
    /// It would be this: infinite, or zero.
    NotFinite(f64),
}

/// When the run of one lesson is, and how fast it goes.
#[derive(Clone, Debug)]
pub struct Clock {
    /// The lesson's dt and duration.
    lesson_dt: f64,
    duration: f64,
    /// dt = lesson dt · 2^dt_doublings.
    dt_doublings: i32,
    /// Speed = 2^speed_doublings simulated seconds per second.
    speed_doublings: i32,
    /// Steps taken since the run (re)started.
    steps: u64,
    /// Steps in the lesson's duration at the current dt; the run pauses when it gets there.
    steps_per_run: u64,
    /// Counts restarts: t only ever decreases when this grows.
    generation: u64,
    /// Simulated seconds owed to the run by wall-clock time.
    accumulator: f64,
    /// Whether the last tick hit the step budget or ran out of time (the shown speed is then not
    /// reached).
    throttled: bool,
    paused: bool,
}

impl Clock {
    /// The clock of a run of `lesson` at its own dt, not started.
    pub fn new(lesson: &Lesson) -> Self {
        let mut clock = Self {
            lesson_dt: lesson.dt,
            duration: lesson.duration,
            dt_doublings: 0,
            speed_doublings: 0,
            steps: 0,
            steps_per_run: 0,
            generation: 0,
            accumulator: 0.0,
            throttled: false,
            paused: false,
        };
        clock.steps_per_run = clock.steps_in_duration();
        clock
    }

    pub fn dt(&self) -> f64 {
        self.lesson_dt * f64::powi(2.0, self.dt_doublings)
    }

    /// Simulated seconds per wall-clock second.
    pub fn speed(&self) -> f64 {
        f64::powi(2.0, self.speed_doublings)
    }

    /// The speed as a power of two.
    pub fn speed_doublings(&self) -> i32 {
        self.speed_doublings
    }

    /// Simulated time of the run.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt()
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

    /// Whether the last tick hit the step budget or ran out of time (the shown speed is then not
    /// reached).
    pub fn throttled(&self) -> bool {
        self.throttled
    }

    pub fn paused(&self) -> bool {
        self.paused
    }

    pub fn toggle_pause(&mut self) {
        self.paused = !self.paused;
    }

    pub fn pause(&mut self) {
        self.paused = true;
    }

    pub fn resume(&mut self) {
        self.paused = false;
    }

    pub fn scale_speed(&mut self, doubling: i32) {
        self.speed_doublings =
            (self.speed_doublings + doubling).clamp(*SPEEDS.start(), *SPEEDS.end());
    }

    /// Doubles (+1) or halves (−1) dt, unless that leaves 2^±[`MAX_DT_DOUBLINGS`] of the
    /// lesson's or makes dt infinite or zero (a lesson's dt of 1e308 doubled); the run must then
    /// restart.
    pub fn scale_dt(&mut self, doubling: i32) -> Result<(), DtRefusal> {
        let next = self.dt_doublings + doubling;
        if next.abs() > MAX_DT_DOUBLINGS {
            return Err(DtRefusal::Doublings);
        }
        let dt = self.lesson_dt * f64::powi(2.0, next);
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DtRefusal::NotFinite(dt));
        }
        self.dt_doublings = next;
        Ok(())
    }

    /// Another lesson, at its own dt (the speed stays); the run must then restart.
    pub fn enter(&mut self, lesson: &Lesson) {
        self.lesson_dt = lesson.dt;
        self.duration = lesson.duration;
        self.dt_doublings = 0;
    }

    /// The current lesson as its file holds it now: dt stays doubled or halved as it was while
    /// the file's dt is the one it was, else it is the file's new dt; the speed and a pause stay.
    /// Whether a dt the user had set gave way. The run must then restart.
    pub fn reload(&mut self, lesson: &Lesson) -> bool {
        let reset = lesson.dt != self.lesson_dt && self.dt_doublings != 0;
        if lesson.dt != self.lesson_dt {
            self.dt_doublings = 0;
        }
        self.lesson_dt = lesson.dt;
        self.duration = lesson.duration;
        reset
    }

    /// Whether the run has reached the end of the lesson's duration (where it paused).
    pub fn is_over(&self) -> bool {
        self.steps >= self.steps_per_run
    }

    /// Back to t = 0 at the current dt, owing nothing.
    pub fn restart(&mut self) {
        self.steps_per_run = self.steps_in_duration();
        self.steps = 0;
        self.accumulator = 0.0;
        self.generation += 1;
    }

    /// Takes in `elapsed` wall-clock time and gives the steps it owes the run, at most `budget`:
    /// beyond that the debt is forgiven and the clock throttled.
    pub fn owed_steps(&mut self, elapsed: Duration, budget: u64) -> u64 {
        let dt = self.dt();
        self.accumulator += elapsed.min(MAX_TICK).as_secs_f64() * self.speed();
        let owed = (self.accumulator / dt).floor() as u64;
        self.throttled = owed > budget;
        let steps = owed.min(budget);
        self.accumulator = if self.throttled {
            0.0
        } else {
            self.accumulator - steps as f64 * dt
        };
        steps
    }

    /// The run stopped within a tick: what the tick still owed is dropped.
    pub fn forgive(&mut self) {
        self.accumulator = 0.0;
    }

    /// The tick ran out of time before it took the steps it owed: they are forgiven, and the
    /// shown speed is not reached.
    pub fn throttle(&mut self) {
        self.forgive();
        self.throttled = true;
    }

    /// Counts a step taken; at the end of the lesson's duration the clock pauses, and says so.
    pub fn count_step(&mut self) -> bool {
        self.steps += 1;
        let over = self.steps == self.steps_per_run;
        if over {
            self.paused = true;
        }
        over
    }

    fn steps_in_duration(&self) -> u64 {
        crate::scene::steps_for(self.duration, self.dt())
            .unwrap_or(crate::scene::MAX_STEPS)
            .max(1)
    }
}
