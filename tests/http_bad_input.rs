//! The bad-input catalogue: malformed and hostile requests, each with the exact status and error code
//! (and path, where one applies) it must get. In-process through the router (tower `oneshot`).
//!
//! Duplicate keys: the request types are derived structs, on which serde rejects a repeated field
//! ("duplicate field `x1`"), so a duplicate key is 422 `invalid_input` at the enclosing object rather
//! than silently last-wins.

mod common;

use axum::body::{Body, Bytes};
use axum::http::{header, Method, Request, StatusCode};
use common::{build, config, post_json, repo_file, send};
use multibody::server::Config;
use serde_json::{json, Value};
use std::pin::Pin;
use std::task::{Context, Poll};

const TWO_VIEW: &str = "/v1/two-view";
const MULTI_FRAME: &str = "/v1/multi-frame";

/// One catalogue entry.
struct Case {
    name: &'static str,
    request: Request<Body>,
    status: StatusCode,
    code: &'static str,
    /// The error's `path`, when it must have one.
    path: Option<&'static str>,
}

fn case(
    name: &'static str,
    request: Request<Body>,
    status: u16,
    code: &'static str,
    path: Option<&'static str>,
) -> Case {
    Case {
        name,
        request,
        status: StatusCode::from_u16(status).expect("a status"),
        code,
        path,
    }
}

/// POST `body` as JSON to `route`.
fn post(route: &str, body: impl Into<Body>) -> Request<Body> {
    post_json(route, body)
}

/// A body that sends `first` and then stalls forever (a client that stopped sending).
struct Stalled(Option<Bytes>);

impl http_body::Body for Stalled {
    type Data = Bytes;
    type Error = std::io::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        _: &mut Context<'_>,
    ) -> Poll<Option<Result<http_body::Frame<Bytes>, Self::Error>>> {
        match self.0.take() {
            Some(bytes) => Poll::Ready(Some(Ok(http_body::Frame::data(bytes)))),
            None => Poll::Pending,
        }
    }
}

/// A body that fails after its first chunk (the client reset the connection).
struct Broken(Option<Bytes>);

impl http_body::Body for Broken {
    type Data = Bytes;
    type Error = std::io::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        _: &mut Context<'_>,
    ) -> Poll<Option<Result<http_body::Frame<Bytes>, Self::Error>>> {
        Poll::Ready(Some(match self.0.take() {
            Some(bytes) => Ok(http_body::Frame::data(bytes)),
            None => Err(std::io::Error::new(
                std::io::ErrorKind::ConnectionReset,
                "reset by peer",
            )),
        }))
    }
}

/// `x1` and `x2` of `n` distinct points (a two-view body with `extra` merged in).
fn two_view(n: usize, extra: Value) -> String {
    let points: Vec<[f64; 2]> = (0..n)
        .map(|i| [(i * 37 % 641) as f64, (i * 53 % 479) as f64])
        .collect();
    let mut body = json!({"x1": points, "x2": points});
    if let (Some(b), Some(e)) = (body.as_object_mut(), extra.as_object()) {
        b.extend(e.clone());
    }
    body.to_string()
}

/// `frames` frames of `points` distinct points (a multi-frame body with `extra` merged in).
fn multi_frame(frames: usize, points: usize, extra: Value) -> String {
    let frame = |f: usize| -> Vec<[f64; 2]> {
        (0..points)
            .map(|i| [(i * 37 % 641 + f) as f64, (i * 53 % 479) as f64])
            .collect()
    };
    let mut body = json!({"frames": (0..frames).map(frame).collect::<Vec<_>>()});
    if let (Some(b), Some(e)) = (body.as_object_mut(), extra.as_object()) {
        b.extend(e.clone());
    }
    body.to_string()
}

fn with_content_type(route: &str, content_type: Option<&str>, body: String) -> Request<Body> {
    let mut request = Request::post(route);
    if let Some(t) = content_type {
        request = request.header(header::CONTENT_TYPE, t);
    }
    request.body(Body::from(body)).expect("request")
}

fn with_method(method: &str, route: &str) -> Request<Body> {
    let method = Method::from_bytes(method.as_bytes()).expect("a method");
    Request::builder()
        .method(method)
        .uri(route)
        .header(header::CONTENT_TYPE, "application/json")
        .body(Body::from("{}"))
        .expect("request")
}

const MIB: usize = 1024 * 1024;

fn catalogue() -> Vec<Case> {
    let ok = || String::from_utf8(repo_file("examples/two_view.json")).expect("UTF-8");
    let fifty_mib = || {
        format!(
            "{{\"x1\": [{}[0,0]], \"x2\": []}}",
            "[0,0],".repeat(50 * MIB / 6)
        )
    };
    let million = two_view(1_000_000, json!({}));
    let line: Vec<[f64; 2]> = (0..40).map(|i| [i as f64, 2.0 * i as f64 + 3.0]).collect();
    vec![
        // Not JSON at all (400 malformed_json).
        case(
            "empty body",
            post(TWO_VIEW, ""),
            400,
            "malformed_json",
            None,
        ),
        case(
            "whitespace only",
            post(TWO_VIEW, " \n\t"),
            400,
            "malformed_json",
            None,
        ),
        case(
            "truncated JSON",
            post(TWO_VIEW, r#"{"x1": [[1, 2]], "x2": [[1,"#),
            400,
            "malformed_json",
            None,
        ),
        case(
            "trailing garbage",
            post(TWO_VIEW, r#"{"x1": [[1, 2]], "x2": [[1, 2]]} x"#),
            400,
            "malformed_json",
            None,
        ),
        case(
            "NaN literal",
            post(TWO_VIEW, r#"{"x1": [[NaN, 1]], "x2": [[1, 2]]}"#),
            400,
            "malformed_json",
            None,
        ),
        case(
            "Infinity literal",
            post(TWO_VIEW, r#"{"x1": [[Infinity, 1]], "x2": [[1, 2]]}"#),
            400,
            "malformed_json",
            None,
        ),
        case(
            "-Infinity literal",
            post(MULTI_FRAME, r#"{"frames": [[[-Infinity, 1]], [[1, 2]]]}"#),
            400,
            "malformed_json",
            None,
        ),
        case(
            "single quotes",
            post(TWO_VIEW, "{'x1': [[1, 2]], 'x2': [[1, 2]]}"),
            400,
            "malformed_json",
            None,
        ),
        case(
            "comment",
            post(TWO_VIEW, "{/* points */ \"x1\": [], \"x2\": []}"),
            400,
            "malformed_json",
            None,
        ),
        case(
            "byte-order mark",
            post(TWO_VIEW, format!("\u{feff}{}", two_view(10, json!({})))),
            400,
            "malformed_json",
            None,
        ),
        case(
            "invalid UTF-8",
            post(TWO_VIEW, &b"{\"x1\": [[1, 2]], \"x2\": \"\xff\"}"[..]),
            400,
            "malformed_json",
            None,
        ),
        case(
            "nesting past the parser's depth limit",
            post(TWO_VIEW, "[".repeat(100_000)),
            400,
            "malformed_json",
            None,
        ),
        case(
            "truncated multi-frame",
            post(MULTI_FRAME, r#"{"frames": [[[1, 2]], [[1"#),
            400,
            "malformed_json",
            None,
        ),
        case(
            "body broken off by the client",
            post(
                TWO_VIEW,
                Body::new(Broken(Some(Bytes::from_static(b"{\"x1\": [")))),
            ),
            400,
            "malformed_json",
            None,
        ),
        // JSON of the wrong shape (422 invalid_input, with the path of the offending value).
        case(
            "top-level array",
            post(TWO_VIEW, "[]"),
            422,
            "invalid_input",
            None,
        ),
        case(
            "top-level null",
            post(TWO_VIEW, "null"),
            422,
            "invalid_input",
            None,
        ),
        case(
            "top-level number",
            post(MULTI_FRAME, "42"),
            422,
            "invalid_input",
            None,
        ),
        case(
            "missing x2",
            post(TWO_VIEW, r#"{"x1": [[1, 2]]}"#),
            422,
            "invalid_input",
            None,
        ),
        case(
            "x1 a string",
            post(TWO_VIEW, r#"{"x1": "[[1, 2]]", "x2": [[1, 2]]}"#),
            422,
            "invalid_input",
            Some("x1"),
        ),
        case(
            "strings as numbers",
            post(TWO_VIEW, r#"{"x1": [["1", "2"]], "x2": [[1, 2]]}"#),
            422,
            "invalid_input",
            Some("x1[0][0]"),
        ),
        // Valid JSON grammar, but no f64 holds it.
        case(
            "number too large for f64",
            post(TWO_VIEW, r#"{"x1": [[1e400, 1]], "x2": [[1, 2]]}"#),
            422,
            "invalid_input",
            Some("x1[0][0]"),
        ),
        case(
            "null coordinate",
            post(TWO_VIEW, r#"{"x1": [[1, 2]], "x2": [[1, null]]}"#),
            422,
            "invalid_input",
            Some("x2[0][1]"),
        ),
        case(
            "3-element point",
            post(
                TWO_VIEW,
                r#"{"x1": [[1, 2], [3, 4, 5]], "x2": [[1, 2], [3, 4]]}"#,
            ),
            422,
            "invalid_input",
            Some("x1[1]"),
        ),
        case(
            "1-element point",
            post(TWO_VIEW, r#"{"x1": [[1]], "x2": [[1, 2]]}"#),
            422,
            "invalid_input",
            Some("x1[0]"),
        ),
        case(
            "points nested one level too deep",
            post(TWO_VIEW, r#"{"x1": [[[1, 2]]], "x2": [[1, 2]]}"#),
            422,
            "invalid_input",
            Some("x1[0][0]"),
        ),
        case(
            "points nested one level too shallow",
            post(TWO_VIEW, r#"{"x1": [1, 2], "x2": [1, 2]}"#),
            422,
            "invalid_input",
            Some("x1[0]"),
        ),
        case(
            "frames one level too shallow",
            post(MULTI_FRAME, r#"{"frames": [[1, 2], [1, 2]]}"#),
            422,
            "invalid_input",
            Some("frames[0][0]"),
        ),
        case(
            "3-element trajectory point",
            post(MULTI_FRAME, r#"{"frames": [[[1, 2, 3]], [[1, 2]]]}"#),
            422,
            "invalid_input",
            Some("frames[0][0]"),
        ),
        case(
            "x1 and x2 lengths differ",
            post(TWO_VIEW, r#"{"x1": [[1, 2], [3, 4]], "x2": [[1, 2]]}"#),
            422,
            "invalid_input",
            Some("x2"),
        ),
        case(
            "no points",
            post(TWO_VIEW, r#"{"x1": [], "x2": []}"#),
            422,
            "invalid_input",
            Some("x1"),
        ),
        case(
            "one frame",
            post(MULTI_FRAME, multi_frame(1, 10, json!({}))),
            422,
            "invalid_input",
            Some("frames"),
        ),
        case(
            "ragged frames",
            post(MULTI_FRAME, r#"{"frames": [[[1, 2], [3, 4]], [[1, 2]]]}"#),
            422,
            "invalid_input",
            Some("frames[1]"),
        ),
        case(
            "unknown field",
            post(TWO_VIEW, two_view(10, json!({"colour": "red"}))),
            422,
            "invalid_input",
            Some("colour"),
        ),
        case(
            "unknown option",
            post(
                MULTI_FRAME,
                multi_frame(2, 10, json!({"options": {"turbo": true}})),
            ),
            422,
            "invalid_input",
            Some("options.turbo"),
        ),
        case(
            "duplicate key",
            post(
                TWO_VIEW,
                r#"{"x1": [[1, 2]], "x1": [[3, 4]], "x2": [[1, 2]]}"#,
            ),
            422,
            "invalid_input",
            None,
        ),
        case(
            "duplicate key in options",
            post(
                TWO_VIEW,
                r#"{"x1": [[1, 2]], "x2": [[1, 2]], "options": {"seed": 1, "seed": 2}}"#,
            ),
            422,
            "invalid_input",
            Some("options"),
        ),
        case(
            "duplicate frames key",
            post(
                MULTI_FRAME,
                r#"{"frames": [[[1, 2]], [[1, 2]]], "frames": []}"#,
            ),
            422,
            "invalid_input",
            None,
        ),
        case(
            "motions negative",
            post(TWO_VIEW, two_view(40, json!({"motions": -1}))),
            422,
            "invalid_input",
            Some("motions"),
        ),
        case(
            "motions zero",
            post(TWO_VIEW, two_view(40, json!({"motions": 0}))),
            422,
            "invalid_input",
            Some("motions"),
        ),
        case(
            "motions above 5",
            post(MULTI_FRAME, multi_frame(2, 40, json!({"motions": 6}))),
            422,
            "invalid_input",
            Some("motions"),
        ),
        case(
            "motions 2^64",
            post(
                TWO_VIEW,
                two_view(40, json!({})).replacen('{', r#"{"motions": 18446744073709551616, "#, 1),
            ),
            422,
            "invalid_input",
            Some("motions"),
        ),
        case(
            "motions fractional",
            post(TWO_VIEW, two_view(40, json!({"motions": 1.5}))),
            422,
            "invalid_input",
            Some("motions"),
        ),
        case(
            "motions a string",
            post(TWO_VIEW, two_view(40, json!({"motions": "2"}))),
            422,
            "invalid_input",
            Some("motions"),
        ),
        case(
            "motions null",
            post(TWO_VIEW, two_view(40, json!({"motions": null}))),
            422,
            "invalid_input",
            Some("motions"),
        ),
        case(
            "intrinsics null",
            post(TWO_VIEW, two_view(40, json!({"intrinsics": null}))),
            422,
            "invalid_input",
            Some("intrinsics"),
        ),
        case(
            "an option null",
            post(
                MULTI_FRAME,
                multi_frame(2, 10, json!({"options": {"seed": null}})),
            ),
            422,
            "invalid_input",
            Some("options.seed"),
        ),
        case(
            "options null",
            post(TWO_VIEW, two_view(40, json!({"options": null}))),
            422,
            "invalid_input",
            Some("options"),
        ),
        case(
            "max_motions zero",
            post(
                TWO_VIEW,
                two_view(40, json!({"options": {"max_motions": 0}})),
            ),
            422,
            "invalid_input",
            Some("options.max_motions"),
        ),
        case(
            "max_hypotheses too many",
            post(
                TWO_VIEW,
                two_view(40, json!({"options": {"max_hypotheses": 10_001}})),
            ),
            422,
            "invalid_input",
            Some("options.max_hypotheses"),
        ),
        case(
            "smoothing negative",
            post(
                TWO_VIEW,
                two_view(40, json!({"options": {"smoothing": -1}})),
            ),
            422,
            "invalid_input",
            Some("options.smoothing"),
        ),
        case(
            "outlier threshold zero",
            post(
                TWO_VIEW,
                two_view(40, json!({"options": {"outlier_threshold_px": 0}})),
            ),
            422,
            "invalid_input",
            Some("options.outlier_threshold_px"),
        ),
        case(
            "unknown transfer",
            post(
                TWO_VIEW,
                two_view(40, json!({"options": {"transfer": "magic"}})),
            ),
            422,
            "invalid_input",
            Some("options.transfer"),
        ),
        case(
            "seed negative",
            post(TWO_VIEW, two_view(40, json!({"options": {"seed": -1}}))),
            422,
            "invalid_input",
            Some("options.seed"),
        ),
        case(
            "intrinsics not upper triangular",
            post(
                TWO_VIEW,
                two_view(
                    40,
                    json!({"intrinsics": {"K1": [[500, 0, 320], [1, 500, 240], [0, 0, 1]], "K2": [[500, 0, 320], [0, 500, 240], [0, 0, 1]]}}),
                ),
            ),
            422,
            "invalid_input",
            Some("intrinsics.K1"),
        ),
        case(
            "intrinsics negative focal length",
            post(
                TWO_VIEW,
                two_view(
                    40,
                    json!({"intrinsics": {"K1": [[500, 0, 320], [0, 500, 240], [0, 0, 1]], "K2": [[-500, 0, 320], [0, 500, 240], [0, 0, 1]]}}),
                ),
            ),
            422,
            "invalid_input",
            Some("intrinsics.K2"),
        ),
        case(
            "unknown method",
            post(MULTI_FRAME, multi_frame(2, 10, json!({"method": "magic"}))),
            422,
            "invalid_input",
            Some("method"),
        ),
        case(
            "max_iterations above 100",
            post(
                MULTI_FRAME,
                multi_frame(2, 10, json!({"options": {"max_iterations": 101}})),
            ),
            422,
            "invalid_input",
            Some("options.max_iterations"),
        ),
        // Well-formed but unsolvable (422).
        case(
            "too few points for the motions",
            post(TWO_VIEW, two_view(12, json!({"motions": 2}))),
            422,
            "too_few_points",
            Some("x1"),
        ),
        case(
            "too few trajectories for the motions",
            post(MULTI_FRAME, multi_frame(3, 6, json!({"motions": 2}))),
            422,
            "too_few_points",
            Some("frames"),
        ),
        case(
            "collinear points",
            post(TWO_VIEW, json!({"x1": line, "x2": line}).to_string()),
            422,
            "degenerate_input",
            None,
        ),
        case(
            "one point repeated",
            post(
                TWO_VIEW,
                json!({"x1": vec![[3, 4]; 40], "x2": vec![[5, 6]; 40]}).to_string(),
            ),
            422,
            "degenerate_input",
            None,
        ),
        // Too big (413).
        case(
            "10^6 points",
            post(TWO_VIEW, million),
            413,
            "payload_too_large",
            None,
        ),
        case(
            "more trajectories than the solver takes",
            post(MULTI_FRAME, multi_frame(2, 5001, json!({}))),
            413,
            "payload_too_large",
            None,
        ),
        case(
            "50 MiB body, streamed",
            post(TWO_VIEW, fifty_mib()),
            413,
            "payload_too_large",
            None,
        ),
        case(
            "50 MiB body, declared",
            Request::post(TWO_VIEW)
                .header(header::CONTENT_TYPE, "application/json")
                .header(header::CONTENT_LENGTH, 50 * MIB + 3)
                .body(Body::from(fifty_mib()))
                .expect("request"),
            413,
            "payload_too_large",
            None,
        ),
        // Wrong content type (415), method (405), media (406), pace (408).
        case(
            "text/plain",
            with_content_type(TWO_VIEW, Some("text/plain"), ok()),
            415,
            "unsupported_media_type",
            None,
        ),
        case(
            "form encoded",
            with_content_type(MULTI_FRAME, Some("application/x-www-form-urlencoded"), ok()),
            415,
            "unsupported_media_type",
            None,
        ),
        case(
            "no content type",
            with_content_type(TWO_VIEW, None, ok()),
            415,
            "unsupported_media_type",
            None,
        ),
        case(
            "application/jsonx",
            with_content_type(TWO_VIEW, Some("application/jsonx"), ok()),
            415,
            "unsupported_media_type",
            None,
        ),
        case(
            "PUT",
            with_method("PUT", TWO_VIEW),
            405,
            "method_not_allowed",
            None,
        ),
        case(
            "DELETE",
            with_method("DELETE", MULTI_FRAME),
            405,
            "method_not_allowed",
            None,
        ),
        case(
            "an unknown method",
            with_method("BREW", TWO_VIEW),
            405,
            "method_not_allowed",
            None,
        ),
        case(
            "Accept without JSON",
            Request::post(TWO_VIEW)
                .header(header::CONTENT_TYPE, "application/json")
                .header(header::ACCEPT, "text/csv")
                .body(Body::from(ok()))
                .expect("request"),
            406,
            "not_acceptable",
            None,
        ),
        case(
            "a body that stalls",
            post(
                TWO_VIEW,
                Body::new(Stalled(Some(Bytes::from_static(b"{\"x1\": [[1, 2]")))),
            ),
            408,
            "request_timeout",
            None,
        ),
        case(
            "unknown route",
            post("/v1/three-view", "{}"),
            404,
            "not_found",
            None,
        ),
    ]
}

#[tokio::test]
async fn every_bad_request_gets_its_status_and_code() {
    // A short body timeout so the stalled body is answered quickly; the other bodies are in memory.
    let (app, state) = build(&Config {
        body_timeout_ms: 200,
        ..config()
    });
    let cases = catalogue();
    assert!(cases.len() >= 40, "the catalogue has {} cases", cases.len());
    for Case {
        name,
        request,
        status,
        code,
        path,
    } in cases
    {
        let answer = send(&app, request).await;
        let got: Value = serde_json::from_slice(&answer.body).unwrap_or(Value::Null);
        let text: String = answer.text().chars().take(300).collect();
        assert_eq!(
            (answer.status, got["error"]["code"].as_str()),
            (status, Some(code)),
            "{name}: {text}"
        );
        let error = answer.expect_error(status, code);
        if name.starts_with("duplicate") {
            assert!(
                error["message"]
                    .as_str()
                    .is_some_and(|m| m.contains("duplicate field")),
                "{name}: {error}"
            );
        }
        match path {
            Some(p) => assert_eq!(error["path"], p, "{name}: {error}"),
            None if status != StatusCode::UNPROCESSABLE_ENTITY => {
                assert!(error.get("path").is_none(), "{name}: {error}")
            }
            None => {}
        }
    }
    assert!(
        state.pool().has_room() && state.pool().running() == 0,
        "no refused request holds a place in the pool"
    );
}
