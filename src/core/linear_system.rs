//! The implicit methods' linear system: A·x = b with A = M + α·C + β·K over the coordinates of the
//! movable bodies, K and C the stiffness and damping of [`Forces::linearise`] (symmetric positive
//! semi-definite, so A is positive definite at every dt), solved by a sparse Cholesky
//! factorisation.
//!
//! The matrix has a block of D × D for each movable body and for each pair of movable bodies a
//! term couples; its layout, the symbolic factorisation and the place of every block are found
//! once, at the start, and each step only refills the values and factorises again: nothing is
//! allocated per step. The bodies keep the lesson's order (no fill-reducing reordering): a rope
//! or a chain is then banded and its factor has no fill at all.

use nalgebra::DVector;
use nalgebra_sparse::factorization::{CscCholesky, CscSymbolicCholesky};
use nalgebra_sparse::pattern::SparsityPattern;

use super::forces::{Block, Coupling, Part};
use super::{Bodies, Forces, Vector};

/// The sparse matrix A, its factor and the right-hand side, for one scene.
#[derive(Clone, Debug)]
pub struct LinearSystem<const D: usize> {
    /// Each body's place among the movable ones (its first coordinate is place·D), `None` for a
    /// fixed body.
    place: Vec<Option<usize>>,
    /// The offset in `values` of each column of a movable body's own block.
    diagonal: Vec<[usize; D]>,
    /// For each pair [`Forces::linearise`] visits, in its order, the offsets of the columns of the
    /// blocks (a, b) and (b, a), where both bodies move.
    pairs: Vec<Option<([usize; D], [usize; D])>>,
    /// A's non-zeros, column by column.
    values: Vec<f64>,
    factor: CscCholesky<f64>,
    /// b, then x.
    pub(super) rhs: DVector<f64>,
}

impl<const D: usize> LinearSystem<D> {
    /// The layout for the couplings `forces` has at `position` (pairs do not come and go: they
    /// are the scene's springs and attracting pairs; a body's own block is always there).
    pub fn new(bodies: &Bodies<D>, forces: &Forces<D>, position: &[Vector<D>]) -> Self {
        let mut movable = 0;
        let place: Vec<Option<usize>> = (0..bodies.len())
            .map(|i| {
                (!bodies.is_fixed(i)).then(|| {
                    movable += 1;
                    movable - 1
                })
            })
            .collect();
        // The bodies each movable body is coupled with, itself included, in order.
        let mut neighbours: Vec<Vec<usize>> = (0..movable).map(|k| vec![k]).collect();
        let mut visited = Vec::new();
        forces.linearise(position, Part::Pulling, |coupling| {
            if let Coupling::Pair { a, b, .. } = coupling {
                let both = place[a].zip(place[b]);
                if let Some((p, q)) = both {
                    neighbours[p].push(q);
                    neighbours[q].push(p);
                }
                visited.push(both);
            }
        });
        for list in &mut neighbours {
            list.sort_unstable();
            list.dedup();
        }
        let n = movable * D;
        let mut offsets = Vec::with_capacity(n + 1);
        let mut rows = Vec::new();
        offsets.push(0);
        for list in &neighbours {
            for _ in 0..D {
                rows.extend(list.iter().flat_map(|&k| (0..D).map(move |p| k * D + p)));
                offsets.push(rows.len());
            }
        }
        // The offset of block (row body, column body)'s column q.
        let block = |row: usize, column: usize| -> [usize; D] {
            let rank = neighbours[column]
                .binary_search(&row)
                .expect("a coupled pair");
            std::array::from_fn(|q| offsets[column * D + q] + rank * D)
        };
        let diagonal = (0..movable).map(|k| block(k, k)).collect();
        let pairs = visited
            .into_iter()
            .map(|both| both.map(|(p, q)| (block(p, q), block(q, p))))
            .collect();
        let pattern = SparsityPattern::try_from_offsets_and_indices(n, n, offsets, rows)
            .expect("columns sorted and within the matrix");
        Self {
            place,
            diagonal,
            pairs,
            values: vec![0.0; pattern.nnz()],
            factor: CscCholesky::factor_numerical(
                CscSymbolicCholesky::factor(pattern.clone()),
                &identity_values(&pattern),
            )
            .expect("the identity is positive definite"),
            rhs: DVector::zeros(n),
        }
    }

    /// The place of `body`'s first coordinate in the system, `None` for a fixed body.
    pub fn coordinate(&self, body: usize) -> Option<usize> {
        self.place[body].map(|k| k * D)
    }

    /// Fills A = M + α·C + β·K for the couplings at `position`, K and C of `part`; with
    /// `change` = (x, out), also adds
    /// into `out`, body by body, the change of the forces to first order when the positions move
    /// by x: −K·x.
    pub fn assemble(
        &mut self,
        bodies: &Bodies<D>,
        forces: &Forces<D>,
        position: &[Vector<D>],
        (alpha, beta): (f64, f64),
        part: Part,
        mut change: Option<(&[Vector<D>], &mut [Vector<D>])>,
    ) {
        self.values.fill(0.0);
        for (body, &mass) in bodies.mass().iter().enumerate() {
            if let Some(k) = self.place[body] {
                add(
                    &mut self.values,
                    self.diagonal[k],
                    &(Block::<D>::identity() * mass),
                );
            }
        }
        let mut pair = 0;
        let Self {
            place,
            diagonal,
            pairs,
            values,
            ..
        } = self;
        forces.linearise(position, part, |coupling| match coupling {
            Coupling::Pair {
                a,
                b,
                stiffness,
                damping,
            } => {
                let matrix = damping * alpha + stiffness * beta;
                for body in [a, b] {
                    if let Some(k) = place[body] {
                        add(values, diagonal[k], &matrix);
                    }
                }
                if let Some((ab, ba)) = pairs[pair] {
                    add(values, ab, &-matrix);
                    add(values, ba, &-matrix);
                }
                pair += 1;
                if let Some((x, force)) = change.as_mut() {
                    // The force on a, S·(r_b − r_a), changes with the displacements by S·(x_b − x_a).
                    let on_a = stiffness * (x[b] - x[a]);
                    force[a] += on_a;
                    force[b] -= on_a;
                }
            }
            Coupling::Body {
                body,
                stiffness,
                damping,
            } => {
                if let Some(k) = place[body] {
                    add(values, diagonal[k], &(damping * alpha + stiffness * beta));
                }
                if let Some((x, force)) = change.as_mut() {
                    force[body] -= stiffness * x[body];
                }
            }
        });
    }

    /// Solves A·x = b in place (b in [`LinearSystem::rhs`] before, x after); false if A is not
    /// positive definite (a NaN in it).
    pub fn solve(&mut self) -> bool {
        if self.rhs.is_empty() {
            return true;
        }
        if self.factor.refactor(&self.values).is_err() {
            return false;
        }
        self.factor.solve_mut(&mut self.rhs);
        true
    }
}

/// Adds `block` into the block whose columns start at `columns` (its D rows in a row).
fn add<const D: usize>(values: &mut [f64], columns: [usize; D], block: &Block<D>) {
    for (q, &start) in columns.iter().enumerate() {
        for p in 0..D {
            values[start + p] += block[(p, q)];
        }
    }
}

/// The values of the identity on `pattern` (which holds the diagonal), for the first factorisation.
fn identity_values(pattern: &SparsityPattern) -> Vec<f64> {
    let mut values = vec![0.0; pattern.nnz()];
    for column in 0..pattern.major_dim() {
        let rows = pattern.lane(column);
        let start = pattern.major_offsets()[column];
        let diagonal = rows
            .binary_search(&column)
            .expect("the diagonal is in the pattern");
        values[start + diagonal] = 1.0;
    }
    values
}
