//! Classical fourth-order Runge-Kutta on the first-order system y = (r, v), y' = (v, a(r, v)).
//!
//! k1 = f(y_n), k2 = f(y_n + h/2·k1), k3 = f(y_n + h/2·k2), k4 = f(y_n + h·k3),
//! y_{n+1} = y_n + h/6·(k1 + 2k2 + 2k3 + k4): four force evaluations a step (k1's is the one the
//! previous step ended with). Velocity-dependent forces need nothing special: each stage has its
//! own r and v, so the method stays fourth order with damping.

use super::{is_tame, zipped};
use crate::core::{Bodies, Forces, State, Vector};

/// What one body carries through the stages of a step: y_n, and the weighted sum of the
/// slopes so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stages<const D: usize> {
    start_position: Vector<D>,
    start_velocity: Vector<D>,
    /// k1 + 2k2 + 2k3 (position part: velocities).
    position_slopes: Vector<D>,
    /// The same for the velocity (accelerations).
    velocity_slopes: Vector<D>,
}

impl<const D: usize> Default for Stages<D> {
    fn default() -> Self {
        Self {
            start_position: Vector::zeros(),
            start_velocity: Vector::zeros(),
            position_slopes: Vector::zeros(),
            velocity_slopes: Vector::zeros(),
        }
    }
}

/// Advances `state` by one RK4 step and leaves F(r_{n+1}, v_{n+1}) in its forces; returns whether
/// the new state is tame and the work of the dissipative forces over the step, integrated with
/// the method's own weights h/6·(P1 + 2P2 + 2P3 + P4) (0 without `DISSIPATION`).
#[inline(always)] // compiled into each instruction set's copy of the step (see `Simd`)
pub(super) fn step<const D: usize, const DISSIPATION: bool>(
    bodies: &Bodies,
    forces: &Forces<D>,
    state: &mut State<D>,
    dt: f64,
) -> (bool, f64) {
    let State {
        position: r,
        velocity: v,
        force: f,
        stages,
        ..
    } = state;
    let w = &bodies.inverse_mass;
    let half = dt / 2.0;
    // Stage 1: k1 = (v_n, a_n); the state moves to y_n + h/2·k1.
    for ((r, v, f, w), s) in zipped(r, v, f, w).zip(stages.iter_mut()) {
        let a = f * w;
        *s = Stages {
            start_position: *r,
            start_velocity: *v,
            position_slopes: *v,
            velocity_slopes: a,
        };
        *r += *v * half;
        *v += a * half;
    }
    let mut power = [state.dissipated_power, 0.0, 0.0, 0.0];
    // Stages 2 and 3: k = f(y), summed twice; the state moves to y_n + c·k with c = h/2, then h.
    for (stage, reach) in [(1, half), (2, dt)] {
        power[stage] = forces.accumulate::<DISSIPATION>(bodies, r, v, f);
        for ((r, v, f, w), s) in zipped(r, v, f, w).zip(stages.iter_mut()) {
            let a = f * w;
            s.position_slopes += *v * 2.0;
            s.velocity_slopes += a * 2.0;
            *r = s.start_position + *v * reach;
            *v = s.start_velocity + a * reach;
        }
    }
    power[3] = forces.accumulate::<DISSIPATION>(bodies, r, v, f);
    // y_{n+1} = y_n + h/6·(k1 + 2k2 + 2k3 + k4).
    let mut tame = true;
    for ((r, v, f, w), s) in zipped(r, v, f, w).zip(stages.iter()) {
        let a = f * w;
        *r = s.start_position + (s.position_slopes + *v) * (dt / 6.0);
        *v = s.start_velocity + (s.velocity_slopes + a) * (dt / 6.0);
        tame &= is_tame(r) & is_tame(v);
    }
    let end = forces.accumulate::<DISSIPATION>(bodies, r, v, f);
    let work = (power[0] + 2.0 * (power[1] + power[2]) + power[3]) * (dt / 6.0);
    if DISSIPATION {
        state.dissipated_power = end;
    }
    (tame, work)
}
