//! The two-view pipeline's result: the solution and how n was chosen, assembled from the kept fit
//! ([`finish`]): motions renumbered by first appearance, epipoles, the multibody F.

use crate::geometry::fundamental::epipoles;
use crate::two_view::closed_form::multibody::{from_fundamentals, Multibody};
use crate::two_view::fit::{Fit, Start};
use crate::two_view::problem::Problem;
use crate::two_view::refine::{cost::MultibodyCost, Refinement};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// A motion with fewer inliers of its own than this is weak: any F through a 7-point sample explains
/// 7 correspondences (and the 8-point needs 8), so its F describes almost nothing
/// ([`TwoViewSolution::weak_motions`]).
pub const MIN_MOTION_POINTS: usize = 8;

/// The motions 0..`motions` (ascending) with fewer than [`MIN_MOTION_POINTS`] of `labels` (each
/// point's motion, None for a wrong match; labels of no motion of these are ignored): the rule of
/// [`TwoViewSolution::weak_motions`], for any labelling (eval counts the true labels' too).
pub fn weak_motions_of(
    labels: impl IntoIterator<Item = Option<usize>>,
    motions: usize,
) -> Vec<usize> {
    let mut count = vec![0usize; motions];
    for l in labels.into_iter().flatten() {
        if let Some(c) = count.get_mut(l) {
            *c += 1;
        }
    }
    (0..motions)
        .filter(|&i| count[i] < MIN_MOTION_POINTS)
        .collect()
}

/// [`weak_motions_of`] the inliers of a labelling: each point's motion `labels[j]`, unless
/// `outliers[j]` (a solution's or a fit's).
pub fn weak_motions_among(labels: &[usize], outliers: &[bool], motions: usize) -> Vec<usize> {
    let own = labels
        .iter()
        .zip(outliers)
        .map(|(&l, &o)| (!o).then_some(l));
    weak_motions_of(own, motions)
}

/// Evidence for one candidate number of motions.
#[derive(Debug, Clone, PartialEq)]
pub struct CandidateScore {
    /// Candidate n.
    pub motions: usize,
    /// log10 of the number of false alarms of the n-th motion the robust search found (below 0: it
    /// is meaningful; reported, the criterion is [`CandidateScore::score`]); None when the search did
    /// not reach n (the (n-1)-th was the last meaningful one, or the search did not run).
    pub log10_nfa: Option<f64>,
    /// Its consensus: correspondences within its a-contrario scale (0 when not reached).
    pub inliers: usize,
    /// sigma_min / sigma_next of the embedded data L_n (near 0: a clean fit); None when there are too
    /// few points for the closed form.
    pub rank_gap: Option<f64>,
    /// Rank of L_n read off its singular-value gaps (M_n^2 - 1 for a clean fit); None as `rank_gap`.
    pub rank: Option<usize>,
    /// The smallest fraction of any motion's inliers that it alone explains (within 3 sigma of it,
    /// beyond 3 sigma of the others), in the robust fit of n motions (reported, no longer the
    /// criterion; None when the candidate was not fitted).
    pub support: Option<f64>,
    /// The largest, over the motions of the robust fit of n motions, log10 NFA of a motion on the
    /// correspondences no other motion explains (a candidate may be chosen below 0, see
    /// [`motions::alone`](crate::two_view::motions::alone); infinite when a motion has fewer than 16
    /// inliers; None when the candidate was not fitted).
    pub log10_nfa_alone: Option<f64>,
    /// The smallest, over the motions of the robust fit of n motions, a-contrario consensus on the
    /// correspondences no other motion explains (None when the candidate was not fitted).
    pub consensus_alone: Option<usize>,
    /// The candidate's score: its labelling energy plus one F's model cost per motion (the lowest
    /// eligible one is chosen, see [`motions::choose`](crate::two_view::motions::choose); None when
    /// the candidate was not fitted).
    pub score: Option<f64>,
}

/// Which evidence decided n.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criterion {
    /// n was given.
    Given,
    /// A clean rank deficiency of L_n (exact data).
    Rank,
    /// The lowest score (labelling energy plus the motions' model cost) among the candidates whose
    /// every motion is meaningful on its own, a contrario, on the correspondences the others leave
    /// ([`motions::choose`](crate::two_view::motions::choose)).
    Score,
}

/// How n was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSelection {
    /// True when n was estimated (not given).
    pub estimated: bool,
    /// The evidence that decided.
    pub criterion: Criterion,
    /// One entry per candidate examined.
    pub scores: Vec<CandidateScore>,
    /// With [`Criterion::Score`]: how much lower the chosen candidate's score is than the next
    /// eligible one's (in the energy's units, twice a log-likelihood); None when no other candidate
    /// was eligible, or n was not chosen by score.
    pub margin: Option<f64>,
}

impl ModelSelection {
    /// n given: no candidates compared.
    pub fn given() -> Self {
        Self {
            estimated: false,
            criterion: Criterion::Given,
            scores: Vec::new(),
            margin: None,
        }
    }
}

/// The result of a two-view solve. Motions are numbered by first appearance (point 0 has label 0).
#[derive(Debug, Clone, PartialEq)]
pub struct TwoViewSolution {
    /// Number of motions n.
    pub motions: usize,
    /// Motion of each point, 0..n-1 (nearest by Sampson distance; smoothed by the spatial prior when
    /// refining).
    pub labels: Vec<usize>,
    /// Points no motion explains: farther from their own motion than its inlier threshold (all false
    /// with rejection off).
    pub outliers: Vec<bool>,
    /// Pixel F_i, unit norm, largest entry positive, x2^T F_i x1 = 0.
    pub fundamentals: Vec<Matrix3<f64>>,
    /// (view-1, view-2) epipoles of each F_i in pixels, unit norm: F e1 = 0, e2^T F = 0.
    pub epipoles: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// The multibody F in Hartley-normalised coordinates: nu_n(T2 x2)^T M nu_n(T1 x1) = 0.
    pub multibody: DMatrix<f64>,
    /// Hartley normalisation of view 1.
    pub t1: Matrix3<f64>,
    /// Hartley normalisation of view 2.
    pub t2: Matrix3<f64>,
    /// Sampson distance (px) of each point to its own motion's F.
    pub residuals_px: Vec<f64>,
    /// How n was chosen.
    pub model_selection: ModelSelection,
    /// What the optimal refinement did (None when it was off).
    pub refinement: Option<Refinement>,
    /// Essential matrices E_i = K2^T F_i K1 (unit norm, largest entry positive, label order) in
    /// calibrated mode.
    pub essentials: Option<Vec<Matrix3<f64>>>,
    /// Inlier threshold (px) of each motion, label order, for a point whose neighbourhood tells
    /// nothing (each point's own moves with its neighbours' agreement; None with rejection off).
    pub inlier_thresholds_px: Option<Vec<f64>>,
    /// Robust noise level (px) of the inliers' distances to their own motion.
    pub noise_px: f64,
    /// The start the kept fit came from.
    pub start: Start,
}

impl TwoViewSolution {
    /// The contract's labels: each point's motion, -1 for an outlier.
    pub fn signed_labels(&self) -> Vec<i64> {
        crate::labels::signed(&self.labels, &self.outliers)
    }

    /// The motions (labels, ascending) with fewer than [`MIN_MOTION_POINTS`] inliers of their own:
    /// with n given, bodies the solver did not find (their F's describe almost nothing), often
    /// beside two bodies one F explains together, or a small body among many wrong matches. Empty
    /// when every motion is found.
    pub fn weak_motions(&self) -> Vec<usize> {
        weak_motions_among(&self.labels, &self.outliers, self.motions)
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
                let cost = MultibodyCost::new(problem, None);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weak_motions_are_those_with_fewer_points_than_asked() {
        // Motion 0 has 8 points, motion 1 seven, motion 2 none; 7 is not a motion of the 3.
        let labels = [[Some(0); 8], [Some(1); 8]].concat();
        let mut labels = [labels, vec![None, Some(7)]].concat();
        labels[15] = None;
        assert_eq!(weak_motions_of(labels.clone(), 3), [1, 2]);
        assert_eq!(weak_motions_of(labels.clone(), 1), Vec::<usize>::new());
        labels[0] = Some(1);
        assert_eq!(weak_motions_of(labels, 2), [0]);
    }
}
