//! A run seen without its dimension: what the screen needs, every vector padded to three
//! components. One virtual call per query, never inside the step loop.

use crate::core::{EnergySample, Integrator, Tether, Vector};
use crate::lesson::{Lesson, SceneOverride};
use crate::run::Run;
use crate::with_dimension;

/// A body held by the mouse at a point of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hold {
    pub body: usize,
    pub target: [f64; 3],
}

/// A [`Run`] of any dimension, as the app drives and draws it.
pub trait Simulation: Send {
    fn dimensions(&self) -> usize;
    fn dt(&self) -> f64;
    /// One step of every running lane; a lane whose energy is no longer a finite number stops
    /// as diverged, as in `ruch run` (see [`Run::stop_overflowing`]).
    fn step(&mut self);
    fn lane_count(&self) -> usize;
    /// The method of one lane.
    fn method(&self, lane: usize) -> Integrator;
    fn diverged_at(&self, lane: usize) -> Option<u64>;
    fn energy(&self, lane: usize) -> EnergySample;
    fn body_count(&self) -> usize;
    fn is_fixed(&self, body: usize) -> bool;
    /// Position and velocity of a body in one lane.
    fn body(&self, lane: usize, body: usize) -> ([f64; 3], [f64; 3]);
    /// Position and velocity of a body on the exact solution, if the scene has one.
    fn exact(&self, body: usize, t: f64) -> Option<([f64; 3], [f64; 3])>;
    /// The bodies each spring joins.
    fn springs(&self) -> &[(usize, usize)];
    /// Each wall's point and outward unit normal.
    fn walls(&self) -> &[([f64; 3], [f64; 3])];
    fn highest_frequency(&self) -> Option<f64>;
    fn energy_scale(&self) -> f64;
    /// Ties a body to a point in every lane with [`Tether::holding`], or lets go (`None`).
    fn set_hold(&mut self, hold: Option<Hold>);
}

/// A run with what drawing it needs at hand.
pub struct Simulated<const D: usize> {
    run: Run<D>,
    /// The bodies each spring joins: chains unrolled once, not at every frame.
    spring_pairs: Vec<(usize, usize)>,
    /// Each wall's point and normal, padded once.
    walls: Vec<([f64; 3], [f64; 3])>,
    /// Each running lane's energy at its current step, evaluated once per step (an O(N) pass) for
    /// the overflow check and kept for the histories and the readouts.
    energies: Vec<EnergySample>,
}

impl<const D: usize> Simulated<D> {
    pub fn new(run: Run<D>) -> Self {
        let spring_pairs = run
            .scene
            .forces
            .springs()
            .iter()
            .map(|s| (s.a, s.b))
            .collect();
        let energies = run.lanes.iter().map(|lane| run.energy(lane)).collect();
        let walls = run
            .scene
            .contacts
            .iter()
            .flat_map(|c| &c.walls)
            .map(|w| (padded(&w.point), padded(&w.normal)))
            .collect();
        Self {
            walls,
            run,
            spring_pairs,
            energies,
        }
    }
}

fn padded<const D: usize>(v: &Vector<D>) -> [f64; 3] {
    std::array::from_fn(|i| if i < D { v[i] } else { 0.0 })
}

impl<const D: usize> Simulation for Simulated<D> {
    fn dimensions(&self) -> usize {
        D
    }
    fn dt(&self) -> f64 {
        self.run.dt
    }
    fn step(&mut self) {
        self.run.step();
        let energies = &mut self.energies;
        self.run
            .stop_overflowing_reading(|lane, energy| energies[lane] = energy);
    }
    fn lane_count(&self) -> usize {
        self.run.lanes.len()
    }
    fn method(&self, lane: usize) -> Integrator {
        self.run.lanes[lane].integrator
    }
    fn diverged_at(&self, lane: usize) -> Option<u64> {
        self.run.lanes[lane].diverged_at
    }
    fn energy(&self, lane: usize) -> EnergySample {
        // A stopped lane may have stopped inside its step, before its energy was read.
        if self.run.lanes[lane].is_running() {
            self.energies[lane]
        } else {
            self.run.energy(&self.run.lanes[lane])
        }
    }
    fn body_count(&self) -> usize {
        self.run.scene.len()
    }
    fn is_fixed(&self, body: usize) -> bool {
        self.run.scene.bodies.is_fixed(body)
    }
    fn body(&self, lane: usize, body: usize) -> ([f64; 3], [f64; 3]) {
        let state = &self.run.lanes[lane].state;
        (
            padded(&state.position()[body]),
            padded(&state.velocity()[body]),
        )
    }
    fn exact(&self, body: usize, t: f64) -> Option<([f64; 3], [f64; 3])> {
        let (r, v) = self.run.scene.exact.as_ref()?.state(body, t);
        Some((padded(&r), padded(&v)))
    }
    fn springs(&self) -> &[(usize, usize)] {
        &self.spring_pairs
    }
    fn walls(&self) -> &[([f64; 3], [f64; 3])] {
        &self.walls
    }
    fn highest_frequency(&self) -> Option<f64> {
        self.run.scene.highest_frequency()
    }
    fn energy_scale(&self) -> f64 {
        self.run.scene.energy_scale()
    }
    fn set_hold(&mut self, hold: Option<Hold>) {
        let (bodies, dt) = (&self.run.scene.bodies, self.run.dt);
        let tether = hold.map(|h| {
            let target = Vector::from_fn(|i, _| h.target[i]);
            Tether::holding(h.body, target, bodies.mass()[h.body], dt)
        });
        self.run.set_tether(tether);
        for (energy, lane) in self.energies.iter_mut().zip(&self.run.lanes) {
            *energy = self.run.energy(lane);
        }
    }
}

/// The lesson's scene, with `changes`, under `integrators` at `dt`, its dimension hidden behind
/// [`Simulation`].
pub fn simulate(
    lesson: &Lesson,
    changes: SceneOverride,
    integrators: &[Integrator],
    dt: f64,
) -> Box<dyn Simulation> {
    with_dimension!(lesson.dimensions, D => Box::new(Simulated::new(Run::new(
        lesson.scene_with::<D>(changes),
        integrators,
        dt
    ))))
}
