//! Accept negotiation on the solve endpoints (in-process): JSON by default, the SVG picture on request,
//! 406 JSON error for anything else; image sizes validated; the spec documents the SVG answers.

mod common;
mod svg;

use axum::body::Body;
use axum::http::{header, Request, StatusCode};
use common::{build, config, repo_file, send, Answer};
use serde_json::{json, Value};
use svg::{assert_points_coloured, point_groups};

const TWO_VIEW: &str = "/v1/two-view";
const MULTI_FRAME: &str = "/v1/multi-frame";

fn post(path: &str, accept: Option<&str>, body: Vec<u8>) -> Request<Body> {
    let mut request = Request::post(path).header(header::CONTENT_TYPE, "application/json");
    if let Some(accept) = accept {
        request = request.header(header::ACCEPT, accept);
    }
    request.body(Body::from(body)).expect("request")
}

fn content_type(answer: &Answer) -> &str {
    answer
        .headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
}

fn truth_labels(path: &str) -> Vec<i64> {
    let truth: Value = serde_json::from_slice(&repo_file(path)).expect("truth JSON");
    serde_json::from_value(truth["labels"].clone()).expect("labels")
}

#[tokio::test]
async fn json_by_default() {
    let (app, _) = build(&config());
    for accept in [
        None,
        Some("*/*"),
        Some("application/json"),
        Some("application/*"),
        Some("image/svg+xml;q=0.5, application/json"),
    ] {
        let answer = send(
            &app,
            post(TWO_VIEW, accept, repo_file("examples/two_view.json")),
        )
        .await;
        assert_eq!(
            answer.status,
            StatusCode::OK,
            "{accept:?}: {}",
            answer.text()
        );
        assert_eq!(content_type(&answer), "application/json", "{accept:?}");
        assert_eq!(answer.json()["motions"], 2);
    }
}

#[tokio::test]
async fn svg_on_request_for_both_endpoints() {
    let (app, _) = build(&config());
    for (path, example, truth, views) in [
        (
            TWO_VIEW,
            "examples/two_view.json",
            "examples/two_view.truth.json",
            2,
        ),
        (
            MULTI_FRAME,
            "examples/multi_frame.json",
            "examples/multi_frame.truth.json",
            1,
        ),
    ] {
        for accept in [
            "image/svg+xml",
            "image/*",
            "application/json;q=0.9, image/svg+xml",
            "image/svg+xml, */*",
        ] {
            let answer = send(&app, post(path, Some(accept), repo_file(example))).await;
            assert_eq!(
                answer.status,
                StatusCode::OK,
                "{path} {accept}: {}",
                answer.text()
            );
            assert_eq!(content_type(&answer), "image/svg+xml", "{path} {accept}");
            assert_eq!(
                answer
                    .headers
                    .get(header::VARY)
                    .and_then(|v| v.to_str().ok()),
                Some("accept")
            );
            // The examples' solves recover the truth, so the picture colours points by the true labels.
            assert_points_coloured(&point_groups(&answer.text()), views, &truth_labels(truth));
        }
    }
}

#[tokio::test]
async fn the_same_request_draws_the_same_bytes() {
    let (app, _) = build(&config());
    let draw = || {
        send(
            &app,
            post(
                TWO_VIEW,
                Some("image/svg+xml"),
                repo_file("examples/hopkins155_cars1_two_view.json"),
            ),
        )
    };
    let (a, b) = (draw().await, draw().await);
    assert_eq!(a.status, StatusCode::OK);
    assert_eq!(a.body, b.body, "timings must not reach the picture");
}

#[tokio::test]
async fn anything_else_is_406_json() {
    let (app, _) = build(&config());
    for path in [TWO_VIEW, MULTI_FRAME] {
        for accept in [
            "text/html",
            "image/png",
            "application/json;q=0, image/svg+xml;q=0",
            "*/*;q=0",
            "application/xml",
        ] {
            let answer = send(
                &app,
                post(path, Some(accept), repo_file("examples/multi_frame.json")),
            )
            .await;
            answer.expect_error(StatusCode::NOT_ACCEPTABLE, "not_acceptable");
        }
    }
}

#[tokio::test]
async fn errors_stay_json_when_svg_is_asked_for() {
    let (app, _) = build(&config());
    let answer = send(&app, post(TWO_VIEW, Some("image/svg+xml"), b"{".to_vec())).await;
    answer.expect_error(StatusCode::BAD_REQUEST, "malformed_json");
}

#[tokio::test]
async fn image_sizes_must_be_positive_and_finite() {
    let (app, _) = build(&config());
    let mut two_view: Value =
        serde_json::from_slice(&repo_file("examples/two_view.json")).expect("example");
    for (sizes, path) in [
        (json!([[640, 480], [0, 480]]), "image_sizes[1][0]"),
        (json!([[640, -1], [640, 480]]), "image_sizes[0][1]"),
    ] {
        two_view["image_sizes"] = sizes;
        let answer = send(
            &app,
            post(TWO_VIEW, None, two_view.to_string().into_bytes()),
        )
        .await;
        assert_eq!(
            answer.expect_error(StatusCode::UNPROCESSABLE_ENTITY, "invalid_input")["path"],
            path
        );
    }
    two_view["image_sizes"] = json!([[640, 480]]);
    let answer = send(
        &app,
        post(TWO_VIEW, None, two_view.to_string().into_bytes()),
    )
    .await;
    answer.expect_error(StatusCode::UNPROCESSABLE_ENTITY, "invalid_input");
    let mut multi_frame: Value =
        serde_json::from_slice(&repo_file("examples/multi_frame.json")).expect("example");
    multi_frame["image_size"] = json!([640, 0.0]);
    let answer = send(
        &app,
        post(
            MULTI_FRAME,
            Some("image/svg+xml"),
            multi_frame.to_string().into_bytes(),
        ),
    )
    .await;
    assert_eq!(
        answer.expect_error(StatusCode::UNPROCESSABLE_ENTITY, "invalid_input")["path"],
        "image_size[1]"
    );
}

#[test]
fn the_spec_documents_the_svg_answers() {
    let text = String::from_utf8(repo_file("openapi/openapi.yaml")).expect("UTF-8");
    let spec: Value = serde_norway::from_str(&text).expect("openapi.yaml parses");
    for path in [TWO_VIEW, MULTI_FRAME] {
        let op = &spec["paths"][path]["post"];
        assert_eq!(
            op["responses"]["200"]["content"]["image/svg+xml"]["schema"]["type"], "string",
            "{path}"
        );
        assert!(op["responses"]["406"].is_object(), "{path}");
    }
}
