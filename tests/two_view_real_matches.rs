//! The two-view solver on real SIFT matches with real wrong matches (`tests/fixtures/adelaide_static`,
//! one rigid motion each): the correct matches' distances have a heavier tail than a half-normal, and
//! the final outlier thresholds must not cut it off. Misclassification counts wrong matches as a
//! class (a wrong match must get -1, a correct one its motion). Also seven Hopkins155 pairs with half
//! the matches re-paired: two where the search finds one union of the two motions, one where a
//! small motion is not found, one where no motion is meaningful when first searched, one that
//! only the choice by likelihood keeps apart, one whose starts must be compared on their final
//! labels, and one where wrong matches that fit an F must be told apart by their neighbourhoods.

use multibody::two_view::{solve, TwoViewInput, TwoViewOptions, TwoViewSolution};
use nalgebra::Vector2;
use std::path::Path;

/// The margin of every bound below over the count measured today (release build, the toolchain of
/// rust-version; CI runs the same on a like machine): one point, for floating-point differences
/// between machines, not for regressions. A bound is re-set (with its comment) when a change moves
/// the count, for the better or knowingly for the worse.
const NOISE_POINTS: usize = 1;

/// A fixture pair of `tests/fixtures/<dir>` solved with defaults and `motions` given, and its labels
/// (0 for a wrong match, 1..n for the motions).
fn solved(dir: &str, name: &str, motions: usize) -> (TwoViewSolution, Vec<i64>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(dir)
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
    let labels = pair["labels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_i64().unwrap())
        .collect();
    let input = TwoViewInput {
        x1: points("x1"),
        x2: points("x2"),
    };
    let options = TwoViewOptions {
        motions: Some(motions),
        ..TwoViewOptions::default()
    };
    (solve(&input, &options).unwrap(), labels)
}

/// The points misclassified on one fixture pair, with defaults and n = 1 given.
fn misclassified(name: &str) -> usize {
    let (solution, labels) = solved("adelaide_static", name, 1);
    solution
        .outliers
        .iter()
        .zip(&labels)
        .filter(|(&outlier, &label)| outlier == (label > 0))
        .count()
}

#[test]
fn heavy_tailed_real_matches_keep_their_tail() {
    // Measured 2026-12-23 (c691dc9): 3 + 11 + 3 = 17 of 751 (2.3 %); 9 + 14 + 5 = 28 before the
    // neighbourhood consensus; with the spread scale capped at the a-contrario scale (the rule before
    // that) 13 + 22 + 8 = 43. Each pair is held at its own count + NOISE_POINTS.
    let mut failures = Vec::new();
    for (name, measured) in [("ladysymon", 3), ("napierb", 11), ("elderhallb", 3)] {
        let count = misclassified(name);
        println!("{name}: {count} misclassified");
        if count > measured + NOISE_POINTS {
            failures.push(format!("{name}: {count} > {measured} + {NOISE_POINTS}"));
        }
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// The points misclassified on a re-paired Hopkins155 pair (`tests/fixtures/hopkins155_repaired`,
/// two motions), defaults with n = 2 given, and the pair's size: wrong matches are a class (label 0
/// must get the outlier flag), the motions matched to the labels by the better of the two pairings.
fn repaired_misclassified(name: &str) -> (usize, usize) {
    let (solution, truth) = solved("hopkins155_repaired", name, 2);
    let wrong = |pairing: [i64; 2]| {
        (0..truth.len())
            .filter(|&j| {
                let got = if solution.outliers[j] {
                    0
                } else {
                    pairing[solution.labels[j]]
                };
                got != truth[j]
            })
            .count()
    };
    (wrong([1, 2]).min(wrong([2, 1])), truth.len())
}

/// Holds a re-paired pair's misclassified points at most [`NOISE_POINTS`] above `measured` (the count
/// today), printing the count.
fn assert_repaired(name: &str, measured: usize) {
    let (count, total) = repaired_misclassified(name);
    let percent = 100.0 * count as f64 / total as f64;
    println!("{name}: {count} of {total} misclassified ({percent:.2} %)");
    assert!(
        count <= measured + NOISE_POINTS,
        "{name}: {count} of {total} misclassified ({percent:.2} %), measured {measured} + {NOISE_POINTS}"
    );
}

#[test]
fn a_union_of_two_motions_found_alone_is_split_at_a_finer_scale() {
    // Measured 3.78 % and 2.13 % (3.24 and 3.79 before the neighbourhood consensus, 4.86 and 6.87
    // before the truncated refinement loss); 16.76 % and 23.22 % when the union's inliers were
    // searched at the union's own scale (which finds the union again). Measured 2026-12-23
    // (c691dc9): 7 of 185 and 9 of 422.
    assert_repaired("1R2RCT_B_g12", 7);
    // 9 before the parts of a union (`peel::PART_SAMPLES`); Hopkins155 half re-paired over solver
    // seeds 0-2 went 10.38 -> 10.26 % with them.
    assert_repaired("2RT3RCT_B_g23", 16);
}

#[test]
fn a_motion_that_finds_nothing_does_not_absorb_the_wrong_matches() {
    // Measured 3.66 % (9.05 before the neighbourhood consensus, 15.95 before the search's
    // unmeaningful hypotheses joined the pool); 49.35 % when the final thresholds were not bounded
    // by the background's largest scale (the second F took 214 of the 232 wrong matches within
    // 59.7 px). Measured 2026-12-23 (c691dc9): 17 of 464.
    assert_repaired("cars6", 17);
}

#[test]
fn a_motion_too_small_to_be_meaningful_is_still_searched_for() {
    // The first search finds nothing meaningful a contrario: its best hypothesis holds most of the
    // noisier motion (36 correct matches among 84 wrong ones). Measured 8.98 % (22.75 before the
    // neighbourhood consensus, 23.95 before the starts were compared on their final labels, 14.37
    // before the truncated refinement loss); 58.68 % when the search stopped there and dropped it
    // instead of passing it to the starts' pool. Measured 2026-12-23 (c691dc9): 15 of 167.
    assert_repaired("1RT2RTCRT_B_g12", 15);
}

#[test]
fn a_choice_by_likelihood_keeps_a_precise_motion_apart_from_a_noisier_one() {
    // Measured 2.29 % (6.88 before the neighbourhood consensus, 5.50 before the 7-point cubic in
    // closed form moved the search's samples at rounding level, 9.17 before the truncated
    // refinement loss); 31.19 % without the start chosen
    // by likelihood (each hypothesis at its own noise level): the other starts split the larger,
    // noisier motion (72 correct matches, 90 % within 3 px) in two and merged the precise smaller
    // one (37) into one half. Measured 2026-12-23 (c691dc9): 5 of 218.
    assert_repaired("2R3RTCRT_g12", 5);
}

#[test]
fn starts_are_compared_on_the_labels_they_are_answered_with() {
    // Measured 6.33 % (14.48 before the neighbourhood consensus); 38.01 % when the starts were
    // compared on their refinement's half-normal
    // labels (the winner merged the two motions into one F and gave the other to 30 wrong matches).
    // Measured 2026-12-23 (c691dc9): 14 of 221.
    assert_repaired("cars10_g13", 14);
}

#[test]
fn wrong_matches_that_fit_an_f_are_disowned_by_their_neighbourhoods() {
    // The two motions' F's are close. Measured 1.16 %; 19.77 % without the neighbourhood consensus
    // in the inlier thresholds: one F took both motions (215 correct matches) and the other F 15
    // wrong matches that fit it within 1 px, though none of them has its image neighbours in common
    // across the two views. Measured 2026-12-23 (c691dc9): 5 of 430.
    assert_repaired("1R2TCRT_g23", 5);
}
