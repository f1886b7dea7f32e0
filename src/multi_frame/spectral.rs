//! Normalised spectral clustering (Ng, Jordan and Weiss): L = D^-1/2 A D^-1/2, its top-n eigenvectors by
//! a restarted block Krylov method with Rayleigh–Ritz (no full P x P eigendecomposition), rows scaled to
//! unit length, then k-means++ with 10 seeded restarts.
//!
//! Memory: the one P x P affinity the caller hands over (normalised in place), plus O(P (6n + 24)) for
//! the Krylov basis. The deadline is checked between Krylov restarts, between blocks of the basis and
//! between k-means restarts and Lloyd iterations.

use crate::deadline::{Deadline, DeadlineExceeded};
use crate::geometry::eigen::symmetric_eigen;
use crate::labels::canonical;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Number of k-means++ restarts; the partition of least within-cluster energy wins.
pub const KMEANS_RESTARTS: usize = 10;
/// Lloyd iterations per restart at most.
const KMEANS_MAX_ITERATIONS: usize = 100;
/// Matrices up to this size are decomposed fully (cheaper than building a Krylov basis).
const DIRECT_LIMIT: usize = 48;
/// Krylov restarts at most.
const MAX_RESTARTS: usize = 60;
/// Convergence of the clustering's eigenvectors: residual |L y - theta y| of every wanted Ritz pair
/// below this (the eigenvalues of L are at most 1).
const RESIDUAL_TOLERANCE: f64 = 1e-9;

/// Cluster P items with the symmetric non-negative affinity `affinity` (P x P, consumed: it is
/// normalised in place) into `n` groups; labels 0..n-1 by first appearance. Deterministic for a given
/// `seed`.
pub fn cluster(
    affinity: DMatrix<f64>,
    n: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<Vec<usize>, DeadlineExceeded> {
    Ok(embed_and_cluster(affinity, n, n, seed, deadline)?.0)
}

/// [`cluster`], also returning the n + 1 largest eigenvalues of the normalised affinity, descending
/// (how cleanly the affinity splits into n groups: see `motions::choose`). The embedding is the same n
/// eigenvectors; the eigensolver runs on one more.
pub fn cluster_with_spectrum(
    affinity: DMatrix<f64>,
    n: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<(Vec<usize>, Vec<f64>), DeadlineExceeded> {
    embed_and_cluster(affinity, n, n + 1, seed, deadline)
}

/// [`cluster`] of an affinity the caller keeps: the normalisation is applied within each product
/// instead of in place ([`NormalizedView`]), so no second P x P matrix is made. The labels can differ
/// from [`cluster`]'s of a copy only by rounding in the eigenvectors.
pub fn cluster_kept(
    affinity: &DMatrix<f64>,
    n: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<Vec<usize>, DeadlineExceeded> {
    Ok(embed_and_cluster_with(&NormalizedView::new(affinity), n, n, seed, deadline)?.0)
}

/// [`cluster_with_spectrum`] of an affinity the caller keeps, as [`cluster_kept`].
pub fn cluster_kept_with_spectrum(
    affinity: &DMatrix<f64>,
    n: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<(Vec<usize>, Vec<f64>), DeadlineExceeded> {
    embed_and_cluster_with(&NormalizedView::new(affinity), n, n + 1, seed, deadline)
}

/// D^-1/2 A D^-1/2 of a borrowed symmetric affinity A (D = diag of its row sums; rows of zero degree
/// map to zero), applied as D^-1/2 (A (D^-1/2 X)).
struct NormalizedView<'a> {
    affinity: &'a DMatrix<f64>,
    inv_sqrt: DVector<f64>,
}

impl<'a> NormalizedView<'a> {
    fn new(affinity: &'a DMatrix<f64>) -> Self {
        let inv_sqrt = DVector::from_vec(inverse_sqrt_degrees(affinity));
        Self { affinity, inv_sqrt }
    }

    /// D^-1/2 X, row by row.
    fn scaled(&self, mut x: DMatrix<f64>) -> DMatrix<f64> {
        for (i, mut row) in x.row_iter_mut().enumerate() {
            row *= self.inv_sqrt[i];
        }
        x
    }
}

impl SymmetricOperator for NormalizedView<'_> {
    fn dim(&self) -> usize {
        self.affinity.nrows()
    }

    fn apply(&self, v: &DVector<f64>) -> DVector<f64> {
        let scaled = v.component_mul(&self.inv_sqrt);
        (self.affinity * scaled).component_mul(&self.inv_sqrt)
    }

    fn apply_block(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        self.scaled(self.affinity * self.scaled(x.clone()))
    }
}

/// The top `k` >= n eigenpairs of the normalised affinity, k-means of the row-normalised first n.
fn embed_and_cluster(
    affinity: DMatrix<f64>,
    n: usize,
    k: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<(Vec<usize>, Vec<f64>), DeadlineExceeded> {
    embed_and_cluster_with(&normalized_affinity(affinity), n, k, seed, deadline)
}

/// The top `k` >= n eigenpairs of the normalised affinity `normalized`, k-means of the
/// row-normalised first n.
fn embed_and_cluster_with(
    normalized: &impl SymmetricOperator,
    n: usize,
    k: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<(Vec<usize>, Vec<f64>), DeadlineExceeded> {
    let p = normalized.dim();
    if n <= 1 || p <= n {
        let labels = (0..p)
            .map(|i| if n <= 1 { 0 } else { i })
            .collect::<Vec<_>>();
        return Ok((canonical(&labels), Vec::new()));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pairs = top_eigenpairs(normalized, k, RESIDUAL_TOLERANCE, &mut rng, deadline)?;
    let mut embedding = pairs.vectors.columns(0, n).into_owned();
    for mut row in embedding.row_iter_mut() {
        let norm = row.norm();
        if norm > 0.0 {
            row /= norm;
        }
    }
    let labels = canonical(&kmeans(&embedding, n, &mut rng, deadline)?);
    Ok((labels, pairs.values))
}

/// D^-1/2 A D^-1/2 with D = diag of row sums, in place; rows of zero degree stay zero. The affinity
/// is symmetric, so the row sums are taken as column sums (the same numbers in the same order, read
/// contiguously: reading rows of a 5000 x 5000 column-major matrix took 0.4 s).
pub fn normalized_affinity(mut affinity: DMatrix<f64>) -> DMatrix<f64> {
    let inv_sqrt = inverse_sqrt_degrees(&affinity);
    for (j, mut column) in affinity.column_iter_mut().enumerate() {
        for (i, v) in column.iter_mut().enumerate() {
            *v = *v * inv_sqrt[i] * inv_sqrt[j];
        }
    }
    affinity
}

/// 1 / sqrt(d) for each degree d of a symmetric affinity (0 where d is 0), the degrees taken as
/// column sums (see [`normalized_affinity`]).
fn inverse_sqrt_degrees(affinity: &DMatrix<f64>) -> Vec<f64> {
    affinity
        .column_iter()
        .map(|c| inverse_sqrt(c.sum()))
        .collect()
}

/// 1 / sqrt(d) of a degree d, 0 where d is 0 (a track with no affinity).
fn inverse_sqrt(d: f64) -> f64 {
    if d > 0.0 {
        1.0 / d.sqrt()
    } else {
        0.0
    }
}

/// [`cluster_kept`] of the principal submatrix of `affinity` on the rows and columns `members`
/// (labels per member), without copying it ([`RestrictedView`]).
pub fn cluster_restricted(
    affinity: &DMatrix<f64>,
    members: &[usize],
    n: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<Vec<usize>, DeadlineExceeded> {
    let view = RestrictedView::new(affinity, members);
    Ok(embed_and_cluster_with(&view, n, n, seed, deadline)?.0)
}

/// D^-1/2 A_S D^-1/2 of the principal submatrix A_S of a borrowed symmetric affinity on `members`
/// (D = diag of A_S's column sums, zero degrees mapping to zero), applied without copying A_S.
struct RestrictedView<'a> {
    affinity: &'a DMatrix<f64>,
    members: &'a [usize],
    inv_sqrt: Vec<f64>,
}

impl<'a> RestrictedView<'a> {
    fn new(affinity: &'a DMatrix<f64>, members: &'a [usize]) -> Self {
        let inv_sqrt = members
            .iter()
            .map(|&b| {
                let column = affinity.column(b);
                inverse_sqrt(members.iter().map(|&a| column[a]).sum())
            })
            .collect();
        Self {
            affinity,
            members,
            inv_sqrt,
        }
    }
}

impl SymmetricOperator for RestrictedView<'_> {
    fn dim(&self) -> usize {
        self.members.len()
    }

    fn apply(&self, v: &DVector<f64>) -> DVector<f64> {
        let block = self.apply_block(&DMatrix::from_column_slice(v.len(), 1, v.as_slice()));
        DVector::from_column_slice(block.as_slice())
    }

    fn apply_block(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        let (m, k) = (self.members.len(), x.ncols());
        let mut y = DMatrix::zeros(m, k);
        for (b, &mb) in self.members.iter().enumerate() {
            let column = self.affinity.column(mb);
            for c in 0..k {
                let xb = x[(b, c)] * self.inv_sqrt[b];
                for (a, &ma) in self.members.iter().enumerate() {
                    y[(a, c)] += column[ma] * xb;
                }
            }
        }
        for c in 0..k {
            for a in 0..m {
                y[(a, c)] *= self.inv_sqrt[a];
            }
        }
        y
    }
}

/// A symmetric linear map on R^p, applied to vectors and to blocks of them.
pub trait SymmetricOperator {
    /// The dimension p.
    fn dim(&self) -> usize;
    /// M v.
    fn apply(&self, v: &DVector<f64>) -> DVector<f64>;
    /// M X for a block X (p x b).
    fn apply_block(&self, x: &DMatrix<f64>) -> DMatrix<f64>;
}

impl SymmetricOperator for DMatrix<f64> {
    fn dim(&self) -> usize {
        self.nrows()
    }

    fn apply(&self, v: &DVector<f64>) -> DVector<f64> {
        self * v
    }

    fn apply_block(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        self * x
    }
}

/// Eigenvalues, descending, and their orthonormal eigenvectors as columns.
#[derive(Debug, Clone)]
pub struct EigenPairs {
    /// The eigenvalues.
    pub values: Vec<f64>,
    /// The eigenvectors (p x k).
    pub vectors: DMatrix<f64>,
}

/// Ritz pairs of a basis, and the largest of their residuals |M y - theta y|.
struct Ritz {
    pairs: EigenPairs,
    residual: f64,
}

/// The `k` largest (algebraic) eigenvalues of the symmetric operator `m`, descending, with orthonormal
/// eigenvectors as columns. Small operators are decomposed directly; larger ones by restarted block
/// Krylov iteration with Rayleigh–Ritz, started from a seeded Gaussian block, until every residual
/// |m y - theta y| is below `tolerance` (or after a fixed number of restarts). Memory O(p (6k + 24))
/// beyond the operator; the deadline is checked between restarts and between blocks of the basis.
pub fn top_eigenpairs(
    m: &impl SymmetricOperator,
    k: usize,
    tolerance: f64,
    rng: &mut ChaCha8Rng,
    deadline: &Deadline,
) -> Result<EigenPairs, DeadlineExceeded> {
    let p = m.dim();
    let k = k.min(p);
    if p <= DIRECT_LIMIT {
        let identity = DMatrix::identity(p, p);
        return Ok(ritz_pairs(&identity, &m.apply_block(&identity), k).pairs);
    }
    let dim = (6 * k + 24).min(p);
    let mut block = DMatrix::from_fn(p, k, |_, _| rng.sample::<f64, _>(StandardNormal));
    let start = DMatrix::identity(p, k);
    let mut best = ritz_pairs(&start, &m.apply_block(&start), k).pairs;
    for _ in 0..MAX_RESTARTS {
        deadline.check()?;
        let basis = krylov_basis(m, &block, dim, rng, deadline)?;
        let Ritz { pairs, residual } =
            ritz_pairs(&basis, &apply_in_chunks(m, &basis, deadline)?, k);
        block = pairs.vectors.clone();
        best = pairs;
        if residual < tolerance {
            break;
        }
    }
    Ok(best)
}

/// An orthonormal basis (P x dim) of the block Krylov space [X, M X, M^2 X, ...], orthogonalised twice
/// (classical Gram–Schmidt with reorthogonalisation); exhausted directions are replaced by random ones.
fn krylov_basis(
    m: &impl SymmetricOperator,
    start: &DMatrix<f64>,
    dim: usize,
    rng: &mut ChaCha8Rng,
    deadline: &Deadline,
) -> Result<DMatrix<f64>, DeadlineExceeded> {
    let p = m.dim();
    let mut basis = DMatrix::zeros(p, dim);
    let mut filled = 0;
    let mut pending: Vec<DVector<f64>> = start.column_iter().map(|c| c.into_owned()).collect();
    while filled < dim {
        deadline.check()?;
        let mut next = Vec::new();
        for v in pending {
            if filled == dim {
                break;
            }
            let q = orthogonalize(&basis, filled, v).or_else(|| {
                orthogonalize(
                    &basis,
                    filled,
                    DVector::from_fn(p, |_, _| rng.sample(StandardNormal)),
                )
            });
            if let Some(q) = q {
                basis.set_column(filled, &q);
                next.push(m.apply(&q));
                filled += 1;
            }
        }
        pending = next;
        if pending.is_empty() {
            pending.push(DVector::from_fn(p, |_, _| rng.sample(StandardNormal)));
        }
    }
    Ok(basis)
}

/// `v` made orthogonal to the first `filled` columns of `basis` (twice) and unit; None if it vanishes.
fn orthogonalize(basis: &DMatrix<f64>, filled: usize, mut v: DVector<f64>) -> Option<DVector<f64>> {
    let original = v.norm();
    if original == 0.0 || !original.is_finite() {
        return None;
    }
    let q = basis.columns(0, filled);
    for _ in 0..2 {
        let coeffs = q.tr_mul(&v);
        v -= q * coeffs;
    }
    let norm = v.norm();
    (norm > 1e-10 * original).then(|| v / norm)
}

/// Columns per product in [`apply_in_chunks`] (more than nalgebra's small-matrix threshold of 5, so
/// every chunk takes the same blocked product as the whole, with the same rounding).
const CHUNK_COLUMNS: usize = 12;

/// M X, a chunk of [`CHUNK_COLUMNS`] columns at a time (the last chunk takes the remainder) with the
/// deadline checked between chunks: one product of a 5000 x 5000 affinity with a whole Krylov basis
/// takes about a second.
fn apply_in_chunks(
    m: &impl SymmetricOperator,
    x: &DMatrix<f64>,
    deadline: &Deadline,
) -> Result<DMatrix<f64>, DeadlineExceeded> {
    let cols = x.ncols();
    let mut out = DMatrix::zeros(m.dim(), cols);
    let mut start = 0;
    while start < cols {
        deadline.check()?;
        let len = if cols - start < 2 * CHUNK_COLUMNS {
            cols - start
        } else {
            CHUNK_COLUMNS
        };
        out.columns_mut(start, len)
            .copy_from(&m.apply_block(&x.columns(start, len).into_owned()));
        start += len;
    }
    Ok(out)
}

/// Rayleigh–Ritz on the orthonormal `basis` with `mq` = M basis: the top `k` Ritz pairs of M and the
/// largest residual norm |M y - theta y| among them.
fn ritz_pairs(basis: &DMatrix<f64>, mq: &DMatrix<f64>, k: usize) -> Ritz {
    let mut t = basis.tr_mul(mq);
    t = (&t + t.transpose()) * 0.5;
    let eig = symmetric_eigen(t);
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let k = k.min(order.len());
    let mut values = Vec::with_capacity(k);
    let mut vectors = DMatrix::zeros(basis.nrows(), k);
    let mut residual: f64 = 0.0;
    for (col, &i) in order.iter().take(k).enumerate() {
        let s = eig.eigenvectors.column(i);
        let y = basis * s;
        let r = mq * s - &y * eig.eigenvalues[i];
        residual = residual.max(r.norm());
        values.push(eig.eigenvalues[i]);
        vectors.set_column(col, &y);
    }
    Ritz {
        pairs: EigenPairs { values, vectors },
        residual,
    }
}

/// k-means of the rows of `points` into `k` clusters: k-means++ seeding, Lloyd iterations, best of
/// [`KMEANS_RESTARTS`] restarts by within-cluster sum of squares (ties keep the earlier restart).
pub fn kmeans(
    points: &DMatrix<f64>,
    k: usize,
    rng: &mut ChaCha8Rng,
    deadline: &Deadline,
) -> Result<Vec<usize>, DeadlineExceeded> {
    let mut best: Option<(f64, Vec<usize>)> = None;
    for _ in 0..KMEANS_RESTARTS {
        deadline.check()?;
        let (energy, labels) = lloyd(points, kmeans_pp(points, k, rng), deadline)?;
        if best.as_ref().is_none_or(|(e, _)| energy < *e) {
            best = Some((energy, labels));
        }
    }
    Ok(best
        .map(|(_, l)| l)
        .unwrap_or_else(|| vec![0; points.nrows()]))
}

/// k-means++ seeding: the first centre uniformly, each next one with probability proportional to the
/// squared distance to the nearest chosen centre.
fn kmeans_pp(points: &DMatrix<f64>, k: usize, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
    let p = points.nrows();
    let mut centres = DMatrix::zeros(k, points.ncols());
    centres.set_row(0, &points.row(rng.gen_range(0..p)));
    let mut nearest: Vec<f64> = (0..p)
        .map(|i| (points.row(i) - centres.row(0)).norm_squared())
        .collect();
    for c in 1..k {
        let total: f64 = nearest.iter().sum();
        let pick = if total > 0.0 {
            let mut target = rng.gen::<f64>() * total;
            nearest.iter().position(|&d| {
                target -= d;
                target <= 0.0 && d > 0.0
            })
        } else {
            None
        }
        .unwrap_or_else(|| rng.gen_range(0..p));
        centres.set_row(c, &points.row(pick));
        for (i, d) in nearest.iter_mut().enumerate() {
            *d = d.min((points.row(i) - centres.row(c)).norm_squared());
        }
    }
    centres
}

/// Lloyd iterations from `centres` until the assignment is stable; (energy, labels). An emptied cluster
/// is re-seeded at the point farthest from its centre.
fn lloyd(
    points: &DMatrix<f64>,
    mut centres: DMatrix<f64>,
    deadline: &Deadline,
) -> Result<(f64, Vec<usize>), DeadlineExceeded> {
    let (p, k) = (points.nrows(), centres.nrows());
    let mut labels = vec![usize::MAX; p];
    let mut energy = f64::INFINITY;
    for _ in 0..KMEANS_MAX_ITERATIONS {
        deadline.check()?;
        let (new_labels, distances) = assign(points, &centres);
        energy = distances.iter().sum();
        if new_labels == labels {
            break;
        }
        labels = new_labels;
        let mut sums = DMatrix::zeros(k, points.ncols());
        let mut counts = vec![0usize; k];
        for (i, &l) in labels.iter().enumerate() {
            let mut row = sums.row_mut(l);
            row += points.row(i);
            counts[l] += 1;
        }
        for c in 0..k {
            if counts[c] > 0 {
                centres.set_row(c, &(sums.row(c) / counts[c] as f64));
            } else {
                let far = (0..p)
                    .max_by(|&a, &b| distances[a].total_cmp(&distances[b]))
                    .unwrap_or(0);
                centres.set_row(c, &points.row(far));
            }
        }
    }
    Ok((energy, labels))
}

/// Nearest centre of every row and the squared distance to it (ties go to the lower centre index).
fn assign(points: &DMatrix<f64>, centres: &DMatrix<f64>) -> (Vec<usize>, Vec<f64>) {
    points
        .row_iter()
        .map(|row| {
            (0..centres.nrows())
                .map(|c| (c, (row - centres.row(c)).norm_squared()))
                .fold(
                    (0, f64::INFINITY),
                    |best, cur| if cur.1 < best.1 { cur } else { best },
                )
        })
        .unzip()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noisy_blocks(sizes: &[usize], seed: u64) -> (DMatrix<f64>, Vec<usize>) {
        let truth: Vec<usize> = sizes
            .iter()
            .enumerate()
            .flat_map(|(b, &s)| std::iter::repeat_n(b, s))
            .collect();
        // Interleave so the blocks are not contiguous.
        let order: Vec<usize> = {
            let mut o: Vec<usize> = (0..truth.len()).collect();
            o.sort_by_key(|&i| (i * 7919) % truth.len());
            o
        };
        let truth: Vec<usize> = order.iter().map(|&i| truth[i]).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let p = truth.len();
        let mut a = DMatrix::zeros(p, p);
        for i in 0..p {
            for j in 0..=i {
                let base = if truth[i] == truth[j] { 0.8 } else { 0.0 };
                let v = base + 0.15 * rng.gen::<f64>();
                a[(i, j)] = v;
                a[(j, i)] = v;
            }
        }
        (a, canonical(&truth))
    }

    #[test]
    fn recovers_noisy_blocks_exactly() {
        for (sizes, seed) in [
            (vec![40, 60], 1),
            (vec![30, 50, 70], 2),
            (vec![20, 25, 30, 35], 3),
        ] {
            let (a, truth) = noisy_blocks(&sizes, seed);
            assert_eq!(
                cluster(a, sizes.len(), 7, &Deadline::none()).unwrap(),
                truth,
                "sizes {sizes:?}"
            );
        }
    }

    #[test]
    fn a_kept_affinity_clusters_as_a_consumed_one_and_is_left_as_it_was() {
        for (sizes, seed) in [(vec![40, 60], 1), (vec![30, 50, 70], 2)] {
            let (a, truth) = noisy_blocks(&sizes, seed);
            let kept = a.clone();
            let labels = cluster_kept(&kept, sizes.len(), 7, &Deadline::none()).unwrap();
            assert_eq!(labels, truth, "sizes {sizes:?}");
            assert_eq!(kept, a);
        }
        // The view applies D^-1/2 A D^-1/2 as the normalised matrix does.
        let (a, _) = noisy_blocks(&[20, 30], 5);
        let x = DMatrix::from_fn(50, 3, |i, j| (i * 3 + j) as f64 / 7.0 - 10.0);
        let view = NormalizedView::new(&a).apply_block(&x);
        let whole = normalized_affinity(a.clone()) * &x;
        assert!((view - whole).amax() < 1e-12);
    }

    #[test]
    fn a_restricted_view_clusters_the_submatrix_it_reads() {
        // Blocks of 30, 40 and 50; the members are the tracks of the last two, in index order.
        let (a, truth) = noisy_blocks(&[30, 40, 50], 6);
        let members: Vec<usize> = (0..a.nrows()).filter(|&i| truth[i] != truth[0]).collect();
        let labels = cluster_restricted(&a, &members, 2, 7, &Deadline::none()).unwrap();
        let expected: Vec<usize> = members.iter().map(|&i| truth[i]).collect();
        assert_eq!(canonical(&labels), canonical(&expected));
        // The view applies the normalised submatrix.
        let m = members.len();
        let sub = DMatrix::from_fn(m, m, |i, j| a[(members[i], members[j])]);
        let x = DMatrix::from_fn(m, 3, |i, j| (i * 3 + j) as f64 / 7.0 - 10.0);
        let view = RestrictedView::new(&a, &members);
        let whole = normalized_affinity(sub) * &x;
        assert!((view.apply_block(&x) - &whole).amax() < 1e-12);
        let v = DVector::from_fn(m, |i, _| i as f64 - 3.0);
        let column = DMatrix::from_column_slice(m, 1, v.as_slice());
        assert_eq!(
            view.apply(&v).as_slice(),
            view.apply_block(&column).as_slice()
        );
    }

    #[test]
    fn clustering_is_deterministic() {
        let (a, _) = noisy_blocks(&[50, 50, 50], 4);
        let none = Deadline::none();
        let first = cluster(a.clone(), 3, 11, &none).unwrap();
        for _ in 0..3 {
            assert_eq!(cluster(a.clone(), 3, 11, &none).unwrap(), first);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let points = DMatrix::from_fn(90, 2, |i, _| (i / 30) as f64 * 10.0 + rng.gen::<f64>());
        let k1 = kmeans(&points, 3, &mut ChaCha8Rng::seed_from_u64(5), &none).unwrap();
        let k2 = kmeans(&points, 3, &mut ChaCha8Rng::seed_from_u64(5), &none).unwrap();
        assert_eq!(k1, k2);
        assert_eq!(
            canonical(&k1),
            canonical(&(0..90).map(|i| i / 30).collect::<Vec<_>>())
        );
    }

    #[test]
    fn a_product_in_chunks_has_the_rounding_of_the_whole() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let m = DMatrix::from_fn(300, 300, |_, _| rng.gen::<f64>() - 0.5);
        for cols in [3, 30, 48] {
            let x = DMatrix::from_fn(300, cols, |_, _| rng.gen::<f64>() - 0.5);
            let chunked = apply_in_chunks(&m, &x, &Deadline::none()).unwrap();
            assert_eq!(chunked, &m * &x, "{cols} columns");
        }
    }

    #[test]
    fn krylov_eigenpairs_match_a_full_decomposition() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let b = DMatrix::from_fn(200, 200, |_, _| rng.gen::<f64>() - 0.5);
        let m = (&b + b.transpose()) * 0.5;
        let EigenPairs { values, vectors } =
            top_eigenpairs(&m, 4, RESIDUAL_TOLERANCE, &mut rng, &Deadline::none()).unwrap();
        let full = symmetric_eigen(m.clone());
        let mut all: Vec<f64> = full.eigenvalues.iter().copied().collect();
        all.sort_by(|a, b| b.total_cmp(a));
        for (v, w) in values.iter().zip(&all) {
            assert!((v - w).abs() < 1e-8, "{v} vs {w}");
        }
        for (c, v) in vectors.column_iter().zip(&values) {
            assert!((&m * c - c * *v).norm() < 1e-8);
        }
    }
}
