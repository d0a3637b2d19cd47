//! Störmer-Verlet: r_{n+1} = 2r_n − r_{n−1} + a_n·dt², second order and symplectic, with its
//! options: how it starts, compensated sums, and the velocity its forces see.
//!
//! It is computed in the algebraically identical velocity form
//! u_{n+1/2} = u_{n−1/2} + a_n·dt; r_{n+1} = r_n + u_{n+1/2}·dt, with u_{n+1/2} = (r_{n+1} − r_n)/dt,
//! which never subtracts two nearly equal positions and so keeps its digits at tiny dt.
//! The reported velocity v_n = (r_{n+1} − r_{n−1})/(2dt) = u_{n−1/2} + a_n·dt/2 belongs to the
//! same instant as r_n.
//!
//! Velocity-dependent forces (drag, spring damping) at step n+1 see a prediction v̂_{n+1}
//! (see [`VelocityPrediction`]), which differs from v_{n+1} by O(dt²): the method stays
//! second order, and stays explicit.

use super::{coordinates, flat, flat_mut, is_tame};
use crate::core::{Bodies, State, Vector};

/// Verlet's options.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Verlet {
    pub start: VerletStart,
    /// Kahan-compensated sums of the velocity and position updates: the low-order bits each sum
    /// drops are kept and fed back, so that 10⁷ tiny steps lose no digits.
    pub compensated: bool,
    pub prediction: VelocityPrediction,
}

/// The velocity the forces at step n+1 see under Verlet, before a_{n+1} (and so v_{n+1}) is known.
/// Both keep the method second order; docs/numerics.md ("Velocity-dependent forces under
/// Verlet") has the measurements that chose the default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum VelocityPrediction {
    /// v̂_{n+1} = v_n + dt·(3a_n + a_{n−1})/4 = u_{n+1/2} + (a_n + a_{n−1})·dt/4: one stored vector
    /// more, and a damped oscillator keeps Euler-Cromer's limit ω·dt = 2(√(1 + ζ²) − ζ), but its
    /// energy error is about twice the one-point's at the same dt.
    TwoPoint,
    /// v̂_{n+1} = v_n + a_n·dt = u_{n+1/2} + a_n·dt/2 (Groot–Warren's modified velocity Verlet with
    /// λ = 1): the limit falls to ω·dt = 2(√(1 + 4ζ²) − 2ζ), Euler-Cromer's at twice the damping.
    #[default]
    OnePoint,
}

/// How Verlet, a two-step method, obtains r_1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum VerletStart {
    /// r_1 = r_0 + v_0·dt + a_0·dt²/2: the Taylor step, which keeps the method second order.
    #[default]
    Taylor,
    /// r_1 from one Euler-Cromer step, as the source article's listing does. The error of
    /// a_0·dt²/2 in r_1 is a velocity error of a_0·dt/2 carried forever: the method becomes first order.
    Euler,
}

impl VerletStart {
    /// Both starts, the default first.
    pub const ALL: [Self; 2] = [Self::Taylor, Self::Euler];

    /// The name used on the command line (`--verlet-start`) and in exported files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Taylor => "taylor",
            Self::Euler => "euler",
        }
    }

    /// The start a name names.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|start| start.name() == name)
    }

    /// What r_1 is, in one line for people.
    pub fn summary(self) -> &'static str {
        match self {
            Self::Taylor => "r₁ = r₀ + v₀·dt + a₀·dt²/2 (second order)",
            Self::Euler => "r₁ from one Euler-Cromer step, as in the source article (first order)",
        }
    }
}

/// The state at step 0 beyond r_0, v_0 and F_0: u_{−1/2} chosen so that the first step produces
/// the configured r_1, and the room the options need.
pub(super) fn start<const D: usize>(
    options: Verlet,
    bodies: &Bodies<D>,
    state: &mut State<D>,
    dt: f64,
) {
    let Verlet {
        start,
        compensated,
        prediction,
    } = options;
    // u_{1/2} = u_{−1/2} + a_0·dt must be v_0 + a_0·dt/2 (Taylor) or v_0 + a_0·dt (Euler).
    let back = match start {
        VerletStart::Taylor => dt / 2.0,
        VerletStart::Euler => 0.0,
    };
    state.half_step_velocity = state
        .velocity
        .iter()
        .zip(&state.force)
        .zip(bodies.inverse_mass())
        .map(|((v, f), w)| v - f * (w * back))
        .collect();
    if compensated {
        state.carry = vec![(Vector::zeros(), Vector::zeros()); state.position.len()];
    }
    if prediction == VelocityPrediction::TwoPoint {
        state.previous_force = state.force.clone(); // a_{−1} := a_0
    }
}

/// The kick and the drift of a step, u_{n+1/2} = u_{n−1/2} + a_n·dt; r_{n+1} = r_n + u_{n+1/2}·dt,
/// and the prediction v̂_{n+1} in the velocities, for the forces at step n+1 to see; the step
/// ends with [`velocity`] once they are known. Returns whether the new positions are all tame.
#[inline(always)] // compiled into each instruction set's copy of the step (see `Simd`)
pub(super) fn advance<const D: usize>(
    options: Verlet,
    bodies: &Bodies<D>,
    state: &mut State<D>,
    dt: f64,
) -> bool {
    let State {
        position: r,
        velocity: v,
        half_step_velocity: u,
        force: f,
        previous_force,
        carry,
        ..
    } = state;
    let w = &bodies.inverse_mass_per_axis;
    let mut finite = true;
    match options {
        Verlet {
            compensated: false,
            prediction: VelocityPrediction::TwoPoint,
            ..
        } => {
            for (((r, v, f, w), u), p) in coordinates(r, v, f, w)
                .zip(flat_mut(u))
                .zip(flat_mut(previous_force))
            {
                let a = f * w;
                *u += a * dt;
                *r += *u * dt;
                *v = *u + (a + *p * w) * (dt / 4.0); // v̂_{n+1}, the prediction the forces see
                *p = f;
                finite &= is_tame(*r);
            }
        }
        Verlet {
            compensated: false,
            prediction: VelocityPrediction::OnePoint,
            ..
        } => {
            for ((r, v, f, w), u) in coordinates(r, v, f, w).zip(flat_mut(u)) {
                let a = f * w;
                *u += a * dt;
                *r += *u * dt;
                *v = *u + a * (dt / 2.0);
                finite &= is_tame(*r);
            }
        }
        Verlet {
            compensated: true,
            prediction,
            ..
        } => {
            // The same two sums, compensated (see Verlet::compensated).
            for (((r, v, f, w), u), (cu, cr)) in
                zipped(r, v, f, w).zip(u.iter_mut()).zip(carry.iter_mut())
            {
                let a = f.component_mul(w);
                compensated_add(u, a * dt, cu);
                compensated_add(r, *u * dt, cr);
                *v = *u + a * (dt / 2.0);
                finite &= r.iter().fold(true, |tame, &x| tame & is_tame(x));
            }
            if prediction == VelocityPrediction::TwoPoint {
                for ((v, p), (f, w)) in v
                    .iter_mut()
                    .zip(previous_force.iter_mut())
                    .zip(f.iter().zip(w))
                {
                    *v += (*p - f).component_mul(&(w * dt / 4.0));
                    *p = *f;
                }
            }
        }
    }
    finite
}

/// Verlet's reported velocity v_n = u_{n−1/2} + a_n·dt/2, at the instant of r_n (with a
/// substep's length for dt, the velocity at the end of each of Yoshida's substeps); returns
/// whether the velocities are all tame (see [`is_tame`]). It reads no positions: the steps check
/// those where they write them, so this pass streams one array less.
#[inline(always)]
pub(super) fn velocity<const D: usize>(
    v: &mut [Vector<D>],
    f: &[Vector<D>],
    w: &[Vector<D>],
    u: &[Vector<D>],
    dt: f64,
) -> bool {
    let mut tame = true;
    for ((v, (f, w)), u) in flat_mut(v).zip(flat(f).zip(flat(w))).zip(flat(u)) {
        *v = u + f * (w * dt / 2.0);
        tame &= is_tame(*v);
    }
    tame
}

/// Each body's position, velocity, force and inverse mass: zipped iterators rather than indices,
/// so the loops have no bounds checks and vectorise.
fn zipped<'a, const D: usize>(
    r: &'a mut [Vector<D>],
    v: &'a mut [Vector<D>],
    f: &'a [Vector<D>],
    w: &'a [Vector<D>],
) -> impl Iterator<
    Item = (
        &'a mut Vector<D>,
        &'a mut Vector<D>,
        &'a Vector<D>,
        &'a Vector<D>,
    ),
> {
    r.iter_mut()
        .zip(v.iter_mut())
        .zip(f.iter().zip(w))
        .map(|((r, v), (f, w))| (r, v, f, w))
}

/// x += dx by Kahan's compensated summation: `carry` holds what earlier sums rounded away.
#[inline]
fn compensated_add<const D: usize>(x: &mut Vector<D>, dx: Vector<D>, carry: &mut Vector<D>) {
    let y = dx - *carry;
    let t = *x + y;
    *carry = (t - *x) - y;
    *x = t;
}
