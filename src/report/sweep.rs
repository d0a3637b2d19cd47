//! Measuring: each integrator over a halving sweep of dt, once with the energy checked at every
//! step, then timed one run at a time.
//!
//! The checked runs, the reference runs and linear theory do not depend on each other: they share
//! every core (rayon), across lessons, methods and dts. A lesson's timing runs can start as soon
//! as its checked runs have decided its rows (the reference may still be running): one timing run
//! at a time, on whichever core is free, beside the checks on the other cores (one on a machine of
//! two) and alone after the last check.

use std::ops::ControlFlow;

use rayon::prelude::*;

use super::progress::{POLL_EVERY, Progress, SweepError, Tracker};
use super::timing::{Timed, Timing, TimingLane, time_rows};
use super::{
    CHARTED_SIZES, LessonReport, REFERENCE_REFINEMENT, Reference, Row, VERDICT_TARGETS, orders,
    verdicts, within_budget,
};
use crate::core::{EnergySample, EnergyTrace, Integrator, Vector, Work, largest_distance};
use crate::lesson::{Lesson, SceneOverride};
use crate::run::Run;
use crate::scene::Scene;
use crate::scene::{MAX_STEPS, steps_for};
use crate::stability::Analysis;
use crate::with_dimension;

/// Rows of the sweep per integrator: dt, dt/2, … dt/128 (and finer ones for the verdicts, see
/// [`VERDICT_BUDGET`](super::VERDICT_BUDGET)).
pub const SWEEP_ROWS: u32 = 8;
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
    for (lesson, _) in lessons {
        super::small_enough(lesson).map_err(SweepError::TooBig)?;
    }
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
                // The stability column is linear theory, the same numbers `ruch stability` prints;
                // a cancelled sweep starts no method's search (one already started ends, bounded
                // by the theory's size limit).
                || {
                    let analysis = Analysis::of(&scene);
                    methods
                        .par_iter()
                        .map(|&integrator| {
                            tracker.check().ok()?;
                            analysis.theory(integrator, lesson.dt).limit()
                        })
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
                run.lanes[0].state.position().to_vec(),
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
    /// The work of the steps run.
    work: Work,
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
        let position_error = self.end.as_ref().map(|end| largest_distance(end, target));
        Row {
            lesson: lesson.to_owned(),
            integrator,
            dt,
            steps,
            force_evaluations: self.work.force_evaluations,
            assemblies: self.work.assemblies,
            solves: self.work.solves,
            sweeps: self.work.sweeps,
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
        end: lane.is_running().then(|| lane.state.position().to_vec()),
        energy_error: trace.worst_error(),
        work: integrator.work(&lane.state),
    })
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
