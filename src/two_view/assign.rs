//! Shared by the stages: correspondences assigned to fixed motions by Sampson distance, and each
//! motion refitted (8-point) to its points, alternately until the labels stop changing.

use crate::geometry::fundamental::eight_point;
use crate::solve_error::SolveError;
use crate::two_view::input::TwoViewOptions;
use crate::two_view::problem::Problem;
use nalgebra::Matrix3;

/// Most rounds of Sampson reassignment.
const MAX_REASSIGN: usize = 20;

/// Points the 8-point algorithm needs per motion.
pub(crate) const MIN_GROUP: usize = 8;

/// Labels (not yet canonical) and pixel F per motion.
#[derive(Debug, Clone)]
pub struct Assignment {
    /// Motion of each point, 0..n-1.
    pub labels: Vec<usize>,
    /// Pixel F of each motion.
    pub fundamentals: Vec<Matrix3<f64>>,
}

/// 8-point on the points labelled `motion` whose distance is within `tau` (all of them without).
pub(crate) fn fit_inliers(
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

pub(crate) fn fit_indices(problem: &Problem, idx: &[usize]) -> Option<Matrix3<f64>> {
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

/// Each point's Sampson distance (px) to the F of its label.
pub fn own_distances(
    problem: &Problem,
    fundamentals: &[Matrix3<f64>],
    labels: &[usize],
) -> Vec<f64> {
    (0..problem.len())
        .map(|j| problem.sampson(&fundamentals[labels[j]], j))
        .collect()
}
