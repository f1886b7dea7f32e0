//! The number of motions: checked when given; estimated when not. For each candidate n the
//! trajectories are segmented with the requested method and every group is factorised (Sturm–Triggs);
//! e(n) is the RMS relative rank-4 residual. A candidate that fits exactly (e(n) at rounding level)
//! ends the search and wins. Otherwise:
//!
//! - **`fused-lsa`** scores how its fused affinity at n splits ([`Split`]): the eigenvalues
//!   1 = λ_1 >= λ_2 >= ... of the normalised affinity give the separation (1 - λ_{n+1}) / (1 - λ_n),
//!   large when the affinity has n clean groups and resists an (n+1)-th cut (the relative eigengap of
//!   the normalised Laplacian); and each motion's unique support, the fraction of its tracks that every
//!   other motion rejects as an outlier by the epipolar rule of [`super::outliers`]. n is the
//!   candidate n >= 2 of largest separation among those whose every motion has unique support of at
//!   least [`MIN_UNIQUE_SUPPORT`]; when none has, motions explain each other's tracks, and n = 1.
//!   Then the largest candidate with more motions, if any, whose motions are distinct too and whose
//!   residual is lower by [`MIN_DROP`] per extra motion: the eigengap favours the coarser split when
//!   two of three bodies move alike, and a motion missed merges two bodies (a third of the points),
//!   which costs more than a spare one. Last, a larger candidate still wins when its labels' epipolar
//!   score ([`super::epipolar::score`]: one robust F per motion over a few wide frame pairs, plus a
//!   model cost per motion) is the lowest among the chosen candidate and the larger ones
//!   ([`by_epipolar_score`]).
//! - the other methods (and `fused-lsa` when no frame pair has enough tracks for its affinity) use
//!   the drop of the residual: n is the candidate with the largest drop e(n-1) / e(n), if that drop is
//!   at least [`MIN_DROP`]; otherwise 1.
//!
//! Why not the residual for `fused-lsa`: on real sequences the rank-4 residual often does not drop at
//! the true n (dependent motions share subspaces; Hopkins155 `1R2TCR_g23`), and it is not monotone
//! in n. Why the unique support for n = 1: a single body split in two by the affinity (far and near
//! points, or two image regions) can look like two clean groups, but each half's epipolar geometry
//! explains the other half; two bodies' do not. BENCHMARKS.md has the measurements.

use super::input::MIN_POINTS_PER_MOTION;
use crate::labels::MAX_MOTIONS;
use crate::solve_error::SolveError;

/// Smallest residual drop that justifies one more motion.
pub const MIN_DROP: f64 = 2.0;
/// Smallest fraction of its tracks that every other motion must reject, for each motion of a
/// candidate, for the candidate to count (a global default; the same role and value as the two-view
/// solver's unique support).
pub const MIN_UNIQUE_SUPPORT: f64 = 0.5;
/// Residuals below this count as exact (avoids dividing rounding noise by rounding noise).
pub const EXACT: f64 = 1e-12;

/// The scores of one candidate n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionScore {
    /// Candidate n.
    pub motions: usize,
    /// RMS relative rank-4 residual of the n-motion segmentation.
    pub residual: f64,
    /// How the fused affinity splits into n motions (`fused-lsa`, n >= 2, when it was built).
    pub split: Option<Split>,
    /// The epipolar score of the n-motion labels ([`super::epipolar::score`]; `fused-lsa`):
    /// infinite when some motion has too few tracks in a frame pair.
    pub epipolar: Option<f64>,
}

/// How an affinity splits into n groups, and how distinct the n motions are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Split {
    /// λ_n and λ_{n+1}, the n-th and (n+1)-th largest eigenvalues of the normalised affinity.
    pub eigenvalues: [f64; 2],
    /// (1 - λ_{n+1}) / (1 - λ_n).
    pub separation: f64,
    /// The smallest, over the n motions, fraction of a motion's tracks that every other motion rejects.
    pub unique_support: f64,
}

impl Split {
    /// The split of eigenvalues λ_n, λ_{n+1} and the motions' unique support.
    pub fn new(lambda_n: f64, lambda_next: f64, unique_support: f64) -> Self {
        Self {
            eigenvalues: [lambda_n, lambda_next],
            separation: (1.0 - lambda_next).max(0.0) / (1.0 - lambda_n).max(EXACT),
            unique_support,
        }
    }
}

/// Which rule decided n.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Criterion {
    /// n was given.
    Given,
    /// A candidate fitted exactly (residual at rounding level).
    Exact,
    /// `fused-lsa`: the largest separation among the candidates whose motions are distinct.
    Separation,
    /// `fused-lsa`: more motions than the largest separation, distinct, each halving the residual
    /// on average ([`more_motions`]).
    MoreMotions,
    /// `fused-lsa`: no candidate of 2 or more motions had distinct motions, so 1.
    NoDistinctMotions,
    /// `fused-lsa`: more motions than the split rules chose, whose labels' epipolar energy plus its
    /// motions' model cost is the lowest ([`by_epipolar_score`]).
    Epipolar,
    /// The other methods: the largest residual drop of at least [`MIN_DROP`], else 1.
    ResidualDrop,
}

/// How n was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionEvidence {
    /// The chosen n.
    pub motions: usize,
    /// The rule that chose it.
    pub criterion: Criterion,
    /// One entry per candidate examined (empty when n was given).
    pub scores: Vec<MotionScore>,
    /// How much lower the chosen candidate's epipolar score is than the next lowest among those the
    /// epipolar score compared (the split rules' choice and the larger candidates, [`by_epipolar_score`]):
    /// the larger, the surer; None when it compared fewer than two finite scores.
    pub margin: Option<f64>,
}

impl MotionEvidence {
    /// The evidence of candidate n while the candidates are compared, before any is chosen (no
    /// scores yet; [`estimate`] returns the evidence of the choice).
    pub fn candidate(n: usize) -> Self {
        Self {
            motions: n,
            criterion: Criterion::Exact,
            scores: Vec::new(),
            margin: None,
        }
    }

    /// True when n was estimated (not given).
    pub fn estimated(&self) -> bool {
        self.criterion != Criterion::Given
    }
}

/// Check a given n against the number of points.
pub fn given(n: usize, points: usize) -> Result<MotionEvidence, SolveError> {
    SolveError::check_range("motions", n, 1, MAX_MOTIONS)?;
    check_points(n, points)?;
    Ok(MotionEvidence {
        motions: n,
        criterion: Criterion::Given,
        scores: Vec::new(),
        margin: None,
    })
}

/// Estimate n in 1..=max_motions (capped by the points): `score(n)` segments with n motions and
/// scores the result, with what the caller keeps of it (see the module doc for the choice). The
/// candidates run on the thread pool ([`crate::parallel`]) and are read in order, as a sequential
/// search reads them: the first that fits exactly ends the search (what the later ones found or
/// failed with is dropped), otherwise the first error fails it. Returns the evidence and what
/// `score` kept of the chosen candidate.
pub fn estimate<R: Send>(
    points: usize,
    max_motions: usize,
    score: impl Fn(usize) -> Result<(MotionScore, R), SolveError> + Sync + Send,
) -> Result<(MotionEvidence, R), SolveError> {
    check_points(1, points)?;
    let max = max_motions
        .clamp(1, MAX_MOTIONS)
        .min(points / MIN_POINTS_PER_MOTION);
    let candidates: Vec<usize> = (1..=max).collect();
    let outcomes = crate::parallel::map(&candidates, |&n| score(n));
    let (mut scores, mut kept) = (Vec::with_capacity(max), Vec::with_capacity(max));
    for outcome in outcomes {
        let (score, keep) = outcome?;
        let exact = score.residual < EXACT;
        scores.push(score);
        kept.push(keep);
        if exact {
            break;
        }
    }
    let exact = scores.last().is_some_and(|s| s.residual < EXACT);
    let (motions, criterion, margin) = if exact {
        (scores.len(), Criterion::Exact, None)
    } else {
        by_split(&scores)
            .unwrap_or_else(|| (by_residual_drop(&scores), Criterion::ResidualDrop, None))
    };
    let chosen = kept.swap_remove(motions - 1);
    let evidence = MotionEvidence {
        motions,
        criterion,
        scores,
        margin,
    };
    Ok((evidence, chosen))
}

/// The candidate of largest separation among those whose every motion has unique support of at
/// least [`MIN_UNIQUE_SUPPORT`] (1 when none has), or the largest candidate past it that is worth
/// its extra motions ([`more_motions`]), or a larger one still by the epipolar score
/// ([`by_epipolar_score`], whose margin is returned). None when no candidate has a split.
fn by_split(scores: &[MotionScore]) -> Option<(usize, Criterion, Option<f64>)> {
    if scores.iter().all(|s| s.split.is_none()) {
        return None;
    }
    let best = scores
        .iter()
        .filter_map(|s| s.split.map(|split| (s.motions, split)))
        .filter(|(_, split)| split.unique_support >= MIN_UNIQUE_SUPPORT)
        .max_by(|a, b| a.1.separation.total_cmp(&b.1.separation));
    let Some((chosen, _)) = best else {
        return Some(judged(scores, 1, Criterion::NoDistinctMotions));
    };
    let n = scores
        .iter()
        .filter(|more| more.motions > chosen && more_motions(&scores[chosen - 1], more))
        .map(|more| more.motions)
        .max()
        .unwrap_or(chosen);
    let criterion = if n > chosen {
        Criterion::MoreMotions
    } else {
        Criterion::Separation
    };
    Some(judged(scores, n, criterion))
}

/// `chosen` by `criterion`, or the larger candidate the epipolar score prefers, with the margin.
fn judged(
    scores: &[MotionScore],
    chosen: usize,
    criterion: Criterion,
) -> (usize, Criterion, Option<f64>) {
    let (n, margin) = by_epipolar_score(scores, chosen);
    let criterion = if n > chosen {
        Criterion::Epipolar
    } else {
        criterion
    };
    (n, criterion, margin)
}

/// A candidate with more motions than `chosen` whose labels the tracks' epipolar geometry favours:
/// the lowest epipolar score (energy plus model cost, [`super::epipolar::score`]) among `chosen` and
/// the larger candidates (`chosen` when the energies were not computed), and the margin of that
/// choice ([`MotionEvidence::margin`]). The split rules see the affinity; a missed
/// motion leaves two bodies under one label whose tracks no single F per frame pair explains (a
/// third of the points of a 3-motion scene mislabelled), while a body split in two gains only its
/// noise. Measured on Hopkins155 (BENCHMARKS.md, "Number of motions estimated").
fn by_epipolar_score(scores: &[MotionScore], chosen: usize) -> (usize, Option<f64>) {
    let Some(base) = scores[chosen - 1].epipolar.filter(|v| !v.is_nan()) else {
        return (chosen, None);
    };
    let mut compared: Vec<(usize, f64)> = std::iter::once((chosen, base))
        .chain(
            scores
                .iter()
                .filter(|s| s.motions > chosen)
                .filter_map(|s| s.epipolar.map(|v| (s.motions, v)))
                .filter(|(_, v)| !v.is_nan()),
        )
        .collect();
    // A stable sort: of equal scores `chosen` (first) wins.
    compared.sort_by(|a, b| a.1.total_cmp(&b.1));
    let margin = compared
        .get(1)
        .map(|next| next.1 - compared[0].1)
        .filter(|m| m.is_finite());
    (compared[0].0, margin)
}

/// Whether `more` (more motions than `chosen`) is worth its motions although its affinity separates
/// less cleanly: its motions are distinct (unique support of at least [`MIN_UNIQUE_SUPPORT`]) and
/// each motion more lowers the residual by the drop the other methods ask of a motion
/// ([`MIN_DROP`]) on average: e(chosen) / e(more) >= MIN_DROP^(more - chosen). The two mistakes cost
/// differently: a missed motion merges two bodies, a third of the points on a 3-motion scene, and an
/// affinity's eigengap often favours that coarser split (two of three bodies alike); bodies merged
/// under one motion leave a residual that splitting them cuts by half or more, a body split in two
/// does not.
fn more_motions(chosen: &MotionScore, more: &MotionScore) -> bool {
    let extra = (more.motions - chosen.motions) as i32;
    more.split
        .is_some_and(|split| split.unique_support >= MIN_UNIQUE_SUPPORT)
        && chosen.residual.max(EXACT) / more.residual.max(EXACT) >= MIN_DROP.powi(extra)
}

/// The candidate after the largest residual drop of at least [`MIN_DROP`], else 1.
fn by_residual_drop(scores: &[MotionScore]) -> usize {
    let drop = |s: &[MotionScore]| s[0].residual.max(EXACT) / s[1].residual.max(EXACT);
    scores
        .windows(2)
        .filter(|w| drop(w) >= MIN_DROP)
        .max_by(|a, b| drop(a).total_cmp(&drop(b)))
        .map_or(1, |w| w[1].motions)
}

fn check_points(n: usize, points: usize) -> Result<(), SolveError> {
    let needed = n * MIN_POINTS_PER_MOTION;
    if points < needed {
        return Err(SolveError::TooFewPoints {
            motions: n,
            needed,
            got: points,
            path: "frames",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn residual(motions: usize, residual: f64) -> MotionScore {
        MotionScore {
            motions,
            residual,
            split: None,
            epipolar: None,
        }
    }

    /// The n chosen among candidates 1..=4: n = 1 with residual `one` and no split, n = 2, 3, 4 with
    /// (lambda_n, lambda_n+1, unique support, residual) from `cands`.
    fn chosen(one: f64, cands: [(f64, f64, f64, f64); 3]) -> usize {
        chosen_with(one, cands, [None; 4]).0
    }

    /// [`chosen`] with each candidate's epipolar score, and the criterion.
    fn chosen_with(
        one: f64,
        cands: [(f64, f64, f64, f64); 3],
        epipolar: [Option<f64>; 4],
    ) -> (usize, Criterion, Option<f64>) {
        let (evidence, n) = estimate(100, 4, |n| {
            let (split, residual) = match n {
                1 => (None, one),
                _ => {
                    let (a, b, u, r) = cands[n - 2];
                    (Some(Split::new(a, b, u)), r)
                }
            };
            let score = MotionScore {
                motions: n,
                residual,
                split,
                epipolar: epipolar[n - 1],
            };
            Ok((score, n))
        })
        .unwrap();
        assert_eq!(evidence.motions, n);
        (n, evidence.criterion, evidence.margin)
    }

    #[test]
    fn more_motions_when_their_epipolar_score_is_lower() {
        // The split rules choose 2 (largest separation, distinct motions; n = 3's residual drop is
        // too small for more_motions).
        let cands = [
            (0.9, 0.1, 0.9, 1e-3),
            (0.95, 0.9, 0.9, 0.8e-3),
            (0.95, 0.9, 0.9, 0.7e-3),
        ];
        assert_eq!(chosen(1.0, cands), 2);
        // 3 scores lowest among 2, 3, 4: it wins.
        let e = [Some(0.0), Some(-100.0), Some(-300.0), Some(-200.0)];
        assert_eq!(
            chosen_with(1.0, cands, e),
            (3, Criterion::Epipolar, Some(100.0))
        );
        // Nothing past 2 scores lower than 2: the split rules' answer stands; and fewer motions are
        // never taken, however they score.
        let e = [Some(-900.0), Some(-100.0), Some(-50.0), Some(f64::INFINITY)];
        assert_eq!(
            chosen_with(1.0, cands, e),
            (2, Criterion::Separation, Some(50.0))
        );
        // No distinct motions at all (unique support 0.1): 1, unless a larger candidate scores lower.
        let alike = cands.map(|(a, b, _, r)| (a, b, 0.1, r));
        let e = [Some(0.0), Some(10.0), Some(-5.0), None];
        assert_eq!(
            chosen_with(1.0, alike, e),
            (3, Criterion::Epipolar, Some(5.0))
        );
        assert_eq!(
            chosen_with(1.0, alike, [None; 4]),
            (1, Criterion::NoDistinctMotions, None)
        );
    }

    #[test]
    fn picks_the_largest_drop() {
        let pick = |e: Vec<f64>| {
            estimate(100, e.len(), |n| Ok((residual(n, e[n - 1]), n)))
                .unwrap()
                .1
        };
        assert_eq!(pick(vec![0.3, 0.2, 0.19, 0.18]), 1);
        assert_eq!(pick(vec![0.3, 0.01, 0.009, 0.008]), 2);
        assert_eq!(pick(vec![0.3, 0.1, 1e-15]), 3);
        assert!(matches!(
            estimate(3, 4, |_| Ok((residual(1, 1.0), ()))),
            Err(SolveError::TooFewPoints { .. })
        ));
        assert!(given(6, 100).is_err() && given(0, 100).is_err() && given(3, 14).is_err());
    }

    #[test]
    fn picks_the_largest_separation_among_distinct_motions() {
        // (lambda_n, lambda_n+1, unique support) for n = 2, 3, 4; separations 2, 20, 1.5; every
        // residual 0.1 (no drop).
        let pick =
            |splits: [(f64, f64, f64); 3]| chosen(0.1, splits.map(|(a, b, u)| (a, b, u, 0.1)));
        let clean_three = [(0.95, 0.9, 0.9), (0.99, 0.8, 0.8), (0.8, 0.7, 0.6)];
        assert_eq!(pick(clean_three), 3);
        // Candidate 3's motions explain each other's tracks: the best of the others.
        let two = [(0.95, 0.9, 0.9), (0.99, 0.8, 0.3), (0.8, 0.7, 0.6)];
        assert_eq!(pick(two), 2);
        // No candidate's motions are distinct: one motion, whatever the separations.
        let one = [(0.95, 0.9, 0.2), (0.99, 0.8, 0.4), (0.8, 0.7, 0.1)];
        assert_eq!(pick(one), 1);
        // An exact fit ends the search: the later candidates' scores and failures are dropped.
        let exact = estimate(100, 4, |n| match n {
            2 => Ok((residual(n, 0.0), n)),
            4 => Err(SolveError::Degenerate("after the exact fit".into())),
            _ => Ok((residual(n, 0.1), n)),
        })
        .unwrap();
        assert_eq!(
            (exact.0.motions, exact.0.criterion, exact.1),
            (2, Criterion::Exact, 2)
        );
        assert_eq!(exact.0.scores.len(), 2);
        // Otherwise the first failure in candidate order fails the search.
        let failed = estimate(100, 4, |n| match n {
            3 => Err(SolveError::Degenerate("three".into())),
            _ => Ok((residual(n, 0.1), n)),
        });
        assert!(matches!(failed, Err(SolveError::Degenerate(m)) if m == "three"));
        let split = Split::new(0.99, 0.8, 1.0);
        assert!((split.separation - 20.0).abs() < 1e-9);
    }

    #[test]
    fn takes_more_distinct_motions_that_halve_the_residual() {
        // (lambda_n, lambda_n+1, unique support, residual) for n = 2, 3, 4; n = 1 has residual 0.4.
        // Separations 20, 2, 1.5: the eigengap alone says 2.
        let pick = |cands| chosen(0.4, cands);
        // Two bodies merged at n = 2: n = 3's distinct motions cut the residual by 2.5.
        let merged = [
            (0.99, 0.8, 1.0, 0.1),
            (0.95, 0.9, 0.9, 0.04),
            (0.8, 0.7, 0.6, 0.035),
        ];
        assert_eq!(pick(merged), 3);
        // The same drop, but n = 3's motions explain each other's tracks: 2.
        let split_body = [
            (0.99, 0.8, 1.0, 0.1),
            (0.95, 0.9, 0.3, 0.04),
            (0.8, 0.7, 0.6, 0.035),
        ];
        assert_eq!(pick(split_body), 2);
        // Distinct motions but a drop of 1.5 only (a body's noise split in two): 2.
        let small_drop = [
            (0.99, 0.8, 1.0, 0.1),
            (0.95, 0.9, 0.9, 0.066),
            (0.8, 0.7, 0.6, 0.06),
        ];
        assert_eq!(pick(small_drop), 2);
        // The largest that qualifies: 4 (10x for two motions more).
        let four = [
            (0.99, 0.8, 1.0, 0.1),
            (0.95, 0.9, 0.9, 0.04),
            (0.8, 0.7, 0.6, 0.01),
        ];
        assert_eq!(pick(four), 4);
        // 3 does not (1.5x), 4 does (5x for two more): 4.
        let past_three = [
            (0.99, 0.8, 1.0, 0.1),
            (0.95, 0.9, 0.9, 0.066),
            (0.8, 0.7, 0.6, 0.02),
        ];
        assert_eq!(pick(past_three), 4);
        // 4 halves 3's residual but not 2's twice over (3x): 2.
        let not_enough = [
            (0.99, 0.8, 1.0, 0.09),
            (0.95, 0.9, 0.9, 0.066),
            (0.8, 0.7, 0.6, 0.03),
        ];
        assert_eq!(pick(not_enough), 2);
    }
}
