//! Subspace separation by (algebraic) GPCA with spectral clustering: project the data to 5 (whitened)
//! dimensions,
//! where n subspaces of dimension <= 4 become (parts of) n hyperplanes; fit one homogeneous degree-n
//! polynomial; its gradient at each point is the normal of that point's hyperplane; cluster with the
//! affinity (b_j^T b_k)^2.
//!
//! Memory: the dense P x P affinity (8 P^2 bytes, squared in place), plus the P x C(n+4, 4) embedded
//! data (at most 126 columns).

use super::{project, spectral};
use crate::deadline::{Deadline, DeadlineExceeded};
use crate::geometry::{nullspace::null_vector, veronese::Veronese};
use nalgebra::DMatrix;

/// Dimension of the space the data are projected to (hyperplanes of dimension 4).
pub const PROJECTION_DIM: usize = 5;

/// Segment the columns of `data` (D x P) into `n` subspaces; labels 0..n-1 by first appearance.
pub fn segment(
    data: &DMatrix<f64>,
    n: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<Vec<usize>, DeadlineExceeded> {
    if n <= 1 {
        return Ok(vec![0; data.ncols()]);
    }
    let normals = normals(data, n);
    deadline.check()?;
    let mut g = normals.tr_mul(&normals);
    g.apply(|v| *v = *v * *v);
    spectral::cluster(g, n, seed, deadline)
}

/// Unit normals (K x P, K = min(5, D, P)) of the fitted degree-n polynomial (least squares over plain
/// monomials) at each point (projected, scaled to unit norm); a point where the gradient vanishes gets a zero normal.
pub fn normals(data: &DMatrix<f64>, n: usize) -> DMatrix<f64> {
    let y = project::unit_columns(project::whitened(data, PROJECTION_DIM));
    let veronese = Veronese::new(y.nrows(), n);
    let mut embedded = DMatrix::zeros(y.ncols(), veronese.dim());
    for (p, col) in y.column_iter().enumerate() {
        embedded.set_row(p, &veronese.embed(col.as_slice()).transpose());
    }
    // Fit in plain monomials (the reference GPCA's least-squares weighting): row nu(y) / s, so the
    // polynomial is sum_m c_m y^m = sum_m (c_m / s_m) nu_m(y) and its gradient is J^T (c / s).
    for mut row in embedded.row_iter_mut() {
        for (v, s) in row.iter_mut().zip(veronese.scales()) {
            *v /= s;
        }
    }
    let (mut c, _) = null_vector(&embedded);
    for (v, s) in c.iter_mut().zip(veronese.scales()) {
        *v /= s;
    }
    let mut out = DMatrix::zeros(y.nrows(), y.ncols());
    for (p, col) in y.column_iter().enumerate() {
        out.set_column(p, &veronese.jacobian(col.as_slice()).tr_mul(&c));
    }
    project::unit_columns(out)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::labels::canonical;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Points on `n` random 4-dim subspaces of R^dim, interleaved.
    pub(crate) fn union_of_subspaces(
        n: usize,
        dim: usize,
        per: usize,
        seed: u64,
    ) -> (DMatrix<f64>, Vec<usize>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let bases: Vec<DMatrix<f64>> = (0..n)
            .map(|_| DMatrix::from_fn(dim, 4, |_, _| rng.gen::<f64>() - 0.5))
            .collect();
        let p = n * per;
        let truth: Vec<usize> = (0..p).map(|i| (i * 7) % n).collect();
        let mut data = DMatrix::zeros(dim, p);
        for (j, &l) in truth.iter().enumerate() {
            let coeffs = nalgebra::DVector::from_fn(4, |_, _| rng.gen::<f64>() - 0.5);
            data.set_column(j, &(&bases[l] * coeffs));
        }
        (data, canonical(&truth))
    }

    #[test]
    fn separates_noise_free_subspaces_exactly() {
        for (n, seed) in [(2, 1), (3, 2)] {
            let (data, truth) = union_of_subspaces(n, 20, 60, seed);
            assert_eq!(
                segment(&data, n, 0, &Deadline::none()).unwrap(),
                truth,
                "n = {n}"
            );
        }
    }
}
