//! The JSON contract (DESIGN.md §2): serde request/response types and their validation, shared by the
//! CLI and the HTTP server. Nothing here does linear algebra; nothing here knows HTTP.

pub mod budget;
mod error;
pub mod multi_frame;
pub mod two_view;

pub use error::{parse_json, ApiError, ErrorBody, ErrorCode};

/// `invalid_input` at `path` unless an optional count is within min..=max.
pub(crate) fn check_range(
    path: &str,
    value: Option<usize>,
    min: usize,
    max: usize,
) -> Result<(), ApiError> {
    match value {
        Some(v) => Ok(crate::solve_error::SolveError::check_range(
            path, v, min, max,
        )?),
        None => Ok(()),
    }
}

/// The contract's name of an option value, as the CLI (clap) and JSON (serde, same renaming) read it,
/// e.g. `auto` or `seginit-lsa`.
pub fn contract_name(value: &impl clap::ValueEnum) -> String {
    value
        .to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_string())
}

/// An image size `[width, height]` in pixels.
pub type ImageSize = [f64; 2];

/// `invalid_input` at `path` unless both sides of an image size are finite and positive.
pub(crate) fn check_image_size(path: &str, size: &ImageSize) -> Result<(), ApiError> {
    match size.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
        Some(k) => Err(ApiError::invalid_at(
            format!("{path}[{k}]"),
            format!(
                "{path}[{k}] must be a positive number of pixels, got {}",
                size[k]
            ),
        )),
        None => Ok(()),
    }
}

/// Deserialise an optional field that, when present, must hold a value: `null` is refused (422 at the
/// field's path) rather than read as absent, as the OpenAPI schemas say.
pub(crate) fn present<'de, D: serde::Deserializer<'de>, T: serde::Deserialize<'de>>(
    d: D,
) -> Result<Option<T>, D::Error> {
    T::deserialize(d).map(Some)
}

/// Size limits applied by validation (the server sets them from its flags).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Limits {
    /// Most correspondences (two-view) or trajectories (multi-frame) per request.
    pub max_points: usize,
    /// Most frames x points in a multi-frame request.
    pub max_frame_points: usize,
    /// Most motions per request (never above the solvers' hard cap of 5).
    pub max_motions: usize,
    /// Per-request memory budget, bytes: the server refuses a request whose estimated peak memory
    /// ([`budget`]) is larger with 413 `too_costly`.
    pub max_request_bytes: u64,
    /// Threads each solve runs on (the service's `--threads-per-solve`): with more than one, a
    /// multi-frame solve's independent pieces can each hold a P x P affinity at once, and
    /// [`budget`] counts them.
    pub threads_per_solve: usize,
}

/// Default per-request memory budget, MiB: two workers' budgets (the Kubernetes manifests run two)
/// plus the process and the bodies of waiting requests fit a 1 GiB container.
pub const DEFAULT_MAX_REQUEST_MEMORY_MB: u64 = 256;

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_points: 100_000,
            max_frame_points: 2_000_000,
            max_motions: 5,
            max_request_bytes: DEFAULT_MAX_REQUEST_MEMORY_MB << 20,
            threads_per_solve: 1,
        }
    }
}
