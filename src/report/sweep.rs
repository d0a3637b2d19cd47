//! Measuring: each integrator over a halving sweep of dt, once with the energy checked at every
//! step, then timed alone.

use std::time::Instant;

use super::{
    LessonReport, REFERENCE_REFINEMENT, Reference, Row, VERDICT_BUDGET, VERDICT_TARGETS, orders,
    verdicts,
};
use crate::core::{EnergySample, EnergyTrace, Integrator, Vector};
use crate::lesson::{Lesson, SceneOverride};
use crate::run::{MAX_STEPS, Run, TooManySteps, steps_for};
use crate::scene::Scene;
use crate::with_dimension;

/// Rows of the sweep per integrator: dt, dt/2, … dt/128 (and finer ones for the verdict, see
/// [`VERDICT_BUDGET`]).
pub const SWEEP_ROWS: u32 = 8;
/// Timed runs per row, at least (after one warm-up).
const MIN_TIMED_RUNS: u32 = 3;

/// How long each row is timed: the fastest of runs that add up to at least `min_seconds`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    pub min_seconds: f64,
}

impl Default for Timing {
    /// At least 0.2 s of work per row.
    fn default() -> Self {
        Self { min_seconds: 0.2 }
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

/// Where a sweep is: rows measured out of all known so far (the verdict's further halvings add
/// to the total as they are decided on).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    pub done: usize,
    pub total: usize,
}

impl Progress {
    /// Tells `progress` where the sweep is; an error if it asks to stop.
    fn report(&self, progress: &mut dyn FnMut(Progress) -> bool) -> Result<(), SweepError> {
        if progress(*self) {
            Ok(())
        } else {
            Err(SweepError::Cancelled)
        }
    }

    /// Counts a row as done and tells `progress`.
    fn row_done(&mut self, progress: &mut dyn FnMut(Progress) -> bool) -> Result<(), SweepError> {
        self.done += 1;
        self.report(progress)
    }
}

/// The full report of one lesson's scene with `changes` under `methods`; `duration` overrides
/// the lesson's, `progress` hears of every row and stops the sweep by returning false.
pub fn sweep(
    lesson: &Lesson,
    changes: SceneOverride,
    methods: &[Integrator],
    duration: Option<f64>,
    timing: Timing,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> Result<LessonReport, SweepError> {
    let duration = duration.unwrap_or(lesson.duration);
    with_dimension!(lesson.dimensions, D => {
        sweep_in(lesson, lesson.scene_with::<D>(changes), methods, duration, timing, progress)
    })
}

/// The rows a sweep of `lesson` under `methods` plans: every method's, and the reference run
/// where there is no exact solution. Known before the sweep, so that its progress shows the work
/// from the start; the halvings a verdict may still ask for are added as they come.
pub fn planned_rows(lesson: &Lesson, methods: &[Integrator]) -> usize {
    methods.len() * SWEEP_ROWS as usize + usize::from(lesson.exact.is_none())
}

fn sweep_in<const D: usize>(
    lesson: &Lesson,
    scene: Scene<D>,
    integrators: &[Integrator],
    duration: f64,
    timing: Timing,
    progress: &mut dyn FnMut(Progress) -> bool,
) -> Result<LessonReport, SweepError> {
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
    let refinement = (1u64 << (SWEEP_ROWS - 1)) * u64::from(REFERENCE_REFINEMENT);
    let finest = top / f64::powi(2.0, SWEEP_ROWS as i32 - 1);
    let reference_steps = base_steps
        .checked_mul(refinement)
        .filter(|&n| n <= MAX_STEPS);
    if reference_steps.is_none() {
        return Err(SweepError::ReferenceTooLong {
            lesson: lesson.id.clone(),
            duration,
            finest_dt: finest / f64::from(REFERENCE_REFINEMENT),
        });
    }
    let mut tally = Progress {
        done: 0,
        total: planned_rows(lesson, integrators),
    };
    tally.report(progress)?;

    let (reference, target) = match &scene.exact {
        Some(exact) => {
            let t = base_steps as f64 * top;
            (
                Reference::Exact,
                (0..scene.len())
                    .map(|b| exact.state(b, t).0)
                    .collect::<Vec<_>>(),
            )
        }
        None => {
            let dt = finest / f64::from(REFERENCE_REFINEMENT);
            let steps = reference_steps.unwrap_or(MAX_STEPS);
            let mut run =
                Run::new(scene.clone(), &[Integrator::RungeKutta4], dt).without_bookkeeping();
            for n in 0..steps {
                run.step();
                // The reference can be long: hear a request to stop every 2¹⁶ steps.
                if n % 65_536 == 65_535 {
                    tally.report(progress)?;
                }
            }
            tally.row_done(progress)?;
            (
                Reference::RungeKutta4 { dt },
                run.lanes[0].state.position.clone(),
            )
        }
    };

    let mut rows = Vec::new();
    let tightest = VERDICT_TARGETS
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    for &integrator in integrators {
        let row_at = |k: u32| {
            let dt = top / f64::powi(2.0, k as i32);
            measure(
                &scene,
                integrator,
                dt,
                base_steps << k,
                &target,
                &lesson.id,
                timing,
            )
        };
        // Finest first; coarser steps only until the method overflows.
        let mut finest_row = None;
        for k in (0..SWEEP_ROWS).rev() {
            let row = row_at(k);
            let overflowed = row.overflowed;
            finest_row.get_or_insert(row.clone());
            rows.push(row);
            tally.row_done(progress)?;
            if overflowed {
                for _ in 0..k {
                    tally.row_done(progress)?;
                }
                break;
            }
        }
        // Finer steps, for the verdict, until the tightest target is met or the budget spent.
        let mut k = SWEEP_ROWS;
        while let Some(row) = finest_row.take() {
            let met = !row.overflowed && row.energy_error.is_some_and(|e| e <= tightest);
            let steps = base_steps.checked_shl(k).unwrap_or(u64::MAX);
            if met || steps.saturating_mul(scene.len() as u64) > VERDICT_BUDGET {
                break;
            }
            let finer = row_at(k);
            rows.push(finer.clone());
            tally.total += 1;
            tally.row_done(progress)?;
            finest_row = Some(finer);
            k += 1;
        }
    }
    let rank = |r: &Row| integrators.iter().position(|&i| i == r.integrator);
    // The stability column is linear theory, the same numbers `ruch stability` prints.
    let equilibrium = crate::linear::Equilibrium::of(&scene);
    rows.sort_by(|a, b| rank(a).cmp(&rank(b)).then(b.dt.total_cmp(&a.dt)));
    Ok(LessonReport {
        lesson: lesson.id.clone(),
        title: lesson.title.clone(),
        duration: base_steps as f64 * top,
        reference,
        orders: orders(&lesson.id, &rows, |integrator| {
            equilibrium
                .as_ref()
                .and_then(|e| e.theory(&scene, integrator, lesson.dt).dt())
        }),
        verdicts: verdicts(base_steps as f64 * top, scene.len(), &rows),
        rows,
        roundoff: Vec::new(),
    })
}

/// One row: the errors from a checked run, the time from the fastest of several unchecked ones.
fn measure<const D: usize>(
    scene: &Scene<D>,
    integrator: Integrator,
    dt: f64,
    steps: u64,
    target: &[Vector<D>],
    lesson: &str,
    timing: Timing,
) -> Row {
    let new_run = |bookkeeping: bool| {
        let run = Run::new(scene.clone(), &[integrator], dt);
        if bookkeeping {
            run
        } else {
            run.without_bookkeeping()
        }
    };
    let mut run = new_run(true);
    let energy = |run: &Run<D>| -> EnergySample { run.energy(&run.lanes[0]) };
    let mut trace = EnergyTrace::new(energy(&run), scene.energy_scale(), 2);
    for _ in 0..steps {
        run.step();
        if !run.lanes[0].is_running() {
            break;
        }
        trace.push(energy(&run));
    }
    let overflowed = !run.lanes[0].is_running();
    let position_error = (!overflowed).then(|| {
        run.lanes[0]
            .state
            .position
            .iter()
            .zip(target)
            .map(|(r, t)| (r - t).norm())
            .fold(0.0, f64::max)
    });
    let times = timed_runs(|| new_run(false), steps, timing);
    Row {
        lesson: lesson.to_owned(),
        integrator,
        dt,
        steps,
        force_evaluations: steps * u64::from(integrator.force_evaluations()),
        seconds: times.minimum,
        median_seconds: times.median,
        timed_runs: times.runs,
        ns_per_step: times.minimum * 1e9 / steps as f64,
        position_error,
        energy_error: (!overflowed).then(|| trace.worst_error()),
        overflowed,
    }
}

/// How a row's time was obtained.
struct Times {
    minimum: f64,
    median: f64,
    runs: u32,
}

/// One warm-up, then runs totalling at least `timing.min_seconds` (three at least): their minimum
/// and median.
fn timed_runs<const D: usize>(new_run: impl Fn() -> Run<D>, steps: u64, timing: Timing) -> Times {
    let time_one = || {
        let mut run = new_run();
        let start = Instant::now();
        for _ in 0..steps {
            run.step();
        }
        std::hint::black_box(&run.lanes[0].state.position);
        start.elapsed().as_secs_f64()
    };
    time_one();
    let (mut times, mut spent) = (Vec::new(), 0.0);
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
/// solution.
pub fn roundoff(lesson: &Lesson, timing: Timing) -> Vec<Row> {
    with_dimension!(lesson.dimensions, D => {
        let scene = lesson.scene::<D>();
        let Some(exact) = &scene.exact else { return Vec::new() };
        let target: Vec<_> = (0..scene.len()).map(|b| exact.state(b, 1.0).0).collect();
        (3..=7)
            .flat_map(|k| [Integrator::VERLET, Integrator::VERLET.compensated()].map(|verlet| (k, verlet)))
            .map(|(k, verlet)| {
                let dt = 10f64.powi(-k);
                measure(&scene, verlet, dt, 10u64.pow(k as u32), &target, &lesson.id, timing)
            })
            .collect()
    })
}
