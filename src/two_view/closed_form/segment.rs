//! Stage 2 of the two-view pipeline, the closed form's segmentation.
//!
//! From the multibody F to labels and per-motion F (DESIGN.md §3 steps 4-7): epipolar lines, the
//! multibody epipole factored into the epipoles, assignment by epipole, per-group 8-point, and
//! reassignment by Sampson distance to a fixed point.

use crate::geometry::fundamental::eight_point;
use crate::geometry::polynomial::factor_linear_forms;
use crate::solve_error::SolveError;
use crate::two_view::assign::{fit_indices, fit_inliers, reassign, Assignment, MIN_GROUP};
use crate::two_view::closed_form::multibody::multibody_epipole;
use crate::two_view::closed_form::multibody::Multibody;
use crate::two_view::input::Transfer;
use crate::two_view::input::TwoViewOptions;
use crate::two_view::problem::Problem;
use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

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
