//! The energy of a state, computed from a position and a velocity of the same instant.

use super::{Bodies, Forces, State};

/// The energy of the whole system at one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergySample {
    pub t: f64,
    /// Σ ½·m·v² over movable bodies.
    pub kinetic: f64,
    /// Gravity plus spring energy.
    pub potential: f64,
    /// Work done so far by drag and spring dampers.
    pub dissipated: f64,
}

impl EnergySample {
    pub fn of<const D: usize>(
        bodies: &Bodies,
        forces: &Forces<D>,
        state: &State<D>,
        t: f64,
    ) -> Self {
        let kinetic = state
            .velocity
            .iter()
            .zip(&bodies.mass)
            .enumerate()
            .filter(|&(i, _)| !bodies.is_fixed(i))
            .map(|(_, (v, m))| 0.5 * m * v.norm_squared())
            .sum();
        Self {
            t,
            kinetic,
            potential: forces.potential(bodies, &state.position),
            dissipated: state.dissipated,
        }
    }

    /// Kinetic plus potential energy.
    pub fn total(&self) -> f64 {
        self.kinetic + self.potential
    }

    /// Total plus the dissipated work: the quantity the physics conserves, damped or not.
    pub fn conserved(&self) -> f64 {
        self.total() + self.dissipated
    }
}
