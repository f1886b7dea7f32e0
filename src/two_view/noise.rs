//! Shared by the stages: the half-normal model of a motion's Sampson distances, its robust noise
//! level and the likelihood terms that compare inliers with wrong matches.

use crate::geometry::estimator::{Estimator, SevenPoint};

/// Median of the chi-square distribution with 1 degree of freedom (E d^2 = sigma^2 for Sampson).
const CHI2_1_MEDIAN: f64 = 0.454_936;

/// The noise level (px) implied by residuals: sqrt(median d^2 / median chi2_1), floored at 1e-9 px.
pub fn noise_sigma(residuals_px: &[f64]) -> f64 {
    let mut sq: Vec<f64> = residuals_px.iter().map(|d| d * d).collect();
    crate::stats::upper_median(&mut sq).map_or(1e-9, |m| (m / CHI2_1_MEDIAN).sqrt().max(1e-9))
}

/// The noise level (px) of a motion in [`energy`], from its inliers' distances: their robust sigma
/// corrected for the 7 degrees of freedom the motion's F took from them (sqrt(m / (m - 7)) for m
/// inliers). None with at most 7 inliers, which any F through a sample explains.
pub(crate) fn motion_sigma(inliers_px: &[f64]) -> Option<f64> {
    let m = inliers_px.len();
    let dof = SevenPoint::SAMPLE_SIZE;
    (m > dof).then(|| noise_sigma(inliers_px) * (m as f64 / (m - dof) as f64).sqrt())
}

/// Cap on a point's normalised squared distance (3 sigma), so far points do not dominate.
pub const CAP: f64 = 9.0;

/// 2 ln(sqrt(2 / pi) / q): twice the log-likelihood ratio of a unit half-normal at 0 and a uniform
/// density q (per unit of the half-normal's scale).
pub fn half_normal_log_ratio(q: f64) -> f64 {
    2.0 * ((2.0 / std::f64::consts::PI).sqrt() / q).ln()
}
