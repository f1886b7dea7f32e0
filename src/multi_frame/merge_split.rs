//! Step 4 of `fused-lsa` (three motions or more): merge-and-split moves on step 3's segmentation.
//!
//! Spectral clustering of an affinity whose bodies differ in size has a known failure: it cuts a
//! large body in two and leaves two smaller ones under one label (on KT3DMoSeg, the background
//! split while two cars share a motion). A move undoes that: one motion is split in two (the 2-way
//! spectral clustering of the fused affinity restricted to its tracks, read in place, so no second
//! matrix is made) and two others are merged.
//! For each motion in turn, the merge of lowest epipolar score ([`super::epipolar::score`]: one robust
//! F per motion over a few wide frame pairs) is taken when
//! - it lowers the score of the labels (n is fixed, so this is the epipolar energy), and
//! - its motions are no less distinct than before: the least unique support
//!   ([`super::outliers::least_unique_support`], the fraction of a motion's tracks every other motion
//!   rejects) does not fall. Two halves of one body explain each other's tracks, so a move that
//!   splits a body in two is refused even where its halves' F's fit a little better; and every
//!   motion keeps some unique support. A motion of a few tracks (too few for an F) judges none and
//!   has support 0, as has a body's half the other half explains: from labels with such a motion
//!   "no less" would let any move through, a body cut in two included.
//!
//! Each move starts from the labels the previous one left.

use super::epipolar::{self, MIN_TRACKS};
use super::input::TrackInput;
use super::normalized::Normalized;
use super::options::MultiFrameOptions;
use super::{outliers, spectral};
use crate::solve_error::SolveError;
use nalgebra::DMatrix;

/// Fewest tracks a motion needs to be split: enough for two halves of [`MIN_TRACKS`], each enough for
/// an F (the split itself may be more uneven).
const MIN_SPLIT: usize = 2 * MIN_TRACKS;

/// `labels` (0..n-1 per track of `input`, whose seen entries are `observed[f][p]`) after the
/// merge-and-split moves that lower their epipolar score without making the motions less distinct
/// (see the module doc); `affinity` is the fused affinity they were clustered from. Unchanged for
/// fewer than 3 motions.
pub(super) fn improve(
    input: &TrackInput,
    observed: &[Vec<bool>],
    data: &Normalized,
    affinity: &DMatrix<f64>,
    labels: &[usize],
    n: usize,
    options: &MultiFrameOptions,
) -> Result<Vec<usize>, SolveError> {
    let mut labels = labels.to_vec();
    if n < 3 {
        return Ok(labels);
    }
    let (frames, seed, deadline) = (&input.frames, options.seed, &options.deadline);
    let least_support =
        |labels: &[usize]| outliers::least_unique_support(data, observed, labels, n, deadline);
    let mut score = epipolar::score(frames, &labels, n);
    let mut floor = least_support(&labels)?;
    for k in 0..n {
        deadline.check()?;
        let members: Vec<usize> = (0..labels.len()).filter(|&p| labels[p] == k).collect();
        if members.len() < MIN_SPLIT {
            continue;
        }
        let halves = spectral::cluster_restricted(affinity, &members, 2, seed, deadline)?;
        // A split with an empty half would leave a motion empty.
        if !halves.contains(&0) || !halves.contains(&1) {
            continue;
        }
        let best = merges(n, k)
            .map(|(i, j)| moved(&labels, &members, &halves, i, j))
            .map(|moved| (epipolar::score(frames, &moved, n), moved))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let Some((moved_score, moved)) = best.filter(|(s, _)| *s < score) else {
            continue;
        };
        let least = least_support(&moved)?;
        if least > 0.0 && least >= floor {
            (labels, score, floor) = (moved, moved_score, least);
        }
    }
    Ok(labels)
}

/// The pairs (i, j), i < j, of motions other than `k`, in order.
fn merges(n: usize, k: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n)
        .flat_map(move |i| (i + 1..n).map(move |j| (i, j)))
        .filter(move |&(i, j)| i != k && j != k)
}

/// `labels` with motion j merged into i and the `members` of the split motion in half 1 moved to j.
fn moved(labels: &[usize], members: &[usize], halves: &[usize], i: usize, j: usize) -> Vec<usize> {
    let mut moved: Vec<usize> = labels.iter().map(|&l| if l == j { i } else { l }).collect();
    for (&p, &half) in members.iter().zip(halves) {
        if half == 1 {
            moved[p] = j;
        }
    }
    moved
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::multi_frame::MultiFrameInput;
    use crate::synth::{MultiFrameScene, MultiFrameSpec};

    /// A 3-body scene (50 tracks each, 1 px): its tracks (every entry seen), normalised data and
    /// true labels.
    struct Scene {
        input: TrackInput,
        observed: Vec<Vec<bool>>,
        data: Normalized,
        truth: Vec<usize>,
    }

    impl Scene {
        fn new() -> Self {
            let s = MultiFrameScene::generate(&MultiFrameSpec {
                motions: 3,
                points_per_motion: 50,
                frames: 9,
                noise_px: 1.0,
                seed: 3,
                ..MultiFrameSpec::default()
            });
            let input = TrackInput {
                frames: s
                    .frames
                    .iter()
                    .map(|f| f.iter().map(|p| Some(*p)).collect())
                    .collect(),
            };
            let observed = s.frames.iter().map(|f| vec![true; f.len()]).collect();
            let data = Normalized::new(&MultiFrameInput { frames: s.frames }).unwrap();
            Self {
                input,
                observed,
                data,
                truth: s.labels,
            }
        }

        /// An affinity as a fused one looks where body 0 is cut: 1 within a body's half (body 0's
        /// tracks in two halves by parity), 0.6 across body 0's halves, 0.05 across bodies.
        fn affinity(&self) -> DMatrix<f64> {
            let (truth, p) = (&self.truth, self.truth.len());
            DMatrix::from_fn(p, p, |a, b| match (truth[a], truth[b]) {
                (0, 0) if a % 2 != b % 2 => 0.6,
                (x, y) if x == y => 1.0,
                _ => 0.05,
            })
        }

        /// [`improve`] of `labels` (n motions) under [`Self::affinity`].
        fn improve(&self, labels: Vec<usize>, n: usize) -> Vec<usize> {
            let (input, observed) = (&self.input, &self.observed);
            let options = MultiFrameOptions::default();
            improve(
                input,
                observed,
                &self.data,
                &self.affinity(),
                &labels,
                n,
                &options,
            )
            .unwrap()
        }
    }

    #[test]
    fn a_large_body_cut_in_two_beside_two_merged_is_put_right() {
        let scene = Scene::new();
        // Body 0 cut by parity into motions 0 and 1, bodies 1 and 2 both motion 2.
        let wrong: Vec<usize> = (0..scene.truth.len())
            .map(|p| match scene.truth[p] {
                0 => p % 2,
                _ => 2,
            })
            .collect();
        let fixed: Vec<i64> = scene.improve(wrong, 3).iter().map(|&l| l as i64).collect();
        let error = crate::eval::misclassification(&fixed, &scene.truth);
        assert_eq!(error, 0.0, "{fixed:?}");
    }

    #[test]
    fn a_motion_of_a_few_tracks_does_not_let_a_body_be_cut() {
        let scene = Scene::new();
        // The three bodies, with 3 tracks of body 2 as a fourth motion (too few for an F: it
        // judges no track, so its unique support, and the floor of the moves, is 0).
        let body_2: Vec<usize> = (0..scene.truth.len())
            .filter(|&p| scene.truth[p] == 2)
            .collect();
        let mut labels = scene.truth.clone();
        body_2[..3].iter().for_each(|&p| labels[p] = 3);
        let improved = scene.improve(labels.clone(), 4);
        for body in 0..3 {
            let mut motions: Vec<usize> = (0..labels.len())
                .filter(|&p| scene.truth[p] == body && labels[p] != 3)
                .map(|p| improved[p])
                .collect();
            motions.dedup();
            assert_eq!(motions.len(), 1, "body {body} cut: {improved:?}");
        }
    }

    #[test]
    fn true_labels_are_left_as_they_are() {
        let scene = Scene::new();
        assert_eq!(scene.improve(scene.truth.clone(), 3), scene.truth);
        // Two motions: nothing to merge beside a split.
        let two: Vec<usize> = scene.truth.iter().map(|&l| l.min(1)).collect();
        assert_eq!(scene.improve(two.clone(), 2), two);
    }
}
