//! Shape-interaction segmentation (Costeira and Kanade's shape interaction matrix, robustified as in
//! Ji, Salzmann and Li's RSIM): project the columns to their top r whitened principal coordinates, scale
//! them to unit length, take the affinity |y_i . y_j|^4 and cluster it spectrally. Points of
//! independent subspaces have y_i . y_j = 0 exactly when r is the rank of the data; the fourth power
//! suppresses the small cross terms that noise and partly dependent motions leave.
//!
//! r is not fixed: a rigid motion's trajectories span between 2 (e.g. a translating plane) and 4
//! dimensions, so every r in [2n, 4n] is tried and the one whose normalised affinity separates n
//! clusters best (the largest relative gap between the n-th and (n+1)-th eigenvalues) is kept. Ranks
//! above the data's numerical rank are not tried: their extra whitened directions would be rounding
//! noise at unit weight.
//!
//! Memory: one P x P affinity at a time (8 P^2 bytes, as LSA's), plus O(P r) for the coordinates.

use super::{project, spectral};
use crate::deadline::{Deadline, DeadlineExceeded};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Fewest dimensions per motion tried (a planar or purely translating motion spans 2).
pub const MIN_DIMS_PER_MOTION: usize = 2;
/// Most dimensions per motion tried (a general rigid motion spans 4).
pub const MAX_DIMS_PER_MOTION: usize = 4;
/// Singular values below this fraction of the largest are rounding, not data.
const RANK_TOLERANCE: f64 = 1e-9;
/// Ritz residual of the eigenvalues compared across ranks: their error is of the order of its square
/// (1e-12), far below any gap that decides between two ranks.
const GAP_TOLERANCE: f64 = 1e-6;

/// Segment the columns of `data` (D x P) into `n` subspaces; labels 0..n-1 by first appearance.
/// Deterministic for a given `seed`.
pub fn segment(
    data: &DMatrix<f64>,
    n: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<Vec<usize>, DeadlineExceeded> {
    if n <= 1 {
        return Ok(vec![0; data.ncols()]);
    }
    let coordinates = principal_coordinates(data, MAX_DIMS_PER_MOTION * n);
    let r = best_rank(&coordinates, n, seed, deadline)?;
    spectral::cluster(
        interaction(&coordinates.rows(0, r).into_owned()),
        n,
        seed,
        deadline,
    )
}

/// The rank in [2n, 4n], clipped to the rows of `coordinates` (the output of
/// [`principal_coordinates`]), whose shape-interaction affinity has the largest relative eigengap at n
/// (the lowest such rank on ties). One P x P affinity at a time: each is dropped once its gap is known.
fn best_rank(
    coordinates: &DMatrix<f64>,
    n: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<usize, DeadlineExceeded> {
    let ranks = (MIN_DIMS_PER_MOTION * n).min(coordinates.nrows())..=coordinates.nrows();
    let mut best: Option<(f64, usize)> = None;
    for r in ranks {
        deadline.check()?;
        let gap = relative_gap(
            interaction(&coordinates.rows(0, r).into_owned()),
            n,
            seed,
            deadline,
        )?;
        if best.is_none_or(|(g, _)| gap > g) {
            best = Some((gap, r));
        }
    }
    Ok(best.map_or(coordinates.nrows(), |(_, r)| r))
}

/// The whitened principal coordinates (rows of V^T, descending singular values) of `data`, at most
/// `max` of them and only those of singular values above [`RANK_TOLERANCE`] times the largest.
fn principal_coordinates(data: &DMatrix<f64>, max: usize) -> DMatrix<f64> {
    let svd = data.clone().svd(false, true);
    let largest = svd.singular_values.max();
    let rank = svd
        .singular_values
        .iter()
        .filter(|&&s| s > RANK_TOLERANCE * largest)
        .count()
        .clamp(1, max.max(1));
    match svd.v_t {
        Some(v_t) => v_t.rows(0, rank.min(v_t.nrows())).into_owned(),
        None => project::whitened(data, rank),
    }
}

/// |y_i . y_j|^4 over the unit columns y of the principal coordinates `coordinates` (r x P), built in
/// place (one P x P matrix).
pub fn interaction(coordinates: &DMatrix<f64>) -> DMatrix<f64> {
    let y = project::unit_columns(coordinates.clone());
    let mut affinity = y.tr_mul(&y);
    affinity.apply(|c| *c = (*c * *c) * (*c * *c));
    affinity
}

/// (theta_n - theta_{n+1}) / theta_n for the eigenvalues theta of D^-1/2 A D^-1/2, descending.
fn relative_gap(
    affinity: DMatrix<f64>,
    n: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<f64, DeadlineExceeded> {
    let normalized = spectral::normalized_affinity(affinity);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let values =
        spectral::top_eigenpairs(&normalized, n + 1, GAP_TOLERANCE, &mut rng, deadline)?.values;
    Ok(match (values.get(n - 1), values.get(n)) {
        (Some(&a), Some(&b)) if a > 0.0 => (a - b) / a,
        _ => 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::labels::canonical;
    use crate::multi_frame::gpca::tests::union_of_subspaces;
    use rand::Rng;
    use rand_distr::StandardNormal;

    /// `per` points on each of `n` random `dim`-dimensional subspaces of R^20, labels interleaved.
    fn subspaces_of_dim(n: usize, dim: usize, per: usize, seed: u64) -> (DMatrix<f64>, Vec<usize>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let bases: Vec<DMatrix<f64>> = (0..n)
            .map(|_| DMatrix::from_fn(20, dim, |_, _| rng.sample(StandardNormal)))
            .collect();
        let truth: Vec<usize> = (0..n * per).map(|i| i % n).collect();
        let mut data = DMatrix::zeros(20, n * per);
        for (j, &l) in truth.iter().enumerate() {
            let coeffs = DMatrix::from_fn(dim, 1, |_, _| rng.sample(StandardNormal));
            data.set_column(j, &(&bases[l] * coeffs).column(0));
        }
        (data, canonical(&truth))
    }

    #[test]
    fn separates_noise_free_subspaces_exactly() {
        for (n, seed) in [(2, 3), (3, 4)] {
            let (data, truth) = union_of_subspaces(n, 20, 60, seed);
            assert_eq!(
                segment(&data, n, 0, &Deadline::none()).unwrap(),
                truth,
                "n = {n}"
            );
        }
    }

    #[test]
    fn picks_the_rank_of_the_data() {
        // Three 2-dim subspaces: rank 6 = 2n (higher ranks are rounding and not tried); three 4-dim
        // ones: rank 12 = 4n (the gap picks it: every lower rank leaves directions out).
        for (dim, rank) in [(2, 6), (4, 12)] {
            let (data, truth) = subspaces_of_dim(3, dim, 40, 7);
            let coordinates = principal_coordinates(&data, 12);
            let r = best_rank(&coordinates, 3, 0, &Deadline::none()).unwrap();
            assert_eq!(r, rank, "subspaces of dimension {dim}");
            assert_eq!(segment(&data, 3, 0, &Deadline::none()).unwrap(), truth);
        }
    }

    #[test]
    fn noisy_subspaces_lose_few_points() {
        // Noise of 1% of the coordinates' scale: at most 2% of the 180 points mislabelled.
        let (mut data, truth) = subspaces_of_dim(3, 4, 60, 11);
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let scale = data.norm() / (data.len() as f64).sqrt();
        data.apply(|v| *v += 0.01 * scale * rng.sample::<f64, _>(StandardNormal));
        let labels: Vec<i64> = segment(&data, 3, 0, &Deadline::none())
            .unwrap()
            .iter()
            .map(|&l| l as i64)
            .collect();
        let error = crate::eval::misclassification(&labels, &truth);
        assert!(error <= 0.02, "{:.2}% mislabelled", 100.0 * error);
    }

    #[test]
    fn affinity_is_one_on_the_diagonal_and_symmetric() {
        let (data, _) = union_of_subspaces(2, 12, 30, 5);
        let a = interaction(&project::whitened(&data, 8));
        assert!((0..a.nrows()).all(|i| (a[(i, i)] - 1.0).abs() < 1e-9));
        assert!((&a - a.transpose()).amax() < 1e-12);
        assert!(a.iter().all(|&v| (0.0..=1.0 + 1e-12).contains(&v)));
    }
}
