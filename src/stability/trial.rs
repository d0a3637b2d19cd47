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
/// zero), and it is *unstable* when the state overflows, or when the energy of its deviation from
/// the equilibrium (kinetic + potential − the potential at rest) passes `bound` times its value at
/// the start and then either grows to `bound²` times it or does not come back below `√bound` times
/// it within [`Criterion::comeback_within`] steps of the start.
///
/// Growth passes the bound and stays above it. A bounded orbit near a symplectic limit, δ below it
/// in ω·dt, swings its energy up to about 1/δ times its start and back, every beat of about
/// π/√(8δ) steps: it passes the bound for δ below 10⁻⁴, but comes back to its start at the end of
/// the beat; only within about 1/bound² = 10⁻⁸ of the limit, far inside the search's resolution,
/// does its swing reach `bound²`. So that the motion stays linear meanwhile (near the limit a
/// nonlinear detuning of 10⁻⁶ stops growth, or lets a swing grow), the deviation is shrunk
/// toward the equilibrium by `bound` in energy when it passes the bound. Every step is checked,
/// not two windows, so a blow-up that levels off (a flipped link of a 1-D spring) cannot pass for
/// bounded: it does not come back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Criterion {
    pub steps: u64,
    /// The growth of the deviation's energy that, unless it comes back, is instability.
    pub bound: f64,
}

impl Criterion {
    /// Up to 10⁶ steps, fewer for big scenes: about 2·10⁷ force terms (bodies plus springs) a
    /// trial, and at least 5,000 steps.
    pub fn for_lesson(lesson: &Lesson) -> Self {
        let work = lesson.force_terms().max(1) as u64;
        Self {
            steps: (20_000_000 / work).clamp(5_000, 1_000_000),
            bound: 1e4,
        }
    }

    /// The growth of the deviation's energy that is instability whether or not it would come back.
    pub fn ceiling(&self) -> f64 {
        self.bound * self.bound
    }

    /// Below how many times its start the deviation's energy must come back, once past the bound,
    /// for the trial to be a bounded swing: far above the start, which a swing returns to, and a
    /// hundredth of the bound, so that growth whose energy oscillates on the way (an eigenvalue off
    /// the real axis) passes for a swing only if it dips a hundredfold.
    pub fn comeback(&self) -> f64 {
        self.bound.sqrt()
    }

    /// Within how many steps from the start the deviation's energy must have come back, if it
    /// passed the bound: a swing is periodic, so it passes the bound within its first beat and
    /// comes back to its start at the end of it; twice the beat of a swing that reaches the
    /// ceiling, 1/ceiling below the limit (π/√(8δ) steps, Euler-Cromer's and Verlet's; Yoshida's
    /// is a little shorter). Growth that passes the bound later is unstable at once, as slow growth
    /// always was, and costs no more steps than it did.
    pub fn comeback_within(&self) -> u64 {
        (2.0 * std::f64::consts::PI / (8.0 / self.ceiling()).sqrt()).ceil() as u64
    }

    /// The slowest growth of the amplitude per step the criterion still sees.
    pub fn detectable_growth(&self) -> f64 {
        // Energy ∝ amplitude².
        self.bound.powf(1.0 / (2.0 * self.steps as f64))
    }

    pub fn describe(&self) -> String {
        format!(
            "unstable = within {} steps from rest at the equilibrium, nudged by {:e} of the scene's size, \
             the state overflows, or the energy of the deviation from the equilibrium passes {:e} × its \
             start and then grows to {:e} × it or has not come back below {:e} × it by step {} (a bounded \
             swing δ below a symplectic limit, up to 1/δ × its start, comes back every beat of π/√(8δ) \
             steps; past the bound the deviation is shrunk by {:e} in energy, to stay linear); growth of \
             the amplitude by {:.7} per step or more is caught",
            self.steps,
            NUDGE,
            self.bound,
            self.ceiling(),
            self.comeback(),
            self.comeback_within(),
            self.bound,
            self.detectable_growth()
        )
    }
}

/// How far a trial nudges each movable body from the equilibrium, in units of the scene's size:
/// small enough that even after the growth the criterion allows before it shrinks the deviation
/// (×100 in amplitude) the motion is still linear, large enough to stay far above roundoff.
pub const NUDGE: f64 = 1e-6;

/// A stability trial's scene, at rest at the equilibrium and nudged, and the energies it is
/// judged by.
#[derive(Clone, Debug)]
pub struct Trial<const D: usize> {
    pub scene: Scene<D>,
    /// The equilibrium's positions.
    equilibrium: Vec<Vector<D>>,
    /// The potential energy at the equilibrium.
    rest: f64,
    /// The deviation's energy at the start.
    start: f64,
}

impl<const D: usize> Trial<D> {
    pub fn new(scene: &Scene<D>, equilibrium: &Equilibrium<D>) -> Self {
        // A trial stops at a repeated state, which forces of time would make a different future.
        debug_assert!(
            scene.forces.is_autonomous(),
            "a trial's scene has no forces of time"
        );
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
            equilibrium: equilibrium.position.clone(),
            rest,
            start,
        }
    }

    /// Whether a run of `integrator` at `dt` stays bounded by the criterion.
    ///
    /// A damped trial well inside the limit decays until its state repeats itself bit for bit
    /// (often in subnormal numbers, which are slow): from then on it can only revisit energies
    /// already checked, so it stops there, with the verdict the remaining steps would give. The
    /// state is compared every [`REPEAT_CHECK`] steps with a copy taken at the last power of two
    /// (Brent's cycle detection), which finds any cycle once the copy is at least its period
    /// (rounded up to a multiple of the check) past its start.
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
        // The equilibrium at rest as the integrator carries it, to shrink the deviation toward.
        let scene = &self.scene;
        let at_rest = integrator.start(
            &scene.bodies,
            &scene.forces,
            self.equilibrium.clone(),
            vec![Vector::zeros(); scene.len()],
            dt,
        );
        let mut watch = Watch::new(criterion, self.start);
        let mut copy = run.lanes[0].state.clone();
        let mut done = 0_u64;
        loop {
            let stop = run.advance_inspecting(criterion.steps - done, |run| {
                done += 1;
                let lane = &run.lanes[0];
                if !lane.is_running() {
                    return ControlFlow::Break(Stop::Verdict(Some(false)));
                }
                match watch.after(done, run.energy(lane).total() - self.rest) {
                    Seen::Unstable => return ControlFlow::Break(Stop::Verdict(Some(false))),
                    Seen::Shrink => return ControlFlow::Break(Stop::Shrink),
                    Seen::Going => {}
                }
                if done.is_multiple_of(REPEAT_CHECK) {
                    if lane.state.has_the_future_of(&copy) {
                        return ControlFlow::Break(Stop::Verdict(Some(watch.is_bounded())));
                    }
                    if abandoned() {
                        return ControlFlow::Break(Stop::Verdict(None));
                    }
                    if done.is_power_of_two() {
                        copy.clone_from(&lane.state);
                    }
                }
                ControlFlow::Continue(())
            });
            match stop {
                Some(Stop::Verdict(verdict)) => return verdict,
                None => return Some(watch.is_bounded()),
                Some(Stop::Shrink) => {
                    let state = &mut run.lanes[0].state;
                    // Energy ∝ amplitude².
                    state.shrink_toward(&at_rest, criterion.bound.sqrt());
                    watch.shrunk(criterion.bound);
                    // A cycle is looked for in the run as it goes on from here.
                    copy.clone_from(state);
                }
            }
        }
    }
}

/// Why a trial's steps stop before their end.
enum Stop {
    /// Its verdict, or `None`: abandoned.
    Verdict(Option<bool>),
    /// Its deviation passed the bound: to be shrunk.
    Shrink,
}

/// What a trial has seen of its deviation's energy, and the verdict it makes of it.
#[derive(Clone, Copy, Debug)]
struct Watch {
    /// The bound, the ceiling and the comeback level, in joules.
    bound: f64,
    ceiling: f64,
    comeback: f64,
    /// The step by which a deviation past the bound must have come back.
    comeback_within: u64,
    /// The energy the shrinking took out: the deviation's energy is the run's times this.
    scale: f64,
    swing: Swing,
}

/// Where a trial's deviation energy stands against the criterion's bound.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Swing {
    /// Below the bound at every step so far.
    Within,
    /// Past the bound, and not yet back below the comeback level since.
    Out,
    /// Past the bound and back: a swing, which only the ceiling can still make unstable.
    Back,
}

/// What a step's energy tells a [`Watch`].
#[derive(Clone, Copy, Debug, PartialEq)]
enum Seen {
    Going,
    /// The deviation passed the bound: shrink it, then say so ([`Watch::shrunk`]).
    Shrink,
    Unstable,
}

impl Watch {
    /// A watch of a trial whose deviation starts with the energy `start`.
    fn new(criterion: Criterion, start: f64) -> Self {
        Self {
            bound: criterion.bound * start,
            ceiling: criterion.ceiling() * start,
            comeback: criterion.comeback() * start,
            comeback_within: criterion.comeback_within(),
            scale: 1.0,
            swing: Swing::Within,
        }
    }

    /// The deviation's energy in the run is `energy` after step `step` (NaN: the state
    /// overflowed).
    fn after(&mut self, step: u64, energy: f64) -> Seen {
        let energy = energy * self.scale;
        if energy.partial_cmp(&self.ceiling) != Some(Ordering::Less) {
            return Seen::Unstable;
        }
        let late = step > self.comeback_within;
        match self.swing {
            Swing::Within if energy >= self.bound && late => return Seen::Unstable,
            Swing::Within if energy >= self.bound => return Seen::Shrink,
            Swing::Out if energy < self.comeback => self.swing = Swing::Back,
            Swing::Out if late => return Seen::Unstable,
            _ => {}
        }
        Seen::Going
    }

    /// The run's deviation was shrunk by `factor` in energy.
    fn shrunk(&mut self, factor: f64) {
        self.scale *= factor;
        self.swing = Swing::Out;
    }

    /// The verdict if the trial ended here (before [`Criterion::comeback_within`]): growth, or a
    /// blow-up that levelled off, has not come back.
    fn is_bounded(&self) -> bool {
        self.swing != Swing::Out
    }
}

/// How often a trial compares its state with its last copy: rarely enough to cost nothing
/// beside a step.
const REPEAT_CHECK: u64 = 16;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lesson::builtin;

    /// The verdict a watch gives on a deviation whose energy (in units of its start) is
    /// `energy(n)` after step n, with the run's energy shrunk as the trial shrinks it.
    fn verdict(steps: u64, energy: impl Fn(f64) -> f64) -> bool {
        let criterion = Criterion { steps, bound: 1e4 };
        let mut watch = Watch::new(criterion, 1.0);
        let mut shrunk = 1.0;
        for n in 1..=steps {
            match watch.after(n, energy(n as f64) / shrunk) {
                Seen::Unstable => return false,
                Seen::Shrink => {
                    shrunk = criterion.bound;
                    watch.shrunk(criterion.bound);
                }
                Seen::Going => {}
            }
        }
        watch.is_bounded()
    }

    /// A swing up to 10⁶ × its start and back, period 1,000 steps, as a run 10⁻⁶ below a
    /// symplectic limit shows: bounded, though it passes the bound (where the trial used to stop).
    /// Growth, a blow-up that levels off, a swing beyond the ceiling, a late passing of the bound
    /// and NaN are not; nor is growth whose energy wobbles by ×3 on the way.
    #[test]
    fn a_swing_that_comes_back_is_bounded_and_growth_or_a_levelled_blow_up_is_not() {
        let swing = |peak: f64| {
            move |n: f64| 0.5 + peak * (std::f64::consts::PI * n / 1000.0).sin().powi(2)
        };
        assert!(swing(1e6)(250.0) > 1e4);
        assert!(verdict(100_000, swing(1e6)));
        assert!(verdict(100_000, swing(10.0)));
        assert!(!verdict(100_000, swing(1e9)), "beyond the ceiling");
        assert!(!verdict(100_000, |n| 1.001_f64.powf(n)), "growth");
        assert!(
            !verdict(100_000, |n| 1.001_f64.powf(n) * (2.0 + (0.3 * n).sin())),
            "wobbling growth"
        );
        assert!(
            !verdict(100_000, |n| if n < 100.0 { 1.0 } else { 1e6 }),
            "levelled off"
        );
        // Past the bound only after the comeback window: not a swing, and no waiting.
        let late = Criterion::for_lesson(&builtin("oscillator").unwrap()).comeback_within() as f64;
        assert!(!verdict(100_000, |n| if n < late + 10.0 {
            1.0
        } else {
            2e4
        }));
        assert!(!verdict(100_000, |n| if n < 500.0 {
            1.0
        } else {
            f64::NAN
        }));
        // Slow growth that passes the bound only at the end, as the trial always caught it.
        assert!(!verdict(100_000, |n| 1.0001_f64.powf(n)));
        assert!(verdict(50_000, |n| 1.0001_f64.powf(n)));
    }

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
