//! Principal-subspace projection of data columns, the common first step of GPCA and LSA.
//!
//! Both use the whitened coordinates (rows of V^T from data = U S V^T), as the reference implementations
//! of the Hopkins155 benchmark do; with pixel trajectories this reproduces the published GPCA and LSA
//! errors (BENCHMARKS.md).

use nalgebra::DMatrix;

/// The top `r` right singular vectors of `data` as rows (r x P): the whitened principal coordinates
/// (each direction weighted equally), r clipped to min(D, P).
pub fn whitened(data: &DMatrix<f64>, r: usize) -> DMatrix<f64> {
    let r = r.min(data.nrows()).min(data.ncols());
    let svd = data.clone().svd(false, true);
    match svd.v_t {
        Some(v_t) => v_t.rows(0, r).into_owned(),
        None => data.rows(0, r).into_owned(),
    }
}

/// Each column scaled to unit Euclidean norm; zero columns stay zero.
pub fn unit_columns(mut data: DMatrix<f64>) -> DMatrix<f64> {
    for mut c in data.column_iter_mut() {
        let n = c.norm();
        if n > 0.0 {
            c /= n;
        }
    }
    data
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_keeps_the_geometry_of_low_rank_data() {
        let a = DMatrix::from_fn(10, 3, |i, j| ((i + 2 * j) as f64).sin());
        let b = DMatrix::from_fn(3, 40, |i, j| ((3 * i + j) as f64).cos());
        let data = a * b;
        let y = whitened(&data, 3);
        assert_eq!(y.shape(), (3, 40));
        // Orthonormal rows spanning the row space of the data.
        assert!((&y * y.transpose() - DMatrix::identity(3, 3)).amax() < 1e-10);
        let back = &data * y.transpose() * &y;
        assert!((back - &data).amax() < 1e-10);
        let u = unit_columns(y);
        assert!(u.column_iter().all(|c| (c.norm() - 1.0).abs() < 1e-12));
    }
}
