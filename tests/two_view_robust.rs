//! The two-view solver on scenes its v1 assumptions did not cover: bodies interleaved across the whole
//! image, wrong matches (re-paired real image points), and fewer points than the closed form needs.
//! Bounds are generous margins over what was measured (BENCHMARKS.md, "Two-view on real matches"),
//! on fixed seeds; misclassification counts wrong matches as a class (a wrong match must get -1).

use multibody::eval::{misclassification, OUTLIER};
use multibody::geometry::projective_distance;
use multibody::synth::{Contaminated, Layout, OutlierKind, Scene, SceneSpec};
use multibody::two_view::Start;
use multibody::two_view::{solve, Init, TwoViewInput, TwoViewOptions, TwoViewSolution};

fn input(x1: &[nalgebra::Vector2<f64>], x2: &[nalgebra::Vector2<f64>]) -> TwoViewInput {
    TwoViewInput {
        x1: x1.to_vec(),
        x2: x2.to_vec(),
    }
}

fn labels(sol: &TwoViewSolution) -> Vec<i64> {
    sol.labels
        .iter()
        .zip(&sol.outliers)
        .map(|(&l, &o)| if o { -1 } else { l as i64 })
        .collect()
}

fn error(sol: &TwoViewSolution, data: &Contaminated) -> f64 {
    let truth: Vec<usize> = data
        .truth()
        .iter()
        .map(|&l| if l < 0 { OUTLIER } else { l as usize })
        .collect();
    100.0 * misclassification(&labels(sol), &truth)
}

fn interleaved(motions: usize, noise_px: f64, seed: u64) -> SceneSpec {
    SceneSpec {
        motions,
        points_per_motion: 100,
        noise_px,
        seed,
        layout: Layout::Interleaved,
        ..SceneSpec::default()
    }
}

#[test]
fn interleaved_noise_free_scenes_are_solved_exactly() {
    for motions in [2, 3] {
        for seed in 0..3 {
            let s = Scene::generate(&interleaved(motions, 0.0, seed));
            let sol = solve(
                &input(&s.x1, &s.x2),
                &TwoViewOptions {
                    motions: Some(motions),
                    ..TwoViewOptions::default()
                },
            )
            .unwrap();
            assert!(sol.outliers.iter().all(|o| !o), "n={motions} seed={seed}");
            assert_eq!(sol.labels, s.labels, "n={motions} seed={seed}");
            for (f, t) in sol.fundamentals.iter().zip(&s.fundamentals) {
                assert!(projective_distance(f, t) < 1e-8, "n={motions} seed={seed}");
            }
            // And with n estimated (the clean rank deficiency of L_n).
            let est = solve(&input(&s.x1, &s.x2), &TwoViewOptions::default()).unwrap();
            assert_eq!(est.motions, motions, "n={motions} seed={seed}");
            assert_eq!(est.labels, s.labels, "n={motions} seed={seed}");
        }
    }
}

/// Measured 2026-12-16 over 20 seeds: 0.57 % (n = 2) and 6.87 % (n = 3) mean at 0.5 px.
#[test]
fn interleaved_noisy_scenes_are_segmented() {
    for (motions, bound) in [(2, 3.0), (3, 15.0)] {
        let mut total = 0.0;
        for seed in 0..5 {
            let data = Contaminated::generate(
                &interleaved(motions, 0.5, seed),
                0.0,
                OutlierKind::Repaired,
            );
            let sol = solve(
                &input(&data.x1, &data.x2),
                &TwoViewOptions {
                    motions: Some(motions),
                    ..TwoViewOptions::default()
                },
            )
            .unwrap();
            total += error(&sol, &data);
        }
        let mean = total / 5.0;
        assert!(mean <= bound, "n={motions}: {mean:.2} % > {bound} %");
    }
}

/// Three interleaved bodies at 0.5 px, n given, over 20 seeds: the bound is 6 %. When the
/// search finds fewer motions than asked, its widest motion is searched for two finer ones, one more
/// start (`sampling::split_widest`). Measured 2026-12-17: 4.00 % mean (7.18 % without that start, a
/// union of two bodies found first on 4 of the 20 seeds).
#[test]
fn three_interleaved_bodies_at_half_a_pixel_are_segmented() {
    let mut errors = Vec::new();
    for seed in 0..20 {
        let data = Contaminated::generate(&interleaved(3, 0.5, seed), 0.0, OutlierKind::Repaired);
        let sol = solve(
            &input(&data.x1, &data.x2),
            &TwoViewOptions {
                motions: Some(3),
                ..TwoViewOptions::default()
            },
        )
        .unwrap();
        errors.push(error(&sol, &data));
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    assert!(mean <= 6.0, "{mean:.2} % > 6 %: {errors:.1?}");
}

/// 40 % wrong matches by default options: measured 1.20 / 1.89 / 4.97 % mean (n = 1, 2, 3, 20 seeds).
#[test]
fn wrong_matches_get_minus_one_by_default() {
    for (motions, bound) in [(1, 3.0), (2, 5.0)] {
        let mut total = 0.0;
        let mut right_n = 0;
        for seed in 0..5 {
            let spec = SceneSpec {
                motions,
                points_per_motion: 100,
                noise_px: 0.5,
                seed,
                ..SceneSpec::default()
            };
            let data = Contaminated::generate(&spec, 0.4, OutlierKind::Repaired);
            let given = solve(
                &input(&data.x1, &data.x2),
                &TwoViewOptions {
                    motions: Some(motions),
                    ..TwoViewOptions::default()
                },
            )
            .unwrap();
            let flagged = given.outliers.iter().filter(|o| **o).count();
            let truth = data.outlier.iter().filter(|o| **o).count();
            assert!(
                flagged * 10 >= truth * 8,
                "n={motions} seed={seed}: {flagged} flagged of {truth}"
            );
            total += error(&given, &data);
            let estimated = solve(&input(&data.x1, &data.x2), &TwoViewOptions::default()).unwrap();
            right_n += usize::from(estimated.motions == motions);
        }
        let mean = total / 5.0;
        assert!(mean <= bound, "n={motions}: {mean:.2} % > {bound} %");
        assert!(right_n >= 4, "n={motions}: n right on {right_n} of 5");
        // Off, every point gets a motion.
        let spec = SceneSpec {
            motions,
            noise_px: 0.5,
            ..SceneSpec::default()
        };
        let data = Contaminated::generate(&spec, 0.4, OutlierKind::Repaired);
        let off = solve(
            &input(&data.x1, &data.x2),
            &TwoViewOptions {
                motions: Some(motions),
                reject_outliers: false,
                ..TwoViewOptions::default()
            },
        )
        .unwrap();
        assert!(off.outliers.iter().all(|o| !o));
        assert!(off.inlier_thresholds_px.is_none());
    }
}

/// The misclassification (%) of one motion of 100 points at 0.5 px among `fraction` wrong matches,
/// n = 1 given.
fn one_motion_error(fraction: f64, seed: u64) -> f64 {
    let spec = SceneSpec {
        motions: 1,
        points_per_motion: 100,
        noise_px: 0.5,
        seed,
        ..SceneSpec::default()
    };
    let data = Contaminated::generate(&spec, fraction, OutlierKind::Repaired);
    let sol = solve(
        &input(&data.x1, &data.x2),
        &TwoViewOptions {
            motions: Some(1),
            ..TwoViewOptions::default()
        },
    )
    .unwrap();
    error(&sol, &data)
}

/// One motion among three times as many wrong matches: seeds on which the search missed the motion
/// (about 25 % misclassified, every inlier lost) before the inner local optimisation of a one-motion
/// search (`sampling::LO_SAMPLES`).
#[test]
fn one_motion_among_three_times_as_many_wrong_matches_is_found() {
    for seed in [3, 5, 8] {
        let e = one_motion_error(0.75, seed);
        assert!(e < 10.0, "seed {seed}: {e:.2} % misclassified");
    }
}

/// One motion among four times as many wrong matches: the starts are compared each at its own noise
/// level, so a closed form that explains a few points very tightly does not beat a sampling start
/// that explains the motion (measured: 1.8-3.0 % on these seeds, 20-22 % when compared at the
/// smallest noise level of the starts).
#[test]
fn a_tight_closed_form_does_not_beat_the_motion_among_80_percent_wrong_matches() {
    for seed in [0, 3, 24, 45] {
        let e = one_motion_error(0.8, seed);
        assert!(e <= 8.0, "seed {seed}: {e:.2} % misclassified");
    }
}

/// Clean data lose almost nothing to the rejection: each motion's threshold is wide there.
#[test]
fn clean_noisy_scenes_keep_their_points() {
    for seed in 0..3 {
        let s = Scene::generate(&SceneSpec {
            motions: 2,
            noise_px: 1.0,
            seed,
            ..SceneSpec::default()
        });
        let sol = solve(
            &input(&s.x1, &s.x2),
            &TwoViewOptions {
                motions: Some(2),
                ..TwoViewOptions::default()
            },
        )
        .unwrap();
        let flagged = sol.outliers.iter().filter(|o| **o).count();
        assert!(flagged <= 2, "seed {seed}: {flagged} of 200 flagged");
        let t = sol.inlier_thresholds_px.as_ref().unwrap();
        assert!(t.iter().all(|&t| t > 3.0), "seed {seed}: thresholds {t:?}");
    }
}

/// n given needs 8 points per motion: 3 motions of 30 points (90 < 99, the closed form's need) are
/// solved by the sampling start alone, and the response says so.
#[test]
fn too_few_points_for_the_closed_form_use_the_sampling_start() {
    let s = Scene::generate(&SceneSpec {
        motions: 3,
        points_per_motion: 30,
        noise_px: 0.0,
        seed: 2,
        ..SceneSpec::default()
    });
    let sol = solve(
        &input(&s.x1, &s.x2),
        &TwoViewOptions {
            motions: Some(3),
            ..TwoViewOptions::default()
        },
    )
    .unwrap();
    assert_eq!(sol.start, Start::Sampling);
    assert_eq!(sol.labels, s.labels);
    for (f, t) in sol.fundamentals.iter().zip(&s.fundamentals) {
        assert!(projective_distance(f, t) < 1e-8);
    }
    // The closed form alone still needs its 99.
    let e = solve(
        &input(&s.x1, &s.x2),
        &TwoViewOptions {
            motions: Some(3),
            init: Init::Algebraic,
            ..TwoViewOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("99"), "{e}");
}
