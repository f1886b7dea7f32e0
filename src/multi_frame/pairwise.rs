//! `pairwise`: segmentation of trajectories with missing entries from two-view fits over frame pairs.
//!
//! Frame pairs are chosen so that every track is seen in both frames of some pairs (wide baselines
//! first, see [`frame_pairs`]). In each pair the two-view solver ([`crate::two_view::solve`], n motions
//! given) labels the tracks seen in both frames; tracks i and j score +1 in a pair where both are seen
//! and get the same label. The affinity of i and j is that score divided by the number of pairs in
//! which both are seen (0 when never), and spectral clustering ([`super::spectral::cluster`]) of it
//! gives the n motions. Only observed entries are used: no completion, no depths.

use super::spectral;
use crate::deadline::{Deadline, DeadlineExceeded};
use crate::geometry::fundamental;
use crate::parallel;
use crate::solve_error::SolveError;
use crate::two_view::{self, MotionModel, TwoViewInput, TwoViewOptions};
use nalgebra::{DMatrix, Matrix3, Vector2};
use rayon::prelude::*;

/// Pairs in which a track should be seen (when it can be) before smaller gaps stop adding pairs.
const TARGET_COVERAGE: usize = 2;
/// Whether the two-view fits mark outliers (which then add no votes in that pair).
const REJECT_OUTLIERS: bool = true;

/// The frame pairs (a, b), a < b, over which the two-view solver runs, for `visible[f][p]`.
///
/// First every (f, f + g) with the widest gap g = max(1, (F - 1) / 3); then gaps g/2, g/4, ..., 1, a
/// pair (f, f + gap) being added only when at least `min_points` tracks are seen in both of its frames
/// and it covers a track seen so far in fewer than [`TARGET_COVERAGE`] chosen pairs (short tracks).
/// Deterministic; in order of decreasing gap, then of the first frame.
pub fn frame_pairs(visible: &[Vec<bool>], min_points: usize) -> Vec<(usize, usize)> {
    let frames = visible.len();
    if frames < 2 {
        return Vec::new();
    }
    let points = visible[0].len();
    let both = |a: usize, b: usize| -> Vec<usize> {
        (0..points)
            .filter(|&p| visible[a][p] && visible[b][p])
            .collect()
    };
    let widest = ((frames - 1) / 3).max(1);
    let mut gaps = vec![widest];
    while let Some(&g) = gaps.last().filter(|&&g| g > 1) {
        gaps.push(g / 2);
    }
    let mut coverage = vec![0usize; points];
    let mut pairs = Vec::new();
    for (round, &gap) in gaps.iter().enumerate() {
        for a in 0..frames - gap {
            let seen = both(a, a + gap);
            if seen.len() < min_points {
                continue;
            }
            if round > 0 && seen.iter().all(|&p| coverage[p] >= TARGET_COVERAGE) {
                continue;
            }
            seen.iter().for_each(|&p| coverage[p] += 1);
            pairs.push((a, a + gap));
        }
    }
    pairs
}

/// Labels 0..n-1 (by first appearance) of the tracks `frames[f][p]` (None: not seen), n given: the
/// spectral clustering of [`affinity`]. A track with no votes at all is placed by the clustering alone.
pub fn segment(
    frames: &[Vec<Option<Vector2<f64>>>],
    n: usize,
    seed: u64,
    deadline: &Deadline,
) -> Result<Vec<usize>, SolveError> {
    let votes = affinity(frames, n, seed, PairStarts::Neighbours, deadline)?;
    Ok(spectral::cluster(votes, n, seed, deadline)?)
}

/// The co-membership affinity (P x P, entries in [0, 1], 1 on the diagonal of a track with votes, 0
/// for a pair never labelled together) of the tracks `frames[f][p]` over the frame pairs of
/// [`frame_pairs`], n given. Pairs where the two-view solver finds too few points or degenerate data
/// add no votes.
pub fn affinity(
    frames: &[Vec<Option<Vector2<f64>>>],
    n: usize,
    seed: u64,
    starts: PairStarts,
    deadline: &Deadline,
) -> Result<DMatrix<f64>, SolveError> {
    let points = frames.first().map_or(0, Vec::len);
    let visible = visibility(frames);
    let labelled = solve_pairs(frames, &visible, n, seed, starts, deadline)?;
    deadline.check()?;
    let mut votes = DMatrix::<f64>::zeros(points, points);
    count(&mut votes, &labelled, deadline)?;
    // Each column's counts become its affinities above the diagonal, then those are mirrored below.
    let mut voted = vec![false; points];
    for labelled in &labelled {
        for motion in 0..n {
            let alike = labelled.iter().filter(|&&(_, l)| l == motion);
            if alike.clone().nth(1).is_some() {
                alike.for_each(|&(p, _)| voted[p] = true);
            }
        }
    }
    votes
        .as_mut_slice()
        .par_chunks_mut(points.max(1))
        .enumerate()
        .for_each(|(c, column)| {
            for v in &mut column[..c] {
                let both = (*v / BOTH).floor();
                *v = if both > 0.0 {
                    (*v - both * BOTH) / both
                } else {
                    0.0
                };
            }
            column[c] = if voted[c] { 1.0 } else { 0.0 };
        });
    each_pair(points, |i, j| votes[(j, i)] = votes[(i, j)]);
    Ok(votes)
}

/// A frame pair's (track, label) of the tracks it labels, in increasing track order.
type Labelled = Vec<(usize, usize)>;

/// The weight of a pair labelled together in [`count`]'s packed counts (a power of two above any
/// count: a request has far fewer frame pairs).
const BOTH: f64 = (1u64 << 32) as f64;

/// Count into the upper triangle of `votes` (i < j, entry (i, j)), for the tracks i and j, the frame
/// pairs in which both are labelled ([`BOTH`] each) and those in which they get the same label (1
/// each): both counts in one f64, exact (whole numbers below 2^53, in any order). Column by column
/// on the thread pool: column j reads, in each pair that labels j, the tracks before j.
fn count(
    votes: &mut DMatrix<f64>,
    labelled: &[Labelled],
    deadline: &Deadline,
) -> Result<(), SolveError> {
    let points = votes.nrows().max(1);
    votes
        .as_mut_slice()
        .par_chunks_mut(points)
        .enumerate()
        .try_for_each(|(j, column)| {
            deadline.check()?;
            for labelled in labelled {
                let Ok(at) = labelled.binary_search_by_key(&j, |&(p, _)| p) else {
                    continue;
                };
                let label = labelled[at].1;
                for &(i, l) in &labelled[..at] {
                    column[i] += if l == label { BOTH + 1.0 } else { BOTH };
                }
            }
            Ok::<(), DeadlineExceeded>(())
        })?;
    Ok(())
}

/// How the frame pairs are started.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairStarts {
    /// Every pair from scratch. For the candidates of an estimated n: with warm starts their
    /// evidence favoured a spurious extra motion (Hopkins12 n right on 10 -> 9.3 of 12 over seeds
    /// 0-2, Hopkins155 143.3 -> 142.3 of 155; docs/experiments.md, entry 2).
    Scratch,
    /// Pairs of the widest gap warm-started from their neighbours' labels where they can be
    /// ([`WARM_EVERY`]). With n given.
    Neighbours,
}

/// Every [`WARM_EVERY`]-th pair of the widest gap g, (a, a + g) with a a multiple of it, is solved
/// from scratch, as is every pair of the smaller gaps; each other pair of the widest gap is
/// warm-started from the labels of the nearest ones solved from scratch before and after it:
/// adjacent pairs see the same bodies.
const WARM_EVERY: usize = 2;

/// The labels of the frame pairs of [`frame_pairs`] that the two-view solver could label, in pair
/// order: first the pairs solved from scratch, then those warm-started from them
/// ([`two_view::warm::solve_from_labels`], or from scratch where that gives no answer), each phase
/// on the thread pool, each pair as it would be alone (same seed, same input, same source): the same
/// labels whatever the number of threads.
fn solve_pairs(
    frames: &[Vec<Option<Vector2<f64>>>],
    visible: &[Vec<bool>],
    n: usize,
    seed: u64,
    starts: PairStarts,
    deadline: &Deadline,
) -> Result<Vec<Labelled>, SolveError> {
    let pairs = frame_pairs(visible, two_view::points_sampled(n));
    let points = visible.first().map_or(0, Vec::len);
    let widest = pairs.first().map_or(0, |&(a, b)| b - a);
    // Each pair's sources: the indices of the pairs it is warm-started from, the nearest solved from
    // scratch on each side that see every track it sees.
    let seen = |(a, b): (usize, usize), p: usize| visible[a][p] && visible[b][p];
    let sources: Vec<Vec<usize>> = pairs
        .iter()
        .map(|&(a, b)| {
            let before = a - a % WARM_EVERY;
            if starts == PairStarts::Scratch || b - a != widest || before == a {
                return Vec::new();
            }
            [before, before + WARM_EVERY]
                .iter()
                .filter_map(|&from| pairs.iter().position(|&p| p == (from, from + widest)))
                .filter(|&k| (0..points).all(|p| !seen((a, b), p) || seen(pairs[k], p)))
                .collect()
        })
        .collect();
    let (warm, scratch): (Vec<usize>, Vec<usize>) =
        (0..pairs.len()).partition(|&k| !sources[k].is_empty());
    let solved = parallel::try_map(&scratch, |&k| {
        let (a, b) = pairs[k];
        pair_labels(frames, a, b, n, seed, &[], deadline)
    })?;
    let mut labelled: Vec<Option<Labelled>> = vec![None; pairs.len()];
    for (&k, l) in scratch.iter().zip(solved) {
        labelled[k] = l;
    }
    let rest = parallel::try_map(&warm, |&k| {
        let (a, b) = pairs[k];
        let from: Vec<&[(usize, usize)]> = sources[k]
            .iter()
            .filter_map(|&s| labelled[s].as_deref())
            .collect();
        pair_labels(frames, a, b, n, seed, &from, deadline)
    })?;
    for (&k, l) in warm.iter().zip(rest) {
        labelled[k] = l;
    }
    Ok(labelled.into_iter().flatten().collect())
}

/// The (track, label) of every track the two-view solver (n given, outliers rejected) labels in frame
/// pair (a, b), outliers left out; None when that pair is too small or degenerate for it. With
/// `from`, another pair's labels, the solve is warm-started from them where it can be
/// ([`two_view::warm::solve_from_labels`]). Only a passed deadline is an error.
fn pair_labels(
    frames: &[Vec<Option<Vector2<f64>>>],
    a: usize,
    b: usize,
    n: usize,
    seed: u64,
    from: &[&[(usize, usize)]],
    deadline: &Deadline,
) -> Result<Option<Vec<(usize, usize)>>, SolveError> {
    deadline.check()?;
    let (seen, input) = common(frames, a, b);
    let options = TwoViewOptions {
        motions: Some(n),
        seed,
        deadline: *deadline,
        reject_outliers: REJECT_OUTLIERS,
        // The general model only: a pair's answer with a weak motion is common here (a car seen
        // through a few tracks), and the translational fit it would add (at the full budget of the
        // translational model) cost KT3DMoSeg 1.22x in time for one clip's answer moved by 0.1
        // point (docs/experiments.md, entry 7).
        motion_model: MotionModel::General,
        // Without the regrouping starts (1.1x the two-view time, not measured on frame pairs): the
        // multi-frame answers are those before it.
        regroup: false,
        ..TwoViewOptions::default()
    };
    let starts: Vec<Vec<Option<usize>>> = from
        .iter()
        .map(|from| {
            seen.iter()
                .map(|p| {
                    from.binary_search_by_key(p, |&(q, _)| q)
                        .ok()
                        .map(|at| from[at].1)
                })
                .collect()
        })
        .collect();
    let warm = if starts.is_empty() {
        None
    } else {
        match two_view::warm::solve_from_labels(&input, &starts, n, &options) {
            Ok(s) => s,
            Err(SolveError::DeadlineExceeded(e)) => return Err(e.into()),
            Err(_) => None,
        }
    };
    let solution = match warm.map_or_else(|| two_view::solve(&input, &options), Ok) {
        Ok(s) => s,
        Err(SolveError::DeadlineExceeded(e)) => return Err(e.into()),
        Err(_) => return Ok(None),
    };
    Ok(Some(
        seen.iter()
            .zip(solution.labels.iter().zip(&solution.outliers))
            .filter(|(_, (_, &outlier))| !outlier)
            .map(|(&p, (&l, _))| (p, l))
            .collect(),
    ))
}

/// Tile side of [`each_pair`]: two 64 x 64 tiles of f64 are 64 KiB.
const TILE: usize = 64;

/// Call `visit(i, j)` for every i < j < `points`, in tiles of [`TILE`] x [`TILE`], so that entries
/// (i, j) and (j, i) of a column-major P x P matrix both stay in cache (row by row, every (j, i) is
/// a cache miss on a large matrix).
pub(super) fn each_pair(points: usize, mut visit: impl FnMut(usize, usize)) {
    for jb in (0..points).step_by(TILE) {
        for ib in (0..=jb).step_by(TILE) {
            for j in jb..(jb + TILE).min(points) {
                for i in ib..(ib + TILE).min(j) {
                    visit(i, j);
                }
            }
        }
    }
}

/// Whether each track is seen in each frame: `visible[f][p]`.
pub fn visibility(frames: &[Vec<Option<Vector2<f64>>>]) -> Vec<Vec<bool>> {
    frames
        .iter()
        .map(|f| f.iter().map(Option::is_some).collect())
        .collect()
}

/// The tracks seen in both frames a and b, and their correspondences (frame a to frame b).
pub fn common(
    frames: &[Vec<Option<Vector2<f64>>>],
    a: usize,
    b: usize,
) -> (Vec<usize>, TwoViewInput) {
    let mut seen = Vec::new();
    let mut input = TwoViewInput {
        x1: Vec::new(),
        x2: Vec::new(),
    };
    for (p, entries) in frames[a].iter().zip(&frames[b]).enumerate() {
        if let (Some(x1), Some(x2)) = entries {
            seen.push(p);
            input.x1.push(*x1);
            input.x2.push(*x2);
        }
    }
    (seen, input)
}

/// Per motion, F from frame 0 to each frame f >= 1 by the normalised 8-point algorithm on its tracks
/// seen in both frames (all zeros with fewer than 8 such tracks or degenerate ones).
pub fn fundamentals(frames: &[Vec<Option<Vector2<f64>>>], group: &[usize]) -> Vec<Matrix3<f64>> {
    let Some(first) = frames.first() else {
        return Vec::new();
    };
    frames
        .iter()
        .skip(1)
        .map(|frame| {
            let (x1, x2): (Vec<Vector2<f64>>, Vec<Vector2<f64>>) =
                group.iter().filter_map(|&p| first[p].zip(frame[p])).unzip();
            if x1.len() < 8 {
                return Matrix3::zeros();
            }
            fundamental::eight_point(&x1, &x2).unwrap_or_else(|_| Matrix3::zeros())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_pair_visits_every_pair_below_the_diagonal_once() {
        for points in [0, 1, 2, TILE - 1, TILE, TILE + 1, 2 * TILE + 3] {
            let mut seen = vec![vec![0u8; points]; points];
            each_pair(points, |i, j| {
                assert!(i < j && j < points);
                seen[i][j] += 1;
            });
            for j in 0..points {
                for i in 0..points {
                    assert_eq!(seen[i][j], u8::from(i < j), "{points} points, ({i}, {j})");
                }
            }
        }
    }

    #[test]
    fn pairs_cover_short_tracks_with_smaller_gaps() {
        // 10 frames; 20 long tracks seen everywhere, 20 short ones seen in frames 4..=5 only.
        let visible: Vec<Vec<bool>> = (0..10)
            .map(|f| (0..40).map(|p| p < 20 || f == 4 || f == 5).collect())
            .collect();
        let pairs = frame_pairs(&visible, 8);
        // widest gap 3: (0,3) .. (6,9); then gap 1 adds (4,5) only (gap 1 is the only one that sees
        // the short tracks, and the long ones are covered already).
        let wide: Vec<(usize, usize)> = (0..7).map(|a| (a, a + 3)).collect();
        assert_eq!(pairs[..7], wide[..]);
        assert_eq!(pairs[7..], [(4, 5)]);
        // Too few points in every pair: none.
        assert!(frame_pairs(&visible, 41).is_empty());
        assert!(frame_pairs(&visible[..1], 1).is_empty());
    }
}
