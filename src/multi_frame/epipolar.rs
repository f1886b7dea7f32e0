//! The epipolar energy of a labelling of tracks: how well one fundamental matrix per motion explains
//! that motion's tracks over a few wide frame pairs. It judges the candidate numbers of motions
//! ([`super::motions`]): two bodies under one label leave epipolar residuals far above the noise, which
//! separating them removes; a body split in two gains little more than the F's fitted to each half.
//!
//! Per frame pair ([`frame_pairs`]) and motion, the motion's tracks seen in both frames get a robust
//! F (the normalised 8-point algorithm, reweighted [`ROUNDS`] times by the Cauchy weight of each
//! track's Sampson distance at the motion's robust noise level) and cost min(d^2 / sigma^2, CAP) +
//! 2 ln sigma each, as an inlier costs in the two-view labelling energy
//! ([`crate::two_view::noise`]); the energy is the sum over pairs and motions.

use crate::geometry::fundamental::{linear_fundamental, project_rank2, sampson_distance};
use crate::geometry::normalize;
use crate::two_view::noise::{noise_sigma, CAP};
use nalgebra::{Matrix3, Vector2, Vector3};

/// Frame pairs the energy is summed over (fewer when the clip has fewer distinct first frames).
pub const PAIRS: usize = 4;

/// Reweighting rounds of each motion's F.
const ROUNDS: usize = 5;

/// Fewest tracks seen in both frames of a pair for a motion's F there; with fewer, the labelling
/// cannot be judged (its energy is infinite).
const MIN_TRACKS: usize = 8;

/// Noise level floor (px), so that a motion fitted exactly does not score minus infinity.
const MIN_SIGMA_PX: f64 = 1e-3;

/// The frame pairs (a, a + g) of the energy, for a clip of `frames` frames: the gap g = max(1, F / 2)
/// (wide, as the two-view fits of `pairwise` start), the first frames a spread evenly over 0..=F-1-g
/// ([`PAIRS`] of them, rounded down, without repeats). Empty with fewer than 2 frames.
pub fn frame_pairs(frames: usize) -> Vec<(usize, usize)> {
    if frames < 2 {
        return Vec::new();
    }
    let gap = (frames / 2).max(1);
    let last = frames - 1 - gap;
    let mut pairs: Vec<(usize, usize)> = (0..PAIRS)
        .map(|k| {
            let a = k * last / (PAIRS - 1);
            (a, a + gap)
        })
        .collect();
    pairs.dedup();
    pairs
}

/// The model cost of one motion, in the energy's units: one F per frame pair at GRIC's 7 ln(4 N)
/// (N tracks), charged against the pairs' mean energy (the pairs see the same tracks, so together they
/// hold about one pair's evidence): `pairs` F's per motion against the mean, `pairs`^2 against the sum.
pub fn motion_cost(tracks: usize, pairs: usize) -> f64 {
    let pairs = pairs as f64;
    pairs * pairs * 7.0 * (4.0 * tracks as f64).ln()
}

/// The score of `labels` (0..n-1 per track): their [`energy`] plus n [`motion_cost`]s; what the
/// candidate numbers of motions are compared by (lower is better).
pub fn score(frames: &[Vec<Option<Vector2<f64>>>], labels: &[usize], n: usize) -> f64 {
    let (energy, pairs) = energy(frames, labels, n);
    energy + n as f64 * motion_cost(labels.len(), pairs)
}

/// The energy of `labels` (0..n-1 per track) over [`frame_pairs`], from the observed entries
/// `frames[f][p]` (None: not seen); infinite when a motion has fewer than [`MIN_TRACKS`] tracks seen in
/// both frames of a pair or its F cannot be fitted there. Returns (energy, pairs).
pub fn energy(frames: &[Vec<Option<Vector2<f64>>>], labels: &[usize], n: usize) -> (f64, usize) {
    let pairs = frame_pairs(frames.len());
    let mut total = 0.0;
    for &(a, b) in &pairs {
        for motion in 0..n {
            let (x1, x2): (Vec<Vector2<f64>>, Vec<Vector2<f64>>) = labels
                .iter()
                .enumerate()
                .filter(|&(_, &l)| l == motion)
                .filter_map(|(p, _)| frames[a][p].zip(frames[b][p]))
                .unzip();
            total += motion_energy(&x1, &x2);
        }
    }
    (total, pairs.len())
}

/// One motion's energy in one frame pair: its robust F's truncated costs at its robust noise level.
fn motion_energy(x1: &[Vector2<f64>], x2: &[Vector2<f64>]) -> f64 {
    if x1.len() < MIN_TRACKS {
        return f64::INFINITY;
    }
    let Some(f) = robust_fundamental(x1, x2) else {
        return f64::INFINITY;
    };
    let d = distances(&f, x1, x2);
    let sigma = noise_sigma(&d).max(MIN_SIGMA_PX);
    let (s2, log) = (sigma * sigma, 2.0 * sigma.ln());
    d.iter().map(|d| (d * d / s2).min(CAP) + log).sum()
}

/// The normalised 8-point F, reweighted ROUNDS times by Cauchy weights 1 / (1 + d^2 / sigma^2) of
/// the Sampson distances at their robust noise level (sigma^2 the median d^2 over chi2_1's median);
/// None when the points are degenerate.
fn robust_fundamental(x1: &[Vector2<f64>], x2: &[Vector2<f64>]) -> Option<Matrix3<f64>> {
    let t1 = normalize::hartley(x1).ok()?;
    let t2 = normalize::hartley(x2).ok()?;
    let (y1, y2) = (normalize::apply_all(&t1, x1), normalize::apply_all(&t2, x2));
    // Each row of the linear system scaled by sqrt(weight), through the view-1 point.
    let fit = |weights: &[f64]| {
        let scaled: Vec<Vector3<f64>> = y1.iter().zip(weights).map(|(y, w)| y * w.sqrt()).collect();
        let f = project_rank2(&linear_fundamental(&scaled, &y2));
        normalize::denormalize_fundamental(&f, &t1, &t2)
    };
    let mut f = fit(&vec![1.0; x1.len()]);
    for _ in 0..ROUNDS {
        let d = distances(&f, x1, x2);
        let s2 = noise_sigma(&d).powi(2);
        let weights: Vec<f64> = d.iter().map(|d| 1.0 / (1.0 + d * d / s2)).collect();
        f = fit(&weights);
    }
    f.iter().all(|v| v.is_finite()).then_some(f)
}

/// Sampson distances (px) of each correspondence under f.
fn distances(f: &Matrix3<f64>, x1: &[Vector2<f64>], x2: &[Vector2<f64>]) -> Vec<f64> {
    x1.iter()
        .zip(x2)
        .map(|(p, q)| sampson_distance(f, &p.push(1.0), &q.push(1.0)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{MultiFrameScene, MultiFrameSpec};

    /// `frames[f][p]` with every entry seen.
    type Tracks = Vec<Vec<Option<Vector2<f64>>>>;

    fn scene(motions: usize, noise_px: f64) -> (Tracks, Vec<usize>) {
        let spec = MultiFrameSpec {
            motions,
            points_per_motion: 50,
            frames: 9,
            noise_px,
            seed: 3,
            ..MultiFrameSpec::default()
        };
        let s = MultiFrameScene::generate(&spec);
        let frames = s
            .frames
            .iter()
            .map(|f| f.iter().map(|p| Some(*p)).collect())
            .collect();
        (frames, s.labels)
    }

    #[test]
    fn pairs_are_wide_and_spread() {
        assert_eq!(frame_pairs(9), [(0, 4), (1, 5), (2, 6), (4, 8)]);
        assert_eq!(frame_pairs(3), [(0, 1), (1, 2)]);
        assert_eq!(frame_pairs(2), [(0, 1)]);
        assert!(frame_pairs(1).is_empty());
    }

    #[test]
    fn true_labels_fit_exactly_and_merged_bodies_do_not() {
        // Noise-free: each body's F explains its tracks to rounding level, so every track costs
        // 2 ln(MIN_SIGMA_PX) at most: the energy is at its floor.
        let (frames, truth) = scene(2, 0.0);
        let (exact, pairs) = energy(&frames, &truth, 2);
        let floor = (pairs * truth.len()) as f64 * 2.0 * MIN_SIGMA_PX.ln();
        assert!(
            (exact - floor).abs() < 1e-6 * floor.abs(),
            "{exact} against {floor}"
        );
        // Both bodies under one label: no F explains them, far above the floor.
        let merged = vec![0; truth.len()];
        assert!(energy(&frames, &merged, 1).0 > floor / 2.0);
    }

    #[test]
    fn the_score_prefers_the_true_number_of_motions_at_one_pixel() {
        let (frames, truth) = scene(3, 1.0);
        let true_score = score(&frames, &truth, 3);
        // Two of the three bodies merged: a third motion missed.
        let merged: Vec<usize> = truth.iter().map(|&l| l.min(1)).collect();
        assert!(true_score < score(&frames, &merged, 2));
        // One body split in two at random (alternate tracks): a spare motion that gains only noise.
        let mut alternate = false;
        let split: Vec<usize> = truth
            .iter()
            .map(|&l| {
                alternate = !alternate;
                if l == 0 && alternate {
                    3
                } else {
                    l
                }
            })
            .collect();
        assert!(true_score < score(&frames, &split, 4));
    }

    #[test]
    fn too_few_tracks_in_a_pair_cannot_be_judged() {
        let (mut frames, truth) = scene(2, 0.5);
        // Body 1 seen in frame 0 only through 5 tracks: pair (0, 4) cannot fit its F.
        let mut kept = 0;
        for (p, &l) in truth.iter().enumerate() {
            if l == 1 {
                kept += 1;
                if kept > 5 {
                    frames[0][p] = None;
                }
            }
        }
        assert_eq!(energy(&frames, &truth, 2).0, f64::INFINITY);
    }
}
