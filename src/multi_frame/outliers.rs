//! Outlier trajectories: a track that no motion's reconstruction explains (a tracker that jumped to
//! another feature, a track across an occlusion boundary) is marked, instead of being forced into a
//! motion.
//!
//! A track's error under a motion is the RMS distance (px), over the frames where it is observed,
//! between its observations and their reprojection by the motion's cameras: the track's depths
//! ([`super::depths::fit_track`] on its observed frames) give a column that is projected onto the
//! span of those frames' cameras, dehomogenised and mapped back to pixels. The cameras are the
//! motion's Sturm–Triggs factorisation; when entries are missing, that factorisation saw filled-in
//! entries, so its cameras are first refitted to the observed entries of the motion's tracks
//! ([`REFITS`] rounds alternating per-track fits and per-frame least-squares cameras, as
//! PowerFactorization does). Each motion's scale is the median error
//! of the tracks labelled with it (at least [`MIN_SCALE_PX`]); a track is an outlier when its error
//! exceeds [`THRESHOLD`] times the scale under every motion. Motions left with fewer than
//! [`super::MIN_POINTS_PER_MOTION`] inliers keep all their tracks. Outliers pull a fit towards them,
//! so each motion is first refitted to the better half of its tracks, then rejection and refits to
//! the inliers alternate ([`find`]).

use super::{depths, labels, Factorization, Normalized, MIN_POINTS_PER_MOTION};
use crate::deadline::Deadline;
use crate::geometry::normalize;
use crate::solve_error::SolveError;
use crate::stats::median;
use nalgebra::{DMatrix, Matrix3, Matrix3x4, Vector2, Vector3, Vector4};

/// A track is an outlier when its reprojection error exceeds this many times the scale of every
/// motion (the median error of the motion's tracks).
pub const THRESHOLD: f64 = 4.0;
/// Rounds of camera refits to the observed entries (incomplete tracks only).
pub const REFITS: usize = 30;
/// Rounds of rejection and refactorisation of the inliers at most.
pub const ROUNDS: usize = 5;
/// Smallest motion scale (px): on exact data the median error is at rounding level, and rounding
/// must not make outliers.
pub const MIN_SCALE_PX: f64 = 0.25;

/// The outcome of outlier rejection.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejection {
    /// Per track: no motion explains it.
    pub outliers: Vec<bool>,
    /// Per motion, label order: the error (px) above which its tracks are outliers.
    pub thresholds_px: Vec<f64>,
}

/// The outlier trajectories of `data` (labels `labels`, motions `facts`; `observed`: frames x P,
/// None for every entry). Each motion is first fitted to the better half of its tracks (those within
/// its median error), then rejection and refits to the inliers alternate until the outliers settle
/// (at most [`ROUNDS`] rounds). Complete tracks are refitted by Sturm–Triggs; for incomplete ones
/// the cameras (whose factorisation saw filled-in entries) are refitted to the observed entries of
/// the motion's current tracks before each rejection, [`REFITS`] rounds each time, continued across
/// rounds.
pub(super) fn find(
    data: &Normalized,
    observed: Option<&[Vec<bool>]>,
    labels: &[usize],
    facts: &[Factorization],
    deadline: &Deadline,
) -> Result<Rejection, SolveError> {
    let n = facts.len();
    let seen: Vec<Vec<usize>> = (0..data.len())
        .map(|j| {
            (0..data.frames())
                .filter(|&f| observed.is_none_or(|o| o[f][j]))
                .collect()
        })
        .collect();
    let cameras_of = |facts: Vec<Factorization>| -> Vec<Vec<Matrix3x4<f64>>> {
        facts.into_iter().map(|f| f.cameras).collect()
    };
    let mut cameras: Vec<Vec<Matrix3x4<f64>>> = facts.iter().map(|f| f.cameras.clone()).collect();
    let mut members = labels.to_vec();
    let mut last: Option<Rejection> = None;
    for round in 0..=ROUNDS {
        if observed.is_some() {
            for (motion, group) in cameras.iter_mut().zip(labels::groups(&members, n)) {
                refit(data, &seen, &group, motion, deadline)?;
            }
        }
        let factor = if round == 0 { 1.0 } else { THRESHOLD };
        let rejection = reject(data, &seen, labels, &cameras, factor, deadline)?;
        members = inlier_labels(labels, &rejection.outliers);
        if observed.is_none() {
            cameras = cameras_of(data.factorize(&members, n, deadline)?);
        }
        if round > 0 {
            if last.as_ref() == Some(&rejection) {
                break;
            }
            last = Some(rejection);
        }
    }
    Ok(last.unwrap_or(Rejection {
        outliers: vec![false; data.len()],
        thresholds_px: Vec::new(),
    }))
}

/// The labels with the outliers moved past the motions (so [`labels::groups`] leaves them out).
fn inlier_labels(labels: &[usize], outliers: &[bool]) -> Vec<usize> {
    labels
        .iter()
        .zip(outliers)
        .map(|(&l, &out)| if out { usize::MAX } else { l })
        .collect()
}

/// [`REFITS`] rounds of: fit every track of `group` to the cameras `motion`, then refit each frame's
/// camera to those fits ([`refit_cameras`]).
fn refit(
    data: &Normalized,
    seen: &[Vec<usize>],
    group: &[usize],
    motion: &mut [Matrix3x4<f64>],
    deadline: &Deadline,
) -> Result<(), SolveError> {
    for _ in 0..REFITS {
        deadline.check()?;
        let fits: Vec<Option<Fit>> = group
            .iter()
            .map(|&j| fit(data, motion, &seen[j], j))
            .collect();
        refit_cameras(data, seen, group, &fits, motion);
    }
    Ok(())
}

/// Mark the tracks whose error exceeds `factor` times the scale of every motion (its median error
/// over the tracks `labels` gives it), under the cameras `cameras`; `seen[j]`: the frames where
/// track j counts.
fn reject(
    data: &Normalized,
    seen: &[Vec<usize>],
    labels: &[usize],
    cameras: &[Vec<Matrix3x4<f64>>],
    factor: f64,
    deadline: &Deadline,
) -> Result<Rejection, SolveError> {
    let inverses: Vec<Matrix3<f64>> = data.transforms.iter().map(normalize::inverse).collect();
    let errors: Vec<Vec<f64>> = (0..data.len())
        .map(|j| {
            deadline.check()?;
            Ok(cameras
                .iter()
                .map(|motion| {
                    fit(data, motion, &seen[j], j).map_or(f64::INFINITY, |fit| {
                        reprojection_px(data, &inverses, &seen[j], j, &fit, motion)
                    })
                })
                .collect())
        })
        .collect::<Result<_, SolveError>>()?;
    let thresholds_px: Vec<f64> = labels::groups(labels, cameras.len())
        .iter()
        .enumerate()
        .map(|(k, group)| {
            let own: Vec<f64> = group.iter().map(|&j| errors[j][k]).collect();
            factor * median(&own).max(MIN_SCALE_PX)
        })
        .collect();
    let mut outliers: Vec<bool> = errors
        .iter()
        .map(|e| {
            e.iter()
                .zip(&thresholds_px)
                .all(|(&x, &t)| x.is_nan() || x > t)
        })
        .collect();
    for group in labels::groups(labels, cameras.len()) {
        let inliers = group.iter().filter(|&&j| !outliers[j]).count();
        if inliers < MIN_POINTS_PER_MOTION {
            group.iter().for_each(|&j| outliers[j] = false);
        }
    }
    Ok(Rejection {
        outliers,
        thresholds_px,
    })
}

/// A track under a motion: the depths of its observed entries and its homogeneous point.
struct Fit {
    /// Depth of each observed entry (in the order of the observed frames).
    depths: Vec<f64>,
    /// The point X with depth * x_f = P_f X as nearly as the cameras allow.
    point: Vector4<f64>,
}

/// The fit of track `j` over its observed frames `seen` to the cameras `motion` (normalised
/// coordinates): [`depths::fit_track`] on the re-orthonormalised cameras of those frames, and the
/// point in the cameras' own basis. None when those cameras have rank < 4.
fn fit(data: &Normalized, motion: &[Matrix3x4<f64>], seen: &[usize], j: usize) -> Option<Fit> {
    let stacked = DMatrix::from_fn(3 * seen.len(), 4, |r, c| motion[seen[r / 3]][(r % 3, c)]);
    let qr = stacked.qr();
    let (q, r) = (qr.q(), qr.r());
    let basis: Vec<Matrix3x4<f64>> = (0..seen.len())
        .map(|k| Matrix3x4::from_fn(|row, c| q[(3 * k + row, c)]))
        .collect();
    let track: Vec<Vector3<f64>> = seen.iter().map(|&f| data.points[f][j]).collect();
    let (lambda, _) = depths::fit_track(&track, &basis);
    let in_basis: Vector4<f64> = basis
        .iter()
        .zip(&track)
        .zip(lambda.iter())
        .map(|((p, x), l)| p.transpose() * (x * *l))
        .sum();
    let r4 = nalgebra::Matrix4::from_fn(|a, b| r[(a, b)]);
    let point = r4.try_inverse()? * in_basis;
    Some(Fit {
        depths: lambda.iter().copied().collect(),
        point,
    })
}

/// Least-squares cameras (normalised coordinates) of every frame from the fits of the tracks
/// `group` seen in it: P_f = argmin sum_j |depth_fj x_fj - P_f X_j|^2. A frame with fewer than 4
/// fitted tracks, or a singular system, keeps its camera.
fn refit_cameras(
    data: &Normalized,
    seen: &[Vec<usize>],
    group: &[usize],
    fits: &[Option<Fit>],
    motion: &mut [Matrix3x4<f64>],
) {
    let frames = motion.len();
    let mut gram = vec![nalgebra::Matrix4::<f64>::zeros(); frames];
    let mut cross = vec![Matrix3x4::<f64>::zeros(); frames];
    let mut count = vec![0usize; frames];
    for (&j, fit) in group.iter().zip(fits) {
        let Some(fit) = fit else { continue };
        for (k, &f) in seen[j].iter().enumerate() {
            gram[f] += fit.point * fit.point.transpose();
            cross[f] += data.points[f][j] * fit.depths[k] * fit.point.transpose();
            count[f] += 1;
        }
    }
    for f in 0..frames {
        if count[f] < 4 {
            continue;
        }
        if let Some(inverse) = gram[f].try_inverse() {
            motion[f] = cross[f] * inverse;
        }
    }
}

/// RMS reprojection error (px) of track `j`, fitted by `fit` over its observed frames `seen`
/// (infinite when a reprojection is at infinity); `inverses` map normalised points to pixels.
fn reprojection_px(
    data: &Normalized,
    inverses: &[Matrix3<f64>],
    seen: &[usize],
    j: usize,
    fit: &Fit,
    motion: &[Matrix3x4<f64>],
) -> f64 {
    let mut sum = 0.0;
    for &f in seen {
        let h = inverses[f] * (motion[f] * fit.point);
        if h.z.abs() < f64::EPSILON * h.norm() {
            return f64::INFINITY;
        }
        let reprojected = Vector2::new(h.x / h.z, h.y / h.z);
        sum += (reprojected - data.pixels[f][j]).norm_squared();
    }
    (sum / seen.len().max(1) as f64).sqrt()
}
