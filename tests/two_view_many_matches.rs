//! The two-view solver on more correspondences than the search scores hypotheses on
//! (`SCORE_POINTS`, 1000, a seeded subset), than a motion's inlier mixture is fitted on (2000
//! distances, a sample of their quantiles) and than the motions are found on without a sample
//! (`SAMPLED_ABOVE`, 4000): every point is still labelled. Exact on noise-free scenes; on 40 % wrong
//! matches, bounds just above today's values (2026-12-24, each test prints what it measures)
//! against the ground truth of the generator.

use multibody::eval::{misclassification, truth_classes};
use multibody::geometry::projective_distance;
use multibody::synth::{Contaminated, OutlierKind, Scene, SceneSpec};
use multibody::two_view::hypotheses::local::SCORE_POINTS;
use multibody::two_view::sampled::SAMPLED_ABOVE;
use multibody::two_view::{solve, TwoViewInput, TwoViewOptions};

fn given(motions: usize) -> TwoViewOptions {
    TwoViewOptions {
        motions: Some(motions),
        ..TwoViewOptions::default()
    }
}

#[test]
fn noise_free_scenes_beyond_the_scoring_subset_are_solved_exactly() {
    for (motions, per_motion) in [(2, 800), (3, 500)] {
        let s = Scene::generate(&SceneSpec {
            motions,
            points_per_motion: per_motion,
            noise_px: 0.0,
            seed: 3,
            ..SceneSpec::default()
        });
        assert!(s.x1.len() > SCORE_POINTS);
        let input = TwoViewInput {
            x1: s.x1.clone(),
            x2: s.x2.clone(),
        };
        let sol = solve(&input, &given(motions)).unwrap();
        assert!(sol.outliers.iter().all(|o| !o), "n={motions}");
        assert_eq!(sol.labels, s.labels, "n={motions}");
        for (f, t) in sol.fundamentals.iter().zip(&s.fundamentals) {
            assert!(projective_distance(f, t) < 1e-8, "n={motions}");
        }
    }
}

#[test]
fn noise_free_scenes_solved_on_a_sample_are_exact_on_every_point() {
    for (motions, per_motion, given_n) in [(2, 2500, true), (3, 1400, true), (2, 2500, false)] {
        let s = Scene::generate(&SceneSpec {
            motions,
            points_per_motion: per_motion,
            noise_px: 0.0,
            seed: 4,
            ..SceneSpec::default()
        });
        assert!(s.x1.len() > SAMPLED_ABOVE);
        let input = TwoViewInput {
            x1: s.x1.clone(),
            x2: s.x2.clone(),
        };
        let options = if given_n {
            given(motions)
        } else {
            TwoViewOptions::default()
        };
        let sol = solve(&input, &options).unwrap();
        let case = format!("n={motions}, given {given_n}");
        assert_eq!(sol.motions, motions, "{case}");
        assert!(sol.outliers.iter().all(|o| !o), "{case}");
        assert_eq!(sol.labels, s.labels, "{case}");
        for (f, t) in sol.fundamentals.iter().zip(&s.fundamentals) {
            assert!(projective_distance(f, t) < 1e-8, "{case}");
        }
        assert!(sol.residuals_px.iter().all(|&d| d < 1e-6), "{case}");
    }
}

/// 5 000 correspondences (3 000 scene points of 2 motions at 0.5 px, 40 % re-paired: about 2 500
/// nearest to each motion; above `SAMPLED_ABOVE`, so the motions are found on a sample of 1000), 3
/// seeds. Measured 2026-12-24 (the motions found on a sample): 0.63 % mean misclassified (0.84, 0.48,
/// 0.56; wrong matches a class of their own; on every match, 1.42 %), at least 98.4 % of the wrong
/// matches flagged on every seed (1968 of 2000); the bounds are 0.3 points over the mean and 98 %.
#[test]
fn many_matches_with_wrong_ones_are_segmented_on_every_point() {
    let mut total = 0.0;
    for seed in 0..3 {
        let spec = SceneSpec {
            motions: 2,
            points_per_motion: 1500,
            noise_px: 0.5,
            seed,
            ..SceneSpec::default()
        };
        let data = Contaminated::generate(&spec, 0.4, OutlierKind::Repaired);
        assert!(data.x1.len() > SAMPLED_ABOVE);
        let input = TwoViewInput {
            x1: data.x1.clone(),
            x2: data.x2.clone(),
        };
        let sol = solve(&input, &given(2)).unwrap();
        assert_eq!(sol.labels.len(), data.x1.len());
        let error = 100.0 * misclassification(&sol.signed_labels(), &truth_classes(&data.truth()));
        let flagged = sol
            .outliers
            .iter()
            .zip(&data.outlier)
            .filter(|(o, t)| **o && **t)
            .count();
        let wrong = data.outlier.iter().filter(|o| **o).count();
        println!("seed {seed}: {error:.2} % misclassified, {flagged} of {wrong} wrong flagged");
        assert!(
            flagged * 1000 >= wrong * 980,
            "seed {seed}: {flagged} of {wrong}"
        );
        total += error;
    }
    let mean = total / 3.0;
    println!("{mean:.2} % mean");
    assert!(mean <= 0.63 + 0.3, "{mean:.2} %");
}
