//! Slow clients: the whole body of a `/v1/*` request must arrive within the body timeout, else 408
//! `request_timeout`. (Headers have their own timeout, hyper's, set where connections are served.)
//! Either way a slow client never holds a solve worker: a solve is admitted only once its body is in.

use super::error::ErrorResponse;
use crate::api::{ApiError, ErrorCode};
use axum::body::Body;
use axum::extract::{Request, State};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use http_body_util::{BodyExt, LengthLimitError};
use std::time::Duration;

/// Middleware: read the body within `timeout`, then pass the request on with the body in memory.
/// It runs inside the body size limit, whose error it answers as 413 like the extractor would.
pub async fn read_body_within(
    State(timeout): State<Duration>,
    request: Request,
    next: Next,
) -> Response {
    let (parts, body) = request.into_parts();
    match tokio::time::timeout(timeout, body.collect()).await {
        Ok(Ok(collected)) => {
            next.run(Request::from_parts(parts, Body::from(collected.to_bytes())))
                .await
        }
        Ok(Err(e)) if is_length_limit(&e) => ErrorResponse(ApiError::new(
            ErrorCode::PayloadTooLarge,
            "the request body exceeds the size limit",
        ))
        .into_response(),
        Ok(Err(e)) => ErrorResponse(ApiError::new(
            ErrorCode::MalformedJson,
            format!("could not read the request body: {e}"),
        ))
        .into_response(),
        Err(_) => {
            let message = format!(
                "the request body did not arrive within {} ms",
                timeout.as_millis()
            );
            let mut response =
                ErrorResponse(ApiError::new(ErrorCode::RequestTimeout, message)).into_response();
            // The rest of the body may still be on its way; the connection cannot be reused.
            response.headers_mut().insert(
                axum::http::header::CONNECTION,
                axum::http::HeaderValue::from_static("close"),
            );
            response
        }
    }
}

/// Whether a body error is (caused by) the size limit.
fn is_length_limit(e: &axum::Error) -> bool {
    let mut source: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(err) = source {
        if err.is::<LengthLimitError>() {
            return true;
        }
        source = err.source();
    }
    false
}
