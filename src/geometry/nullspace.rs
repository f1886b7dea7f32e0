//! Null vectors of tall data matrices: QR first (cheap, N x M), then an SVD of the small M x M factor.

use nalgebra::{DMatrix, DVector};

/// The right singular vectors of `a` with their singular values, ascending (smallest first), computed
/// as the SVD of R from a = QR. A wide matrix is padded with zero rows so all M vectors come out.
pub fn right_singular_ascending(a: &DMatrix<f64>) -> (DVector<f64>, DMatrix<f64>) {
    let cols = a.ncols();
    let r = if a.nrows() > cols {
        a.clone().qr().r()
    } else {
        let mut padded = DMatrix::zeros(cols, cols);
        padded.rows_mut(0, a.nrows()).copy_from(a);
        padded
    };
    let svd = r.svd(false, true);
    let v_t = svd.v_t.unwrap_or_else(|| DMatrix::identity(cols, cols));
    let mut order: Vec<usize> = (0..cols).collect();
    order.sort_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]));
    let values = DVector::from_iterator(cols, order.iter().map(|&i| svd.singular_values[i]));
    let mut vectors = DMatrix::zeros(cols, cols);
    for (k, &i) in order.iter().enumerate() {
        vectors.set_column(k, &v_t.row(i).transpose());
    }
    (values, vectors)
}

/// The unit right singular vector of `a` for its smallest singular value (the least-squares null
/// vector), with that singular value.
pub fn null_vector(a: &DMatrix<f64>) -> (DVector<f64>, f64) {
    let (values, vectors) = right_singular_ascending(a);
    (vectors.column(0).into_owned(), values[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_exact_null_vector_of_tall_and_wide_matrices() {
        let v = DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]).normalize();
        for rows in [3usize, 4, 30] {
            let mut a = DMatrix::from_fn(rows, 4, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0 + (i as f64).sin());
            // project rows onto the orthogonal complement of v
            for mut row in a.row_iter_mut() {
                let d = row.dot(&v.transpose());
                row -= v.transpose() * d;
            }
            let (n, s) = null_vector(&a);
            assert!(s < 1e-10, "rows={rows}");
            assert!((n.dot(&v).abs() - 1.0).abs() < 1e-10, "rows={rows}");
        }
    }
}
