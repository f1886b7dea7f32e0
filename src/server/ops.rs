//! Operational endpoints: liveness, readiness, metrics and the OpenAPI document.

use super::error::ErrorResponse;
use super::state::AppState;
use crate::api::{ApiError, ErrorCode};
use axum::extract::State;
use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};

/// The checked-in OpenAPI 3.1 document, embedded at build time.
pub const OPENAPI_YAML: &str = include_str!("../../openapi/openapi.yaml");

/// `GET /healthz`: the process is alive.
pub async fn healthz() -> Response {
    json_static(r#"{"status":"ok"}"#)
}

/// `GET /readyz`: 200 while the solve pool has room for another request, else 503 `overloaded`.
pub async fn readyz(State(state): State<AppState>) -> Response {
    if state.pool().has_room() {
        json_static(r#"{"status":"ready"}"#)
    } else {
        ErrorResponse(ApiError::new(
            ErrorCode::Overloaded,
            "the solve queue is full",
        ))
        .into_response()
    }
}

/// `GET /metrics`: Prometheus text exposition.
pub async fn metrics(State(state): State<AppState>) -> Response {
    let text = state.metrics().render(state.pool());
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/plain; version=0.0.4; charset=utf-8"),
        )],
        text,
    )
        .into_response()
}

/// `GET /openapi.yaml`.
pub async fn openapi() -> Response {
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/yaml"),
        )],
        OPENAPI_YAML,
    )
        .into_response()
}

/// 404 `not_found` for every path no route serves.
pub async fn not_found() -> Response {
    ErrorResponse(ApiError::new(
        ErrorCode::NotFound,
        "no such route; see GET /openapi.yaml",
    ))
    .into_response()
}

fn json_static(body: &'static str) -> Response {
    (
        [(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        )],
        body,
    )
        .into_response()
}
