//! The epipolar energy of a labelling of tracks: how well one fundamental matrix per motion explains
//! that motion's tracks over a few wide frame pairs. It judges the candidate numbers of motions
//! ([`super::motions`]): two bodies under one label leave epipolar residuals far above the noise, which
//! separating them removes; a body split in two gains little more than the F's fitted to each half.
//!
//! Per frame pair ([`frame_pairs`]) and motion, the motion's tracks seen in both frames get a robust
//! F (the normalised 8-point algorithm, reweighted [`ROUNDS`] times by the Cauchy weight of each
//! track's Sampson distance at the motion's robust noise level) and cost min(d^2 / sigma^2, CAP) +
//! 2 ln sigma each, as an inlier costs in the two-view labelling energy
//! ([`crate::two_view::noise`]); the energy is the sum over pairs and motions. A motion seen in a
//! pair through too few tracks for an F there leaves those tracks unexplained: each costs the cap at
//! the noise level of the pair's largest fitted motion, as a track that motion does not fit would.
//! So a body seen in few frames (a car passing) is judged on the pairs where it is seen, and the
//! tracks a labelling cannot explain are never free.

use crate::geometry::fundamental::{linear_fundamental, project_rank2, sampson_distance};
use crate::geometry::normalize;
use crate::two_view::noise::{noise_sigma, CAP};
use nalgebra::{Matrix3, Vector2, Vector3};

/// Frame pairs the energy is summed over (fewer when the clip has fewer distinct first frames).
pub const PAIRS: usize = 4;

/// Reweighting rounds of each motion's F.
const ROUNDS: usize = 5;

/// Fewest tracks seen in both frames of a pair for a motion's F there; with fewer, its tracks there
/// are unexplained.
pub(super) const MIN_TRACKS: usize = 8;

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
/// `frames[f][p]` (None: not seen): the sum of [`pair_energy`]. Returns (energy, pairs).
pub fn energy(frames: &[Vec<Option<Vector2<f64>>>], labels: &[usize], n: usize) -> (f64, usize) {
    let pairs = frame_pairs(frames.len());
    let total = pairs
        .iter()
        .map(|&(a, b)| pair_energy(frames, labels, n, (a, b)))
        .sum();
    (total, pairs.len())
}

/// The energy of `labels` in the frame pair (a, b): each motion's [`MotionFit::energy`] over its
/// tracks seen in both frames, and for the tracks of motions with no fit there (fewer than
/// [`MIN_TRACKS`] of them, or degenerate) CAP + 2 ln sigma each, sigma the noise level of the fitted
/// motion with the most tracks. Infinite when no motion has a fit in the pair but some track is seen
/// in both frames.
pub fn pair_energy(
    frames: &[Vec<Option<Vector2<f64>>>],
    labels: &[usize],
    n: usize,
    (a, b): (usize, usize),
) -> f64 {
    let mut total = 0.0;
    let mut unexplained = 0;
    let mut largest: Option<(usize, f64)> = None;
    for motion in 0..n {
        let (x1, x2): (Vec<Vector2<f64>>, Vec<Vector2<f64>>) = labels
            .iter()
            .enumerate()
            .filter(|&(_, &l)| l == motion)
            .filter_map(|(p, _)| frames[a][p].zip(frames[b][p]))
            .unzip();
        match MotionFit::of(&x1, &x2) {
            Some(fit) => {
                total += fit.energy;
                if largest.is_none_or(|(tracks, _)| x1.len() > tracks) {
                    largest = Some((x1.len(), fit.sigma));
                }
            }
            None => unexplained += x1.len(),
        }
    }
    match largest {
        _ if unexplained == 0 => total,
        Some((_, sigma)) => total + unexplained as f64 * (CAP + 2.0 * sigma.ln()),
        None => f64::INFINITY,
    }
}

/// One motion's fit in one frame pair.
#[derive(Debug, Clone, Copy)]
pub struct MotionFit {
    /// Its robust F's truncated costs at its robust noise level: sum of min(d^2 / sigma^2, CAP) +
    /// 2 ln sigma.
    pub energy: f64,
    /// That noise level (px, at least [`MIN_SIGMA_PX`]).
    pub sigma: f64,
}

impl MotionFit {
    /// The fit of the correspondences (x1, x2); None with fewer than [`MIN_TRACKS`] or when their F
    /// cannot be fitted.
    pub fn of(x1: &[Vector2<f64>], x2: &[Vector2<f64>]) -> Option<Self> {
        if x1.len() < MIN_TRACKS {
            return None;
        }
        let f = robust_fundamental(x1, x2)?;
        let d = distances(&f, x1, x2);
        let sigma = noise_sigma(&d).max(MIN_SIGMA_PX);
        let (s2, log) = (sigma * sigma, 2.0 * sigma.ln());
        let energy = d.iter().map(|d| (d * d / s2).min(CAP) + log).sum();
        Some(Self { energy, sigma })
    }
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
    fn tracks_of_a_motion_too_rarely_seen_for_an_f_cost_the_cap() {
        let (mut frames, truth) = scene(2, 0.5);
        // Body 1 seen in frame 0 through 5 tracks only: pair (0, 4) cannot fit its F.
        let mut kept = 0;
        for (p, &l) in truth.iter().enumerate() {
            if l == 1 {
                kept += 1;
                if kept > 5 {
                    frames[0][p] = None;
                }
            }
        }
        let seen = |motion: usize| -> (Vec<Vector2<f64>>, Vec<Vector2<f64>>) {
            (0..truth.len())
                .filter(|&p| truth[p] == motion)
                .filter_map(|p| frames[0][p].zip(frames[4][p]))
                .unzip()
        };
        let (x1, x2) = seen(1);
        assert_eq!(x1.len(), 5);
        assert!(MotionFit::of(&x1, &x2).is_none());
        // Body 0's fit there, and body 1's 5 tracks at the cap of its noise level.
        let (y1, y2) = seen(0);
        let fit = MotionFit::of(&y1, &y2).unwrap();
        let expected = fit.energy + 5.0 * (CAP + 2.0 * fit.sigma.ln());
        let got = pair_energy(&frames, &truth, 2, (0, 4));
        assert!(
            (got - expected).abs() < 1e-9 * expected.abs(),
            "{got} against {expected}"
        );
        // The labelling is judged, and the body is still worth its own motion: the other pairs see it.
        assert!(energy(&frames, &truth, 2).0.is_finite());
        let merged = vec![0; truth.len()];
        assert!(score(&frames, &truth, 2) < score(&frames, &merged, 1));
        // A pair where no motion has an F but tracks are seen cannot be judged.
        let lone: Vec<usize> = (0..truth.len()).map(|p| p % 16).collect();
        assert_eq!(pair_energy(&frames, &lone, 16, (0, 4)), f64::INFINITY);
    }
}
