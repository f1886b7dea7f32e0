//! In-process tests of the HTTP service (tower `oneshot`): every route, status and error code.

mod common;

use axum::body::Body;
use axum::http::{header, Method, Request, StatusCode};
use common::{build, config, get, post_json, repo_file, send};
use multibody::server::{served_routes, Config};
use serde_json::{json, Value};

const TWO_VIEW: &str = "/v1/two-view";
const MULTI_FRAME: &str = "/v1/multi-frame";

fn example() -> Vec<u8> {
    repo_file("examples/two_view.json")
}

fn multi_frame_example() -> Vec<u8> {
    repo_file("examples/multi_frame.json")
}

fn truth() -> Value {
    serde_json::from_slice(&repo_file("examples/two_view.truth.json")).expect("truth JSON")
}

#[tokio::test]
async fn two_view_example_recovers_the_true_labels() {
    let (app, _) = build(&config());
    let answer = send(&app, post_json(TWO_VIEW, example())).await;
    assert_eq!(answer.status, StatusCode::OK, "{}", answer.text());
    assert_eq!(answer.headers[header::CONTENT_TYPE], "application/json");
    let body = answer.json();
    assert_eq!(body["motions"], 2);
    assert_eq!(body["labels"], truth()["labels"]);
    assert_eq!(
        body["fundamental_matrices"].as_array().map(Vec::len),
        Some(2)
    );
}

#[tokio::test]
async fn multi_frame_example_recovers_the_true_labels() {
    let (app, _) = build(&config());
    let answer = send(&app, post_json(MULTI_FRAME, multi_frame_example())).await;
    assert_eq!(answer.status, StatusCode::OK, "{}", answer.text());
    let body = answer.json();
    let truth: Value =
        serde_json::from_slice(&repo_file("examples/multi_frame.truth.json")).expect("truth JSON");
    assert_eq!(body["motions"], 2);
    assert_eq!(body["labels"], truth["labels"]);
    assert_eq!(body["motions_detail"].as_array().map(Vec::len), Some(2));
}

#[tokio::test]
async fn multi_frame_errors_go_through_the_same_path() {
    let (app, _) = build(&config());
    let one_frame = json!({"frames": [[[1, 2], [3, 4]]]}).to_string();
    let error = send(&app, post_json(MULTI_FRAME, one_frame))
        .await
        .expect_error(StatusCode::UNPROCESSABLE_ENTITY, "invalid_input");
    assert_eq!(error["path"], "frames");
    let ragged = json!({"frames": [[[1, 2], [3, 4]], [[1, 2]]]}).to_string();
    let error = send(&app, post_json(MULTI_FRAME, ragged))
        .await
        .expect_error(StatusCode::UNPROCESSABLE_ENTITY, "invalid_input");
    assert_eq!(error["path"], "frames[1]");
    let method = json!({"frames": [[[1, 2]], [[1, 2]]], "method": "magic"}).to_string();
    send(&app, post_json(MULTI_FRAME, method))
        .await
        .expect_error(StatusCode::UNPROCESSABLE_ENTITY, "invalid_input");
    send(&app, post_json(MULTI_FRAME, "["))
        .await
        .expect_error(StatusCode::BAD_REQUEST, "malformed_json");
    let (small, _) = build(&Config {
        max_frame_points: 100,
        ..config()
    });
    send(&small, post_json(MULTI_FRAME, multi_frame_example()))
        .await
        .expect_error(StatusCode::PAYLOAD_TOO_LARGE, "payload_too_large");
    let (late, _) = build(&Config {
        deadline_ms: 0,
        ..config()
    });
    send(&late, post_json(MULTI_FRAME, multi_frame_example()))
        .await
        .expect_error(StatusCode::GATEWAY_TIMEOUT, "deadline_exceeded");
    let text = Request::post(MULTI_FRAME)
        .header(header::CONTENT_TYPE, "text/plain")
        .body(Body::from(multi_frame_example()));
    send(&app, text.expect("request"))
        .await
        .expect_error(StatusCode::UNSUPPORTED_MEDIA_TYPE, "unsupported_media_type");
    send(&app, get(MULTI_FRAME))
        .await
        .expect_error(StatusCode::METHOD_NOT_ALLOWED, "method_not_allowed");
}

#[tokio::test]
async fn multi_frame_shares_the_token_and_the_queue() {
    let (app, _) = build(&Config {
        api_token: Some("s3cret".into()),
        ..config()
    });
    send(&app, post_json(MULTI_FRAME, multi_frame_example()))
        .await
        .expect_error(StatusCode::UNAUTHORIZED, "unauthorized");
    let (app, state) = build(&Config {
        workers: Some(1),
        queue: 0,
        ..config()
    });
    let held = state.pool().try_admit().expect("an empty pool admits");
    send(&app, post_json(MULTI_FRAME, multi_frame_example()))
        .await
        .expect_error(StatusCode::SERVICE_UNAVAILABLE, "overloaded");
    drop(held);
}

#[tokio::test]
async fn content_type_with_charset_is_accepted() {
    let (app, _) = build(&config());
    let request = Request::post(TWO_VIEW)
        .header(header::CONTENT_TYPE, "Application/JSON; charset=utf-8")
        .header(header::ACCEPT, "text/html, application/json;q=0.5")
        .body(Body::from(example()))
        .expect("request");
    assert_eq!(send(&app, request).await.status, StatusCode::OK);
}

#[tokio::test]
async fn same_request_same_answer_apart_from_timings() {
    let (app, _) = build(&config());
    let strip = |mut v: Value| {
        v["timings_ms"] = Value::Null;
        v
    };
    let a = strip(send(&app, post_json(TWO_VIEW, example())).await.json());
    let b = strip(send(&app, post_json(TWO_VIEW, example())).await.json());
    assert_eq!(a, b);
}

#[tokio::test]
async fn max_motions_flag_limits_requests() {
    let (app, _) = build(&Config {
        max_motions: 2,
        ..config()
    });
    let mut body: Value = serde_json::from_slice(&example()).expect("example");
    body["motions"] = json!(3);
    let error = send(&app, post_json(TWO_VIEW, body.to_string()))
        .await
        .expect_error(StatusCode::UNPROCESSABLE_ENTITY, "invalid_input");
    assert_eq!(error["path"], "motions");
}

#[tokio::test]
async fn too_few_points_is_422() {
    let (app, _) = build(&config());
    let pts: Vec<[f64; 2]> = (0..12)
        .map(|i| [(i * 37 % 101) as f64, (i * 53 % 97) as f64])
        .collect();
    // The sampling start needs 8 points per motion; the closed form alone M_n^2 - 1 (35 for n = 2).
    let body = json!({"x1": pts, "x2": pts, "motions": 2}).to_string();
    let error = send(&app, post_json(TWO_VIEW, body))
        .await
        .expect_error(StatusCode::UNPROCESSABLE_ENTITY, "too_few_points");
    assert!(
        error["message"].as_str().is_some_and(|m| m.contains("16")),
        "{error}"
    );
    let pts: Vec<[f64; 2]> = (0..20)
        .map(|i| [(i * 37 % 101) as f64, (i * 53 % 97) as f64])
        .collect();
    let body = json!({"x1": pts, "x2": pts, "motions": 2, "options": {"init": "algebraic"}});
    let error = send(&app, post_json(TWO_VIEW, body.to_string()))
        .await
        .expect_error(StatusCode::UNPROCESSABLE_ENTITY, "too_few_points");
    assert!(
        error["message"].as_str().is_some_and(|m| m.contains("35")),
        "{error}"
    );
}

#[tokio::test]
async fn bodies_over_the_byte_limit_are_413_with_or_without_content_length() {
    let (app, _) = build(&Config {
        max_body_bytes: 1000,
        ..config()
    });
    let declared = Request::post(TWO_VIEW)
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::CONTENT_LENGTH, example().len())
        .body(Body::from(example()))
        .expect("request");
    send(&app, declared)
        .await
        .expect_error(StatusCode::PAYLOAD_TOO_LARGE, "payload_too_large");
    send(&app, post_json(TWO_VIEW, example()))
        .await
        .expect_error(StatusCode::PAYLOAD_TOO_LARGE, "payload_too_large");
}

#[tokio::test]
async fn requests_over_the_point_limit_are_413() {
    let (app, _) = build(&Config {
        max_points: 100,
        ..config()
    });
    send(&app, post_json(TWO_VIEW, example()))
        .await
        .expect_error(StatusCode::PAYLOAD_TOO_LARGE, "payload_too_large");
}

#[tokio::test]
async fn accept_without_json_is_406() {
    let (app, _) = build(&config());
    let request = Request::post(TWO_VIEW)
        .header(header::CONTENT_TYPE, "application/json")
        .header(header::ACCEPT, "text/html, application/json;q=0")
        .body(Body::from(example()))
        .expect("request");
    send(&app, request)
        .await
        .expect_error(StatusCode::NOT_ACCEPTABLE, "not_acceptable");
}

#[tokio::test]
async fn unknown_paths_are_404_json() {
    let (app, _) = build(&config());
    for path in ["/", "/v1", "/v1/three-view", "/healthz/x"] {
        send(&app, get(path))
            .await
            .expect_error(StatusCode::NOT_FOUND, "not_found");
    }
}

#[tokio::test]
async fn wrong_methods_are_405_json_with_allow() {
    let (app, _) = build(&config());
    let answer = send(&app, get(TWO_VIEW)).await;
    answer.expect_error(StatusCode::METHOD_NOT_ALLOWED, "method_not_allowed");
    assert!(answer.headers[header::ALLOW]
        .to_str()
        .is_ok_and(|a| a.contains("POST")));
    let answer = send(&app, post_json("/healthz", "{}")).await;
    answer.expect_error(StatusCode::METHOD_NOT_ALLOWED, "method_not_allowed");
}

#[tokio::test]
async fn a_full_queue_is_503_with_retry_after_and_not_ready() {
    let (app, state) = build(&Config {
        workers: Some(1),
        queue: 0,
        ..config()
    });
    let held = state.pool().try_admit().expect("an empty pool admits");
    let answer = send(&app, post_json(TWO_VIEW, example())).await;
    answer.expect_error(StatusCode::SERVICE_UNAVAILABLE, "overloaded");
    assert_eq!(answer.headers[header::RETRY_AFTER], "1");
    send(&app, get("/readyz"))
        .await
        .expect_error(StatusCode::SERVICE_UNAVAILABLE, "overloaded");
    drop(held);
    assert_eq!(
        send(&app, post_json(TWO_VIEW, example())).await.status,
        StatusCode::OK
    );
    assert_eq!(send(&app, get("/readyz")).await.status, StatusCode::OK);
}

#[tokio::test]
async fn the_queue_admits_workers_plus_queue_requests() {
    let (app, state) = build(&Config {
        workers: Some(1),
        queue: 1,
        ..config()
    });
    let first = state.pool().try_admit().expect("an empty pool admits");
    assert_eq!(
        send(&app, post_json(TWO_VIEW, example())).await.status,
        StatusCode::OK
    );
    let second = state.pool().try_admit().expect("one place left");
    send(&app, post_json(TWO_VIEW, example()))
        .await
        .expect_error(StatusCode::SERVICE_UNAVAILABLE, "overloaded");
    drop((first, second));
}

#[tokio::test]
async fn a_passed_deadline_is_504() {
    let (app, _) = build(&Config {
        deadline_ms: 0,
        ..config()
    });
    send(&app, post_json(TWO_VIEW, example()))
        .await
        .expect_error(StatusCode::GATEWAY_TIMEOUT, "deadline_exceeded");
}

fn with_token(token: Option<&str>) -> Request<Body> {
    let mut request = post_json(TWO_VIEW, example());
    if let Some(t) = token {
        request
            .headers_mut()
            .insert(header::AUTHORIZATION, t.parse().expect("header"));
    }
    request
}

#[tokio::test]
async fn a_configured_token_guards_v1_only() {
    let (app, _) = build(&Config {
        api_token: Some("s3cret".into()),
        ..config()
    });
    for bad in [
        None,
        Some("Bearer wrong"),
        Some("Bearer s3cret2"),
        Some("Basic s3cret"),
        Some("bearer s3cret"),
    ] {
        let answer = send(&app, with_token(bad)).await;
        answer.expect_error(StatusCode::UNAUTHORIZED, "unauthorized");
        assert_eq!(answer.headers[header::WWW_AUTHENTICATE], "Bearer");
    }
    assert_eq!(
        send(&app, with_token(Some("Bearer s3cret"))).await.status,
        StatusCode::OK
    );
    for path in ["/healthz", "/readyz", "/metrics", "/openapi.yaml"] {
        assert_eq!(send(&app, get(path)).await.status, StatusCode::OK, "{path}");
    }
}

#[tokio::test]
async fn without_a_token_no_authorization_is_needed() {
    let (app, _) = build(&config());
    assert_eq!(
        send(&app, with_token(Some("Bearer anything"))).await.status,
        StatusCode::OK
    );
}

#[tokio::test]
async fn health_and_readiness() {
    let (app, _) = build(&config());
    let health = send(&app, get("/healthz")).await;
    assert_eq!(
        (health.status, health.json()),
        (StatusCode::OK, json!({"status": "ok"}))
    );
    let ready = send(&app, get("/readyz")).await;
    assert_eq!(
        (ready.status, ready.json()),
        (StatusCode::OK, json!({"status": "ready"}))
    );
}

#[tokio::test]
async fn openapi_is_the_checked_in_file() {
    let (app, _) = build(&config());
    let answer = send(&app, get("/openapi.yaml")).await;
    assert_eq!(answer.status, StatusCode::OK);
    assert_eq!(answer.headers[header::CONTENT_TYPE], "application/yaml");
    assert_eq!(answer.body, repo_file("openapi/openapi.yaml"));
}

fn counter(metrics: &str, route: &str, status: u16) -> u64 {
    let prefix = format!(
        "multibody_http_requests_total{{method=\"POST\",route=\"{route}\",status=\"{status}\"}} "
    );
    metrics
        .lines()
        .find_map(|l| l.strip_prefix(&prefix))
        .map_or(0, |v| v.parse().expect("count"))
}

#[tokio::test]
async fn metrics_count_requests_by_route_and_status() {
    let (app, _) = build(&config());
    send(&app, post_json(TWO_VIEW, example())).await;
    send(&app, post_json(TWO_VIEW, example())).await;
    send(&app, post_json(TWO_VIEW, "{")).await;
    send(&app, post_json("/nowhere", "{}")).await;
    let answer = send(&app, get("/metrics")).await;
    assert_eq!(answer.status, StatusCode::OK);
    assert!(answer.headers[header::CONTENT_TYPE]
        .to_str()
        .is_ok_and(|c| c.starts_with("text/plain")));
    let text = answer.text();
    assert_eq!(counter(&text, TWO_VIEW, 200), 2, "{text}");
    assert_eq!(counter(&text, TWO_VIEW, 400), 1, "{text}");
    assert_eq!(counter(&text, "unmatched", 404), 1, "{text}");
    let count = format!("multibody_http_request_duration_seconds_count{{method=\"POST\",route=\"{TWO_VIEW}\",status=\"200\"}} 2");
    assert!(text.contains(&count), "{text}");
    assert!(
        text.contains("multibody_solves_in_flight 0\n")
            && text.contains("multibody_solve_queue_depth 0\n")
    );
}

#[tokio::test]
async fn request_ids_are_set_or_propagated() {
    let (app, _) = build(&config());
    let given = Request::get("/healthz")
        .header("x-request-id", "abc-123")
        .body(Body::empty())
        .expect("request");
    assert_eq!(send(&app, given).await.headers["x-request-id"], "abc-123");
    let fresh = send(&app, get("/healthz")).await;
    assert!(
        fresh.headers["x-request-id"]
            .to_str()
            .is_ok_and(|id| id.len() == 36),
        "a UUID"
    );
    let error = send(&app, get("/missing")).await;
    assert!(error.headers.contains_key("x-request-id"));
}

#[tokio::test]
async fn large_responses_are_gzipped_when_asked_small_ones_are_not() {
    let (app, _) = build(&config());
    let mut request = post_json(TWO_VIEW, example());
    request
        .headers_mut()
        .insert(header::ACCEPT_ENCODING, "gzip".parse().expect("header"));
    let answer = send(&app, request).await;
    assert_eq!(answer.status, StatusCode::OK);
    assert_eq!(answer.headers[header::CONTENT_ENCODING], "gzip");
    let small = Request::get("/healthz")
        .header(header::ACCEPT_ENCODING, "gzip")
        .body(Body::empty())
        .expect("request");
    assert!(!send(&app, small)
        .await
        .headers
        .contains_key(header::CONTENT_ENCODING));
    let plain = send(&app, post_json(TWO_VIEW, example())).await;
    assert!(!plain.headers.contains_key(header::CONTENT_ENCODING));
}

fn preflight() -> Request<Body> {
    Request::builder()
        .method(Method::OPTIONS)
        .uri(TWO_VIEW)
        .header(header::ORIGIN, "https://app.example")
        .header(header::ACCESS_CONTROL_REQUEST_METHOD, "POST")
        .body(Body::empty())
        .expect("request")
}

#[tokio::test]
async fn cors_is_off_by_default_and_on_for_listed_origins() {
    let (off, _) = build(&config());
    assert!(!send(&off, preflight())
        .await
        .headers
        .contains_key(header::ACCESS_CONTROL_ALLOW_ORIGIN));
    let (on, _) = build(&Config {
        cors_origins: vec!["https://app.example".into()],
        ..config()
    });
    let answer = send(&on, preflight()).await;
    assert_eq!(answer.status, StatusCode::OK);
    assert_eq!(
        answer.headers[header::ACCESS_CONTROL_ALLOW_ORIGIN],
        "https://app.example"
    );
    let mut other = preflight();
    other.headers_mut().insert(
        header::ORIGIN,
        "https://evil.example".parse().expect("header"),
    );
    assert!(!send(&on, other)
        .await
        .headers
        .contains_key(header::ACCESS_CONTROL_ALLOW_ORIGIN));
}

#[tokio::test]
async fn every_served_route_answers() {
    let (app, _) = build(&config());
    for (method, path) in served_routes(&config()) {
        let request = match (method.clone(), path) {
            (Method::POST, MULTI_FRAME) => post_json(path, multi_frame_example()),
            (Method::POST, _) => post_json(path, example()),
            _ => get(path),
        };
        assert_eq!(
            send(&app, request).await.status,
            StatusCode::OK,
            "{method} {path}"
        );
    }
}

/// Hunt for `internal`: odd but plausible bodies must each get a documented 4xx, never a 500 (the
/// exact answers to malformed requests are in tests/http_bad_input.rs).
#[tokio::test]
async fn odd_bodies_never_answer_internal() {
    let (app, _) = build(&config());
    let big = "9".repeat(400);
    let bodies = [
        "\"x\"".to_owned(),
        "{}".into(),
        r#"{"x1": null, "x2": null}"#.into(),
        r#"{"x1": [], "x2": []}"#.into(),
        r#"{"x1": [[1, 2]], "x2": [[1, 2]]}"#.into(),
        format!(r#"{{"x1": [[{big}, 1]], "x2": [[1, 2]]}}"#),
        r#"{"x1": [[1e308, 1e308], [-1e308, 1e308]], "x2": [[1e308, -1e308], [1, 1]]}"#.into(),
        "{\"x1\": \u{fffd}}".into(),
    ];
    for body in bodies {
        let answer = send(&app, post_json(TWO_VIEW, body.clone())).await;
        assert!(
            answer.status.is_client_error(),
            "{} for {}",
            answer.status,
            &body[..body.len().min(80)]
        );
        let error = answer.json();
        assert_ne!(error["error"]["code"], "internal");
    }
    let mut huge: Value = serde_json::from_slice(&example()).expect("example");
    let scale = |p: &mut Value| {
        for c in p.as_array_mut().into_iter().flatten() {
            *c = json!(c.as_f64().unwrap_or(0.0) * 1e150);
        }
    };
    for key in ["x1", "x2"] {
        huge[key]
            .as_array_mut()
            .into_iter()
            .flatten()
            .for_each(scale);
    }
    let answer = send(&app, post_json(TWO_VIEW, huge.to_string())).await;
    assert_ne!(
        answer.status,
        StatusCode::INTERNAL_SERVER_ERROR,
        "{}",
        answer.text()
    );
}

/// The shared solve path turns a panicking solver into 500 `internal` (and keeps serving).
#[tokio::test]
async fn a_panicking_solver_is_500_internal() {
    use axum::body::Bytes;
    use http_body_util::BodyExt;
    use multibody::server::solve::solve;
    let (app, state) = build(&config());
    use multibody::server::negotiate::Format;
    let panics = |_: &Value,
                  _: &multibody::api::Limits,
                  _: multibody::deadline::Deadline|
     -> Result<Value, multibody::api::ApiError> { panic!("a solver bug") };
    let draw = |_: &Value, _: &Value| -> Result<String, multibody::plot::PlotError> {
        unreachable!("the solve panics first")
    };
    let admit = |_: &Value,
                 _: usize,
                 _: bool,
                 _: &multibody::api::Limits|
     -> Result<(), multibody::api::ApiError> { Ok(()) };
    let response = solve(
        state.clone(),
        Bytes::from_static(b"{}"),
        Format::Json,
        admit,
        panics,
        draw,
    )
    .await;
    let (parts, body) = response.into_parts();
    let body = body.collect().await.expect("body").to_bytes().to_vec();
    let answer = common::Answer {
        status: parts.status,
        headers: parts.headers,
        body,
    };
    answer.expect_error(StatusCode::INTERNAL_SERVER_ERROR, "internal");
    assert!(
        state.pool().has_room(),
        "the panicking job released its place"
    );
    assert_eq!(state.pool().running(), 0);
    assert_eq!(
        send(&app, post_json(TWO_VIEW, example())).await.status,
        StatusCode::OK
    );
}
