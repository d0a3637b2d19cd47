//! Classical fourth-order Runge-Kutta on the first-order system y = (r, v), y' = (v, a(r, v)).
//!
//! k1 = f(y_n), k2 = f(y_n + h/2·k1), k3 = f(y_n + h/2·k2), k4 = f(y_n + h·k3),
//! y_{n+1} = y_n + h/6·(k1 + 2k2 + 2k3 + k4): four force evaluations a step (k1's is the one the
//! previous step ended with). Velocity-dependent forces need nothing special: each stage has its
//! own r and v, so the method stays fourth order with damping.

use super::{Slices, coordinates, evaluate, flat, flat_mut, is_tame, power_of};
use crate::core::{Bodies, Forces, Power, Simd, State, Vector};

/// What the bodies carry through the stages of a step: y_n, and the weighted sums of the slopes
/// so far; an array of each, so that the stages' loops run over flat coordinates like the state's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stages<const D: usize> {
    start_position: Vec<Vector<D>>,
    start_velocity: Vec<Vector<D>>,
    /// k1 + 2k2 + 2k3 (position part: velocities).
    position_slopes: Vec<Vector<D>>,
    /// The same for the velocity (accelerations).
    velocity_slopes: Vec<Vector<D>>,
}

impl<const D: usize> Stages<D> {
    /// Room for `bodies` bodies, written afresh at the start of every step.
    pub fn new(bodies: usize) -> Self {
        let room = || vec![Vector::zeros(); bodies];
        Self {
            start_position: room(),
            start_velocity: room(),
            position_slopes: room(),
            velocity_slopes: room(),
        }
    }
}

/// Advances `state` from t_n = `t` by one RK4 step and leaves F(r_{n+1}, v_{n+1}, t_{n+1}) in its
/// forces; returns whether the new state is tame and the work of the dissipative forces and the
/// forces of time over the step, integrated with the method's own weights
/// h/6·(P1 + 2P2 + 2P3 + P4) (0 without `DISSIPATION`). Stages 2 and 3 see the forces at
/// t + h/2, stage 4 at t + h.
#[inline(always)] // compiled into each instruction set's copy of the step (see `Simd`)
pub(super) fn step<const D: usize, const DISSIPATION: bool>(
    simd: Simd,
    bodies: &Bodies<D>,
    forces: &Forces<D>,
    state: &mut State<D>,
    t: f64,
    dt: f64,
) -> (bool, Power) {
    let State {
        position: r,
        velocity: v,
        force: f,
        stages,
        ..
    } = state;

    let Stages {
        start_position,
        start_velocity,
        position_slopes,
        velocity_slopes,
    } = stages;
    let w = &bodies.inverse_mass_per_axis;
    let half = dt / 2.0;
    // Stage 1: k1 = (v_n, a_n); the state moves to y_n + h/2·k1.
    let starts = flat_mut(start_position).zip(flat_mut(start_velocity));
    let slopes = flat_mut(position_slopes).zip(flat_mut(velocity_slopes));
    for ((r, v, f, w), ((r0, v0), (pr, pv))) in coordinates(r, v, f, w).zip(starts.zip(slopes)) {
        let a = f * w;
        (*r0, *v0, *pr, *pv) = (*r, *v, *v, a);
        *r += *v * half;
        *v += a * half;
    }
    let mut power = [
        state.power,
        Power::default(),
        Power::default(),
        Power::default(),
    ];
    // Stages 2 and 3: k = f(y) at t + h/2, summed twice; the state moves to y_n + c·k with c = h/2,
    // then h.
    for (stage, reach) in [(1, half), (2, dt)] {
        let dissipated =
            evaluate::<D, DISSIPATION>(simd, bodies, forces, t + half, Slices::of(r, v, f));
        power[stage] = power_of::<D, DISSIPATION>(forces, t + half, dissipated, v, f);
        let starts = flat(start_position).zip(flat(start_velocity));
        let slopes = flat_mut(position_slopes).zip(flat_mut(velocity_slopes));
        for ((r, v, f, w), ((r0, v0), (pr, pv))) in coordinates(r, v, f, w).zip(starts.zip(slopes))
        {
            let a = f * w;
            *pr += *v * 2.0;
            *pv += a * 2.0;
            *r = r0 + *v * reach;
            *v = v0 + a * reach;
        }
    }
    let dissipated = evaluate::<D, DISSIPATION>(simd, bodies, forces, t + dt, Slices::of(r, v, f));
    power[3] = power_of::<D, DISSIPATION>(forces, t + dt, dissipated, v, f);
    // y_{n+1} = y_n + h/6·(k1 + 2k2 + 2k3 + k4).
    let mut tame = true;
    let starts = flat(start_position).zip(flat(start_velocity));
    let slopes = flat(position_slopes).zip(flat(velocity_slopes));
    for ((r, v, f, w), ((r0, v0), (pr, pv))) in coordinates(r, v, f, w).zip(starts.zip(slopes)) {
        let a = f * w;
        *r = r0 + (pr + *v) * (dt / 6.0);
        *v = v0 + (pv + a) * (dt / 6.0);
        tame &= is_tame(*r) & is_tame(*v);
    }
    let dissipated = evaluate::<D, DISSIPATION>(simd, bodies, forces, t + dt, Slices::of(r, v, f));
    let end = power_of::<D, DISSIPATION>(forces, t + dt, dissipated, v, f);
    let work = (power[0] + (power[1] + power[2]) * 2.0 + power[3]) * (dt / 6.0);
    if DISSIPATION {
        state.power = end;
    }
    (tame, work)
}
