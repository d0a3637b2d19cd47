//! A measured stability trial: the scene at rest at its equilibrium, nudged, run at one dt, and
//! judged by the energy of its deviation.

use std::cmp::Ordering;
use std::ops::ControlFlow;

use super::Equilibrium;
use crate::core::random::Lcg;
use crate::core::{Integrator, Vector};
use crate::lesson::Lesson;
use crate::run::Run;
use crate::scene::Scene;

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
        let work = lesson.force_terms().max(1) as u64;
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
    pub(super) fn is_bounded_unless(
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
                if lane.state.has_the_future_of(&copy) {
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
        assert!(!run.lanes[0].state.has_the_future_of(&before));
        assert!(before.has_the_future_of(&before.clone()));
        // Decayed far below the nudge, the state falls into a cycle of a few steps.
        for _ in 0..100_000 {
            run.step();
        }
        let settled = run.lanes[0].state.clone();
        let period = (1..=64).find(|_| {
            run.step();
            run.lanes[0].state.has_the_future_of(&settled)
        });
        assert!(period.is_some(), "no cycle within 64 steps");
    }
}
