//! Calibrated mode: essential matrices on the essential manifold, consistent with the returned F.

use multibody::api::{self, ErrorCode, Limits};
use multibody::deadline::Deadline;
use multibody::geometry::projective_distance;
use multibody::synth::{Scene, SceneSpec};
use multibody::two_view::{solve, TwoViewInput, TwoViewOptions};
use serde_json::json;

fn solve_calibrated(s: &Scene, n: usize) -> multibody::two_view::TwoViewSolution {
    let options = TwoViewOptions {
        motions: Some(n),
        intrinsics: Some((s.intrinsics, s.intrinsics)),
        ..TwoViewOptions::default()
    };
    solve(
        &TwoViewInput {
            x1: s.x1.clone(),
            x2: s.x2.clone(),
        },
        &options,
    )
    .unwrap()
}

#[test]
fn noise_free_essentials_are_exact_and_consistent() {
    // 100 points per motion, and 2 x 2 200 (above 4 000: the motions found on a sample, the
    // essentials refined on every point).
    for (n, per_motion) in [(1, 100), (2, 100), (3, 100), (2, 2200)] {
        let s = Scene::generate(&SceneSpec {
            motions: n,
            points_per_motion: per_motion,
            seed: 40 + n as u64,
            ..SceneSpec::default()
        });
        let sol = solve_calibrated(&s, n);
        assert_eq!(sol.labels, s.labels, "n={n}");
        let es = sol.essentials.as_ref().unwrap();
        let k = s.intrinsics;
        let k_inv = k.try_inverse().unwrap();
        for (i, (e, truth)) in es.iter().zip(s.essentials()).enumerate() {
            assert!(
                projective_distance(e, &truth) < 1e-8,
                "n={n} motion {i}: E off by {}",
                projective_distance(e, &truth)
            );
            // F = K^-T E K^-1, and E has two equal singular values and a zero one.
            assert!(
                projective_distance(&sol.fundamentals[i], &(k_inv.transpose() * e * k_inv)) < 1e-12
            );
            let sv = e.singular_values();
            let mut sv: Vec<f64> = sv.iter().copied().collect();
            sv.sort_by(f64::total_cmp);
            assert!(
                sv[0] < 1e-12 && (sv[2] - sv[1]).abs() < 1e-12,
                "n={n}: {sv:?}"
            );
        }
    }
}

#[test]
fn noisy_essentials_stay_on_the_manifold_and_near_the_truth() {
    let s = Scene::generate(&SceneSpec {
        motions: 2,
        points_per_motion: 100,
        noise_px: 0.5,
        seed: 7,
        ..SceneSpec::default()
    });
    let sol = solve_calibrated(&s, 2);
    for (i, e) in sol.essentials.as_ref().unwrap().iter().enumerate() {
        let mut sv: Vec<f64> = e.singular_values().iter().copied().collect();
        sv.sort_by(f64::total_cmp);
        assert!(sv[0] < 1e-12 && (sv[2] - sv[1]).abs() < 1e-12);
        let err = (0..2)
            .map(|t| s.f_error_px(t, &sol.fundamentals[i]))
            .fold(f64::INFINITY, f64::min);
        assert!(err < 0.5, "motion {i}: F error {err} px at 0.5 px noise");
    }
}

#[test]
fn intrinsics_are_validated_and_returned_over_the_api() {
    let s = Scene::generate(&SceneSpec {
        motions: 2,
        points_per_motion: 60,
        seed: 3,
        ..SceneSpec::default()
    });
    let k = [[500.0, 0.0, 320.0], [0.0, 500.0, 240.0], [0.0, 0.0, 1.0]];
    let pts = |v: &[nalgebra::Vector2<f64>]| v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    let body = |k2: serde_json::Value| {
        json!({"x1": pts(&s.x1), "x2": pts(&s.x2), "motions": 2, "intrinsics": {"K1": k, "K2": k2}})
            .to_string()
    };
    let run = |b: String| api::two_view::run(b.as_bytes(), &Limits::default(), Deadline::none());
    let ok = run(body(json!(k))).unwrap();
    assert_eq!(ok.essential_matrices.as_ref().map(Vec::len), Some(2));
    for (bad, path) in [
        (
            json!([[500.0, 0.0, 320.0], [1.0, 500.0, 240.0], [0.0, 0.0, 1.0]]),
            "intrinsics.K2",
        ),
        (
            json!([[-500.0, 0.0, 320.0], [0.0, 500.0, 240.0], [0.0, 0.0, 1.0]]),
            "intrinsics.K2",
        ),
        (
            json!([[500.0, 0.0, 320.0], [0.0, 500.0, 240.0], [0.0, 0.0, 0.0]]),
            "intrinsics.K2",
        ),
        (
            json!([[500.0, 0.0], [0.0, 500.0, 240.0], [0.0, 0.0, 1.0]]),
            "intrinsics.K2[0]",
        ),
    ] {
        let e = run(body(bad.clone())).unwrap_err();
        assert_eq!(
            (e.code, e.path.as_deref()),
            (ErrorCode::InvalidInput, Some(path)),
            "{bad}"
        );
    }
}
