//! A scene: the bodies' initial state and only the force terms the lesson declared; the number of
//! steps a duration takes; where the dimension becomes a type.

use std::fmt;

use crate::core::{Bodies, Contacts, Exact, Forces, Vector};

/// The problem: what is integrated, independent of the method and of dt.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene<const D: usize> {
    pub names: Vec<String>,
    pub bodies: Bodies<D>,
    pub position: Vec<Vector<D>>,
    pub velocity: Vec<Vector<D>>,
    pub forces: Forces<D>,
    /// Walls, spheres and the model that handles their contacts; `None` for a scene that
    /// declares no collisions, which pays nothing for them.
    pub contacts: Option<Contacts<D>>,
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
        let gravity = self.forces.gravity().norm();
        let bodies: f64 = (0..self.len())
            .filter(|&b| !self.bodies.is_fixed(b))
            .map(|b| {
                let m = self.bodies.mass()[b];
                0.5 * m * self.velocity[b].norm_squared() + m * gravity * size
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

/// The most steps one run may take.
pub const MAX_STEPS: u64 = 1_000_000_000_000;

/// A duration that would take more than [`MAX_STEPS`] steps (or a number of steps that is not one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TooManySteps {
    pub duration: f64,
    pub dt: f64,
}

impl fmt::Display for TooManySteps {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} s at dt = {} s would take {:e} steps; at most {MAX_STEPS} are allowed",
            crate::units::precise(self.duration),
            crate::units::precise(self.dt),
            (self.duration / self.dt).round()
        )
    }
}

impl std::error::Error for TooManySteps {}

/// The steps of a run of `duration` seconds at `dt`: round(duration/dt), at most [`MAX_STEPS`].
pub fn steps_for(duration: f64, dt: f64) -> Result<u64, TooManySteps> {
    let steps = (duration / dt).round();
    if steps.is_finite() && steps <= MAX_STEPS as f64 {
        Ok(steps as u64)
    } else {
        Err(TooManySteps { duration, dt })
    }
}

/// Runs `$body` with `const $d: usize` bound to the lesson's dimension: where the dimension stops
/// being data and becomes a type (each caller that needs a typed scene says so here).
#[macro_export]
macro_rules! with_dimension {
    ($dimensions:expr, $d:ident => $body:expr) => {
        match $dimensions {
            1 => {
                const $d: usize = 1;
                $body
            }
            2 => {
                const $d: usize = 2;
                $body
            }
            _ => {
                const $d: usize = 3;
                $body
            }
        }
    };
}
