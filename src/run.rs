//! Solving: one scene under several integrators in lockstep, each stopped on its own when it diverges.

use std::ops::ControlFlow;

use crate::core::{EnergySample, Integrator, Simd, State, Tether};
use crate::scene::Scene;

/// The fewest bodies a run steps on the widest instruction set: below, the vector code is
/// slower, and the same bits come from the baseline path. Measured on `ruch stability` (whole
/// processes, 2026-12-18): on AVX2, braid (8 bodies) took 1.39 s instead of 1.48 and spring-chain
/// (22) 2.03 s instead of 2.37, but elastic-pendulum (2) 0.87 s instead of 0.70. No lesson has
/// 3 to 7 bodies: where between 2 and 8 the vector code starts to pay was not measured.
const VECTOR_FROM: usize = 8;

/// One integrator's share of a run.
#[derive(Clone, Debug)]
pub struct Lane<const D: usize> {
    pub integrator: Integrator,
    pub state: State<D>,
    /// The first step whose state was not tame (see [`DIVERGED_BEYOND`](crate::core::DIVERGED_BEYOND)),
    /// or whose energy was not finite where it was read (see [`Run::stop_overflowing`]); the lane
    /// stops there.
    pub diverged_at: Option<u64>,
}

impl<const D: usize> Lane<D> {
    pub fn is_running(&self) -> bool {
        self.diverged_at.is_none()
    }
}

/// A scene integrated with one dt by each of several integrators, step for step.
#[derive(Clone, Debug)]
pub struct Run<const D: usize> {
    pub scene: Scene<D>,
    pub dt: f64,
    pub lanes: Vec<Lane<D>>,
    /// Whether the work of the dissipative forces is tracked (on unless a timing run turns it off).
    bookkeeping: bool,
    /// The instructions the steps run on: the widest the CPU has, unless a comparison says otherwise.
    simd: Simd,
}

impl<const D: usize> Run<D> {
    pub fn new(scene: Scene<D>, integrators: &[Integrator], dt: f64) -> Self {
        let scene_len = scene.len();
        let lanes = integrators
            .iter()
            .map(|&integrator| Lane {
                integrator,
                state: integrator.start(
                    &scene.bodies,
                    &scene.forces,
                    scene.position.clone(),
                    scene.velocity.clone(),
                    dt,
                ),
                diverged_at: None,
            })
            .collect();
        Self {
            scene,
            dt,
            lanes,
            bookkeeping: true,
            simd: if scene_len >= VECTOR_FROM {
                Simd::best()
            } else {
                Simd::Baseline
            },
        }
    }

    /// The same run without energy bookkeeping, for timing the methods alone: `dissipated` then
    /// stays at its value at step 0.
    pub fn without_bookkeeping(mut self) -> Self {
        self.bookkeeping = false;
        self
    }

    /// The same run on the instruction set `simd` (the same bits, at another speed).
    pub fn on(mut self, simd: Simd) -> Self {
        self.simd = simd;
        self
    }

    pub fn simd(&self) -> Simd {
        self.simd
    }

    /// Advances every running lane by one step.
    pub fn step(&mut self) {
        self.advance(1);
    }

    /// Advances every running lane by `steps` steps, or to its divergence: the same as `steps`
    /// calls of [`Run::step`] (the lanes never interact), but the instruction set is entered and
    /// the lanes are visited once for all of them, and the step is inlined into one loop per lane:
    /// on a scene of a few bodies that saves a fifth of a step's instructions.
    pub fn advance(&mut self, steps: u64) {
        let simd = self.simd;
        simd.run(
            #[inline(always)]
            || self.advance_on(simd, steps),
        )
    }

    /// Advances every running lane step by step, up to `steps` steps, handing the run to `inspect`
    /// after each step; stops after the step at which `inspect` breaks, and returns what it broke
    /// with. The same as [`Run::step`] then `inspect` in a loop, but the instruction set is
    /// entered once for all the steps, with `inspect` called from inside: a loop that reads the
    /// state after every step (a stability trial's energy) pays for the call into the vector
    /// code once, not at every step. `inspect` is called after every step even once no lane is
    /// running any more: a caller that should stop then breaks.
    pub fn advance_inspecting<B>(
        &mut self,
        steps: u64,
        mut inspect: impl FnMut(&Self) -> ControlFlow<B>,
    ) -> Option<B> {
        let simd = self.simd;
        simd.run(
            #[inline(always)]
            || {
                for _ in 0..steps {
                    self.advance_on(simd, 1);
                    if let ControlFlow::Break(value) = inspect(self) {
                        return Some(value);
                    }
                }
                None
            },
        )
    }

    /// [`Run::advance`] within the instruction set `simd`: always inlined, so that the step is
    /// compiled into that set's copy of the caller.
    #[inline(always)]
    fn advance_on(&mut self, simd: Simd, steps: u64) {
        let (scene, dt, bookkeeping) = (&self.scene, self.dt, self.bookkeeping);
        let held = scene.forces.tether.is_some();
        for lane in self.lanes.iter_mut().filter(|lane| lane.is_running()) {
            // A plain loop, so that the step is inlined into the instruction set's copy.
            for _ in 0..steps {
                let before = held.then(|| unbooked(scene, &lane.state));
                let (bodies, forces, state) = (&scene.bodies, &scene.forces, &mut lane.state);
                let method = lane.integrator;
                let tame = match (&scene.contacts, bookkeeping) {
                    (None, true) => method.step::<D, true>(simd, bodies, forces, state, dt),
                    (None, false) => method.step::<D, false>(simd, bodies, forces, state, dt),
                    (Some(contacts), true) => {
                        contacts.step::<true>(method, simd, bodies, forces, state, dt)
                    }
                    (Some(contacts), false) => {
                        contacts.step::<false>(method, simd, bodies, forces, state, dt)
                    }
                };
                if let Some(before) = before {
                    let work = unbooked(scene, &lane.state) - before;
                    lane.state.add_external_work(work);
                }
                if !tame {
                    lane.diverged_at = Some(lane.state.step());
                    break;
                }
            }
        }
    }

    /// Ties a body to a point in every lane, or lets go (`None`); the next step starts from the
    /// forces that now act. The energy jumps when the tether is tied, moved or let go (its spring
    /// appears, stretches or vanishes, and Verlet's reported velocity follows the new force):
    /// that jump is the mouse's work, added to each lane's external work, and so is every change
    /// of the energy while the tether holds (see [`Run::advance`]), so that the energy balance
    /// measures the integrators on the scene alone.
    pub fn set_tether(&mut self, tether: Option<Tether<D>>) {
        let scene = &mut self.scene;
        let total =
            |forces: &_, state: &_| EnergySample::of(&scene.bodies, forces, state, 0.0).total();
        let before: Vec<f64> = self
            .lanes
            .iter()
            .map(|lane| total(&scene.forces, &lane.state))
            .collect();
        scene.forces.tether = tether;
        for (lane, before) in self.lanes.iter_mut().zip(before) {
            lane.integrator
                .refresh(&scene.bodies, &scene.forces, &mut lane.state, self.dt);
            lane.state
                .add_external_work(total(&scene.forces, &lane.state) - before);
        }
    }

    /// The time of step `step`, computed as step·dt so that it never accumulates roundoff.
    pub fn time(&self, step: u64) -> f64 {
        step as f64 * self.dt
    }

    pub fn energy(&self, lane: &Lane<D>) -> EnergySample {
        EnergySample::of(
            &self.scene.bodies,
            &self.scene.forces,
            &lane.state,
            self.time(lane.state.step()),
        )
    }

    /// Stops, as diverged at its current step, every running lane whose energy is not a finite
    /// number: a tame state can still overflow it (a mass of 1e10 at 1e150 m/s). Checked where
    /// the energy is read, not in the step loop, which it would slow down by a pass. Hands
    /// `read` each lane that was running and its energy, so that a reader of the energies (the
    /// app) need not evaluate them a second time.
    pub fn stop_overflowing_reading(&mut self, mut read: impl FnMut(usize, EnergySample)) {
        for i in 0..self.lanes.len() {
            let lane = &self.lanes[i];
            if !lane.is_running() {
                continue;
            }
            let energy = self.energy(lane);
            read(i, energy);
            if !energy.total().is_finite() {
                self.lanes[i].diverged_at = Some(self.lanes[i].state.step());
            }
        }
    }

    /// [`Run::stop_overflowing_reading`] for a caller that reads the energies itself.
    pub fn stop_overflowing(&mut self) {
        self.stop_overflowing_reading(|_, _| {});
    }

    pub fn all_diverged(&self) -> bool {
        self.lanes.iter().all(|lane| !lane.is_running())
    }
}

/// What a lane's energy balance conserves before the mouse's work is taken off it: kinetic plus
/// potential energy, plus the dissipated work, less the forces of time's. While the mouse holds a
/// body every change of it is the mouse's: the tether is a stiff, strongly damped spring
/// (ω·dt = 0.2, ζ = 0.7), and the methods' error on the motion it drives, which the balance
/// would otherwise keep, was many times their own band on the scene after one jump of the cursor
/// (on the oscillator, a jump of 5 columns and 4 rows while paused, then six steps: Verlet
/// 0.022 and Yoshida 4 0.060 of E₀, against bands of 0.0025 and 8·10⁻⁶).
fn unbooked<const D: usize>(scene: &Scene<D>, state: &State<D>) -> f64 {
    let energy = EnergySample::of(&scene.bodies, &scene.forces, state, 0.0);
    energy.conserved() + energy.external
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A batch of steps is the same steps one by one, to the bit, with every lane stopped at the
    /// same step: here Euler, Euler-Cromer and Verlet all diverge (ω·dt = 2.5).
    #[test]
    fn a_batch_of_steps_is_the_steps_one_by_one() {
        let lesson = crate::lesson::builtin("oscillator").unwrap();
        let methods = Integrator::EVERY;
        let new = || Run::new(lesson.scene::<1>(), &methods, 1.25);
        let (mut one_by_one, mut batched) = (new(), new());
        for _ in 0..1000 {
            one_by_one.step();
        }
        batched.advance(1);
        batched.advance(999);
        assert!(one_by_one.lanes[..3].iter().all(|lane| !lane.is_running()));
        for (a, b) in one_by_one.lanes.iter().zip(&batched.lanes) {
            assert_eq!(a.diverged_at, b.diverged_at, "{}", a.integrator);
            assert_eq!(a.state.step(), b.state.step(), "{}", a.integrator);
            assert_eq!(a.state.position(), b.state.position(), "{}", a.integrator);
            assert_eq!(a.state.velocity(), b.state.velocity(), "{}", a.integrator);
        }
    }

    /// Inspecting after every step sees the states the steps one by one go through, on the widest
    /// instruction set as on the baseline, with lanes diverging on the way (ω·dt = 2.5: Euler,
    /// Euler-Cromer and Verlet overflow within the 500 steps, RK4 does not), and a break stops
    /// right after its step.
    #[test]
    fn inspecting_sees_every_step_and_stops_where_it_breaks() {
        let lesson = crate::lesson::builtin("oscillator").unwrap();
        let methods = Integrator::EVERY;
        for simd in [Simd::Baseline, Simd::best()] {
            let new = || Run::new(lesson.scene::<1>(), &methods, 1.25).on(simd);
            let (mut one_by_one, mut inspected) = (new(), new());
            let mut seen = Vec::new();
            let stopped = inspected.advance_inspecting(1000, |run| {
                seen.push(
                    run.lanes
                        .iter()
                        .map(|l| l.state.position().to_vec())
                        .collect::<Vec<_>>(),
                );
                if seen.len() == 500 {
                    ControlFlow::Break(run.lanes[3].state.step())
                } else {
                    ControlFlow::Continue(())
                }
            });
            assert_eq!(stopped, Some(500));
            for seen in &seen {
                one_by_one.step();
                let positions: Vec<_> = one_by_one
                    .lanes
                    .iter()
                    .map(|l| l.state.position())
                    .collect();
                assert!(positions.iter().zip(seen).all(|(a, b)| *a == b));
            }
            let running: Vec<bool> = inspected.lanes.iter().map(Lane::is_running).collect();
            assert_eq!(running[..4], [false, false, false, true]);
            for (a, b) in one_by_one.lanes.iter().zip(&inspected.lanes) {
                assert_eq!(a.diverged_at, b.diverged_at, "{}", a.integrator);
                assert_eq!(a.state.step(), b.state.step(), "{}", a.integrator);
                assert_eq!(a.state.position(), b.state.position(), "{}", a.integrator);
                assert_eq!(a.state.velocity(), b.state.velocity(), "{}", a.integrator);
            }
            let mut all_the_way = new();
            let none = all_the_way.advance_inspecting(10, |_| ControlFlow::<()>::Continue(()));
            assert_eq!(none, None);
            assert!(all_the_way.lanes.iter().all(|l| l.state.step() == 10));
        }
    }
}
