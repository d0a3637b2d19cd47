//! What a pane remembers of its lane: the energy trace and the trails of past positions.

use std::collections::VecDeque;

use crate::core::EnergyTrace;
use crate::simulation::Simulation;

/// Bodies beyond this many get no trail: trails are for seeing motion, not for big lattices.
pub const MAX_TRAILED_BODIES: usize = 32;
/// Points kept per trailed body.
pub const TRAIL_POINTS: usize = 256;
/// Points kept per energy series.
pub const ENERGY_POINTS: usize = 256;

/// One past state of one body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrailPoint {
    pub t: f64,
    pub position: [f64; 3],
    pub velocity: [f64; 3],
}

/// Past states of the trailed bodies, oldest first, recorded every `interval` steps.
#[derive(Clone, Debug)]
pub struct Trail {
    pub bodies: Vec<usize>,
    points: VecDeque<TrailPoint>,
    interval: u64,
}

impl Trail {
    /// Trails for the movable bodies of `sim` (none if there are too many), sampled so that the
    /// trail spans about a quarter of `steps_per_run`.
    pub fn new(sim: &dyn Simulation, steps_per_run: u64) -> Self {
        let movable: Vec<usize> = (0..sim.body_count())
            .filter(|&b| !sim.is_fixed(b))
            .collect();
        let bodies = if movable.len() <= MAX_TRAILED_BODIES {
            movable
        } else {
            Vec::new()
        };
        Self {
            points: VecDeque::with_capacity(bodies.len() * TRAIL_POINTS),
            bodies,
            interval: (steps_per_run / (4 * TRAIL_POINTS as u64)).max(1),
        }
    }

    pub fn record(&mut self, sim: &dyn Simulation, lane: usize, step: u64, t: f64) {
        if !step.is_multiple_of(self.interval) || self.bodies.is_empty() {
            return;
        }
        if self.points.len() == self.bodies.len() * TRAIL_POINTS {
            self.points.drain(..self.bodies.len());
        }
        for &b in &self.bodies {
            let (position, velocity) = sim.body(lane, b);
            self.points.push_back(TrailPoint {
                t,
                position,
                velocity,
            });
        }
    }

    /// The trail of the `k`-th trailed body, oldest first.
    pub fn of(&self, k: usize) -> impl Iterator<Item = &TrailPoint> {
        self.points.iter().skip(k).step_by(self.bodies.len().max(1))
    }

    /// Number of points per body.
    pub fn len(&self) -> usize {
        self.points.len() / self.bodies.len().max(1)
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// Everything a pane draws that is not the current state.
#[derive(Clone, Debug)]
pub struct LaneHistory {
    pub energy: EnergyTrace,
    pub trail: Trail,
}

impl LaneHistory {
    pub fn new(sim: &dyn Simulation, lane: usize, steps_per_run: u64) -> Self {
        let mut trail = Trail::new(sim, steps_per_run);
        trail.record(sim, lane, 0, 0.0);
        Self {
            energy: EnergyTrace::new(sim.energy(lane), sim.energy_scale(), ENERGY_POINTS),
            trail,
        }
    }

    pub fn record(&mut self, sim: &dyn Simulation, lane: usize, step: u64) {
        let energy = sim.energy(lane);
        self.energy.push(energy);
        self.trail.record(sim, lane, step, energy.t);
    }
}
