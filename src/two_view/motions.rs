//! Stage 7 of the two-view pipeline, n estimation.
//!
//! The number of motions (DESIGN.md §3 step 3, and its robust counterpart).
//!
//! Algebraic evidence: with exact data rank(L_i) is M_i^2 for i < n, M_n^2 - 1 at i = n and smaller
//! beyond. The rank of each L_i is read off the relative gaps of its singular values (scale-free: the
//! Veronese embedding makes the spectrum of L_i decay by orders of magnitude with the degree, so
//! absolute or energy thresholds mislead); a candidate whose rank is M_i^2 - 1 is a clean fit.
//!
//! With noise or wrong matches no such gap exists, so each candidate n is fitted (robustly, with its
//! outliers) and n is the candidate of lowest score ([`score`]: its answer's labelling energy plus one
//! F's model cost per motion) among those in which every motion is meaningful on its own ([`alone`]):
//! a contrario (see [`contrario`](super::contrario)), on the correspondences that no other motion
//! explains (farther from each other motion than its inlier threshold), with NFA < 1, and it has at
//! least MIN_OWNED inliers. One motion competes only when no larger candidate also has a consensus
//! there of at least MIN_OWNED points for every motion ([`choose`]). A near-duplicate of a motion, or
//! one that only shares another body's noise, explains almost nothing the others leave; a motion
//! fitted through stray points and the noise tails of the others explains them no better than chance;
//! a true motion stays meaningful once the others have taken their points. The score alone fails:
//! n + 1 motions mostly fit better, because near-duplicate motions split a body's noise between them
//! (measured offline on the candidates' fits: without the model cost it chose n right on 88 of the
//! 155 Hopkins155 pairs and split 12 of the 14 one-motion AdelaideRMF pairs; with it, it still split
//! 9 of the 14), so it only ranks the candidates the a-contrario test admits. The unique support (the smallest fraction of a motion's inliers within 3 sigma of it and
//! beyond 3 sigma of every other) was the criterion before the a-contrario test, at 1/2, and is still
//! reported: it both over- and undercounts on real pairs (a small motion close to a large one in
//! epipolar geometry owns few points uniquely at the large one's noise level, yet is highly meaningful
//! on the points the large one leaves). Measured (Hopkins155 first and last frames, n estimated,
//! BENCHMARKS.md): right on 130 of 155 pairs at 7.92 % mean error; 118 and 9.63 % for the largest
//! candidate that passes the a-contrario test with its consensus floor (the rule before); 76 with the
//! unique support. (The count of meaningful motions of the sequential a-contrario search, reported in
//! the scores, was measured as a criterion and undercounts: on near-affine real pairs one F explains
//! several small motions within a few pixels, so the first motion found is their union.)

use crate::deadline::{Deadline, DeadlineExceeded};
use crate::geometry::nullspace::RowSpectrum;
use crate::geometry::veronese::Veronese;
use crate::labels::DEFAULT_MAX_MOTIONS;
use crate::labels::MAX_MOTIONS;
use crate::solve_error::SolveError;
use crate::two_view::choice;
use crate::two_view::closed_form::multibody::Multibody;
use crate::two_view::contrario::Background;
use crate::two_view::fit::Fit;
use crate::two_view::hypotheses::search::Search;
use crate::two_view::input::points_needed;
use crate::two_view::input::points_sampled;
use crate::two_view::input::Init;
use crate::two_view::input::TwoViewOptions;
use crate::two_view::labelling::smooth::Neighbourhood;
use crate::two_view::problem::try_for_each_embedded_row;
use crate::two_view::problem::Problem;
use crate::two_view::selection::starts::model_cost;
use crate::two_view::solution::CandidateScore;
use nalgebra::DVector;

/// A ratio sigma_k / sigma_{k+1} of consecutive singular values below this marks a null space. A
/// global default: exact data gives ratios near 1e-12, a motion missing from a candidate model gives
/// ratios above 1e-2 in synthetic sweeps.
pub const RANK_GAP: f64 = 1e-3;

/// Smallest singular value of L_n, relative to the largest, that is not rounding error: the
/// triangular factor of an N x M^2 matrix is exact to about N eps relative (4096 rows: 9e-13).
/// Measured: exact synthetic scenes have sigma_1 / sigma_max of 6e-5 to 4e-4 at n = 2, 2e-7 to 2e-6
/// at n = 3 and 2e-9 to 4e-8 at n = 4 (100 points per motion, focal 500 and 900 px, 3 seeds), where
/// the real, noisy Hopkins155 pair `cars6` has 5.5e-16 at n = 4 (sigma_0 exactly 0), which was read as
/// a clean rank deficiency (4 motions, against 2).
pub const RESOLVABLE: f64 = 1e-12;

/// A candidate qualifies when each of its motions has log10 NFA below this on the correspondences
/// the other motions leave: the a-contrario convention (NFA < 1: less than one expected false
/// detection), not tuned.
pub const MAX_LOG10_NFA_ALONE: f64 = 0.0;

/// Fewest inliers a motion must have when n is estimated: twice the 8 an F needs, so that a spurious
/// motion fitted through a handful of stray points (which it then fits almost exactly) does not
/// count.
const MIN_OWNED: usize = 16;

/// Rows of L_n between deadline checks.
const DEADLINE_ROWS: usize = 4096;

/// The candidate numbers of motions: `[motions]` when given, else 1..=max. Checks the range and that
/// there are enough points for every candidate: 8 per motion for the sampling start, M_n^2 - 1 for
/// the closed form alone (`init: algebraic`). Without `max_motions`, max is the largest n <=
/// DEFAULT_MAX_MOTIONS the points support.
pub fn candidates(problem: &Problem, options: &TwoViewOptions) -> Result<Vec<usize>, SolveError> {
    let got = problem.len();
    let need = |n| {
        if options.init == Init::Algebraic {
            points_needed(n)
        } else {
            points_sampled(n)
        }
    };
    if let Some(n) = options.motions {
        SolveError::check_range("motions", n, 1, MAX_MOTIONS)?;
        require_points(n, need(n), got)?;
        return Ok(vec![n]);
    }
    let max = match options.max_motions {
        Some(max) => {
            SolveError::check_range("options.max_motions", max, 1, MAX_MOTIONS)?;
            require_points(max, need(max), got)?;
            max
        }
        None => {
            require_points(1, need(1), got)?;
            (1..=DEFAULT_MAX_MOTIONS)
                .filter(|&n| need(n) <= got)
                .max()
                .unwrap_or(1)
        }
    };
    Ok((1..=max).collect())
}

/// What the closed form says of a candidate n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Algebraic {
    /// sigma_min / sigma_next of L_n.
    pub rank_gap: f64,
    /// Rank of L_n read off its singular-value gaps.
    pub rank: usize,
}

/// The evidence for one candidate n, and its closed-form multibody F (when there are enough points).
#[derive(Debug, Clone)]
pub struct Evidence {
    /// The scores reported in `model_selection`.
    pub score: CandidateScore,
    /// The closed form's multibody F.
    pub multibody: Option<Multibody>,
    algebraic: Option<Algebraic>,
}

impl Evidence {
    /// Combine the closed form's evidence (if computed) with the robust search's n-th motion.
    pub fn new(n: usize, algebraic: Option<(Algebraic, Multibody)>, search: &Search) -> Self {
        let found = search.found.get(n - 1).map(|s| s.significance);
        let (algebraic, multibody) = match algebraic {
            Some((a, mb)) => (Some(a), Some(mb)),
            None => (None, None),
        };
        Self {
            score: CandidateScore {
                motions: n,
                log10_nfa: found.map(|s| s.log10_nfa),
                inliers: found.map_or(0, |s| s.inliers),
                rank_gap: algebraic.map(|a| a.rank_gap),
                rank: algebraic.map(|a| a.rank),
                support: None,
                log10_nfa_alone: None,
                consensus_alone: None,
                score: None,
            },
            multibody,
            algebraic,
        }
    }

    /// Whether the closed form fits this candidate cleanly (see [`is_clean`]).
    pub fn is_clean(&self, points: usize) -> bool {
        self.algebraic
            .is_some_and(|a| is_clean(self.score.motions, &a, points))
    }
}

/// Whether a candidate's algebraic evidence is a clean fit: rank(L_n) = M_n^2 - 1, with at least
/// twice M_n^2 points. (With fewer, a model with too many motions can look clean: one motion's points
/// leave L_n a large null space, and a few gross outliers can cut it down to exactly one dimension.)
pub fn is_clean(n: usize, a: &Algebraic, points: usize) -> bool {
    let m2 = points_needed(n) + 1;
    a.rank + 1 == m2 && points >= 2 * m2
}

/// The smallest, over motions, fraction of a motion's inliers that support it uniquely (within 3
/// sigma of it, beyond 3 sigma of every other motion; sigma: the fit's inlier noise). 1 for a single
/// motion; a motion with fewer than MIN_OWNED inliers scores 0. A near-duplicate motion, or one that
/// only shares the noise of another body, owns almost no point alone.
pub fn unique_support(problem: &Problem, fit: &Fit) -> f64 {
    let n = fit.fundamentals.len();
    if n < 2 {
        return 1.0;
    }
    let limit = 3.0 * fit.sigma_px;
    let d2 = problem.squared_sampson(&fit.fundamentals, 0..problem.len());
    let (mut owned, mut unique) = (vec![0usize; n], vec![0usize; n]);
    for j in (0..problem.len()).filter(|&j| !fit.outliers[j]) {
        let i = fit.labels[j];
        owned[i] += 1;
        let within = |k: usize| d2[k][j].sqrt() <= limit;
        if within(i) && (0..n).all(|k| k == i || !within(k)) {
            unique[i] += 1;
        }
    }
    (0..n)
        .map(|i| {
            if owned[i] < MIN_OWNED {
                0.0
            } else {
                unique[i] as f64 / owned[i] as f64
            }
        })
        .fold(1.0, f64::min)
}

/// How meaningful a candidate's motions are each on their own: on the correspondences that no other
/// motion explains (see [`alone`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alone {
    /// The largest, over the motions, log10 NFA of a motion there; infinite when a motion has fewer
    /// than MIN_OWNED inliers (n > 1), or when no point is left to it.
    pub log10_nfa: f64,
    /// The smallest, over the motions, a-contrario consensus there (points within the motion's
    /// a-contrario scale).
    pub consensus: usize,
}

impl Alone {
    /// Every motion meaningful on what the others leave (NFA < 1), each with at least MIN_OWNED
    /// inliers: a candidate that may be chosen.
    pub fn is_meaningful(&self) -> bool {
        self.log10_nfa < MAX_LOG10_NFA_ALONE
    }

    /// Meaningful, and every motion's consensus there at least MIN_OWNED points: the evidence that
    /// there is more than one motion at all (see [`choose`]).
    pub fn is_firm(&self) -> bool {
        self.is_meaningful() && self.consensus >= MIN_OWNED
    }
}

/// Each motion tested on the correspondences that no other motion
/// explains: those farther from every other motion than its inlier threshold at odds 1
/// ([`Thresholds::reference`](super::fit::Thresholds); 3 sigma of the fit when rejection is off).
/// Not each point's own threshold, as the labels have it: with those, n right on 90 and 57 of the
/// 30 % and 50 % re-paired Hopkins155 pairs against 94 and 64 (the same on the clean pairs and
/// adelaide_static, BENCHMARKS.md). Each motion is tested on those points alone, as AC-RANSAC tests a
/// hypothesis, so a motion that only takes the noise of another body or a few stray points is not
/// meaningful. A motion with fewer than MIN_OWNED inliers scores infinity (a motion fitted through a
/// handful of stray points and noise tails fits them well, and a few of them can be meaningful); a
/// single motion scores its significance on every point.
pub fn alone(problem: &Problem, fit: &Fit, background: &Background) -> Alone {
    let n = fit.fundamentals.len();
    let d2 = problem.squared_sampson(&fit.fundamentals, 0..problem.len());
    let limits: Vec<f64> = match &fit.thresholds {
        Some(t) => t.reference.iter().map(|t| t * t).collect(),
        None => vec![(3.0 * fit.sigma_px).powi(2); n],
    };
    let mut owned = vec![0usize; n];
    for j in (0..problem.len()).filter(|&j| !fit.outliers[j]) {
        owned[fit.labels[j]] += 1;
    }
    let mut alone = Alone {
        log10_nfa: f64::NEG_INFINITY,
        consensus: usize::MAX,
    };
    for i in 0..n {
        let mut left: Vec<f64> = (0..problem.len())
            .filter(|&j| (0..n).all(|k| k == i || d2[k][j] > limits[k]))
            .map(|j| d2[i][j].sqrt())
            .collect();
        let s = background.significance(&mut left);
        let log10_nfa = if n > 1 && owned[i] < MIN_OWNED {
            f64::INFINITY
        } else {
            s.log10_nfa
        };
        // NaN (no point left) counts as not meaningful.
        alone.log10_nfa = if log10_nfa.is_nan() {
            f64::INFINITY
        } else {
            alone.log10_nfa.max(log10_nfa)
        };
        alone.consensus = alone.consensus.min(s.inliers);
    }
    alone
}

/// A candidate's score for the choice of n: its answer's labelling energy (twice the negative
/// log-likelihood of its final labels and the spatial prior, as the choice between starts judges
/// them, [`choice::energy`]) plus one F's GRIC model cost per motion
/// ([`model_cost`](super::selection::starts::model_cost)).
pub fn score(
    problem: &Problem,
    graph: &Neighbourhood,
    fit: &Fit,
    search: &Search,
    beta: f64,
) -> f64 {
    let n = fit.fundamentals.len();
    choice::energy(problem, graph, fit, search, beta) + n as f64 * model_cost(problem.len())
}

/// The chosen candidate (an index of `scores`) when n is estimated from fits: the lowest score
/// ([`score`]) among the candidates whose every motion is meaningful alone ([`Alone::is_meaningful`]);
/// one motion competes only when no candidate of more is firm ([`Alone::is_firm`]): a single
/// motion has no boundary for the spatial prior to charge, so it would win against a small true
/// second body, and a missed motion costs a whole body where a spare one costs the few points it
/// takes. Each candidate is (n, alone, score); one motion always qualifies when nothing else does.
/// Returns the chosen index and the margin of the choice: how much lower its score is than the next
/// eligible candidate's (None when no other is eligible).
/// Measured on Hopkins155's first and last frames (BENCHMARKS.md): mean error with n estimated 7.92
/// % against 9.63 for the largest meaningful candidate with a firm consensus, the rule before.
pub fn choose(candidates: &[(usize, Alone, f64)]) -> (usize, Option<f64>) {
    let firm = candidates.iter().any(|(n, a, _)| *n > 1 && a.is_firm());
    let eligible = |&(n, a, _): &(usize, Alone, f64)| {
        if n == 1 {
            !firm
        } else {
            a.is_meaningful()
        }
    };
    let mut ranked: Vec<usize> = (0..candidates.len())
        .filter(|&i| eligible(&candidates[i]))
        .collect();
    // A stable sort: of equal scores the smaller n wins.
    ranked.sort_by(|&a, &b| candidates[a].2.total_cmp(&candidates[b].2));
    match ranked[..] {
        [] => (0, None),
        [best] => (best, None),
        [best, next, ..] => (best, Some(candidates[next].2 - candidates[best].2)),
    }
}

fn require_points(n: usize, needed: usize, got: usize) -> Result<(), SolveError> {
    if got < needed {
        return Err(SolveError::TooFewPoints {
            motions: n,
            needed,
            got,
            path: "x1",
        });
    }
    Ok(())
}

/// Algebraic evidence for candidate n, and its multibody F (the null vector of L_n). L_n is reduced
/// to its triangular factor block by block (it can be N x 441 for n = 5), with the deadline checked
/// between blocks of rows.
pub fn algebraic(
    problem: &Problem,
    n: usize,
    deadline: &Deadline,
) -> Result<(Algebraic, Multibody), DeadlineExceeded> {
    let m = Veronese::new(3, n).dim();
    let mut rows = RowSpectrum::new(m * m, problem.len());
    try_for_each_embedded_row(problem, n, |j, row| {
        if j % DEADLINE_ROWS == 0 {
            deadline.check()?;
        }
        rows.push(row);
        Ok(())
    })?;
    let s = rows.finish();
    let mb = Multibody::from_null_vector(&s.null_vector, n);
    let a = Algebraic {
        rank_gap: gap_ratio(&s.ascending, 0),
        rank: rank(&s.ascending),
    };
    Ok((a, mb))
}

/// sigma_k / sigma_{k+1} of ascending singular values (0 when both vanish).
fn gap_ratio(ascending: &DVector<f64>, k: usize) -> f64 {
    match (ascending.get(k), ascending.get(k + 1)) {
        (Some(&a), Some(&b)) if b > 0.0 => a / b,
        _ => 0.0,
    }
}

/// Rank from ascending singular values: M minus the size of the null space, which ends at the
/// sharpest gap sigma_k / sigma_{k+1}, when that ratio is below RANK_GAP (full rank otherwise). Only
/// gaps whose upper value sigma_{k+1} is at least RESOLVABLE times the largest count: below that,
/// singular values are rounding error, and so are their ratios.
pub fn rank(ascending: &DVector<f64>) -> usize {
    let m = ascending.len();
    let floor = RESOLVABLE * ascending.get(m.wrapping_sub(1)).copied().unwrap_or(0.0);
    let sharpest = (0..m.saturating_sub(1))
        .filter(|&k| ascending[k + 1] >= floor && ascending[k + 1] > 0.0)
        .map(|k| (gap_ratio(ascending, k), k))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    match sharpest {
        Some((ratio, k)) if ratio < RANK_GAP => m - (k + 1),
        _ => m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Meaningful with the given smallest consensus alone.
    fn meaningful(consensus: usize) -> Alone {
        Alone {
            log10_nfa: -10.0,
            consensus,
        }
    }

    const NOT: Alone = Alone {
        log10_nfa: f64::INFINITY,
        consensus: 0,
    };

    #[test]
    fn the_lowest_score_among_meaningful_candidates_is_chosen() {
        // n = 3 scores lowest, but one of its motions is not meaningful: n = 2 wins, by 50 over 4.
        let c = [
            (1, meaningful(300), 900.0),
            (2, meaningful(40), 100.0),
            (3, NOT, 50.0),
            (4, meaningful(20), 150.0),
        ];
        assert_eq!(choose(&c), (1, Some(50.0)));
        // A meaningful candidate with a small consensus alone may win on score ...
        let c = [
            (1, meaningful(300), 900.0),
            (2, meaningful(40), 100.0),
            (3, meaningful(9), 60.0),
        ];
        assert_eq!(choose(&c), (2, Some(40.0)));
    }

    #[test]
    fn one_motion_competes_only_when_no_larger_candidate_is_firm() {
        // n = 2 is firm (consensus 40 >= 16): one motion is out, though it scores lower.
        let c = [(1, meaningful(300), 90.0), (2, meaningful(40), 100.0)];
        assert_eq!(choose(&c), (1, None));
        // n = 2 is meaningful but not firm (consensus 9): one motion competes and wins.
        let c = [(1, meaningful(300), 90.0), (2, meaningful(9), 100.0)];
        assert_eq!(choose(&c), (0, Some(10.0)));
        // Nothing but one motion qualifies: the fallback, with no margin.
        let c = [(1, NOT, 90.0), (2, NOT, 10.0)];
        assert_eq!(choose(&c), (0, None));
    }

    #[test]
    fn firm_needs_meaning_and_the_consensus_floor() {
        assert!(meaningful(MIN_OWNED).is_firm());
        assert!(!meaningful(MIN_OWNED - 1).is_firm());
        assert!(meaningful(MIN_OWNED - 1).is_meaningful());
        assert!(!NOT.is_meaningful() && !NOT.is_firm());
    }
}
