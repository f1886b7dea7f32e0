//! The one error type of the JSON contract: `{"error": {"code", "message", "path"}}`.

use crate::solve_error::SolveError;
use serde::{Deserialize, Serialize};

/// Stable machine-readable error codes (DESIGN.md §2). The HTTP status of each is chosen in `server`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorCode {
    /// The body is not syntactically valid JSON.
    MalformedJson,
    /// The request's content type is not application/json.
    UnsupportedMediaType,
    /// The body exceeds the configured limit.
    PayloadTooLarge,
    /// The request's estimated memory is over the per-request budget (the message names the
    /// dimension to reduce).
    TooCostly,
    /// Well-formed JSON with wrong shapes, types, lengths, values or unknown fields.
    InvalidInput,
    /// Not enough points for the requested (or maximum) number of motions.
    TooFewPoints,
    /// The points cannot determine any motion (identical, collinear, rank deficient).
    DegenerateInput,
    /// The solve queue is full; retry later.
    Overloaded,
    /// The solve did not finish within the compute deadline.
    DeadlineExceeded,
    /// The request body did not arrive within the body timeout (a slow or stalled client).
    RequestTimeout,
    /// Missing or wrong bearer token.
    Unauthorized,
    /// The requested response media type is not offered.
    NotAcceptable,
    /// No such route.
    NotFound,
    /// The route exists but not for this method.
    MethodNotAllowed,
    /// A bug: must never happen.
    Internal,
}

/// An error as the contract returns it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[error("{code:?}: {message}")]
pub struct ApiError {
    /// Stable code.
    pub code: ErrorCode,
    /// What was wrong, for a human.
    pub message: String,
    /// Where in the request, e.g. `x2[17][0]`, when it applies.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub path: Option<String>,
}

/// The JSON body of an error response.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ErrorBody {
    /// The error.
    pub error: ApiError,
}

impl From<SolveError> for ApiError {
    fn from(e: SolveError) -> Self {
        let message = e.to_string();
        match e {
            SolveError::InvalidInput { path, .. } => ApiError {
                code: ErrorCode::InvalidInput,
                message,
                path,
            },
            SolveError::TooFewPoints { path, .. } => ApiError {
                code: ErrorCode::TooFewPoints,
                message,
                path: Some(path.into()),
            },
            SolveError::IncompleteTracks { path, .. } => ApiError {
                code: ErrorCode::InvalidInput,
                message,
                path: Some(path),
            },
            SolveError::Degenerate(_) => ApiError::new(ErrorCode::DegenerateInput, message),
            SolveError::DeadlineExceeded(_) => ApiError::new(ErrorCode::DeadlineExceeded, message),
        }
    }
}

impl ApiError {
    /// An error without a path.
    pub fn new(code: ErrorCode, message: impl Into<String>) -> Self {
        Self {
            code,
            message: message.into(),
            path: None,
        }
    }

    /// An `invalid_input` error at `path`.
    pub fn invalid_at(path: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            code: ErrorCode::InvalidInput,
            message: message.into(),
            path: Some(path.into()),
        }
    }

    /// The error wrapped as the response body.
    pub fn body(&self) -> ErrorBody {
        ErrorBody {
            error: self.clone(),
        }
    }
}

/// Parse a JSON request body into `T`: syntax errors are `malformed_json`; well-formed JSON of the wrong
/// shape is `invalid_input` with the path of the offending field (e.g. `x2[17][0]`).
pub fn parse_json<T: serde::de::DeserializeOwned>(body: &[u8]) -> Result<T, ApiError> {
    // JSON is UTF-8, which skipping a string does not check.
    std::str::from_utf8(body).map_err(|e| {
        ApiError::new(
            ErrorCode::MalformedJson,
            format!("malformed JSON: the body is not UTF-8 ({e})"),
        )
    })?;
    // A valid body is parsed once, without tracking the path (a third of the parse of a large
    // body); only a body that fails is parsed again to say what is wrong and where.
    if let Ok(parsed) = serde_json::from_slice::<T>(body) {
        return Ok(parsed);
    }
    // Syntax first (cheap, allocation-free), so a syntax error is reported as such even when the JSON
    // before it already has the wrong shape.
    serde_json::from_slice::<serde::de::IgnoredAny>(body)
        .map_err(|e| ApiError::new(ErrorCode::MalformedJson, format!("malformed JSON: {e}")))?;
    let mut de = serde_json::Deserializer::from_slice(body);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        ApiError {
            code: ErrorCode::InvalidInput,
            message: e.into_inner().to_string(),
            path: (path != ".").then_some(path),
        }
    })
}
