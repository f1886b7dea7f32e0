//! The request-body extractor of the `/v1/*` endpoints: checks `Content-Type` (415), then reads the body
//! (413 past the limit). JSON parsing itself is the api's job; `Accept` is [`super::negotiate`]'s.

use super::error::ErrorResponse;
use crate::api::{ApiError, ErrorCode};
use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{header, HeaderMap, StatusCode};

/// The raw bytes of a request that declared `application/json`.
#[derive(Debug)]
pub struct JsonBody(pub Bytes);

impl<S: Send + Sync> FromRequest<S> for JsonBody {
    type Rejection = ErrorResponse;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        check_content_type(req.headers())?;
        let bytes = Bytes::from_request(req, state).await.map_err(|rejection| {
            if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::new(
                    ErrorCode::PayloadTooLarge,
                    "the request body exceeds the size limit",
                )
            } else {
                ApiError::new(
                    ErrorCode::MalformedJson,
                    format!("could not read the request body: {rejection}"),
                )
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
        .map(|v| {
            v.split(';')
                .next()
                .unwrap_or("")
                .trim()
                .to_ascii_lowercase()
        });
    match essence.as_deref() {
        Some("application/json") => Ok(()),
        Some(other) => Err(ApiError::new(
            ErrorCode::UnsupportedMediaType,
            format!("content type must be application/json, got {other:?}"),
        )),
        None => Err(ApiError::new(
            ErrorCode::UnsupportedMediaType,
            "content type must be application/json, got none",
        )),
    }
}
