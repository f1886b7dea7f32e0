//! Outlier trajectories: a track that no motion explains (a tracker that jumped to another feature,
//! a track across an occlusion boundary) is marked, instead of being forced into a motion.
//!
//! A track's error under a motion, in pixels:
//! - complete tracks: the RMS distance between its observations and their reprojection by the
//!   motion's Sturm–Triggs cameras (its depths from [`super::depths::fit_track`], its column
//!   projected onto the cameras' span, dehomogenised, mapped back to pixels);
//! - tracks with missing entries, whose factorisation saw filled-in entries: the RMS Sampson distance,
//!   over the frame pairs of [`pairwise::frame_pairs`] where it is seen, to the motion's F of that
//!   pair (the 8-point fit to the motion's tracks seen in both frames): observed entries only.
//!
//! Each motion's scale is the median error of the tracks labelled with it (at least
//! [`MIN_SCALE_PX`]); a track is an outlier when its error exceeds [`THRESHOLD`] times the scale,
//! and the median plus [`MAD_Z`] robust deviations of the motion's errors (real errors are
//! heavy-tailed), under every motion it can be judged by. Motions left with fewer than
//! [`super::MIN_POINTS_PER_MOTION`] inliers keep all their tracks. Outliers pull a fit towards them,
//! so each motion is first refitted to the better half of its tracks, then rejection and refits to
//! the inliers alternate ([`find`]).

use super::input::MIN_POINTS_PER_MOTION;
use super::normalized::Normalized;
use super::sturm_triggs::Factorization;
use super::{depths, pairwise};
use crate::deadline::Deadline;
use crate::geometry::fundamental::{eight_point, homogeneous, sampson_distance};
use crate::geometry::normalize;
use crate::labels;
use crate::solve_error::SolveError;
use crate::stats::median;
use nalgebra::{Matrix3, Matrix3x4, Vector2, Vector3, Vector4};

/// A track is an outlier when its error exceeds this many times the scale of every motion (the
/// median error of the motion's tracks).
pub const THRESHOLD: f64 = 4.0;
/// Rounds of rejection and refits to the inliers at most.
pub const ROUNDS: usize = 5;
/// Smallest motion scale (px): on exact data the median error is at rounding level, and rounding
/// must not make outliers.
pub const MIN_SCALE_PX: f64 = 0.25;
/// With heavy-tailed errors (real tracks), a track must also be this many robust deviations (1.4826
/// x the median absolute deviation of the motion's errors) above the motion's median.
pub const MAD_Z: f64 = 5.0;
/// Correspondences of a frame pair's 8-point fit at least.
const MIN_PAIR_POINTS: usize = 8;

/// The outcome of outlier rejection.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejection {
    /// Per track: no motion explains it.
    pub outliers: Vec<bool>,
    /// Per motion, label order: the error (px) above which its tracks are outliers.
    pub thresholds_px: Vec<f64>,
}

/// Each track's error under each motion ([track][motion], px); NaN where a motion cannot judge it.
type Errors = Vec<Vec<f64>>;

/// The outlier trajectories of `data` (labels `labels`, motions `facts`; `observed`: frames x P,
/// None for every entry). Each motion is first judged by the given fit and refitted to the better
/// half of its tracks (those within its median error); then rejection and refits to the inliers
/// alternate until the outliers settle (at most [`ROUNDS`] rounds).
pub(super) fn find(
    data: &Normalized,
    observed: Option<&[Vec<bool>]>,
    labels: &[usize],
    facts: &[Factorization],
    deadline: &Deadline,
) -> Result<Rejection, SolveError> {
    let n = facts.len();
    let errors =
        |members: &[usize], given: Option<&[Factorization]>| -> Result<Errors, SolveError> {
            match observed {
                Some(observed) => epipolar_errors(data, observed, members, n, deadline),
                None => {
                    let cameras: Vec<Vec<Matrix3x4<f64>>> = match given {
                        Some(facts) => facts.iter().map(|f| f.cameras.clone()).collect(),
                        None => data
                            .factorize(members, n, deadline)?
                            .into_iter()
                            .map(|f| f.cameras)
                            .collect(),
                    };
                    reprojection_errors(data, &cameras, deadline)
                }
            }
        };
    let half = reject(&errors(labels, Some(facts))?, labels, n, 1.0);
    let mut members = inlier_labels(labels, &half.outliers);
    let mut last: Option<Rejection> = None;
    for _ in 0..ROUNDS {
        let rejection = reject(&errors(&members, None)?, labels, n, THRESHOLD);
        members = inlier_labels(labels, &rejection.outliers);
        if last.as_ref() == Some(&rejection) {
            break;
        }
        last = Some(rejection);
    }
    Ok(last.unwrap_or(Rejection {
        outliers: vec![false; data.len()],
        thresholds_px: Vec::new(),
    }))
}

/// The labels with the outliers moved past the motions (so [`labels::groups`] leaves them out).
pub(super) fn inlier_labels(labels: &[usize], outliers: &[bool]) -> Vec<usize> {
    labels
        .iter()
        .zip(outliers)
        .map(|(&l, &out)| if out { usize::MAX } else { l })
        .collect()
}

/// Mark the tracks whose error exceeds `factor` times the scale of every motion that can judge them
/// (its median error over the tracks `labels` gives it), and (`factor` > 1) also the median plus
/// [`MAD_Z`] robust deviations of those errors; a track no motion can judge is kept.
fn reject(errors: &Errors, labels: &[usize], n: usize, factor: f64) -> Rejection {
    let thresholds_px = thresholds(errors, labels, n, factor);
    let mut outliers: Vec<bool> = errors
        .iter()
        .map(|e| {
            let judged: Vec<(f64, f64)> = e
                .iter()
                .zip(&thresholds_px)
                .filter(|(x, _)| !x.is_nan())
                .map(|(&x, &t)| (x, t))
                .collect();
            !judged.is_empty() && judged.iter().all(|&(x, t)| x > t)
        })
        .collect();
    for group in labels::groups(labels, n) {
        let inliers = group.iter().filter(|&&j| !outliers[j]).count();
        if inliers < MIN_POINTS_PER_MOTION {
            group.iter().for_each(|&j| outliers[j] = false);
        }
    }
    Rejection {
        outliers,
        thresholds_px,
    }
}

/// Per motion, the error above which [`reject`] marks a track: `factor` times the motion's scale
/// (the median error of its tracks `labels` gives it, at least [`MIN_SCALE_PX`]) and, for `factor`
/// > 1, at least the median plus [`MAD_Z`] robust deviations.
fn thresholds(errors: &Errors, labels: &[usize], n: usize, factor: f64) -> Vec<f64> {
    labels::groups(labels, n)
        .iter()
        .enumerate()
        .map(|(k, group)| {
            let own: Vec<f64> = group
                .iter()
                .map(|&j| errors[j][k])
                .filter(|e| !e.is_nan())
                .collect();
            let centre = median(&own);
            let scale = centre.max(MIN_SCALE_PX);
            if factor > 1.0 {
                (factor * scale).max(centre + MAD_Z * robust_sigma(&own, centre))
            } else {
                factor * scale
            }
        })
        .collect()
}

/// 1.4826 x the median absolute deviation of `errors` from `centre` (the standard deviation, for
/// normal errors).
fn robust_sigma(errors: &[f64], centre: f64) -> f64 {
    let deviations: Vec<f64> = errors.iter().map(|e| (e - centre).abs()).collect();
    1.4826 * median(&deviations)
}

/// Reprojection errors (complete tracks) under each motion's `cameras`.
fn reprojection_errors(
    data: &Normalized,
    cameras: &[Vec<Matrix3x4<f64>>],
    deadline: &Deadline,
) -> Result<Errors, SolveError> {
    let inverses: Vec<Matrix3<f64>> = data.transforms.iter().map(normalize::inverse).collect();
    (0..data.len())
        .map(|j| {
            deadline.check()?;
            Ok(cameras
                .iter()
                .map(|motion| reprojection_px(data, &inverses, j, &fit(data, motion, j), motion))
                .collect())
        })
        .collect()
}

/// Sampson distance (px) of track j between frames a and b under F.
fn pair_sampson(data: &Normalized, a: usize, b: usize, f: &Matrix3<f64>, j: usize) -> f64 {
    sampson_distance(
        f,
        &homogeneous(&data.pixels[a][j]),
        &homogeneous(&data.pixels[b][j]),
    )
}

/// The 8-point F from frame a to frame b of the tracks `fitted`, refitted to the better half of them
/// (Sampson distance within the median; at least [`MIN_PAIR_POINTS`]) so that an outlier among them
/// does not bend it. None when degenerate.
fn pair_fundamental(
    data: &Normalized,
    a: usize,
    b: usize,
    fitted: &[usize],
) -> Option<Matrix3<f64>> {
    let eight = |tracks: &[usize]| {
        let x1: Vec<Vector2<f64>> = tracks.iter().map(|&j| data.pixels[a][j]).collect();
        let x2: Vec<Vector2<f64>> = tracks.iter().map(|&j| data.pixels[b][j]).collect();
        eight_point(&x1, &x2).ok()
    };
    let first = eight(fitted)?;
    let mut ranked: Vec<(f64, usize)> = fitted
        .iter()
        .map(|&j| (pair_sampson(data, a, b, &first, j), j))
        .collect();
    ranked.sort_by(|x, y| x.0.total_cmp(&y.0));
    let keep: Vec<usize> = ranked
        .iter()
        .take((fitted.len() / 2).max(MIN_PAIR_POINTS))
        .map(|&(_, j)| j)
        .collect();
    eight(&keep).or(Some(first))
}

/// Epipolar errors (tracks with missing entries): per motion (its tracks `members`, labels >= n
/// left out) and frame pair, the 8-point F of its tracks seen in both frames; each track's RMS
/// Sampson distance (px) over the pairs where it is seen and the motion has an F (NaN: none).
pub(super) fn epipolar_errors(
    data: &Normalized,
    observed: &[Vec<bool>],
    members: &[usize],
    n: usize,
    deadline: &Deadline,
) -> Result<Errors, SolveError> {
    let points = data.len();
    let mut sums = vec![vec![(0.0, 0usize); n]; points];
    let groups = labels::groups(members, n);
    for (a, b) in pairwise::frame_pairs(observed, MIN_PAIR_POINTS) {
        deadline.check()?;
        let both: Vec<usize> = (0..points)
            .filter(|&j| observed[a][j] && observed[b][j])
            .collect();
        for (k, group) in groups.iter().enumerate() {
            let fitted: Vec<usize> = group
                .iter()
                .copied()
                .filter(|&j| observed[a][j] && observed[b][j])
                .collect();
            if fitted.len() < MIN_PAIR_POINTS {
                continue;
            }
            let Some(f) = pair_fundamental(data, a, b, &fitted) else {
                continue;
            };
            for &j in &both {
                let d = pair_sampson(data, a, b, &f, j);
                sums[j][k].0 += d * d;
                sums[j][k].1 += 1;
            }
        }
    }
    Ok(sums
        .iter()
        .map(|row| {
            row.iter()
                .map(|&(sum, count)| {
                    if count == 0 {
                        f64::NAN
                    } else {
                        (sum / count as f64).sqrt()
                    }
                })
                .collect()
        })
        .collect())
}

/// The point X (depth x_f = P_f X as nearly as the cameras allow) of track `j` under the cameras
/// `motion` (normalised coordinates, stacked columns orthonormal as Sturm–Triggs returns them): its
/// depths by [`depths::fit_track`], then the coordinates of its depth-scaled column in the cameras'
/// basis.
fn fit(data: &Normalized, motion: &[Matrix3x4<f64>], j: usize) -> Vector4<f64> {
    let track: Vec<Vector3<f64>> = data.points.iter().map(|frame| frame[j]).collect();
    let (lambda, _) = depths::fit_track(&track, motion);
    motion
        .iter()
        .zip(&track)
        .zip(lambda.iter())
        .map(|((p, x), l)| p.transpose() * (x * *l))
        .sum()
}

/// RMS reprojection error (px) of track `j` with point `point` under the cameras `motion`
/// (infinite when a reprojection is at infinity); `inverses` map normalised points to pixels.
fn reprojection_px(
    data: &Normalized,
    inverses: &[Matrix3<f64>],
    j: usize,
    point: &Vector4<f64>,
    motion: &[Matrix3x4<f64>],
) -> f64 {
    let mut sum = 0.0;
    for (f, camera) in motion.iter().enumerate() {
        let h = inverses[f] * (camera * point);
        if h.z.abs() < f64::EPSILON * h.norm() {
            return f64::INFINITY;
        }
        let reprojected = Vector2::new(h.x / h.z, h.y / h.z);
        sum += (reprojected - data.pixels[f][j]).norm_squared();
    }
    (sum / motion.len().max(1) as f64).sqrt()
}

/// The least, over the motions of `labels` (0..n-1), unique support: the fraction of a motion's
/// tracks that every other motion rejects by the epipolar rule above (error over the frame pairs of [`pairwise::frame_pairs`]
/// where the track is seen, against [`THRESHOLD`] times that motion's scale and [`MAD_Z`] robust
/// deviations), among its judged tracks: those its own motion and at least one other can judge, each
/// judged by the other motions that can (a motion has an F only in the pairs where 8 of its tracks
/// are seen, so a car seen only in the first frames cannot judge one seen only in the last, and
/// must not make it unjudged by every motion); 0 for a motion with no judged track. With complete
/// tracks every motion of 8 tracks or more judges every track, as before, and the test serves there
/// too: unlike the reprojection error under rank-4 cameras, two motions whose trajectories share a
/// subspace still have different epipolar geometries. Used to tell one body split in two from two
/// bodies ([`super::motions`]).
pub(super) fn least_unique_support(
    data: &Normalized,
    observed: &[Vec<bool>],
    labels: &[usize],
    n: usize,
    deadline: &Deadline,
) -> Result<f64, SolveError> {
    let errors = epipolar_errors(data, observed, labels, n, deadline)?;
    Ok(supports(&errors, labels, n)
        .into_iter()
        .fold(f64::INFINITY, f64::min))
}

/// Each motion's unique support ([`least_unique_support`]) from the errors ([track][motion], NaN where a motion cannot judge a track).
fn supports(errors: &Errors, labels: &[usize], n: usize) -> Vec<f64> {
    let thresholds = thresholds(errors, labels, n, THRESHOLD);
    labels::groups(labels, n)
        .iter()
        .enumerate()
        .map(|(k, group)| {
            let judged: Vec<bool> = group
                .iter()
                .filter(|&&j| !errors[j][k].is_nan())
                .filter_map(|&j| {
                    let mut others = (0..n)
                        .filter(|&m| m != k && !errors[j][m].is_nan())
                        .peekable();
                    others.peek()?;
                    Some(others.all(|m| errors[j][m] > thresholds[m]))
                })
                .collect();
            judged.iter().filter(|&&u| u).count() as f64 / judged.len().max(1) as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unique_support_counts_the_tracks_other_motions_can_judge() {
        // Every own error is 1 px, so every motion's threshold is 4 px (4 x median; no spread).
        let nan = f64::NAN;
        let mut errors: Errors = Vec::new();
        let mut labels = Vec::new();
        // Motion 0: 6 tracks rejected by motion 1; motion 2 accepts 3 of them; a seventh that no
        // other motion can judge does not count.
        for j in 0..6 {
            errors.push(vec![1.0, 10.0, if j < 3 { 2.0 } else { 10.0 }]);
            labels.push(0);
        }
        errors.push(vec![1.0, nan, nan]);
        labels.push(0);
        // Motions 1 and 2 are never seen together (each cannot judge the other's tracks); motion 0
        // rejects both.
        for _ in 0..6 {
            errors.push(vec![10.0, 1.0, nan]);
            labels.push(1);
        }
        for _ in 0..6 {
            errors.push(vec![10.0, nan, 1.0]);
            labels.push(2);
        }
        assert_eq!(supports(&errors, &labels, 3), vec![0.5, 1.0, 1.0]);
        // A motion with no judged track (no other motion can judge any of them) has support 0, as
        // does one that cannot judge its own tracks.
        let errors: Errors = vec![
            vec![1.0, 10.0],
            vec![1.0, 10.0],
            vec![nan, 1.0],
            vec![nan, 1.0],
        ];
        assert_eq!(supports(&errors, &[0, 0, 1, 1], 2), vec![1.0, 0.0]);
        let errors: Errors = vec![vec![1.0, 10.0], vec![10.0, nan]];
        assert_eq!(supports(&errors, &[0, 1], 2), vec![1.0, 0.0]);
    }
}
