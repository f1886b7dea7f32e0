//! The hard real two-view scenes of issue 32, made synthetic: two bodies that move alike beside a
//! third (one F explains the pair within a few pixels), and a small body among many wrong matches,
//! at 1 px with half the matches wrong, n given. Today's solver still merges the pair, or loses the
//! small body, on some seeds, and then answers a motion of (nearly) no points: the bounds below sit
//! just above what it measures (2026-12-24, release build; each test prints it), so that a change
//! that finds more of these bodies shows here, and every such answer must say which motion is weak
//! (`model_selection.weak_motions`). Misclassification counts wrong matches as a class. Re-measured
//! with the parts of a union (`peel::PART_SAMPLES`, 2026-12-24): two bounds fell (3 -> 2 weak answers
//! at 3 degrees; 8.95 -> 8.76 % and 3 -> 2 weak with the small body beside two), one rose (4 degrees:
//! 13.42 -> 12.94 % but 3 -> 4 weak answers); over 20 seeds and solver seeds 0-2 the scenes' means
//! fell (BENCHMARKS.md, "Two-view hard scenes"). Re-measured with the regrouping of the returned
//! fit's noisiest motion (`two_view::regroup`, 2026-12-25): alike 9.85 / 12.94 / 7.69 -> 8.96 / 9.75 /
//! 7.06 % (4 -> 3 weak answers at 4 degrees), the small bodies unchanged, the translating bodies
//! 5.87 -> 5.69 and 23.41 -> 22.75 %.

use multibody::api::two_view::TwoViewResponse;
use multibody::eval::{misclassification, truth_classes};
use multibody::synth::{Contaminated, Layout, OutlierKind, SceneSpec};
use multibody::two_view::solution::MIN_MOTION_POINTS;
use multibody::two_view::{
    solve, MotionModel, Start, TwoViewInput, TwoViewOptions, TwoViewSolution,
};

/// The margin over a measured mean misclassification, percentage points (a point or two of the
/// 10 x 480-600 points of a 10-seed mean), for floating-point differences between machines.
const NOISE: f64 = 0.3;

/// Seeds per scene.
const SEEDS: u64 = 10;

/// A scene of bodies of `sizes` matches (before half of all matches are made wrong), bodies 0 and 1
/// turning apart by `alike` degrees (0: independent), 1 px noise.
fn scene(sizes: &[usize], alike: f64, seed: u64) -> Contaminated {
    let spec = SceneSpec {
        motions: sizes.len(),
        body_points: sizes.to_vec(),
        alike_deg: alike,
        noise_px: 1.0,
        seed,
        ..SceneSpec::default()
    };
    Contaminated::generate(&spec, 0.5, OutlierKind::Repaired)
}

/// A scene of `motions` bodies of 100 matches that only translate, each spanning the whole image,
/// among 40 % wrong matches, 1 px noise (`benches/hard_scenes.sh`'s translating scenes).
fn translating(motions: usize, seed: u64) -> Contaminated {
    let spec = SceneSpec {
        motions,
        points_per_motion: 100,
        layout: Layout::Interleaved,
        translating: true,
        noise_px: 1.0,
        seed,
        ..SceneSpec::default()
    };
    Contaminated::generate(&spec, 0.4, OutlierKind::Repaired)
}

/// Each motion's own inliers in a solution.
fn own_counts(sol: &TwoViewSolution) -> Vec<usize> {
    let labels = sol.signed_labels();
    (0..sol.motions as i64)
        .map(|k| labels.iter().filter(|&&l| l == k).count())
        .collect()
}

/// What [`measure`] counts over the seeds of a scene.
struct Measured {
    /// Mean misclassification, %.
    mean: f64,
    /// Answers with a motion of fewer than 8 points.
    weak: usize,
    /// Answers of the translational fit ([`Start::Translation`]).
    translational: usize,
}

/// Solve every seed's scene (`data`) with n given and `model`; check that the response names
/// exactly the motions of fewer than 8 points.
fn measure(motions: usize, data: impl Fn(u64) -> Contaminated, model: MotionModel) -> Measured {
    let (mut total, mut weak, mut translational) = (0.0, 0, 0);
    for seed in 0..SEEDS {
        let data = data(seed);
        let sol = solve(
            &TwoViewInput {
                x1: data.x1.clone(),
                x2: data.x2.clone(),
            },
            &TwoViewOptions {
                motions: Some(motions),
                motion_model: model,
                ..TwoViewOptions::default()
            },
        )
        .unwrap();
        let e = 100.0 * misclassification(&sol.signed_labels(), &truth_classes(&data.truth()));
        let counts = own_counts(&sol);
        let expected: Vec<usize> = (0..sol.motions)
            .filter(|&k| counts[k] < MIN_MOTION_POINTS)
            .collect();
        let response = TwoViewResponse::from_solution(&sol, 0.0);
        assert_eq!(
            response.model_selection.weak_motions, expected,
            "seed {seed}: motion sizes {counts:?}"
        );
        eprintln!("{motions} motions, {model:?}: seed {seed} {e:.2} %, motions {counts:?}");
        total += e;
        weak += usize::from(!expected.is_empty());
        translational += usize::from(sol.start == Start::Translation);
    }
    Measured {
        mean: total / SEEDS as f64,
        weak,
        translational,
    }
}

/// Bodies of 60 and 60 matches that move alike (the second turns 3, 4 or 6 degrees more; the
/// first's F explains its points within a median 2.3 px at 3 degrees) beside one of 120.
#[test]
fn bodies_that_move_alike_beside_a_third() {
    for (alike, measured, weak_measured) in [(3.0, 8.96, 2), (4.0, 9.75, 3), (6.0, 7.06, 1)] {
        let m = measure(
            3,
            |seed| scene(&[60, 60, 120], alike, seed),
            MotionModel::Auto,
        );
        let (mean, weak) = (m.mean, m.weak);
        eprintln!("alike {alike}: mean {mean:.2} %, {weak} answers with a weak motion");
        assert!(mean <= measured + NOISE, "alike {alike}: {mean:.2} %");
        assert!(weak <= weak_measured, "alike {alike}: {weak} weak answers");
        // The bodies rotate: their weak answers must not be given to the translational fit.
        assert_eq!(m.translational, 0, "alike {alike}");
    }
}

/// A body of 30 matches (5 % of all) beside two of 150, and beside one of 285.
#[test]
fn a_small_body_among_wrong_matches() {
    for (sizes, measured, weak_measured) in
        [(&[150, 150, 30][..], 8.76, 2), (&[285, 30][..], 3.60, 2)]
    {
        let m = measure(
            sizes.len(),
            |seed| scene(sizes, 0.0, seed),
            MotionModel::Auto,
        );
        let (mean, weak) = (m.mean, m.weak);
        eprintln!("sizes {sizes:?}: mean {mean:.2} %, {weak} answers with a weak motion");
        assert!(mean <= measured + NOISE, "{sizes:?}: {mean:.2} %");
        assert!(weak <= weak_measured, "{sizes:?}: {weak} weak answers");
    }
}

/// Bodies that only translate, interleaved across the image: the general model answers one F for
/// two of them beside a weak motion, and the default (`auto`) gives those answers to the
/// translational fit where it explains the points better. Measured 2026-12-24: two bodies 26.20 %
/// (7 weak answers) with the general model, 5.87 % (none; 7 answers translational) by default;
/// three bodies 25.55 % (1 weak) and 23.41 % (none; 1 translational): the general model's other
/// answers there merge two bodies without a weak motion, which the default keeps.
#[test]
fn bodies_that_only_translate_interleaved() {
    for (motions, measured, weak_measured) in [(2, 5.69, 0), (3, 22.75, 0)] {
        let general = measure(
            motions,
            |seed| translating(motions, seed),
            MotionModel::General,
        );
        let auto = measure(
            motions,
            |seed| translating(motions, seed),
            MotionModel::Auto,
        );
        eprintln!(
            "{motions} translating bodies: general {:.2} % ({} weak), auto {:.2} % ({} weak, {} translational)",
            general.mean, general.weak, auto.mean, auto.weak, auto.translational
        );
        assert!(
            general.weak > 0,
            "{motions} motions: no weak general answer to replace"
        );
        assert!(auto.mean < general.mean, "{motions} motions");
        assert!(
            auto.mean <= measured + NOISE,
            "{motions} motions: {:.2} %",
            auto.mean
        );
        assert!(
            auto.weak <= weak_measured,
            "{motions} motions: {} weak",
            auto.weak
        );
    }
}
