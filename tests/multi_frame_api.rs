//! The `multi-frame` JSON contract: parsing, validation errors with paths, and the response shape.

use multibody::api::multi_frame::{run, MultiFrameRequest, MultiFrameResponse};
use multibody::api::{ApiError, ErrorCode, Limits};
use multibody::deadline::Deadline;
use multibody::synth::{MultiFrameScene, MultiFrameSpec};
use serde_json::{json, Value};

fn request(motions: usize, seed: u64) -> (Value, Vec<usize>) {
    let s = MultiFrameScene::generate(&MultiFrameSpec {
        motions,
        points_per_motion: 30,
        frames: 6,
        seed,
        ..MultiFrameSpec::default()
    });
    let frames: Vec<Vec<[f64; 2]>> = s
        .frames
        .iter()
        .map(|f| f.iter().map(|p| [p.x, p.y]).collect())
        .collect();
    (json!({ "frames": frames, "motions": motions }), s.labels)
}

fn call(body: &Value) -> Result<MultiFrameResponse, ApiError> {
    run(
        body.to_string().as_bytes(),
        &Limits::default(),
        Deadline::none(),
    )
}

fn error_at(body: &Value) -> (ErrorCode, Option<String>) {
    let e = call(body).expect_err("must be rejected");
    (e.code, e.path)
}

#[test]
fn solves_a_valid_request_with_details_and_depths() {
    let (mut body, labels) = request(2, 1);
    body["options"] = json!({ "return_depths": true });
    let r = call(&body).expect("valid request");
    assert_eq!(r.motions, 2);
    assert_eq!(
        r.labels,
        labels.iter().map(|&l| l as i64).collect::<Vec<_>>()
    );
    assert_eq!(r.method, multibody::multi_frame::Method::SeginitLsa);
    assert_eq!(r.motions_detail.len(), 2);
    for d in &r.motions_detail {
        assert_eq!(d.cameras.len(), 6);
        assert_eq!(d.fundamental_matrices.len(), 5);
        assert!(d.rank4_residual < 1e-9);
    }
    let depths = r.depths.clone().expect("asked for depths");
    assert_eq!((depths.len(), depths[0].len()), (6, 60));
    assert!(!r.model_selection.estimated);
    let text = serde_json::to_value(&r).unwrap();
    assert!(text.get("motions_detail").is_some() && text.get("timings_ms").is_some());
}

#[test]
fn every_method_name_is_accepted_and_depths_are_omitted_by_default() {
    for method in [
        "gpca",
        "lsa",
        "depthinit-gpca",
        "depthinit-lsa",
        "seginit-gpca",
        "seginit-lsa",
    ] {
        let (mut body, _) = request(2, 2);
        body["method"] = json!(method);
        let r = call(&body).unwrap_or_else(|e| panic!("{method}: {e}"));
        assert_eq!(serde_json::to_value(r.method).unwrap(), json!(method));
        assert!(serde_json::to_value(&r).unwrap().get("depths").is_none());
    }
}

#[test]
fn bad_input_is_rejected_with_a_path() {
    let (body, _) = request(2, 3);
    let mut one_frame = body.clone();
    one_frame["frames"] = json!([body["frames"][0]]);
    assert_eq!(
        error_at(&one_frame),
        (ErrorCode::InvalidInput, Some("frames".into()))
    );

    let mut ragged = body.clone();
    ragged["frames"][3].as_array_mut().unwrap().pop();
    assert_eq!(
        error_at(&ragged),
        (ErrorCode::InvalidInput, Some("frames[3]".into()))
    );

    let mut wrong_shape = body.clone();
    wrong_shape["frames"][3][17] = json!([1.0]);
    assert_eq!(error_at(&wrong_shape).0, ErrorCode::InvalidInput);
    assert!(error_at(&wrong_shape)
        .1
        .unwrap()
        .starts_with("frames[3][17]"));

    let mut method = body.clone();
    method["method"] = json!("ssc");
    assert_eq!(
        error_at(&method),
        (ErrorCode::InvalidInput, Some("method".into()))
    );

    for n in [0, 6] {
        let mut motions = body.clone();
        motions["motions"] = json!(n);
        assert_eq!(
            error_at(&motions),
            (ErrorCode::InvalidInput, Some("motions".into()))
        );
    }

    let mut unknown = body.clone();
    unknown["colour"] = json!("red");
    assert_eq!(error_at(&unknown).0, ErrorCode::InvalidInput);

    assert_eq!(
        run(b"{\"frames\": [", &Limits::default(), Deadline::none())
            .unwrap_err()
            .code,
        ErrorCode::MalformedJson
    );
}

#[test]
fn non_finite_coordinates_are_rejected_with_their_path() {
    let (body, _) = request(2, 4);
    let mut req: MultiFrameRequest = serde_json::from_value(body).unwrap();
    req.frames[2][5][1] = f64::NAN;
    let e = req.validate(&Limits::default()).unwrap_err();
    assert_eq!(
        (e.code, e.path.as_deref()),
        (ErrorCode::InvalidInput, Some("frames[2][5][1]"))
    );
}

#[test]
fn too_few_points_for_the_motions_is_its_own_error() {
    let (body, _) = request(2, 5);
    let frames: Vec<Value> = body["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| json!(f.as_array().unwrap()[..12]))
        .collect();
    let small = json!({ "frames": frames, "motions": 3 });
    let e = call(&small).unwrap_err();
    assert_eq!(e.code, ErrorCode::TooFewPoints);
    assert!(e.message.contains("15"), "{}", e.message);
}

#[test]
fn limits_are_enforced() {
    let (body, _) = request(2, 6);
    let limits = Limits {
        max_points: 50,
        ..Limits::default()
    };
    let e = run(body.to_string().as_bytes(), &limits, Deadline::none()).unwrap_err();
    assert_eq!(e.code, ErrorCode::PayloadTooLarge);
    let many = json!({ "frames": [vec![[0.0, 0.0]; 5001], vec![[0.0, 0.0]; 5001]] });
    assert_eq!(error_at(&many).0, ErrorCode::PayloadTooLarge);
    let limits = Limits {
        max_motions: 1,
        ..Limits::default()
    };
    let e = run(body.to_string().as_bytes(), &limits, Deadline::none()).unwrap_err();
    assert_eq!(
        (e.code, e.path.as_deref()),
        (ErrorCode::InvalidInput, Some("motions"))
    );
}

#[test]
fn an_expired_deadline_is_reported() {
    let (body, _) = request(2, 7);
    let past = Deadline::after(std::time::Duration::ZERO);
    let e = run(body.to_string().as_bytes(), &Limits::default(), past).unwrap_err();
    assert_eq!(e.code, ErrorCode::DeadlineExceeded);
}

#[test]
fn the_same_request_gives_the_same_labels_and_matrices() {
    let (body, _) = request(3, 8);
    let (a, b) = (call(&body).unwrap(), call(&body).unwrap());
    assert_eq!((a.labels, a.motions_detail), (b.labels, b.motions_detail));
}
