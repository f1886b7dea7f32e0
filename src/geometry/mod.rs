//! Small, pure, heavily tested geometry shared by both solvers. Points are pixels unless a function says
//! it works in normalised coordinates.

pub mod eigen;
pub mod estimator;
pub mod fundamental;
pub mod manifold;
pub mod normalize;
pub mod nullspace;
pub mod polynomial;
pub mod simd;
pub mod veronese;

/// Why a geometric estimate could not be made from the given points.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// The points do not determine the quantity (identical, collinear, too few, rank deficient).
    #[error("{0}")]
    Degenerate(String),
}

/// Scale a 3x3 matrix to unit Frobenius norm with its largest-magnitude entry positive (the contract's
/// canonical form of a fundamental or essential matrix). A zero matrix is returned unchanged.
pub fn canonical_matrix(m: &nalgebra::Matrix3<f64>) -> nalgebra::Matrix3<f64> {
    let norm = m.norm();
    if norm == 0.0 {
        return *m;
    }
    let largest = m
        .iter()
        .copied()
        .fold(0.0f64, |a, v| if v.abs() > a.abs() { v } else { a });
    m * (largest.signum() / norm)
}

/// Scale a vector to unit norm with its largest-magnitude entry positive. A zero vector is unchanged.
pub fn canonical_vector<D: nalgebra::Dim, S: nalgebra::StorageMut<f64, D>>(
    v: &mut nalgebra::Vector<f64, D, S>,
) {
    let norm = v.norm();
    if norm == 0.0 {
        return;
    }
    let largest = v
        .iter()
        .copied()
        .fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
    *v *= largest.signum() / norm;
}

/// Sign- and scale-free distance between two 3x3 matrices: min(|A/|A| - B/|B||, |A/|A| + B/|B||).
pub fn projective_distance(a: &nalgebra::Matrix3<f64>, b: &nalgebra::Matrix3<f64>) -> f64 {
    let a = a / a.norm();
    let b = b / b.norm();
    (a - b).norm().min((a + b).norm())
}
