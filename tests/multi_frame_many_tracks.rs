//! Many tracks: above `SAMPLED_ABOVE` tracks, `fused-lsa` finds the motions on a seeded sample of
//! them and labels every track once at the end (`multi_frame::sampled`). Ground truth from our
//! generator; the bounds are those of the whole solve on small scenes (tests/multi_frame_missing.rs).

use multibody::eval::{misclassification, tracked, Sequence};
use multibody::multi_frame::{self, MultiFrameOptions, SAMPLED_ABOVE, SAMPLE_TRACKS};
use multibody::synth::{MultiFrameScene, MultiFrameSpec};

/// A scene of `motions` bodies of `per_motion` tracks over 8 frames, the last body cut to its first
/// `last` tracks, seen through the simulated tracker (`missing` of the entries lost); its tracks and
/// true labels.
fn scene(
    motions: usize,
    per_motion: usize,
    last: usize,
    noise: f64,
    missing: f64,
    seed: u64,
) -> (multi_frame::TrackInput, Vec<usize>) {
    let s = MultiFrameScene::generate(&MultiFrameSpec {
        motions,
        points_per_motion: per_motion,
        frames: 8,
        noise_px: noise,
        seed,
        ..MultiFrameSpec::default()
    });
    let mut seen_of_last = 0;
    let kept: Vec<usize> = (0..s.labels.len())
        .filter(|&p| {
            if s.labels[p] + 1 < motions {
                return true;
            }
            seen_of_last += 1;
            seen_of_last <= last
        })
        .collect();
    let seq = Sequence {
        name: format!("many-{seed}"),
        category: "synthetic".into(),
        motions,
        frames: s
            .frames
            .iter()
            .map(|frame| kept.iter().map(|&p| frame[p]).collect())
            .collect(),
        visible: None,
        labels: kept.iter().map(|&p| s.labels[p]).collect(),
    };
    let seq = tracked(&seq, missing, seed + 100);
    (seq.tracks(), seq.labels)
}

/// The labels of the default method with n given (-1: none), and their misclassification.
fn solved(tracks: &multi_frame::TrackInput, truth: &[usize], motions: usize) -> (Vec<i64>, f64) {
    let points = truth.len();
    assert!(points > SAMPLED_ABOVE, "{points} tracks are sampled");
    let solution = multi_frame::solve_tracks(
        tracks,
        &MultiFrameOptions {
            motions: Some(motions),
            ..MultiFrameOptions::default()
        },
    )
    .expect("solves");
    assert_eq!(solution.segmentation.labels.len(), points);
    assert_eq!(solution.details.len(), motions);
    assert_eq!(
        solution.details.iter().map(|d| d.points).sum::<usize>(),
        points,
        "every track is labelled"
    );
    let labels = solution.segmentation.signed_labels();
    let error = misclassification(&labels, truth);
    (labels, error)
}

/// The most common label among the tracks of true motion `body`, and the share of them it holds.
fn majority(labels: &[i64], truth: &[usize], body: usize) -> (i64, f64) {
    let of_body: Vec<i64> = (0..truth.len())
        .filter(|&p| truth[p] == body)
        .map(|p| labels[p])
        .collect();
    let count = |l: i64| of_body.iter().filter(|&&m| m == l).count();
    let best = of_body
        .iter()
        .copied()
        .max_by_key(|&l| (count(l), -l))
        .unwrap();
    (best, count(best) as f64 / of_body.len() as f64)
}

#[test]
fn many_noise_free_tracks_are_labelled_exactly_where_most_are_not_in_the_sample() {
    for (motions, seed) in [(2, 0), (3, 1)] {
        let per_motion = 2 * SAMPLE_TRACKS / motions + 200;
        let (tracks, truth) = scene(motions, per_motion, per_motion, 0.0, 0.3, seed);
        let (_, error) = solved(&tracks, &truth, motions);
        assert_eq!(error, 0.0, "{motions} motions, seed {seed}");
    }
}

#[test]
fn many_noisy_tracks_with_a_small_body_stay_within_a_bound_and_the_small_body_is_found() {
    // 0.5 px, about 30 % of the entries missing; the third body is 240 of 2 640 tracks (9 %, about
    // 90 in the sample). Measured on seeds 0-3: 2.84 / 4.36 / 0.38 / 1.97 % mislabelled, where the
    // whole solve (before the sample, on the same scenes) gave 2.58 / 3.60 / 0.04 / 2.05; the small
    // body's largest share under one label 0.73-1.0 in both. At most 6 %, and at least half of the
    // small body under a label of its own.
    for seed in 0..4 {
        let (tracks, truth) = scene(3, 1200, 240, 0.5, 0.3, seed);
        let (labels, error) = solved(&tracks, &truth, 3);
        let (small, found) = majority(&labels, &truth, 2);
        eprintln!("seed {seed}: error {error:.4}, small body {found:.3} under label {small}");
        assert!(error <= 0.06, "seed {seed}: {error}");
        assert!(found >= 0.5, "seed {seed}: {found} of the small body");
        for body in 0..2 {
            assert_ne!(majority(&labels, &truth, body).0, small, "seed {seed}");
        }
    }
}
