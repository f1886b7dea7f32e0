//! Refinement, robust initialisation, outliers and determinism of the two-view solver on seeded
//! synthetic scenes (ground truth from the generator).

use multibody::api::{self, Limits};
use multibody::deadline::Deadline;
use multibody::geometry::fundamental::eight_point;
use multibody::synth::{Contaminated, Scene, SceneSpec};
use multibody::two_view::problem::Problem;
use multibody::two_view::refine::{refine, RefineOptions};
use multibody::two_view::{solve, Init, TwoViewInput, TwoViewOptions, TwoViewSolution};
use nalgebra::Matrix3;

fn input(x1: &[nalgebra::Vector2<f64>], x2: &[nalgebra::Vector2<f64>]) -> TwoViewInput {
    TwoViewInput {
        x1: x1.to_vec(),
        x2: x2.to_vec(),
    }
}

/// Mean over true motions of the geometric error (px) of the best-matching estimated F.
fn f_error(estimated: &[Matrix3<f64>], scene: &Scene) -> f64 {
    let n = scene.fundamentals.len();
    (0..n)
        .map(|i| {
            estimated
                .iter()
                .map(|f| scene.f_error_px(i, f))
                .fold(f64::INFINITY, f64::min)
        })
        .sum::<f64>()
        / n as f64
}

/// Misclassification under the best label permutation (n <= 3 here: all permutations).
fn misclassification(sol: &TwoViewSolution, truth: &[usize], n: usize) -> f64 {
    let perms: Vec<Vec<usize>> = match n {
        1 => vec![vec![0]],
        2 => vec![vec![0, 1], vec![1, 0]],
        _ => vec![
            vec![0, 1, 2],
            vec![0, 2, 1],
            vec![1, 0, 2],
            vec![1, 2, 0],
            vec![2, 0, 1],
            vec![2, 1, 0],
        ],
    };
    let best = perms
        .iter()
        .map(|p| {
            sol.labels
                .iter()
                .zip(truth)
                .filter(|(l, t)| p[**l] == **t)
                .count()
        })
        .max()
        .unwrap_or(0);
    1.0 - best as f64 / truth.len() as f64
}

/// Geometric errors of the normalised 8-point and of its Sampson-optimal refinement (the n = 1 case
/// of the refinement) on each true group: what the refinement can gain when the labels are right.
fn oracle_errors(s: &Scene) -> (f64, f64) {
    let n = s.fundamentals.len();
    let (mut linear, mut optimal) = (0.0, 0.0);
    for i in 0..n {
        let idx: Vec<usize> = (0..s.labels.len()).filter(|&j| s.labels[j] == i).collect();
        let group = input(
            &idx.iter().map(|&j| s.x1[j]).collect::<Vec<_>>(),
            &idx.iter().map(|&j| s.x2[j]).collect::<Vec<_>>(),
        );
        let f = eight_point(&group.x1, &group.x2).unwrap();
        let problem = Problem::new(&group).unwrap();
        let g = refine(&problem, &[f], &RefineOptions::default(), &Deadline::none())
            .unwrap()
            .fundamentals[0];
        linear += s.f_error_px(i, &f) / n as f64;
        optimal += s.f_error_px(i, &g) / n as f64;
    }
    (linear, optimal)
}

/// Refinement from the closed-form start brings the F_i closer to the truth in at least 90% of the
/// scenes (the bar), on average, and without raising misclassification. For scale: with the
/// true labels, the Sampson-optimal F beats the normalised 8-point one in only 24/30 (n = 2) and
/// 21/30 (n = 3) of these scenes, so most of the gain is from labels the closed form gets wrong.
/// Measured 2026-12-16: 27/30 (n = 2) and 29/30 (n = 3); the test prints the counts.
#[test]
fn refinement_beats_the_closed_form_at_one_pixel() {
    for n in [2usize, 3] {
        let (mut closer, mut oracle_closer, mut miscl_closed, mut miscl_refined) = (0, 0, 0.0, 0.0);
        let (mut err_closed, mut err_refined) = (0.0, 0.0);
        let scenes = 30;
        for seed in 0..scenes {
            let s = Scene::generate(&SceneSpec {
                motions: n,
                points_per_motion: 100,
                noise_px: 1.0,
                focal_px: 500.0,
                seed: 100 + seed,
                layout: Default::default(),
                ..Default::default()
            });
            // The least-squares refinement (no outliers here; rejection would make it robust).
            let base = TwoViewOptions {
                motions: Some(n),
                init: Init::Algebraic,
                reject_outliers: false,
                ..TwoViewOptions::default()
            };
            let closed = solve(
                &input(&s.x1, &s.x2),
                &TwoViewOptions {
                    refine: false,
                    ..base.clone()
                },
            )
            .unwrap();
            let refined = solve(&input(&s.x1, &s.x2), &base).unwrap();
            let r = refined.refinement.as_ref().unwrap();
            assert!(
                r.cost_history.windows(2).all(|w| w[1] <= w[0]),
                "n={n} seed={seed}: cost increased"
            );
            let (ec, er) = (
                f_error(&closed.fundamentals, &s),
                f_error(&refined.fundamentals, &s),
            );
            closer += usize::from(er < ec);
            let (linear, optimal) = oracle_errors(&s);
            oracle_closer += usize::from(optimal < linear);
            err_closed += ec;
            err_refined += er;
            miscl_closed += misclassification(&closed, &s.labels, n);
            miscl_refined += misclassification(&refined, &s.labels, n);
        }
        eprintln!("n={n}: refined closer in {closer}/{scenes} scenes (with true labels: {oracle_closer}/{scenes}); mean error {:.4} px refined, {:.4} closed form; misclassification {:.4} / {:.4}", err_refined / 30.0, err_closed / 30.0, miscl_refined / 30.0, miscl_closed / 30.0);
        assert!(
            closer * 10 >= scenes as usize * 9,
            "n={n}: refined closer in only {closer}/{scenes}"
        );
        assert!(
            closer >= oracle_closer,
            "n={n}: refined closer in {closer}/{scenes}, with true labels {oracle_closer}"
        );
        assert!(
            err_refined < 0.95 * err_closed,
            "n={n}: mean F error {err_refined} vs closed form {err_closed}"
        );
        assert!(
            miscl_refined <= miscl_closed,
            "n={n}: misclassification {miscl_refined} > {miscl_closed}"
        );
    }
}

#[test]
fn outliers_are_labelled_and_motions_still_found() {
    let (mut tp, mut fp, mut fneg) = (0usize, 0usize, 0usize);
    for seed in 0..5 {
        let c = Contaminated::generate(
            &SceneSpec {
                motions: 2,
                points_per_motion: 100,
                noise_px: 0.5,
                focal_px: 500.0,
                seed,
                layout: Default::default(),
                ..Default::default()
            },
            0.3,
            multibody::synth::OutlierKind::Uniform,
        );
        let options = TwoViewOptions {
            motions: Some(2),
            outlier_threshold_px: Some(3.0),
            ..TwoViewOptions::default()
        };
        let sol = solve(&input(&c.x1, &c.x2), &options).unwrap();
        for (&flagged, &truth) in sol.outliers.iter().zip(&c.outlier) {
            match (flagged, truth) {
                (true, true) => tp += 1,
                (true, false) => fp += 1,
                (false, true) => fneg += 1,
                _ => {}
            }
        }
        let err = f_error(&sol.fundamentals, &c.scene);
        assert!(err < 1.0, "seed {seed}: motions not found (error {err} px)");
        // With rejection off nothing is an outlier.
        let plain = solve(
            &input(&c.x1, &c.x2),
            &TwoViewOptions {
                motions: Some(2),
                reject_outliers: false,
                ..TwoViewOptions::default()
            },
        )
        .unwrap();
        assert!(plain.outliers.iter().all(|o| !o));
    }
    let precision = tp as f64 / (tp + fp) as f64;
    let recall = tp as f64 / (tp + fneg) as f64;
    assert!(
        precision >= 0.9 && recall >= 0.9,
        "precision {precision}, recall {recall}"
    );
}

#[test]
fn sampling_init_rescues_what_the_closed_form_misses() {
    // n = 3 at 0.5 px: the closed form mislabels many points; auto keeps the better start.
    let (mut algebraic, mut auto) = (0.0, 0.0);
    for seed in 0..10 {
        let s = Scene::generate(&SceneSpec {
            motions: 3,
            points_per_motion: 100,
            noise_px: 0.5,
            focal_px: 500.0,
            seed: 200 + seed,
            layout: Default::default(),
            ..Default::default()
        });
        let run = |init| {
            solve(
                &input(&s.x1, &s.x2),
                &TwoViewOptions {
                    motions: Some(3),
                    init,
                    ..TwoViewOptions::default()
                },
            )
            .unwrap()
        };
        algebraic += misclassification(&run(Init::Algebraic), &s.labels, 3);
        auto += misclassification(&run(Init::Auto), &s.labels, 3);
    }
    assert!(auto <= algebraic, "auto {auto} vs algebraic {algebraic}");
    assert!(
        auto / 10.0 < 0.08,
        "mean misclassification with auto: {}",
        auto / 10.0
    );
}

#[test]
fn the_number_of_motions_is_estimated_at_a_quarter_pixel() {
    for n in 1..=3 {
        for seed in 0..3 {
            let s = Scene::generate(&SceneSpec {
                motions: n,
                points_per_motion: 100,
                noise_px: 0.25,
                focal_px: 500.0,
                seed: 300 + seed,
                layout: Default::default(),
                ..Default::default()
            });
            let sol = solve(&input(&s.x1, &s.x2), &TwoViewOptions::default()).unwrap();
            assert_eq!(
                sol.motions, n,
                "n={n} seed={seed}: {:?}",
                sol.model_selection
            );
        }
    }
}

#[test]
fn the_same_request_gives_byte_identical_json_but_for_timings() {
    let s = Scene::generate(&SceneSpec {
        motions: 2,
        points_per_motion: 80,
        noise_px: 0.5,
        seed: 9,
        ..SceneSpec::default()
    });
    let body = serde_json::json!({
        "x1": s.x1.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
        "x2": s.x2.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
        "options": {"outlier_threshold_px": 2.0}
    })
    .to_string();
    let run = || {
        let mut r =
            api::two_view::run(body.as_bytes(), &Limits::default(), Deadline::none()).unwrap();
        r.timings_ms.total = 0.0;
        serde_json::to_string(&r).unwrap()
    };
    assert_eq!(run(), run());
}
