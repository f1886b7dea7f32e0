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
    /// The short tracks (seen in fewer than
    /// [`MIN_OBSERVED_FRAMES`](crate::multi_frame::input::MIN_OBSERVED_FRAMES) frames), left out of the solve and
    /// labelled -1; empty when there are none.
    pub short: Vec<bool>,
}

impl Segmentation {
    /// The segmentation a method returns: no outliers rejected and no short tracks yet (those come
    /// after, from [`rejected`] and the short-track wrapper of [`super::segment_tracks`]).
    pub(crate) fn new(
        labels: Vec<usize>,
        motions: usize,
        iterations: usize,
        converged: bool,
        evidence: MotionEvidence,
    ) -> Self {
        Self {
            motions,
            labels,
            iterations,
            converged,
            evidence,
            rejection: None,
            short: Vec::new(),
        }
    }

    /// Whether trajectory j is an outlier.
    pub fn is_outlier(&self, j: usize) -> bool {
        self.rejection.as_ref().is_some_and(|r| r.outliers[j])
    }

    /// The contract's labels: the motion of each trajectory, -1 for an outlier or a short track.
    pub fn signed_labels(&self) -> Vec<i64> {
        let mut signed: Vec<i64> = match &self.rejection {
            Some(r) => labels::signed(&self.labels, &r.outliers),
            None => self.labels.iter().map(|&l| l as i64).collect(),
        };
        for (l, _) in signed.iter_mut().zip(&self.short).filter(|(_, &s)| s) {
            *l = -1;
        }
        signed
    }

    /// The number of short tracks.
    pub fn short_tracks(&self) -> usize {
        self.short.iter().filter(|&&s| s).count()
    }

    /// The segmentation of the tracks that are not `short` spread back over all of them: each short
    /// track labelled 0 and marked short (so -1 in [`Self::signed_labels`]), never an outlier.
    pub(crate) fn with_short_tracks(mut self, short: &[bool]) -> Self {
        self.labels = spread(&self.labels, short, 0);
        if let Some(r) = self.rejection.as_mut() {
            r.outliers = spread(&r.outliers, short, false);
        }
        self.short = short.to_vec();
        self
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

impl MultiFrameSolution {
    /// The solution of the tracks that are not `short` spread back over all of them (see
    /// [`Segmentation::with_short_tracks`]); a short track's depths are NaN.
    pub(crate) fn with_short_tracks(mut self, short: &[bool]) -> Self {
        self.segmentation = self.segmentation.with_short_tracks(short);
        self.depths = self.depths.map(|d| {
            let kept: Vec<usize> = (0..short.len()).filter(|&p| !short[p]).collect();
            let mut all = DMatrix::from_element(d.nrows(), short.len(), f64::NAN);
            for (k, &p) in kept.iter().enumerate() {
                all.set_column(p, &d.column(k));
            }
            all
        });
        self
    }
}

/// `values` (one per kept track) spread over all tracks, `fill` where `short`.
fn spread<T: Copy>(values: &[T], short: &[bool], fill: T) -> Vec<T> {
    let mut kept = values.iter();
    short
        .iter()
        .map(|&s| {
            if s {
                fill
            } else {
                *kept.next().unwrap_or(&fill)
            }
        })
        .collect()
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
