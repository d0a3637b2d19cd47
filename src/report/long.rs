//! Long-time behaviour: each method at the lesson's dt over 10²…10⁶ periods of the scene's fastest
//! mode, its energy error and (with an exact solution) its phase error against t, and the
//! numerical frequency it oscillates at.
//!
//! The phase of the first movable body is θ = atan2(−v/ω, x − x_eq) (x = A·cos θ, v = −Aω·sin θ),
//! unwrapped by counting the turns the run makes: θ passes π when x < x_eq and v changes sign
//! from negative, which costs a comparison per step, not an arc tangent.

use std::f64::consts::TAU;
use std::ops::ControlFlow;

use serde::Serialize;

use super::SweepError;
use crate::core::{EnergyTrace, Integrator, Vector};
use crate::lesson::Lesson;
use crate::run::Run;
use crate::scene::Scene;
use crate::scene::steps_for;
use crate::stability::{Analysis, Equilibrium};
use crate::with_dimension;

/// Periods sampled: 10², 10^2.5, 10³, … below the run's length, and the run's length.
const FIRST_DECADE: i32 = 2;

/// One method at one time of a long run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LongSample {
    pub lesson: String,
    pub integrator: Integrator,
    pub dt: f64,
    /// Periods of the fastest mode, 2π/ω_max, so far.
    pub periods: f64,
    pub t: f64,
    /// max |E − E₀| / |E₀| so far (E = total + dissipated); `None` once overflowed.
    pub energy_error: Option<f64>,
    /// θ − θ_exact in radians, unwrapped (positive: the run is ahead); `None` without an exact
    /// solution or once overflowed.
    pub phase_error: Option<f64>,
    pub overflowed: bool,
}

/// The frequency one method oscillates at on a linear scene.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Frequency {
    pub lesson: String,
    pub integrator: Integrator,
    /// The unwrapped phase the run advanced by, over its last sampled time: (θ − θ₀)/t (with an
    /// exact solution). The tilt of a symplectic method's orbit adds a bounded angle to θ, so
    /// this converges to the theory as 1/t.
    pub measured: Option<f64>,
    /// arg λ / dt of the step's own linearised map at the equilibrium: what theory says the run
    /// must measure.
    pub theory: Option<f64>,
}

/// The long runs of one lesson.
#[derive(Clone, Debug, PartialEq)]
pub struct LongReport {
    pub lesson: String,
    pub dt: f64,
    /// ω_max, the frequency whose periods are counted.
    pub omega: f64,
    pub samples: Vec<LongSample>,
    pub frequencies: Vec<Frequency>,
}

/// Why a lesson has no long-time report.
#[derive(Clone, Debug, PartialEq)]
pub enum LongError {
    /// No springs: no period to count.
    NoOscillation(String),
    Sweep(SweepError),
}

impl std::fmt::Display for LongError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoOscillation(lesson) => write!(
                f,
                "{lesson}: the scene has no springs, so no period to count for a long run"
            ),
            Self::Sweep(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for LongError {}

/// Runs every method of `methods` (one thread each) at the lesson's dt for `periods` (at least
/// 10²) periods of its fastest mode.
pub fn long_run(
    lesson: &Lesson,
    methods: &[Integrator],
    periods: f64,
) -> Result<LongReport, LongError> {
    with_dimension!(lesson.dimensions, D => {
        long_run_in(lesson, lesson.scene::<D>(), methods, periods)
    })
}

fn long_run_in<const D: usize>(
    lesson: &Lesson,
    scene: Scene<D>,
    methods: &[Integrator],
    periods: f64,
) -> Result<LongReport, LongError> {
    let omega = scene
        .highest_frequency()
        .ok_or_else(|| LongError::NoOscillation(lesson.id.clone()))?;
    let dt = lesson.dt;
    let period = TAU / omega;
    let periods = periods.max(100.0);
    let half_decades = (2.0 * periods.log10() - 1e-9).ceil() as i32;
    let checkpoints = (2 * FIRST_DECADE..half_decades)
        .map(|half_decade| 10f64.powf(f64::from(half_decade) / 2.0))
        .chain([periods])
        .map(|periods| steps_for(periods * period, dt).map(|steps| steps.max(1)))
        .collect::<Result<Vec<u64>, _>>()
        .map_err(|e| LongError::Sweep(e.into()))?;
    let analysis = Analysis::of(&scene);
    // The exact phase of a damped oscillator does not advance at ω_max: no phase there.
    let phase = analysis
        .equilibrium()
        .filter(|_| scene.exact.is_some() && !lesson.is_damped())
        .and_then(|e| Phase::of(&scene, e, omega));
    let results: Vec<(Vec<LongSample>, Frequency)> = std::thread::scope(|threads| {
        let handles: Vec<_> = methods
            .iter()
            .map(|&integrator| {
                let (scene, checkpoints, phase) = (&scene, &checkpoints, phase.as_ref());
                threads.spawn(move || {
                    run_long(&lesson.id, scene, integrator, dt, omega, checkpoints, phase)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a long run does not panic"))
            .collect()
    });
    let (samples, mut frequencies): (Vec<Vec<LongSample>>, Vec<Frequency>) =
        results.into_iter().unzip();
    for frequency in &mut frequencies {
        frequency.theory = step_frequency(&analysis, frequency.integrator, dt);
    }
    Ok(LongReport {
        lesson: lesson.id.clone(),
        dt,
        omega,
        samples: samples.into_iter().flatten().collect(),
        frequencies,
    })
}

/// arg λ / dt of the motion's eigenvalue of the method's linearised step (see
/// [`Analysis::motion_eigenvalue`]), where it turns at all.
fn step_frequency<const D: usize>(
    analysis: &Analysis<'_, D>,
    integrator: Integrator,
    dt: f64,
) -> Option<f64> {
    let fastest = analysis.motion_eigenvalue(integrator, dt)?.arg().abs();
    (fastest > 0.0).then_some(fastest / dt)
}

/// What the phase is measured on: the first movable body's first coordinate about its
/// equilibrium, and the exact solution there.
#[derive(Clone, Copy, Debug)]
struct Phase {
    body: usize,
    rest: f64,
    omega: f64,
}

impl Phase {
    fn of<const D: usize>(
        scene: &Scene<D>,
        equilibrium: &Equilibrium<D>,
        omega: f64,
    ) -> Option<Self> {
        let body = (0..scene.len()).find(|&b| !scene.bodies.is_fixed(b))?;
        let rest = equilibrium.position[body][0];
        Some(Self { body, rest, omega })
    }

    /// θ in (−π, π] of a position and velocity.
    fn angle<const D: usize>(&self, r: &Vector<D>, v: &Vector<D>) -> f64 {
        (-v[0] / self.omega).atan2(r[0] - self.rest)
    }

    /// Whether θ passed π between two states (v from negative to non-negative with x < x_eq).
    fn turned<const D: usize>(&self, before: f64, r: &Vector<D>, v: &Vector<D>) -> bool {
        before < 0.0 && v[0] >= 0.0 && r[0] < self.rest
    }
}

fn run_long<const D: usize>(
    lesson: &str,
    scene: &Scene<D>,
    integrator: Integrator,
    dt: f64,
    omega: f64,
    checkpoints: &[u64],
    phase: Option<&Phase>,
) -> (Vec<LongSample>, Frequency) {
    let mut run = Run::new(scene.clone(), &[integrator], dt);
    let mut trace = EnergyTrace::new(run.energy(&run.lanes[0]), scene.energy_scale(), 2);
    let exact = scene.exact.as_ref();
    let start = |run: &Run<D>| {
        let s = &run.lanes[0].state;
        phase.map(|p| p.angle(&s.position()[p.body], &s.velocity()[p.body]))
    };
    let (theta0, mut turns) = (start(&run), 0u64);
    let mut samples = Vec::new();
    let mut measured = None;
    let mut n = 0;
    let velocity = |run: &Run<D>| phase.map(|p| run.lanes[0].state.velocity()[p.body][0]);
    let mut before = velocity(&run);
    for &checkpoint in checkpoints {
        if n < checkpoint && run.lanes[0].is_running() {
            run.advance_inspecting(checkpoint - n, |run| {
                trace.push(run.energy(&run.lanes[0]));
                if let (Some(p), Some(before)) = (phase, before) {
                    let s = &run.lanes[0].state;
                    turns +=
                        u64::from(p.turned(before, &s.position()[p.body], &s.velocity()[p.body]));
                }
                before = velocity(run);
                n += 1;
                if run.lanes[0].is_running() {
                    ControlFlow::Continue(())
                } else {
                    ControlFlow::Break(())
                }
            });
        }
        let overflowed = !run.lanes[0].is_running();
        let t = run.time(checkpoint);
        let phase_error = match (phase, exact, theta0, overflowed) {
            (Some(p), Some(exact), Some(theta0), false) => {
                let s = &run.lanes[0].state;
                let theta =
                    p.angle(&s.position()[p.body], &s.velocity()[p.body]) + TAU * turns as f64;
                measured = Some((theta - theta0) / t);
                let (r, v) = exact.state(p.body, t);
                let exact_wrapped = p.angle(&r, &v);
                // The exact phase advances as ω·t: its turns are those nearest to that.
                let exact_theta =
                    exact_wrapped + TAU * ((theta0 + omega * t - exact_wrapped) / TAU).round();
                Some(theta - exact_theta)
            }
            _ => None,
        };
        samples.push(LongSample {
            lesson: lesson.to_owned(),
            integrator,
            dt,
            periods: t * omega / TAU,
            t,
            energy_error: (!overflowed).then(|| trace.worst_error()),
            phase_error,
            overflowed,
        });
    }
    let frequency = Frequency {
        lesson: lesson.to_owned(),
        integrator,
        measured,
        theory: None,
    };
    (samples, frequency)
}
