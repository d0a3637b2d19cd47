//! Yoshida's fourth-order symplectic method: Forest–Ruth's "triple jump", three velocity-Verlet
//! substeps of lengths w1·dt, w0·dt, w1·dt with w1 = 1/(2 − 2^{1/3}), w0 = 1 − 2·w1 (negative: the
//! middle substep runs backwards). Each substep of length h is a kick-drift-kick,
//! u = v + a·h/2; r' = r + u·h; v' = u + a'·h/2 with a' = F(r', v̂)/m: three force evaluations a
//! step. Velocity-dependent forces see the prediction v̂ = u + a·h/2, which breaks the substep's
//! time symmetry that the composition needs: with damping the method is second order.

use super::{Slices, coordinates, evaluate, flat_mut, is_tame, power_of, verlet_velocity};
use crate::core::{Bodies, Forces, Power, Simd, State};

/// w1 = 1/(2 − 2^{1/3}), correctly rounded (a `const` cannot take a cube root).
const OUTER: f64 = 1.351_207_191_959_657_8;
/// w0 = 1 − 2·w1.
const INNER: f64 = 1.0 - 2.0 * OUTER;

/// Advances `state` from t_n = `t` by one step and leaves the forces of its last substep in it;
/// returns whether the new state is tame and the work of the dissipative forces and the forces of
/// time over the step, by the trapezoidal rule on each substep (0 without `DISSIPATION`). Each
/// substep's closing kick sees the forces at the substep's end: t + w1·dt, t + (w1 + w0)·dt and
/// t + dt.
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
        half_step_velocity: u,
        force: f,
        ..
    } = state;
    let w = &bodies.inverse_mass_per_axis;
    let (mut work, mut power) = (Power::default(), state.power);
    let mut tame = true;
    let ends = [t + OUTER * dt, t + (OUTER + INNER) * dt, t + dt];
    for (h, end) in [OUTER * dt, INNER * dt, OUTER * dt].into_iter().zip(ends) {
        for ((r, v, f, w), u) in coordinates(r, v, f, w).zip(flat_mut(u)) {
            let a = f * w;
            *u = *v + a * (h / 2.0);
            *r += *u * h;
            *v = *u + a * (h / 2.0); // v̂, the velocity the forces see
            tame &= is_tame(*r);
        }
        let slices = Slices {
            position: r,
            velocity: v,
            half_step: u,
            force: f,
        };
        let dissipated = evaluate::<D, DISSIPATION>(simd, bodies, forces, end, slices);
        tame &= verlet_velocity(v, f, w, u, h); // the substep's closing kick
        let at_end = power_of::<D, DISSIPATION>(forces, end, dissipated, v, f);
        work = work + (power + at_end) * (h / 2.0);
        power = at_end;
    }
    if DISSIPATION {
        state.power = power;
    }
    (tame, work)
}
