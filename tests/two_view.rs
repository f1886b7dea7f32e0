//! The two-view pipeline end to end on noise-free synthetic scenes: exact labels, F_i, epipoles, n.

use multibody::geometry::projective_distance;
use multibody::synth::{Scene, SceneSpec};
use multibody::two_view::{
    points_needed, solve, Transfer, TwoViewInput, TwoViewOptions, TwoViewSolution,
};

fn scene(motions: usize, points_per_motion: usize, seed: u64, focal_px: f64) -> Scene {
    Scene::generate(&SceneSpec {
        motions,
        points_per_motion,
        noise_px: 0.0,
        focal_px,
        seed,
        layout: Default::default(),
        ..Default::default()
    })
}

fn input(s: &Scene) -> TwoViewInput {
    TwoViewInput {
        x1: s.x1.clone(),
        x2: s.x2.clone(),
    }
}

fn assert_exact(s: &Scene, sol: &TwoViewSolution, what: &str) {
    assert_eq!(
        sol.motions,
        s.fundamentals.len(),
        "{what}: number of motions"
    );
    // Both label sets are canonical (numbered by first appearance), so equality is equality up to
    // permutation.
    assert_eq!(sol.labels, s.labels, "{what}: labels");
    for (i, (f, truth)) in sol.fundamentals.iter().zip(&s.fundamentals).enumerate() {
        let d = projective_distance(f, truth);
        assert!(d < 1e-8, "{what}: F_{i} off by {d:e}");
        // The returned epipoles are null vectors of the true F (unit norm) to 1e-8, like F itself. (Their angle to
        // the true epipoles is amplified by 1 / sigma_2 of the pixel F, large for near-affine views.)
        let (g1, g2) = sol.epipoles[i];
        let (r1, r2) = ((truth * g1).norm(), (truth.transpose() * g2).norm());
        assert!(
            r1 < 1e-8 && r2 < 1e-8,
            "{what}: epipoles of motion {i}: {r1:e} {r2:e}"
        );
    }
    assert!(
        sol.residuals_px.iter().all(|r| *r < 1e-6),
        "{what}: residuals"
    );
}

#[test]
fn exact_recovery_with_n_given_and_estimated_by_both_transfer_routes() {
    let cases = [(1usize, 100usize), (2, 100), (3, 100), (4, 100)];
    for (n, per) in cases {
        for seed in 0..3 {
            for focal in [500.0, 900.0] {
                let s = scene(n, per, seed, focal);
                for transfer in [Transfer::Derivative, Transfer::Factorization] {
                    for motions in [Some(n), None] {
                        let options = TwoViewOptions {
                            motions,
                            transfer,
                            ..TwoViewOptions::default()
                        };
                        let what = format!(
                            "n={n} seed={seed} focal={focal} {transfer:?} given={motions:?}"
                        );
                        let sol =
                            solve(&input(&s), &options).unwrap_or_else(|e| panic!("{what}: {e}"));
                        assert_exact(&s, &sol, &what);
                        assert_eq!(sol.model_selection.estimated, motions.is_none(), "{what}");
                    }
                }
            }
        }
    }
}

#[test]
fn exact_correspondences_skip_the_robust_search_and_noisy_ones_do_not() {
    // Exact: the closed form fits cleanly, the robust search does not run (no motion of its own is
    // reported), and the answer is exact, n given or estimated (from the rank). At 0.5 px it runs and
    // finds the n-th motion.
    for (n, seed) in [(1, 0), (2, 1), (3, 2)] {
        let s = scene(n, 100, seed, 500.0);
        for motions in [Some(n), None] {
            let options = TwoViewOptions {
                motions,
                ..TwoViewOptions::default()
            };
            let what = format!("n={n} seed={seed} given={motions:?}");
            let sol = solve(&input(&s), &options).unwrap();
            assert_exact(&s, &sol, &what);
            let chosen = sol.model_selection.scores.last().unwrap();
            assert_eq!(chosen.motions, n, "{what}");
            assert_eq!(chosen.rank.map(|r| r + 1), Some(points_needed(n) + 1));
            assert!(
                sol.model_selection
                    .scores
                    .iter()
                    .all(|c| (c.log10_nfa, c.inliers) == (None, 0)),
                "{what}"
            );
        }
    }
    let noisy = Scene::generate(&SceneSpec {
        motions: 2,
        points_per_motion: 100,
        noise_px: 0.5,
        seed: 1,
        ..Default::default()
    });
    let options = TwoViewOptions {
        motions: Some(2),
        ..TwoViewOptions::default()
    };
    let sol = solve(&input(&noisy), &options).unwrap();
    let given = &sol.model_selection.scores[0];
    assert!(given.log10_nfa.is_some_and(|l| l < 0.0) && given.inliers > 0);
}

#[test]
fn exact_recovery_with_unequal_motion_sizes() {
    // 3 motions of 50, 100 and 150 points: n = 3 needs 99 points in all and enough on each motion.
    let mut s = scene(3, 150, 21, 500.0);
    let mut keep = [0usize; 3];
    let limits = [50usize, 100, 150];
    let idx: Vec<usize> = (0..s.labels.len())
        .filter(|&j| {
            keep[s.labels[j]] += 1;
            keep[s.labels[j]] <= limits[s.labels[j]]
        })
        .collect();
    s.x1 = idx.iter().map(|&j| s.x1[j]).collect();
    s.x2 = idx.iter().map(|&j| s.x2[j]).collect();
    s.labels = idx.iter().map(|&j| s.labels[j]).collect();
    let sol = solve(&input(&s), &TwoViewOptions::default()).unwrap();
    assert_exact(&s, &sol, "unequal sizes");
}

#[test]
fn same_input_gives_the_same_solution() {
    let s = scene(3, 100, 4, 500.0);
    let options = TwoViewOptions {
        transfer: Transfer::Factorization,
        ..TwoViewOptions::default()
    };
    assert_eq!(
        solve(&input(&s), &options).unwrap(),
        solve(&input(&s), &options).unwrap()
    );
}

#[test]
fn noisy_scenes_keep_most_labels_at_a_tenth_of_a_pixel() {
    // Closed form only: at 0.1 px the multibody F of 2 motions is still well determined.
    let mut errors = Vec::new();
    for seed in 0..10 {
        let s = Scene::generate(&SceneSpec {
            motions: 2,
            points_per_motion: 150,
            noise_px: 0.1,
            focal_px: 500.0,
            seed,
            layout: Default::default(),
            ..Default::default()
        });
        let sol = solve(
            &input(&s),
            &TwoViewOptions {
                motions: Some(2),
                ..TwoViewOptions::default()
            },
        )
        .unwrap();
        let wrong = sol
            .labels
            .iter()
            .zip(&s.labels)
            .filter(|(a, b)| a != b)
            .count();
        let err = wrong.min(s.labels.len() - wrong) as f64 / s.labels.len() as f64;
        errors.push(err);
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    assert!(
        mean < 0.05,
        "mean misclassification {mean} at 0.1 px: {errors:?}"
    );
}
