//! The two-view solver on real SIFT matches with real wrong matches (`tests/fixtures/adelaide_static`,
//! one rigid motion each): the correct matches' distances have a heavier tail than a half-normal, and
//! the final outlier thresholds must not cut it off. Misclassification counts wrong matches as a
//! class (a wrong match must get -1, a correct one its motion).

use multibody::two_view::{solve, TwoViewInput, TwoViewOptions};
use nalgebra::Vector2;
use std::path::Path;

/// The points misclassified on one fixture pair, with defaults and n = 1 given.
fn misclassified(name: &str) -> usize {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/adelaide_static")
        .join(format!("{name}.json"));
    let pair: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let points = |key: &str| -> Vec<Vector2<f64>> {
        pair[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| Vector2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
            .collect()
    };
    let correct: Vec<bool> = pair["labels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_i64().unwrap() > 0)
        .collect();
    let input = TwoViewInput {
        x1: points("x1"),
        x2: points("x2"),
    };
    let options = TwoViewOptions {
        motions: Some(1),
        ..TwoViewOptions::default()
    };
    let solution = solve(&input, &options).unwrap();
    solution
        .outliers
        .iter()
        .zip(&correct)
        .filter(|(&outlier, &ok)| outlier == ok)
        .count()
}

#[test]
fn heavy_tailed_real_matches_keep_their_tail() {
    // Measured 9 + 14 + 5 = 28 of 751 (3.7 %); with the spread scale capped at the a-contrario scale
    // (the rule before) 13 + 22 + 8 = 43.
    let total: usize = ["ladysymon", "napierb", "elderhallb"]
        .iter()
        .map(|name| misclassified(name))
        .sum();
    assert!(total <= 36, "{total} of 751 misclassified");
}
