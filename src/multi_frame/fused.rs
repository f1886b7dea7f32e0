//! `fused-lsa`: trajectories with missing entries segmented by the product of three affinities that
//! fail in different places: the perspective subspace affinity of `seginit-lsa`, the two-view
//! co-membership affinity of `pairwise`, and the hypothesis-preference affinity of frame pairs.
//!
//! 1. Fill every missing entry from the motion of the track's image neighbours
//!    ([`super::neighbour_fill`]); observed entries are kept.
//! 2. Run `seginit-lsa` on the filled trajectories, for each candidate n: its
//!    per-motion Sturm–Triggs factorisations give every track depths under the motion it fits best.
//! 3. The LSA affinity of that depth-scaled matrix, times (entry by entry) the [`super::pairwise`]
//!    affinity and the [`super::preference`] affinity of the observed entries, clustered spectrally
//!    into n motions; each motion is then factorised on the filled trajectories. One P x P matrix at
//!    a time, as for the other methods: the preference and LSA affinities are multiplied into the
//!    pairwise one in place.
//!
//! When n is not given, steps 2 and 3 run for every candidate n, and n is chosen by how the fused
//! affinity splits and whether the motions explain each other's tracks ([`super::motions`]).
//!
//! A pair of tracks is thus close only when their subspaces (over all frames, filled where unseen),
//! their two-view labels and their preferences among F hypotheses (over the frame pairs where both
//! are seen) agree; a pair never seen together has affinity 0. When no frame pair has enough tracks
//! for the two-view fits (8 per motion), step 2's segmentation is the answer.

use super::alternation::{run, run_with};
use super::input::{MultiFrameInput, TrackInput};
use super::motions::Split;
use super::normalized::Normalized;
use super::options::MultiFrameOptions;
use super::solution::rejected;
use super::solution::Segmentation;
use super::sturm_triggs::Factorization;
use super::{epipolar, lsa, neighbour_fill, outliers, pairwise, preference, spectral};
use crate::solve_error::SolveError;
use nalgebra::DMatrix;

/// The segmentation, the per-motion factorisations of the filled trajectories, and those
/// trajectories (normalised). The alternation's rounds and the evidence for n are those of step 2.
/// With `reject_outliers`, outliers are judged on the observed entries only.
pub(super) fn segment(
    input: &TrackInput,
    options: &MultiFrameOptions,
) -> Result<(Segmentation, Vec<Factorization>, Normalized), SolveError> {
    let observed = pairwise::visibility(&input.frames);
    let (segmentation, facts, data) = fused(input, &observed, options)?;
    let complete = observed.iter().flatten().all(|&v| v);
    let observed = (!complete).then_some(observed.as_slice());
    let (segmentation, facts) = rejected(segmentation, facts, &data, observed, options)?;
    Ok((segmentation, facts, data))
}

/// Steps 1-3 (`observed`: which entries of `input` are seen, frames x P).
fn fused(
    input: &TrackInput,
    observed: &[Vec<bool>],
    options: &MultiFrameOptions,
) -> Result<(Segmentation, Vec<Factorization>, Normalized), SolveError> {
    let filled = MultiFrameInput {
        frames: neighbour_fill::fill(&input.frames, &options.deadline)?,
    };
    let data = Normalized::new(&filled)?;
    let (seed, deadline) = (options.seed, &options.deadline);
    if options.motions.is_none() {
        let relabel = |n, facts: &[Factorization]| {
            let Some(affinity) = affinity(input, &data, facts, n, options)? else {
                return Ok(None);
            };
            let (labels, values) = spectral::cluster_with_spectrum(affinity, n, seed, deadline)?;
            if values.len() <= n {
                return Ok(None);
            }
            let support = outliers::unique_support(&data, observed, &labels, n, deadline)?;
            let least = support.iter().copied().fold(f64::INFINITY, f64::min);
            Ok(Some((labels, Split::new(values[n - 1], values[n], least))))
        };
        let judge = |labels: &[usize], n| Some(epipolar::score(&input.frames, labels, n));
        let (segmentation, facts) = run_with(&data, options, true, relabel, judge)?;
        return Ok((segmentation, facts, data));
    }
    let (mut segmentation, facts) = run(&data, options, true)?;
    let n = segmentation.motions;
    if n <= 1 {
        return Ok((segmentation, facts, data));
    }
    let Some(fused) = affinity(input, &data, &facts, n, options)? else {
        return Ok((segmentation, facts, data));
    };
    segmentation.labels = spectral::cluster(fused, n, seed, deadline)?;
    let facts = data.factorize(&segmentation.labels, n, deadline)?;
    Ok((segmentation, facts, data))
}

/// Step 3's affinity for n motions, from step 2's factorisations `facts`; None when no frame pair had
/// enough tracks for the two-view fits (step 2's segmentation is then the answer).
fn affinity(
    input: &TrackInput,
    data: &Normalized,
    facts: &[Factorization],
    n: usize,
    options: &MultiFrameOptions,
) -> Result<Option<DMatrix<f64>>, SolveError> {
    let deadline = &options.deadline;
    let scaled = data.scaled(&data.best_depths(facts, deadline)?);
    let mut votes = pairwise::affinity(&input.frames, n, options.seed, deadline)?;
    if votes.iter().all(|&v| v == 0.0) {
        return Ok(None);
    }
    preference::weigh(
        &input.frames,
        crate::two_view::points_sampled(n),
        options.seed,
        deadline,
        &mut votes,
    )?;
    let fused = lsa::weighted_affinity(&scaled, lsa::DIMS_PER_MOTION * n, votes, deadline)?;
    Ok(Some(fused))
}
