//! Linear stability from the step itself: the scene's static equilibrium, the Jacobian of an
//! integrator's own one-step map about it (by finite differences of [`Integrator::step`]), and
//! the largest dt at which that map's spectral radius is at most 1.
//!
//! Nothing here knows a closed form: the oscillator's ω·dt = 2, Euler's 2ζ/ω and the chain's
//! 2/ω_max come out of the eigenvalues (the tests check them to 10⁻⁶).

use std::sync::OnceLock;
use std::sync::atomic::{AtomicU8, Ordering};

use nalgebra::{DMatrix, DVector};

use crate::core::{Integrator, Simd, State, Vector, VelocityPrediction, Verlet};
use crate::scene::Scene;

/// The most degrees of freedom (movable bodies × dimension) a dense eigenproblem is built for:
/// Verlet's map then has 3 × 1500 rows, and some forty eigendecompositions of it take minutes.
pub const MAX_DEGREES_OF_FREEDOM: usize = 1500;

/// How far above 1 a spectral radius may be and still count as 1: roundoff in the finite
/// differences. Undamped symplectic maps have |λ| = 1 exactly below their limit.
const ROUNDOFF_RADIUS: f64 = 1e-9;

/// A singular value of the stiffness (or of the damping on the stiffness' null space) below this
/// share of the largest is roundoff: its direction is free. Finite-difference noise in the
/// stiffness is about 10⁻¹¹ of it; a real mode this soft would have ω below 3·10⁻⁵ ω_max.
const FREE_SINGULAR_VALUE: f64 = 1e-9;

/// What linear theory says about one integrator on one scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Theory {
    /// The spectral radius of the step is at most 1 for every dt up to `max_dt` (to 10⁻⁹ relative).
    Stable { max_dt: f64 },
    /// The linearised step grows at every dt > 0: some mode is undamped (explicit Euler).
    Never,
    /// No static equilibrium to linearise about: free fall, a free body, a scene that never rests.
    NoEquilibrium,
    /// Too many degrees of freedom for a dense eigenproblem.
    TooLarge { degrees_of_freedom: usize },
}

impl Theory {
    /// The largest stable dt as a number: 0 for [`Theory::Never`], `None` where there is no theory.
    pub fn dt(self) -> Option<f64> {
        match self {
            Self::Stable { max_dt } => Some(max_dt),
            Self::Never => Some(0.0),
            Self::NoEquilibrium | Self::TooLarge { .. } => None,
        }
    }

    /// Why there is no number, or what the number means, in words.
    pub fn explain(self) -> String {
        match self {
            Self::Stable { .. } => "spectral radius of the linearised step ≤ 1".into(),
            Self::Never => "never stable: the linearised step grows at every dt".into(),
            Self::NoEquilibrium => "no static equilibrium to linearise about".into(),
            Self::TooLarge { degrees_of_freedom } => format!(
                "{degrees_of_freedom} degrees of freedom; linear theory is computed for at most \
                 {MAX_DEGREES_OF_FREEDOM}"
            ),
        }
    }
}

/// The scene's static equilibrium: the coordinates of the movable bodies.
#[derive(Clone, Debug)]
pub struct Equilibrium<const D: usize> {
    pub position: Vec<Vector<D>>,
    /// (body, axis) of every degree of freedom.
    coordinates: Vec<(usize, usize)>,
    /// The free directions (see [`Equilibrium::free_directions`]), found on first use: only linear
    /// theory needs them, and only for scenes small enough for it.
    free: OnceLock<DMatrix<f64>>,
}

impl<const D: usize> Equilibrium<D> {
    /// Where the forces at rest vanish, found from the initial positions by Levenberg–Marquardt
    /// steps on the potential energy (so it descends to a resting state, not a balanced
    /// inverted one). `None` when the scene has no springs (free fall, a free body) or the search
    /// does not settle.
    pub fn of(scene: &Scene<D>) -> Option<Self> {
        let springs = scene.forces.springs();
        if springs.is_empty() {
            return None;
        }
        let coordinates: Vec<(usize, usize)> = (0..scene.len())
            .filter(|&b| !scene.bodies.is_fixed(b))
            .flat_map(|b| (0..D).map(move |k| (b, k)))
            .collect();
        let weight = (0..scene.len())
            .map(|b| scene.bodies.mass()[b] * gravity(scene))
            .fold(0.0, f64::max);
        let tension = springs
            .iter()
            .map(|s| s.law.stiffness * s.law.rest_length.max(scene.size()))
            .fold(0.0, f64::max);
        let tolerance = 1e-11 * (weight + tension).max(f64::MIN_POSITIVE);
        let mut equilibrium = Self {
            position: scene.position.clone(),
            coordinates,
            free: OnceLock::new(),
        };
        let mut damping = 1e-3;
        for _ in 0..500 {
            let force = equilibrium.rest_force(scene, &equilibrium.position);
            if force.amax() <= tolerance {
                return Some(equilibrium);
            }
            let stiffness = equilibrium.stiffness(scene);
            let scale = stiffness.diagonal().amax().max(f64::MIN_POSITIVE);
            let shifted =
                &stiffness + DMatrix::identity(force.len(), force.len()) * (damping * scale);
            let Some(step) = shifted.lu().solve(&force) else {
                damping *= 10.0;
                continue;
            };
            let trial = equilibrium.moved(&step);
            let before = scene.forces.potential(&scene.bodies, &equilibrium.position);
            let after = scene.forces.potential(&scene.bodies, &trial);
            let trial_force = equilibrium.rest_force(scene, &trial).amax();
            if after < before || (after <= before && trial_force < force.amax()) {
                equilibrium.position = trial;
                damping = (damping / 10.0).max(1e-12);
            } else {
                damping *= 10.0;
                if damping > 1e12 {
                    return None;
                }
            }
        }
        None
    }

    pub fn degrees_of_freedom(&self) -> usize {
        self.coordinates.len()
    }

    /// The force at rest (v = 0) at `position`, on the degrees of freedom.
    fn rest_force(&self, scene: &Scene<D>, position: &[Vector<D>]) -> DVector<f64> {
        let rest = vec![Vector::<D>::zeros(); scene.len()];
        self.force(scene, position, &rest)
    }

    /// F(r, v) on the degrees of freedom.
    fn force(
        &self,
        scene: &Scene<D>,
        position: &[Vector<D>],
        velocity: &[Vector<D>],
    ) -> DVector<f64> {
        let mut force = vec![Vector::<D>::zeros(); scene.len()];
        scene.forces.accumulate::<false>(
            Simd::Baseline,
            &scene.bodies,
            position,
            velocity,
            &mut force,
        );
        DVector::from_iterator(
            self.coordinates.len(),
            self.coordinates.iter().map(|&(b, k)| force[b][k]),
        )
    }

    /// The positions moved by `step` on the degrees of freedom.
    fn moved(&self, step: &DVector<f64>) -> Vec<Vector<D>> {
        let mut position = self.position.clone();
        for (&(b, k), dx) in self.coordinates.iter().zip(step.iter()) {
            position[b][k] += dx;
        }
        position
    }

    /// −∂F/∂r at rest, by central differences.
    fn stiffness(&self, scene: &Scene<D>) -> DMatrix<f64> {
        let n = self.coordinates.len();
        let h = 1e-6 * scene.size().max(1.0);
        let mut k = DMatrix::zeros(n, n);
        for j in 0..n {
            let mut shift = DVector::zeros(n);
            shift[j] = h;
            let plus = self.rest_force(scene, &self.moved(&shift));
            let minus = self.rest_force(scene, &self.moved(&-shift));
            k.set_column(j, &((minus - plus) / (2.0 * h)));
        }
        k
    }

    /// −∂F/∂v at the equilibrium, by central differences (exact: the forces are linear in v).
    fn damping(&self, scene: &Scene<D>) -> DMatrix<f64> {
        let n = self.coordinates.len();
        let h = 1e-6 * scene.size().max(1.0);
        let mut c = DMatrix::zeros(n, n);
        for (j, &(b, k)) in self.coordinates.iter().enumerate() {
            let mut velocity = vec![Vector::<D>::zeros(); scene.len()];
            velocity[b][k] = h;
            let plus = self.force(scene, &self.position, &velocity);
            velocity[b][k] = -h;
            let minus = self.force(scene, &self.position, &velocity);
            c.set_column(j, &((minus - plus) / (2.0 * h)));
        }
        c
    }

    /// An orthonormal basis (columns, over the degrees of freedom) of the directions in which the
    /// scene moves freely about the equilibrium: neither a displacement nor a velocity along them
    /// changes the force (the jelly cube turning about the vertical through its hook). Along each,
    /// every method's step is the shear (r, v) → (r + v·dt, v), a double eigenvalue 1 that
    /// roundoff splits into 1 ± √ε ≈ 1 ± 10⁻⁸: a tolerance on the radius cannot tell that from a
    /// slow instability, so the radius is taken without them (see [`Equilibrium::without_free`]).
    fn free_directions(&self, scene: &Scene<D>) -> &DMatrix<f64> {
        self.free.get_or_init(|| {
            let stiffness = self.stiffness(scene);
            let unstiff = null_space(&stiffness, largest_singular_value(&stiffness));
            if unstiff.ncols() == 0 {
                return unstiff;
            }
            let damping = self.damping(scene);
            let scale = damping.amax();
            &unstiff * null_space(&(damping * &unstiff), scale)
        })
    }

    /// `matrix`, a map of the quantities the step of `integrator` carries (or of their rates),
    /// with the free directions' positions and velocities sent to 0: in a basis of those
    /// directions and their complement its eigenvalues are 2f zeros and the map on the rest.
    fn without_free(
        &self,
        scene: &Scene<D>,
        integrator: Integrator,
        matrix: DMatrix<f64>,
    ) -> DMatrix<f64> {
        let free = self.free_directions(scene);
        let (n, f) = (self.degrees_of_freedom(), free.ncols());
        if f == 0 {
            return matrix;
        }
        // The carried quantities are stacked field by field; positions and velocities of the free
        // directions share their scale within a field, so the directions are the same there.
        let fields = Field::carried_by(integrator);
        let blocks = fields.iter().enumerate().filter(|(_, field)| {
            matches!(
                field,
                Field::Position | Field::Velocity | Field::HalfStepVelocity
            )
        });
        let mut basis = DMatrix::zeros(matrix.nrows(), 2 * f);
        for (column, (block, _)) in blocks.enumerate() {
            basis
                .view_mut((block * n, column * f), (n, f))
                .copy_from(free);
        }
        let projected = &matrix * &basis;
        matrix - projected * basis.transpose()
    }

    /// The Jacobian of one step of `integrator` at `dt` about the equilibrium at rest, over the
    /// quantities the step carries from one step to the next (see [`Field::carried_by`]): the
    /// matrix of the method's own one-step map.
    pub fn step_jacobian(&self, scene: &Scene<D>, integrator: Integrator, dt: f64) -> DMatrix<f64> {
        // Compensated sums are the same map up to roundoff, and roundoff is what they track.
        let integrator = match integrator {
            Integrator::Verlet(options) => Integrator::Verlet(Verlet {
                compensated: false,
                ..options
            }),
            other => other,
        };
        let rest = vec![Vector::<D>::zeros(); scene.len()];
        let base = integrator.start(
            &scene.bodies,
            &scene.forces,
            self.position.clone(),
            rest,
            dt,
        );
        // Perturbations that move a position by about h in one step, whatever the quantity.
        let h = 1e-4 * scene.size().max(1.0);
        let carried: Vec<(Field, usize, usize, f64)> = Field::carried_by(integrator)
            .iter()
            .flat_map(|&field| {
                self.coordinates.iter().map(move |&(b, k)| {
                    let scale = match field {
                        Field::Position => h,
                        Field::Velocity | Field::HalfStepVelocity => h / dt,
                        Field::Force | Field::PreviousForce => {
                            h * scene.bodies.mass()[b] / (dt * dt)
                        }
                    };
                    (field, b, k, scale)
                })
            })
            .collect();
        let n = carried.len();
        let after = |shift: usize, by: f64| -> DVector<f64> {
            let mut state = base.clone();
            let (field, b, k, scale) = carried[shift];
            field.of_mut(&mut state)[b][k] += by * scale;
            if Field::carried_by(integrator) == [Field::Position, Field::Velocity] {
                // The forces of a method that carries only r and v are F(r, v) of its state.
                let State {
                    position,
                    velocity,
                    force,
                    ..
                } = &mut state;
                scene.forces.accumulate::<false>(
                    Simd::Baseline,
                    &scene.bodies,
                    position,
                    velocity,
                    force,
                );
            }
            integrator.step::<D, false>(
                Simd::Baseline,
                &scene.bodies,
                &scene.forces,
                &mut state,
                dt,
            );
            DVector::from_iterator(
                n,
                carried
                    .iter()
                    .map(|&(field, b, k, scale)| field.of(&state)[b][k] / scale),
            )
        };
        // Central differences at h and h/2, extrapolated (Richardson): the error is O(h⁴).
        let mut jacobian = DMatrix::zeros(n, n);
        for j in 0..n {
            let wide = (after(j, 1.0) - after(j, -1.0)) / 2.0;
            let narrow = after(j, 0.5) - after(j, -0.5);
            jacobian.set_column(j, &((narrow * 4.0 - wide) / 3.0));
        }
        jacobian
    }

    /// The spectral radius of one step of `integrator` at `dt`, without the free directions.
    pub fn spectral_radius(&self, scene: &Scene<D>, integrator: Integrator, dt: f64) -> f64 {
        let jacobian = self.step_jacobian(scene, integrator, dt);
        spectral_radius(self.without_free(scene, integrator, jacobian))
    }

    /// Linear theory for `integrator`, searched from the lesson's dt `start`.
    pub fn theory(&self, scene: &Scene<D>, integrator: Integrator, start: f64) -> Theory {
        if self.degrees_of_freedom() > MAX_DEGREES_OF_FREEDOM {
            return Theory::TooLarge {
                degrees_of_freedom: self.degrees_of_freedom(),
            };
        }
        if integrator == Integrator::Euler {
            return self.euler_theory(scene, start);
        }
        let stable = |dt: f64, _: &dyn Fn() -> bool| {
            Some(self.spectral_radius(scene, integrator, dt) <= 1.0 + ROUNDOFF_RADIUS)
        };
        // 10⁻⁹: an eigendecomposition is cheap, and the closed forms are checked to 10⁻⁶.
        match bisect(stable, start, 1e-9) {
            Some(0.0) => Theory::Never,
            Some(max_dt) => Theory::Stable { max_dt },
            None => Theory::NoEquilibrium, // stable at every dt: nothing restores, nothing limits
        }
    }

    /// Explicit Euler's map is exactly I + dt·A (A the linearised equation of motion), so its
    /// eigenvalues are 1 + dt·μ for the eigenvalues μ of A = (J − I)/dt, J its own Jacobian.
    /// |1 + dt·μ| ≤ 1 gives dt ≤ −2·Re μ/|μ|²; an undamped mode (Re μ = 0, up to roundoff) grows at
    /// every dt, however small — which a tolerance on the radius itself could not tell apart
    /// from roundoff, since the growth 1 + (|μ|·dt)²/2 tends to 1.
    fn euler_theory(&self, scene: &Scene<D>, start: f64) -> Theory {
        let jacobian = self.step_jacobian(scene, Integrator::Euler, start);
        let n = jacobian.nrows();
        let motion = (jacobian - DMatrix::identity(n, n)) / start;
        // The free directions' μ = 0 would split into ±√ε/dt, which may have Re μ ≥ 0.
        let motion = self.without_free(scene, Integrator::Euler, motion);
        let Some(mu) = eigenvalues(motion) else {
            return Theory::NoEquilibrium;
        };
        let fastest = mu.iter().map(|m| m.norm()).fold(0.0, f64::max);
        let mut limit = f64::INFINITY;
        for m in mu.iter().filter(|m| m.norm() > 1e-9 * fastest) {
            if m.re >= -ROUNDOFF_RADIUS * m.norm() {
                return Theory::Never;
            }
            limit = limit.min(-2.0 * m.re / m.norm_sqr());
        }
        if limit.is_finite() {
            Theory::Stable { max_dt: limit }
        } else {
            Theory::NoEquilibrium
        }
    }
}

/// The eigenvalues of a square matrix, by the real Schur form; `None` if the QR iteration does
/// not converge (nalgebra's plain `complex_eigenvalues` would loop for ever).
pub fn eigenvalues(matrix: DMatrix<f64>) -> Option<Vec<nalgebra::Complex<f64>>> {
    let n = matrix.nrows();
    nalgebra::linalg::Schur::try_new(matrix, f64::EPSILON, 1000 * n.max(1))
        .map(|schur| schur.complex_eigenvalues().iter().copied().collect())
}

/// The largest singular value of a matrix; its largest entry if the decomposition does not
/// converge (a scale is all it is used for).
fn largest_singular_value(matrix: &DMatrix<f64>) -> f64 {
    svd(matrix, false).map_or(matrix.amax(), |svd| svd.singular_values.max())
}

/// The singular value decomposition, with the right singular vectors if `vectors`; `None` if the
/// iteration does not converge (as for [`eigenvalues`]).
fn svd(
    matrix: &DMatrix<f64>,
    vectors: bool,
) -> Option<nalgebra::linalg::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>> {
    let iterations = 1000 * matrix.nrows().max(matrix.ncols()).max(1);
    nalgebra::linalg::SVD::try_new(matrix.clone(), false, vectors, f64::EPSILON, iterations)
}

/// An orthonormal basis (columns) of the vectors x with |matrix·x| at roundoff level, for a matrix
/// with at least as many rows as columns: the right singular vectors whose singular value is at
/// most [`FREE_SINGULAR_VALUE`] × `scale`; none if the decomposition does not converge.
fn null_space(matrix: &DMatrix<f64>, scale: f64) -> DMatrix<f64> {
    let columns = matrix.ncols();
    let Some((singular_values, Some(v_t))) =
        svd(matrix, true).map(|svd| (svd.singular_values, svd.v_t))
    else {
        return DMatrix::zeros(columns, 0);
    };
    let free: Vec<DVector<f64>> = (0..singular_values.len())
        .filter(|&i| singular_values[i] <= FREE_SINGULAR_VALUE * scale)
        .map(|i| v_t.row(i).transpose())
        .collect();
    if free.is_empty() {
        DMatrix::zeros(columns, 0)
    } else {
        DMatrix::from_columns(&free)
    }
}

/// The largest |λ| of a square matrix; infinite if its eigenvalues cannot be found.
pub fn spectral_radius(matrix: DMatrix<f64>) -> f64 {
    eigenvalues(matrix).map_or(f64::INFINITY, |lambda| {
        lambda.iter().map(|l| l.norm()).fold(0.0, f64::max)
    })
}

/// The largest dt at which `stable` holds, by doubling or halving from `start` to bracket it,
/// then bisection to `relative`; `Some(0)` if unstable down to 2⁻⁴⁰·start, `None` if stable
/// up to 2⁴⁰·start. Shared by the theory and the measured search.
///
/// Each dt asked about is tried beside the dt the search will ask about next if this one is
/// stable: by a core that would otherwise idle, which takes that question up (rayon's work
/// stealing) and drops it as soon as `stable` can tell from its `abandoned` argument that the
/// first answer was "unstable"; on the same core, after the first, only if it is wanted. `stable`
/// may return `None` only after `abandoned()` has returned true, and must give one answer for one
/// dt. Then the answers the search uses, in their order, and so the result, are those of one
/// question at a time; `stable` is also called, ahead, at dts whose answers go unused (at most
/// one per answer used).
pub fn bisect(
    stable: impl Fn(f64, &dyn Fn() -> bool) -> Option<bool> + Sync,
    start: f64,
    relative: f64,
) -> Option<f64> {
    let mut known = None;
    let mut search = Search {
        start,
        relative,
        phase: Phase::Start,
    };
    loop {
        let dt = match search.next() {
            Err(found) => return found,
            Ok(dt) => dt,
        };
        let ahead = search.after(dt, true).next().ok();
        let is_stable = match known.take() {
            Some((at, is_stable)) if at == dt => is_stable,
            _ => {
                // 0 while the question at dt is open, then 1 if stable and 2 if not.
                let answer = AtomicU8::new(0);
                let unwanted = || answer.load(Ordering::Relaxed) == 2;
                let (is_stable, next) = rayon::join(
                    || {
                        let is_stable = stable(dt, &|| false).expect("never abandoned");
                        answer.store(if is_stable { 1 } else { 2 }, Ordering::Relaxed);
                        is_stable
                    },
                    || {
                        let ahead = ahead.filter(|_| !unwanted())?;
                        Some((ahead, stable(ahead, &unwanted)?))
                    },
                );
                if is_stable {
                    known = next;
                }
                is_stable
            }
        };
        search = search.after(dt, is_stable);
    }
}

/// Where a [`bisect`] stands.
#[derive(Clone, Copy)]
struct Search {
    start: f64,
    relative: f64,
    phase: Phase,
}

#[derive(Clone, Copy)]
enum Phase {
    /// Nothing asked yet: `start` comes first.
    Start,
    /// Stable at `lo` and below: doubling.
    Up { lo: f64 },
    /// Unstable at `hi`: halving.
    Down { hi: f64 },
    /// Stable at `lo`, unstable at `hi`: bisecting.
    Between { lo: f64, hi: f64 },
}

impl Search {
    /// The next dt to ask about, or the search's result.
    fn next(&self) -> Result<f64, Option<f64>> {
        let Self {
            start, relative, ..
        } = *self;
        match self.phase {
            Phase::Start => Ok(start),
            Phase::Up { lo } if lo > start * 2f64.powi(40) => Err(None),
            Phase::Up { lo } => Ok(2.0 * lo),
            Phase::Down { hi } if hi < start * 2f64.powi(-40) || hi / 2.0 == 0.0 => Err(Some(0.0)),
            Phase::Down { hi } => Ok(hi / 2.0),
            Phase::Between { lo, hi } => {
                let mid = (lo + hi) / 2.0;
                // Narrow enough unless wider than asked (so a NaN tolerance ends it), or no double
                // left between them once mid is one of them.
                let wide =
                    (hi - lo).partial_cmp(&(relative * hi)) == Some(std::cmp::Ordering::Greater);
                if !wide || mid <= lo || mid >= hi {
                    Err(Some(lo))
                } else {
                    Ok(mid)
                }
            }
        }
    }

    /// The search once `dt` (what [`Search::next`] asked) is known to be `stable` or not.
    fn after(self, dt: f64, stable: bool) -> Self {
        let phase = match (self.phase, stable) {
            (Phase::Start | Phase::Up { .. }, true) => Phase::Up { lo: dt },
            (Phase::Start | Phase::Down { .. }, false) => Phase::Down { hi: dt },
            (Phase::Up { lo }, false) => Phase::Between { lo, hi: dt },
            (Phase::Down { hi }, true) => Phase::Between { lo: dt, hi },
            (Phase::Between { hi, .. }, true) => Phase::Between { lo: dt, hi },
            (Phase::Between { lo, .. }, false) => Phase::Between { lo, hi: dt },
        };
        Self { phase, ..self }
    }
}

/// The size of gravity, 0 without it.
fn gravity<const D: usize>(scene: &Scene<D>) -> f64 {
    scene
        .forces
        .terms()
        .iter()
        .find_map(|t| match t {
            crate::core::ForceTerm::Gravity(g) => Some(g.norm()),
            _ => None,
        })
        .unwrap_or(0.0)
}

/// The per-body vectors a step carries from one step to the next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Field {
    Position,
    Velocity,
    HalfStepVelocity,
    Force,
    PreviousForce,
}

impl Field {
    /// What one step of `integrator` reads and is not recomputed from the rest: r and v for
    /// Euler, Euler-Cromer and RK4 (their forces are F(r, v)); r, v and F for Yoshida's method and
    /// r, u_{n−1/2} and F_n for Verlet (F saw a predicted velocity, not v), and F_{n−1} for
    /// Verlet's two-point prediction.
    fn carried_by(integrator: Integrator) -> &'static [Field] {
        match integrator {
            Integrator::Euler | Integrator::EulerCromer | Integrator::RungeKutta4 => {
                &[Self::Position, Self::Velocity]
            }
            // The forces of the last substep saw a predicted velocity, as Verlet's do.
            Integrator::Yoshida4 => &[Self::Position, Self::Velocity, Self::Force],
            Integrator::Verlet(Verlet {
                prediction: VelocityPrediction::TwoPoint,
                ..
            }) => &[
                Self::Position,
                Self::HalfStepVelocity,
                Self::Force,
                Self::PreviousForce,
            ],
            Integrator::Verlet(_) => &[Self::Position, Self::HalfStepVelocity, Self::Force],
        }
    }

    fn of<const D: usize>(self, state: &State<D>) -> &[Vector<D>] {
        match self {
            Self::Position => &state.position,
            Self::Velocity => &state.velocity,
            Self::HalfStepVelocity => &state.half_step_velocity,
            Self::Force => &state.force,
            Self::PreviousForce => &state.previous_force,
        }
    }

    fn of_mut<const D: usize>(self, state: &mut State<D>) -> &mut [Vector<D>] {
        match self {
            Self::Position => &mut state.position,
            Self::Velocity => &mut state.velocity,
            Self::HalfStepVelocity => &mut state.half_step_velocity,
            Self::Force => &mut state.force,
            Self::PreviousForce => &mut state.previous_force,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::core::{Bodies, ForceTerm, Forces, Spring, SpringLaw};
    use crate::stability::oscillator_limit;

    /// The bisection as it was written before it asked ahead, one question at a time: the
    /// oracle for the one that does. Returns what it found and the dts it asked, in order.
    fn one_at_a_time(
        stable: impl Fn(f64) -> bool,
        start: f64,
        relative: f64,
    ) -> (Option<f64>, Vec<f64>) {
        let mut asked = Vec::new();
        let mut ask = |dt: f64| {
            asked.push(dt);
            stable(dt)
        };
        let found = 'search: {
            let (mut lo, mut hi) = if ask(start) {
                let mut lo = start;
                loop {
                    if lo > start * 2f64.powi(40) {
                        break 'search None;
                    }
                    if !ask(2.0 * lo) {
                        break (lo, 2.0 * lo);
                    }
                    lo *= 2.0;
                }
            } else {
                let mut hi = start;
                loop {
                    if hi < start * 2f64.powi(-40) || hi / 2.0 == 0.0 {
                        break 'search Some(0.0);
                    }
                    if ask(hi / 2.0) {
                        break (hi / 2.0, hi);
                    }
                    hi /= 2.0;
                }
            };
            while (hi - lo) > relative * hi {
                let mid = (lo + hi) / 2.0;
                if mid <= lo || mid >= hi {
                    break;
                }
                if ask(mid) { lo = mid } else { hi = mid }
            }
            Some(lo)
        };
        (found, asked)
    }

    /// The bisection that asks ahead on another core finds, to the bit, what the one-at-a-time
    /// search finds, with the same answers in the same order, however the questions asked ahead
    /// are shared out or dropped: for limits, for answers that are no limit at all (stable at
    /// some dts and not at others nearby), when it ends stable everywhere or nowhere, and for
    /// tolerances of 0 and NaN.
    #[test]
    fn bisection_asking_ahead_finds_what_one_question_at_a_time_finds() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let below = |limit: f64| move |dt: f64| dt <= limit;
        // Stable or not by the bits of dt: a search still ends, somewhere.
        let scattered =
            |dt: f64| !(dt.to_bits().wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 61).is_multiple_of(3);
        type Stable = Box<dyn Fn(f64) -> bool + Sync>;
        let cases: Vec<(Stable, f64, f64)> = vec![
            (Box::new(below(0.3)), 1.0, 1e-6),
            (Box::new(below(0.3)), 0.001, 1e-9),
            (Box::new(below(1.7e-4)), 6e-8, 1e-6),
            (Box::new(below(5.0)), 5.0, 1e-6),
            (Box::new(below(f64::INFINITY)), 1.0, 1e-6),
            (Box::new(below(0.0)), 1.0, 1e-6),
            (Box::new(below(0.3)), 1.0, 0.0),
            (Box::new(below(0.3)), 1.0, f64::NAN),
            (Box::new(scattered), 1.0, 1e-6),
            (Box::new(scattered), 3e-5, 1e-12),
        ];
        for (stable, start, relative) in &cases {
            let (expected, asked) = one_at_a_time(stable, *start, *relative);
            let called = std::sync::Mutex::new(Vec::new());
            let found = pool.install(|| {
                bisect(
                    |dt, abandoned| {
                        called.lock().unwrap().push(dt);
                        // Slow enough that the other core takes questions up ahead; one whose
                        // answer is no longer wanted by the time it is done is dropped.
                        std::thread::sleep(std::time::Duration::from_micros(100));
                        (!abandoned()).then(|| stable(dt))
                    },
                    *start,
                    *relative,
                )
            });
            assert_eq!(
                found.map(f64::to_bits),
                expected.map(f64::to_bits),
                "from {start}"
            );
            // Every dt the oracle asked was asked, and at most one more a question.
            let called = called.into_inner().unwrap();
            assert!(asked.iter().all(|dt| called.contains(dt)), "from {start}");
            assert!(called.len() <= 2 * asked.len(), "from {start}");
        }
        // And the oracle itself finds the limit to the tolerance asked.
        let (found, _) = one_at_a_time(below(0.3), 1.0, 1e-6);
        let found = found.unwrap();
        assert!(found <= 0.3 && 0.3 - found <= 1e-6 * 0.3);
    }

    /// N equal masses m on N + 1 equal springs (k, rest length `rest`, damper c) between two
    /// fixed ends one apart, in 1-D, under gravity g along the line.
    fn chain(n: usize, k: f64, m: f64, c: f64, rest: f64, g: f64) -> Scene<1> {
        let bodies = Bodies::new((0..n + 2).map(|i| (i > 0 && i <= n).then_some(m)));
        let position = (0..n + 2).map(|i| Vector::<1>::new(i as f64)).collect();
        let law = SpringLaw {
            stiffness: k,
            rest_length: rest,
            damping: c,
        };
        let springs = (0..=n).map(|a| Spring { a, b: a + 1, law }).collect();
        Scene {
            names: (0..n + 2).map(|i| i.to_string()).collect(),
            bodies,
            position,
            velocity: vec![Vector::zeros(); n + 2],
            forces: Forces::new([
                ForceTerm::Gravity(Vector::<1>::new(g)),
                ForceTerm::Springs(springs),
            ]),
            exact: None,
        }
    }

    fn theory(scene: &Scene<1>, integrator: Integrator) -> Theory {
        Equilibrium::of(scene)
            .unwrap()
            .theory(scene, integrator, 0.01)
    }

    fn two_point() -> Integrator {
        Integrator::VERLET.predicting(VelocityPrediction::TwoPoint)
    }

    #[test]
    fn the_oscillator_limits_come_out_of_the_step() {
        let omega: f64 = 2.0;
        for zeta in [0.0, 0.05, 0.5, 1.0, 3.0] {
            // One mass between a fixed end and nothing: the chain of one with one spring cut.
            let mut scene = chain(1, omega * omega, 1.0, 2.0 * zeta * omega, 0.0, -1.0);
            let spring = scene.forces.springs()[0];
            scene.forces = Forces::new([
                ForceTerm::Gravity(Vector::<1>::new(-1.0)),
                ForceTerm::Springs(vec![spring]),
            ]);
            for integrator in [
                Integrator::Euler,
                Integrator::EulerCromer,
                Integrator::VERLET,
                two_point(),
                Integrator::RungeKutta4,
                Integrator::Yoshida4,
            ] {
                let found = theory(&scene, integrator);
                if zeta == 0.0 && integrator == Integrator::Euler {
                    assert_eq!(found, Theory::Never);
                    continue;
                }
                let Some(closed) = oscillator_limit(integrator, omega, zeta) else {
                    continue; // the fourth-order methods with damping: see the next test
                };
                let dt = found.dt().unwrap();
                assert!(
                    (dt / closed - 1.0).abs() < 1e-6,
                    "ζ = {zeta}, {integrator:?}: {dt} vs {closed}"
                );
            }
        }
    }

    /// Two equal masses on one damped spring at its rest length, floating in the plane: they
    /// move apart and together (ω² = 2k/m, ζ = c/(m·ω)), and move and turn freely.
    #[test]
    fn free_motion_is_neither_stable_nor_unstable() {
        let (k, m, c) = (8.0, 1.0, 0.4);
        let law = SpringLaw {
            stiffness: k,
            rest_length: 1.0,
            damping: c,
        };
        let scene = Scene {
            names: vec!["a".into(), "b".into()],
            bodies: Bodies::new([Some(m), Some(m)]),
            position: vec![Vector::<2>::new(0.0, 0.0), Vector::<2>::new(1.0, 0.0)],
            velocity: vec![Vector::zeros(); 2],
            forces: Forces::new([ForceTerm::Springs(vec![Spring { a: 0, b: 1, law }])]),
            exact: None,
        };
        let equilibrium = Equilibrium::of(&scene).unwrap();
        // Two translations and the turn; the stretch is stiff and damped.
        assert_eq!(equilibrium.free_directions(&scene).ncols(), 3);
        let omega = (2.0 * k / m).sqrt();
        let zeta = c / (m * omega);
        for integrator in [
            Integrator::Euler,
            Integrator::EulerCromer,
            Integrator::VERLET,
            two_point(),
        ] {
            let dt = equilibrium.theory(&scene, integrator, 0.01).dt().unwrap();
            let closed = oscillator_limit(integrator, omega, zeta).unwrap();
            assert!(
                (dt / closed - 1.0).abs() < 1e-6,
                "{integrator:?}: {dt} vs {closed}"
            );
        }
    }

    /// The damped limits of the fourth-order methods have no closed form; these ω·dt come from
    /// an independent Python computation (its own integrators, the spectral radius of their
    /// one-step matrices on (x, v) for RK4 and (x, v, a) for Yoshida, bisected to 10⁻¹⁰).
    #[test]
    fn the_damped_fourth_order_limits_agree_with_an_independent_computation() {
        let omega: f64 = 2.0;
        for (zeta, rk4, yoshida) in [
            (0.05, 2.9097996855, 1.6365943783),
            (0.2, 2.9400876652, 1.4673897902),
            (1.0, 2.7852935634, 0.4869836730),
        ] {
            let mut scene = chain(1, omega * omega, 1.0, 2.0 * zeta * omega, 0.0, -1.0);
            let spring = scene.forces.springs()[0];
            scene.forces = Forces::new([
                ForceTerm::Gravity(Vector::<1>::new(-1.0)),
                ForceTerm::Springs(vec![spring]),
            ]);
            for (integrator, expected) in [
                (Integrator::RungeKutta4, rk4),
                (Integrator::Yoshida4, yoshida),
            ] {
                let dt = theory(&scene, integrator).dt().unwrap();
                assert!(
                    (dt * omega / expected - 1.0).abs() < 1e-6,
                    "ζ = {zeta}, {integrator:?}: ω·dt = {} vs {expected}",
                    dt * omega
                );
            }
        }
    }

    #[test]
    fn a_linear_chain_breaks_at_two_over_omega_max() {
        let (n, k, m): (usize, f64, f64) = (10, 50.0, 0.2);
        let omega_max =
            2.0 * (k / m).sqrt() * (n as f64 * std::f64::consts::PI / (2.0 * (n + 1) as f64)).sin();
        // With gravity along the line the equilibrium is no longer evenly spaced.
        let scene = chain(n, k, m, 0.0, 0.0, -9.81);
        for integrator in [Integrator::EulerCromer, Integrator::VERLET, two_point()] {
            let dt = theory(&scene, integrator).dt().unwrap();
            assert!(
                (dt * omega_max / 2.0 - 1.0).abs() < 1e-6,
                "{integrator:?}: {dt}"
            );
        }
        assert_eq!(theory(&scene, Integrator::Euler), Theory::Never);
    }

    #[test]
    fn the_equilibrium_of_a_hanging_chain_balances_its_weight() {
        let scene = chain(3, 100.0, 0.5, 0.0, 0.25, -9.81);
        let equilibrium = Equilibrium::of(&scene).unwrap();
        // Gravity pulls towards the first end: each mass makes the link above it stretch by m·g/k
        // more than the one below, so the last link is 3·m·g/k longer than the first.
        let r: Vec<f64> = equilibrium.position.iter().map(|p| p.x).collect();
        let (first, last) = (r[1] - r[0], r[4] - r[3]);
        assert!((last - first - 3.0 * 0.5 * 9.81 / 100.0).abs() < 1e-9);
    }

    #[test]
    fn free_fall_has_no_equilibrium_and_big_scenes_are_refused() {
        let mut scene = chain(2, 1.0, 1.0, 0.0, 0.0, -9.81);
        scene.forces = Forces::new([ForceTerm::Gravity(Vector::<1>::new(-9.81))]);
        assert!(Equilibrium::of(&scene).is_none());
        let big = chain(MAX_DEGREES_OF_FREEDOM + 1, 1.0, 1.0, 0.0, 0.0, 0.0);
        let equilibrium = Equilibrium {
            position: big.position.clone(),
            coordinates: (1..=MAX_DEGREES_OF_FREEDOM + 1).map(|b| (b, 0)).collect(),
            free: OnceLock::new(),
        };
        assert!(matches!(
            equilibrium.theory(&big, Integrator::EulerCromer, 0.01),
            Theory::TooLarge { .. }
        ));
    }
}
