//! Hopkins155 regression test on the fixture subset (tests/fixtures/hopkins155), and one Hopkins12
//! sequence for the default method (tests/fixtures/hopkins12): every method's
//! misclassification on every sequence must not exceed the error measured today (release build,
//! `multibody eval tests/fixtures/hopkins155 --method M`; the test prints what it measures) by more
//! than MARGIN_POINTS points of that sequence. The margin (one point, 0.18-1.30 % of these
//! sequences; it was one percentage point, up to 5 points) absorbs floating-point differences
//! between machines; it is not a tolerance for regressions of the method. A change that moves a
//! number re-measures it here and says why in its commit.

use multibody::api::multi_frame::MethodDto;
use multibody::eval::{load_dir, misclassification, Sequence};
use multibody::multi_frame::{segment, Method, MultiFrameInput, MultiFrameOptions};
use std::path::Path;

const MARGIN_POINTS: usize = 1;

/// Tracks of Hopkins12's `oc2R3RCRT_g13` the default method mislabelled when measured, at most, over
/// the answers of solver seeds 0-4 that were not led by a wrong alternation (7 of 391).
const HOPKINS12_MEASURED: usize = 7;

/// More tracks of `oc2R3RCRT_g13` wrong than this is an answer led by the wrong alternation (it has
/// 48 wrong; the others 3-8).
const HOPKINS12_LED: usize = 20;

/// Of the answers of solver seeds 0-4 on `oc2R3RCRT_g13`, the most that may be led by the wrong
/// alternation (measured: 1, seed 0).
const HOPKINS12_LED_SEEDS: usize = 1;

/// Measured errors in percent, columns in METHODS order; last checked 2026-12-24 (fused-lsa,
/// the last column: two_cranes 3.19 -> 2.13 when step 3 also weighs the two-view evidence's depths).
///
/// depthinit-gpca and seginit-gpca (columns 3 and 5): 78b9c78 (2026-12-14, "return the last round at
/// max_iterations (as designed)") made the alternation return its last round when it does not settle,
/// instead of the round with the smallest total rank-4 residual, and rewrote these columns to the
/// worse numbers (1R2TCR_g12 0.91 -> 21.00 and 4.57 -> 20.55, 1R2TCR 21.94 -> 39.03, cars10
/// seginit-gpca 12.46 -> 43.77). DESIGN.md §4 says "repeat 3-4 until labels stop changing (or max
/// iterations)", not which round is returned. Measured on all 155 sequences (`multibody eval
/// ../shared/data/hopkins155 --method M`): the last round costs depthinit-gpca 7.20 -> 7.68 % and
/// seginit-gpca 6.77 -> 7.83 %, while for the LSA variants it is the better choice (best round:
/// depthinit-lsa 2.39 -> 2.61 %). The GPCA variants keep the best round again (issue 31), which gives
/// back the numbers before 78b9c78 on every sequence; Hopkins12 moves depthinit-gpca 16.36 -> 18.04 %
/// and seginit-gpca 17.19 -> 13.09.
const MEASURED: [(&str, [f64; 8]); 10] = [
    (
        "1R2TCR",
        [16.19, 0.54, 21.94, 11.33, 20.50, 0.00, 0.18, 0.00],
    ),
    (
        "1R2TCR_g12",
        [0.91, 0.00, 0.91, 0.00, 4.57, 0.00, 0.00, 0.00],
    ),
    ("arm", [1.30, 0.00, 5.19, 0.00, 3.90, 0.00, 11.69, 0.00]),
    (
        "articulated",
        [22.00, 0.67, 0.67, 0.00, 1.33, 0.67, 0.00, 0.00],
    ),
    (
        "cars10",
        [12.79, 6.73, 11.11, 15.49, 12.46, 4.38, 7.07, 0.34],
    ),
    (
        "cars10_g12",
        [0.00, 0.00, 0.00, 4.21, 0.00, 0.00, 0.00, 0.00],
    ),
    (
        "cars2_06",
        [8.94, 4.88, 7.32, 2.44, 11.38, 0.81, 0.00, 0.00],
    ),
    ("head", [3.03, 8.08, 3.03, 6.06, 12.12, 3.03, 13.13, 3.03]),
    (
        "three-cars",
        [9.25, 14.45, 47.40, 5.78, 35.26, 0.00, 0.00, 0.00],
    ),
    (
        "two_cranes",
        [11.70, 13.83, 24.47, 6.38, 21.28, 15.96, 4.26, 2.13],
    ),
];

const METHODS: [Method; 8] = Method::COMPARED;

#[test]
fn fixture_errors_stay_within_the_measured_bounds() {
    let sequences =
        load_dir(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/hopkins155"))
            .expect("fixtures");
    assert_eq!(sequences.len(), MEASURED.len());
    let mut failures = Vec::new();
    for seq in &sequences {
        let (_, bounds) = MEASURED
            .iter()
            .find(|(name, _)| *name == seq.name)
            .expect("sequence has a bound");
        for (method, bound) in METHODS.iter().zip(bounds) {
            let (error, count) = error_of(seq, *method);
            let points = seq.labels.len();
            let measured = (bound * points as f64 / 100.0).round() as usize;
            let name = MethodDto::from(*method).name();
            println!("{} {name}: {error:.2} % ({count} of {points})", seq.name);
            if count > measured + MARGIN_POINTS {
                failures.push(format!(
                    "{} {name}: {error:.2} % ({count} of {points}) > {bound:.2} % ({measured}) + \
                     {MARGIN_POINTS} point",
                    seq.name,
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Misclassification (%) of `method` on `seq` with n given, and the number of points it is.
fn error_of(seq: &Sequence, method: Method) -> (f64, usize) {
    error_with_seed(seq, method, MultiFrameOptions::default().seed)
}

/// [`error_of`] with the solver's seed `seed`.
fn error_with_seed(seq: &Sequence, method: Method, seed: u64) -> (f64, usize) {
    let input = MultiFrameInput {
        frames: seq.frames.clone(),
    };
    let options = MultiFrameOptions {
        motions: Some(seq.motions),
        method,
        seed,
        ..MultiFrameOptions::default()
    };
    let labels: Vec<i64> = segment(&input, &options)
        .expect("solve")
        .labels
        .iter()
        .map(|&l| l as i64)
        .collect();
    let error = 100.0 * misclassification(&labels, &seq.labels);
    (
        error,
        (error * labels.len() as f64 / 100.0).round() as usize,
    )
}

/// Hopkins12's `oc2R3RCRT_g13` (tests/fixtures/hopkins12): the sequence on which the perspective
/// alternation of `fused-lsa`'s step 2 can settle in a wrong segmentation (48 of 391 tracks wrong),
/// whose depths then steer the LSA factor of the fused affinity its way. Which answer comes out is
/// a coin toss with the solver's seed: over seeds 0-9 the method before the frame pairs' warm starts
/// gave the led answer on seeds 3, 4 and 8, and with them only on seed 0 (`multibody eval
/// tests/fixtures/hopkins12 --seed S`). So over seeds 0-4 at most [`HOPKINS12_LED_SEEDS`] answer may
/// be led ([`HOPKINS12_LED`]), and each other one is within [`MARGIN_POINTS`] of the
/// [`HOPKINS12_MEASURED`] tracks measured (the method before would fail it: two led answers).
#[test]
fn the_default_method_is_rarely_led_by_a_wrong_alternation() {
    let seq = load_dir(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/hopkins12"))
        .expect("fixture")
        .remove(0);
    let counts: Vec<usize> = (0..5)
        .map(|seed| error_with_seed(&seq, Method::FusedLsa, seed).1)
        .collect();
    println!(
        "{} fused-lsa, tracks wrong over seeds 0-4: {counts:?} of {}",
        seq.name,
        seq.labels.len()
    );
    let led = counts.iter().filter(|&&c| c > HOPKINS12_LED).count();
    assert!(led <= HOPKINS12_LED_SEEDS, "{led} answers led: {counts:?}");
    assert!(
        counts
            .iter()
            .all(|&c| c > HOPKINS12_LED || c <= HOPKINS12_MEASURED + MARGIN_POINTS),
        "{counts:?} tracks wrong"
    );
}

#[test]
fn fixture_categories_and_labels_load() {
    let sequences =
        load_dir(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/hopkins155"))
            .expect("fixtures");
    for category in ["checkerboard", "traffic", "articulated"] {
        for motions in [2, 3] {
            assert!(
                sequences
                    .iter()
                    .any(|s| s.category == category && s.motions == motions),
                "{category} {motions}"
            );
        }
    }
    for s in &sequences {
        assert!(s.labels.iter().all(|&l| l < s.motions));
        assert!(s.frames.iter().all(|f| f.len() == s.labels.len()));
    }
}
