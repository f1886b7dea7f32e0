//! The two-view JSON contract: every bad input gets the right typed error, never a panic.

use multibody::api::{self, two_view::TwoViewRequest, ApiError, ErrorCode, Limits};
use multibody::deadline::Deadline;
use multibody::synth::{Contaminated, Layout, OutlierKind, Scene, SceneSpec};
use serde_json::{json, Value};

fn run(body: &str) -> Result<api::two_view::TwoViewResponse, ApiError> {
    api::two_view::run(body.as_bytes(), &Limits::default(), Deadline::none())
}

fn err(body: &str) -> ApiError {
    run(body).expect_err("expected an error")
}

fn request(motions: usize, per: usize) -> Value {
    let s = Scene::generate(&SceneSpec {
        motions,
        points_per_motion: per,
        seed: 1,
        ..SceneSpec::default()
    });
    json!({
        "x1": s.x1.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
        "x2": s.x2.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
    })
}

#[test]
fn a_valid_request_is_solved_with_canonical_output() {
    let body = request(2, 60).to_string();
    let response = run(&body).unwrap();
    assert_eq!(response.motions, 2);
    assert_eq!(response.labels[0], 0);
    assert_eq!(response.labels.len(), 120);
    for f in &response.fundamental_matrices {
        let norm: f64 = f.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-12);
        let largest =
            f.iter()
                .flatten()
                .copied()
                .fold(0.0f64, |a, v| if v.abs() > a.abs() { v } else { a });
        assert!(largest > 0.0);
    }
    assert_eq!(response.multibody.matrix.len(), 6);
    assert!(response.model_selection.estimated);
    // Same input, same output (all but the timing).
    let mut again = run(&body).unwrap();
    again.timings_ms = response.timings_ms.clone();
    assert_eq!(again, response);
}

#[test]
fn malformed_json_is_malformed_json() {
    for body in [
        "",
        "{",
        "{\"x1\": [[1, 2]],",
        "[1, 2] trailing",
        "{\"x1\": NaN}",
    ] {
        assert_eq!(err(body).code, ErrorCode::MalformedJson, "{body:?}");
    }
}

#[test]
fn wrong_shapes_name_the_field() {
    let cases = [
        (
            json!({"x1": [[1, 2], [3, 4, 5]], "x2": [[1, 2], [3, 4]]}),
            "x1[1]",
        ),
        (
            json!({"x1": [[1, 2], [3, "4"]], "x2": [[1, 2], [3, 4]]}),
            "x1[1][1]",
        ),
        (
            json!({"x1": [[1, 2]], "x2": [[1, 2]], "motions": -1}),
            "motions",
        ),
        (
            json!({"x1": [[1, 2]], "x2": [[1, 2]], "colour": 3}),
            "colour",
        ),
        (
            json!({"x1": [[1, 2]], "x2": [[1, 2]], "options": {"transfer": "magic"}}),
            "options.transfer",
        ),
        (json!({"x1": [[1, 2]]}), "."),
    ];
    for (body, path) in cases {
        let e = err(&body.to_string());
        assert_eq!(e.code, ErrorCode::InvalidInput, "{body}");
        assert_eq!(e.path.as_deref().unwrap_or("."), path, "{body}: {e:?}");
    }
}

#[test]
fn lengths_empty_and_motion_counts_are_checked() {
    let mut body = request(2, 60);
    body["x2"].as_array_mut().unwrap().pop();
    let e = err(&body.to_string());
    assert_eq!(
        (e.code, e.path.as_deref()),
        (ErrorCode::InvalidInput, Some("x2"))
    );
    assert!(
        e.message.contains("120") && e.message.contains("119"),
        "{}",
        e.message
    );

    let e = err(&json!({"x1": [], "x2": []}).to_string());
    assert_eq!(
        (e.code, e.path.as_deref()),
        (ErrorCode::InvalidInput, Some("x1"))
    );

    for motions in [0, 6, 1000] {
        let mut body = request(2, 60);
        body["motions"] = json!(motions);
        let e = err(&body.to_string());
        assert_eq!(
            (e.code, e.path.as_deref()),
            (ErrorCode::InvalidInput, Some("motions")),
            "{motions}"
        );
    }
    let mut body = request(2, 60);
    body["options"] = json!({"max_motions": 0});
    assert_eq!(
        err(&body.to_string()).path.as_deref(),
        Some("options.max_motions")
    );
}

#[test]
fn too_few_points_says_how_many_are_needed() {
    // 3 motions need 8 points each for the sampling start: 24; 21 given.
    let mut body = request(3, 7);
    body["motions"] = json!(3);
    let e = err(&body.to_string());
    assert_eq!(e.code, ErrorCode::TooFewPoints);
    assert!(
        e.message.contains("24") && e.message.contains("21"),
        "{}",
        e.message
    );
    // The closed form alone needs M_n^2 - 1: 99 for 3 motions; 60 given.
    let mut body = request(3, 20);
    body["motions"] = json!(3);
    body["options"] = json!({"init": "algebraic"});
    let e = err(&body.to_string());
    assert_eq!(e.code, ErrorCode::TooFewPoints);
    assert!(
        e.message.contains("99") && e.message.contains("60"),
        "{}",
        e.message
    );
    // Estimating with an explicit maximum of 4 needs 32.
    let mut body = request(2, 10);
    body["options"] = json!({"max_motions": 4});
    let e = err(&body.to_string());
    assert_eq!(e.code, ErrorCode::TooFewPoints);
    assert!(e.message.contains("32"), "{}", e.message);
    // Fewer than 8 points cannot hold even one motion.
    let e =
        err(&json!({"x1": [[0, 0], [1, 5], [2, 3]], "x2": [[0, 0], [1, 5], [2, 3]]}).to_string());
    assert_eq!(e.code, ErrorCode::TooFewPoints);
    assert!(e.message.contains('8'), "{}", e.message);
}

#[test]
fn non_finite_coordinates_name_the_coordinate() {
    // JSON cannot carry NaN, but library callers can: validation catches it with its path.
    let mut req: TwoViewRequest = serde_json::from_value(request(2, 60)).unwrap();
    req.x2[17][0] = f64::NAN;
    let e = req.validate(&Limits::default()).unwrap_err();
    assert_eq!(
        (e.code, e.path.as_deref()),
        (ErrorCode::InvalidInput, Some("x2[17][0]"))
    );
    req.x2[17][0] = 1.0;
    req.x1[3][1] = f64::INFINITY;
    assert_eq!(
        req.validate(&Limits::default())
            .unwrap_err()
            .path
            .as_deref(),
        Some("x1[3][1]")
    );
    // Numbers too large for f64 are out of range, at their path.
    let e = err(r#"{"x1": [[1e400, 0]], "x2": [[0, 0]]}"#);
    assert_eq!(
        (e.code, e.path.as_deref()),
        (ErrorCode::InvalidInput, Some("x1[0][0]"))
    );
}

#[test]
fn identical_and_collinear_points_are_degenerate() {
    let same: Vec<[f64; 2]> = vec![[5.0, 5.0]; 40];
    let spread: Vec<[f64; 2]> = (0..40)
        .map(|i| [(i * 7 % 13) as f64, (i * 5 % 11) as f64])
        .collect();
    let line: Vec<[f64; 2]> = (0..40).map(|i| [i as f64, 2.0 * i as f64 + 3.0]).collect();
    for (x1, x2) in [(&same, &spread), (&spread, &line), (&line, &line)] {
        let body = json!({"x1": x1, "x2": x2}).to_string();
        assert_eq!(err(&body).code, ErrorCode::DegenerateInput, "{body}");
    }
}

#[test]
fn too_many_points_are_refused_by_the_limit() {
    let limits = Limits {
        max_points: 100,
        ..Limits::default()
    };
    let body = request(2, 60).to_string();
    let e = api::two_view::run(body.as_bytes(), &limits, Deadline::none()).unwrap_err();
    assert_eq!(e.code, ErrorCode::PayloadTooLarge);
}

#[test]
fn a_passed_deadline_is_deadline_exceeded() {
    let body = request(2, 60).to_string();
    let passed = Deadline::after(std::time::Duration::ZERO);
    let e = api::two_view::run(body.as_bytes(), &Limits::default(), passed).unwrap_err();
    assert_eq!(e.code, ErrorCode::DeadlineExceeded);
}

#[test]
fn solver_options_are_range_checked() {
    let cases = [
        (json!({"smoothing": -1.0}), "options.smoothing"),
        (json!({"max_hypotheses": 0}), "options.max_hypotheses"),
        (json!({"max_hypotheses": 10001}), "options.max_hypotheses"),
        (
            json!({"outlier_threshold_px": 0.0}),
            "options.outlier_threshold_px",
        ),
        (
            json!({"outlier_threshold_px": -2.0}),
            "options.outlier_threshold_px",
        ),
        (
            json!({"outlier_threshold_px": 1e-7}),
            "options.outlier_threshold_px",
        ),
        (
            json!({"outlier_threshold_px": 1e7}),
            "options.outlier_threshold_px",
        ),
        (json!({"init": "magic"}), "options.init"),
        (json!({"refine": "yes"}), "options.refine"),
    ];
    for (options, path) in cases {
        let mut body = request(2, 60);
        body["options"] = options.clone();
        let e = err(&body.to_string());
        assert_eq!(
            (e.code, e.path.as_deref()),
            (ErrorCode::InvalidInput, Some(path)),
            "{options}"
        );
    }
    // Every documented option together is accepted.
    let mut body = request(2, 60);
    body["options"] = json!({"max_motions": 2, "transfer": "factorization", "seed": 3, "refine": true, "init": "sampling",
                             "max_hypotheses": 32, "smoothing": 0.5, "outlier_threshold_px": 4.0});
    let response = run(&body.to_string()).unwrap();
    assert_eq!(response.motions, 2);
    assert!(response.refinement.is_some());
}

/// Two bodies that only translate, interleaved, among 40 % wrong matches at 0.5 px (seed 0): the
/// general model answers one F for both beside a motion of 2 points; the default, `auto`, answers
/// the translational fit (one skew F per body, `start: translation`) with no weak motion.
#[test]
fn auto_gives_a_weak_general_answer_to_the_translational_fit_the_data_favour() {
    let spec = SceneSpec {
        motions: 2,
        points_per_motion: 100,
        layout: Layout::Interleaved,
        translating: true,
        noise_px: 0.5,
        seed: 0,
        ..SceneSpec::default()
    };
    let data = Contaminated::generate(&spec, 0.4, OutlierKind::Repaired);
    let body = |model: &str| {
        let mut b = json!({
            "x1": data.x1.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
            "x2": data.x2.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
            "motions": 2,
        });
        if !model.is_empty() {
            b["options"] = json!({ "motion_model": model });
        }
        b.to_string()
    };
    let general = serde_json::to_value(run(&body("general")).unwrap()).unwrap();
    assert_eq!(general["start"], "sampling");
    assert_eq!(general["model_selection"]["weak_motions"], json!([1]));
    for answer in [run(&body("")).unwrap(), run(&body("auto")).unwrap()] {
        let answer = serde_json::to_value(answer).unwrap();
        assert_eq!(answer["start"], "translation");
        assert_eq!(answer["model_selection"]["weak_motions"], json!([]));
        for f in answer["fundamental_matrices"].as_array().unwrap() {
            for r in 0..3 {
                for c in 0..3 {
                    let (a, b) = (f[r][c].as_f64().unwrap(), f[c][r].as_f64().unwrap());
                    assert!((a + b).abs() < 1e-12, "{f}");
                }
            }
        }
        // Each body's matches under one motion: at most a few of them elsewhere.
        let labels: Vec<i64> = serde_json::from_value(answer["labels"].clone()).unwrap();
        let truth = data.truth();
        for body in 0..2 {
            let mut counts = [0usize; 3];
            for (l, t) in labels.iter().zip(&truth) {
                if *t == body {
                    counts[(*l + 1) as usize] += 1;
                }
            }
            let most = counts[1].max(counts[2]);
            assert!(
                most >= 90,
                "body {body}: {counts:?} (wrong, motion 0, motion 1)"
            );
        }
    }
}

#[test]
fn the_translation_model_needs_motions_and_no_intrinsics() {
    let s = Scene::generate(&SceneSpec {
        motions: 2,
        points_per_motion: 40,
        seed: 2,
        translating: true,
        ..SceneSpec::default()
    });
    let body = json!({
        "x1": s.x1.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
        "x2": s.x2.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
        "options": {"motion_model": "translation"},
    });
    // Each change to `body` and the field its 422 names.
    let k = json!([[500.0, 0.0, 320.0], [0.0, 500.0, 240.0], [0.0, 0.0, 1.0]]);
    let cases = [
        (json!({}), "motions"),
        (
            json!({"motions": 2, "intrinsics": {"K1": k, "K2": k}}),
            "intrinsics",
        ),
        (
            json!({"motions": 2, "options": {"motion_model": "rotation"}}),
            "options.motion_model",
        ),
    ];
    for (change, path) in cases {
        let mut case = body.clone();
        for (key, value) in change.as_object().unwrap() {
            case[key] = value.clone();
        }
        let e = err(&case.to_string());
        assert_eq!(
            (e.code, e.path.as_deref()),
            (ErrorCode::InvalidInput, Some(path)),
            "{change}"
        );
    }
    // Correspondences that do not move tell nothing of the epipoles.
    let mut still = body.clone();
    still["motions"] = json!(2);
    still["x2"] = still["x1"].clone();
    assert_eq!(err(&still.to_string()).code, ErrorCode::DegenerateInput);
    // With n given: one skew F per motion, every label right (exact data).
    let mut given = body.clone();
    given["motions"] = json!(2);
    let response = run(&given.to_string()).unwrap();
    assert_eq!(response.motions, 2);
    assert!(response.labels.iter().all(|&l| l >= 0));
    for f in &response.fundamental_matrices {
        for (r, row) in f.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                assert!((v + f[c][r]).abs() < 1e-12, "{f:?}");
            }
        }
    }
    let found: Vec<i64> = response.labels.clone();
    let truth: Vec<i64> = s.labels.iter().map(|&l| l as i64).collect();
    assert_eq!(
        multibody::eval::misclassification(&found, &multibody::eval::truth_classes(&truth)),
        0.0
    );
}
