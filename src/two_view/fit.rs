//! Shared by the later stages: the fit of one candidate n (its motions, labels, outliers, residuals,
//! noise level and thresholds) and the start it came from.

use crate::two_view::assign::own_distances;
use crate::two_view::labelling::label::Labelled;
use crate::two_view::labelling::thresholds::Thresholds;
use crate::two_view::noise::noise_sigma;
use crate::two_view::problem::Problem;
use crate::two_view::refine::Refinement;
use nalgebra::Matrix3;

/// Which start a fit came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// The closed-form multibody 8-point solution.
    Algebraic,
    /// The robust sampling start (local and global samples, joint selection).
    Sampling,
    /// The robust closed form of bodies that only translate ([`crate::two_view::translating`]):
    /// asked for (`motion_model: translation`) or favoured by the data
    /// ([`crate::two_view::translation_choice`]).
    Translation,
}

/// The fit of one candidate n.
#[derive(Debug, Clone)]
pub struct Fit {
    /// Pixel F_i.
    pub fundamentals: Vec<Matrix3<f64>>,
    /// Motion of each point (nearest, or spatially smoothed when refining with a prior).
    pub labels: Vec<usize>,
    /// Points no motion explains (all false when outlier rejection is off).
    pub outliers: Vec<bool>,
    /// The refinement of the kept start (None when refinement is off).
    pub refinement: Option<Refinement>,
    /// Each point's Sampson distance (px) to its own motion.
    pub residuals_px: Vec<f64>,
    /// Robust noise level (px) of the inliers' distances to their own motion.
    pub sigma_px: f64,
    /// The motions' inlier thresholds: given, or chosen from the data (None: no rejection).
    pub thresholds: Option<Thresholds>,
    /// The start the fit came from.
    pub start: Start,
}

/// The fit of motions `fundamentals` labelled `labelled`: each point's distance to its own motion,
/// and the noise level of the inliers' distances.
pub(crate) fn labelled_fit(
    problem: &Problem,
    fundamentals: Vec<Matrix3<f64>>,
    labelled: Labelled,
    refinement: Option<Refinement>,
    start: Start,
) -> Fit {
    let residuals_px = own_distances(problem, &fundamentals, &labelled.labels);
    let inliers: Vec<f64> = residuals_px
        .iter()
        .zip(&labelled.outliers)
        .filter(|(_, o)| !**o)
        .map(|(d, _)| *d)
        .collect();
    Fit {
        fundamentals,
        labels: labelled.labels,
        outliers: labelled.outliers,
        refinement,
        residuals_px,
        sigma_px: noise_sigma(&inliers),
        thresholds: labelled.thresholds,
        start,
    }
}
