//! Symmetric eigendecomposition whose values belong to their vectors. nalgebra 0.33's SymmetricEigen
//! can pair an eigenvector with another vector's eigenvalue (dimforge/nalgebra#1109; seen here on a
//! 9 x 9 epipolar Gram matrix, where it picked the wrong null vector); the vectors themselves are
//! right, so each value is recomputed as the Rayleigh quotient of its vector.

use nalgebra::allocator::Allocator;
use nalgebra::{DMatrix, DefaultAllocator, DimDiff, DimSub, OMatrix, SymmetricEigen, U1};

/// Eigenvalues and orthonormal eigenvectors (columns) of the symmetric matrix `m`, unsorted, with
/// eigenvalues[i] = v_i^T m v_i for the i-th column v_i.
pub fn symmetric_eigen<D>(m: OMatrix<f64, D, D>) -> SymmetricEigen<f64, D>
where
    D: DimSub<U1>,
    DefaultAllocator: Allocator<D, D> + Allocator<DimDiff<D, U1>> + Allocator<D>,
{
    let mut eig = SymmetricEigen::new(m.clone());
    let mv = &m * &eig.eigenvectors;
    for i in 0..eig.eigenvalues.len() {
        eig.eigenvalues[i] = eig.eigenvectors.column(i).dot(&mv.column(i));
    }
    eig
}

/// The eigenvectors (columns) of the `k` largest eigenvalues of the symmetric `m` ([`symmetric_eigen`]),
/// largest first (ties by index); `k` at most the dimension.
pub fn top_eigenvectors(m: DMatrix<f64>, k: usize) -> DMatrix<f64> {
    let eig = symmetric_eigen(m);
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    DMatrix::from_fn(eig.eigenvectors.nrows(), k, |r, c| {
        eig.eigenvectors[(r, order[c])]
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix4;

    #[test]
    fn every_value_belongs_to_its_vector() {
        // The matrix of dimforge/nalgebra#1109.
        #[rustfmt::skip]
        let m = Matrix4::new(
            -19884.07, -10.07188, 11.277279, -188560.63,
            -10.07188, 12.518197, 1.3770627, -102.97504,
            11.277279, 1.3770627, 14.587362, 113.26099,
            -188560.63, -102.97504, 113.26099, -1788112.3,
        );
        let eig = symmetric_eigen(m);
        for (v, value) in eig.eigenvectors.column_iter().zip(eig.eigenvalues.iter()) {
            assert!(
                (m * v - v * *value).norm() <= 1e-9 * m.norm(),
                "value {value}"
            );
        }
        let recomposed = eig.recompose();
        assert!((recomposed - m).norm() <= 1e-9 * m.norm());
    }
}
