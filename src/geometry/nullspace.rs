//! Null vectors of tall data matrices A (N x M): a QR of A first (the N-sized work), then, on the small
//! triangular factor R, the null vector and the singular values. When R is singular to working
//! precision (exact data) a few steps of inverse iteration find the null vector and only the singular
//! values are computed; otherwise (noisy data, where inverse iteration converges at the often poor
//! rate (sigma_min / sigma_next)^2 per step) one SVD with right vectors gives both.

use nalgebra::{DMatrix, DVector};

/// Inverse-iteration steps that look for an exact null vector before the SVD with vectors.
const EXACT_STEPS: usize = 3;
/// Up to this many columns the SVD with vectors is used at once (the 9 of the 8-point algorithm).
const SMALL: usize = 16;

/// The least-squares null vector of a matrix and its singular values.
#[derive(Debug, Clone)]
pub struct Spectrum {
    /// Unit right singular vector of the smallest singular value.
    pub null_vector: DVector<f64>,
    /// All M singular values, ascending (a wide matrix is padded with zero rows, so some are 0).
    pub ascending: DVector<f64>,
}

/// The smallest right singular vector and all singular values of `a`.
pub fn spectrum(a: &DMatrix<f64>) -> Spectrum {
    spectrum_of_factor(triangular_factor(a))
}

/// The spectrum from R (M x M, upper triangular, A^T A = R^T R).
fn spectrum_of_factor(r: DMatrix<f64>) -> Spectrum {
    if r.ncols() > SMALL {
        if let Some(null_vector) = exact_null_vector(&r) {
            let mut ascending = r.singular_values();
            ascending.as_mut_slice().sort_by(f64::total_cmp);
            return Spectrum {
                null_vector,
                ascending,
            };
        }
    }
    by_svd(r)
}

/// The spectrum of a tall matrix given one row at a time, holding only a block of rows and the
/// triangular factor of those before it: R of [R_prev; block] replaces R_prev as each block fills.
/// For data too large to hold whole (N x M_n^2 Veronese data), and so that a caller can stop between
/// rows. Blocks are max(4 M, 1024) rows (fewer when fewer are announced), so up to 1024 rows this is
/// one QR, as [`spectrum`].
#[derive(Debug, Clone)]
pub struct RowSpectrum {
    r: DMatrix<f64>,
    block: DMatrix<f64>,
    filled: usize,
}

impl RowSpectrum {
    /// An accumulator for about `rows` rows (more are fine) of `cols` entries.
    pub fn new(cols: usize, rows: usize) -> Self {
        let block = (4 * cols).max(1024).min(rows.max(1));
        Self {
            r: DMatrix::zeros(0, cols),
            block: DMatrix::zeros(block, cols),
            filled: 0,
        }
    }

    /// Add one row (its length is the column count).
    pub fn push(&mut self, row: &[f64]) {
        if self.filled == self.block.nrows() {
            self.fold();
        }
        for (c, v) in row.iter().enumerate() {
            self.block[(self.filled, c)] = *v;
        }
        self.filled += 1;
    }

    fn fold(&mut self) {
        let cols = self.block.ncols();
        let mut stacked = DMatrix::zeros(self.r.nrows() + self.filled, cols);
        stacked.rows_mut(0, self.r.nrows()).copy_from(&self.r);
        stacked
            .rows_mut(self.r.nrows(), self.filled)
            .copy_from(&self.block.rows(0, self.filled));
        self.r = stacked.qr().r();
        self.filled = 0;
    }

    /// The smallest right singular vector and all singular values of the rows pushed.
    pub fn finish(mut self) -> Spectrum {
        self.fold();
        let cols = self.r.ncols();
        let mut square = DMatrix::zeros(cols, cols);
        square.rows_mut(0, self.r.nrows()).copy_from(&self.r);
        spectrum_of_factor(square)
    }
}

/// The spectrum of R by one full SVD (values and right vectors).
fn by_svd(r: DMatrix<f64>) -> Spectrum {
    let m = r.ncols();
    let svd = r.svd(false, true);
    let k = svd.singular_values.imin();
    let null_vector = match &svd.v_t {
        Some(v_t) => v_t.row(k).transpose(),
        None => DVector::from_element(m, 1.0 / (m as f64).sqrt()),
    };
    let mut ascending = svd.singular_values;
    ascending.as_mut_slice().sort_by(f64::total_cmp);
    Spectrum {
        null_vector,
        ascending,
    }
}

/// The unit right singular vector of `a` for its smallest singular value, with that value.
pub fn null_vector(a: &DMatrix<f64>) -> (DVector<f64>, f64) {
    let s = spectrum(a);
    (s.null_vector, s.ascending[0])
}

/// R (M x M, upper triangular) with A^T A = R^T R; a wide A is padded with zero rows first.
fn triangular_factor(a: &DMatrix<f64>) -> DMatrix<f64> {
    let cols = a.ncols();
    let mut padded;
    let tall = if a.nrows() >= cols {
        a
    } else {
        padded = DMatrix::zeros(cols, cols);
        padded.rows_mut(0, a.nrows()).copy_from(a);
        &padded
    };
    tall.clone().qr().r()
}

/// The null vector of an R that is singular to working precision: inverse iteration v <- (R^T R)^-1 v
/// with zero pivots raised to eps |R| (so it lands in the null space at once), accepted when |R v|
/// is at the rounding level. None after EXACT_STEPS steps otherwise (R has no exact null space).
fn exact_null_vector(r: &DMatrix<f64>) -> Option<DVector<f64>> {
    let m = r.ncols();
    let scale = r.amax().max(f64::MIN_POSITIVE);
    let floor = f64::EPSILON * scale;
    let tolerance = (4.0 * f64::EPSILON * scale).powi(2) * m as f64;
    let mut solver = r.clone();
    for i in 0..m {
        if solver[(i, i)].abs() < floor {
            solver[(i, i)] = if solver[(i, i)] < 0.0 { -floor } else { floor };
        }
    }
    let mut v = DVector::from_element(m, 1.0 / (m as f64).sqrt());
    for _ in 0..EXACT_STEPS {
        let y = solver.tr_solve_upper_triangular(&v)?;
        let z = solver.solve_upper_triangular(&y)?;
        let norm = z.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        v = z / norm;
        // R v = y / |z| (exactly, up to the raised pivots), so |R v|^2 costs no product.
        if y.norm_squared() / (norm * norm) <= tolerance {
            return Some(v);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_null_vector(rows: usize, v: &DVector<f64>) -> DMatrix<f64> {
        let mut a = DMatrix::from_fn(rows, v.len(), |i, j| {
            ((i * 7 + j * 3) % 11) as f64 - 5.0 + (i as f64).sin()
        });
        for mut row in a.row_iter_mut() {
            let d = row.dot(&v.transpose());
            row -= v.transpose() * d;
        }
        a
    }

    #[test]
    fn finds_exact_null_vector_of_tall_and_wide_matrices() {
        let v = DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]).normalize();
        for rows in [3usize, 4, 30] {
            let (n, s) = null_vector(&with_null_vector(rows, &v));
            assert!(s < 1e-10, "rows={rows}");
            assert!((n.dot(&v).abs() - 1.0).abs() < 1e-10, "rows={rows}");
        }
    }

    #[test]
    fn rows_in_blocks_give_the_spectrum_of_the_whole_matrix() {
        // 2500 rows: two full blocks of 1024 and a remainder.
        let a = DMatrix::from_fn(2500, 6, |i, j| {
            ((i * 13 + j * 5) % 17) as f64 + (i as f64 * 0.3 + j as f64).cos()
        });
        let whole = spectrum(&a);
        let mut rows = RowSpectrum::new(6, 2500);
        for row in a.row_iter() {
            rows.push(row.transpose().as_slice());
        }
        let streamed = rows.finish();
        assert!((streamed.null_vector.dot(&whole.null_vector).abs() - 1.0).abs() < 1e-10);
        assert!((&streamed.ascending - &whole.ascending).amax() < 1e-9 * whole.ascending.amax());
        let (few, _) = null_vector(&with_null_vector(
            3,
            &DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]).normalize(),
        ));
        let mut wide = RowSpectrum::new(4, 3);
        for row in with_null_vector(3, &DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0]).normalize())
            .row_iter()
        {
            wide.push(row.transpose().as_slice());
        }
        assert!((wide.finish().null_vector.dot(&few).abs() - 1.0).abs() < 1e-10);
    }

    #[test]
    fn more_than_small_columns_exact_and_noisy() {
        // 40 columns: past SMALL, so an exact null space goes through inverse iteration and a full
        // rank matrix through the SVD with vectors; both must agree with the SVD of A.
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let v = DVector::from_fn(40, |_, _| rng.gen_range(-1.0..1.0)).normalize();
        let random = DMatrix::from_fn(120, 40, |_, _| rng.gen_range(-1.0..1.0));
        let exact = &random - &random * &v * v.transpose();
        let s = spectrum(&exact);
        assert!((s.null_vector.dot(&v).abs() - 1.0).abs() < 1e-12);
        assert!(s.ascending[0] < 1e-12 * s.ascending[39]);
        let noisy = DMatrix::from_fn(120, 40, |i, j| {
            exact[(i, j)] + 1e-3 * rng.gen_range(-1.0..1.0)
        });
        let s = spectrum(&noisy);
        let svd = noisy.clone().svd(false, true);
        let k = svd.singular_values.imin();
        let truth = svd.v_t.unwrap().row(k).transpose();
        assert!((s.null_vector.dot(&truth).abs() - 1.0).abs() < 1e-10);
        assert!(
            (s.ascending[0] - svd.singular_values[k]).abs() < 1e-12 * svd.singular_values.max()
        );
    }

    #[test]
    fn matches_the_svd_on_a_full_rank_matrix() {
        let a = DMatrix::from_fn(40, 6, |i, j| {
            ((i * 13 + j * 5) % 17) as f64 + (i as f64 * 0.3 + j as f64).cos()
        });
        let s = spectrum(&a);
        let svd = a.clone().svd(false, true);
        let k = svd.singular_values.imin();
        let truth = svd.v_t.unwrap().row(k).transpose();
        assert!((s.null_vector.dot(&truth).abs() - 1.0).abs() < 1e-10);
        assert!((s.ascending[0] - svd.singular_values[k]).abs() < 1e-10);
        assert!(s.ascending.as_slice().windows(2).all(|w| w[0] <= w[1]));
    }
}
