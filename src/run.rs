//! Solving: one scene under several integrators in lockstep, each stopped on its own when it diverges.

use crate::core::{EnergySample, Integrator, State, Tether, Vector};
use crate::lesson::Lesson;
use crate::scene::Scene;
use crate::with_dimension;

/// The most steps one run may take.
pub const MAX_STEPS: u64 = 1_000_000_000_000;

/// The steps of a run of `duration` seconds at `dt`: round(duration/dt), at most [`MAX_STEPS`].
pub fn steps_for(duration: f64, dt: f64) -> Result<u64, String> {
    let steps = (duration / dt).round();
    if steps.is_finite() && steps <= MAX_STEPS as f64 {
        Ok(steps as u64)
    } else {
        Err(format!(
            "{duration} s at dt = {dt} s would take {steps:e} steps; at most {MAX_STEPS} are allowed"
        ))
    }
}

/// One integrator's share of a run.
#[derive(Clone, Debug)]
pub struct Lane<const D: usize> {
    pub integrator: Integrator,
    pub state: State<D>,
    /// The first step whose state was not finite; the lane stops there.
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
    integrators: Vec<Integrator>,
    /// Whether the work of the dissipative forces is tracked (on unless a timing run turns it off).
    bookkeeping: bool,
    /// The bodies each spring joins, for drawing.
    spring_pairs: Vec<(usize, usize)>,
}

impl<const D: usize> Run<D> {
    pub fn new(scene: Scene<D>, integrators: &[Integrator], dt: f64) -> Self {
        let spring_pairs = scene.forces.springs().iter().map(|s| (s.a, s.b)).collect();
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
            integrators: integrators.to_vec(),
            bookkeeping: true,
            spring_pairs,
        }
    }

    /// The same run without energy bookkeeping, for timing the methods alone: `dissipated` then
    /// stays at its value at step 0.
    pub fn without_bookkeeping(mut self) -> Self {
        self.bookkeeping = false;
        self
    }

    /// The same run with Verlet's sums compensated (see [`State::compensate`]); the other
    /// integrators are unchanged.
    pub fn compensated(mut self) -> Self {
        for lane in self
            .lanes
            .iter_mut()
            .filter(|l| matches!(l.integrator, Integrator::Verlet(_)))
        {
            lane.state.compensate();
        }
        self
    }

    /// Advances every running lane by one step.
    pub fn step(&mut self) {
        let (scene, dt) = (&self.scene, self.dt);
        for lane in self.lanes.iter_mut().filter(|lane| lane.is_running()) {
            let finite = if self.bookkeeping {
                lane.integrator
                    .step::<D, true>(&scene.bodies, &scene.forces, &mut lane.state, dt)
            } else {
                lane.integrator
                    .step::<D, false>(&scene.bodies, &scene.forces, &mut lane.state, dt)
            };
            if !finite {
                lane.diverged_at = Some(lane.state.step);
            }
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
            self.time(lane.state.step),
        )
    }

    pub fn all_diverged(&self) -> bool {
        self.lanes.iter().all(|lane| !lane.is_running())
    }
}

/// A run seen without its dimension: what the screen needs, with every vector padded to three
/// components. One virtual call per query, never inside the step loop.
pub trait Simulation {
    fn dimensions(&self) -> usize;
    fn dt(&self) -> f64;
    fn step(&mut self);
    fn lanes(&self) -> &[Integrator];
    fn diverged_at(&self, lane: usize) -> Option<u64>;
    fn energy(&self, lane: usize) -> EnergySample;
    fn body_count(&self) -> usize;
    fn is_fixed(&self, body: usize) -> bool;
    fn mass(&self, body: usize) -> f64;
    /// Position and velocity of a body in one lane.
    fn body(&self, lane: usize, body: usize) -> ([f64; 3], [f64; 3]);
    /// Position and velocity of a body on the exact solution, if the scene has one.
    fn exact(&self, body: usize, t: f64) -> Option<([f64; 3], [f64; 3])>;
    /// The bodies each spring joins.
    fn springs(&self) -> &[(usize, usize)];
    fn highest_frequency(&self) -> Option<f64>;
    fn energy_scale(&self) -> f64;
    /// Ties `body` to `target` in every lane with a damped spring, or lets go (`None`).
    fn set_tether(&mut self, tether: Option<(usize, [f64; 3], f64, f64)>);
}

fn padded<const D: usize>(v: &Vector<D>) -> [f64; 3] {
    std::array::from_fn(|i| if i < D { v[i] } else { 0.0 })
}

impl<const D: usize> Simulation for Run<D> {
    fn dimensions(&self) -> usize {
        D
    }
    fn dt(&self) -> f64 {
        self.dt
    }
    fn step(&mut self) {
        Run::step(self);
    }
    fn lanes(&self) -> &[Integrator] {
        &self.integrators
    }
    fn diverged_at(&self, lane: usize) -> Option<u64> {
        self.lanes[lane].diverged_at
    }
    fn energy(&self, lane: usize) -> EnergySample {
        Run::energy(self, &self.lanes[lane])
    }
    fn body_count(&self) -> usize {
        self.scene.len()
    }
    fn is_fixed(&self, body: usize) -> bool {
        self.scene.bodies.is_fixed(body)
    }
    fn mass(&self, body: usize) -> f64 {
        self.scene.bodies.mass[body]
    }
    fn body(&self, lane: usize, body: usize) -> ([f64; 3], [f64; 3]) {
        let state = &self.lanes[lane].state;
        (padded(&state.position[body]), padded(&state.velocity[body]))
    }
    fn exact(&self, body: usize, t: f64) -> Option<([f64; 3], [f64; 3])> {
        let (r, v) = self.scene.exact.as_ref()?.state(body, t);
        Some((padded(&r), padded(&v)))
    }
    fn springs(&self) -> &[(usize, usize)] {
        &self.spring_pairs
    }
    fn highest_frequency(&self) -> Option<f64> {
        self.scene.highest_frequency()
    }
    fn energy_scale(&self) -> f64 {
        self.scene.energy_scale()
    }
    fn set_tether(&mut self, tether: Option<(usize, [f64; 3], f64, f64)>) {
        self.scene.forces.tether = tether.map(|(body, target, stiffness, damping)| Tether {
            body,
            target: Vector::from_fn(|i, _| target[i]),
            stiffness,
            damping,
        });
    }
}

/// The lesson's scene under `integrators` at `dt`, its dimension hidden behind [`Simulation`].
pub fn simulate(lesson: &Lesson, integrators: &[Integrator], dt: f64) -> Box<dyn Simulation> {
    with_dimension!(lesson.dimensions, D => Box::new(Run::new(lesson.scene::<D>(), integrators, dt)))
}
