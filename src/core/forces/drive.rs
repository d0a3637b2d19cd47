//! Forces of time: a periodic force on a body, and a fixed body moved on a prescribed path.
//!
//! Both are evaluated at the time of each force evaluation of a step (Euler's at t_n, Verlet's
//! second kick at t_{n+1}, RK4's stages at t + h/2 and t + h, Yoshida's at its substeps' ends),
//! and both do work on the system, which the energy ledger keeps apart from the integrator's
//! error (see [`EnergySample::driven`](crate::core::EnergySample)).

use crate::core::Vector;

/// F(t) = F₀·cos(Ω·t + φ) on one body, F₀ the amplitude along a direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive<const D: usize> {
    pub body: usize,
    /// F₀: the amplitude times the unit direction, in newtons.
    pub amplitude: Vector<D>,
    /// Ω, in rad/s.
    pub angular_frequency: f64,
    /// φ, in radians.
    pub phase: f64,
}

impl<const D: usize> Drive<D> {
    /// The force at time `t`.
    #[inline]
    pub fn force(&self, t: f64) -> Vector<D> {
        self.amplitude * (self.angular_frequency * t + self.phase).cos()
    }
}

/// A fixed body moved on r(t) = c + A·cos(Ω·t + φ) (a shaken anchor), with the velocity
/// v(t) = −A·Ω·sin(Ω·t + φ) that the dampers of its springs see. Its mass plays no part: what
/// moves it does whatever work the path takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shake<const D: usize> {
    pub body: usize,
    /// c, the centre of the motion.
    pub centre: Vector<D>,
    /// A: the amplitude times the unit direction, in metres.
    pub amplitude: Vector<D>,
    /// Ω, in rad/s.
    pub angular_frequency: f64,
    /// φ, in radians.
    pub phase: f64,
}

impl<const D: usize> Shake<D> {
    /// The body's position and velocity at time `t`.
    #[inline]
    pub fn state(&self, t: f64) -> (Vector<D>, Vector<D>) {
        let (sin, cos) = (self.angular_frequency * t + self.phase).sin_cos();
        (
            self.centre + self.amplitude * cos,
            self.amplitude * (-self.angular_frequency * sin),
        )
    }
}
