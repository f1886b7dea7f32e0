//! Projective factorisation of one rigid motion (Sturm and Triggs): depths initialised from the
//! fundamental matrices and epipoles of every frame against frame 0, then refined by iterating
//! "balance W, truncate W to rank 4, read the depths back" while the relative rank-4 residual falls.
//! Works in the (Hartley-normalised) homogeneous coordinates it is given.
//!
//! Memory is linear in the size of the motion's 3F x P measurement matrix W: no matrix has two request
//! dimensions unless one of them is at most [`DENSE_SIDE`] (the initial rank-4 basis comes from the
//! Gram matrix of W's shorter side when that side is short, else from a block Krylov method on W W^T
//! applied as W (W^T x)). The deadline is checked between frames of the initial depths, inside the
//! Krylov method, and between refinement iterations (each of which is linear in the size of W).

use super::spectral::{top_eigenpairs, SymmetricOperator};
use crate::deadline::{Deadline, DeadlineExceeded};
use crate::geometry::eigen::top_eigenvectors;
use crate::geometry::fundamental::{epipoles, linear_fundamental, project_rank2};
use nalgebra::{DMatrix, DVector, Matrix3x4, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Refinement iterations at most.
pub const MAX_ITERATIONS: usize = 30;
/// Stop when an iteration lowers the relative residual by less than this fraction.
const MIN_RELATIVE_GAIN: f64 = 1e-3;
/// Below this relative residual the factorisation is exact to rounding.
const EXACT_RESIDUAL: f64 = 1e-13;
/// Rank of a rigid motion's scaled measurement matrix.
const RANK: usize = 4;
/// Subspace iterations per refinement step (warm-started from the previous step's basis).
const SUBSPACE_STEPS: usize = 3;
/// Largest side of W whose Gram matrix is formed and decomposed densely (a 192 x 192 matrix).
pub const DENSE_SIDE: usize = 192;
/// Convergence of the Krylov basis, relative to |W|_F^2 (the trace of W W^T).
const KRYLOV_TOLERANCE: f64 = 1e-10;
/// Frames between deadline checks while initialising depths.
const FRAMES_PER_CHECK: usize = 256;

/// The projective factorisation of one motion: lambda_fp x_fp = P_f X_p up to the rank-4 residual.
#[derive(Debug, Clone, PartialEq)]
pub struct Factorization {
    /// Projective depths, frames x points (balanced: per-frame and per-point scales are a gauge).
    pub depths: DMatrix<f64>,
    /// One 3x4 camera per frame, in the coordinates of the input points; stacked (3F x 4) their columns
    /// are orthonormal (the top-4 left singular vectors of W).
    pub cameras: Vec<Matrix3x4<f64>>,
    /// Homogeneous structure, 4 x points.
    pub structure: DMatrix<f64>,
    /// |W - W_4|_F / |W|_F of the balanced depth-scaled measurement matrix W.
    pub residual: f64,
    /// Refinement iterations run.
    pub iterations: usize,
}

/// Factorise the trajectories `points[f][p]` (homogeneous, frames x points of one motion).
pub fn factorize(
    points: &[Vec<Vector3<f64>>],
    deadline: &Deadline,
) -> Result<Factorization, DeadlineExceeded> {
    let norms = squared_norms(points);
    let mut depths = initial_depths(points, deadline)?;
    balance(&norms, &mut depths);
    let w = measurement(points, &depths);
    let mut basis = top_left_vectors(&w, deadline)?;
    let mut best = fit(points, &depths, &w, &basis);
    let mut iterations = 0;
    while iterations < MAX_ITERATIONS && best.residual > EXACT_RESIDUAL {
        deadline.check()?;
        iterations += 1;
        let mut next = read_depths(points, &norms, &best);
        balance(&norms, &mut next);
        let w = measurement(points, &next);
        basis = subspace_steps(&w, basis);
        let candidate = fit(points, &next, &w, &basis);
        let gain = best.residual - candidate.residual;
        if gain > 0.0 {
            best = candidate;
        }
        if gain < MIN_RELATIVE_GAIN * best.residual {
            break;
        }
    }
    best.iterations = iterations;
    Ok(best)
}

/// Depths from frame 0: lambda_0p = 1 and lambda_fp = (e x x_fp) . (F x_0p) / |e x x_fp|^2 with F the
/// rank-2 linear fundamental matrix 0 -> f and e its epipole in frame f (Sturm and Triggs, eq. 3). A
/// frame whose estimate is unusable (fewer than 8 points, non-finite) keeps depth 1; each frame's sign
/// is chosen so most depths are positive.
fn initial_depths(
    points: &[Vec<Vector3<f64>>],
    deadline: &Deadline,
) -> Result<DMatrix<f64>, DeadlineExceeded> {
    let (frames, p) = (points.len(), points.first().map_or(0, Vec::len));
    let mut depths = DMatrix::from_element(frames, p, 1.0);
    if p < 8 {
        return Ok(depths);
    }
    for f in 1..frames {
        if f % FRAMES_PER_CHECK == 0 {
            deadline.check()?;
        }
        let fm = project_rank2(&linear_fundamental(&points[0], &points[f]));
        let (_, e) = epipoles(&fm);
        let row: Vec<f64> = (0..p)
            .map(|j| {
                let c = e.cross(&points[f][j]);
                c.dot(&(fm * points[0][j])) / c.norm_squared()
            })
            .collect();
        if row.iter().all(|v| v.is_finite()) && row.iter().any(|v| *v != 0.0) {
            let sign = if row.iter().filter(|v| **v < 0.0).count() * 2 > p {
                -1.0
            } else {
                1.0
            };
            for (j, v) in row.iter().enumerate() {
                depths[(f, j)] = sign * v;
            }
        }
    }
    Ok(depths)
}

/// |x_fp|^2 of every entry (frames x points), the weights of [`balance`] and [`read_depths`].
fn squared_norms(points: &[Vec<Vector3<f64>>]) -> DMatrix<f64> {
    let (frames, p) = (points.len(), points.first().map_or(0, Vec::len));
    DMatrix::from_fn(frames, p, |f, j| points[f][j].norm_squared())
}

/// Rescale depths so the columns of W have unit norm and the 3-row blocks norm sqrt(P / F)
/// (two alternations, ending with the columns), with `norms` the entries' |x_fp|^2. Each sum is
/// taken in increasing order of its index, every row's in one pass down the columns.
fn balance(norms: &DMatrix<f64>, depths: &mut DMatrix<f64>) {
    let (frames, p) = depths.shape();
    if frames == 0 || p == 0 {
        return;
    }
    let target = (p as f64 / frames as f64).sqrt();
    let x2 = norms.as_slice();
    let d = depths.as_mut_slice();
    let mut rows = vec![0.0; frames];
    for _ in 0..2 {
        rows.fill(0.0);
        for (d, x2) in d.chunks_exact(frames).zip(x2.chunks_exact(frames)) {
            for ((s, &d), &x2) in rows.iter_mut().zip(d).zip(x2) {
                *s += (d * d) * x2;
            }
        }
        for s in &mut rows {
            let norm = s.sqrt();
            // A row that cannot be scaled keeps its depths (a scale of 1 changes no bit).
            *s = if norm > 0.0 && norm.is_finite() {
                target / norm
            } else {
                1.0
            };
        }
        for d in d.chunks_exact_mut(frames) {
            d.iter_mut().zip(&rows).for_each(|(d, scale)| *d *= scale);
        }
        for (d, x2) in d.chunks_exact_mut(frames).zip(x2.chunks_exact(frames)) {
            let s: f64 = d
                .iter()
                .zip(x2)
                .map(|(&d, &x2)| (d * d) * x2)
                .sum::<f64>()
                .sqrt();
            if s > 0.0 && s.is_finite() {
                let inverse = 1.0 / s;
                d.iter_mut().for_each(|d| *d *= inverse);
            }
        }
    }
}

/// W (3F x P): block (f, p) is lambda_fp x_fp.
pub fn measurement(points: &[Vec<Vector3<f64>>], depths: &DMatrix<f64>) -> DMatrix<f64> {
    let (frames, p) = depths.shape();
    let mut w = DMatrix::zeros(3 * frames, p);
    for (j, mut column) in w.column_iter_mut().enumerate() {
        for (f, block) in column.as_mut_slice().chunks_exact_mut(3).enumerate() {
            let (d, x) = (depths[(f, j)], &points[f][j]);
            block.iter_mut().zip(x.iter()).for_each(|(w, x)| *w = d * x);
        }
    }
    w
}

/// An orthonormal basis (3F x k, k = min(4, 3F, P)) of the span of the top-4 left singular vectors of
/// `w`. Up to [`DENSE_SIDE`] rows: the singular vectors themselves, from the eigendecomposition of the
/// 3F x 3F Gram matrix W W^T. Else up to [`DENSE_SIDE`] columns: from the top eigenvectors V of the
/// P x P Gram matrix W^T W, as the orthonormalised W V. Else: the top eigenvectors of W W^T by block
/// Krylov iteration (seeded, deterministic) without forming it.
fn top_left_vectors(
    w: &DMatrix<f64>,
    deadline: &Deadline,
) -> Result<DMatrix<f64>, DeadlineExceeded> {
    let k = RANK.min(w.nrows()).min(w.ncols());
    if w.nrows() <= DENSE_SIDE {
        return Ok(top_eigenvectors(w * w.transpose(), k));
    }
    if w.ncols() <= DENSE_SIDE {
        return Ok((w * top_eigenvectors(w.tr_mul(w), k)).qr().q());
    }
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let tolerance = KRYLOV_TOLERANCE * w.norm_squared();
    Ok(top_eigenpairs(&OuterGram(w), k, tolerance, &mut rng, deadline)?.vectors)
}

/// W W^T as an operator, applied as W (W^T x): never formed.
struct OuterGram<'a>(&'a DMatrix<f64>);

impl SymmetricOperator for OuterGram<'_> {
    fn dim(&self) -> usize {
        self.0.nrows()
    }

    fn apply(&self, v: &DVector<f64>) -> DVector<f64> {
        self.0 * self.0.tr_mul(v)
    }

    fn apply_block(&self, x: &DMatrix<f64>) -> DMatrix<f64> {
        self.0 * self.0.tr_mul(x)
    }
}

/// A few orthogonal (subspace) iterations U <- orth(W W^T U), warm-started from `basis`.
fn subspace_steps(w: &DMatrix<f64>, mut basis: DMatrix<f64>) -> DMatrix<f64> {
    for _ in 0..SUBSPACE_STEPS {
        let z = w * w.tr_mul(&basis);
        basis = z.qr().q();
    }
    basis
}

/// The rank-4 fit U U^T W: cameras from U S, structure from the coefficients, and the residual.
fn fit(
    points: &[Vec<Vector3<f64>>],
    depths: &DMatrix<f64>,
    w: &DMatrix<f64>,
    basis: &DMatrix<f64>,
) -> Factorization {
    let coeffs = basis.tr_mul(w);
    let approx = basis * &coeffs;
    let total = w.norm();
    let residual = if total > 0.0 {
        (w - &approx).norm() / total
    } else {
        0.0
    };
    let mut full_basis = DMatrix::zeros(w.nrows(), RANK);
    full_basis.columns_mut(0, basis.ncols()).copy_from(basis);
    let mut structure = DMatrix::zeros(RANK, w.ncols());
    structure.rows_mut(0, coeffs.nrows()).copy_from(&coeffs);
    let cameras = (0..points.len())
        .map(|f| Matrix3x4::from_fn(|r, c| full_basis[(3 * f + r, c)]))
        .collect();
    Factorization {
        depths: depths.clone(),
        cameras,
        structure,
        residual,
        iterations: 0,
    }
}

/// New depths from the rank-4 fit: lambda_fp = x_fp . (P_f X_p) / |x_fp|^2 (`norms`).
fn read_depths(
    points: &[Vec<Vector3<f64>>],
    norms: &DMatrix<f64>,
    fit: &Factorization,
) -> DMatrix<f64> {
    let (frames, p) = fit.depths.shape();
    DMatrix::from_fn(frames, p, |f, j| {
        let projected = fit.cameras[f] * fit.structure.fixed_view::<4, 1>(0, j);
        points[f][j].dot(&projected) / norms[(f, j)]
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{MultiFrameScene, MultiFrameSpec};

    /// The projector onto the span of the top-4 left singular vectors, by a full SVD.
    fn svd_projector(w: &DMatrix<f64>) -> DMatrix<f64> {
        let u = w.clone().svd(true, false).u.expect("u");
        let u4 = u.columns(0, RANK).into_owned();
        &u4 * u4.transpose()
    }

    #[test]
    fn every_route_to_the_rank_4_basis_spans_the_top_singular_subspace() {
        // Rows <= DENSE_SIDE (3F Gram), columns <= DENSE_SIDE (P Gram), neither (Krylov). A rank-4
        // matrix plus a little full-rank noise, so the top-4 subspace is well separated.
        for (rows, cols) in [(60, 300), (300, 100), (300, 250)] {
            let mut seed = 1u64;
            let mut next = || {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            let a = DMatrix::from_fn(rows, RANK, |_, _| next());
            let b = DMatrix::from_fn(RANK, cols, |_, _| next());
            let w = &a * &b + DMatrix::from_fn(rows, cols, |_, _| 1e-3 * next());
            let basis = top_left_vectors(&w, &Deadline::none()).unwrap();
            assert_eq!(basis.shape(), (rows, RANK));
            let gram = basis.tr_mul(&basis);
            assert!(
                (gram - DMatrix::identity(RANK, RANK)).amax() < 1e-10,
                "{rows} x {cols}"
            );
            let projector = &basis * basis.transpose();
            assert!(
                (projector - svd_projector(&w)).amax() < 1e-8,
                "{rows} x {cols}"
            );
        }
    }

    #[test]
    fn long_sequences_factorise_exactly() {
        // 80 frames (3F = 240 rows): the P-side Gram for 150 points, Krylov for 250.
        for points in [150, 250] {
            let scene = MultiFrameScene::generate(&MultiFrameSpec {
                motions: 1,
                points_per_motion: points,
                frames: 80,
                noise_px: 0.0,
                seed: 2,
                ..MultiFrameSpec::default()
            });
            let homogeneous: Vec<Vec<Vector3<f64>>> = scene
                .frames
                .iter()
                .map(|f| {
                    f.iter()
                        .map(|x| Vector3::new(x.x / 500.0, x.y / 500.0, 1.0))
                        .collect()
                })
                .collect();
            let fact = factorize(&homogeneous, &Deadline::none()).unwrap();
            assert!(
                fact.residual < 1e-9,
                "{points} points: residual {}",
                fact.residual
            );
        }
    }

    #[test]
    fn balanced_depths_give_unit_columns_and_even_frames() {
        // Any positive depths of 7 frames x 40 points: after balancing, W's columns have unit norm
        // and its 3-row blocks norms near sqrt(P / F) (two alternations, ending with the columns);
        // a frame whose points are all zero is left out of the rows' scaling and stays zero in W.
        let (frames, p) = (7, 40);
        let mut points: Vec<Vec<Vector3<f64>>> = (0..frames)
            .map(|f| {
                (0..p)
                    .map(|j| Vector3::new((f * j) as f64 * 0.01 - 0.3, (j as f64).sin(), 1.0))
                    .collect()
            })
            .collect();
        points[6].iter_mut().for_each(|x| *x = Vector3::zeros());
        let mut depths = DMatrix::from_fn(frames, p, |f, j| 0.5 + ((f + 3 * j) % 5) as f64);
        balance(&squared_norms(&points), &mut depths);
        let w = measurement(&points, &depths);
        for j in 0..p {
            assert!((w.column(j).norm() - 1.0).abs() < 1e-12, "column {j}");
        }
        let even = (p as f64 / frames as f64).sqrt();
        for f in 0..6 {
            let block = w.rows(3 * f, 3).norm();
            assert!(
                (block / even - 1.0).abs() < 0.25,
                "frame {f}: {block} against {even}"
            );
        }
        assert!(depths.iter().all(|d| d.is_finite() && *d > 0.0));
        assert_eq!(w.rows(18, 3).norm(), 0.0);
    }

    #[test]
    fn a_passed_deadline_stops_the_factorisation() {
        let scene = MultiFrameScene::generate(&MultiFrameSpec {
            motions: 1,
            points_per_motion: 250,
            frames: 80,
            noise_px: 1.0,
            seed: 3,
            ..MultiFrameSpec::default()
        });
        let homogeneous: Vec<Vec<Vector3<f64>>> = scene
            .frames
            .iter()
            .map(|f| f.iter().map(|x| Vector3::new(x.x, x.y, 1.0)).collect())
            .collect();
        let past = Deadline::after(std::time::Duration::ZERO);
        assert_eq!(factorize(&homogeneous, &past), Err(DeadlineExceeded));
    }
}
