//! Hostile but well-formed two-view inputs: the solver answers or refuses with a typed error, never
//! panics, and never returns non-finite numbers. Each input's outcome (an answer, or a refusal with
//! one code) is asserted exactly: a refusal where an answer was given, an answer where the input is
//! refused, or another code (e.g. `internal`) fails. The outcomes are those of 2026-12-23 (c691dc9).

use multibody::api::{self, ErrorCode, Limits};
use multibody::deadline::Deadline;
use multibody::synth::{Scene, SceneSpec};
use multibody::two_view::problem::Problem;
use multibody::two_view::{sampled, TwoViewInput, TwoViewOptions};
use nalgebra::Vector2;
use serde_json::json;

fn run(
    x1: &[[f64; 2]],
    x2: &[[f64; 2]],
    options: serde_json::Value,
) -> Result<api::two_view::TwoViewResponse, api::ApiError> {
    let body = json!({"x1": x1, "x2": x2, "options": options}).to_string();
    api::two_view::run(body.as_bytes(), &Limits::default(), Deadline::none())
}

fn scene(n: usize) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
    let s = Scene::generate(&SceneSpec {
        motions: n,
        points_per_motion: 60,
        noise_px: 0.3,
        seed: 8,
        ..SceneSpec::default()
    });
    (
        s.x1.iter().map(|p| [p.x, p.y]).collect(),
        s.x2.iter().map(|p| [p.x, p.y]).collect(),
    )
}

/// What a request gets: an answer (checked finite) or a refusal with its code.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Outcome {
    Answer,
    Refused(ErrorCode),
}

/// The outcome of `result`, an answer checked with [`assert_finite`].
fn outcome(result: Result<api::two_view::TwoViewResponse, api::ApiError>) -> Outcome {
    match result {
        Ok(r) => {
            assert_finite(&r);
            Outcome::Answer
        }
        Err(e) => {
            println!("refused: {e:?}");
            Outcome::Refused(e.code)
        }
    }
}

fn assert_finite(r: &api::two_view::TwoViewResponse) {
    let json = serde_json::to_value(r).unwrap();
    fn walk(v: &serde_json::Value) {
        match v {
            serde_json::Value::Number(n) => assert!(n.as_f64().is_some_and(f64::is_finite)),
            serde_json::Value::Array(a) => a.iter().for_each(walk),
            serde_json::Value::Object(o) => o.values().for_each(walk),
            _ => {}
        }
    }
    walk(&json);
    assert!(r
        .labels
        .iter()
        .all(|&l| l >= -1 && (l as i128) < r.motions as i128));
}

#[test]
fn scaled_shifted_duplicated_and_degenerate_inputs_never_panic() {
    let (x1, x2) = scene(2);
    type Transform = Box<dyn Fn([f64; 2]) -> [f64; 2]>;
    let degenerate = Outcome::Refused(ErrorCode::DegenerateInput);
    let transforms: Vec<(&str, Transform, Outcome)> = vec![
        // The points' spread is below the identity check's tolerance: "all points are identical".
        (
            "scaled by 1e-150",
            Box::new(|p| [p[0] * 1e-150, p[1] * 1e-150]),
            degenerate,
        ),
        // Answered (today with 1 motion where the scene has 2, n estimated; not asserted).
        (
            "scaled by 1e150",
            Box::new(|p| [p[0] * 1e150, p[1] * 1e150]),
            Outcome::Answer,
        ),
        (
            "shifted by 1e12",
            Box::new(|p| [p[0] + 1e12, p[1] - 1e12]),
            Outcome::Answer,
        ),
        // "all points are collinear".
        ("on the line y = 0", Box::new(|p| [p[0], 0.0]), degenerate),
        // Answered with the scene's 2 motions today (not asserted).
        (
            "rounded to whole pixels",
            Box::new(|p| [p[0].round(), p[1].round()]),
            Outcome::Answer,
        ),
    ];
    for (name, t, expected) in &transforms {
        let a: Vec<[f64; 2]> = x1.iter().map(|p| t(*p)).collect();
        let b: Vec<[f64; 2]> = x2.iter().map(|p| t(*p)).collect();
        for options in [
            json!({}),
            json!({"init": "algebraic", "transfer": "factorization"}),
            json!({"outlier_threshold_px": 2.0}),
        ] {
            assert_eq!(
                &outcome(run(&a, &b, options.clone())),
                expected,
                "{name} {options}"
            );
        }
    }
    // Every point duplicated; half the points identical; one view constant.
    let doubled1: Vec<[f64; 2]> = x1.iter().chain(&x1).copied().collect();
    let doubled2: Vec<[f64; 2]> = x2.iter().chain(&x2).copied().collect();
    assert_finite(&run(&doubled1, &doubled2, json!({})).unwrap());
    let mut half = x1.clone();
    for p in half.iter_mut().step_by(2) {
        *p = [10.0, 10.0];
    }
    assert_eq!(outcome(run(&half, &x2, json!({}))), Outcome::Answer);
    let constant = vec![[3.0, 4.0]; x1.len()];
    assert_eq!(
        run(&constant, &x2, json!({})).unwrap_err().code,
        ErrorCode::DegenerateInput
    );
    // Above 4 000 points the motions are found on a sample of 1 000. Here all but two of 5 000
    // view-1 points coincide, and the two are outside the sample: the sample is all one point,
    // which the solver refuses ("all points are identical"). The whole problem, which has a
    // spread, is then solved and answered for itself: its three places cannot give an F.
    let sample = {
        let spread: Vec<Vector2<f64>> = (0..5000)
            .map(|j| Vector2::new(j as f64, (j * j % 7) as f64))
            .collect();
        let problem = Problem::new(&TwoViewInput {
            x1: spread.clone(),
            x2: spread,
        })
        .unwrap();
        sampled::sample_of(&problem, &TwoViewOptions::default()).unwrap()
    };
    let outside: Vec<usize> = (0..5000).filter(|j| !sample.contains(j)).take(2).collect();
    let (many1, many2): (Vec<[f64; 2]>, Vec<[f64; 2]>) = (0..5000)
        .map(|j| {
            let p = if outside.contains(&j) {
                [300.0 + j as f64 * 0.01, 200.0]
            } else {
                [10.0, 10.0]
            };
            (p, x2[j % x2.len()])
        })
        .unzip();
    let refused = run(&many1, &many2, json!({})).unwrap_err();
    assert_eq!(refused.code, ErrorCode::DegenerateInput);
    assert!(
        refused.message.contains("cannot fit"),
        "{}",
        refused.message
    );
}

#[test]
fn pure_noise_and_exactly_minimal_inputs_are_answered() {
    // Random points with no motion structure at all: answered (today with 4 motions, not asserted).
    let noise: Vec<[f64; 2]> = (0..120)
        .map(|i| [((i * 7919) % 640) as f64, ((i * 104_729) % 480) as f64])
        .collect();
    let other: Vec<[f64; 2]> = (0..120)
        .map(|i| [((i * 3571) % 640) as f64, ((i * 7_727) % 480) as f64])
        .collect();
    for options in [
        json!({}),
        json!({"init": "sampling"}),
        json!({"refine": false}),
    ] {
        assert_eq!(
            outcome(run(&noise, &other, options.clone())),
            Outcome::Answer,
            "{options}"
        );
    }
    // Exactly the minimum for 2 motions (35 points) and for 1 (8).
    let (x1, x2) = scene(2);
    for k in [35usize, 8] {
        let motions = if k == 35 { 2 } else { 1 };
        let body = json!({"x1": &x1[..k], "x2": &x2[..k], "motions": motions}).to_string();
        let r = api::two_view::run(body.as_bytes(), &Limits::default(), Deadline::none())
            .unwrap_or_else(|e| panic!("{k} points: {e:?}"));
        assert_finite(&r);
        assert_eq!(r.motions, motions, "{k} points");
    }
}
