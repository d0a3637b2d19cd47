//! Newton's gravitation between listed bodies, with an optional softening length.

use nalgebra::SMatrix;

use super::Part;

use crate::core::Vector;

/// F_a = G·m_a·m_b·d/(|d|² + ε²)^{3/2} on a, with d = r_b − r_a, and −F_a on b, for every pair
/// of the listed bodies; the potential −G·m_a·m_b/√(|d|² + ε²) is the one these forces derive
/// from, so the energy is conserved exactly by the flow whatever ε. The pair loop is over the
/// listed bodies only (a sun and its planets): a scene of many bodies lists none and pays
/// nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct Gravitation {
    /// The attracting bodies.
    pub bodies: Vec<usize>,
    /// The mass of each listed body, fixed ones included (a fixed sun attracts with its mass).
    pub mass: Vec<f64>,
    /// G.
    pub constant: f64,
    /// ε, in metres (0: Newton's law itself, singular at a collision).
    pub softening: f64,
}

impl Gravitation {
    /// μ of the relative motion d = r_b − r_a of the first two listed bodies, d̈ = −μ·d/|d|³:
    /// G·m_a pulls b where b moves, G·m_b pulls a where a moves.
    pub fn relative_mu(&self, is_fixed: impl Fn(usize) -> bool) -> f64 {
        let (a, b) = (self.bodies[0], self.bodies[1]);
        let pull = |m: f64, moves: bool| if moves { self.constant * m } else { 0.0 };
        pull(self.mass[0], !is_fixed(b)) + pull(self.mass[1], !is_fixed(a))
    }

    /// Every pair (i, j), i < j, of places in the list `bodies`.
    fn pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.bodies.len()).flat_map(move |i| (i + 1..self.bodies.len()).map(move |j| (i, j)))
    }

    /// Adds the pull between every pair into `force`.
    #[inline]
    pub(super) fn accumulate<const D: usize>(
        &self,
        position: &[Vector<D>],
        force: &mut [Vector<D>],
    ) {
        let eps2 = self.softening * self.softening;
        for (i, j) in self.pairs() {
            let (a, b) = (self.bodies[i], self.bodies[j]);
            let d = position[b] - position[a];
            let r2 = d.norm_squared() + eps2;
            let pull = d * (self.constant * self.mass[i] * self.mass[j] / (r2 * r2.sqrt()));
            force[a] += pull;
            force[b] -= pull;
        }
    }

    /// Each pair's ∂F_a/∂d, whole or its pulling `part` (see [`super::linearise`]): with
    /// g = G·m_a·m_b/s³, s² = |d|² + ε², the derivative is g·[I − 3·d·dᵀ/s²]; sideways it pulls
    /// back with g, along d with g·(1 − 3|d|²/s²), negative outside ε/√2.
    pub(super) fn linearise<const D: usize>(
        &self,
        position: &[Vector<D>],
        part: Part,
        mut visit: impl FnMut(usize, usize, SMatrix<f64, D, D>),
    ) {
        let eps2 = self.softening * self.softening;
        for (i, j) in self.pairs() {
            let (a, b) = (self.bodies[i], self.bodies[j]);
            let d = position[b] - position[a];
            let r2 = d.norm_squared() + eps2;
            let g = self.constant * self.mass[i] * self.mass[j] / (r2 * r2.sqrt());
            let along = if d.norm_squared() > 0.0 {
                d * d.transpose() / d.norm_squared()
            } else {
                SMatrix::zeros()
            };
            let kept = part.keep(1.0 - 3.0 * d.norm_squared() / r2);
            let identity = SMatrix::<f64, D, D>::identity();
            visit(a, b, ((identity - along) + along * kept) * g);
        }
    }

    /// −Σ G·m_a·m_b/√(|d|² + ε²) over the pairs in which a body moves (a pair of bodies that
    /// stay put is a constant, and is left out, as a fixed body's weight is).
    pub(super) fn potential<const D: usize>(
        &self,
        position: &[Vector<D>],
        stays: impl Fn(usize) -> bool,
    ) -> f64 {
        let eps2 = self.softening * self.softening;
        self.pairs()
            .filter(|&(i, j)| !(stays(self.bodies[i]) && stays(self.bodies[j])))
            .map(|(i, j)| {
                let d = position[self.bodies[j]] - position[self.bodies[i]];
                -self.constant * self.mass[i] * self.mass[j] / (d.norm_squared() + eps2).sqrt()
            })
            .sum()
    }
}
