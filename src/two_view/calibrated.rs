//! Stage 7 of the two-view pipeline, after the fit (calibrated mode only).
//!
//! Calibrated mode: with intrinsics K1, K2 each motion's essential matrix E_i = K2^T F_i K1 is refined
//! on the essential manifold (E = U diag(1, 1, 0) V^T, i.e. [T]x R up to scale) against the pixel
//! Sampson distance of its own points, and F_i = K2^-T E_i K1^-1 is kept consistent with it.

use crate::geometry::canonical_matrix;
use crate::solve_error::SolveError;
use crate::two_view::assign::own_distances;
use crate::two_view::fit::Fit;
use crate::two_view::input::TwoViewOptions;
use crate::two_view::problem::Problem;
use crate::two_view::refine::refine;
use crate::two_view::refine::RefineOptions;
use nalgebra::Matrix3;

/// With intrinsics in `options`: [`refine_essentials`] of `fit`; None without.
pub fn essentials(
    problem: &Problem,
    fit: &mut Fit,
    options: &TwoViewOptions,
) -> Result<Option<Vec<Matrix3<f64>>>, SolveError> {
    match &options.intrinsics {
        Some((k1, k2)) => refine_essentials(problem, fit, k1, k2, options).map(Some),
        None => Ok(None),
    }
}

/// Refine every motion of `fit` as an essential matrix; update its F_i and residuals in place and
/// return the E_i (canonical form, in the fit's motion order).
pub fn refine_essentials(
    problem: &Problem,
    fit: &mut Fit,
    k1: &Matrix3<f64>,
    k2: &Matrix3<f64>,
    options: &TwoViewOptions,
) -> Result<Vec<Matrix3<f64>>, SolveError> {
    let inverse = |k: &Matrix3<f64>| {
        k.try_inverse().ok_or_else(|| SolveError::InvalidInput {
            message: "intrinsics are not invertible".into(),
            path: Some("intrinsics".into()),
        })
    };
    let (k1_inv, k2_inv) = (inverse(k1)?, inverse(k2)?);
    let settings = RefineOptions {
        outlier_threshold_px: fit
            .thresholds
            .as_ref()
            .map(|t| t.reference.iter().copied().fold(0.0, f64::max)),
        essential: true,
        ..RefineOptions::default()
    };
    let mut essentials = Vec::with_capacity(fit.fundamentals.len());
    for (i, f) in fit.fundamentals.iter_mut().enumerate() {
        let idx: Vec<usize> = (0..problem.len())
            .filter(|&j| fit.labels[j] == i && !fit.outliers[j])
            .collect();
        let group = Problem::normalised_by(&problem.pixels_of(&idx), k1_inv, k2_inv)?;
        // With fewer than 5 points (E's degrees of freedom) the current F is only projected.
        let max_iterations = if group.len() >= 5 {
            settings.max_iterations
        } else {
            0
        };
        *f = refine(
            &group,
            &[*f],
            &RefineOptions {
                max_iterations,
                ..settings
            },
            &options.deadline,
        )?
        .fundamentals[0];
        let e = canonical_matrix(&(k2.transpose() * *f * k1));
        // Focal lengths absurdly far from the pixel scale (e.g. 1e94) overflow to NaN.
        if !f.iter().chain(e.iter()).all(|v| v.is_finite()) {
            return Err(SolveError::InvalidInput {
                message:
                    "the intrinsics are numerically unusable (the essential matrix is not finite)"
                        .into(),
                path: Some("intrinsics".into()),
            });
        }
        essentials.push(e);
    }
    fit.residuals_px = own_distances(problem, &fit.fundamentals, &fit.labels);
    Ok(essentials)
}
