//! A scene: the bodies' initial state and only the force terms the lesson declared.

use crate::core::{Bodies, Exact, Forces, Vector};

/// The problem: what is integrated, independent of the method and of dt.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene<const D: usize> {
    pub names: Vec<String>,
    pub bodies: Bodies,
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

    /// ω_max of the springs about the initial state (see [`modes`](crate::core::modes)).
    pub fn highest_frequency(&self) -> Option<f64> {
        crate::core::modes::highest_frequency(&self.bodies, &self.forces.springs(), &self.position)
    }
}
