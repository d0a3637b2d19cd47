//! The two one-step methods of first order, which differ only in the velocity the drift takes.
//! Write a = F/m for the acceleration at step n; F_n is known when the step begins.

use super::{coordinates, is_tame};
use crate::core::{Bodies, State};

/// Explicit Euler: v_{n+1} = v_n + a_n·dt; r_{n+1} = r_n + v_n·dt (the old velocity).
/// First order; on an oscillator its energy grows by (1 + (ω·dt)²) every step. Returns whether
/// the new positions and velocities are all tame.
#[inline(always)] // compiled into each instruction set's copy of the step (see `Simd`)
pub(super) fn euler<const D: usize>(bodies: &Bodies<D>, state: &mut State<D>, dt: f64) -> bool {
    let State {
        position: r,
        velocity: v,
        force: f,
        ..
    } = state;
    let mut finite = true;
    for (r, v, f, w) in coordinates(r, v, f, &bodies.inverse_mass_per_axis) {
        *r += *v * dt;
        *v += f * (w * dt);
        finite &= is_tame(*r) & is_tame(*v);
    }
    finite
}

/// Euler-Cromer (semi-implicit Euler): v_{n+1} = v_n + a_n·dt; r_{n+1} = r_n + v_{n+1}·dt.
/// First order, but symplectic: its energy error stays bounded while ω·dt < 2. Returns whether
/// the new positions and velocities are all tame.
#[inline(always)] // compiled into each instruction set's copy of the step (see `Simd`)
pub(super) fn euler_cromer<const D: usize>(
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
        *v += f * (w * dt);
        *r += *v * dt;
        finite &= is_tame(*r) & is_tame(*v);
    }
    finite
}
