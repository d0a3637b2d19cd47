//! The scene's static equilibrium and what is free about it: the point every linear theory and
//! every stability trial starts from.

use std::sync::OnceLock;

use nalgebra::{DMatrix, DVector};

use super::spectrum::{largest_singular_value, null_space};
use crate::core::{Carried, Integrator, Simd, Vector};
use crate::scene::Scene;

/// The most degrees of freedom (movable bodies × dimension) whose equilibrium is searched for:
/// each step of the search solves a dense n × n system, n² numbers and n³/3 multiplications, and
/// the stiffness behind it takes 2n evaluations of every force term.
pub const MAX_DEGREES_OF_FREEDOM: usize = 1500;

/// The degrees of freedom of `scene`: its movable bodies times its dimension.
pub fn degrees_of_freedom<const D: usize>(scene: &Scene<D>) -> usize {
    (0..scene.len())
        .filter(|&b| !scene.bodies.is_fixed(b))
        .count()
        * D
}

/// The scene's static equilibrium: the coordinates of the movable bodies.
#[derive(Clone, Debug)]
pub struct Equilibrium<const D: usize> {
    pub position: Vec<Vector<D>>,
    /// (body, axis) of every degree of freedom.
    pub(super) coordinates: Vec<(usize, usize)>,
    /// The free directions (see [`Equilibrium::free_directions`]), found on first use: only linear
    /// theory needs them, and only for scenes small enough for it.
    pub(super) free: OnceLock<DMatrix<f64>>,
}

impl<const D: usize> Equilibrium<D> {
    /// Where the forces at rest vanish, found from the initial positions by Levenberg–Marquardt
    /// steps on the potential energy (so it descends to a resting state, not a balanced
    /// inverted one). `None` when the scene has no springs (free fall, a free body), more than
    /// [`MAX_DEGREES_OF_FREEDOM`] (before anything is allocated), or the search does not settle.
    pub fn of(scene: &Scene<D>) -> Option<Self> {
        let springs = scene.forces.springs();
        if springs.is_empty() || degrees_of_freedom(scene) > MAX_DEGREES_OF_FREEDOM {
            return None;
        }
        let coordinates: Vec<(usize, usize)> = (0..scene.len())
            .filter(|&b| !scene.bodies.is_fixed(b))
            .flat_map(|b| (0..D).map(move |k| (b, k)))
            .collect();
        let weight = (0..scene.len())
            .map(|b| scene.bodies.mass()[b] * scene.forces.gravity().norm())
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
            0.0,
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

    /// −∂F/∂v at the equilibrium, by central differences, exact at any step since the forces are
    /// linear in v: the step is a speed of one scene size a second, so that the dampers' forces
    /// stand out of the forces at rest (tensions, weights) they are summed with. At 10⁻⁶ of it
    /// their roundoff was 10⁻⁸ of C, and Euler's limit on jelly-cube, set by a barely damped
    /// swing, was 7·10⁻⁶ low.
    fn damping(&self, scene: &Scene<D>) -> DMatrix<f64> {
        let n = self.coordinates.len();
        let h = scene.size().max(1.0);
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

    /// The linearised equation of motion about the equilibrium as a first-order system ẋ = A·x
    /// over the positions and velocities of the degrees of freedom, stacked as the step of
    /// [`Integrator::Euler`] carries them: ṙ = v, v̇ = −M⁻¹K·r − M⁻¹C·v, with K the
    /// [`stiffness`](Self::stiffness), C the [`damping`](Self::damping) and M the masses, no dt in
    /// any of them. The velocities are divided by s = √(max Kᵢᵢ/mᵢ), a similarity that leaves the
    /// eigenvalues as they are and makes every block about s in size: unbalanced, the block I
    /// beside M⁻¹K of size ω_max² would take roundoff of ε·ω_max² in the QR iteration.
    pub(super) fn linearised_motion(&self, scene: &Scene<D>) -> DMatrix<f64> {
        let n = self.degrees_of_freedom();
        let per_mass = |matrix: DMatrix<f64>| {
            DMatrix::from_fn(n, n, |i, j| {
                matrix[(i, j)] * scene.bodies.inverse_mass()[self.coordinates[i].0]
            })
        };
        let stiffness = per_mass(self.stiffness(scene));
        let damping = per_mass(self.damping(scene));
        let scale = stiffness.diagonal().amax().sqrt();
        let scale = if scale > 0.0 && scale.is_finite() {
            scale
        } else {
            1.0
        };
        let mut motion = DMatrix::zeros(2 * n, 2 * n);
        motion.view_mut((0, n), (n, n)).fill_diagonal(scale);
        motion
            .view_mut((n, 0), (n, n))
            .copy_from(&(stiffness / -scale));
        motion.view_mut((n, n), (n, n)).copy_from(&-damping);
        motion
    }

    /// An orthonormal basis (columns, over the degrees of freedom) of the directions in which the
    /// scene moves freely about the equilibrium: neither a displacement nor a velocity along them
    /// changes the force (the jelly cube turning about the vertical through its hook). Along each,
    /// every method's step is the shear (r, v) → (r + v·dt, v), a double eigenvalue 1 that
    /// roundoff splits into 1 ± √ε ≈ 1 ± 10⁻⁸: a tolerance on the radius cannot tell that from a
    /// slow instability, so the radius is taken without them (see [`Equilibrium::without_free`]).
    pub(super) fn free_directions(&self, scene: &Scene<D>) -> &DMatrix<f64> {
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
    pub(super) fn without_free(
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
        let fields = integrator.carries();
        let blocks = fields.iter().enumerate().filter(|(_, field)| {
            matches!(
                field,
                Carried::Position | Carried::Velocity | Carried::HalfStepVelocity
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
}
