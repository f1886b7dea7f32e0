//! The number of motions from the embedded data (DESIGN.md §3 step 3): with exact data rank(L_i) is
//! M_i^2 for i < n, M_n^2 - 1 at i = n and smaller beyond. The rank of each L_i is read off the
//! relative gaps of its singular values (scale-free: the Veronese embedding makes the spectrum of L_i
//! decay by orders of magnitude with the degree, so absolute or energy thresholds mislead), and n is the
//! first i whose rank is M_i^2 - 1. With noise of a pixel or so no such gap exists (see BENCHMARKS.md);
//! then n is the candidate with the smallest ratio sigma_min / sigma_next.

use super::multibody::{embedded_data, Multibody, Problem};
use super::{points_needed, ModelSelection, MotionScore, SolveError, TwoViewOptions, DEFAULT_MAX_MOTIONS, MAX_MOTIONS};
use crate::geometry::nullspace;
use nalgebra::DVector;

/// A ratio sigma_k / sigma_{k+1} of consecutive singular values below this marks a null space. A
/// global default: exact data gives ratios near 1e-12, a motion missing from a candidate model gives
/// ratios above 1e-2 in synthetic sweeps.
pub const RANK_GAP: f64 = 1e-3;

/// The multibody F of the chosen n, with the evidence. Uses `options.motions` when given.
pub fn choose(problem: &Problem, options: &TwoViewOptions) -> Result<(Multibody, ModelSelection), SolveError> {
    let got = problem.len();
    if let Some(n) = options.motions {
        check_range(n, "motions")?;
        require_points(n, got)?;
        let (score, mb) = candidate(problem, n);
        return Ok((mb, ModelSelection { estimated: false, scores: vec![score] }));
    }
    let max = max_candidates(options.max_motions, got)?;
    let mut scores = Vec::new();
    let mut best: Option<(f64, Multibody)> = None;
    for n in 1..=max {
        options.deadline.check()?;
        let (score, mb) = candidate(problem, n);
        let full = points_needed(n) + 1;
        let found = score.rank + 1 == full;
        if best.as_ref().is_none_or(|(s, _)| score.score < *s) || found {
            best = Some((score.score, mb));
        }
        scores.push(score);
        if found {
            break;
        }
    }
    let (_, mb) = best.ok_or_else(|| SolveError::Degenerate("no candidate number of motions".into()))?;
    Ok((mb, ModelSelection { estimated: true, scores }))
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
            Ok((1..=DEFAULT_MAX_MOTIONS).filter(|&n| points_needed(n) <= got).max().unwrap_or(1))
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
        return Err(SolveError::TooFewPoints { motions: n, needed, got });
    }
    Ok(())
}

/// Score of candidate n and its multibody F (the null vector of L_n).
fn candidate(problem: &Problem, n: usize) -> (MotionScore, Multibody) {
    let s = nullspace::spectrum(&embedded_data(problem, n));
    let mb = Multibody::from_null_vector(&s.null_vector, n);
    (MotionScore { motions: n, score: gap_ratio(&s.ascending, 0), rank: rank(&s.ascending) }, mb)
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
