//! The preference affinity of tracks over frame pairs: how alike two tracks' residuals to many
//! fundamental-matrix hypotheses are (a soft preference kernel, as in J-/T-Linkage), averaged over the
//! frame pairs in which both are seen (as the per-pair kernels of Xu, Cheong and Li, CVPR 2018).
//!
//! In each frame pair of [`pairwise::frame_pairs`], [`HYPOTHESES`] F's are fitted by the 8-point
//! algorithm, each to 8 correspondences drawn from the [`MAX_K`] nearest neighbours of a random seed
//! in the joint (x1, x2) image space (points of one rigid body cluster in the images, so most
//! samples lie on one body). A track's preference for hypothesis h is exp(-(d_h / s)^2), d_h its
//! Sampson distance (px) and s the pair's scale: the median over its tracks of the distance to their
//! [`SCALE_RANK`]-th nearest hypothesis among those not fitted to them, a noise level measured where
//! the hypotheses fit. (A track drawn into a sample fits that hypothesis almost exactly; on a pair of
//! a few dozen tracks, each is drawn into dozens of samples, and a scale read off those would be at
//! rounding level.) Two tracks score the cosine of their preference vectors. No inlier threshold and
//! no n: tracks of one motion prefer the same hypotheses in every pair. Tracks sampled together
//! (neighbours in the joint image space) share the preference for their samples too, so the kernel
//! joins image proximity with epipolar consistency.
//!
//! Memory: no P x P matrix of its own. [`weigh`] multiplies the affinity into a symmetric P x P
//! matrix the caller holds, using that matrix's strict lower triangle to accumulate; per pair it
//! holds the m x [`HYPOTHESES`] distances (turned into the preferences in place), which hypotheses
//! each track was drawn for, and one [`BLOCK`] x m block of their products: about 3.3 KiB per track,
//! times the number of threads (each works on a pair, or a block, of its own).
//!
//! Threads: a few pairs (as many as threads) at a time, each pair's tracks and neighbours found on
//! the thread pool; their hypotheses drawn in pair order from the one random stream, each pair's
//! fitted on the pool; their preferences computed on the pool, and their cosines added to the
//! affinity in pair order, each pair's blocks of products computed on the pool too. Every sum is
//! thus added in the order of one thread.

use super::pairwise;
use crate::deadline::Deadline;
use crate::geometry::fundamental::eight_point;
use crate::solve_error::SolveError;
use crate::stats::median;
use crate::two_view::neighbours::{JointNeighbours, MAX_K};
use crate::two_view::problem::Problem;
use nalgebra::{DMatrix, Matrix3, Vector2};
use rand::seq::index::sample;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Hypotheses per frame pair.
pub const HYPOTHESES: usize = 256;
/// The pair's scale is the median distance of the tracks to their this-many-th nearest hypothesis
/// (one in twenty of the hypotheses).
pub const SCALE_RANK: usize = 12;
/// Smallest scale (px), so that exact data keep one.
const MIN_SCALE: f64 = 1e-9;
/// Correspondences of one hypothesis.
const SAMPLE: usize = 8;
/// Draws per wanted hypothesis at most (degenerate samples are skipped).
const DRAWS: usize = 4;
/// Rows of the preference products computed at a time.
const BLOCK: usize = 128;
/// Seed offset so the hypotheses differ from the other random streams.
const STREAM: u64 = 0x5052_4546;

/// Multiply the symmetric `affinity` (P x P) entry by entry by the preference affinity of the tracks
/// `frames[f][p]` (None: not seen): for i != j the mean over the frame pairs where both are seen of
/// their preference cosine, 0 when never seen together; 1 on the diagonal of a track seen in some
/// pair, else 0. Frame pairs with fewer than `min_points` common tracks, or too few hypotheses,
/// count for no track.
pub fn weigh(
    frames: &[Vec<Option<Vector2<f64>>>],
    min_points: usize,
    seed: u64,
    deadline: &Deadline,
    affinity: &mut DMatrix<f64>,
) -> Result<(), SolveError> {
    let points = frames.first().map_or(0, Vec::len);
    let pairs = pairwise::frame_pairs(&pairwise::visibility(frames), min_points.max(SAMPLE));
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ STREAM);
    // The strict lower triangle accumulates the cosines; `counted` marks the pairs each track was
    // scored in.
    for j in 0..points {
        for i in j + 1..points {
            affinity[(i, j)] = 0.0;
        }
    }
    let words = pairs.len().div_ceil(64);
    let mut counted = vec![vec![0u64; words]; points];
    // A few pairs at a time (see the module doc on threads).
    let at_once = rayon::current_num_threads().max(1);
    for (c, chunk) in pairs.chunks(at_once).enumerate() {
        deadline.check()?;
        // Each pair's tracks and neighbours on the pool; its hypotheses drawn in pair order.
        let prepared: Vec<Option<(Vec<usize>, Problem, JointNeighbours)>> = chunk
            .par_iter()
            .map(|&(a, b)| {
                let (seen, input) = pairwise::common(frames, a, b);
                let problem = Problem::new(&input).ok()?;
                let neighbours = JointNeighbours::new(&problem);
                Some((seen, problem, neighbours))
            })
            .collect();
        let drawn: Vec<Option<Drawn>> = prepared
            .into_iter()
            .map(|prepared| {
                let (seen, problem, neighbours) = prepared?;
                let hypotheses = hypotheses(&problem, &neighbours, &mut rng);
                Some((seen, problem, hypotheses))
            })
            .collect();
        let prefs: Vec<Option<DMatrix<f64>>> = drawn
            .par_iter()
            .map(|d| {
                d.as_ref()
                    .and_then(|(_, problem, h)| preferences(problem, h))
            })
            .collect();
        for (i, (drawn, prefs)) in drawn.iter().zip(&prefs).enumerate() {
            let (Some((seen, _, _)), Some(prefs)) = (drawn, prefs) else {
                continue;
            };
            let k = c * at_once + i;
            for &p in seen {
                counted[p][k / 64] |= 1 << (k % 64);
            }
            accumulate(prefs, seen, affinity, deadline)?;
        }
    }
    deadline.check()?;
    pairwise::each_pair(points, |i, j| {
        let both: u32 = counted[i]
            .iter()
            .zip(&counted[j])
            .map(|(x, y)| (x & y).count_ones())
            .sum();
        let preference = if both > 0 {
            affinity[(j, i)] / f64::from(both)
        } else {
            0.0
        };
        let a = affinity[(i, j)] * preference;
        affinity[(i, j)] = a;
        affinity[(j, i)] = a;
    });
    for (p, seen) in counted.iter().enumerate() {
        if seen.iter().all(|&w| w == 0) {
            affinity[(p, p)] = 0.0;
        }
    }
    Ok(())
}

/// Add the preference cosines of every two tracks of one pair (rows of `prefs`, tracks `seen`) to
/// the strict lower triangle of `affinity`.
fn accumulate(
    prefs: &DMatrix<f64>,
    seen: &[usize],
    affinity: &mut DMatrix<f64>,
    deadline: &Deadline,
) -> Result<(), SolveError> {
    let m = seen.len();
    let starts: Vec<usize> = (0..m).step_by(BLOCK).collect();
    // As many blocks of products at a time as there are threads, each computed alone.
    for group in starts.chunks(rayon::current_num_threads().max(1)) {
        deadline.check()?;
        let products: Vec<DMatrix<f64>> = group
            .par_iter()
            .map(|&start| {
                let end = (start + BLOCK).min(m);
                prefs.rows(start, end - start) * prefs.rows(0, end).transpose()
            })
            .collect();
        // Each entry gets one product per pair, so the order within a pair is free: down the
        // columns of both column-major matrices.
        for (&start, products) in group.iter().zip(&products) {
            let end = (start + BLOCK).min(m);
            for y in 0..end - 1 {
                for x in start.max(y + 1)..end {
                    let (i, j) = (seen[x].max(seen[y]), seen[x].min(seen[y]));
                    affinity[(i, j)] += products[(x - start, y)];
                }
            }
        }
    }
    Ok(())
}

/// A pixel F and the correspondences it was fitted to.
type Hypothesis = (Matrix3<f64>, Vec<usize>);

/// One frame pair's tracks seen in both frames, their problem and its hypotheses.
type Drawn = (Vec<usize>, Problem, Vec<Hypothesis>);

/// Each correspondence's unit preference vector over the pair's `hypotheses` (m x [`HYPOTHESES`]), or
/// None when fewer hypotheses could be fitted or no track has [`SCALE_RANK`] hypotheses it was not
/// drawn for.
fn preferences(problem: &Problem, hypotheses: &[Hypothesis]) -> Option<DMatrix<f64>> {
    if hypotheses.len() < HYPOTHESES {
        return None;
    }
    let m = problem.len();
    let mut distances = DMatrix::<f64>::zeros(m, HYPOTHESES);
    let mut drawn = vec![vec![false; HYPOTHESES]; m];
    for (h, (f, members)) in hypotheses.iter().enumerate() {
        for j in 0..m {
            distances[(j, h)] = problem.sampson(f, j);
        }
        for &j in members {
            drawn[j][h] = true;
        }
    }
    let ranked: Vec<f64> = (0..m)
        .filter_map(|j| {
            let mut row: Vec<f64> = (0..HYPOTHESES)
                .filter(|&h| !drawn[j][h])
                .map(|h| distances[(j, h)])
                .collect();
            if row.len() < SCALE_RANK {
                return None;
            }
            row.select_nth_unstable_by(SCALE_RANK - 1, f64::total_cmp);
            Some(row[SCALE_RANK - 1])
        })
        .collect();
    if ranked.is_empty() {
        return None;
    }
    let scale = median(&ranked).max(MIN_SCALE);
    let mut prefs = distances;
    prefs.apply(|d| *d = (-(*d / scale).powi(2)).exp());
    for mut row in prefs.row_iter_mut() {
        let norm = row.norm();
        if norm > 0.0 {
            row /= norm;
        }
    }
    Some(prefs)
}

/// Up to [`HYPOTHESES`] pixel F's with the correspondences each was fitted to: [`SAMPLE`] of a
/// random seed's [`MAX_K`] nearest neighbours in the joint image space (degenerate samples are
/// skipped, [`DRAWS`] per wanted F).
///
/// The draws are made in rounds of as many as are still wanted, their F's fitted on the thread pool
/// and kept in draw order: a draw's random numbers (a seed, then [`SAMPLE`] of its k nearest, k =
/// min([`MAX_K`], m) whatever the seed) do not depend on the fits, so the stream is read as a
/// one-draw-at-a-time loop that stops at the last wanted F would read it.
fn hypotheses<R: Rng>(
    problem: &Problem,
    neighbours: &JointNeighbours,
    rng: &mut R,
) -> Vec<Hypothesis> {
    let n = problem.len();
    if n < SAMPLE {
        return Vec::new();
    }
    let k = MAX_K.min(n);
    let mut out = Vec::with_capacity(HYPOTHESES);
    let mut draws = DRAWS * HYPOTHESES;
    while out.len() < HYPOTHESES && draws > 0 {
        let round = (HYPOTHESES - out.len()).min(draws);
        draws -= round;
        let picks: Vec<(usize, Vec<usize>)> = (0..round)
            .map(|_| {
                let seed = rng.gen_range(0..n);
                (seed, sample(rng, k, SAMPLE).into_vec())
            })
            .collect();
        let fitted: Vec<Option<Hypothesis>> = picks
            .into_par_iter()
            .map(|(seed, at)| {
                let near = neighbours.nearest(seed, k, true);
                let pick = at
                    .iter()
                    .map(|&i| near.get(i).copied())
                    .collect::<Option<Vec<usize>>>()?;
                let x = problem.pixels_of(&pick);
                Some((eight_point(&x.x1, &x.x2).ok()?, pick))
            })
            .collect();
        out.extend(fitted.into_iter().flatten());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{MultiFrameScene, MultiFrameSpec};

    /// Mean affinity of the pairs of tracks in the same motion and in different motions.
    fn within_and_across(a: &DMatrix<f64>, labels: &[usize]) -> (f64, f64) {
        let (mut within, mut across) = (Vec::new(), Vec::new());
        for j in 0..labels.len() {
            for i in 0..j {
                let v = if labels[i] == labels[j] {
                    &mut within
                } else {
                    &mut across
                };
                v.push(a[(i, j)]);
            }
        }
        (crate::stats::mean(&within), crate::stats::mean(&across))
    }

    /// Tracks (all seen) and their true labels.
    type Tracks = (Vec<Vec<Option<Vector2<f64>>>>, Vec<usize>);

    fn tracks(noise_px: f64, per_motion: usize) -> Tracks {
        let s = MultiFrameScene::generate(&MultiFrameSpec {
            motions: 2,
            points_per_motion: per_motion,
            frames: 6,
            noise_px,
            seed: 5,
            ..MultiFrameSpec::default()
        });
        let frames = s
            .frames
            .iter()
            .map(|f| f.iter().copied().map(Some).collect())
            .collect();
        (frames, s.labels)
    }

    #[test]
    fn tracks_of_one_motion_prefer_the_same_hypotheses() {
        // 30 tracks per motion: each track is drawn into about 34 of the 256 samples.
        for (noise, per_motion) in [(0.0, 60), (0.5, 60), (0.5, 30)] {
            let (frames, labels) = tracks(noise, per_motion);
            let p = labels.len();
            let mut a = DMatrix::from_element(p, p, 1.0);
            weigh(&frames, 16, 0, &Deadline::none(), &mut a).unwrap();
            let (within, across) = within_and_across(&a, &labels);
            assert!(
                within > 3.0 * across,
                "noise {noise}, {per_motion} per motion: within {within:.3}, across {across:.3}"
            );
            assert!((0..p).all(|i| a[(i, i)] == 1.0));
            assert!((0..p).all(|j| (0..p).all(|i| a[(i, j)] == a[(j, i)])));
            assert!(a.iter().all(|&v| (0.0..=1.0 + 1e-12).contains(&v)));
        }
    }

    #[test]
    fn it_multiplies_into_the_given_affinity_and_unseen_pairs_get_zero() {
        let (mut frames, _) = tracks(0.5, 60);
        let p = frames[0].len();
        let mut ones = DMatrix::from_element(p, p, 1.0);
        weigh(&frames, 16, 0, &Deadline::none(), &mut ones).unwrap();
        let mut halves = DMatrix::from_element(p, p, 0.5);
        weigh(&frames, 16, 0, &Deadline::none(), &mut halves).unwrap();
        for j in 0..p {
            for i in 0..p {
                let expected = if i == j { 0.5 } else { 0.5 * ones[(i, j)] };
                assert!((halves[(i, j)] - expected).abs() < 1e-12);
            }
        }
        // Track 0 only in frames 0 and 1, track 1 only in frames 4 and 5: never seen together.
        for f in 2..6 {
            frames[f][0] = None;
        }
        for f in 0..4 {
            frames[f][1] = None;
        }
        let mut a = DMatrix::from_element(p, p, 1.0);
        weigh(&frames, 16, 0, &Deadline::none(), &mut a).unwrap();
        assert_eq!((a[(0, 1)], a[(1, 0)]), (0.0, 0.0));
    }
}
