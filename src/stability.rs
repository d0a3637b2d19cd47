//! Where each method breaks: the largest dt at which a run stays bounded, found by bisection,
//! beside linear theory from the integrator's own linearised step (see [`linear`](crate::linear)).
//!
//! Near a limit the growth can be as slow as 1.0001 per step, so "unstable" is judged from the
//! energy of a small deviation from the equilibrium over many steps, not only from overflow.

use std::cmp::Ordering;
use std::ops::ControlFlow;

use rayon::prelude::*;

use crate::core::random::Lcg;
use crate::core::{Integrator, State, Vector, VelocityPrediction, Verlet};
use crate::lesson::Lesson;
use crate::linear::{Equilibrium, Theory, bisect};
use crate::run::Run;
use crate::scene::Scene;
use crate::with_dimension;

/// How a trial is judged. It starts at rest at the static equilibrium, every movable body
/// nudged by [`NUDGE`] of the scene's size (so that no mode, the unstable one least of all, starts at
/// zero), and it is *unstable* when the state overflows or when, at any step, the energy of its
/// deviation from the equilibrium (kinetic + potential − the potential at rest) passes `bound`
/// times its value at the start. Checking every step, not two windows, means a blow-up that
/// levels off (a flipped link of a 1-D spring) cannot pass for bounded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criterion {
    pub steps: u64,
    /// The largest allowed growth of the deviation's energy.
    pub bound: f64,
}

impl Criterion {
    /// Up to 10⁶ steps, fewer for big scenes: about 2·10⁷ force terms (bodies plus springs) a
    /// trial, and at least 5,000 steps.
    pub fn for_lesson(lesson: &Lesson) -> Self {
        let work = (lesson.bodies.len() + lesson.springs.len()).max(1) as u64;
        Self {
            steps: (20_000_000 / work).clamp(5_000, 1_000_000),
            // A bounded orbit near a symplectic limit swings its energy up to 1/(1 − (ω·dt/2)²)
            // times its start: 10⁴ leaves room up to 0.99995 of the limit.
            bound: 1e4,
        }
    }

    /// The slowest growth of the amplitude per step the criterion still sees.
    pub fn detectable_growth(&self) -> f64 {
        // Energy ∝ amplitude².
        self.bound.powf(1.0 / (2.0 * self.steps as f64))
    }

    pub fn describe(&self) -> String {
        format!(
            "unstable = within {} steps from rest at the equilibrium, nudged by {:e} of the scene's size, \
             the state overflows or the energy of the deviation from the equilibrium passes {:e} × its \
             start at any step; growth of the amplitude by {:.7} per step or more is caught",
            self.steps,
            NUDGE,
            self.bound,
            self.detectable_growth()
        )
    }
}

/// How far a trial nudges each movable body from the equilibrium, in units of the scene's size:
/// small enough that even after the growth the criterion allows (×100 in amplitude) the motion
/// is still linear, large enough to stay far above roundoff.
pub const NUDGE: f64 = 1e-6;

/// A stability trial's scene, at rest at the equilibrium and nudged, and the energies it is
/// judged by.
#[derive(Clone, Debug)]
pub struct Trial<const D: usize> {
    pub scene: Scene<D>,
    /// The potential energy at the equilibrium.
    rest: f64,
    /// The deviation's energy at the start.
    start: f64,
}

impl<const D: usize> Trial<D> {
    pub fn new(scene: &Scene<D>, equilibrium: &Equilibrium<D>) -> Self {
        let rest = scene.forces.potential(&scene.bodies, &equilibrium.position);
        let mut trial = scene.clone();
        trial.position = equilibrium.position.clone();
        trial.velocity.iter_mut().for_each(|v| *v = Vector::zeros());
        let size = scene.size().max(1.0);
        let mut random = Lcg::new(0x9e37_79b9_7f4a_7c15);
        for (i, r) in trial.position.iter_mut().enumerate() {
            let nudge = Vector::<D>::from_fn(|_, _| random.centred());
            if !trial.bodies.is_fixed(i) {
                *r += nudge * (NUDGE * size);
            }
        }
        let start = trial.forces.potential(&trial.bodies, &trial.position) - rest;
        Self {
            scene: trial,
            rest,
            start,
        }
    }

    /// Whether a run of `integrator` at `dt` stays bounded by the criterion.
    ///
    /// A damped trial well inside the limit decays until its state repeats itself bit for bit
    /// (often in subnormal numbers, which are slow): from then on it can only revisit energies
    /// already checked, so it is bounded and stops there, with the verdict the remaining steps
    /// would give. The state is compared every [`REPEAT_CHECK`] steps with a copy taken at the
    /// last power of two (Brent's cycle detection), which finds any cycle once the copy is at
    /// least its period (rounded up to a multiple of the check) past its start.
    pub fn is_bounded(&self, integrator: Integrator, dt: f64, criterion: Criterion) -> bool {
        self.is_bounded_unless(integrator, dt, criterion, &|| false)
            .expect("a trial that is never abandoned ends with a verdict")
    }

    /// [`Trial::is_bounded`], or `None` as soon as `abandoned()` says the verdict is no longer
    /// wanted (asked every [`REPEAT_CHECK`] steps).
    fn is_bounded_unless(
        &self,
        integrator: Integrator,
        dt: f64,
        criterion: Criterion,
        abandoned: &dyn Fn() -> bool,
    ) -> Option<bool> {
        let mut run = Run::new(self.scene.clone(), &[integrator], dt).without_bookkeeping();
        let ceiling = self.rest + criterion.bound * self.start;
        let mut copy = run.lanes[0].state.clone();
        let mut done = 0_u64;
        let verdict = run.advance_inspecting(criterion.steps, |run| {
            done += 1;
            let lane = &run.lanes[0];
            // NaN energy fails too.
            if !lane.is_running()
                || run.energy(lane).total().partial_cmp(&ceiling) != Some(Ordering::Less)
            {
                return ControlFlow::Break(Some(false));
            }
            if done.is_multiple_of(REPEAT_CHECK) {
                if same_future(&lane.state, &copy) {
                    return ControlFlow::Break(Some(true));
                }
                if abandoned() {
                    return ControlFlow::Break(None);
                }
                if done.is_power_of_two() {
                    copy.clone_from(&lane.state);
                }
            }
            ControlFlow::Continue(())
        });
        verdict.unwrap_or(Some(true))
    }
}

/// How often a trial compares its state with its last copy: rarely enough to cost nothing
/// beside a step.
const REPEAT_CHECK: u64 = 16;

/// Whether two states of one run (without bookkeeping) carry the same bits into the next step:
/// then the run goes on from both alike, step for step.
fn same_future<const D: usize>(a: &State<D>, b: &State<D>) -> bool {
    // Every field is named, so that one added to the state has to be placed on one side or the
    // other.
    let State {
        position,
        velocity,
        half_step_velocity,
        carry,
        force,
        previous_force,
        // RK4's stages, written afresh before they are read in every step.
        stages: _,
        // Counters and bookkeeping, which no step without bookkeeping reads.
        step: _,
        dissipated: _,
        dissipated_power: _,
        external_work: _,
    } = a;
    let same = |x: &Vector<D>, y: &Vector<D>| {
        x.iter()
            .zip(y.iter())
            .all(|(p, q)| p.to_bits() == q.to_bits())
    };
    let all_same = |x: &[Vector<D>], y: &[Vector<D>]| {
        x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same(p, q))
    };
    all_same(position, &b.position)
        && all_same(velocity, &b.velocity)
        && all_same(half_step_velocity, &b.half_step_velocity)
        && all_same(force, &b.force)
        && all_same(previous_force, &b.previous_force)
        && carry.len() == b.carry.len()
        && carry
            .iter()
            .zip(&b.carry)
            .all(|((u, r), (v, s))| same(u, v) && same(r, s))
}

/// One integrator's limit, measured and in theory.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    pub integrator: Integrator,
    /// The largest dt the criterion calls stable; `None` if stable at every dt tried (up to
    /// 2⁴⁰ times the lesson's) or when there is no equilibrium to be stable about.
    pub max_stable_dt: Option<f64>,
    pub theory: Theory,
    /// The growth per step the linear theory predicts at `max_stable_dt`, where both exist.
    pub growth_at_measured: Option<f64>,
}

impl Limit {
    /// The theoretical limit as a number (0: never stable), where there is one.
    pub fn theory_dt(&self) -> Option<f64> {
        self.theory.dt()
    }

    /// Why the measured limit differs from theory by more than 1 %, where it does.
    pub fn disagreement(&self, criterion: Criterion) -> Option<String> {
        let (measured, theory) = (self.max_stable_dt?, self.theory_dt()?);
        if theory > 0.0 && (measured / theory - 1.0).abs() <= 0.01 {
            return None;
        }
        let steps = criterion.steps as f64;
        Some(match self.growth_at_measured {
            // Energy ∝ amplitude²; a mode the nudge barely excites must grow by far more than the
            // bound before the deviation's energy shows it.
            Some(growth) if growth.powf(2.0 * steps) < criterion.bound * criterion.bound => {
                format!(
                    "at {measured:.6} s the linearised step grows by {growth:.9} per step, ×{:.1e} in energy \
                 over the {} steps of a trial: too slow to show from the share of the nudge its mode gets",
                    growth.powf(2.0 * steps),
                    criterion.steps
                )
            }
            _ => "the run leaves the linear range about the equilibrium: the limit is nonlinear"
                .into(),
        })
    }
}

/// The most force terms (bodies plus springs) a lesson may have for a stability search: beyond,
/// some forty trials of thousands of steps each would take hours.
pub const MAX_FORCE_TERMS: usize = 100_000;

/// The limits of `integrators` on `lesson`: linear theory first, then the measured search from it.
/// The methods' searches share every core; each is a bisection whose next trial may start early on
/// an idle core (see [`bisect`]).
pub fn limits(lesson: &Lesson, integrators: &[Integrator], criterion: Criterion) -> Vec<Limit> {
    with_dimension!(lesson.dimensions, D => {
        let scene = lesson.scene::<D>();
        let equilibrium = Equilibrium::of(&scene);
        let trial = equilibrium.as_ref().map(|e| Trial::new(&scene, e));
        integrators
            .par_iter()
            .map(|&integrator| {
                let (Some(equilibrium), Some(trial)) = (&equilibrium, &trial) else {
                    return Limit {
                        integrator,
                        max_stable_dt: None,
                        theory: Theory::NoEquilibrium,
                        growth_at_measured: None,
                    };
                };
                let theory = equilibrium.theory(&scene, integrator, lesson.dt);
                let start = theory.dt().filter(|&dt| dt > 0.0).unwrap_or(lesson.dt);
                let bounded = |dt, abandoned: &dyn Fn() -> bool| {
                    trial.is_bounded_unless(integrator, dt, criterion, abandoned)
                };
                let max_stable_dt = bisect(bounded, start, 1e-6);
                let small = !matches!(theory, Theory::TooLarge { .. });
                let growth_at_measured = max_stable_dt
                    .filter(|&dt| dt > 0.0 && small)
                    .map(|dt| equilibrium.spectral_radius(&scene, integrator, dt));
                Limit { integrator, max_stable_dt, theory, growth_at_measured }
            })
            .collect()
    })
}

/// The largest stable dt for ÿ + 2ζω·ẏ + ω²·y = 0, in closed form where one is known (always
/// for the three, undamped only for the fourth-order methods): what linear theory from the step
/// must reproduce (see `linear`'s tests).
pub fn oscillator_limit(integrator: Integrator, omega: f64, zeta: f64) -> Option<f64> {
    let limit = match integrator {
        // |1 + h·μ| ≤ 1 for the roots μ = ω(−ζ ± √(ζ² − 1)).
        Integrator::Euler if zeta < 1.0 => 2.0 * zeta,
        Integrator::Euler => 2.0 / (zeta + (zeta * zeta - 1.0).sqrt()),
        // Jury's conditions on λ² − (2 − 2ζωh − ω²h²)·λ + (1 − 2ζωh); Verlet's two-point
        // prediction has the same limit (its characteristic cubic has a root 0 at the limit).
        Integrator::EulerCromer
        | Integrator::Verlet(Verlet {
            prediction: VelocityPrediction::TwoPoint,
            ..
        }) => 2.0 * ((1.0 + zeta * zeta).sqrt() - zeta),
        // The one-point prediction: Euler-Cromer's limit at twice the damping ratio.
        Integrator::Verlet(_) => 2.0 * ((1.0 + 4.0 * zeta * zeta).sqrt() - 2.0 * zeta),
        // |1 + z + z²/2 + z³/6 + z⁴/24| ≤ 1 on the imaginary axis z = i·ω·h up to ω·h = 2√2.
        Integrator::RungeKutta4 if zeta == 0.0 => 2.0 * 2f64.sqrt(),
        Integrator::Yoshida4 if zeta == 0.0 => yoshida_undamped_limit(),
        Integrator::RungeKutta4 | Integrator::Yoshida4 => return None,
    };
    Some(limit / omega)
}

/// The largest ω·h for which the triple jump of velocity Verlet on ẍ = −ω²x is stable: the
/// product of its three substep matrices has |trace| ≤ 2 (a 2 × 2 map of determinant 1), found
/// by bisection from the matrices written out, not from the code that steps.
fn yoshida_undamped_limit() -> f64 {
    // Kick-drift-kick over h on (x, v), ω = 1.
    let substep = |h: f64| {
        nalgebra::Matrix2::new(
            1.0 - h * h / 2.0,
            h,
            -h * (1.0 - h * h / 4.0),
            1.0 - h * h / 2.0,
        )
    };
    let w1 = 1.0 / (2.0 - 2f64.cbrt());
    let stable = |y: f64| {
        let step = substep(w1 * y) * substep((1.0 - 2.0 * w1) * y) * substep(w1 * y);
        step.trace().abs() <= 2.0
    };
    let (mut lo, mut hi) = (1.0, 2.0);
    while hi - lo > 1e-15 {
        let mid = (lo + hi) / 2.0;
        if stable(mid) { lo = mid } else { hi = mid }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lesson::builtin;

    #[test]
    fn a_settled_damped_trial_repeats_its_state_and_a_moving_one_does_not() {
        let lesson = builtin("damped-oscillator").unwrap();
        let scene = lesson.scene::<1>();
        let trial = Trial::new(&scene, &Equilibrium::of(&scene).unwrap());
        let mut run =
            Run::new(trial.scene.clone(), &[Integrator::VERLET], 0.5).without_bookkeeping();
        let before = run.lanes[0].state.clone();
        run.step();
        assert!(!same_future(&run.lanes[0].state, &before));
        assert!(same_future(&before, &before.clone()));
        // Decayed far below the nudge, the state falls into a cycle of a few steps.
        for _ in 0..100_000 {
            run.step();
        }
        let settled = run.lanes[0].state.clone();
        let period = (1..=64).find(|_| {
            run.step();
            same_future(&run.lanes[0].state, &settled)
        });
        assert!(period.is_some(), "no cycle within 64 steps");
    }

    #[test]
    fn trials_that_stop_at_a_repeated_state_find_the_limits_full_trials_found() {
        let lesson = builtin("damped-oscillator").unwrap();
        // Verlet with the two-point prediction, the default when the limits were pinned.
        let two_point = Integrator::VERLET.predicting(VelocityPrediction::TwoPoint);
        let found = limits(
            &lesson,
            &[Integrator::Euler, Integrator::EulerCromer, two_point],
            Criterion::for_lesson(&lesson),
        );
        // Pinned from `ruch stability damped-oscillator --format json` before trials stopped
        // early (and before the methods ran in parallel).
        let measured: Vec<_> = found.iter().map(|l| l.max_stable_dt).collect();
        assert_eq!(
            measured,
            [
                Some(0.05004572868347171),
                Some(0.9512492194771768),
                Some(0.9512483122952277)
            ]
        );
    }
}
