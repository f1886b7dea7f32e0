//! The request-body extractor of the `/v1/*` endpoints: checks `Accept` (406) and `Content-Type` (415),
//! then reads the body (413 past the limit). JSON parsing itself is the api's job.

use super::error::ErrorResponse;
use crate::api::{ApiError, ErrorCode};
use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{header, HeaderMap, StatusCode};

/// The raw bytes of a request that declared `application/json` and accepts a JSON answer.
#[derive(Debug)]
pub struct JsonBody(pub Bytes);

impl<S: Send + Sync> FromRequest<S> for JsonBody {
    type Rejection = ErrorResponse;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        check_accept(req.headers())?;
        check_content_type(req.headers())?;
        let bytes = Bytes::from_request(req, state).await.map_err(|rejection| {
            if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::new(ErrorCode::PayloadTooLarge, "the request body exceeds the size limit")
            } else {
                ApiError::new(ErrorCode::MalformedJson, format!("could not read the request body: {rejection}"))
            }
        })?;
        Ok(Self(bytes))
    }
}

/// 415 unless the content type is `application/json` (parameters such as charset allowed).
fn check_content_type(headers: &HeaderMap) -> Result<(), ApiError> {
    let essence = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .map(|v| v.split(';').next().unwrap_or("").trim().to_ascii_lowercase());
    match essence.as_deref() {
        Some("application/json") => Ok(()),
        Some(other) => Err(ApiError::new(
            ErrorCode::UnsupportedMediaType,
            format!("content type must be application/json, got {other:?}"),
        )),
        None => Err(ApiError::new(ErrorCode::UnsupportedMediaType, "content type must be application/json, got none")),
    }
}

/// 406 when an `Accept` header is present and none of its media ranges admits `application/json`.
fn check_accept(headers: &HeaderMap) -> Result<(), ApiError> {
    let values: Vec<&str> = headers.get_all(header::ACCEPT).iter().filter_map(|v| v.to_str().ok()).collect();
    if values.is_empty() || values.iter().flat_map(|v| v.split(',')).any(admits_json) {
        return Ok(());
    }
    Err(ApiError::new(ErrorCode::NotAcceptable, "responses are application/json; the Accept header excludes it"))
}

/// Whether one media range (e.g. `application/*;q=0.5`) admits `application/json` with q > 0.
fn admits_json(range: &str) -> bool {
    let mut parts = range.split(';');
    let media = parts.next().unwrap_or("").trim().to_ascii_lowercase();
    let zero_q = parts.any(|p| {
        let p = p.trim().to_ascii_lowercase();
        p.strip_prefix("q=").is_some_and(|q| q.trim().parse::<f64>().is_ok_and(|q| q <= 0.0))
    });
    !zero_q && matches!(media.as_str(), "*/*" | "application/*" | "application/json")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn media_ranges() {
        assert!(admits_json("application/json"));
        assert!(admits_json(" Application/JSON; charset=utf-8"));
        assert!(admits_json("*/*;q=0.1"));
        assert!(admits_json("application/*"));
        assert!(!admits_json("application/json;q=0"));
        assert!(!admits_json("text/html"));
        assert!(!admits_json("application/jsonx"));
    }
}
