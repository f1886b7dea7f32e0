//! openapi/openapi.yaml against the running app: it parses, documents exactly the served routes and
//! error codes, and its example requests succeed with responses that validate against its schemas.

mod common;
mod schema;

use axum::http::{Method, StatusCode};
use common::{build, config, post_json, repo_file, send};
use multibody::api::ErrorCode;
use multibody::server::error::status_of;
use multibody::server::served_routes;
use serde_json::Value;
use std::collections::BTreeSet;

fn spec() -> Value {
    let text = String::from_utf8(repo_file("openapi/openapi.yaml")).expect("UTF-8");
    serde_norway::from_str(&text).expect("openapi.yaml parses")
}

const ALL_CODES: [ErrorCode; 15] = [
    ErrorCode::MalformedJson,
    ErrorCode::UnsupportedMediaType,
    ErrorCode::PayloadTooLarge,
    ErrorCode::TooCostly,
    ErrorCode::InvalidInput,
    ErrorCode::TooFewPoints,
    ErrorCode::DegenerateInput,
    ErrorCode::Overloaded,
    ErrorCode::DeadlineExceeded,
    ErrorCode::RequestTimeout,
    ErrorCode::Unauthorized,
    ErrorCode::NotAcceptable,
    ErrorCode::NotFound,
    ErrorCode::MethodNotAllowed,
    ErrorCode::Internal,
];

fn code_name(code: ErrorCode) -> String {
    serde_json::to_value(code)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .expect("codes serialise as strings")
}

/// Follow a `$ref` in the spec (or return the node itself).
fn deref<'a>(spec: &'a Value, node: &'a Value) -> &'a Value {
    match node
        .get("$ref")
        .and_then(Value::as_str)
        .and_then(|r| r.strip_prefix('#'))
    {
        Some(pointer) => spec
            .pointer(pointer)
            .unwrap_or_else(|| panic!("dangling $ref {pointer}")),
        None => node,
    }
}

/// The example values of a media-type object, `externalValue`s loaded relative to openapi/.
fn examples(media: &Value) -> Vec<(String, Value)> {
    let mut out: Vec<(String, Value)> = media
        .get("example")
        .map(|e| ("example".into(), e.clone()))
        .into_iter()
        .collect();
    for (name, ex) in media
        .get("examples")
        .and_then(Value::as_object)
        .into_iter()
        .flatten()
    {
        let value = match (
            ex.get("value"),
            ex.get("externalValue").and_then(Value::as_str),
        ) {
            (Some(v), _) => v.clone(),
            (None, Some(file)) => {
                let path = file
                    .strip_prefix("../")
                    .expect("external examples live beside openapi/");
                serde_json::from_slice(&repo_file(path)).expect("external example is JSON")
            }
            (None, None) => panic!("example {name} has no value"),
        };
        out.push((name.clone(), value));
    }
    out
}

#[test]
fn it_is_openapi_3_1_with_exactly_the_served_routes() {
    let spec = spec();
    assert_eq!(spec["openapi"], "3.1.0");
    let documented: BTreeSet<(String, String)> = spec["paths"]
        .as_object()
        .expect("paths")
        .iter()
        .flat_map(|(path, item)| {
            item.as_object()
                .into_iter()
                .flatten()
                .map(move |(m, _)| (m.to_uppercase(), path.clone()))
        })
        .collect();
    let served: BTreeSet<(String, String)> = served_routes(&config())
        .into_iter()
        .map(|(m, p)| (m.as_str().to_owned(), p.to_owned()))
        .collect();
    assert_eq!(documented, served);
}

#[test]
fn error_codes_and_their_statuses_are_documented() {
    let spec = spec();
    let code_schema = &spec["components"]["schemas"]["ErrorCode"];
    let documented: BTreeSet<String> = code_schema["enum"]
        .as_array()
        .expect("enum")
        .iter()
        .filter_map(|c| c.as_str().map(str::to_owned))
        .collect();
    let actual: BTreeSet<String> = ALL_CODES.iter().map(|&c| code_name(c)).collect();
    assert_eq!(documented, actual);
    let description = code_schema["description"]
        .as_str()
        .expect("description")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    for code in ALL_CODES {
        let entry = format!("{} {}", code_name(code), status_of(code).as_u16());
        assert!(
            description.contains(&entry),
            "ErrorCode description lacks {entry:?}"
        );
    }
}

#[test]
fn error_examples_match_their_status_and_schema() {
    let spec = spec();
    let error_schema = &spec["components"]["schemas"]["Error"];
    let mut seen = BTreeSet::new();
    for (path, item) in spec["paths"].as_object().expect("paths") {
        for (method, op) in item.as_object().into_iter().flatten() {
            for (status, response) in op["responses"].as_object().expect("responses") {
                let Some(media) = deref(&spec, response)["content"].get("application/json") else {
                    continue;
                };
                if status.starts_with('2') {
                    continue;
                }
                for (name, example) in examples(media) {
                    let at = format!("{method} {path} {status} {name}");
                    schema::check(&spec, error_schema, &example, "$")
                        .unwrap_or_else(|e| panic!("{at}: {e}"));
                    let code: ErrorCode = serde_json::from_value(example["error"]["code"].clone())
                        .expect("a real code");
                    assert_eq!(status_of(code).as_str(), status, "{at}");
                    seen.insert(code_name(code));
                }
            }
        }
    }
    let unseen: Vec<String> = ALL_CODES
        .iter()
        .map(|&c| code_name(c))
        .filter(|c| !seen.contains(c) && c != "not_found")
        .collect();
    assert!(
        unseen.is_empty(),
        "codes without an example on any operation: {unseen:?}"
    );
    assert!(spec["components"]["responses"]["NotFound"].is_object());
}

/// A response with its (varying) timings removed.
fn without_timings(mut response: Value) -> Value {
    response["timings_ms"] = Value::Null;
    response
}

/// Same shape and integers, floats within 1e-9 (relative to max(1, |x|)): release and dev builds
/// may round the last bits differently.
fn close(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) if !(x.is_f64() || y.is_f64()) => x == y,
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1.0)
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| close(x, y))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| close(v, w)))
        }
        _ => a == b,
    }
}

/// Every example request of every POST operation succeeds in-process, every success response (served
/// and documented) validates against the documented schema, and the documented response of each
/// example is what the service answers today (timings aside).
#[tokio::test]
async fn example_requests_succeed_and_responses_match_the_schemas() {
    let spec = spec();
    let (app, _) = build(&config());
    let mut tried = 0;
    for (path, method) in served_routes(&config())
        .into_iter()
        .filter(|(m, _)| m == Method::POST)
        .map(|(m, p)| (p, m))
    {
        let op = &spec["paths"][path][method.as_str().to_lowercase()];
        let request_media = &deref(&spec, &op["requestBody"])["content"]["application/json"];
        let response_media = &deref(&spec, &op["responses"]["200"])["content"]["application/json"];
        let request_schema = &request_media["schema"];
        let response_schema = &response_media["schema"];
        let documented: Vec<(String, Value)> = examples(response_media);
        for (name, example) in &documented {
            schema::check(&spec, response_schema, example, "$")
                .unwrap_or_else(|e| panic!("{path} response {name}: {e}"));
        }
        for (name, example) in examples(request_media) {
            schema::check(&spec, request_schema, &example, "$")
                .unwrap_or_else(|e| panic!("{path} request {name}: {e}"));
            let answer = send(&app, post_json(path, example.to_string())).await;
            assert_eq!(
                answer.status,
                StatusCode::OK,
                "{path} {name}: {}",
                answer.text()
            );
            let served = answer.json();
            schema::check(&spec, response_schema, &served, "$")
                .unwrap_or_else(|e| panic!("{path} {name}: {e}"));
            let (_, stored) = documented
                .iter()
                .find(|(n, _)| *n == name)
                .unwrap_or_else(|| panic!("no response for {name}"));
            let (served, stored) = (without_timings(served), without_timings(stored.clone()));
            assert!(
                close(&served, &stored),
                "{path} {name}: the stored response is stale, run examples/regenerate.sh"
            );
            tried += 1;
        }
    }
    assert!(tried >= 2, "only {tried} example requests");
}

#[tokio::test]
async fn get_routes_answer_with_their_documented_media_types() {
    let spec = spec();
    let (app, _) = build(&config());
    for (method, path) in served_routes(&config())
        .into_iter()
        .filter(|(m, _)| m == Method::GET)
    {
        let answer = send(&app, common::get(path)).await;
        let ok = &deref(&spec, &spec["paths"][path]["get"]["responses"]["200"])["content"];
        let content_type = answer.headers["content-type"].to_str().expect("ASCII");
        let essence = content_type.split(';').next().unwrap_or_default();
        let media = ok
            .get(essence)
            .unwrap_or_else(|| panic!("{method} {path}: {content_type} undocumented"));
        if essence == "application/json" {
            schema::check(&spec, &media["schema"], &answer.json(), "$")
                .unwrap_or_else(|e| panic!("{path}: {e}"));
        }
    }
}
