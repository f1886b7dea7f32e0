//! The stored example responses on real data against their ground truth. `tests/http_openapi.rs`
//! keeps each stored response equal to what the service answers today; this holds the answers
//! themselves to the truth, so a regenerated example that got worse fails here. Bounds: the count
//! measured 2026-12-23 (c691dc9) + 1 point, for floating-point differences between machines, not for
//! regressions (re-set with the measured count when a change moves it).

use multibody::eval::misclassification;
use serde_json::Value;
use std::path::Path;

fn read(name: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

/// The points of the stored `response` mislabelled against `truth` (a -1, an outlier, counts as
/// wrong: these sequences have none), and their number.
fn mislabelled(response: &str, truth: &str) -> (usize, usize) {
    let labels: Vec<i64> = serde_json::from_value(read(response)["labels"].clone()).unwrap();
    let truth: Vec<usize> = serde_json::from_value(read(truth)["labels"].clone()).unwrap();
    assert_eq!(labels.len(), truth.len(), "{response}");
    let count = (misclassification(&labels, &truth) * truth.len() as f64).round() as usize;
    println!("{response}: {count} of {} mislabelled", truth.len());
    (count, truth.len())
}

#[test]
fn the_cars1_two_view_example_is_held_to_the_truth() {
    // Measured: 2 of 307 (0.65 %), the two matches flagged as wrong; every other point right.
    let (count, total) = mislabelled(
        "hopkins155_cars1_two_view.response.json",
        "hopkins155_cars1.truth.json",
    );
    assert!(count <= 2 + 1, "{count} of {total}");
}

#[test]
fn the_cars1_multi_frame_example_is_held_to_the_truth() {
    // Measured: 0 of 307.
    let (count, total) = mislabelled(
        "hopkins155_cars1_multi_frame.response.json",
        "hopkins155_cars1.truth.json",
    );
    assert!(count <= 1, "{count} of {total}");
}

#[test]
fn the_kitti_multi_frame_example_is_held_to_the_truth() {
    // Measured: 2 of 242 (0.83 %), as the solve in tests/multi_frame_missing.rs.
    let (count, total) = mislabelled(
        "kt3dmoseg_seq028_clip01_multi_frame.response.json",
        "kt3dmoseg_seq028_clip01.truth.json",
    );
    assert!(count <= 2 + 1, "{count} of {total}");
}
