//! A scene: the bodies' initial state and only the force terms the lesson declared.

use crate::core::{Bodies, Exact, Forces, Vector};

/// The problem: what is integrated, independent of the method and of dt.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene<const D: usize> {
    pub names: Vec<String>,
    pub bodies: Bodies<D>,
    pub position: Vec<Vector<D>>,
    pub velocity: Vec<Vector<D>>,
    pub forces: Forces<D>,
    pub exact: Option<Exact<D>>,
}

impl<const D: usize> Scene<D> {
    pub fn len(&self) -> usize {
        self.names.len()
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// An energy typical of the scene, for errors when E₀ is about zero (a rope at rest at the
    /// height of zero potential): every body's kinetic energy and its weight lifted across the
    /// scene, plus every spring stretched by its own length.
    pub fn energy_scale(&self) -> f64 {
        let size = self.size();
        let gravity = self.forces.terms().iter().find_map(|t| match t {
            crate::core::ForceTerm::Gravity(g) => Some(g.norm()),
            _ => None,
        });
        let bodies: f64 = (0..self.len())
            .filter(|&b| !self.bodies.is_fixed(b))
            .map(|b| {
                let m = self.bodies.mass()[b];
                0.5 * m * self.velocity[b].norm_squared() + m * gravity.unwrap_or(0.0) * size
            })
            .sum();
        let springs: f64 = self
            .forces
            .springs()
            .iter()
            .map(|s| {
                let length = (self.position[s.b] - self.position[s.a])
                    .norm()
                    .max(s.law.rest_length);
                0.5 * s.law.stiffness * length * length
            })
            .sum();
        bodies + springs
    }

    /// The diagonal of the box around the initial positions; 0 for an empty scene.
    pub fn size(&self) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        let (lo, hi) = self.position.iter().fold(
            (
                Vector::<D>::repeat(f64::INFINITY),
                Vector::<D>::repeat(f64::NEG_INFINITY),
            ),
            |(lo, hi), r| (lo.inf(r), hi.sup(r)),
        );
        (hi - lo).norm()
    }

    /// ω_max of the springs about the initial state (see [`modes`](crate::core::modes)).
    pub fn highest_frequency(&self) -> Option<f64> {
        crate::core::modes::highest_frequency(&self.bodies, &self.forces.springs(), &self.position)
    }
}
