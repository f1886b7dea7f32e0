//! Many tracks: `fused-lsa`'s motions are found on a seeded sample of the tracks, and every track is
//! labelled once at the end, as the two-view solver does above its own sample size
//! (`two_view::sampled`). Above [`SAMPLED_ABOVE`] tracks, `fused-lsa`'s steps 1-4 and the choice of
//! n run on [`SAMPLE_TRACKS`] of them: its P x P affinities (the pairwise votes, the preferences, LSA's
//! angles, the spectral step's products over them) are what grows as P^2. Then every other track goes
//! to the motion that explains its observed entries best: the least RMS Sampson distance, over the
//! frame pairs where it is seen, to the motion's F fitted to its sampled tracks there (the epipolar
//! errors by which `reject_outliers` judges tracks with missing entries:
//! [`outliers::epipolar_errors`]; a track no pair judges goes to the largest motion). Only seen
//! entries count: a motion's cameras factorised on the neighbour-filled tracks judge a track by the
//! fill, which is wrong near motion boundaries (it mislabelled 0.8-1.2 % of noise-free tracks with 30
//! % of the entries missing, where this is exact). Every motion is then factorised on all of its
//! tracks (filled and normalised as step 1 does).
//!
//! Time and memory then grow linearly in P past the sample: a P x P affinity of 5 000 tracks is 200
//! MB and most of the time. The real clips we measure have at most 1 018 tracks (KT3DMoSeg), below
//! [`SAMPLED_ABOVE`]: their answers are those of the whole solve. Measured: BENCHMARKS.md,
//! "Multi-frame on many tracks".

use crate::deadline::Deadline;
use crate::labels;
use crate::multi_frame::input::{MultiFrameInput, TrackInput};
use crate::multi_frame::normalized::Normalized;
use crate::multi_frame::sturm_triggs::Factorization;
use crate::multi_frame::{neighbour_fill, outliers};
use crate::solve_error::SolveError;
use crate::stats;
use rand::seq::index::sample;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Tracks the motions are found on when there are more than [`SAMPLED_ABOVE`].
pub const SAMPLE_TRACKS: usize = 1000;

/// Tracks above which the motions are found on a sample of [`SAMPLE_TRACKS`]: two samples, so that
/// the sample is at least half the tracks where it is drawn at all.
pub const SAMPLED_ABOVE: usize = 2 * SAMPLE_TRACKS;

/// Seed offset of the sample's stream.
const STREAM: u64 = 0x5452_4B53;

/// The tracks whose P x P affinities a `fused-lsa` solve of `tracks` tracks builds: all of them, or
/// the sample above [`SAMPLED_ABOVE`].
pub fn tracks_clustered(tracks: usize) -> usize {
    if tracks > SAMPLED_ABOVE {
        SAMPLE_TRACKS
    } else {
        tracks
    }
}

/// The tracks the motions are found on: a seeded sample of [`SAMPLE_TRACKS`] of `tracks`, in index
/// order; None when there are at most [`SAMPLED_ABOVE`].
pub fn sample_of(tracks: usize, seed: u64) -> Option<Vec<usize>> {
    if tracks <= SAMPLED_ABOVE {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ STREAM);
    let mut idx = sample(&mut rng, tracks, SAMPLE_TRACKS).into_vec();
    idx.sort_unstable();
    Some(idx)
}

/// Every track of `input` labelled from the labels of its `sample` (`on_sample`, n motions) as the
/// module says; the labels (0..n-1 by first appearance), each motion's factorisation on all its
/// tracks, and all the tracks filled and normalised. `observed`: which entries of `input` are seen.
pub(super) fn label_all(
    input: &TrackInput,
    observed: &[Vec<bool>],
    sample: &[usize],
    on_sample: &[usize],
    n: usize,
    deadline: &Deadline,
) -> Result<(Vec<usize>, Vec<Factorization>, Normalized), SolveError> {
    let filled = MultiFrameInput {
        frames: neighbour_fill::fill(&input.frames, deadline)?,
    };
    let data = Normalized::new(&filled)?;
    // The sampled tracks are the members of their motions; the others (label n) judged by them.
    let mut members = vec![n; data.len()];
    for (&j, &l) in sample.iter().zip(on_sample) {
        members[j] = l;
    }
    let errors = outliers::epipolar_errors(&data, observed, &members, n, deadline)?;
    let largest = labels::groups(on_sample, n)
        .iter()
        .enumerate()
        .max_by_key(|&(i, g)| (g.len(), std::cmp::Reverse(i)))
        .map_or(0, |(i, _)| i);
    let labels: Vec<usize> = members
        .iter()
        .zip(&errors)
        .map(|(&member, errors)| {
            if member < n {
                return member;
            }
            if errors.iter().all(|e| e.is_nan()) {
                largest
            } else {
                stats::argmin(errors.iter().copied())
            }
        })
        .collect();
    let labels = labels::canonical(&labels);
    let facts = data.factorize(&labels, n, deadline)?;
    Ok((labels, facts, data))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_more_than_two_samples_of_tracks_are_sampled_and_the_sample_is_seeded() {
        assert_eq!(sample_of(SAMPLED_ABOVE, 0), None);
        assert_eq!(tracks_clustered(SAMPLED_ABOVE), SAMPLED_ABOVE);
        let idx = sample_of(SAMPLED_ABOVE + 1, 0).unwrap();
        assert_eq!(idx.len(), SAMPLE_TRACKS);
        assert_eq!(tracks_clustered(SAMPLED_ABOVE + 1), SAMPLE_TRACKS);
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
        assert!(idx.iter().all(|&j| j <= SAMPLED_ABOVE));
        assert_eq!(sample_of(SAMPLED_ABOVE + 1, 0), Some(idx.clone()));
        assert_ne!(sample_of(SAMPLED_ABOVE + 1, 7), Some(idx));
    }
}
