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
    assert_eq!(r.method, multibody::api::multi_frame::MethodDto::FusedLsa);
    assert_eq!(r.motions_detail.len(), 2);
    for d in &r.motions_detail {
        assert_eq!(d.cameras.len(), 6);
        assert_eq!(d.fundamental_matrices.len(), 5);
        assert!(d.rank4_residual.expect("a factorisation") < 1e-9);
    }
    let depths = r.depths.clone().expect("asked for depths");
    assert_eq!((depths.len(), depths[0].len()), (6, 60));
    assert!(!r.model_selection.estimated);
    let text = serde_json::to_value(&r).unwrap();
    assert!(text.get("motions_detail").is_some() && text.get("timings_ms").is_some());
    assert_eq!(text["model_selection"]["criterion"], "given");
}

#[test]
fn model_selection_names_the_rule_that_chose_n() {
    // Noise-free: a candidate fits exactly and ends the search.
    let (mut body, _) = request(2, 3);
    body.as_object_mut().unwrap().remove("motions");
    let r = call(&body).expect("valid request");
    let text = serde_json::to_value(&r).unwrap();
    assert_eq!(r.motions, 2);
    assert_eq!(text["model_selection"]["estimated"], true);
    assert_eq!(text["model_selection"]["criterion"], "exact");
    assert_eq!(r.model_selection.scores.len(), 2);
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
        "siminit-lsa",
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
    req.frames[2][5].as_mut().expect("a point")[1] = f64::NAN;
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

/// `body` with `frames[f][p] = null` for each (f, p).
fn with_nulls(body: &Value, entries: &[(usize, usize)]) -> Value {
    let mut out = body.clone();
    for &(f, p) in entries {
        out["frames"][f][p] = Value::Null;
    }
    out
}

/// `body` without the tracks `dropped` (in every frame).
fn without_tracks(body: &Value, dropped: &[usize]) -> Value {
    let mut out = body.clone();
    for frame in out["frames"].as_array_mut().unwrap() {
        let kept: Vec<Value> = frame
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
            .filter(|(p, _)| !dropped.contains(p))
            .map(|(_, x)| x.clone())
            .collect();
        *frame = Value::Array(kept);
    }
    out
}

#[test]
fn tracks_seen_in_fewer_than_two_frames_are_labelled_minus_one_and_counted() {
    let (body, truth) = request(2, 9);
    // Track 7 is seen in frame 3 only (6 frames), track 11 never; track 8 in two frames, enough.
    let once: Vec<(usize, usize)> = [0, 1, 2, 4, 5].iter().map(|&f| (f, 7)).collect();
    let never: Vec<(usize, usize)> = (0..6).map(|f| (f, 11)).collect();
    let twice: Vec<(usize, usize)> = [0, 1, 2, 3].iter().map(|&f| (f, 8)).collect();
    let short = with_nulls(&body, &[once, never, twice.clone()].concat());
    let r = call(&short).expect("short tracks are left out, not refused");
    assert_eq!(r.short_tracks, 2);
    assert_eq!((r.labels[7], r.labels[11]), (-1, -1));
    // The other tracks get what the request without the two short ones gets, in their places.
    let alone = call(&without_tracks(&with_nulls(&body, &twice), &[7, 11])).expect("solves");
    let others: Vec<i64> = (0..r.labels.len())
        .filter(|&p| p != 7 && p != 11)
        .map(|p| r.labels[p])
        .collect();
    assert_eq!(others, alone.labels);
    assert_eq!(alone.short_tracks, 0);
    // Which are the truth on this noise-free scene (up to the names of the motions).
    let agree = |a: usize, b: usize| (truth[a] == truth[b]) == (r.labels[a] == r.labels[b]);
    assert!((0..truth.len())
        .filter(|&p| p != 7 && p != 11)
        .all(|p| agree(0, p)));
    // The response says so only when there are short tracks.
    let json = serde_json::to_value(&alone).unwrap();
    assert!(json.get("short_tracks").is_none());
    assert_eq!(serde_json::to_value(&r).unwrap()["short_tracks"], 2);
    // Every track short: nothing to segment, said at `frames`.
    let all: Vec<(usize, usize)> = (0..60).flat_map(|p| (1..6).map(move |f| (f, p))).collect();
    let e = call(&with_nulls(&body, &all)).unwrap_err();
    assert_eq!(
        (e.code, e.path.as_deref()),
        (ErrorCode::InvalidInput, Some("frames"))
    );
    assert!(
        e.message.contains("no trajectory is seen in 2 frames"),
        "{}",
        e.message
    );
}

#[test]
fn with_short_tracks_a_missing_entry_is_named_in_the_request_numbering() {
    let (body, _) = request(2, 9);
    // Track 4 is short (seen once); track 20 misses frame 2, which seginit-lsa cannot take.
    let entries: Vec<(usize, usize)> = (1..6).map(|f| (f, 4)).chain([(2, 20)]).collect();
    let mut missing = with_nulls(&body, &entries);
    missing["method"] = json!("seginit-lsa");
    let e = call(&missing).unwrap_err();
    assert_eq!(
        (e.code, e.path.as_deref()),
        (ErrorCode::InvalidInput, Some("frames[2][20]"))
    );
    assert!(e.message.contains("1 of the 59"), "{}", e.message);
    // Without the missing entry, the short track alone does not stop seginit-lsa.
    let mut short = with_nulls(&body, &entries[..5]);
    short["method"] = json!("seginit-lsa");
    let r = call(&short).expect("the complete tracks are solved");
    assert_eq!((r.short_tracks, r.labels[4]), (1, -1));
}

#[test]
fn methods_that_need_complete_trajectories_say_so_with_the_count() {
    let (body, _) = request(2, 10);
    let missing = with_nulls(&body, &[(0, 3), (5, 3), (2, 40), (1, 41), (4, 41)]);
    for method in [
        "gpca",
        "lsa",
        "depthinit-gpca",
        "depthinit-lsa",
        "seginit-gpca",
        "seginit-lsa",
        "siminit-lsa",
    ] {
        let mut b = missing.clone();
        b["method"] = json!(method);
        let e = call(&b).unwrap_err();
        assert_eq!(e.code, ErrorCode::InvalidInput, "{method}: {e}");
        // The path is the first null entry, frame by frame.
        assert_eq!(e.path.as_deref(), Some("frames[0][3]"), "{method}");
        assert!(e.message.contains(method), "{method}: {}", e.message);
        assert!(e.message.contains("complete trajectories"), "{}", e.message);
        assert!(e.message.contains("3 of the 60"), "{}", e.message);
    }
    // Without a method, incomplete tracks get fused-lsa (n given or estimated).
    let r = call(&missing).expect("the default for incomplete tracks takes them");
    assert_eq!(r.method, multibody::api::multi_frame::MethodDto::FusedLsa);
    let mut b = missing.clone();
    b.as_object_mut().unwrap().remove("motions");
    let r = call(&b).expect("n estimated");
    assert_eq!(r.method, multibody::api::multi_frame::MethodDto::FusedLsa);
}

#[test]
fn fused_lsa_solves_tracks_with_missing_entries_by_default() {
    let (body, labels) = request(2, 12);
    // Tracks 0..20 lose the first two frames, tracks 30..50 the last two (of 6).
    let mut gaps = Vec::new();
    for p in 0..20 {
        gaps.extend([(0, p), (1, p)]);
    }
    for p in 30..50 {
        gaps.extend([(4, p), (5, p)]);
    }
    let r = call(&with_nulls(&body, &gaps)).expect("fused-lsa takes null entries");
    assert_eq!(r.method, multibody::api::multi_frame::MethodDto::FusedLsa);
    assert_eq!(
        r.labels,
        labels.iter().map(|&l| l as i64).collect::<Vec<_>>()
    );
    assert_eq!(r.motions_detail.len(), 2);
    assert!(r
        .motions_detail
        .iter()
        .all(|d| d.cameras.len() == 6 && d.rank4_residual.is_some()));
}

#[test]
fn nulls_parse_and_complete_requests_round_trip_unchanged() {
    let (body, _) = request(2, 11);
    let req: MultiFrameRequest =
        serde_json::from_value(with_nulls(&body, &[(1, 2)])).expect("null entries parse");
    assert_eq!(req.frames[1][2], None);
    assert!(req.frames[0][2].is_some());
    assert_eq!(
        serde_json::to_value(&req).unwrap()["frames"][1][2],
        Value::Null
    );
    let complete: MultiFrameRequest = serde_json::from_value(body.clone()).unwrap();
    assert_eq!(
        serde_json::to_value(&complete).unwrap()["frames"],
        body["frames"]
    );
    // A null inside a point is still a shape error at that point.
    let mut inner = body.clone();
    inner["frames"][2][4] = json!([1.0, null]);
    assert!(error_at(&inner).1.unwrap().starts_with("frames[2][4]"));
}

#[test]
fn pairwise_solves_tracks_with_missing_entries() {
    let (body, labels) = request(2, 12);
    // Tracks 0..20 lose the first two frames, tracks 30..50 the last two (of 6).
    let mut gaps = Vec::new();
    for p in 0..20 {
        gaps.extend([(0, p), (1, p)]);
    }
    for p in 30..50 {
        gaps.extend([(4, p), (5, p)]);
    }
    let mut b = with_nulls(&body, &gaps);
    b["method"] = json!("pairwise");
    let r = call(&b).expect("pairwise takes null entries");
    assert_eq!(r.method, multibody::api::multi_frame::MethodDto::Pairwise);
    assert_eq!(
        r.labels,
        labels.iter().map(|&l| l as i64).collect::<Vec<_>>()
    );
    assert_eq!(r.motions_detail.len(), 2);
    for d in &r.motions_detail {
        assert!(d.cameras.is_empty() && d.rank4_residual.is_none());
        assert_eq!(d.fundamental_matrices.len(), 5);
        assert!(d.fundamental_matrices[0]
            .iter()
            .flatten()
            .any(|&v| v != 0.0));
    }
    let text = serde_json::to_value(&r).unwrap();
    assert!(text["motions_detail"][0].get("rank4_residual").is_none());
    // The same request again: the same answer.
    assert_eq!(call(&b).unwrap().labels, r.labels);
    // n is not estimated by pairwise.
    b.as_object_mut().unwrap().remove("motions");
    let e = call(&b).unwrap_err();
    assert_eq!(
        (e.code, e.path.as_deref()),
        (ErrorCode::InvalidInput, Some("motions"))
    );
    assert!(e.message.contains("pairwise"), "{}", e.message);
    // Complete tracks work with pairwise too.
    let mut complete = body.clone();
    complete["method"] = json!("pairwise");
    let r = call(&complete).expect("complete tracks");
    assert_eq!(
        r.labels,
        labels.iter().map(|&l| l as i64).collect::<Vec<_>>()
    );
}

#[test]
fn rejected_outliers_are_labelled_minus_one_and_counted() {
    // 30 tracks per motion, 6 frames, exact; track 3 jumps to another motion after frame 2.
    let (mut body, labels) = request(2, 1);
    let frames = body["frames"].as_array_mut().unwrap();
    let other = labels.iter().position(|&l| l != labels[3]).unwrap();
    let at = |frames: &Vec<Value>, f: usize, p: usize, c: usize| frames[f][p][c].as_f64().unwrap();
    for f in 3..6 {
        for c in 0..2 {
            let moved = at(frames, f, other, c) - at(frames, 2, other, c) + at(frames, 2, 3, c);
            frames[f][3][c] = json!(moved);
        }
    }
    let plain = call(&body).expect("valid request");
    assert!(plain.outliers.is_none() && plain.labels.iter().all(|&l| l >= 0));
    body["options"] = json!({ "reject_outliers": true });
    let r = call(&body).expect("valid request");
    let outliers = r.outliers.clone().expect("asked for outlier rejection");
    assert_eq!(outliers.count, 1);
    assert_eq!(outliers.thresholds_px.len(), 2);
    assert_eq!(r.labels[3], -1);
    let points: usize = r.motions_detail.iter().map(|d| d.points).sum();
    assert_eq!(points, 59);
    for (j, &l) in labels.iter().enumerate().filter(|&(j, _)| j != 3) {
        assert_eq!(r.labels[j] == r.labels[0], l == labels[0], "track {j}");
    }
    body["method"] = json!("pairwise");
    assert_eq!(
        error_at(&body),
        (
            ErrorCode::InvalidInput,
            Some("options.reject_outliers".into())
        )
    );
}
