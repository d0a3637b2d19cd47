//! How a spring pulls, and a spring between two bodies.

use crate::core::Vector;

/// How a spring pulls: stiffness k, rest length L, damping c.
///
/// With d = r_b − r_a and u = d/|d|: for L > 0 the force on `a` is
/// F_a = [k(|d| − L) + c·(v_b − v_a)·u]·u (the damper acts along the spring only); for L = 0 (the
/// linear, harmonic spring) F_a = k·d + c·(v_b − v_a). Always F_b = −F_a, so springs conserve
/// momentum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringLaw {
    pub stiffness: f64,
    pub rest_length: f64,
    pub damping: f64,
}

impl SpringLaw {
    /// The force on `a` and the power the damper dissipates, for d = r_b − r_a and dv = v_b − v_a.
    #[inline]
    pub(super) fn force<const D: usize>(&self, d: Vector<D>, dv: Vector<D>) -> (Vector<D>, f64) {
        if self.rest_length == 0.0 {
            self.linear_force(d, dv)
        } else {
            self.elastic_force(d, dv)
        }
    }

    /// L = 0: F_a = k·d + c·(v_b − v_a).
    #[inline]
    pub(super) fn linear_force<const D: usize>(
        &self,
        d: Vector<D>,
        dv: Vector<D>,
    ) -> (Vector<D>, f64) {
        (
            d * self.stiffness + dv * self.damping,
            self.damping * dv.norm_squared(),
        )
    }

    /// L > 0: F_a = [k(|d| − L) + c·(v_b − v_a)·u]·u.
    #[inline]
    pub(super) fn elastic_force<const D: usize>(
        &self,
        d: Vector<D>,
        dv: Vector<D>,
    ) -> (Vector<D>, f64) {
        let length = d.norm();
        // Coincident ends leave the direction undefined: u = 0, so the spring pushes nowhere.
        let u = d / length.max(f64::MIN_POSITIVE);
        let closing = dv.dot(&u);
        let damper = self.damping * closing;
        (
            u * (self.stiffness * (length - self.rest_length) + damper),
            damper * closing,
        )
    }

    /// ½k(|d| − L)², the energy stored at stretch d = r_b − r_a.
    pub fn potential<const D: usize>(&self, d: Vector<D>) -> f64 {
        let stretch = d.norm() - self.rest_length;
        0.5 * self.stiffness * stretch * stretch
    }
}

/// A spring between bodies `a` and `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    pub a: usize,
    pub b: usize,
    pub law: SpringLaw,
}
