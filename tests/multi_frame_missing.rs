//! Trajectories with missing entries: the data loader (null entries and the `visible` mask), the
//! library's checks, and the picture drawn over the frames where a track is seen.

use multibody::api::multi_frame::MethodDto;
use multibody::api::multi_frame::{MultiFrameRequest, MultiFrameResponse};
use multibody::eval::load_sequence;
use multibody::multi_frame::{self, Method, MultiFrameOptions, Segmentation, TrackInput};
use multibody::synth::{MultiFrameScene, MultiFrameSpec};
use nalgebra::Vector2;
use serde_json::json;
use std::path::PathBuf;

/// A scratch file under the target directory, unique per test.
fn scratch(name: &str, contents: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("multi_frame_missing");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

#[test]
fn the_loader_reads_null_entries_and_the_visible_mask() {
    let file = json!({
        "frames": [[[1.0, 2.0], null, [5.0, 6.0]], [[1.5, 2.5], [3.0, 4.0], [5.5, 6.5]]],
        "labels": [1, 2, 0],
        "visible": [[true, false, true], [true, true, false]],
    });
    let path = scratch("mask.json", &file.to_string());
    let seq = load_sequence(&path, "mask", "test").expect("loads");
    assert_eq!(seq.motions, 2);
    let visible = seq.visible.clone().expect("a mask");
    // frames[1][2] has a coordinate but the mask says unseen: missing.
    assert_eq!(
        visible,
        vec![vec![true, false, true], vec![true, true, false]]
    );
    assert!(seq.frames[0][1].x.is_nan() && seq.frames[1][2].y.is_nan());
    let tracks = seq.tracks();
    assert_eq!(tracks.frames[0][1], None);
    assert_eq!(tracks.frames[1][2], None);
    assert_eq!(tracks.frames[1][0], Some(Vector2::new(1.5, 2.5)));
    assert_eq!(tracks.incomplete_tracks(), 2);

    // Nulls without a mask are missing too; complete files have no mask.
    let nulls = json!({"frames": [[[1.0, 2.0], null], [[1.0, 2.0], [3.0, 4.0]]], "labels": [1, 1]});
    let seq = load_sequence(&scratch("nulls.json", &nulls.to_string()), "n", "").unwrap();
    assert_eq!(seq.visible, Some(vec![vec![true, false], vec![true, true]]));
    let complete = json!({"frames": [[[1.0, 2.0]], [[1.0, 2.0]]], "labels": [1]});
    let seq = load_sequence(&scratch("complete.json", &complete.to_string()), "c", "").unwrap();
    assert_eq!(seq.visible, None);
    assert!(seq.tracks().complete().is_some());
}

#[test]
fn the_loader_rejects_a_mask_that_disagrees_with_the_entries() {
    let null_but_visible = json!({
        "frames": [[[1.0, 2.0], null], [[1.0, 2.0], [3.0, 4.0]]],
        "labels": [1, 1],
        "visible": [[true, true], [true, true]],
    });
    let e = load_sequence(
        &scratch("bad1.json", &null_but_visible.to_string()),
        "b",
        "",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("frames[0][1] is null"), "{e}");
    let short_mask = json!({
        "frames": [[[1.0, 2.0]], [[1.0, 2.0]]],
        "labels": [1],
        "visible": [[true]],
    });
    let e = load_sequence(&scratch("bad2.json", &short_mask.to_string()), "b", "")
        .unwrap_err()
        .to_string();
    assert!(e.contains("visible has 1 frames"), "{e}");
}

fn scene_tracks() -> (TrackInput, Vec<usize>) {
    let s = MultiFrameScene::generate(&MultiFrameSpec {
        motions: 2,
        points_per_motion: 30,
        frames: 6,
        seed: 3,
        ..MultiFrameSpec::default()
    });
    let input = multi_frame::MultiFrameInput {
        frames: s.frames.clone(),
    };
    (TrackInput::from(&input), s.labels)
}

#[test]
fn the_library_checks_observations_and_complete_data_needs() {
    let (tracks, labels) = scene_tracks();
    let options = MultiFrameOptions {
        motions: Some(2),
        ..MultiFrameOptions::default()
    };
    // Complete tracks: the same answer as the complete-data entry point.
    let via_tracks = multi_frame::solve_tracks(&tracks, &options).unwrap();
    let direct = multi_frame::solve(&tracks.complete().unwrap(), &options).unwrap();
    assert_eq!(via_tracks, direct);
    assert_eq!(via_tracks.segmentation.labels, labels);

    let mut once = tracks.clone();
    for f in 1..6 {
        once.frames[f][9] = None;
    }
    // Track 9 is seen in frame 0 only: short, left out and labelled -1; the others as before.
    let short = multi_frame::segment_tracks(&once, &options).unwrap();
    assert_eq!(short.short_tracks(), 1);
    let signed = short.signed_labels();
    assert_eq!(signed[9], -1);
    let others = |l: &[i64]| -> Vec<i64> {
        l.iter()
            .enumerate()
            .filter(|(p, _)| *p != 9)
            .map(|(_, &l)| l)
            .collect()
    };
    assert_eq!(
        others(&signed),
        others(&via_tracks.segmentation.signed_labels())
    );

    let mut gaps = tracks.clone();
    gaps.frames[0][1] = None;
    gaps.frames[5][2] = None;
    for method in Method::ALL {
        let e = multi_frame::segment_tracks(
            &gaps,
            &MultiFrameOptions {
                method,
                ..options.clone()
            },
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("needs complete trajectories")
                && e.to_string().contains("2 of the 60"),
            "{method:?}: {e}"
        );
    }
    let mut bad = tracks.clone();
    bad.frames[3][4] = Some(Vector2::new(f64::INFINITY, 0.0));
    assert!(multi_frame::segment_tracks(&bad, &options)
        .unwrap_err()
        .to_string()
        .contains("frames[3][4]"));
}

#[test]
fn the_picture_draws_a_track_over_the_frames_where_it_is_seen() {
    let (tracks, labels) = scene_tracks();
    let input = tracks.complete().unwrap();
    let solution = multi_frame::solve(
        &input,
        &MultiFrameOptions {
            motions: Some(2),
            ..MultiFrameOptions::default()
        },
    )
    .unwrap();
    assert_eq!(solution.segmentation.labels, labels);
    let response = MultiFrameResponse::from_solution(&solution, 0.0);
    let mut request = MultiFrameRequest {
        frames: input
            .frames
            .iter()
            .map(|f| f.iter().map(|p| Some([p.x, p.y])).collect())
            .collect(),
        motions: Some(2),
        method: None,
        options: Default::default(),
        image_size: None,
    };
    let polylines = |svg: &str| svg.matches("<polyline").count();
    let full = multibody::plot::multi_frame::svg(&request, &response).unwrap();
    assert_eq!(polylines(&full), 60);
    assert!(full.contains("dots: frame 0"));
    // Track 0 loses frame 2 (two runs: frames 0-1 and 3-5); track 1 is seen in frames 4-5 only (one
    // run); track 2 in frames 0 and 2 (no run of 2 frames: no line, but still a dot).
    request.frames[2][0] = None;
    for f in 0..4 {
        request.frames[f][1] = None;
    }
    request.frames[1][2] = None;
    for f in 3..6 {
        request.frames[f][2] = None;
    }
    let gaps = multibody::plot::multi_frame::svg(&request, &response).unwrap();
    assert_eq!(polylines(&gaps), 60 + 1 - 1);
    assert!(gaps.contains("dots: first frame seen"));
    assert_eq!(
        gaps.matches("<circle").count(),
        full.matches("<circle").count()
    );
}

/// A seeded simulated tracker: each track is, with probability `partial`, seen only on a random run of
/// frames (length uniform in 2..=F, start uniform), else in every frame. Returns the tracks and the
/// fraction of entries missing.
fn tracked(frames: &[Vec<Vector2<f64>>], partial: f64, seed: u64) -> (TrackInput, f64) {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (f_count, points) = (frames.len(), frames[0].len());
    let mut out: Vec<Vec<Option<Vector2<f64>>>> = frames
        .iter()
        .map(|f| f.iter().copied().map(Some).collect())
        .collect();
    let mut missing = 0;
    for p in 0..points {
        if rng.gen::<f64>() < partial {
            let len = rng.gen_range(2..=f_count);
            let start = rng.gen_range(0..=f_count - len);
            for (f, frame) in out.iter_mut().enumerate() {
                if f < start || f >= start + len {
                    frame[p] = None;
                    missing += 1;
                }
            }
        }
    }
    let fraction = missing as f64 / (f_count * points) as f64;
    (TrackInput { frames: out }, fraction)
}

/// A scene of 80 tracks per motion over 10 frames, seen through the tracker of [`tracked`].
fn tracked_scene(
    motions: usize,
    noise: f64,
    partial: f64,
    seed: u64,
) -> (MultiFrameScene, TrackInput, f64) {
    let s = MultiFrameScene::generate(&MultiFrameSpec {
        motions,
        points_per_motion: 80,
        frames: 10,
        noise_px: noise,
        seed,
        ..MultiFrameSpec::default()
    });
    let (tracks, missing) = tracked(&s.frames, partial, seed + 100);
    (s, tracks, missing)
}

fn error_of(method: Method, motions: usize, noise: f64, partial: f64, seed: u64) -> (f64, f64) {
    let (s, tracks, missing) = tracked_scene(motions, noise, partial, seed);
    let solution = multi_frame::solve_tracks(
        &tracks,
        &MultiFrameOptions {
            motions: Some(motions),
            method,
            ..MultiFrameOptions::default()
        },
    )
    .expect("the method solves incomplete tracks");
    let labels: Vec<i64> = solution
        .segmentation
        .labels
        .iter()
        .map(|&l| l as i64)
        .collect();
    assert_eq!(solution.details.len(), motions);
    if method == Method::Pairwise {
        assert!(solution
            .details
            .iter()
            .all(|d| d.rank4_residual.is_none() && d.cameras.is_empty()));
    } else {
        assert!(solution
            .details
            .iter()
            .all(|d| d.rank4_residual.is_some() && d.cameras.len() == 10));
    }
    let error = multibody::eval::misclassification(&labels, &s.labels);
    eprintln!(
        "{}: {motions} motions, noise {noise} px, seed {seed}: {missing:.3} missing, error {error:.4}",
        MethodDto::from(method).name()
    );
    (error, missing)
}

#[test]
fn the_incomplete_methods_are_exact_on_noise_free_incomplete_tracks() {
    for method in Method::INCOMPLETE {
        for motions in [2, 3] {
            for seed in 0..3 {
                let (error, missing) = error_of(method, motions, 0.0, 0.7, seed);
                assert!(missing > 0.2, "the tracker removes entries: {missing}");
                assert_eq!(
                    error,
                    0.0,
                    "{}: {motions} motions, seed {seed}, {missing:.2} missing",
                    MethodDto::from(method).name()
                );
            }
        }
    }
}

#[test]
fn the_incomplete_methods_stay_within_a_bound_with_noise() {
    // 0.5 px noise, about 25% of the entries missing (70% of the tracks partial): at most 5% mislabelled
    // in every scene.
    for method in Method::INCOMPLETE {
        for motions in [2, 3] {
            for seed in 0..3 {
                let (error, missing) = error_of(method, motions, 0.5, 0.7, seed);
                assert!(
                    error <= 0.05,
                    "{}: {motions} motions, seed {seed}, {missing:.2} missing: {error}",
                    MethodDto::from(method).name()
                );
            }
        }
    }
}

#[test]
fn without_a_method_incomplete_tracks_get_fused_lsa_and_complete_ones_the_default() {
    let (tracks, _) = scene_tracks();
    let request = |frames: &TrackInput| MultiFrameRequest {
        frames: frames
            .frames
            .iter()
            .map(|f| f.iter().map(|p| p.map(|p| [p.x, p.y])).collect())
            .collect(),
        motions: Some(2),
        method: None,
        options: Default::default(),
        image_size: None,
    };
    let limits = multibody::api::Limits::default();
    let (_, options) = request(&tracks).validate(&limits).unwrap();
    assert_eq!(options.method, Method::default());
    let mut gaps = tracks.clone();
    gaps.frames[0][1] = None;
    let (_, options) = request(&gaps).validate(&limits).unwrap();
    assert_eq!(options.method, Method::FusedLsa);
    // An explicit method that needs complete tracks still answers 422 on them.
    let explicit = MultiFrameRequest {
        method: Some(MethodDto::SeginitLsa),
        ..request(&gaps)
    };
    let (input, options) = explicit.validate(&limits).unwrap();
    let e = multi_frame::solve_tracks(&input, &options).unwrap_err();
    assert!(e.to_string().contains("fused-lsa"), "{e}");
}

#[test]
fn fused_lsa_stays_within_a_bound_on_a_real_kitti_clip() {
    // KT3DMoSeg Seq028_Clip01 (examples/, from ../shared/data/kt3dmoseg): 2 motions, 15 frames, 242
    // tracks, 41% of the entries missing. Measured: 0.41% mislabelled (0.83% before the truncated
    // two-view refinement loss, 2.89% before the preference affinity); 2026-12-23 (c691dc9): 2 of
    // 242 (0.83 %), held to that + 1 point for floating-point differences between machines (the
    // bound was 2 %, 4 points).
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples");
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(root.join(name)).unwrap()).unwrap()
    };
    let request = read("kt3dmoseg_seq028_clip01_multi_frame.json");
    let truth: Vec<usize> =
        serde_json::from_value(read("kt3dmoseg_seq028_clip01.truth.json")["labels"].clone())
            .unwrap();
    let frames: Vec<Vec<Option<[f64; 2]>>> =
        serde_json::from_value(request["frames"].clone()).unwrap();
    let tracks = TrackInput {
        frames: frames
            .iter()
            .map(|f| {
                f.iter()
                    .map(|x| x.map(|[u, v]| Vector2::new(u, v)))
                    .collect()
            })
            .collect(),
    };
    let motions = request["motions"].as_u64().unwrap() as usize;
    let solution = multi_frame::solve_tracks(
        &tracks,
        &MultiFrameOptions {
            motions: Some(motions),
            method: Method::default(),
            ..MultiFrameOptions::default()
        },
    )
    .unwrap();
    let labels: Vec<i64> = solution
        .segmentation
        .labels
        .iter()
        .map(|&l| l as i64)
        .collect();
    let error = multibody::eval::misclassification(&labels, &truth);
    let count = (error * truth.len() as f64).round() as usize;
    println!("Seq028_Clip01: {count} of {} mislabelled", truth.len());
    assert!(
        count <= 2 + 1,
        "Seq028_Clip01: {count} of {} mislabelled",
        truth.len()
    );
}

/// fused-lsa (the default) with n estimated on a [`tracked_scene`], 70% of the tracks partial: the
/// estimated n and the misclassification.
fn estimated(motions: usize, noise: f64, seed: u64) -> (usize, f64) {
    let (s, tracks, _) = tracked_scene(motions, noise, 0.7, seed);
    let segmentation = multi_frame::segment_tracks(&tracks, &MultiFrameOptions::default())
        .expect("fused-lsa estimates n");
    let evidence = &segmentation.evidence;
    assert!(evidence.estimated() && evidence.scores.len() >= segmentation.motions);
    let labels: Vec<i64> = segmentation.labels.iter().map(|&l| l as i64).collect();
    let error = multibody::eval::misclassification(&labels, &s.labels);
    eprintln!(
        "{motions} motions, noise {noise} px, seed {seed}: n {} error {error:.4} {:?}",
        segmentation.motions, evidence.scores
    );
    (segmentation.motions, error)
}

#[test]
fn fused_lsa_estimates_the_number_of_motions_of_incomplete_tracks() {
    let mut right = 0;
    for motions in [1, 2, 3] {
        for seed in 0..3 {
            let (n, error) = estimated(motions, 0.0, seed);
            right += usize::from(n == motions && error == 0.0);
        }
    }
    let mut noisy = 0;
    for motions in [1, 2, 3] {
        for seed in 0..3 {
            let (n, error) = estimated(motions, 0.5, seed);
            noisy += usize::from(n == motions && error <= 0.05);
        }
    }
    // Measured: 9 and 8 (at 0.5 px one 3-motion scene gets 2: its 3-motion affinity is not clean).
    eprintln!("right {right} of 9 noise-free, {noisy} of 9 at 0.5 px");
    assert_eq!(right, 9, "noise-free scenes: n and labels exact");
    assert!(noisy >= 7, "0.5 px: n right and at most 5% mislabelled");
}

/// `fused-lsa`'s segmentation of the KT3DMoSeg clip `name` of tests/fixtures/kt3dmoseg under
/// `options`, and how many of its tracks it mislabels.
fn kitti_fixture(name: &str, options: &MultiFrameOptions) -> (Segmentation, usize) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/kt3dmoseg");
    let seq = load_sequence(&dir.join(format!("{name}.json")), name, "traffic").expect("fixture");
    let segmentation = multi_frame::segment_tracks(&seq.tracks(), options).expect("fused-lsa");
    let error = multibody::eval::misclassification(&segmentation.signed_labels(), &seq.labels);
    let count = (error * seq.labels.len() as f64).round() as usize;
    (segmentation, count)
}

/// Tracks of KT3DMoSeg's `Seq059_Clip01` that `fused-lsa` with n estimated mislabelled when measured
/// (54 of 535, 10.1 %, the track seen in no frame among them; 2026-12-24, `multibody eval
/// tests/fixtures/kt3dmoseg --estimate-motions`). It was 22 before the two-view search took the parts
/// of a union (`peel::PART_SAMPLES`): its frame pairs' fits moved, n is still 3, and over the 22
/// KT3DMoSeg clips n estimated stays right on 15 (mean 5.53 -> 5.82 %, this clip the difference).
const SEQ059_MEASURED: usize = 54;

/// KT3DMoSeg `Seq059_Clip01` (tests/fixtures/kt3dmoseg): 3 motions, the third a car that enters late
/// (too few of its tracks in the first frames for an F in the first of the epipolar score's frame
/// pairs). Its tracks there count as unexplained in the score (docs/multi_frame.md, "The number of
/// motions"), so the 3-motion candidate is judged and wins; when such a candidate could not be
/// judged, n came out 2 (80 of 535 tracks wrong).
#[test]
fn n_is_estimated_on_a_kitti_clip_whose_third_body_enters_late() {
    let (segmentation, count) = kitti_fixture("Seq059_Clip01", &MultiFrameOptions::default());
    println!(
        "Seq059_Clip01, n estimated: {} motions, {count} of {} mislabelled ({:?})",
        segmentation.motions,
        segmentation.labels.len(),
        segmentation.evidence.criterion
    );
    assert_eq!(segmentation.motions, 3);
    assert!(count <= SEQ059_MEASURED + 1, "{count} mislabelled");
}

/// Tracks of KT3DMoSeg's `Seq071_Clip01` that `fused-lsa` with n given mislabelled when measured (8 of
/// 596, 1.34 %; 2026-12-24, options.seed 0). Before its step 4 (merge-and-split moves,
/// docs/multi_frame.md) 137 (22.99 %).
const SEQ071_MEASURED: usize = 8;

/// KT3DMoSeg `Seq071_Clip01` (tests/fixtures/kt3dmoseg), n = 4 given: step 3's spectral clustering
/// cuts a 237-track body in two and leaves two cars (32 and 45 tracks) under one label; step 4 splits
/// the merged pair and joins the halves, as the epipolar score and the motions' distinctness say.
#[test]
fn a_body_cut_in_two_beside_two_merged_is_put_right_on_a_kitti_clip() {
    let options = MultiFrameOptions {
        motions: Some(4),
        ..MultiFrameOptions::default()
    };
    let (segmentation, count) = kitti_fixture("Seq071_Clip01", &options);
    println!(
        "Seq071_Clip01, n given: {count} of {} mislabelled",
        segmentation.labels.len()
    );
    assert!(count <= SEQ071_MEASURED + 1, "{count} mislabelled");
}
