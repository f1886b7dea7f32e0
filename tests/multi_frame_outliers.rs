//! Outlier trajectories (`reject_outliers`): tracks made wrong by a simulated tracker jump
//! (`eval::switched`) are labelled -1, the others keep their motion, on complete and incomplete
//! synthetic scenes; nothing is rejected on clean exact data.

use multibody::eval::{misclassification, switched, tracked, Sequence, OUTLIER};
use multibody::multi_frame::{self, Method, MultiFrameOptions, SolveError, TrackInput};
use multibody::synth::{MultiFrameScene, MultiFrameSpec};

/// A 3-motion scene (100 points each, 15 frames, focal 500 px) with `missing` of the entries
/// removed and `wrong` of the tracks switched, seeded.
fn scene(noise_px: f64, missing: f64, wrong: f64, seed: u64) -> Sequence {
    let scene = MultiFrameScene::generate(&MultiFrameSpec {
        motions: 3,
        points_per_motion: 100,
        frames: 15,
        noise_px,
        focal_px: 500.0,
        seed,
    });
    let seq = Sequence {
        name: String::new(),
        category: String::new(),
        motions: 3,
        frames: scene.frames,
        visible: None,
        labels: scene.labels,
    };
    switched(&tracked(&seq, missing, seed), wrong, seed)
}

/// The signed labels of a solve with `reject_outliers`.
fn solve(seq: &Sequence, method: Method) -> Vec<i64> {
    let options = MultiFrameOptions {
        motions: Some(3),
        method,
        reject_outliers: true,
        ..MultiFrameOptions::default()
    };
    let solution = multi_frame::solve_tracks(&seq.tracks(), &options).expect("solves");
    solution.segmentation.signed_labels()
}

/// (flagged outliers that are true outliers, true outliers, flagged inliers).
fn counts(labels: &[i64], seq: &Sequence) -> (usize, usize, usize) {
    let truth = |j: usize| seq.labels[j] == OUTLIER;
    let flagged = |j: usize| labels[j] < 0;
    let n = labels.len();
    (
        (0..n).filter(|&j| flagged(j) && truth(j)).count(),
        (0..n).filter(|&j| truth(j)).count(),
        (0..n).filter(|&j| flagged(j) && !truth(j)).count(),
    )
}

/// The misclassification of the inliers alone (true inliers, their predicted labels).
fn inlier_error(labels: &[i64], seq: &Sequence) -> f64 {
    let keep: Vec<usize> = (0..labels.len())
        .filter(|&j| seq.labels[j] != OUTLIER && labels[j] >= 0)
        .collect();
    let predicted: Vec<i64> = keep.iter().map(|&j| labels[j]).collect();
    let truth: Vec<usize> = keep.iter().map(|&j| seq.labels[j]).collect();
    misclassification(&predicted, &truth)
}

#[test]
fn exact_clean_tracks_have_no_outliers() {
    for method in [Method::FusedLsa, Method::SeginitLsa] {
        let seq = scene(0.0, 0.0, 0.0, 1);
        let labels = solve(&seq, method);
        assert!(labels.iter().all(|&l| l >= 0), "{method:?}");
        assert_eq!(misclassification(&labels, &seq.labels), 0.0, "{method:?}");
    }
}

#[test]
fn exact_complete_tracks_with_jumps_lose_only_the_jumped_tracks() {
    // Measured (seed 1, 45 switched tracks): 42 flagged, all of them switched; the 3 others jump
    // to a track of the same body moving alike (within 1 px). Inliers exact.
    for seed in [1, 2] {
        let seq = scene(0.0, 0.0, 0.15, seed);
        let labels = solve(&seq, Method::FusedLsa);
        let (right, outliers, false_alarms) = counts(&labels, &seq);
        assert_eq!(false_alarms, 0, "seed {seed}");
        assert!(
            right as f64 >= 0.85 * outliers as f64,
            "seed {seed}: {right} of {outliers}"
        );
        assert_eq!(inlier_error(&labels, &seq), 0.0);
    }
}

#[test]
fn tracks_with_jumps_and_missing_entries_lose_the_jumped_tracks_that_stand_out() {
    // Judged on the observed entries by frame-pair F's. Measured: exact tracks, seed 1 8 of 13
    // switched tracks flagged, seed 2 10 of 15, no inlier; at 0.5 px, seed 1 8 of 13, no inlier.
    // A jump shows only in the frame pairs chosen for that track that see it, and many switched
    // tracks are left as they are (a jump needs both tracks seen).
    for (noise, seed) in [(0.0, 1), (0.0, 2), (0.5, 1)] {
        let seq = scene(noise, 0.3, 0.15, seed);
        let labels = solve(&seq, Method::FusedLsa);
        let (right, outliers, false_alarms) = counts(&labels, &seq);
        let inliers = labels.len() - outliers;
        if noise == 0.0 {
            assert_eq!(false_alarms, 0, "seed {seed}");
        }
        assert!(
            false_alarms as f64 <= 0.01 * inliers as f64,
            "{noise} px, seed {seed}: {false_alarms} inliers flagged"
        );
        assert!(
            right as f64 >= 0.5 * outliers as f64,
            "{noise} px, seed {seed}: {right} of {outliers}"
        );
        assert!(inlier_error(&labels, &seq) <= 0.01);
    }
}

#[test]
fn noisy_tracks_with_jumps_lose_the_jumped_tracks_that_stand_out() {
    // Measured at 0.5 px (seed 1): 36 of 45 switched tracks flagged, no inlier. A jump to a track
    // that moves much alike is within the noise and cannot be told apart.
    let seq = scene(0.5, 0.0, 0.15, 1);
    let labels = solve(&seq, Method::FusedLsa);
    let (right, outliers, false_alarms) = counts(&labels, &seq);
    assert!(false_alarms <= 3, "{false_alarms} inliers flagged");
    assert!(
        right as f64 >= 0.6 * outliers as f64,
        "{right} of {outliers}"
    );
    assert!(inlier_error(&labels, &seq) <= 0.02);
}

#[test]
fn pairwise_does_not_reject_outliers() {
    let seq = scene(0.0, 0.0, 0.0, 1);
    let input: TrackInput = seq.tracks();
    let options = MultiFrameOptions {
        motions: Some(3),
        method: Method::Pairwise,
        reject_outliers: true,
        ..MultiFrameOptions::default()
    };
    match multi_frame::solve_tracks(&input, &options) {
        Err(SolveError::InvalidInput { path, .. }) => {
            assert_eq!(path.as_deref(), Some("options.reject_outliers"))
        }
        other => panic!("expected an invalid-input error, got {other:?}"),
    }
}
