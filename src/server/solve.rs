//! The one solve path shared by the `/v1/*` endpoints: admit to the pool (or 503), parse, admit by
//! estimated cost (or 413 `too_costly`), validate and solve off the async runtime under the compute
//! deadline, then answer JSON or, when the `Accept` header asks for it, the SVG picture (rendered on
//! the pool too).

use super::error::ErrorResponse;
use super::extract::JsonBody;
use super::negotiate::{Accepts, Format};
use super::state::AppState;
use crate::api::{self, ApiError, ErrorCode, Limits};
use crate::deadline::Deadline;
use crate::plot::{self, PlotError};
use axum::body::Bytes;
use axum::extract::State;
use axum::http::{header, HeaderValue};
use axum::response::{IntoResponse, Response};
use serde::de::DeserializeOwned;
use serde::Serialize;

/// `POST /v1/two-view`.
pub async fn two_view(
    State(state): State<AppState>,
    Accepts(format): Accepts,
    JsonBody(body): JsonBody,
) -> Response {
    solve(
        state,
        body,
        format,
        api::budget::admit_two_view,
        api::two_view::solve,
        plot::two_view::svg,
    )
    .await
}

/// `POST /v1/multi-frame`.
pub async fn multi_frame(
    State(state): State<AppState>,
    Accepts(format): Accepts,
    JsonBody(body): JsonBody,
) -> Response {
    solve(
        state,
        body,
        format,
        api::budget::admit_multi_frame,
        api::multi_frame::solve,
        plot::multi_frame::svg,
    )
    .await
}

/// Parse `body` as a `Q`, check its cost with `admit(request, body length, svg?, limits)`,
/// `run(request, limits, deadline)` it on the solve pool, and answer in `format` (the SVG drawn by
/// `draw(request, response)`).
pub async fn solve<Q, R>(
    state: AppState,
    body: Bytes,
    format: Format,
    admit: fn(&Q, usize, bool, &Limits) -> Result<(), ApiError>,
    run: fn(&Q, &Limits, Deadline) -> Result<R, ApiError>,
    draw: fn(&Q, &R) -> Result<String, PlotError>,
) -> Response
where
    Q: DeserializeOwned + 'static,
    R: Serialize + 'static,
{
    let Some(admission) = state.pool().try_admit() else {
        return ErrorResponse(ApiError::new(
            ErrorCode::Overloaded,
            "the solve queue is full; retry later",
        ))
        .into_response();
    };
    let Some(held) = state.bodies().try_hold(body.len()) else {
        return ErrorResponse(ApiError::new(
            ErrorCode::Overloaded,
            "the bodies of the requests in progress fill the memory set aside for them; retry later",
        ))
        .into_response();
    };
    let deadline = Deadline::after(state.deadline());
    let limits = state.limits().clone();
    let job = move || -> Result<Vec<u8>, ApiError> {
        let _held = held;
        deadline
            .check()
            .map_err(|e| ApiError::new(ErrorCode::DeadlineExceeded, e.to_string()))?;
        let request: Q = api::parse_json(&body)?;
        admit(&request, body.len(), format == Format::Svg, &limits)?;
        let response = run(&request, &limits, deadline)?;
        match format {
            Format::Json => serde_json::to_vec(&response).map_err(|e| {
                ApiError::new(
                    ErrorCode::Internal,
                    format!("could not serialise the response: {e}"),
                )
            }),
            Format::Svg => draw(&request, &response)
                .map(String::into_bytes)
                .map_err(|e| {
                    ApiError::new(
                        ErrorCode::Internal,
                        format!("could not draw the response: {e}"),
                    )
                }),
        }
    };
    // The solver checks its deadline in every long loop; should a step overrun anyway, the client
    // still gets its 504 on time, and the solve keeps its place in the pool until it returns.
    let answer_by = deadline
        .instant()
        .and_then(|at| at.checked_add(crate::deadline::slack(state.deadline())));
    let solved = state.pool().run(admission, job);
    let outcome = match answer_by {
        Some(at) => match tokio::time::timeout_at(at.into(), solved).await {
            Ok(outcome) => outcome,
            Err(_) => {
                tracing::warn!("a solve overran its deadline and slack: answered 504, it finishes in the background");
                Ok(Err(ApiError::new(
                    ErrorCode::DeadlineExceeded,
                    crate::deadline::DeadlineExceeded.to_string(),
                )))
            }
        },
        None => solved.await,
    };
    match outcome {
        Ok(Ok(bytes)) => {
            let content_type = HeaderValue::from_static(format.media_type());
            // The answer depends on Accept: caches must key on it.
            (
                [
                    (header::CONTENT_TYPE, content_type),
                    (header::VARY, HeaderValue::from_static("accept")),
                ],
                bytes,
            )
                .into_response()
        }
        Ok(Err(e)) => {
            if e.code == ErrorCode::Internal {
                tracing::error!(detail = %e.message, "internal error");
            }
            ErrorResponse(e).into_response()
        }
        Err(e) => {
            tracing::error!(error = ?e, "the solve panicked or its worker was lost");
            ErrorResponse(ApiError::new(
                ErrorCode::Internal,
                "the solve failed unexpectedly",
            ))
            .into_response()
        }
    }
}
