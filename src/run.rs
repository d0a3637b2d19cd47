//! Solving: one scene under several integrators in lockstep, each stopped on its own when it diverges.

use crate::core::{EnergySample, Integrator, State};
use crate::scene::Scene;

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
}

impl<const D: usize> Run<D> {
    pub fn new(scene: Scene<D>, integrators: &[Integrator], dt: f64) -> Self {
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
        Self { scene, dt, lanes }
    }

    /// Advances every running lane by one step.
    pub fn step(&mut self) {
        let (scene, dt) = (&self.scene, self.dt);
        for lane in self.lanes.iter_mut().filter(|lane| lane.is_running()) {
            lane.integrator
                .step(&scene.bodies, &scene.forces, &mut lane.state, dt);
            if !lane.state.is_finite() {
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
