//! The one solve path shared by the `/v1/*` endpoints: admit to the pool (or 503), run the api's
//! parse-validate-solve function off the async runtime under the compute deadline, answer JSON.

use super::error::ErrorResponse;
use super::extract::JsonBody;
use super::state::AppState;
use crate::api::{ApiError, ErrorCode, Limits};
use crate::deadline::Deadline;
use axum::body::Bytes;
use axum::extract::State;
use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};
use serde::Serialize;

/// `POST /v1/two-view`.
pub async fn two_view(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    solve(state, body, crate::api::two_view::run).await
}

/// `POST /v1/multi-frame`.
pub async fn multi_frame(State(state): State<AppState>, JsonBody(body): JsonBody) -> Response {
    solve(state, body, crate::api::multi_frame::run).await
}

/// Run `run(body, limits, deadline)` on the solve pool and turn its result into the response.
pub async fn solve<R, F>(state: AppState, body: Bytes, run: F) -> Response
where
    F: Fn(&[u8], &Limits, Deadline) -> Result<R, ApiError> + Send + 'static,
    R: Serialize,
{
    let Some(admission) = state.pool().try_admit() else {
        return ErrorResponse(ApiError::new(ErrorCode::Overloaded, "the solve queue is full; retry later"))
            .into_response();
    };
    let deadline = Deadline::after(state.deadline());
    let limits = state.limits().clone();
    let job = move || -> Result<Vec<u8>, ApiError> {
        deadline.check().map_err(|e| ApiError::new(ErrorCode::DeadlineExceeded, e.to_string()))?;
        let response = run(&body, &limits, deadline)?;
        serde_json::to_vec(&response)
            .map_err(|e| ApiError::new(ErrorCode::Internal, format!("could not serialise the response: {e}")))
    };
    match state.pool().run(admission, job).await {
        Ok(Ok(json)) => ([(header::CONTENT_TYPE, HeaderValue::from_static("application/json"))], json).into_response(),
        Ok(Err(e)) => {
            if e.code == ErrorCode::Internal {
                tracing::error!(detail = %e.message, "internal error");
            }
            ErrorResponse(e).into_response()
        }
        Err(e) => {
            tracing::error!(error = ?e, "the solve panicked or its worker was lost");
            ErrorResponse(ApiError::new(ErrorCode::Internal, "the solve failed unexpectedly")).into_response()
        }
    }
}
