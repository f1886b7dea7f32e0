//! From the multibody F to labels and per-motion F (DESIGN.md §3 steps 4-7): epipolar lines, the
//! multibody epipole factored into the epipoles, assignment by epipole, per-group 8-point, and
//! reassignment by Sampson distance to a fixed point.

use super::fit::Fit;
use super::multibody::{from_fundamentals, multibody_epipole, Multibody, Problem};
use super::{ModelSelection, SolveError, Transfer, TwoViewOptions, TwoViewSolution};
use crate::geometry::fundamental::{eight_point, epipoles};
use crate::geometry::polynomial::factor_linear_forms;
use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Most rounds of Sampson reassignment.
const MAX_REASSIGN: usize = 20;
/// Points the 8-point algorithm needs per motion.
const MIN_GROUP: usize = 8;

/// Labels (not yet canonical) and pixel F per motion.
#[derive(Debug, Clone)]
pub struct Assignment {
    /// Motion of each point, 0..n-1.
    pub labels: Vec<usize>,
    /// Pixel F of each motion.
    pub fundamentals: Vec<Matrix3<f64>>,
}

/// Segment the correspondences given their multibody F.
pub fn segment(
    problem: &Problem,
    mb: &Multibody,
    tau: Option<f64>,
    options: &TwoViewOptions,
) -> Result<Assignment, SolveError> {
    let n = mb.n;
    if n == 1 {
        let f = eight_point(&problem.x1, &problem.x2)
            .map_err(|e| SolveError::Degenerate(e.to_string()))?;
        return Ok(Assignment {
            labels: vec![0; problem.len()],
            fundamentals: vec![f],
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let lines = epipolar_lines(problem, mb, options, &mut rng)?;
    let known: Vec<Vector3<f64>> = lines.iter().flatten().copied().collect();
    if known.len() < crate::geometry::veronese::dimension(n) {
        return Err(SolveError::Degenerate(
            "too few points have a defined epipolar line".into(),
        ));
    }
    let (epipoles2, _) = factor_linear_forms(&multibody_epipole(&known, n), n, &mut rng)
        .map_err(|e| SolveError::Degenerate(format!("multibody epipole: {e}")))?;
    let labels: Vec<usize> = lines
        .iter()
        .map(|l| l.map_or(0, |l| nearest_epipole(&epipoles2, &l)))
        .collect();
    let mut fundamentals = Vec::with_capacity(n);
    for (i, e) in epipoles2.iter().enumerate() {
        let f = fit_group(problem, &labels, i)
            .or_else(|| fit_closest_to_epipole(problem, &lines, e))
            .ok_or_else(|| {
                SolveError::Degenerate(format!("cannot fit the fundamental matrix of motion {i}"))
            })?;
        fundamentals.push(f);
    }
    options.deadline.check()?;
    reassign(
        problem,
        Assignment {
            labels,
            fundamentals,
        },
        tau,
        options,
    )
}

/// Every point's epipolar line in view 2 (normalised coordinates, unit), by the chosen route.
fn epipolar_lines(
    problem: &Problem,
    mb: &Multibody,
    options: &TwoViewOptions,
    rng: &mut ChaCha8Rng,
) -> Result<Vec<Option<Vector3<f64>>>, SolveError> {
    let mut lines = Vec::with_capacity(problem.len());
    for (j, (y1, y2)) in problem.y1.iter().zip(&problem.y2).enumerate() {
        if j % 256 == 0 {
            options.deadline.check()?;
        }
        lines.push(match options.transfer {
            Transfer::Derivative => mb.line_by_derivative(y1, y2),
            Transfer::Factorization => mb.line_by_factorization(y1, y2, rng),
        });
    }
    Ok(lines)
}

/// The epipole (unit) most nearly on the line (unit): argmin_i |e_i^T l|.
fn nearest_epipole(epipoles: &[Vector3<f64>], l: &Vector3<f64>) -> usize {
    crate::stats::argmin(epipoles.iter().map(|e| e.dot(l).abs()))
}

/// 8-point on the points labelled `motion` (None when there are too few or they are degenerate).
fn fit_group(problem: &Problem, labels: &[usize], motion: usize) -> Option<Matrix3<f64>> {
    fit_inliers(problem, labels, None, motion)
}

/// 8-point on the points labelled `motion` whose distance is within `tau` (all of them without).
fn fit_inliers(
    problem: &Problem,
    labels: &[usize],
    within: Option<(&[f64], f64)>,
    motion: usize,
) -> Option<Matrix3<f64>> {
    let idx: Vec<usize> = (0..labels.len())
        .filter(|&j| labels[j] == motion && within.is_none_or(|(d, t)| d[j] <= t))
        .collect();
    fit_indices(problem, &idx)
}

/// 8-point on the points whose lines pass closest to epipole `e`: a start for a motion that the
/// epipole assignment left with fewer than 8 points.
fn fit_closest_to_epipole(
    problem: &Problem,
    lines: &[Option<Vector3<f64>>],
    e: &Vector3<f64>,
) -> Option<Matrix3<f64>> {
    let mut idx: Vec<(f64, usize)> = lines
        .iter()
        .enumerate()
        .filter_map(|(j, l)| l.map(|l| (e.dot(&l).abs(), j)))
        .collect();
    idx.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let take = (2 * MIN_GROUP).min(idx.len());
    fit_indices(
        problem,
        &idx[..take].iter().map(|p| p.1).collect::<Vec<_>>(),
    )
}

fn fit_indices(problem: &Problem, idx: &[usize]) -> Option<Matrix3<f64>> {
    if idx.len() < MIN_GROUP {
        return None;
    }
    let group = problem.pixels_of(idx);
    eight_point(&group.x1, &group.x2).ok()
}

/// Alternate: label each point by its smallest Sampson distance, refit each F to its points (those
/// within `tau` of it, when given), until labels stop changing. A motion left with too few points
/// keeps its previous F.
pub fn reassign(
    problem: &Problem,
    mut seg: Assignment,
    tau: Option<f64>,
    options: &TwoViewOptions,
) -> Result<Assignment, SolveError> {
    for _ in 0..MAX_REASSIGN {
        options.deadline.check()?;
        let Nearest {
            labels,
            distances_px: d,
        } = nearest(problem, &seg.fundamentals);
        if labels == seg.labels {
            break;
        }
        for (i, f) in seg.fundamentals.iter_mut().enumerate() {
            if let Some(new) = fit_inliers(problem, &labels, tau.map(|t| (d.as_slice(), t)), i) {
                *f = new;
            }
        }
        seg.labels = labels;
    }
    Ok(seg)
}

/// Each correspondence's nearest motion and its distance to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Nearest {
    /// The index of the nearest F, per correspondence.
    pub labels: Vec<usize>,
    /// The Sampson distance (px) to it.
    pub distances_px: Vec<f64>,
}

/// Each correspondence's nearest F_i (Sampson distance) and that distance.
pub fn nearest(problem: &Problem, fundamentals: &[Matrix3<f64>]) -> Nearest {
    nearest_of(&problem.squared_sampson(fundamentals, 0..problem.len()))
}

/// [`nearest`] from the squared distances [`Problem::squared_sampson`] gave.
pub fn nearest_of(d2: &[Vec<f64>]) -> Nearest {
    let points = d2.first().map_or(0, Vec::len);
    let (labels, distances_px) = (0..points)
        .map(|j| {
            let i = crate::stats::argmin(d2.iter().map(|row| row[j]));
            (i, d2.get(i).map_or(f64::INFINITY, |row| row[j].sqrt()))
        })
        .unzip();
    Nearest {
        labels,
        distances_px,
    }
}

/// Assemble the solution from a fit: motions renumbered by first appearance among the inliers;
/// epipoles in pixels; the multibody F the closed form found, or (when it was skipped) the one of the
/// fitted motions.
pub fn finish(
    problem: &Problem,
    mb: Option<Multibody>,
    fit: Fit,
    essentials: Option<Vec<Matrix3<f64>>>,
    model_selection: ModelSelection,
) -> TwoViewSolution {
    let n = fit.fundamentals.len();
    let outliers = fit.outliers;
    // Motions no inlier kept go last, in their original order.
    let inlier_labels = fit.labels.iter().zip(&outliers).filter(|(_, out)| !**out);
    let order = crate::labels::first_appearance(inlier_labels.map(|(&l, _)| l), n);
    let mut rank = vec![0; n];
    for (new, &old) in order.iter().enumerate() {
        rank[old] = new;
    }
    let fundamentals: Vec<Matrix3<f64>> = order
        .iter()
        .map(|&i| crate::geometry::canonical_matrix(&fit.fundamentals[i]))
        .collect();
    TwoViewSolution {
        motions: n,
        labels: fit.labels.iter().map(|&l| rank[l]).collect(),
        outliers,
        epipoles: fundamentals.iter().map(epipoles).collect(),
        multibody: match mb {
            Some(mb) => mb.matrix,
            None => {
                let cost = super::refine::MultibodyCost::new(problem, None);
                let normalised: Vec<Matrix3<f64>> =
                    fundamentals.iter().map(|f| cost.to_normalised(f)).collect();
                Multibody::from_matrix(from_fundamentals(&normalised), n).matrix
            }
        },
        fundamentals,
        t1: problem.t1,
        t2: problem.t2,
        residuals_px: fit.residuals_px,
        model_selection,
        refinement: fit.refinement,
        essentials: essentials.map(|es| order.iter().map(|&i| es[i]).collect()),
        inlier_thresholds_px: fit
            .thresholds
            .map(|t| order.iter().map(|&i| t.reference[i]).collect()),
        noise_px: fit.sigma_px,
        start: fit.start,
    }
}
