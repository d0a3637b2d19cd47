//! The methods, side by side: the value that names one, with its options, its contract name, its
//! label and what a step costs and carries — the one place a method is written down — and the
//! dispatch of a step to its family's file: `explicit` (Euler, Euler-Cromer), `verlet`, the two
//! reference methods of fourth order, `runge_kutta` and `yoshida`, and the methods for stiff
//! scenes, `implicit` (backward Euler, the implicit midpoint rule) and `xpbd`.
//!
//! Every step starts from a state whose forces F_n = F(r_n, v_n) are already known (they were
//! evaluated at the end of the previous step), so the three cost one force evaluation per step.

mod explicit;
mod implicit;
mod runge_kutta;
mod verlet;
mod xpbd;
mod yoshida;

use std::fmt;

use implicit::Rule;
pub use implicit::{NEWTON_LIMIT, NEWTON_TOLERANCE, Workspace};
pub(crate) use runge_kutta::Stages;
use verlet::velocity as verlet_velocity;
pub use verlet::{VelocityPrediction, Verlet, VerletStart};
pub use xpbd::DEFAULT_SUBSTEPS;

use super::{Bodies, Forces, Power, Simd, State, Vector, Work};

/// A method for m·r̈ = F(r, ṙ): an integrator with its options, one value per pane, lane and
/// report row, with one contract name. Write a = F/m for the acceleration at step n; each
/// family's file has the formulas beside the code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Integrator {
    /// Explicit Euler: r advances with the old velocity. First order; its energy grows.
    Euler,
    /// Euler-Cromer (semi-implicit Euler): r advances with the new velocity. First order, but
    /// symplectic: its energy error stays bounded while ω·dt < 2.
    EulerCromer,
    /// Störmer-Verlet, r_{n+1} = 2r_n − r_{n−1} + a_n·dt²: second order and symplectic.
    Verlet(Verlet),
    /// Classical Runge-Kutta of fourth order on (r, v)' = (v, a). Four force evaluations per
    /// step; not symplectic: on an oscillator its energy falls by (ω·dt)⁶/72 every step. Stays
    /// fourth order with damping.
    RungeKutta4,
    /// Yoshida's symplectic fourth-order composition of three Verlet substeps. Three force
    /// evaluations per step; its energy error stays bounded. Second order with damping.
    Yoshida4,
    /// Backward (implicit) Euler, one linearised Newton step with a sparse linear solve (Baraff and
    /// Witkin's cloth step): first order, stable at every dt on springs, and it damps every mode.
    ImplicitEuler,
    /// The implicit midpoint rule, Newton iterations to a tolerance: second order, symplectic,
    /// stable at every dt on linear springs, whose energy it keeps.
    ImplicitMidpoint,
    /// XPBD: springs as compliant constraints, `substeps` substeps of one projection each.
    Xpbd { substeps: u32 },
}

/// A per-body array of the state that one step reads and that is not recomputed from the others
/// (see [`Integrator::carries`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Carried {
    /// r_n.
    Position,
    /// v_n.
    Velocity,
    /// Verlet's u_{n−1/2}.
    HalfStepVelocity,
    /// F_n.
    Force,
    /// F_{n−1}, for Verlet's two-point prediction.
    PreviousForce,
}

impl Integrator {
    /// Verlet with the Taylor start, plain sums and the one-point prediction.
    pub const VERLET: Self = Self::Verlet(Verlet {
        start: VerletStart::Taylor,
        compensated: false,
        prediction: VelocityPrediction::OnePoint,
    });

    /// The methods every lesson is shown with, in the order they are shown everywhere (`all` on
    /// the command line and in a lesson's `[[expect]]`).
    pub const THREE: [Self; 3] = [Self::Euler, Self::EulerCromer, Self::VERLET];

    /// XPBD with [`DEFAULT_SUBSTEPS`] substeps.
    pub const XPBD: Self = Self::Xpbd {
        substeps: DEFAULT_SUBSTEPS,
    };

    /// The explicit methods: the three, then the two fourth-order references the app shows on
    /// request (`4`, `5`) and the report measures beside them.
    pub const EXPLICIT: [Self; 5] = [
        Self::Euler,
        Self::EulerCromer,
        Self::VERLET,
        Self::RungeKutta4,
        Self::Yoshida4,
    ];

    /// The methods for stiff scenes: backward Euler, the implicit midpoint rule and XPBD.
    pub const STIFF: [Self; 3] = [Self::ImplicitEuler, Self::ImplicitMidpoint, Self::XPBD];

    /// Every method ruch has: the explicit ones, then the stiff ones. Their names are the names
    /// the command line and lesson files take.
    pub const EVERY: [Self; 8] = [
        Self::Euler,
        Self::EulerCromer,
        Self::VERLET,
        Self::RungeKutta4,
        Self::Yoshida4,
        Self::ImplicitEuler,
        Self::ImplicitMidpoint,
        Self::XPBD,
    ];

    /// The word for [`THREE`](Self::THREE) on the command line and in a lesson's `[[expect]]`.
    pub const THREE_NAME: &str = "all";

    /// [`THREE`](Self::THREE), Verlet started by `start`.
    pub fn all(start: VerletStart) -> [Integrator; 3] {
        Self::THREE.map(|method| method.starting(start))
    }

    /// The method of [`EVERY`](Self::EVERY) a contract name names: `euler`, `euler-cromer`,
    /// `verlet`, `rk4`, `yoshida4`, `implicit-euler`, `implicit-midpoint` or `xpbd`. (Verlet's
    /// variants and XPBD's substeps are named in what is written, and chosen by options, not by
    /// name.)
    pub fn from_name(name: &str) -> Option<Self> {
        Self::EVERY.into_iter().find(|method| method.name() == name)
    }

    /// The force evaluations of one step of each of `methods` together: a step's work per body
    /// for the lanes of a run.
    pub fn force_evaluations_of(methods: impl IntoIterator<Item = Self>) -> u64 {
        methods
            .into_iter()
            .map(|m| u64::from(m.force_evaluations()))
            .sum()
    }

    /// Force evaluations per step: the machine-independent cost of a step, which the budgets
    /// count with. The implicit midpoint rule's iterations vary: 3 allows two Newton iterations
    /// and the step's end (a linear scene takes one iteration, a stiff swinging one more); the
    /// report counts what each step did (see [`Integrator::work`]). XPBD's are its substeps'
    /// forces besides the springs and the step's end.
    pub fn force_evaluations(self) -> u32 {
        match self {
            Self::Euler | Self::EulerCromer | Self::Verlet(_) | Self::ImplicitEuler => 1,
            Self::RungeKutta4 => 4,
            Self::Yoshida4 | Self::ImplicitMidpoint => 3,
            Self::Xpbd { substeps } => substeps.saturating_add(1),
        }
    }

    /// What the steps of `state` have cost: counted by the steps where the cost varies (the
    /// implicit methods, XPBD), the steps times [`Integrator::force_evaluations`] elsewhere, so
    /// that the step loop of the explicit methods counts nothing.
    pub fn work<const D: usize>(self, state: &State<D>) -> Work {
        match self {
            Self::ImplicitEuler | Self::ImplicitMidpoint | Self::Xpbd { .. } => state.work,
            fixed => Work {
                force_evaluations: state.step * u64::from(fixed.force_evaluations()),
                ..Work::default()
            },
        }
    }

    /// Whether the method is meant to be stable at every dt on springs (the implicit methods and
    /// XPBD, whose springs are constraints): their stability is asked at a few dts, not searched
    /// for (see `stability::Analysis::limit`).
    pub fn is_unconditionally_stable(self) -> bool {
        Integrator::STIFF.contains(&self)
    }

    /// What one step reads and does not recompute from the rest: r and v for Euler, Euler-Cromer
    /// and RK4 (their forces are F(r, v)); r, v and F for Yoshida's method and r, u_{n−1/2} and
    /// F_n for Verlet (F saw a predicted velocity, not v), and F_{n−1} for Verlet's two-point
    /// prediction.
    pub fn carries(self) -> &'static [Carried] {
        use Carried::*;
        match self {
            Self::Euler
            | Self::EulerCromer
            | Self::RungeKutta4
            | Self::ImplicitEuler
            | Self::ImplicitMidpoint
            | Self::Xpbd { .. } => &[Position, Velocity],
            // The forces of the last substep saw a predicted velocity, as Verlet's do.
            Self::Yoshida4 => &[Position, Velocity, Force],
            Self::Verlet(Verlet {
                prediction: VelocityPrediction::TwoPoint,
                ..
            }) => &[Position, HalfStepVelocity, Force, PreviousForce],
            Self::Verlet(_) => &[Position, HalfStepVelocity, Force],
        }
    }

    /// The same method with Verlet started by `start`; the one-step methods need no start.
    pub fn starting(self, start: VerletStart) -> Self {
        match self {
            Self::Verlet(options) => Self::Verlet(Verlet { start, ..options }),
            other => other,
        }
    }

    /// The same method with XPBD taking `substeps` substeps a step; the other methods have none
    /// and stay as they are.
    pub fn with_substeps(self, substeps: u32) -> Self {
        match self {
            Self::Xpbd { .. } => Self::Xpbd { substeps },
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
            Self::ImplicitEuler => "implicit-euler",
            Self::ImplicitMidpoint => "implicit-midpoint",
            Self::Xpbd { .. } => "xpbd",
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
            Self::ImplicitEuler => "Implicit Euler",
            Self::ImplicitMidpoint => "Implicit midpoint",
            Self::Xpbd { .. } => "XPBD",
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
        state.evaluate_forces(bodies, forces, 0.0);
        match self {
            Self::RungeKutta4 => state.stages = Stages::new(state.position.len()),
            Self::Yoshida4 => state.half_step_velocity = state.velocity.clone(),
            Self::Verlet(options) => verlet::start(options, bodies, &mut state, dt),
            Self::ImplicitEuler | Self::ImplicitMidpoint => {
                state.implicit = Some(Box::new(Workspace::new(bodies, forces, &state.position)));
            }
            Self::Xpbd { .. } => state.previous_position = state.position.clone(),
            Self::Euler | Self::EulerCromer => {}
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
        state.evaluate_forces(bodies, forces, state.step as f64 * dt);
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
    /// new positions and velocities are all tame (finite and below [`DIVERGED_BEYOND`]). With
    /// `DISSIPATION = false` the work of the dissipative forces is not tracked (see
    /// [`Forces::accumulate`]). Always inlined, as every family's step is, so that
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
        // t_n, as step·dt (the run's clock, `Run::time`), so that it never accumulates roundoff.
        let t = state.step as f64 * dt;
        // Checked in the same loops, as an AND that vectorises, instead of in a pass of its own.
        let mut finite = match self {
            Self::ImplicitEuler | Self::ImplicitMidpoint => {
                let rule = match self {
                    Self::ImplicitEuler => Rule::BackwardEuler,
                    _ => Rule::Midpoint,
                };
                let (tame, work) =
                    implicit::step::<D, DISSIPATION>(simd, bodies, forces, state, (t, dt), rule);
                return finish::<D, DISSIPATION>(state, tame, work);
            }
            Self::Xpbd { substeps } => xpbd::step(simd, bodies, forces, state, (t, dt), substeps),
            Self::RungeKutta4 => {
                let (tame, work) =
                    runge_kutta::step::<D, DISSIPATION>(simd, bodies, forces, state, t, dt);
                return finish::<D, DISSIPATION>(state, tame, work);
            }
            Self::Yoshida4 => {
                let (tame, work) =
                    yoshida::step::<D, DISSIPATION>(simd, bodies, forces, state, t, dt);
                return finish::<D, DISSIPATION>(state, tame, work);
            }
            Self::Euler => explicit::step::<D, false>(bodies, state, dt), // r moves with v_n
            Self::EulerCromer => explicit::step::<D, true>(bodies, state, dt), // with v_{n+1}
            Self::Verlet(options) => verlet::advance(options, bodies, state, dt),
        };
        let next = (state.step + 1) as f64 * dt;
        let dissipated = evaluate::<D, DISSIPATION>(
            simd,
            bodies,
            forces,
            next,
            Slices {
                position: &mut state.position,
                velocity: &mut state.velocity,
                half_step: &mut state.half_step_velocity,
                force: &mut state.force,
            },
        );
        if let Self::Verlet(_) = self {
            let w = &bodies.inverse_mass_per_axis;
            finite &= verlet_velocity(
                &mut state.velocity,
                &state.force,
                w,
                &state.half_step_velocity,
                dt,
            );
        }
        let power = power_at::<D, DISSIPATION>(forces, next, dissipated, state);
        // The trapezoidal rule on the power, second order like the methods themselves.
        let work = (state.power + power) * (dt / 2.0);
        if DISSIPATION {
            state.power = power;
        }
        finish::<D, DISSIPATION>(state, finite, work)
    }
}

/// The arrays of a state that a force evaluation reads and writes (`half_step` empty for the
/// methods that carry none).
pub(super) struct Slices<'a, const D: usize> {
    pub position: &'a mut [Vector<D>],
    pub velocity: &'a mut [Vector<D>],
    pub half_step: &'a mut [Vector<D>],
    pub force: &'a mut [Vector<D>],
}

impl<'a, const D: usize> Slices<'a, D> {
    /// The arrays of a method that carries no half-step velocity.
    #[inline(always)]
    pub fn of(
        position: &'a mut [Vector<D>],
        velocity: &'a mut [Vector<D>],
        force: &'a mut [Vector<D>],
    ) -> Self {
        Self {
            position,
            velocity,
            half_step: &mut [],
            force,
        }
    }
}

/// F(r, v, t) into the forces at time `t`, the shaken anchors first moved to their places there:
/// the one way every family evaluates the forces in a step; returns the dissipated power.
#[inline(always)]
pub(super) fn evaluate<const D: usize, const DISSIPATION: bool>(
    simd: Simd,
    bodies: &Bodies<D>,
    forces: &Forces<D>,
    t: f64,
    state: Slices<'_, D>,
) -> f64 {
    let Slices {
        position,
        velocity,
        half_step,
        force,
    } = state;
    forces.place(t, position, velocity, half_step);
    forces.accumulate::<DISSIPATION>(simd, bodies, position, velocity, t, force)
}

/// The power at time `t`: `dissipated`, from the force evaluation, and the forces of time's for
/// the velocities now final (0 for both without `DISSIPATION`).
#[inline(always)]
pub(super) fn power_at<const D: usize, const DISSIPATION: bool>(
    forces: &Forces<D>,
    t: f64,
    dissipated: f64,
    state: &State<D>,
) -> Power {
    power_of::<D, DISSIPATION>(forces, t, dissipated, &state.velocity, &state.force)
}

/// [`power_at`] from the arrays themselves.
#[inline(always)]
pub(super) fn power_of<const D: usize, const DISSIPATION: bool>(
    forces: &Forces<D>,
    t: f64,
    dissipated: f64,
    velocity: &[Vector<D>],
    force: &[Vector<D>],
) -> Power {
    if !DISSIPATION {
        return Power::default();
    }
    Power {
        dissipated,
        driven: forces.driven_power(t, velocity, force),
    }
}

/// Ends a step: the work of the dissipative forces and of the forces of time over it is booked
/// and the step counted; returns `tame`.
#[inline]
fn finish<const D: usize, const DISSIPATION: bool>(
    state: &mut State<D>,
    tame: bool,
    work: Power,
) -> bool {
    if DISSIPATION {
        state.dissipated += work.dissipated;
        state.driven += work.driven;
    }
    state.step += 1;
    tame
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

/// The largest position or velocity component a state may have: beyond it the energy, a sum of
/// squares, would overflow, and the run has diverged in all but name.
pub const DIVERGED_BEYOND: f64 = 1e150;

/// The label, with XPBD's substeps: "XPBD (20 substeps)".
impl fmt::Display for Integrator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Xpbd { substeps } => write!(f, "{} ({substeps} substeps)", self.label()),
            _ => f.write_str(self.label()),
        }
    }
}

/// A method is written by its contract name in every exported file.
impl serde::Serialize for Integrator {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_names_its_method_and_no_other() {
        for method in Integrator::EVERY {
            assert_eq!(Integrator::from_name(method.name()), Some(method));
        }
        for start in VerletStart::ALL {
            assert_eq!(VerletStart::from_name(start.name()), Some(start));
        }
        assert_eq!(Integrator::from_name("verlet-compensated"), None);
        assert_eq!(Integrator::all(VerletStart::Taylor), Integrator::THREE);
        assert_eq!(VerletStart::ALL[0], VerletStart::default());
    }
}
