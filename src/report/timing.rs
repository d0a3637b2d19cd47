//! Timing the rows: one run at a time, on whichever core is free, queued as soon as a lesson's
//! checked runs have decided its rows, so that no two timing runs share the machine.

use std::collections::VecDeque;
use std::sync::{Mutex, PoisonError, TryLockError};
use std::time::Instant;

use super::Row;
use super::progress::{SweepError, Tracker};
use crate::core::Integrator;
use crate::run::Run;
use crate::scene::Scene;

/// Timed runs per row, at least (after one warm-up): two, so that every row has a spread
/// (median against fastest); the big rows, which are most of a report's time, get no more.
pub const MIN_TIMED_RUNS: u32 = 2;

/// A run this long is warm after its first milliseconds: it needs no warm-up before it.
const WARM_WITHIN: f64 = 0.02;

/// How long each row is timed: the fastest of runs that add up to at least `min_seconds`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    pub min_seconds: f64,
}

impl Default for Timing {
    /// At least 0.005 s of work per row: the minimum of hundreds of runs for the rows of
    /// microseconds, of two for those of 5 ms and more.
    fn default() -> Self {
        Self { min_seconds: 0.005 }
    }
}

/// The times of a lesson's rows, in their order.
pub(super) type LessonTimes = Result<Vec<Times>, SweepError>;

/// A lesson's timing runs.
pub(super) type TimingJob<'s> = Box<dyn FnOnce() -> LessonTimes + Send + 's>;

/// The lessons' timing runs, queued by the thread that decided the rows for whichever thread is
/// free, one lesson at a time, so that no two timing runs share the machine.
pub(super) struct TimingLane<'s> {
    queue: Mutex<VecDeque<(usize, TimingJob<'s>)>>,
    /// Held while a job runs.
    busy: Mutex<()>,
    /// Per lesson, its times once its job has run.
    times: Vec<Mutex<Option<LessonTimes>>>,
}

impl<'s> TimingLane<'s> {
    pub(super) fn new(lessons: usize) -> Self {
        Self {
            queue: Mutex::new(VecDeque::new()),
            busy: Mutex::new(()),
            times: (0..lessons).map(|_| Mutex::new(None)).collect(),
        }
    }

    /// Queues the timing of lesson `lesson` and runs the queue on this thread unless another
    /// thread is running it.
    pub(super) fn submit(&self, lesson: usize, job: TimingJob<'s>) {
        self.lock_queue().push_back((lesson, job));
        self.drain();
    }

    /// Runs the queued jobs on this thread, unless another thread is running them (it will run
    /// those queued meanwhile); returns when the queue is empty or in other hands.
    pub(super) fn drain(&self) {
        loop {
            let busy = match self.busy.try_lock() {
                Ok(guard) => guard,
                Err(TryLockError::Poisoned(poisoned)) => poisoned.into_inner(),
                Err(TryLockError::WouldBlock) => return,
            };
            // The queue is not held while a job runs, so that others can queue.
            while let Some((lesson, job)) = self.lock_queue().pop_front() {
                let times = job();
                *self.times[lesson]
                    .lock()
                    .unwrap_or_else(PoisonError::into_inner) = Some(times);
            }
            drop(busy);
            // A job queued after the last look and before the release has nobody else to run it.
            if self.lock_queue().is_empty() {
                return;
            }
        }
    }

    fn lock_queue(&self) -> std::sync::MutexGuard<'_, VecDeque<(usize, TimingJob<'s>)>> {
        self.queue.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Per lesson, its times (`None` if its rows were never decided).
    pub(super) fn into_times(self) -> impl Iterator<Item = Option<LessonTimes>> {
        self.times
            .into_iter()
            .map(|t| t.into_inner().unwrap_or_else(PoisonError::into_inner))
    }
}

/// How a lesson's rows are timed, and where.
pub(super) struct Timed<'l, 's> {
    pub(super) timing: Timing,
    pub(super) lane: &'l TimingLane<'s>,
    /// The lesson's place in the lane's times.
    pub(super) lesson: usize,
}

/// Times each row (method, dt, steps), one run at a time on the calling thread.
pub(super) fn time_rows<const D: usize>(
    scene: &Scene<D>,
    rows: &[(Integrator, f64, u64)],
    timing: Timing,
    tracker: &Tracker,
) -> Result<Vec<Times>, SweepError> {
    rows.iter()
        .map(|&(integrator, dt, steps)| {
            // A queued job may start after the sweep was told to stop.
            tracker.check()?;
            let new_run = || Run::new(scene.clone(), &[integrator], dt).without_bookkeeping();
            let times = timed_runs(new_run, steps, timing);
            tracker.advance(1)?;
            Ok(times)
        })
        .collect()
}

/// How a row's time was obtained.
pub(super) struct Times {
    minimum: f64,
    median: f64,
    runs: u32,
}

impl Times {
    pub(super) fn write(&self, row: &mut Row) {
        row.seconds = self.minimum;
        row.median_seconds = self.median;
        row.timed_runs = self.runs;
        row.ns_per_step = self.minimum * 1e9 / row.steps as f64;
    }
}

/// One warm-up, then runs totalling at least `timing.min_seconds` ([`MIN_TIMED_RUNS`] at least):
/// their minimum and median. A first run that alone takes [`WARM_WITHIN`] or more is counted, not
/// thrown away.
pub(super) fn timed_runs<const D: usize>(
    new_run: impl Fn() -> Run<D>,
    steps: u64,
    timing: Timing,
) -> Times {
    let time_one = || {
        let mut run = new_run();
        let start = Instant::now();
        run.advance(steps);
        std::hint::black_box(&run.lanes[0].state.position());
        start.elapsed().as_secs_f64()
    };
    let first = time_one();
    let (mut times, mut spent) = if first >= WARM_WITHIN {
        (vec![first], first)
    } else {
        (Vec::new(), 0.0)
    };
    while spent < timing.min_seconds || times.len() < MIN_TIMED_RUNS as usize {
        let t = time_one();
        times.push(t);
        spent += t;
    }
    times.sort_by(f64::total_cmp);
    let middle = times.len() / 2;
    let median = if times.len() % 2 == 1 {
        times[middle]
    } else {
        (times[middle - 1] + times[middle]) / 2.0
    };
    Times {
        minimum: times[0],
        median,
        runs: times.len() as u32,
    }
}
