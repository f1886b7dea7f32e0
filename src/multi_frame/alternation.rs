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
    while iterations < options.max_iterations {
        options.deadline.check()?;
        iterations += 1;
        let next = segment_with(&data.scaled(&data.best_depths(&facts, deadline)?))?;
        if next == labels {
            converged = true;
            break;
        }
        let next_facts = data.factorize(&next, n, &options.deadline)?;
        if options.method.descends() && objective(&next_facts) >= objective(&facts) {
            converged = true;
            break;
        }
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
