//! Small dense linear algebra on fixed-size 3x3 matrices, without allocation, and
//! eigen-decompositions that cannot hang.

use nalgebra::{DMatrix, Dyn, Matrix3, SymmetricEigen, U3, Vector3};

/// Iterations after which a symmetric eigen-decomposition counts as failed; a finite matrix
/// needs a handful per dimension.
const EIGEN_ITERATIONS: usize = 1000;

/// The eigen-decomposition of a symmetric 3 x 3 matrix, `None` when it does not converge
/// (only for a matrix that is not finite): nalgebra's `SymmetricEigen::new` would loop for
/// ever or panic on one.
pub(crate) fn symmetric_eigen(matrix: Matrix3<f64>) -> Option<SymmetricEigen<f64, U3>> {
    if !matrix.iter().all(|v| v.is_finite()) {
        return None;
    }
    SymmetricEigen::try_new(matrix, f64::EPSILON, EIGEN_ITERATIONS)
}

/// The eigen-decomposition of a symmetric matrix of any size, `None` when it does not
/// converge (only for a matrix that is not finite), as [`symmetric_eigen`].
pub(crate) fn symmetric_eigen_dynamic(matrix: DMatrix<f64>) -> Option<SymmetricEigen<f64, Dyn>> {
    if !matrix.iter().all(|v| v.is_finite()) {
        return None;
    }
    SymmetricEigen::try_new(matrix, f64::EPSILON, EIGEN_ITERATIONS)
}

/// Condition number of a matrix `J` (n x 3) from its Gram matrix `H = J^T J`:
/// `sqrt(|H|_F |H^-1|_F)` with the Frobenius norm, infinite when `H` is singular to round-off.
///
/// It bounds the 2-norm condition number `kappa_2(J) = sqrt(l_max / l_min)` from above within
/// a factor sqrt(3): `kappa_2(J) <= result <= sqrt(3) kappa_2(J)`. It costs a few dozen flops
/// and no iteration, which matters in a sub-microsecond solve.
pub(crate) fn condition_from_gram(h: &Matrix3<f64>) -> f64 {
    // Cofactors of the symmetric H: H^-1 = C / det.
    let c00 = h[(1, 1)] * h[(2, 2)] - h[(1, 2)] * h[(1, 2)];
    let c01 = h[(0, 2)] * h[(1, 2)] - h[(0, 1)] * h[(2, 2)];
    let c02 = h[(0, 1)] * h[(1, 2)] - h[(0, 2)] * h[(1, 1)];
    let c11 = h[(0, 0)] * h[(2, 2)] - h[(0, 2)] * h[(0, 2)];
    let c12 = h[(0, 1)] * h[(0, 2)] - h[(0, 0)] * h[(1, 2)];
    let c22 = h[(0, 0)] * h[(1, 1)] - h[(0, 1)] * h[(0, 1)];
    let det = h[(0, 0)] * c00 + h[(0, 1)] * c01 + h[(0, 2)] * c02;
    let norm_h_sq = h.norm_squared();
    let norm_c_sq = c00 * c00 + c11 * c11 + c22 * c22 + 2.0 * (c01 * c01 + c02 * c02 + c12 * c12);
    // det <= l_min * |H|_F^2; below round-off of |H|_F^3 the matrix is singular.
    if !(det * det > 1e-30 * norm_h_sq * norm_h_sq * norm_h_sq) || !(det > 0.0) {
        return f64::INFINITY;
    }
    ((norm_h_sq * norm_c_sq).sqrt() / det).sqrt()
}

/// Solves `a x = b` for symmetric positive-definite `a` by Cholesky; `None` when `a` is not
/// positive definite to working precision.
pub(crate) fn cholesky_solve(a: &Matrix3<f64>, b: &Vector3<f64>) -> Option<Vector3<f64>> {
    let l00 = a[(0, 0)].sqrt();
    if !(l00 > 0.0) {
        return None;
    }
    let l10 = a[(1, 0)] / l00;
    let l20 = a[(2, 0)] / l00;
    let d11 = a[(1, 1)] - l10 * l10;
    if !(d11 > 0.0) {
        return None;
    }
    let l11 = d11.sqrt();
    let l21 = (a[(2, 1)] - l20 * l10) / l11;
    let d22 = a[(2, 2)] - l20 * l20 - l21 * l21;
    if !(d22 > 0.0) {
        return None;
    }
    let l22 = d22.sqrt();
    let y0 = b[0] / l00;
    let y1 = (b[1] - l10 * y0) / l11;
    let y2 = (b[2] - l20 * y0 - l21 * y1) / l22;
    let x2 = y2 / l22;
    let x1 = (y1 - l21 * x2) / l11;
    let x0 = (y0 - l10 * x1 - l20 * x2) / l00;
    let x = Vector3::new(x0, x1, x2);
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn cholesky_solves_spd_systems(v in proptest::array::uniform9(-10.0f64..10.0),
                                       b in proptest::array::uniform3(-10.0f64..10.0)) {
            let a = Matrix3::from_row_slice(&v);
            let m = a.transpose() * a + Matrix3::identity();
            let b = Vector3::from(b);
            let x = cholesky_solve(&m, &b);
            prop_assert!(x.is_some());
            let x = x.unwrap_or_default();
            prop_assert!((m * x - b).norm() <= 1e-9 * (b.norm() + 1.0) * m.norm());
        }
    }

    proptest! {
        #[test]
        fn condition_matches_nalgebra_svd(v in proptest::array::uniform9(-10.0f64..10.0),
                                          squash in 1e-4f64..1.0) {
            let mut a = Matrix3::from_row_slice(&v);
            a.column_mut(2).scale_mut(squash);
            let sv = a.singular_values();
            let reference = sv.max() / sv.min();
            prop_assume!(reference < 1e6);
            let ours = condition_from_gram(&(a.transpose() * a));
            prop_assert!(ours >= reference * (1.0 - 1e-9), "{ours} below {reference}");
            prop_assert!(ours <= 3f64.sqrt() * reference * (1.0 + 1e-9), "{ours} above sqrt(3) {reference}");
        }
    }

    #[test]
    fn condition_of_diagonal_matrices_by_hand() {
        // H = diag(4, 1, 1): |H|_F = sqrt(18), H^-1 = diag(1/4, 1, 1), |H^-1|_F = sqrt(33)/4.
        let h = Matrix3::from_diagonal(&Vector3::new(4.0, 1.0, 1.0));
        let expected = (18f64.sqrt() * 33f64.sqrt() / 4.0).sqrt();
        assert!((condition_from_gram(&h) - expected).abs() < 1e-12);
        // A multiple of the identity: sqrt(3), the top of the bound.
        let h = Matrix3::identity() * 7.0;
        assert!((condition_from_gram(&h) - 3f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn identity_and_singular_cases() {
        let singular = Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 0.0));
        assert_eq!(condition_from_gram(&singular), f64::INFINITY);
        let diag = Matrix3::from_diagonal(&Vector3::new(4.0, 1.0, 0.25));
        assert!(
            condition_from_gram(&diag) >= 4.0 && condition_from_gram(&diag) <= 4.0 * 3f64.sqrt()
        );
        assert!(cholesky_solve(&singular, &Vector3::x()).is_none());
    }
}
