//! The forces' derivatives for the implicit methods: each term's stiffness −∂F/∂r and damping
//! −∂F/∂v as blocks of D × D, between the two bodies of a pair or on one body.
//!
//! The whole derivative, or only the part that pulls back (each block's positive semi-definite
//! part, Choi and Ko's choice for cloth): without a compressed spring's sideways push
//! (1 − L/|d|) < 0 and gravitation's pull that grows as bodies close in, the matrix the methods
//! solve, M + α·(damping) + β·(stiffness), is symmetric positive definite at every dt, so a
//! Cholesky factorisation always serves; with them, Newton's iteration converges fast but the
//! matrix may not be definite. The methods take the whole where it is, the pulling part where not
//! (see `integrator::implicit`). The damper's dependence on the spring's turning is left out as
//! Baraff and Witkin leave it.

use nalgebra::SMatrix;

use super::{ForceTerm, Forces, SpringLaw};
use crate::core::Vector;

/// Which derivative: the whole, or the part that pulls back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    Whole,
    /// Each block's positive semi-definite part.
    Pulling,
}

impl Part {
    /// A factor of a block along some directions, as this part keeps it.
    pub(super) fn keep(self, factor: f64) -> f64 {
        match self {
            Self::Whole => factor,
            Self::Pulling => factor.max(0.0),
        }
    }
}

/// A D × D block.
pub type Block<const D: usize> = SMatrix<f64, D, D>;

/// One term's derivatives: between bodies `a` and `b` (the force on a is F(r_b − r_a, v_b − v_a),
/// on b its opposite, so the block enters the matrix as [[S, −S], [−S, S]]), or on one body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Coupling<const D: usize> {
    Pair {
        a: usize,
        b: usize,
        stiffness: Block<D>,
        damping: Block<D>,
    },
    Body {
        body: usize,
        stiffness: Block<D>,
        damping: Block<D>,
    },
}

impl SpringLaw {
    /// ∂F_a/∂d and ∂F_a/∂(v_b − v_a) at d = r_b − r_a, their pulling part: k·I and c·I for L = 0;
    /// k·[u·uᵀ + max(0, 1 − L/|d|)·(I − u·uᵀ)] and c·u·uᵀ for L > 0 (zero at coincident ends,
    /// where the spring pushes nowhere).
    pub(super) fn derivatives<const D: usize>(
        &self,
        d: Vector<D>,
        part: Part,
    ) -> (Block<D>, Block<D>) {
        let identity = Block::<D>::identity();
        if self.rest_length == 0.0 {
            return (identity * self.stiffness, identity * self.damping);
        }
        let length = d.norm();
        if length == 0.0 {
            return (Block::zeros(), Block::zeros());
        }
        let u = d / length;
        let along = u * u.transpose();
        let sideways = part.keep(1.0 - self.rest_length / length);
        (
            (along + (identity - along) * sideways) * self.stiffness,
            along * self.damping,
        )
    }
}

impl<const D: usize> Forces<D> {
    /// Every term's derivatives at (r, v), term by term in the same order for every state (the
    /// implicit methods' matrix is laid out once and refilled in that order). Gravity and the
    /// drives depend on neither r nor v and give none.
    pub fn linearise(
        &self,
        position: &[Vector<D>],
        part: Part,
        mut visit: impl FnMut(Coupling<D>),
    ) {
        let identity = Block::<D>::identity();
        let spring = |a: usize, b: usize, law: &SpringLaw| {
            let (stiffness, damping) = law.derivatives(position[b] - position[a], part);
            Coupling::Pair {
                a,
                b,
                stiffness,
                damping,
            }
        };
        for term in self.terms() {
            match term {
                ForceTerm::Springs(springs) => {
                    for s in springs {
                        visit(spring(s.a, s.b, &s.law));
                    }
                }
                ForceTerm::Chain(c) => {
                    for a in c.first..c.first + c.links {
                        visit(spring(a, a + 1, &c.law));
                    }
                }
                ForceTerm::Gravitation(g) => g.linearise(position, part, |a, b, stiffness| {
                    visit(Coupling::Pair {
                        a,
                        b,
                        stiffness,
                        damping: Block::zeros(),
                    })
                }),
                ForceTerm::Drag(drag) => {
                    for body in 0..position.len() {
                        visit(Coupling::Body {
                            body,
                            stiffness: Block::zeros(),
                            damping: identity * *drag,
                        });
                    }
                }
                ForceTerm::Gravity(_) | ForceTerm::Drives(_) => {}
            }
        }
        if let Some(t) = &self.tether {
            visit(Coupling::Body {
                body: t.body,
                stiffness: identity * t.stiffness,
                damping: identity * t.damping,
            });
        }
    }
}
