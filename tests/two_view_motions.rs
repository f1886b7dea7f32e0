//! The number of motions of the two-view solver when it is not given: the lowest score among the
//! candidates whose every motion is meaningful a contrario on the correspondences the other motions
//! leave. Checked on generated scenes with wrong matches (fixed seeds; measured: n right on 5 of 5
//! seeds for n = 1, 2 and 3 at 40 % re-paired matches, 0.5 px), and on the test itself: true motions
//! pass it, a near-duplicate motion fails it.

use multibody::synth::{Contaminated, OutlierKind, SceneSpec};
use multibody::two_view::contrario::Background;
use multibody::two_view::fit::{Fit, Start};
use multibody::two_view::labelling::thresholds::Thresholds;
use multibody::two_view::motions::alone;
use multibody::two_view::problem::Problem;
use multibody::two_view::{solve, CandidateScore, Criterion, TwoViewInput, TwoViewOptions};
use nalgebra::Matrix3;

fn contaminated(motions: usize, seed: u64) -> Contaminated {
    let spec = SceneSpec {
        motions,
        points_per_motion: 100,
        noise_px: 0.5,
        seed,
        ..SceneSpec::default()
    };
    Contaminated::generate(&spec, 0.4, OutlierKind::Repaired)
}

fn input(data: &Contaminated) -> TwoViewInput {
    TwoViewInput {
        x1: data.x1.clone(),
        x2: data.x2.clone(),
    }
}

#[test]
fn n_is_estimated_with_forty_percent_wrong_matches() {
    for motions in 1..=3 {
        let mut right = 0;
        for seed in 0..5 {
            let data = contaminated(motions, seed);
            let sol = solve(&input(&data), &TwoViewOptions::default()).unwrap();
            let selection = &sol.model_selection;
            assert!(selection.estimated);
            right += usize::from(sol.motions == motions);
            // The rule as reported: the chosen n is eligible and scores lowest among the eligible
            // candidates, by the reported margin.
            if selection.criterion == Criterion::Score {
                let meaningful = |s: &CandidateScore| s.log10_nfa_alone.is_some_and(|v| v < 0.0);
                let firm = |s: &CandidateScore| meaningful(s) && s.consensus_alone >= Some(16);
                let any_firm = selection.scores.iter().any(|s| s.motions > 1 && firm(s));
                let eligible: Vec<&CandidateScore> = selection
                    .scores
                    .iter()
                    .filter(|s| {
                        if s.motions == 1 {
                            !any_firm
                        } else {
                            meaningful(s)
                        }
                    })
                    .collect();
                let score = |s: &CandidateScore| s.score.unwrap();
                let chosen = eligible.iter().find(|s| s.motions == sol.motions);
                let chosen =
                    chosen.unwrap_or_else(|| panic!("n={motions} seed={seed}: {selection:?}"));
                for other in eligible.iter().filter(|s| s.motions != sol.motions) {
                    assert!(
                        score(chosen) <= score(other),
                        "n={motions} seed={seed}: {selection:?}"
                    );
                }
                let next = eligible
                    .iter()
                    .filter(|s| s.motions != sol.motions)
                    .map(|s| score(s) - score(chosen))
                    .min_by(f64::total_cmp);
                assert_eq!(selection.margin, next, "n={motions} seed={seed}");
            }
        }
        assert!(right >= 4, "n={motions}: right on {right} of 5 seeds");
    }
}

#[test]
fn n_is_estimated_at_a_bounded_cost_on_one_to_four_motions() {
    // What a user gets without `motions`: 40 % wrong matches, 0.5 px, seeds 10..15. Measured: n
    // right on 5, 5, 5 and 4 of 5 for n = 1..4, mean error 0.7, 1.0, 2.0 and 5.4 % (the miss: 4
    // bodies answered as 3, 16 %).
    for (motions, bound) in [(1, 0.02), (2, 0.02), (3, 0.03), (4, 0.06)] {
        let (mut right, mut errors) = (0, Vec::new());
        for seed in 10..15 {
            let data = contaminated(motions, seed);
            let sol = solve(&input(&data), &TwoViewOptions::default()).unwrap();
            right += usize::from(sol.motions == motions);
            let truth = multibody::eval::truth_classes(&data.truth());
            errors.push(multibody::eval::misclassification(
                &sol.signed_labels(),
                &truth,
            ));
        }
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        assert!(right >= 4, "n={motions}: right on {right} of 5");
        assert!(mean <= bound, "n={motions}: mean error {mean} ({errors:?})");
    }
}

/// A fit made of the given F's: points labelled by the nearest, none an outlier, every inlier
/// threshold 3 px (6 sigma of the scene's noise).
fn fit_of(problem: &Problem, fundamentals: Vec<Matrix3<f64>>) -> Fit {
    let d2 = problem.squared_sampson(&fundamentals, 0..problem.len());
    let labels: Vec<usize> = (0..problem.len())
        .map(|j| {
            (0..fundamentals.len())
                .min_by(|&a, &b| d2[a][j].total_cmp(&d2[b][j]))
                .unwrap()
        })
        .collect();
    let residuals_px = (0..problem.len())
        .map(|j| d2[labels[j]][j].sqrt())
        .collect();
    Fit {
        thresholds: Some(Thresholds::uniform(3.0, fundamentals.len())),
        fundamentals,
        labels,
        outliers: vec![false; problem.len()],
        refinement: None,
        residuals_px,
        sigma_px: 0.5,
        start: Start::Sampling,
    }
}

#[test]
fn true_motions_are_meaningful_alone_and_a_near_duplicate_is_not() {
    let data = contaminated(2, 3);
    let problem = Problem::new(&input(&data)).unwrap();
    let background = Background::new(&problem, problem.len());
    let f = &data.scene.fundamentals;
    let truth = fit_of(&problem, vec![f[0], f[1]]);
    let alone_truth = alone(&problem, &truth, &background);
    assert!(alone_truth.is_firm(), "{alone_truth:?}");
    // The first motion and a copy of it perturbed by 1e-6 (relative): the copy explains no point
    // that the first leaves.
    let scale = f[0].norm();
    let twin = f[0] + Matrix3::from_element(1e-6 * scale);
    let mut duplicate = fit_of(&problem, vec![f[0], f[1], twin]);
    // Half of the first motion's points go to the copy, so that both own plenty of inliers.
    let mut alternate = false;
    for label in duplicate.labels.iter_mut().filter(|l| **l != 1) {
        *label = if alternate { 2 } else { 0 };
        alternate = !alternate;
    }
    let alone_duplicate = alone(&problem, &duplicate, &background);
    assert!(!alone_duplicate.is_meaningful(), "{alone_duplicate:?}");
}

#[test]
fn a_rank_gap_counts_only_above_rounding_level() {
    use multibody::two_view::motions::rank;
    use nalgebra::DVector;
    // Exact data: one singular value at rounding level below well-resolved ones: rank M - 1.
    let exact = DVector::from_vec(vec![1e-14, 1e-6, 1e-3, 0.5, 1.0]);
    assert_eq!(rank(&exact), 4);
    // Noisy data whose smallest singular values are all rounding error (the smallest exactly 0, as
    // on Hopkins155 `cars6` at n = 4): their ratios are no gap, so the null space is not one
    // dimension (not a clean fit).
    let unresolved = DVector::from_vec(vec![0.0, 5e-16, 2e-15, 1e-14, 0.5, 1.0]);
    assert_eq!(rank(&unresolved), 2);
    // No gap at all: full rank.
    let noisy = DVector::from_vec(vec![0.2, 0.3, 0.5, 1.0]);
    assert_eq!(rank(&noisy), 4);
}
