//! Dense linear algebra for the theory: eigenvalues, singular values and null spaces, each with
//! an iteration limit, so that a matrix that does not converge is an answer, not a hang.

use nalgebra::{DMatrix, DVector};

/// A singular value of the stiffness (or of the damping on the stiffness' null space) below this
/// share of the largest is roundoff: its direction is free. Finite-difference noise in the
/// stiffness is about 10⁻¹¹ of it; a real mode this soft would have ω below 3·10⁻⁵ ω_max.
const FREE_SINGULAR_VALUE: f64 = 1e-9;

/// QR iterations allowed per row of a dense decomposition, as LAPACK allows its Hessenberg QR
/// (30 per eigenvalue, and never fewer than 300): a matrix that needs more does not converge,
/// and says so after seconds instead of minutes.
fn iterations(rows: usize) -> usize {
    30 * rows.max(10)
}

/// Whether every entry is finite: a damper of 10³⁰⁸ N·s/m overflows its differenced force, and
/// a decomposition of infinities is no answer (nalgebra's SVD panics sorting NaN singular values).
fn is_finite(matrix: &DMatrix<f64>) -> bool {
    matrix.iter().all(|x| x.is_finite())
}

/// The eigenvalues of a square matrix, by the real Schur form; `None` if the QR iteration does
/// not converge (nalgebra's plain `complex_eigenvalues` would loop for ever) or the matrix is not
/// finite.
pub fn eigenvalues(matrix: DMatrix<f64>) -> Option<Vec<nalgebra::Complex<f64>>> {
    if !is_finite(&matrix) {
        return None;
    }
    let n = matrix.nrows();
    nalgebra::linalg::Schur::try_new(matrix, f64::EPSILON, iterations(n))
        .map(|schur| schur.complex_eigenvalues().iter().copied().collect())
}

/// The largest singular value of a matrix; its largest entry if the decomposition does not
/// converge (a scale is all it is used for).
pub(super) fn largest_singular_value(matrix: &DMatrix<f64>) -> f64 {
    svd(matrix, false).map_or(matrix.amax(), |svd| svd.singular_values.max())
}

/// The singular value decomposition, with the right singular vectors if `vectors`; `None` if the
/// iteration does not converge or the matrix is not finite (as for [`eigenvalues`]).
fn svd(
    matrix: &DMatrix<f64>,
    vectors: bool,
) -> Option<nalgebra::linalg::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>> {
    if !is_finite(matrix) {
        return None;
    }
    let iterations = iterations(matrix.nrows().max(matrix.ncols()));
    nalgebra::linalg::SVD::try_new(matrix.clone(), false, vectors, f64::EPSILON, iterations)
}

/// An orthonormal basis (columns) of the vectors x with |matrix·x| at roundoff level, for a matrix
/// with at least as many rows as columns: the right singular vectors whose singular value is at
/// most [`FREE_SINGULAR_VALUE`] × `scale`; none if the decomposition does not converge.
pub(super) fn null_space(matrix: &DMatrix<f64>, scale: f64) -> DMatrix<f64> {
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

/// The largest |λ| of a square matrix; `None` if its eigenvalues cannot be found.
pub fn spectral_radius(matrix: DMatrix<f64>) -> Option<f64> {
    eigenvalues(matrix).map(|lambda| lambda.iter().map(|l| l.norm()).fold(0.0, f64::max))
}
