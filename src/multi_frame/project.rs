//! Principal-subspace projection of data columns, the common first step of GPCA and LSA.
//!
//! Both use the whitened coordinates (rows of V^T from data = U S V^T), as the reference implementations
//! of the Hopkins155 benchmark do; with pixel trajectories this reproduces the published GPCA and LSA
//! errors (BENCHMARKS.md).

use crate::geometry::eigen::top_eigenvectors;
use nalgebra::DMatrix;

/// The top `r` right singular vectors of `data` as rows (r x P), each up to its sign: the whitened
/// principal coordinates (each direction weighted equally), r clipped to min(D, P).
///
/// From the Gram matrix of the shorter side rather than an SVD of `data` (3.5-7x faster where one
/// side is 2.5x the other or more, `cargo bench --bench multi_frame -- project`; on a square matrix
/// it can be slower): its top r eigenvectors (U_r of data data^T
/// when D <= P, else V_r of data^T data, turned into U = orth(data V_r)), then [`REFINEMENTS`]
/// rounds of V = orth(data^T U), U = orth(data V), each orth the Q of a QR, which keeps the order
/// and gives +-v_k. The Gram's eigenvectors alone carry the square of the SVD's condition (s_1 /
/// s_r); the rounds bring the rows back to the SVD's accuracy.
pub fn whitened(data: &DMatrix<f64>, r: usize) -> DMatrix<f64> {
    let (d, p) = data.shape();
    let r = r.min(d).min(p);
    if r == 0 {
        return DMatrix::zeros(0, p);
    }
    let mut u = if d <= p {
        top_eigenvectors(data * data.transpose(), r)
    } else {
        orthonormal(&(data * top_eigenvectors(data.transpose() * data, r)))
    };
    let mut v = orthonormal(&data.tr_mul(&u));
    for _ in 1..REFINEMENTS {
        u = orthonormal(&(data * &v));
        v = orthonormal(&data.tr_mul(&u));
    }
    v.transpose()
}

/// Rounds of `whitened`'s refinement (each one product with `data` and one with its transpose): on
/// a matrix with s_1 / s_r = 1e6, 1 and 2 rounds leave rows 1e-9 off the SVD's, 3 and 4 below 1e-10.
pub const REFINEMENTS: usize = 4;

/// An orthonormal basis of the columns of `m` (n x r, r <= n), in order: the Q of m = Q R.
fn orthonormal(m: &DMatrix<f64>) -> DMatrix<f64> {
    m.clone().qr().q()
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

    #[test]
    fn the_rows_are_the_top_right_singular_vectors_up_to_sign() {
        // Full rank with distinct singular values, wide (the Gram of the rows) and tall (of the
        // columns): row k is +-v_k of the SVD.
        for (d, p) in [(12, 50), (50, 12)] {
            let data = DMatrix::from_fn(d, p, |i, j| {
                ((i * 31 + j * 17) as f64).sin() * (1.0 + 3.0 / (1.0 + i as f64 + 0.5 * j as f64))
            });
            let r = 5;
            let y = whitened(&data, r);
            assert_eq!(y.shape(), (r, p));
            let v_t = data.clone().svd(false, true).v_t.unwrap();
            for k in 0..r {
                let cos = y.row(k).dot(&v_t.row(k)).abs();
                assert!((cos - 1.0).abs() < 1e-9, "{d} x {p}, row {k}: |cos| {cos}");
            }
            assert!((&y * y.transpose() - DMatrix::identity(r, r)).amax() < 1e-12);
        }
        assert_eq!(whitened(&DMatrix::zeros(4, 6), 0).shape(), (0, 6));
    }

    #[test]
    fn ill_conditioned_rows_keep_the_svd_accuracy() {
        // data = U diag(s) V^T with s_1 / s_5 = 1e6 and s_6 = s_5 / 10, the top 5 rows: the sine of
        // each row's angle to v_k. Measured: with 1 round (the Gram's rows alone) 6.5e-10 on row
        // 3, with 2 rounds 2.5e-9 on row 4, with 3 and 4 below 1e-10 on every row.
        let (d, p) = (20, 60);
        let basis = |n: usize, m: usize, a: usize| {
            let x = DMatrix::from_fn(n, m, |i, j| (((i + 1) * (j + a)) as f64).sin());
            x.qr().q()
        };
        let (u, v) = (basis(d, d, 3), basis(p, d, 7));
        let s: Vec<f64> = (0..d)
            .map(|k| 10f64.powf(6.0 - 1.5 * k.min(4) as f64 - (k.max(4) - 4) as f64))
            .collect();
        let data = &u * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(s)) * v.transpose();
        let y = whitened(&data, 5);
        for k in 0..5 {
            let (row, vk) = (y.row(k).transpose(), v.column(k));
            let sine = (&row - vk * row.dot(&vk)).norm();
            assert!(sine < 1e-10, "row {k}: sine {sine:e}");
        }
    }
}
