//! Measuring: each integrator over a halving sweep of dt, once with the energy checked at every
//! step, then timed one run at a time.
//!
//! The checked runs, the reference runs and linear theory do not depend on each other: they share
//! every core (rayon), across lessons, methods and dts. A lesson's timing runs can start as soon
//! as its checked runs have decided its rows (the reference may still be running): one timing run
//! at a time, on whichever core is free, beside the checks on the other cores (one on a machine of
//! two) and alone after the last check.

use std::collections::VecDeque;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, PoisonError, TryLockError};
use std::time::Instant;

use rayon::prelude::*;

use super::{
    CHARTED_SIZES, LessonReport, REFERENCE_REFINEMENT, Reference, Row, VERDICT_TARGETS, orders,
    verdicts, within_budget,
};
use crate::core::{EnergySample, EnergyTrace, Integrator, Vector};
use crate::lesson::{Lesson, SceneOverride};
use crate::run::Run;
use crate::scene::Scene;
use crate::scene::{MAX_STEPS, TooManySteps, steps_for};
use crate::stability::Analysis;
use crate::with_dimension;

/// Rows of the sweep per integrator: dt, dt/2, … dt/128 (and finer ones for the verdicts, see
/// [`VERDICT_BUDGET`](super::VERDICT_BUDGET)).
pub const SWEEP_ROWS: u32 = 8;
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

/// Why a sweep produced no report.
#[derive(Clone, Debug, PartialEq)]
pub enum SweepError {
    /// The progress callback asked it to stop.
    Cancelled,
    /// The rows themselves would take too many steps.
    TooManySteps(TooManySteps),
    /// The reference run, 2^(rows − 1) · [`REFERENCE_REFINEMENT`] times finer than the coarsest
    /// row, would.
    ReferenceTooLong {
        lesson: String,
        duration: f64,
        finest_dt: f64,
    },
}

impl std::fmt::Display for SweepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Cancelled => f.write_str("cancelled"),
            Self::TooManySteps(e) => e.fmt(f),
            Self::ReferenceTooLong {
                lesson,
                duration,
                finest_dt,
            } => write!(
                f,
                "{lesson}: {duration} s is too long for a sweep down to dt = {finest_dt} s"
            ),
        }
    }
}

impl std::error::Error for SweepError {}

impl From<TooManySteps> for SweepError {
    fn from(e: TooManySteps) -> Self {
        Self::TooManySteps(e)
    }
}

/// Where a sweep is: runs done out of all known so far (per row a checked and a timed run, per
/// lesson a reference; the verdicts' further halvings add to the total as they are decided on).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    pub done: usize,
    pub total: usize,
}

/// How often a long run looks for a request to stop: every 2¹⁶ steps.
const POLL_EVERY: u64 = 1 << 16;

/// The caller's progress callback, shared by the runs on every core, and whether it asked to stop.
struct Tracker<'a> {
    progress: Mutex<(Progress, &'a mut (dyn FnMut(Progress) -> bool + Send))>,
    cancelled: AtomicBool,
}

impl<'a> Tracker<'a> {
    fn new(
        total: usize,
        progress: &'a mut (dyn FnMut(Progress) -> bool + Send),
    ) -> Result<Self, SweepError> {
        let tracker = Self {
            progress: Mutex::new((Progress { done: 0, total }, progress)),
            cancelled: AtomicBool::new(false),
        };
        tracker.advance(0)?;
        Ok(tracker)
    }

    /// `runs` more runs are done (0: only asks whether to go on); `Cancelled` once the callback
    /// has said stop.
    fn advance(&self, runs: usize) -> Result<(), SweepError> {
        self.update(|p| p.done += runs)
    }

    /// `runs` more runs to do than planned.
    fn plan(&self, runs: usize) -> Result<(), SweepError> {
        self.update(|p| p.total += runs)
    }

    fn update(&self, change: impl FnOnce(&mut Progress)) -> Result<(), SweepError> {
        let mut guard = self.progress.lock().unwrap_or_else(PoisonError::into_inner);
        let (where_, progress) = &mut *guard;
        change(where_);
        if !progress(*where_) {
            self.cancelled.store(true, Ordering::Relaxed);
        }
        drop(guard);
        self.check()
    }

    /// Whether the callback has said stop, without asking it again.
    fn check(&self) -> Result<(), SweepError> {
        if self.cancelled.load(Ordering::Relaxed) {
            Err(SweepError::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// The full report of one lesson's scene with `changes` under `methods`; `duration` overrides
/// the lesson's, `progress` hears of every run and stops the sweep by returning false.
pub fn sweep(
    lesson: &Lesson,
    changes: SceneOverride,
    methods: &[Integrator],
    duration: Option<f64>,
    timing: Timing,
    progress: &mut (dyn FnMut(Progress) -> bool + Send),
) -> Result<LessonReport, SweepError> {
    let mut reports = sweeps(&[(lesson, changes)], methods, duration, timing, progress)?;
    reports.pop().ok_or(SweepError::Cancelled)
}

/// The runs a sweep of one lesson under `methods` plans: a checked and a timed run per row, and
/// the reference (the exact solution, or a run). Known before the sweep, so that its progress
/// shows the work from the start; the halvings a verdict may still ask for are added as they
/// come, and the rows a method does not reach (it overflowed first) count as done.
pub fn planned_runs(methods: &[Integrator]) -> usize {
    1 + 2 * methods.len() * SWEEP_ROWS as usize
}

/// The times of a lesson's rows, in their order.
type LessonTimes = Result<Vec<Times>, SweepError>;

/// A lesson's timing runs.
type TimingJob<'s> = Box<dyn FnOnce() -> LessonTimes + Send + 's>;

/// The lessons' timing runs, queued by the thread that decided the rows for whichever thread is
/// free, one lesson at a time, so that no two timing runs share the machine.
struct TimingLane<'s> {
    queue: Mutex<VecDeque<(usize, TimingJob<'s>)>>,
    /// Held while a job runs.
    busy: Mutex<()>,
    /// Per lesson, its times once its job has run.
    times: Vec<Mutex<Option<LessonTimes>>>,
}

impl<'s> TimingLane<'s> {
    fn new(lessons: usize) -> Self {
        Self {
            queue: Mutex::new(VecDeque::new()),
            busy: Mutex::new(()),
            times: (0..lessons).map(|_| Mutex::new(None)).collect(),
        }
    }

    /// Queues the timing of lesson `lesson` and runs the queue on this thread unless another
    /// thread is running it.
    fn submit(&self, lesson: usize, job: TimingJob<'s>) {
        self.lock_queue().push_back((lesson, job));
        self.drain();
    }

    /// Runs the queued jobs on this thread, unless another thread is running them (it will run
    /// those queued meanwhile); returns when the queue is empty or in other hands.
    fn drain(&self) {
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
    fn into_times(self) -> impl Iterator<Item = Option<LessonTimes>> {
        self.times
            .into_iter()
            .map(|t| t.into_inner().unwrap_or_else(PoisonError::into_inner))
    }
}

/// The reports of several lessons (each with its changes), in their order. The checked runs, the
/// reference runs and linear theory of all of them share every core; each lesson's timing runs
/// start once its rows are known, one at a time on whichever core is free (see [`TimingLane`]).
pub fn sweeps(
    lessons: &[(&Lesson, SceneOverride)],
    methods: &[Integrator],
    duration: Option<f64>,
    timing: Timing,
    progress: &mut (dyn FnMut(Progress) -> bool + Send),
) -> Result<Vec<LessonReport>, SweepError> {
    let tracker = Tracker::new(lessons.len() * planned_runs(methods), progress)?;
    let lane = TimingLane::new(lessons.len());
    let checked = lessons
        .par_iter()
        .enumerate()
        .map(|(index, &(lesson, changes))| {
            let duration = duration.unwrap_or(lesson.duration);
            with_dimension!(lesson.dimensions, D => {
                let scene = lesson.scene_with::<D>(changes);
                let bodies = scene.len();
                let timed = Timed { timing, lane: &lane, lesson: index };
                Ok((check_lesson(lesson, scene, duration, methods, &tracker, timed)?, bodies))
            })
        })
        .collect::<Result<Vec<_>, SweepError>>()?;
    // What no free core took up is timed here, after the last check.
    lane.drain();
    checked
        .into_iter()
        .zip(lane.into_times())
        .map(|((mut report, bodies), times)| {
            let times = times.ok_or(SweepError::Cancelled)??;
            for (row, times) in report.rows.iter_mut().zip(&times) {
                times.write(row);
            }
            report.verdicts = verdicts(report.duration, bodies, &report.rows);
            Ok(report)
        })
        .collect()
}

/// How a lesson's rows are timed, and where.
struct Timed<'l, 's> {
    timing: Timing,
    lane: &'l TimingLane<'s>,
    /// The lesson's place in the lane's times.
    lesson: usize,
}

/// One lesson's rows with their errors (timing still zero), its orders and stable limits; the
/// verdicts, which need the timings, are left empty. Its timing runs go to `timed.lane` as soon
/// as the rows are known, with their times in the order of the rows.
fn check_lesson<'s, const D: usize>(
    lesson: &Lesson,
    scene: Scene<D>,
    duration: f64,
    methods: &[Integrator],
    tracker: &'s Tracker,
    timed: Timed<'_, 's>,
) -> Result<LessonReport, SweepError> {
    let timing = timed.timing;
    // From twice the lesson's dt if that is still well inside the symplectic limit ω·dt < 2.
    let top = match scene.highest_frequency() {
        Some(omega) if 2.0 * lesson.dt * omega < 1.0 => 2.0 * lesson.dt,
        _ => lesson.dt,
    };
    // Every row ends at the same time T = N·top: halving dt is exact in binary, so 2^k·N steps of
    // top/2^k land exactly on T.
    let base_steps = steps_for(duration, top)?.max(1);
    // The reference takes 2^(rows − 1) · REFERENCE_REFINEMENT times as many steps as the
    // coarsest row.
    let finest = top / f64::powi(2.0, SWEEP_ROWS as i32 - 1);
    let refinement = (1u64 << (SWEEP_ROWS - 1)) * u64::from(REFERENCE_REFINEMENT);
    let Some(reference_steps) = base_steps
        .checked_mul(refinement)
        .filter(|&n| n <= MAX_STEPS)
    else {
        return Err(SweepError::ReferenceTooLong {
            lesson: lesson.id.clone(),
            duration,
            finest_dt: finest / f64::from(REFERENCE_REFINEMENT),
        });
    };
    // Every method at every dt, finest first; the rows past a method's first overflow are
    // dropped below, as if never run (they are the cheapest of its rows).
    let runs: Vec<(Integrator, u32)> = methods
        .iter()
        .flat_map(|&integrator| (0..SWEEP_ROWS).rev().map(move |k| (integrator, k)))
        .collect();
    let (reference, (checked, theory)) = rayon::join(
        || {
            reference_run(
                &scene,
                top * base_steps as f64,
                finest / f64::from(REFERENCE_REFINEMENT),
                reference_steps,
                tracker,
            )
        },
        || {
            rayon::join(
                || {
                    let rows = checked_rows(&scene, methods, top, base_steps, &runs, tracker)?;
                    // The rows are known: their timing need not wait for the reference.
                    let timed_rows: Vec<_> =
                        rows.iter().map(|r| (r.integrator, r.dt, r.steps)).collect();
                    let timing_scene = scene.clone();
                    let Timed {
                        timing,
                        lane,
                        lesson: index,
                    } = timed;
                    lane.submit(
                        index,
                        Box::new(move || time_rows(&timing_scene, &timed_rows, timing, tracker)),
                    );
                    Ok::<_, SweepError>(rows)
                },
                // The stability column is linear theory, the same numbers `ruch stability` prints.
                || {
                    let analysis = Analysis::of(&scene);
                    methods
                        .par_iter()
                        .map(|&integrator| analysis.theory(integrator, lesson.dt).dt())
                        .collect::<Vec<_>>()
                },
            )
        },
    );
    let (reference, target) = reference?;
    let rows: Vec<Row> = checked?
        .into_iter()
        .map(|r| {
            r.checked
                .into_row(&lesson.id, r.integrator, r.dt, r.steps, &target)
        })
        .collect();
    Ok(LessonReport {
        lesson: lesson.id.clone(),
        title: lesson.title.clone(),
        duration: base_steps as f64 * top,
        reference,
        timing,
        charted_error: CHARTED_SIZES * scene.size().max(1.0),
        orders: orders(&lesson.id, &rows, |integrator| {
            methods
                .iter()
                .position(|&i| i == integrator)
                .and_then(|i| theory[i])
        }),
        verdicts: Vec::new(),
        rows,
        roundoff: Vec::new(),
    })
}

/// A row as its checked run left it, before the reference is known.
struct CheckedRow<const D: usize> {
    integrator: Integrator,
    dt: f64,
    steps: u64,
    checked: Checked<D>,
}

impl<const D: usize> CheckedRow<D> {
    fn overflowed(&self) -> bool {
        self.checked.end.is_none()
    }
}

/// The checked runs of every method at every dt of `runs`, then the verdicts' finer halvings:
/// the rows of the lesson in their order (by method, coarse to fine), their errors still to be
/// measured against the reference.
fn checked_rows<const D: usize>(
    scene: &Scene<D>,
    methods: &[Integrator],
    top: f64,
    base_steps: u64,
    runs: &[(Integrator, u32)],
    tracker: &Tracker,
) -> Result<Vec<CheckedRow<D>>, SweepError> {
    let ends = runs
        .par_iter()
        .map(|&(integrator, k)| {
            let dt = top / f64::powi(2.0, k as i32);
            let end = check(scene, integrator, dt, base_steps << k, tracker)?;
            tracker.advance(1)?;
            Ok(end)
        })
        .collect::<Result<Vec<_>, SweepError>>()?;
    let mut rows: Vec<CheckedRow<D>> = Vec::new();
    for (&(integrator, k), checked) in runs.iter().zip(ends) {
        let past_overflow = rows
            .last()
            .is_some_and(|r| r.integrator == integrator && r.overflowed());
        if !past_overflow {
            let dt = top / f64::powi(2.0, k as i32);
            let steps = base_steps << k;
            rows.push(CheckedRow {
                integrator,
                dt,
                steps,
                checked,
            });
        }
    }
    // The rows a method did not reach (it overflowed first) are not timed either.
    tracker.advance(runs.len() - rows.len())?;
    // Finer steps, for the verdicts, until the tightest target is met or the budget is spent:
    // each method's halvings one after another, the methods side by side.
    let tightest = VERDICT_TARGETS
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let finer = methods
        .par_iter()
        .map(|&integrator| {
            let mut finer: Vec<CheckedRow<D>> = Vec::new();
            let mut k = SWEEP_ROWS;
            loop {
                let finest_row = finer.last().or_else(|| {
                    rows.iter()
                        .filter(|r| r.integrator == integrator)
                        .min_by(|a, b| a.dt.total_cmp(&b.dt))
                });
                let met = finest_row
                    .is_some_and(|r| !r.overflowed() && r.checked.energy_error <= tightest);
                let steps = 1u64
                    .checked_shl(k)
                    .and_then(|halvings| base_steps.checked_mul(halvings))
                    .unwrap_or(u64::MAX);
                if met || !within_budget(steps, scene.len()) {
                    return Ok(finer);
                }
                tracker.plan(2)?; // its checked run and its timed run
                let dt = top / f64::powi(2.0, k as i32);
                let checked = check(scene, integrator, dt, steps, tracker)?;
                tracker.advance(1)?;
                finer.push(CheckedRow {
                    integrator,
                    dt,
                    steps,
                    checked,
                });
                k += 1;
            }
        })
        .collect::<Result<Vec<Vec<CheckedRow<D>>>, SweepError>>()?;
    rows.extend(finer.into_iter().flatten());
    let rank = |r: &CheckedRow<D>| methods.iter().position(|&i| i == r.integrator);
    rows.sort_by(|a, b| rank(a).cmp(&rank(b)).then(b.dt.total_cmp(&a.dt)));
    Ok(rows)
}

/// What the position errors are measured against at time `end`: the exact solution, or an RK4
/// run of `steps` steps of `dt`.
fn reference_run<const D: usize>(
    scene: &Scene<D>,
    end: f64,
    dt: f64,
    steps: u64,
    tracker: &Tracker,
) -> Result<(Reference, Vec<Vector<D>>), SweepError> {
    let found = match &scene.exact {
        Some(exact) => (
            Reference::Exact,
            (0..scene.len()).map(|b| exact.state(b, end).0).collect(),
        ),
        None => {
            let mut run =
                Run::new(scene.clone(), &[Integrator::RungeKutta4], dt).without_bookkeeping();
            let mut done = 0;
            while done < steps {
                let batch = (steps - done).min(POLL_EVERY);
                run.advance(batch);
                done += batch;
                // The reference can be long: it asks whether to go on as it goes.
                tracker.advance(0)?;
            }
            (
                Reference::RungeKutta4 { dt },
                run.lanes[0].state.position.clone(),
            )
        }
    };
    tracker.advance(1)?;
    Ok(found)
}

/// The end of a run checked at every step.
struct Checked<const D: usize> {
    /// The positions at the end; `None` once overflowed.
    end: Option<Vec<Vector<D>>>,
    /// max |E − E₀| / |E₀| over the steps run.
    energy_error: f64,
}

impl<const D: usize> Checked<D> {
    /// The row, its errors against `target`; its timing is still zero (see [`time_rows`]).
    fn into_row(
        self,
        lesson: &str,
        integrator: Integrator,
        dt: f64,
        steps: u64,
        target: &[Vector<D>],
    ) -> Row {
        let position_error = self.end.as_ref().map(|end| {
            end.iter()
                .zip(target)
                .map(|(r, t)| (r - t).norm())
                .fold(0.0, f64::max)
        });
        Row {
            lesson: lesson.to_owned(),
            integrator,
            dt,
            steps,
            force_evaluations: steps * u64::from(integrator.force_evaluations()),
            seconds: 0.0,
            median_seconds: 0.0,
            timed_runs: 0,
            ns_per_step: 0.0,
            position_error,
            energy_error: self.end.is_some().then_some(self.energy_error),
            overflowed: self.end.is_none(),
        }
    }
}

/// A run of `steps` steps with the energy checked at every step, until it overflows.
fn check<const D: usize>(
    scene: &Scene<D>,
    integrator: Integrator,
    dt: f64,
    steps: u64,
    tracker: &Tracker,
) -> Result<Checked<D>, SweepError> {
    let mut run = Run::new(scene.clone(), &[integrator], dt);
    let energy = |run: &Run<D>| -> EnergySample { run.energy(&run.lanes[0]) };
    let mut trace = EnergyTrace::new(energy(&run), scene.energy_scale(), 2);
    let mut n = 0;
    let stopped = run.advance_inspecting(steps, |run| {
        if !run.lanes[0].is_running() {
            return ControlFlow::Break(Ok(()));
        }
        trace.push(energy(run));
        n += 1;
        if n % POLL_EVERY == 0
            && let Err(stop) = tracker.check()
        {
            return ControlFlow::Break(Err(stop));
        }
        ControlFlow::Continue(())
    });
    if let Some(Err(stop)) = stopped {
        return Err(stop);
    }
    let lane = &run.lanes[0];
    Ok(Checked {
        end: lane.is_running().then(|| lane.state.position.clone()),
        energy_error: trace.worst_error(),
    })
}

/// Times each row (method, dt, steps), one run at a time on the calling thread.
fn time_rows<const D: usize>(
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
struct Times {
    minimum: f64,
    median: f64,
    runs: u32,
}

impl Times {
    fn write(&self, row: &mut Row) {
        row.seconds = self.minimum;
        row.median_seconds = self.median;
        row.timed_runs = self.runs;
        row.ns_per_step = self.minimum * 1e9 / row.steps as f64;
    }
}

/// One warm-up, then runs totalling at least `timing.min_seconds` ([`MIN_TIMED_RUNS`] at least):
/// their minimum and median. A first run that alone takes [`WARM_WITHIN`] or more is counted, not
/// thrown away.
fn timed_runs<const D: usize>(new_run: impl Fn() -> Run<D>, steps: u64, timing: Timing) -> Times {
    let time_one = || {
        let mut run = new_run();
        let start = Instant::now();
        run.advance(steps);
        std::hint::black_box(&run.lanes[0].state.position);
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

/// Verlet at dt = 1e-3 … 1e-7 s over 1 s, with and without compensated sums, against the exact
/// solution: plain sums lose digits to roundoff once the steps are tiny, and the error curve
/// leaves the dt² line; compensated sums stay on it. Empty for lessons without an exact
/// solution. Checked on every core, then timed one run at a time.
pub fn roundoff(
    lesson: &Lesson,
    timing: Timing,
    progress: &mut (dyn FnMut(Progress) -> bool + Send),
) -> Result<Vec<Row>, SweepError> {
    with_dimension!(lesson.dimensions, D => {
        let scene = lesson.scene::<D>();
        let Some(exact) = &scene.exact else { return Ok(Vec::new()) };
        let target: Vec<_> = (0..scene.len()).map(|b| exact.state(b, 1.0).0).collect();
        let runs: Vec<(i32, Integrator)> = (3..=7)
            .flat_map(|k| [Integrator::VERLET, Integrator::VERLET.compensated()].map(|verlet| (k, verlet)))
            .collect();
        let tracker = Tracker::new(2 * runs.len(), progress)?;
        let mut rows = runs
            .par_iter()
            .map(|&(k, verlet)| {
                let (dt, steps) = (10f64.powi(-k), 10u64.pow(k as u32));
                let checked = check(&scene, verlet, dt, steps, &tracker)?;
                tracker.advance(1)?;
                Ok(checked.into_row(&lesson.id, verlet, dt, steps, &target))
            })
            .collect::<Result<Vec<_>, SweepError>>()?;
        let timed: Vec<_> = rows.iter().map(|r| (r.integrator, r.dt, r.steps)).collect();
        for (row, times) in rows.iter_mut().zip(time_rows(&scene, &timed, timing, &tracker)?) {
            times.write(row);
        }
        Ok(rows)
    })
}
