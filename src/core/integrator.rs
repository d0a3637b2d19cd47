//! The methods, side by side: the three every lesson is written for, here, and two reference
//! methods of fourth order in files of their own.
//!
//! Every step starts from a state whose forces F_n = F(r_n, v_n) are already known (they were
//! evaluated at the end of the previous step), so the three cost one force evaluation per step.

mod runge_kutta;
mod yoshida;

use std::fmt;

pub(crate) use runge_kutta::Stages;

use super::{Bodies, Forces, Simd, State, Vector};

/// A method for m·r̈ = F(r, ṙ): an integrator with its options, one value per pane, lane and
/// report row, with one contract name and one colour. Write a = F/m for the acceleration at step n.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Integrator {
    /// Explicit Euler: v_{n+1} = v_n + a_n·dt; r_{n+1} = r_n + v_n·dt (the old velocity).
    /// First order; on an oscillator its energy grows by (1 + (ω·dt)²) every step.
    Euler,
    /// Euler-Cromer (semi-implicit Euler): v_{n+1} = v_n + a_n·dt; r_{n+1} = r_n + v_{n+1}·dt.
    /// First order, but symplectic: its energy error stays bounded while ω·dt < 2.
    EulerCromer,
    /// Störmer-Verlet: r_{n+1} = 2r_n − r_{n−1} + a_n·dt², second order and symplectic.
    ///
    /// It is computed in the algebraically identical velocity form
    /// u_{n+1/2} = u_{n−1/2} + a_n·dt; r_{n+1} = r_n + u_{n+1/2}·dt, with u_{n+1/2} = (r_{n+1} − r_n)/dt,
    /// which never subtracts two nearly equal positions and so keeps its digits at tiny dt.
    /// The reported velocity v_n = (r_{n+1} − r_{n−1})/(2dt) = u_{n−1/2} + a_n·dt/2 belongs to the
    /// same instant as r_n.
    ///
    /// Velocity-dependent forces (drag, spring damping) at step n+1 see a prediction v̂_{n+1}
    /// (see [`VelocityPrediction`]), which differs from v_{n+1} by O(dt²): the method stays
    /// second order, and stays explicit.
    Verlet(Verlet),
    /// Classical Runge-Kutta of fourth order on (r, v)' = (v, a): k1 = f(y_n), k2 = f(y_n + h/2·k1),
    /// k3 = f(y_n + h/2·k2), k4 = f(y_n + h·k3), y_{n+1} = y_n + h/6·(k1 + 2k2 + 2k3 + k4).
    /// Four force evaluations per step; not symplectic: on an oscillator its energy falls by
    /// (ω·dt)⁶/72 every step. Stays fourth order with damping (see `runge_kutta`).
    RungeKutta4,
    /// Yoshida's symplectic fourth-order composition: three Verlet substeps of w1·dt, w0·dt, w1·dt,
    /// w1 = 1/(2 − 2^{1/3}), w0 = 1 − 2·w1. Three force evaluations per step; its energy error
    /// stays bounded. Second order with damping (see `yoshida`).
    Yoshida4,
}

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
/// Both keep the method second order; the README's integrator section has the measurements that
/// chose the default.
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

/// A method's colour: a terminal colour for the app, and print colours for the SVG plot and the
/// app's dimmed trails.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Swatch {
    /// ANSI colour number (1 red, 2 green, 3 yellow …): the terminal's theme decides the shade.
    pub ansi: u8,
    /// Dark enough to read on white.
    pub print: [u8; 3],
    /// The same hue dimmed, for the older half of a trail.
    pub dim: [u8; 3],
    /// The method's symbol where colour cannot tell methods apart (ASCII plots, legends).
    pub symbol: char,
}

impl Integrator {
    /// Verlet with the Taylor start, plain sums and the one-point prediction.
    pub const VERLET: Self = Self::Verlet(Verlet {
        start: VerletStart::Taylor,
        compensated: false,
        prediction: VelocityPrediction::OnePoint,
    });

    /// The methods every lesson is shown with, in the order they are shown everywhere; Verlet
    /// starts with `start`.
    pub fn all(start: VerletStart) -> [Integrator; 3] {
        [
            Self::Euler,
            Self::EulerCromer,
            Self::Verlet(Verlet {
                start,
                ..Verlet::default()
            }),
        ]
    }

    /// Every method ruch has: the three, then the two fourth-order references the app shows on
    /// request (`4`, `5`) and the report measures beside them.
    pub fn with_references(start: VerletStart) -> [Integrator; 5] {
        let [euler, cromer, verlet] = Self::all(start);
        [euler, cromer, verlet, Self::RungeKutta4, Self::Yoshida4]
    }

    /// Force evaluations per step: the machine-independent cost of a step.
    pub fn force_evaluations(self) -> u32 {
        match self {
            Self::Euler | Self::EulerCromer | Self::Verlet(_) => 1,
            Self::RungeKutta4 => 4,
            Self::Yoshida4 => 3,
        }
    }

    /// The same method with Verlet started by `start`; the one-step methods need no start.
    pub fn starting(self, start: VerletStart) -> Self {
        match self {
            Self::Verlet(options) => Self::Verlet(Verlet { start, ..options }),
            other => other,
        }
    }

    /// The same method with Verlet's sums compensated (see [`Verlet::compensated`]); the other
    /// methods have nothing to compensate and stay as they are.
    pub fn compensated(self) -> Self {
        match self {
            Self::Verlet(options) => Self::Verlet(Verlet {
                compensated: true,
                ..options
            }),
            other => other,
        }
    }

    /// The same method with Verlet's forces seeing `prediction`; the other methods predict nothing.
    pub fn predicting(self, prediction: VelocityPrediction) -> Self {
        match self {
            Self::Verlet(options) => Self::Verlet(Verlet {
                prediction,
                ..options
            }),
            other => other,
        }
    }

    /// The name used on the command line and in exported files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Euler => "euler",
            Self::EulerCromer => "euler-cromer",
            Self::Verlet(Verlet {
                compensated: true, ..
            }) => "verlet-compensated",
            Self::Verlet(Verlet {
                prediction: VelocityPrediction::TwoPoint,
                ..
            }) => "verlet-two-point",
            Self::Verlet(_) => "verlet",
            Self::RungeKutta4 => "rk4",
            Self::Yoshida4 => "yoshida4",
        }
    }

    /// The name shown to people.
    pub fn label(self) -> &'static str {
        match self {
            Self::Euler => "Euler",
            Self::EulerCromer => "Euler-Cromer",
            Self::Verlet(Verlet {
                compensated: true, ..
            }) => "Verlet (compensated)",
            Self::Verlet(Verlet {
                prediction: VelocityPrediction::TwoPoint,
                ..
            }) => "Verlet (two-point prediction)",
            Self::Verlet(_) => "Verlet",
            Self::RungeKutta4 => "RK4",
            Self::Yoshida4 => "Yoshida 4",
        }
    }

    /// The colour of the method, the same in every pane, chart and plot.
    pub fn swatch(self) -> Swatch {
        match self {
            Self::Euler => Swatch {
                ansi: 1,
                print: [205, 30, 30],
                dim: [110, 30, 30],
                symbol: 'e',
            },
            Self::EulerCromer => Swatch {
                ansi: 3,
                print: [200, 150, 0],
                dim: [110, 100, 20],
                symbol: 'c',
            },
            Self::Verlet(_) => Swatch {
                ansi: 2,
                print: [20, 150, 50],
                dim: [25, 100, 40],
                symbol: 'v',
            },
            Self::RungeKutta4 => Swatch {
                ansi: 4,
                print: [30, 90, 200],
                dim: [40, 60, 120],
                symbol: 'r',
            },
            Self::Yoshida4 => Swatch {
                ansi: 5,
                print: [160, 40, 170],
                dim: [100, 40, 105],
                symbol: 'y',
            },
        }
    }

    /// The state at step 0: r_0, v_0, the forces there and, for Verlet, u_{−1/2} chosen so that
    /// the first step produces the configured r_1; the fourth-order methods get room for their
    /// stages.
    pub fn start<const D: usize>(
        self,
        bodies: &Bodies<D>,
        forces: &Forces<D>,
        position: Vec<Vector<D>>,
        velocity: Vec<Vector<D>>,
        dt: f64,
    ) -> State<D> {
        let mut state = State::new(position, velocity);
        evaluate_forces(bodies, forces, &mut state);
        match self {
            Self::RungeKutta4 => state.stages = Stages::new(state.position.len()),
            Self::Yoshida4 => state.half_step_velocity = state.velocity.clone(),
            _ => {}
        }
        if let Self::Verlet(Verlet {
            start,
            compensated,
            prediction,
        }) = self
        {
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
        state
    }

    /// Evaluates the forces at step n again after the scene's forces changed (the mouse's tether
    /// tied, moved or let go), so that the next step starts from the forces that now act;
    /// Verlet's reported velocity v_n = u_{n−1/2} + a_n·dt/2 follows its new acceleration.
    pub fn refresh<const D: usize>(
        self,
        bodies: &Bodies<D>,
        forces: &Forces<D>,
        state: &mut State<D>,
        dt: f64,
    ) {
        evaluate_forces(bodies, forces, state);
        if let Self::Verlet(_) = self {
            let State {
                velocity: v,
                half_step_velocity: u,
                force: f,
                ..
            } = state;
            verlet_velocity(v, f, &bodies.inverse_mass_per_axis, u, dt);
        }
    }

    /// Advances `state` from step n to n+1 and evaluates the forces there; returns whether the
    /// new positions and velocities are all tame (finite and below [`DIVERGED_BEYOND`]). With `DISSIPATION = false` the work of the
    /// dissipative forces is not tracked (see [`Forces::accumulate`]). Always inlined, so that
    /// [`Simd::run`](super::Simd::run) compiles it for each instruction set.
    #[inline(always)]
    pub fn step<const D: usize, const DISSIPATION: bool>(
        self,
        simd: Simd,
        bodies: &Bodies<D>,
        forces: &Forces<D>,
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
        // Checked in the same loops, as an AND that vectorises, instead of in a pass of its own.
        let mut finite = true;
        match self {
            Self::RungeKutta4 => {
                let (tame, work) =
                    runge_kutta::step::<D, DISSIPATION>(simd, bodies, forces, state, dt);
                return finish::<D, DISSIPATION>(state, tame, work);
            }
            Self::Yoshida4 => {
                let (tame, work) = yoshida::step::<D, DISSIPATION>(simd, bodies, forces, state, dt);
                return finish::<D, DISSIPATION>(state, tame, work);
            }
            Self::Euler => {
                for (r, v, f, w) in coordinates(r, v, f, w) {
                    *r += *v * dt;
                    *v += f * (w * dt);
                    finite &= is_tame(*r) & is_tame(*v);
                }
            }
            Self::EulerCromer => {
                for (r, v, f, w) in coordinates(r, v, f, w) {
                    *v += f * (w * dt);
                    *r += *v * dt;
                    finite &= is_tame(*r) & is_tame(*v);
                }
            }
            Self::Verlet(Verlet {
                compensated: false,
                prediction: VelocityPrediction::TwoPoint,
                ..
            }) => {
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
            Self::Verlet(Verlet {
                compensated: false,
                prediction: VelocityPrediction::OnePoint,
                ..
            }) => {
                for ((r, v, f, w), u) in coordinates(r, v, f, w).zip(flat_mut(u)) {
                    let a = f * w;
                    *u += a * dt;
                    *r += *u * dt;
                    *v = *u + a * (dt / 2.0);
                    finite &= is_tame(*r);
                }
            }
            Self::Verlet(Verlet {
                compensated: true,
                prediction,
                ..
            }) => {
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
        let power = forces.accumulate::<DISSIPATION>(simd, bodies, r, v, f);
        if let Self::Verlet(_) = self {
            finite &= verlet_velocity(v, f, w, u, dt);
        }
        // The trapezoidal rule on the dissipated power, second order like the methods themselves.
        let work = (state.dissipated_power + power) * (dt / 2.0);
        if DISSIPATION {
            state.dissipated_power = power;
        }
        finish::<D, DISSIPATION>(state, finite, work)
    }
}

/// Verlet's reported velocity v_n = u_{n−1/2} + a_n·dt/2, at the instant of r_n (with a
/// substep's length for dt, the velocity at the end of each of Yoshida's substeps); returns
/// whether the velocities are all tame (see [`is_tame`]). It reads no positions: the steps check
/// those where they write them, so this pass streams one array less.
#[inline(always)]
pub(super) fn verlet_velocity<const D: usize>(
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

/// F(r_n, v_n) into the state's forces, and the dissipated power at step n, outside the step loop:
/// one evaluation is not worth the vector path, and every path gives the same bits.
fn evaluate_forces<const D: usize>(bodies: &Bodies<D>, forces: &Forces<D>, state: &mut State<D>) {
    state.dissipated_power = forces.accumulate::<true>(
        Simd::Baseline,
        bodies,
        &state.position,
        &state.velocity,
        &mut state.force,
    );
}

/// Ends a step: the dissipated work over it is booked and the step counted; returns `tame`.
#[inline]
fn finish<const D: usize, const DISSIPATION: bool>(
    state: &mut State<D>,
    tame: bool,
    work: f64,
) -> bool {
    if DISSIPATION {
        state.dissipated += work;
    }
    state.step += 1;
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

/// Each coordinate of every body's position, velocity, force and inverse mass: the update of
/// every method treats the axes alike, so its loops run over flat arrays of numbers, which the
/// compiler vectorises without regrouping a body's components.
pub(super) fn coordinates<'a, const D: usize>(
    r: &'a mut [Vector<D>],
    v: &'a mut [Vector<D>],
    f: &'a [Vector<D>],
    w: &'a [Vector<D>],
) -> impl Iterator<Item = (&'a mut f64, &'a mut f64, f64, f64)> {
    flat_mut(r)
        .zip(flat_mut(v))
        .zip(flat(f).zip(flat(w)))
        .map(|((r, v), (f, w))| (r, v, f, w))
}

/// The coordinates of `x`, one number after another.
pub(super) fn flat<const D: usize>(x: &[Vector<D>]) -> impl Iterator<Item = f64> + '_ {
    bytemuck::cast_slice::<Vector<D>, f64>(x).iter().copied()
}

/// The coordinates of `x`, to be written.
pub(super) fn flat_mut<const D: usize>(x: &mut [Vector<D>]) -> impl Iterator<Item = &mut f64> {
    bytemuck::cast_slice_mut::<Vector<D>, f64>(x).iter_mut()
}

/// Whether a coordinate is a number of magnitude below [`DIVERGED_BEYOND`] (NaN fails the
/// comparison).
#[inline]
pub(super) fn is_tame(x: f64) -> bool {
    x.abs() < DIVERGED_BEYOND
}

/// x += dx by Kahan's compensated summation: `carry` holds what earlier sums rounded away.
#[inline]
fn compensated_add<const D: usize>(x: &mut Vector<D>, dx: Vector<D>, carry: &mut Vector<D>) {
    let y = dx - *carry;
    let t = *x + y;
    *carry = (t - *x) - y;
    *x = t;
}

/// The largest position or velocity component a state may have: beyond it the energy, a sum of
/// squares, would overflow, and the run has diverged in all but name.
pub const DIVERGED_BEYOND: f64 = 1e150;

impl fmt::Display for Integrator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}

/// A method is written by its contract name in every exported file.
impl serde::Serialize for Integrator {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}
