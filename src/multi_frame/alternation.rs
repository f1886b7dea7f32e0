//! The perspective alternation (DESIGN.md §4): initialise a segmentation, then alternate per-motion
//! Sturm–Triggs factorisation and subspace segmentation (GPCA or LSA) of the depth-scaled trajectories
//! until the labels stop changing; the GPCA variants end with rounds of reassignment to the best
//! fitting motion, `siminit-lsa` keeps a round only while it lowers the rank-4 residual.

use crate::labels;
use crate::multi_frame::motions::{self, MotionEvidence, MotionScore, Split};
use crate::multi_frame::normalized::{objective, Normalized};
use crate::multi_frame::options::Segmenter;
use crate::multi_frame::options::{Method, MultiFrameOptions};
use crate::multi_frame::solution::Segmentation;
use crate::multi_frame::sturm_triggs::Factorization;
use crate::multi_frame::{gpca, interaction, lsa};
use crate::solve_error::SolveError;
use nalgebra::DMatrix;

/// Choose n (given, or the best of the candidates by the residual drop), then segment. With
/// `factorize_affine`, the affine baselines also return the per-motion factorisations of their labels.
pub(crate) fn run(
    data: &Normalized,
    options: &MultiFrameOptions,
    factorize_affine: bool,
) -> Result<(Segmentation, Vec<Factorization>), SolveError> {
    run_with(
        data,
        options,
        factorize_affine,
        |_, _, _| Ok(None),
        |_, _| None,
    )
}

/// A candidate's new labels, their factorisations, and how its affinity splits.
pub(crate) type Relabelled = (Vec<usize>, Vec<Factorization>, Split);

/// [`run`], where, when n is estimated (the candidates on the thread pool, [`motions::estimate`]),
/// `relabel` (given n and the candidate's labels and factorisations) may replace each candidate's
/// labels and score how they split (`fused-lsa`); a relabelled candidate's factorisations are those
/// of its new labels, and its residual is the lower of the two segmentations': each is a rank-4 fit of n groups, and each misleads alone (the alternation can
/// stall in a poor segmentation at a large n; the relabelled groups, factorised from scratch, can
/// fit worse than the alternation's on real sequences). `epipolar` may score each candidate's final
/// labels ([`super::epipolar::score`], `fused-lsa`).
pub(crate) fn run_with(
    data: &Normalized,
    options: &MultiFrameOptions,
    factorize_affine: bool,
    relabel: impl Fn(usize, &[usize], &[Factorization]) -> Result<Option<Relabelled>, SolveError>
        + Sync
        + Send,
    epipolar: impl Fn(&[usize], usize) -> Option<f64> + Sync + Send,
) -> Result<(Segmentation, Vec<Factorization>), SolveError> {
    if let Some(n) = options.motions {
        let evidence = motions::given(n, data.len())?;
        return alternate(data, options, evidence, factorize_affine);
    }
    let (evidence, (mut segmentation, facts)) =
        motions::estimate(data.len(), options.max_motions, |n| {
            let mut result = alternate(data, options, MotionEvidence::candidate(n), true)?;
            let rms = |facts: &[Factorization]| (objective(facts) / data.len() as f64).sqrt();
            let mut residual = rms(&result.1);
            let split = if n >= 2 && residual >= motions::EXACT {
                match relabel(n, &result.0.labels, &result.1)? {
                    Some((labels, facts, split)) => {
                        // The answer's factorisations are those of its labels; the residual scored is
                        // the lower of the two segmentations'.
                        result.1 = facts;
                        result.0.labels = labels;
                        residual = residual.min(rms(&result.1));
                        Some(split)
                    }
                    None => None,
                }
            } else {
                None
            };
            let score = MotionScore {
                motions: n,
                residual,
                split,
                epipolar: epipolar(&result.0.labels, n),
            };
            Ok((score, result))
        })?;
    segmentation.evidence = evidence;
    Ok((segmentation, facts))
}

/// Initialise and alternate for the n of `evidence`.
fn alternate(
    data: &Normalized,
    options: &MultiFrameOptions,
    evidence: MotionEvidence,
    factorize_affine: bool,
) -> Result<(Segmentation, Vec<Factorization>), SolveError> {
    let n = evidence.motions;
    let deadline = &options.deadline;
    let segment_with = |m: &DMatrix<f64>| -> Result<Vec<usize>, SolveError> {
        Ok(labels::canonical(&match options.method.segmenter() {
            Segmenter::Gpca => gpca::segment(m, n, options.seed, deadline)?,
            Segmenter::Lsa => lsa::segment(m, n, options.seed, deadline)?,
        }))
    };
    let mut labels = match options.method {
        Method::DepthinitGpca | Method::DepthinitLsa => {
            segment_with(&data.scaled(&DMatrix::from_element(data.frames(), data.len(), 1.0)))?
        }
        Method::SiminitLsa => labels::canonical(&interaction::segment(
            &data.affine(),
            n,
            options.seed,
            deadline,
        )?),
        _ => segment_with(&data.affine())?,
    };
    options.deadline.check()?;
    if options.method.is_affine() {
        let facts = if factorize_affine {
            data.factorize(&labels, n, &options.deadline)?
        } else {
            Vec::new()
        };
        return Ok((Segmentation::new(labels, n, 0, true, evidence), facts));
    }
    let (mut iterations, mut converged) = (0, false);
    let mut facts = data.factorize(&labels, n, &options.deadline)?;
    // GPCA's rounds may cycle without settling: the round of smallest total rank-4 residual is kept
    // then (the last round is worse on Hopkins155: depthinit-gpca 7.68 against 7.20 %, seginit-gpca
    // 7.83 against 6.77; for LSA the last round is better, 2.39 against 2.61 % depthinit-lsa).
    let gpca = options.method.segmenter() == Segmenter::Gpca;
    let mut best = gpca.then(|| (objective(&facts), labels.clone(), facts.clone()));
    // Every round's labels so far, the start's first. A round's labels are a function of the
    // labels before it alone (their factorisations, the depths and the segmenter's fixed seed follow
    // from them), so labels seen before begin a cycle that repeats to the last round.
    let mut seen = vec![labels.clone()];
    while iterations < options.max_iterations {
        options.deadline.check()?;
        iterations += 1;
        let next = segment_with(&data.scaled(&data.best_depths(&facts, deadline)?))?;
        if next == labels {
            converged = true;
            break;
        }
        if let Some(first) = cycle_start(&seen, &next, options.method.descends()) {
            // The rounds left repeat seen[first..]: the last round's labels are read off the
            // cycle and factorised as that round would have; the GPCA variants' best round is
            // among those already seen.
            let last = cycle_round(first, iterations, options.max_iterations);
            if !gpca {
                let cycled = seen.swap_remove(last);
                facts = data.refactorize(&cycled, n, (&labels, &facts), deadline)?;
                labels = cycled;
            }
            iterations = options.max_iterations;
            break;
        }
        // A motion whose tracks did not change keeps its factorisation.
        let next_facts = data.refactorize(&next, n, (&labels, &facts), deadline)?;
        if options.method.descends() && objective(&next_facts) >= objective(&facts) {
            converged = true;
            break;
        }
        seen.push(next.clone());
        (labels, facts) = (next, next_facts);
        if let Some(best) = best.as_mut().filter(|b| objective(&facts) < b.0) {
            *best = (objective(&facts), labels.clone(), facts.clone());
        }
    }
    if let Some((_, best_labels, best_facts)) = best.filter(|_| !converged) {
        (labels, facts) = (best_labels, best_facts);
    }
    if gpca {
        (labels, facts) = data.polish(labels, facts, n, &options.deadline)?;
    }
    Ok((
        Segmentation::new(labels, n, iterations, converged, evidence),
        facts,
    ))
}

/// The round at which labels `next` were first seen in `seen` (round 0 the start's): the
/// alternation has entered a cycle there. None where they are new, and for a method whose rounds
/// must lower the residual (they cannot return to a labelling).
fn cycle_start(seen: &[Vec<usize>], next: &[usize], descends: bool) -> Option<usize> {
    if descends {
        return None;
    }
    seen.iter().position(|labels| labels.as_slice() == next)
}

/// Where round `last` falls in a cycle that began at round `first` and returned there at round
/// `returned`: rounds first..returned repeat, so round t >= first is round first + (t - first) mod
/// (returned - first).
fn cycle_round(first: usize, returned: usize, last: usize) -> usize {
    first + (last - first) % (returned - first)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic map with a tail and a cycle, iterated as the alternation iterates its
    /// labels: the round read off the first return equals the round iterated to the end.
    #[test]
    fn a_cycle_gives_the_last_round_it_would_reach() {
        // 0 -> 1 -> 2 -> 3 -> 4 -> 5 -> 2 (tail of 2, cycle of 4), and 6 -> 7 -> 6.
        let step = |x: usize| [1, 2, 3, 4, 5, 2, 7, 6][x];
        for (start, tail) in [(0, 2), (6, 0)] {
            for last in 1..30 {
                let mut x = start;
                let mut seen = vec![vec![x]];
                let mut read = None;
                for round in 1..=last {
                    x = step(x);
                    if read.is_none() {
                        if let Some(first) = cycle_start(&seen, &[x], false) {
                            assert_eq!(first, tail);
                            read = Some(seen[cycle_round(first, round, last)][0]);
                        }
                        seen.push(vec![x]);
                    }
                }
                if let Some(read) = read {
                    assert_eq!(read, x, "start {start}, last round {last}");
                }
            }
        }
        assert_eq!(cycle_start(&[vec![3], vec![4]], &[3], true), None);
        assert_eq!(cycle_start(&[vec![3], vec![4]], &[5], false), None);
    }
}
