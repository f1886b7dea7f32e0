//! The multi-frame result: the segmentation (labels, how n was chosen, the rejected outliers) and the
//! solution (each motion's cameras and fundamental matrices, and the depths when asked for), assembled
//! from a segmentation and its motions' factorisations ([`factorised`], [`rejected`]).

use crate::labels;
use crate::multi_frame::details::{self, MotionDetail};
use crate::multi_frame::motions::MotionEvidence;
use crate::multi_frame::normalized::Normalized;
use crate::multi_frame::options::{Method, MultiFrameOptions};
use crate::multi_frame::outliers;
use crate::multi_frame::sturm_triggs::Factorization;
use crate::solve_error::SolveError;
use nalgebra::DMatrix;

/// Labels and how the alternation went.
#[derive(Debug, Clone, PartialEq)]
pub struct Segmentation {
    /// Number of motions n.
    pub motions: usize,
    /// Motion of each point, 0..n-1 by first appearance.
    pub labels: Vec<usize>,
    /// Alternation rounds run (0 for the affine baselines).
    pub iterations: usize,
    /// True when the labels stopped changing, or (`siminit-lsa`) the next round would not have lowered
    /// the rank-4 residual (always true for the affine baselines).
    pub converged: bool,
    /// How n was chosen.
    pub evidence: MotionEvidence,
    /// The outlier trajectories, when they were rejected (`reject_outliers`).
    pub rejection: Option<outliers::Rejection>,
}

impl Segmentation {
    /// Whether trajectory j is an outlier.
    pub fn is_outlier(&self, j: usize) -> bool {
        self.rejection.as_ref().is_some_and(|r| r.outliers[j])
    }

    /// The contract's labels: the motion of each trajectory, -1 for an outlier.
    pub fn signed_labels(&self) -> Vec<i64> {
        match &self.rejection {
            Some(r) => labels::signed(&self.labels, &r.outliers),
            None => self.labels.iter().map(|&l| l as i64).collect(),
        }
    }

    /// The labels with every outlier moved past the motions (so [`labels::groups`] leaves it out).
    fn inlier_labels(&self) -> Vec<usize> {
        match &self.rejection {
            Some(r) => outliers::inlier_labels(&self.labels, &r.outliers),
            None => self.labels.clone(),
        }
    }
}

/// The full result of a multi-frame solve.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiFrameSolution {
    /// The segmentation.
    pub segmentation: Segmentation,
    /// Method used.
    pub method: Method,
    /// Per motion, in label order: cameras, fundamental matrices, residual.
    pub details: Vec<MotionDetail>,
    /// Projective depths F x P (each motion in its own gauge), when asked for.
    pub depths: Option<DMatrix<f64>>,
}

/// The solution of a segmentation and its motions' factorisations: cameras and fundamental matrices
/// per motion, and the depths when asked for.
pub(crate) fn factorised(
    segmentation: Segmentation,
    factorizations: &[Factorization],
    data: &Normalized,
    options: &MultiFrameOptions,
) -> MultiFrameSolution {
    let details = factorizations
        .iter()
        .map(|f| details::detail(f, &data.transforms))
        .collect();
    let depths = options
        .return_depths
        .then(|| data.depths(&segmentation.inlier_labels(), factorizations));
    MultiFrameSolution {
        segmentation,
        method: options.method,
        details,
        depths,
    }
}

/// With `reject_outliers`: the outlier trajectories of the segmentation (`observed`: which entries
/// count, None for all), and every motion refactorised without them; else the input unchanged.
pub(crate) fn rejected(
    mut segmentation: Segmentation,
    factorizations: Vec<Factorization>,
    data: &Normalized,
    observed: Option<&[Vec<bool>]>,
    options: &MultiFrameOptions,
) -> Result<(Segmentation, Vec<Factorization>), SolveError> {
    if !options.reject_outliers {
        return Ok((segmentation, factorizations));
    }
    let deadline = &options.deadline;
    let rejection = outliers::find(
        data,
        observed,
        &segmentation.labels,
        &factorizations,
        deadline,
    )?;
    let any = rejection.outliers.iter().any(|&o| o);
    segmentation.rejection = Some(rejection);
    if !any {
        return Ok((segmentation, factorizations));
    }
    let facts = data.factorize(
        &segmentation.inlier_labels(),
        segmentation.motions,
        deadline,
    )?;
    Ok((segmentation, facts))
}
