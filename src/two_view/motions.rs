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
//! outliers), and n is the largest candidate in which every motion is meaningful on its own: a
//! contrario (see [`contrario`](super::contrario)), on the correspondences that no other motion
//! explains (farther from each other motion than its inlier threshold), with NFA < 1 and a
//! consensus there of at least MIN_OWNED points, and it has at least MIN_OWNED inliers. A
//! near-duplicate of a motion, or one that only shares another body's noise, explains almost nothing
//! the others leave; a motion fitted through stray points and the noise tails of the others explains
//! them no better than chance; a true motion stays meaningful once the others have taken their
//! points. Residual-based scores (GRIC, BIC) fail here: n + 1 motions always fit better, because
//! near-duplicate motions split a body's noise between them. The unique support (the smallest
//! fraction of a motion's inliers within 3 sigma of it and beyond 3 sigma of every other) was the
//! criterion before, at 1/2, and is still reported: it both over- and undercounts on real pairs (a
//! small motion close to a large one in epipolar geometry owns few points uniquely at the large
//! one's noise level, yet is highly meaningful on the points the large one leaves). Measured
//! (Hopkins155 first and last frames, n estimated): right on 121 of 155 pairs with this test when it came (118 since the
//! neighbourhood consensus, BENCHMARKS.md), 76 with
//! the unique support (BENCHMARKS.md has the other data sets). (The count of meaningful motions of
//! the sequential a-contrario search, reported in the scores, was measured as a criterion and
//! undercounts: on near-affine real pairs one F explains several small motions within a few pixels,
//! so the first motion found is their union.)

use crate::deadline::{Deadline, DeadlineExceeded};
use crate::geometry::nullspace::RowSpectrum;
use crate::geometry::veronese::Veronese;
use crate::labels::DEFAULT_MAX_MOTIONS;
use crate::labels::MAX_MOTIONS;
use crate::solve_error::SolveError;
use crate::two_view::closed_form::multibody::Multibody;
use crate::two_view::contrario::Background;
use crate::two_view::fit::Fit;
use crate::two_view::hypotheses::search::Search;
use crate::two_view::input::points_needed;
use crate::two_view::input::points_sampled;
use crate::two_view::input::Init;
use crate::two_view::input::TwoViewOptions;
use crate::two_view::problem::try_for_each_embedded_row;
use crate::two_view::problem::Problem;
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

/// The largest, over motions, log10 NFA of a motion on the correspondences that no other motion
/// explains: those farther from every other motion than its inlier threshold at odds 1
/// ([`Thresholds::reference`](super::fit::Thresholds); 3 sigma of the fit when rejection is off).
/// Not each point's own threshold, as the labels have it: with those, n right on 90 and 57 of the
/// 30 % and 50 % re-paired Hopkins155 pairs against 94 and 64 (the same on the clean pairs and
/// adelaide_static, BENCHMARKS.md). Each motion is tested on those points alone, as AC-RANSAC tests a
/// hypothesis, so a motion that only takes the noise of another body or a few stray points is not
/// meaningful. A motion with fewer than MIN_OWNED inliers, or whose a-contrario consensus on those
/// points is smaller than MIN_OWNED, scores infinity (as for the inliers: a motion fitted through a
/// handful of stray points and noise tails fits them well, and a few of them can be meaningful;
/// measured on Hopkins155 before the rank floor of [`rank`]: n right on 120 of 155 pairs with that
/// rule, 112 without); a single motion scores its significance on every point.
pub fn alone_log10_nfa(problem: &Problem, fit: &Fit, background: &Background) -> f64 {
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
    let mut worst = f64::NEG_INFINITY;
    for i in 0..n {
        if n > 1 && owned[i] < MIN_OWNED {
            return f64::INFINITY;
        }
        let mut left: Vec<f64> = (0..problem.len())
            .filter(|&j| (0..n).all(|k| k == i || d2[k][j] > limits[k]))
            .map(|j| d2[i][j].sqrt())
            .collect();
        let s = background.significance(&mut left);
        if n > 1 && s.inliers < MIN_OWNED {
            return f64::INFINITY;
        }
        worst = worst.max(s.log10_nfa);
    }
    worst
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
