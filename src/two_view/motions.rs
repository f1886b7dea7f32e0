//! The number of motions (DESIGN.md §3 step 3, and its refined counterpart).
//!
//! Algebraic evidence: with exact data rank(L_i) is M_i^2 for i < n, M_n^2 - 1 at i = n and smaller
//! beyond. The rank of each L_i is read off the relative gaps of its singular values (scale-free: the
//! Veronese embedding makes the spectrum of L_i decay by orders of magnitude with the degree, so
//! absolute or energy thresholds mislead); a candidate whose rank is M_i^2 - 1 is a clean fit.
//!
//! With noise of a pixel or so no such gap exists, so each candidate n is fitted and refined, and n is
//! the largest candidate in which every motion has unique support: of the points nearest to it, at
//! least half are within 3 sigma of it and farther than 3 sigma from every other motion (sigma: the
//! candidate's robust noise level). Residual-based scores (GRIC, BIC) fail here: n + 1 motions always
//! fit better, because near-duplicate motions split a body's noise between them, and the multibody
//! cost even rewards duplicates; a duplicate, however, owns almost no point alone.

use super::multibody::{try_for_each_embedded_row, Multibody, Problem};
use super::{
    points_needed, MotionScore, SolveError, TwoViewOptions, DEFAULT_MAX_MOTIONS, MAX_MOTIONS,
};
use crate::deadline::{Deadline, DeadlineExceeded};
use crate::geometry::fundamental::{homogeneous, sampson_distance};
use crate::geometry::nullspace::RowSpectrum;
use crate::geometry::veronese::Veronese;
use nalgebra::{DVector, Matrix3};

/// A ratio sigma_k / sigma_{k+1} of consecutive singular values below this marks a null space. A
/// global default: exact data gives ratios near 1e-12, a motion missing from a candidate model gives
/// ratios above 1e-2 in synthetic sweeps.
pub const RANK_GAP: f64 = 1e-3;
/// Smallest fraction of its points a motion must support uniquely (a global default).
pub const MIN_UNIQUE_SUPPORT: f64 = 0.5;
/// Fewest points a motion must be nearest to when n is estimated: twice the 8 an F needs, so that a
/// spurious motion fitted through a handful of stray points (which it then fits almost exactly) does
/// not count.
const MIN_OWNED: usize = 16;
/// Rows of L_n between deadline checks.
const DEADLINE_ROWS: usize = 4096;
/// Median of the chi-square distribution with 1 degree of freedom (E d^2 = sigma^2 for Sampson).
const CHI2_1_MEDIAN: f64 = 0.454_936;

/// The candidate numbers of motions: `[motions]` when given, else 1..=max (see [`max_candidates`]).
/// Checks the range and that there are enough points (M_n^2 - 1) for every candidate.
pub fn candidates(problem: &Problem, options: &TwoViewOptions) -> Result<Vec<usize>, SolveError> {
    let got = problem.len();
    if let Some(n) = options.motions {
        check_range(n, "motions")?;
        require_points(n, got)?;
        return Ok(vec![n]);
    }
    Ok((1..=max_candidates(options.max_motions, got)?).collect())
}

/// Whether a candidate's algebraic evidence is a clean fit: rank(L_n) = M_n^2 - 1, with at least
/// twice M_n^2 points. (With fewer, a model with too many motions can look clean: one motion's points
/// leave L_n a large null space, and a few gross outliers can cut it down to exactly one dimension.)
pub fn is_clean(score: &MotionScore, points: usize) -> bool {
    let m2 = points_needed(score.motions) + 1;
    score.rank + 1 == m2 && points >= 2 * m2
}

/// The noise level (px) implied by residuals: sqrt(median d^2 / median chi2_1), floored at 1e-9 px.
pub fn noise_sigma(residuals_px: &[f64]) -> f64 {
    let mut sq: Vec<f64> = residuals_px.iter().map(|d| d * d).collect();
    if sq.is_empty() {
        return 1e-9;
    }
    let mid = sq.len() / 2;
    sq.select_nth_unstable_by(mid, f64::total_cmp);
    (sq[mid] / CHI2_1_MEDIAN).sqrt().max(1e-9)
}

/// The smallest, over motions, fraction of a motion's nearest points that support it uniquely (within
/// 3 sigma of it, beyond 3 sigma of every other motion). 1 for a single motion; a motion with fewer
/// than MIN_OWNED nearest points scores 0.
pub fn unique_support(problem: &Problem, fundamentals: &[Matrix3<f64>], sigma: f64) -> f64 {
    let n = fundamentals.len();
    if n < 2 {
        return 1.0;
    }
    let limit = 3.0 * sigma;
    let (mut owned, mut unique) = (vec![0usize; n], vec![0usize; n]);
    for (p, q) in problem.x1.iter().zip(&problem.x2) {
        let (p, q) = (homogeneous(p), homogeneous(q));
        let d: Vec<f64> = fundamentals
            .iter()
            .map(|f| sampson_distance(f, &p, &q))
            .collect();
        let i = (0..n).min_by(|&a, &b| d[a].total_cmp(&d[b])).unwrap_or(0);
        owned[i] += 1;
        if d[i] <= limit && (0..n).all(|k| k == i || d[k] > limit) {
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

/// The largest n to try: `max_motions` when given (strict: the points must support it), otherwise the
/// largest n <= DEFAULT_MAX_MOTIONS that the number of points supports.
fn max_candidates(max_motions: Option<usize>, got: usize) -> Result<usize, SolveError> {
    match max_motions {
        Some(max) => {
            check_range(max, "options.max_motions")?;
            require_points(max, got)?;
            Ok(max)
        }
        None => {
            require_points(1, got)?;
            Ok((1..=DEFAULT_MAX_MOTIONS)
                .filter(|&n| points_needed(n) <= got)
                .max()
                .unwrap_or(1))
        }
    }
}

fn check_range(n: usize, path: &str) -> Result<(), SolveError> {
    if n == 0 || n > MAX_MOTIONS {
        return Err(SolveError::InvalidInput {
            message: format!("{path} must be between 1 and {MAX_MOTIONS}, got {n}"),
            path: Some(path.into()),
        });
    }
    Ok(())
}

fn require_points(n: usize, got: usize) -> Result<(), SolveError> {
    let needed = points_needed(n);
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

/// Algebraic evidence for candidate n, and its multibody F (the null vector of L_n). The score starts
/// as the gap ratio sigma_min / sigma_next; the unique support replaces it when candidates are refined.
/// L_n is reduced to its triangular factor block by block (it can be N x 441 for n = 5), with the
/// deadline checked between blocks of rows.
pub fn algebraic(
    problem: &Problem,
    n: usize,
    deadline: &Deadline,
) -> Result<(MotionScore, Multibody), DeadlineExceeded> {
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
    let gap = gap_ratio(&s.ascending, 0);
    Ok((
        MotionScore {
            motions: n,
            score: gap,
            rank_gap: gap,
            rank: rank(&s.ascending),
        },
        mb,
    ))
}

/// sigma_k / sigma_{k+1} of ascending singular values (0 when both vanish).
fn gap_ratio(ascending: &DVector<f64>, k: usize) -> f64 {
    match (ascending.get(k), ascending.get(k + 1)) {
        (Some(&a), Some(&b)) if b > 0.0 => a / b,
        _ => 0.0,
    }
}

/// Rank from ascending singular values: M minus the size of the null space, which ends at the
/// sharpest gap sigma_k / sigma_{k+1}, when that ratio is below RANK_GAP (full rank otherwise).
pub fn rank(ascending: &DVector<f64>) -> usize {
    let m = ascending.len();
    let sharpest = (0..m.saturating_sub(1))
        .map(|k| (gap_ratio(ascending, k), k))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    match sharpest {
        Some((ratio, k)) if ratio < RANK_GAP => m - (k + 1),
        _ => m,
    }
}
