//! `multibody._native`: the multibody solver as a Python extension module (PyO3), behind the Python
//! package `multibody` (clients/python/src/multibody), which is the only intended caller.
//!
//! Each solve takes the request's small fields as the JSON of the contract (points left empty), read by
//! the library's own parser ([`api::parse_json`]), so option names, defaults and error paths are the
//! HTTP service's; the points come as numpy arrays and are copied once into the request. The solve runs
//! with the GIL released, and the answer is the response's JSON text, the bytes the service would send.
//! Errors raise [`NativeError`] with the contract's `(code, message, path)`; the Python side turns them
//! into its `MultibodyError` classes.

use multibody::api::multi_frame::{self, MultiFrameRequest, MultiFrameResponse};
use multibody::api::two_view::{self, TwoViewRequest, TwoViewResponse};
use multibody::api::{self, ApiError, ErrorCode, Limits};
use multibody::deadline::Deadline;
use multibody::plot;
use numpy::{PyReadonlyArray2, PyReadonlyArray3};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

create_exception!(
    _native,
    NativeError,
    PyException,
    "A contract error: args are (code, message, path), e.g. (\"invalid_input\", \"...\", \"x2[3][0]\")."
);

/// Solves running now without the GIL, and the most that ran at once since [`take_peak_solves`].
static IN_FLIGHT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

/// Counts one solve in [`IN_FLIGHT`] (and [`PEAK`]) while it lives.
struct InFlight;

impl InFlight {
    fn enter() -> Self {
        let now = IN_FLIGHT.fetch_add(1, Ordering::SeqCst) + 1;
        PEAK.fetch_max(now, Ordering::SeqCst);
        InFlight
    }
}

impl Drop for InFlight {
    fn drop(&mut self) {
        IN_FLIGHT.fetch_sub(1, Ordering::SeqCst);
    }
}

/// The Python exception for a contract error.
fn raise(error: ApiError) -> PyErr {
    let code = serde_json::to_value(error.code)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_else(|| "internal".to_owned());
    NativeError::new_err((code, error.message, error.path))
}

/// `internal`: something that must not happen (a panic in the solver, a response that does not
/// serialise).
fn internal(what: impl std::fmt::Display) -> ApiError {
    ApiError::new(ErrorCode::Internal, format!("internal error: {what}"))
}

/// The deadline `ms` milliseconds from now (none when absent); `invalid_input` at `deadline_ms` unless
/// it is a positive finite number.
fn deadline(ms: Option<f64>) -> Result<Deadline, ApiError> {
    match ms {
        None => Ok(Deadline::none()),
        Some(ms) if ms.is_finite() && ms > 0.0 => {
            Ok(Deadline::after(Duration::from_secs_f64(ms / 1e3)))
        }
        Some(ms) => Err(ApiError::invalid_at(
            "deadline_ms",
            format!("deadline_ms must be a positive number of milliseconds, got {ms}"),
        )),
    }
}

/// An (N, 2) array as points; `invalid_input` at `name` for another shape.
fn points(name: &str, array: &PyReadonlyArray2<'_, f64>) -> Result<Vec<[f64; 2]>, ApiError> {
    let view = array.as_array();
    if view.ncols() != 2 {
        return Err(ApiError::invalid_at(
            name,
            format!("{name} must have shape (N, 2), not {:?}", view.shape()),
        ));
    }
    Ok(view.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

/// An (F, P, 2) array as trajectories, a point with a NaN coordinate missing (`None`); `invalid_input`
/// at `frames` for another shape.
fn tracks(array: &PyReadonlyArray3<'_, f64>) -> Result<Vec<Vec<Option<[f64; 2]>>>, ApiError> {
    let view = array.as_array();
    if view.shape()[2] != 2 {
        return Err(ApiError::invalid_at(
            "frames",
            format!("frames must have shape (F, P, 2), not {:?}", view.shape()),
        ));
    }
    Ok(view
        .outer_iter()
        .map(|frame| {
            frame
                .rows()
                .into_iter()
                .map(|r| (!(r[0].is_nan() || r[1].is_nan())).then_some([r[0], r[1]]))
                .collect()
        })
        .collect())
}

/// Run `solve` without the GIL, counted in [`IN_FLIGHT`]; a panic becomes `internal`.
fn detached<T: Send>(
    py: Python<'_>,
    solve: impl FnOnce() -> Result<T, ApiError> + Send,
) -> Result<T, ApiError> {
    py.detach(|| {
        let _counted = InFlight::enter();
        catch_unwind(AssertUnwindSafe(solve)).unwrap_or_else(|panic| {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "the solver panicked".to_owned());
            Err(internal(what))
        })
    })
}

/// The request's small fields, parsed by the contract's parser; a parse error's " at line L column C"
/// is dropped, for it points into JSON the caller never saw (the path names the field).
fn parse_fields<T: serde::de::DeserializeOwned>(json: &[u8]) -> Result<T, ApiError> {
    api::parse_json(json).map_err(|mut error| {
        if let Some(at) = error.message.rfind(" at line ") {
            error.message.truncate(at);
        }
        error
    })
}

/// The response's JSON text.
fn json(response: &impl serde::Serialize) -> Result<String, ApiError> {
    serde_json::to_string(response).map_err(internal)
}

/// Solve a two-view request in-process: `request` is its JSON without the points (`"x1": []`,
/// `"x2": []`), `x1`, `x2` the (N, 2) points; returns the response JSON. Raises `NativeError`.
#[pyfunction]
#[pyo3(signature = (request, x1, x2, deadline_ms=None))]
fn solve_two_view(
    py: Python<'_>,
    request: &[u8],
    x1: PyReadonlyArray2<'_, f64>,
    x2: PyReadonlyArray2<'_, f64>,
    deadline_ms: Option<f64>,
) -> PyResult<String> {
    let prepared = (|| {
        let mut request: TwoViewRequest = parse_fields(request)?;
        request.x1 = points("x1", &x1)?;
        request.x2 = points("x2", &x2)?;
        Ok((request, deadline(deadline_ms)?))
    })();
    let (request, deadline) = prepared.map_err(raise)?;
    detached(py, move || {
        json(&two_view::solve(&request, &Limits::default(), deadline)?)
    })
    .map_err(raise)
}

/// Solve a multi-frame request in-process: `request` is its JSON without the trajectories
/// (`"frames": []`), `frames` the (F, P, 2) trajectories with NaN where a track is not seen; returns
/// the response JSON. Raises `NativeError`.
#[pyfunction]
#[pyo3(signature = (request, frames, deadline_ms=None))]
fn solve_multi_frame(
    py: Python<'_>,
    request: &[u8],
    frames: PyReadonlyArray3<'_, f64>,
    deadline_ms: Option<f64>,
) -> PyResult<String> {
    let prepared = (|| {
        let mut request: MultiFrameRequest = parse_fields(request)?;
        request.frames = tracks(&frames)?;
        Ok((request, deadline(deadline_ms)?))
    })();
    let (request, deadline) = prepared.map_err(raise)?;
    detached(py, move || {
        json(&multi_frame::solve(&request, &Limits::default(), deadline)?)
    })
    .map_err(raise)
}

/// The picture `multibody plot` draws (SVG text) for a two-view request (JSON without the points, and
/// the points) and its response (JSON). Raises `NativeError` (`invalid_input`) when they do not match.
#[pyfunction]
fn plot_two_view(
    request: &[u8],
    x1: PyReadonlyArray2<'_, f64>,
    x2: PyReadonlyArray2<'_, f64>,
    response: &[u8],
) -> PyResult<String> {
    (|| {
        let mut request: TwoViewRequest = parse_fields(request)?;
        request.x1 = points("x1", &x1)?;
        request.x2 = points("x2", &x2)?;
        let response: TwoViewResponse = api::parse_json(response)?;
        plot::two_view::svg(&request, &response)
            .map_err(|e| ApiError::new(ErrorCode::InvalidInput, e.0))
    })()
    .map_err(raise)
}

/// The picture `multibody plot` draws (SVG text) for a multi-frame request (JSON without the
/// trajectories, and the trajectories) and its response (JSON). Raises `NativeError`.
#[pyfunction]
fn plot_multi_frame(
    request: &[u8],
    frames: PyReadonlyArray3<'_, f64>,
    response: &[u8],
) -> PyResult<String> {
    (|| {
        let mut request: MultiFrameRequest = parse_fields(request)?;
        request.frames = tracks(&frames)?;
        let response: MultiFrameResponse = api::parse_json(response)?;
        plot::multi_frame::svg(&request, &response)
            .map_err(|e| ApiError::new(ErrorCode::InvalidInput, e.0))
    })()
    .map_err(raise)
}

/// The most solves that ran at once without the GIL since the last call (then reset to those running
/// now). For the test that the GIL is released.
#[pyfunction]
fn take_peak_solves() -> usize {
    PEAK.swap(IN_FLIGHT.load(Ordering::SeqCst), Ordering::SeqCst)
}

/// The module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("NativeError", m.py().get_type::<NativeError>())?;
    m.add_function(wrap_pyfunction!(solve_two_view, m)?)?;
    m.add_function(wrap_pyfunction!(solve_multi_frame, m)?)?;
    m.add_function(wrap_pyfunction!(plot_two_view, m)?)?;
    m.add_function(wrap_pyfunction!(plot_multi_frame, m)?)?;
    m.add_function(wrap_pyfunction!(take_peak_solves, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
