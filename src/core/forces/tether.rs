//! The mouse's spring: a body tied to a point that is not a body.

use crate::core::Vector;

/// A stiff damped spring from one body to a point that is not a body (the mouse cursor). Its spring
/// energy counts as potential energy and its damper as dissipation, so that the integrators are
/// judged on the scene with the tether as on any other; the mouse's work is the energy the tether
/// gains or loses when it is tied, moved or let go (see `Run::set_tether`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tether<const D: usize> {
    pub body: usize,
    pub target: Vector<D>,
    pub stiffness: f64,
    pub damping: f64,
}

impl<const D: usize> Tether<D> {
    /// A tether that holds `body` (of mass `mass`) firmly without destabilising any method at
    /// `dt`: ω·dt = 0.2 and damping ratio 0.7 for the held body alone, well inside every
    /// integrator's stability limit.
    pub fn holding(body: usize, target: Vector<D>, mass: f64, dt: f64) -> Self {
        let omega = 0.2 / dt;
        Self {
            body,
            target,
            stiffness: mass * omega * omega,
            damping: 2.0 * 0.7 * mass * omega,
        }
    }

    /// The pull on the held body: k·(target − r) − c·v.
    pub(super) fn force(&self, position: &[Vector<D>], velocity: &[Vector<D>]) -> Vector<D> {
        (self.target - position[self.body]) * self.stiffness - velocity[self.body] * self.damping
    }

    /// ½k·|target − r|²: the energy in the tether's spring.
    pub fn potential(&self, position: &[Vector<D>]) -> f64 {
        0.5 * self.stiffness * (self.target - position[self.body]).norm_squared()
    }
}
