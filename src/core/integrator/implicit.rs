//! The implicit methods: backward Euler and the implicit midpoint rule, each a Newton iteration
//! on the velocity change Δv = v_{n+1} − v_n with the sparse system of
//! [`LinearSystem`](crate::core::linear_system::LinearSystem).
//!
//! Both solve M·Δv = dt·F(r*, v*, t*) at a point on the step's path:
//! - backward Euler: r* = r_{n+1} = r_n + dt·(v_n + Δv), v* = v_{n+1}, t* = t_{n+1}; first order,
//!   and its step damps every mode: on an oscillator |λ| = 1/√(1 + (ω·dt)²).
//! - implicit midpoint: r* = (r_n + r_{n+1})/2 = r_n + dt/2·(v_n + Δv/2), v* = v_n + Δv/2,
//!   t* = t_n + dt/2, then r_{n+1} = r_n + dt·v*; second order and symplectic, |λ| = 1 on linear
//!   springs at every dt.
//!
//! With r* = r_n + dt·(a·v_n + b·Δv) and v* = v_n + c·Δv, the derivative of the residual
//! M·Δv − dt·F(r*, v*) is A = M + dt·c·C + dt²·b·K (K, C: −∂F/∂r, −∂F/∂v), (a, b, c) = (1, 1, 1)
//! for backward Euler and (1/2, 1/4, 1/2) for the midpoint. The first iteration is linearised
//! about the step's start, whose forces F_n are known: A·Δv = dt·(F_n − K·(a·dt·v_n)), which for
//! backward Euler is Baraff and Witkin's one step, the method as cloth simulators run it. Later
//! iterations evaluate the forces at their point: A·δ = dt·F(r*, v*) − M·Δv.

use super::{Slices, evaluate, is_tame, power_of};
use crate::core::forces::Part;
use crate::core::linear_system::LinearSystem;
use crate::core::{Bodies, Forces, Power, Simd, State, Vector, Work};

/// How far the Newton iteration of the midpoint rule goes: until an update changes no velocity by
/// more than this fraction of the step's velocity scale, the largest of |v_n|, |Δv| and |r_n|/dt
/// (below the last, the update would move no position by more than 10⁻¹² of its magnitude, which
/// roundoff in the forces may never get under).
pub const NEWTON_TOLERANCE: f64 = 1e-12;

/// The iterations after which the midpoint rule gives up on a step: the run stops there, as one
/// that overflows does.
pub const NEWTON_LIMIT: u32 = 50;

/// The derivatives a step's matrix is built from: the whole where the matrix is positive definite
/// (Newton's iteration then converges quadratically), else the part that pulls back (always
/// definite; the iteration converges more slowly, to the same step).
const PARTS: [Part; 2] = [Part::Whole, Part::Pulling];

/// The rule: which point of the step the forces are taken at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Rule {
    /// Backward Euler, one linearised Newton step (Baraff–Witkin).
    BackwardEuler,
    /// The implicit midpoint rule, iterated to [`NEWTON_TOLERANCE`].
    Midpoint,
}

impl Rule {
    /// (a, b, c) of the point r* = r_n + dt·(a·v_n + b·Δv), v* = v_n + c·Δv, and t* − t_n in steps.
    fn point(self) -> (f64, f64, f64, f64) {
        match self {
            Self::BackwardEuler => (1.0, 1.0, 1.0, 1.0),
            Self::Midpoint => (0.5, 0.25, 0.5, 0.5),
        }
    }
}

/// What an implicit step works in, allocated once at the start.
#[derive(Clone, Debug)]
pub struct Workspace<const D: usize> {
    system: LinearSystem<D>,
    /// Δv, body by body (zero for fixed bodies).
    change: Vec<Vector<D>>,
    /// r*, v* and F(r*, v*, t*) of the latest iteration; first the force change −K·(a·dt·v_n).
    position: Vec<Vector<D>>,
    velocity: Vec<Vector<D>>,
    force: Vec<Vector<D>>,
}

impl<const D: usize> Workspace<D> {
    pub fn new(bodies: &Bodies<D>, forces: &Forces<D>, position: &[Vector<D>]) -> Self {
        let zeros = vec![Vector::zeros(); position.len()];
        Self {
            system: LinearSystem::new(bodies, forces, position),
            change: zeros.clone(),
            position: zeros.clone(),
            velocity: zeros.clone(),
            force: zeros,
        }
    }
}

/// Advances `state` from t_n = `t` by one step of `rule` and leaves F(r_{n+1}, v_{n+1}, t_{n+1}) in
/// its forces; returns whether the step converged to a tame state and the work of the dissipative
/// forces and the forces of time over it: for the midpoint rule, dt times their power at the
/// midpoint (its own quadrature, with which a damped linear oscillator's ledger closes exactly),
/// for backward Euler the trapezoidal rule.
pub(super) fn step<const D: usize, const DISSIPATION: bool>(
    simd: Simd,
    bodies: &Bodies<D>,
    forces: &Forces<D>,
    state: &mut State<D>,
    (t, dt): (f64, f64),
    rule: Rule,
) -> (bool, Power) {
    let (a, b, c, at) = rule.point();
    let State {
        position: r,
        velocity: v,
        force: f,
        implicit,
        work,
        ..
    } = state;
    let space = implicit
        .as_deref_mut()
        .expect("an implicit method's workspace");
    let Workspace {
        system,
        change,
        position,
        velocity,
        force,
    } = space;

    // The first iteration, linearised about the start: A·Δv = dt·(F_n − K·(a·dt·v_n)).
    let coefficients = (dt * c, dt * dt * b);
    for (x, v) in velocity.iter_mut().zip(v.iter()) {
        *x = v * (a * dt);
    }
    let start = Some((&velocity[..], &f[..]));
    let mut tame = update(
        system,
        (bodies, forces),
        r,
        coefficients,
        start,
        force,
        change,
        dt,
        work,
    )
    .is_some();

    let mut midpoint = Power::default();
    if rule == Rule::Midpoint && tame {
        let speed = v.iter().map(|v| v.amax()).fold(0.0, f64::max);
        let reach = r.iter().map(|r| r.amax()).fold(0.0, f64::max) / dt;
        let speed = speed.max(reach);
        for iteration in 1.. {
            for (((x, y), (r, v)), dv) in position
                .iter_mut()
                .zip(velocity.iter_mut())
                .zip(r.iter().zip(v.iter()))
                .zip(change.iter())
            {
                *x = r + (v * a + dv * b) * dt;
                *y = v + dv * c;
            }
            let dissipated = evaluate::<D, DISSIPATION>(
                simd,
                bodies,
                forces,
                t + at * dt,
                Slices::of(position, velocity, force),
            );
            midpoint = power_of::<D, DISSIPATION>(forces, t + at * dt, dissipated, velocity, force);
            work.force_evaluations += 1;
            let scene = (bodies, forces);
            let update = update(
                system,
                scene,
                position,
                coefficients,
                None,
                force,
                change,
                dt,
                work,
            );
            let scale = change.iter().map(|v| v.amax()).fold(speed, f64::max);
            match update {
                Some(update) if update <= NEWTON_TOLERANCE * scale => break,
                Some(update) if iteration < NEWTON_LIMIT && is_tame(update) => {}
                _ => {
                    tame = false;
                    break;
                }
            }
        }
    }

    for ((r, v), dv) in r.iter_mut().zip(v.iter_mut()).zip(change.iter()) {
        *r += (*v + dv * c) * dt;
        *v += dv;
        tame &= r.iter().chain(v.iter()).all(|&x| is_tame(x));
    }
    let next = t + dt;
    let dissipated = evaluate::<D, DISSIPATION>(simd, bodies, forces, next, Slices::of(r, v, f));
    work.force_evaluations += 1;
    let power = power_of::<D, DISSIPATION>(forces, next, dissipated, v, f);
    let booked = match rule {
        Rule::Midpoint => midpoint * dt,
        Rule::BackwardEuler => (state.power + power) * (dt / 2.0),
    };
    if DISSIPATION {
        state.power = power;
    }
    (tame, booked)
}

/// One Newton update: A assembled at `position` and solved, from the whole derivative where A is
/// positive definite, else from its pulling part ([`PARTS`]). `start` = (x, F_n) for the first
/// iteration, linearised about the step's start: its forces are F_n − K·x, with the K of the same
/// part; without it, the forces `force` were evaluated at `position`. Returns the largest
/// coordinate of the update, `None` if neither A could be factorised.
#[allow(clippy::too_many_arguments)] // the arrays of one iteration, borrowed apart
fn update<const D: usize>(
    system: &mut LinearSystem<D>,
    (bodies, forces): (&Bodies<D>, &Forces<D>),
    position: &[Vector<D>],
    coefficients: (f64, f64),
    start: Option<(&[Vector<D>], &[Vector<D>])>,
    force: &mut [Vector<D>],
    change: &mut [Vector<D>],
    dt: f64,
    work: &mut Work,
) -> Option<f64> {
    for part in PARTS {
        let linearised = start.map(|(x, at_start)| {
            force.copy_from_slice(at_start);
            (x, &mut *force)
        });
        system.assemble(bodies, forces, position, coefficients, part, linearised);
        work.assemblies += 1;
        let update = solve(system, bodies, force, change, dt, start.is_none());
        if update.is_some() {
            work.solves += 1;
            return update;
        }
    }
    None
}

/// Solves for Δv (`iterate` false: A·Δv = dt·F with F the linearised forces) or for the update of
/// Δv (`iterate`: A·δ = dt·F − M·Δv, then Δv += δ) and returns the largest coordinate written;
/// `None` if A could not be factorised (a NaN in it).
fn solve<const D: usize>(
    system: &mut LinearSystem<D>,
    bodies: &Bodies<D>,
    force: &[Vector<D>],
    change: &mut [Vector<D>],
    dt: f64,
    iterate: bool,
) -> Option<f64> {
    let mass = bodies.mass();
    for (body, f) in force.iter().enumerate() {
        if let Some(k) = system.coordinate(body) {
            for p in 0..D {
                let inertia = if iterate {
                    mass[body] * change[body][p]
                } else {
                    0.0
                };
                system.rhs[k + p] = dt * f[p] - inertia;
            }
        }
    }
    if !system.solve() {
        return None;
    }
    let mut largest = 0.0_f64;
    for (body, dv) in change.iter_mut().enumerate() {
        if let Some(k) = system.coordinate(body) {
            for p in 0..D {
                let x = system.rhs[k + p];
                dv[p] = if iterate { dv[p] + x } else { x };
                if x.abs() > largest || x.is_nan() {
                    largest = x.abs(); // a NaN too, which f64::max would drop
                }
            }
        }
    }
    Some(largest)
}
