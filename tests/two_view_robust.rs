//! The two-view solver on scenes its v1 assumptions did not cover: bodies interleaved across the whole
//! image, wrong matches (re-paired real image points), and fewer points than the closed form needs.
//! On fixed seeds every bound sits just above the value measured today (2026-12-23, c691dc9, release
//! build; each test prints what it measures): [`NOISE`] percentage points over a mean or a single
//! scene's error, about one point of a scene, for floating-point differences between machines, not
//! for regressions. Misclassification counts wrong matches as a class (a wrong match must get -1).

use multibody::eval::{misclassification, truth_classes};
use multibody::geometry::projective_distance;
use multibody::synth::{Contaminated, Layout, OutlierKind, Scene, SceneSpec};
use multibody::two_view::Start;
use multibody::two_view::{solve, Init, TwoViewInput, TwoViewOptions, TwoViewSolution};

/// The margin over a measured misclassification, percentage points: one or two points of a scene
/// of 200-500 points, 1.5-3 points over the 5 x 200-300 points of a 5-seed mean.
const NOISE: f64 = 0.3;

fn input(x1: &[nalgebra::Vector2<f64>], x2: &[nalgebra::Vector2<f64>]) -> TwoViewInput {
    TwoViewInput {
        x1: x1.to_vec(),
        x2: x2.to_vec(),
    }
}

fn error(sol: &TwoViewSolution, data: &Contaminated) -> f64 {
    100.0 * misclassification(&sol.signed_labels(), &truth_classes(&data.truth()))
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

/// The misclassification (%) of `seeds` interleaved scenes of `motions` bodies at 0.5 px with a
/// fraction `wrong` of wrong matches, n given.
fn interleaved_errors(motions: usize, wrong: f64, seeds: u64) -> Vec<f64> {
    (0..seeds)
        .map(|seed| {
            let data = Contaminated::generate(
                &interleaved(motions, 0.5, seed),
                wrong,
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
            error(&sol, &data)
        })
        .collect()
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

/// Interleaved bodies at 0.5 px, 5 seeds. Measured 2026-12-23 (c691dc9): 0.20 % (n = 2) and 1.87 %
/// (n = 3) mean (2026-12-16 over 20 seeds: 0.57 and 6.87 %; the bounds were 3 and 15 %).
#[test]
fn interleaved_noisy_scenes_are_segmented() {
    for (motions, measured) in [(2, 0.20), (3, 1.87)] {
        let bound = measured + NOISE;
        let total: f64 = interleaved_errors(motions, 0.0, 5).iter().sum();
        let mean = total / 5.0;
        println!("n={motions}: {mean:.2} % mean misclassified");
        assert!(mean <= bound, "n={motions}: {mean:.2} % > {bound:.2} %");
    }
}

/// Three interleaved bodies at 0.5 px, n given, over 20 seeds: the bound is 6 %. When the
/// search finds fewer motions than asked, its widest motion is searched for two finer ones, one more
/// start (`sampling::split_widest`). Measured 2026-12-17: 4.00 % mean (7.18 % without that start, a
/// union of two bodies found first on 4 of the 20 seeds); 2026-12-23 (c691dc9): 3.88 % (the bound
/// was the 6 %); 2026-12-24, with the parts of a union (`peel::PART_SAMPLES`): 2.53 %;
/// 2026-12-25, with the regrouping (`two_view::regroup`): 1.58 %, held to that + NOISE.
#[test]
fn three_interleaved_bodies_at_half_a_pixel_are_segmented() {
    let errors = interleaved_errors(3, 0.0, 20);
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    println!("{mean:.2} % mean misclassified: {errors:.2?}");
    let bound = 1.58 + NOISE;
    assert!(mean <= bound, "{mean:.2} % > {bound:.2} %: {errors:.1?}");
}

/// Interleaved bodies among 40 % wrong matches at 0.5 px, n given, 10 seeds (issue 32's targets: 3 %
/// for n = 2, 8 % for n = 3). The first best hypothesis there is often one F for two bodies at a
/// coarse scale; the search then samples its consensus for one body's F (`peel::PART_SAMPLES`).
/// Measured 2026-12-24: 1.92 and 8.08 % (7.78 and 25.09 % before the parts); 2026-12-25, with the
/// regrouping of the returned fit's noisiest motion (`two_view::regroup`):
/// [`INTERLEAVED_AMONG_WRONG_MEASURED`].
#[test]
fn interleaved_bodies_among_wrong_matches_are_segmented() {
    for (motions, measured) in INTERLEAVED_AMONG_WRONG_MEASURED {
        let errors = interleaved_errors(motions, 0.4, 10);
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        println!("n={motions}: {mean:.2} % mean misclassified: {errors:.2?}");
        let bound = measured + NOISE;
        assert!(
            mean <= bound,
            "n={motions}: {mean:.2} % > {bound:.2} %: {errors:.1?}"
        );
    }
}

/// What [`interleaved_bodies_among_wrong_matches_are_segmented`] measured: (n, mean %).
const INTERLEAVED_AMONG_WRONG_MEASURED: [(usize, f64); 2] = [(2, 1.59), (3, 5.79)];

/// 40 % wrong matches by default options, 5 seeds: measured 2026-12-23 (c691dc9) 1.08 / 1.62 / 2.12 %
/// mean (n = 1, 2, 3; the bounds were 3 and 5 %, n = 3 untested; 2026-12-16 over 20 seeds 1.20 /
/// 1.89 / 4.97 %), at least 94.0 / 96.3 / 93.5 % of the wrong matches flagged on every seed (63 of 67,
/// 129 of 134, 187 of 200), and n estimated right on 5 of 5 seeds for each n.
#[test]
fn wrong_matches_get_minus_one_by_default() {
    for (motions, measured) in [(1, 1.08), (2, 1.62), (3, 2.12)] {
        let bound = measured + NOISE;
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
            // 92 %: one point below the lowest share measured on 67 wrong matches (63 = 94.0 %).
            assert!(
                flagged * 100 >= truth * 92,
                "n={motions} seed={seed}: {flagged} flagged of {truth}"
            );
            total += error(&given, &data);
            let estimated = solve(&input(&data.x1, &data.x2), &TwoViewOptions::default()).unwrap();
            right_n += usize::from(estimated.motions == motions);
        }
        let mean = total / 5.0;
        println!("n={motions}: {mean:.2} % mean misclassified, n right on {right_n} of 5");
        assert!(mean <= bound, "n={motions}: {mean:.2} % > {bound:.2} %");
        assert_eq!(right_n, 5, "n={motions}: n right on {right_n} of 5");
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
/// search (`sampling::LO_SAMPLES`). Measured 2026-12-23 (c691dc9): 2.50 / 1.25 / 1.00 % of 400 points
/// (the bound was 10 %).
#[test]
fn one_motion_among_three_times_as_many_wrong_matches_is_found() {
    for (seed, measured) in [(3, 2.50), (5, 1.25), (8, 1.00)] {
        let e = one_motion_error(0.75, seed);
        println!("seed {seed}: {e:.2} % misclassified");
        assert!(
            e <= measured + NOISE,
            "seed {seed}: {e:.2} % misclassified > {measured} + {NOISE}"
        );
    }
}

/// One motion among four times as many wrong matches: the starts are compared each at its own noise
/// level, so a closed form that explains a few points very tightly does not beat a sampling start
/// that explains the motion (measured: 1.8-3.0 % on these seeds, 20-22 % when compared at the
/// smallest noise level of the starts; 2026-12-23, c691dc9: 1.40 / 1.80 / 1.00 / 2.00 % of 500
/// points, the bound was 8 %).
#[test]
fn a_tight_closed_form_does_not_beat_the_motion_among_80_percent_wrong_matches() {
    for (seed, measured) in [(0, 1.40), (3, 1.80), (24, 1.00), (45, 2.00)] {
        let e = one_motion_error(0.8, seed);
        println!("seed {seed}: {e:.2} % misclassified");
        assert!(
            e <= measured + NOISE,
            "seed {seed}: {e:.2} % misclassified > {measured} + {NOISE}"
        );
    }
}

/// Clean data lose almost nothing to the rejection: each motion's threshold is wide there. Measured
/// 2026-12-23 (c691dc9): no point flagged on any seed (the bound was 2), thresholds 5.00-6.35 px at
/// 1 px noise (the bound was 3 px): at most one point flagged, thresholds above 4.9 px.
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
        let t = sol.inlier_thresholds_px.as_ref().unwrap();
        println!("seed {seed}: {flagged} flagged, thresholds {t:?} px");
        assert!(flagged <= 1, "seed {seed}: {flagged} of 200 flagged");
        assert!(t.iter().all(|&t| t > 4.9), "seed {seed}: thresholds {t:?}");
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
