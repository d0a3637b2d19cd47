//! Explicit Euler and Euler-Cromer, the two one-step methods of first order, which differ in one
//! thing: the velocity the drift takes. Write a = F/m for the acceleration at step n; F_n is known
//! when the step begins.

use super::{coordinates, is_tame};
use crate::core::{Bodies, State};

/// v_{n+1} = v_n + a_n·dt, and
/// - explicit Euler: r_{n+1} = r_n + v_n·dt (the old velocity). First order; on an oscillator
///   its energy grows by (1 + (ω·dt)²) every step.
/// - Euler-Cromer (semi-implicit Euler, `NEW_VELOCITY`): r_{n+1} = r_n + v_{n+1}·dt. First
///   order, but symplectic: its energy error stays bounded while ω·dt < 2.
///
/// Returns whether the new positions and velocities are all tame.
#[inline(always)] // compiled into each instruction set's copy of the step (see `Simd`)
pub(super) fn step<const D: usize, const NEW_VELOCITY: bool>(
    bodies: &Bodies<D>,
    state: &mut State<D>,
    dt: f64,
) -> bool {
    let State {
        position: r,
        velocity: v,
        force: f,
        ..
    } = state;
    let mut finite = true;
    for (r, v, f, w) in coordinates(r, v, f, &bodies.inverse_mass_per_axis) {
        if NEW_VELOCITY {
            *v += f * (w * dt);
            *r += *v * dt;
        } else {
            *r += *v * dt;
            *v += f * (w * dt);
        }
        finite &= is_tame(*r) & is_tame(*v);
    }
    finite
}
