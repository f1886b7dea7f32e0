//! `fused-lsa`: trajectories with missing entries segmented by the product of three affinities that
//! fail in different places: the perspective subspace affinity of `seginit-lsa`, the two-view
//! co-membership affinity of `pairwise`, and the hypothesis-preference affinity of frame pairs.
//!
//! 1. Fill every missing entry from the motion of the track's image neighbours
//!    ([`super::neighbour_fill`]); observed entries are kept.
//! 2. Run `seginit-lsa` on the filled trajectories, for each candidate n: its
//!    per-motion Sturm–Triggs factorisations give every track depths under the motion it fits best.
//! 3. The two-view evidence, the [`super::pairwise`] affinity times (entry by entry) the
//!    [`super::preference`] affinity of the observed entries, is multiplied by the LSA affinity of
//!    step 2's depth-scaled matrix and clustered spectrally into n motions; then by the geometric mean
//!    of that LSA affinity and the one under the depths of the motions the two-view evidence segments
//!    alone, and clustered again. The segmentation of lower total rank-4 residual is kept, its motions
//!    factorised on the filled trajectories. The preference and LSA affinities are multiplied into
//!    the pairwise one in place: one P x P matrix at a time on one thread, as for the other methods;
//!    on more, with n given, the two-view evidence is built beside step 2 (two P x P at once).
//! 4. With three motions or more, merge-and-split moves ([`super::merge_split`]): a motion split in
//!    two by the fused affinity restricted to its tracks, two others merged, where that lowers the
//!    epipolar score and leaves the motions no less distinct (spectral clustering's cut of a large
//!    body beside two smaller ones under one label).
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
use super::normalized::{objective, Normalized};
use super::options::MultiFrameOptions;
use super::solution::rejected;
use super::solution::Segmentation;
use super::spectral;
use super::sturm_triggs::Factorization;
use super::{epipolar, lsa, merge_split, neighbour_fill, outliers, pairwise, preference, sampled};
use crate::labels;
use crate::solve_error::SolveError;
use nalgebra::DMatrix;

/// The segmentation, the per-motion factorisations of the filled trajectories, and those
/// trajectories (normalised). The alternation's rounds and the evidence for n are those of step 2.
/// Above [`sampled::SAMPLED_ABOVE`] tracks, steps 1-4 run on a sample of them and every track is then
/// labelled ([`sampled`]); the rounds and the evidence are the sample's. With `reject_outliers`,
/// outliers are judged on the observed entries only (of all the tracks).
pub(super) fn segment(
    input: &TrackInput,
    options: &MultiFrameOptions,
) -> Result<(Segmentation, Vec<Factorization>, Normalized), SolveError> {
    let observed = pairwise::visibility(&input.frames);
    let tracks = input.frames.first().map_or(0, Vec::len);
    let (segmentation, facts, data) = match sampled::sample_of(tracks, options.seed) {
        None => fused(input, &observed, options)?,
        Some(sample) => {
            let mut left_out = vec![true; tracks];
            sample.iter().for_each(|&j| left_out[j] = false);
            let on_sample = input.without(&left_out);
            let seen = pairwise::visibility(&on_sample.frames);
            let (mut segmentation, _, _) = fused(&on_sample, &seen, options)?;
            let (labels, facts, data) = sampled::label_all(
                input,
                &observed,
                &sample,
                &segmentation.labels,
                segmentation.motions,
                &options.deadline,
            )?;
            segmentation.labels = labels;
            (segmentation, facts, data)
        }
    };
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
    let deadline = &options.deadline;
    let tracks = Tracks {
        input,
        data: &data,
        observed,
    };
    let Some(n) = options.motions else {
        let relabel = |n, labels: &[usize], facts: &[Factorization]| {
            let Some(evidence) = evidence(input, n, options)? else {
                return Ok(None);
            };
            let step_2 = (labels, facts);
            let step_3 = step_3(tracks, evidence, step_2, n, true, options)?;
            let values = &step_3.values;
            if values.len() <= n {
                return Ok(None);
            }
            let least =
                outliers::least_unique_support(&data, observed, &step_3.labels, n, deadline)?;
            let split = Split::new(values[n - 1], values[n], least);
            Ok(Some((step_3.labels, step_3.facts, split)))
        };
        let judge = |labels: &[usize], n| Some(epipolar::score(&input.frames, labels, n));
        let (segmentation, facts) = run_with(&data, options, true, relabel, judge)?;
        return Ok((segmentation, facts, data));
    };
    // n given (checked first): step 2 and the two-view evidence, which does not depend on it, side
    // by side.
    super::motions::given(n, data.len())?;
    let (step_2, evidence) = rayon::join(
        || run(&data, options, true),
        || match n {
            0 | 1 => Ok(None),
            _ => evidence(input, n, options),
        },
    );
    let (mut segmentation, facts) = step_2?;
    let Some(evidence) = evidence? else {
        return Ok((segmentation, facts, data));
    };
    let step_2 = (segmentation.labels.as_slice(), facts.as_slice());
    let step_3 = step_3(tracks, evidence, step_2, n, false, options)?;
    segmentation.labels = step_3.labels;
    Ok((segmentation, step_3.facts, data))
}

/// Step 3's segmentation into n motions, its factorisations, and (`spectrum`) the n + 1 largest
/// eigenvalues of its normalised affinity.
struct Step3 {
    labels: Vec<usize>,
    facts: Vec<Factorization>,
    values: Vec<f64>,
}

/// Step 3's two-view evidence for n motions: the [`pairwise`] affinity of `input`'s observed entries
/// times (entry by entry, in place) their [`preference`] affinity. None when no frame pair had enough
/// tracks for the two-view fits (step 2's segmentation is then the answer).
fn evidence(
    input: &TrackInput,
    n: usize,
    options: &MultiFrameOptions,
) -> Result<Option<DMatrix<f64>>, SolveError> {
    let (seed, deadline) = (options.seed, &options.deadline);
    let starts = if options.motions.is_some() {
        pairwise::PairStarts::Neighbours
    } else {
        pairwise::PairStarts::Scratch
    };
    let mut affinity = pairwise::affinity(&input.frames, n, seed, starts, deadline)?;
    if affinity.iter().all(|&v| v == 0.0) {
        return Ok(None);
    }
    let sampled = crate::two_view::points_sampled(n);
    preference::weigh(&input.frames, sampled, seed, deadline, &mut affinity)?;
    Ok(Some(affinity))
}

/// The tracks of a solve: as given, filled and normalised (step 1), and which entries were seen.
#[derive(Clone, Copy)]
struct Tracks<'a> {
    input: &'a TrackInput,
    data: &'a Normalized,
    observed: &'a [Vec<bool>],
}

/// Step 3 for n motions, from the two-view evidence ([`evidence`], consumed: it becomes the fused
/// affinity) and step 2's labels and factorisations.
///
/// The LSA factor is tried under two sets of depths, and the segmentation of lower total rank-4
/// residual is kept (the alternation's own measure, ties to the first):
/// 1. the depths of step 2's motions;
/// 2. the geometric mean of that LSA affinity and the LSA affinity under the depths of the motions
///    that the two-view evidence (the pairwise and preference affinities) segments alone.
///
/// Each misleads where the other does not: the alternation can settle in a wrong segmentation whose
/// depths then bend the subspaces its way, and the two-view evidence alone can merge two bodies and
/// split a third. One P x P matrix throughout: the second affinity is the first reweighted in place.
fn step_3(
    tracks: Tracks,
    mut affinity: DMatrix<f64>,
    (step_2_labels, facts): (&[usize], &[Factorization]),
    n: usize,
    spectrum: bool,
    options: &MultiFrameOptions,
) -> Result<Step3, SolveError> {
    let (seed, deadline) = (options.seed, &options.deadline);
    let data = tracks.data;
    let r = lsa::DIMS_PER_MOTION * n;
    let subspaces = |facts: &[Factorization]| -> Result<lsa::LocalSubspaces, SolveError> {
        let scaled = data.scaled(&data.best_depths(facts, deadline)?);
        Ok(lsa::LocalSubspaces::new(&scaled, r, deadline)?)
    };
    let two_view = labels::canonical(&spectral::cluster_kept(&affinity, n, seed, deadline)?);
    let segment = |affinity: &DMatrix<f64>| -> Result<(Vec<usize>, Vec<f64>), SolveError> {
        Ok(if spectrum {
            spectral::cluster_kept_with_spectrum(affinity, n, seed, deadline)?
        } else {
            (
                spectral::cluster_kept(affinity, n, seed, deadline)?,
                Vec::new(),
            )
        })
    };
    let step_2 = subspaces(facts)?;
    lsa::multiply_exp(&mut affinity, |i, j| step_2.angles(i, j), deadline)?;
    let (first, values) = segment(&affinity)?;
    // A motion of step 2's tracks keeps its factorisation ([`Normalized::refactorize`]).
    let first = Step3 {
        facts: data.refactorize(&first, n, (step_2_labels, facts), deadline)?,
        labels: first,
        values,
    };
    let kept = 'kept: {
        // Where the two-view evidence segments as step 2 did, its depths are step 2's and the second
        // affinity is the first.
        if two_view == labels::canonical(step_2_labels) {
            break 'kept first;
        }
        let two_view =
            subspaces(&data.refactorize(&two_view, n, (step_2_labels, facts), deadline)?)?;
        // exp(-a) exp(-(b - a) / 2) = exp(-(a + b) / 2).
        let half_step = |i, j| 0.5 * (two_view.angles(i, j) - step_2.angles(i, j));
        lsa::multiply_exp(&mut affinity, half_step, deadline)?;
        let (second, values) = segment(&affinity)?;
        if second == first.labels {
            break 'kept first;
        }
        let second = Step3 {
            facts: data.refactorize(&second, n, (&first.labels, &first.facts), deadline)?,
            labels: second,
            values,
        };
        if objective(&second.facts) < objective(&first.facts) {
            second
        } else {
            first
        }
    };
    step_4(tracks, &affinity, kept, n, options)
}

/// Step 4: `step_3`'s segmentation after the merge-and-split moves of [`merge_split::improve`] on
/// `affinity` (the fused affinity it was clustered from), refactorised where they moved it.
fn step_4(
    Tracks {
        input,
        data,
        observed,
    }: Tracks,
    affinity: &DMatrix<f64>,
    step_3: Step3,
    n: usize,
    options: &MultiFrameOptions,
) -> Result<Step3, SolveError> {
    let labels = merge_split::improve(input, observed, data, affinity, &step_3.labels, n, options)?;
    if labels == step_3.labels {
        return Ok(step_3);
    }
    Ok(Step3 {
        facts: data.refactorize(
            &labels,
            n,
            (&step_3.labels, &step_3.facts),
            &options.deadline,
        )?,
        labels,
        values: step_3.values,
    })
}
