//! The HTTP service (DESIGN.md §2): an axum app over the [`crate::api`] functions.
//!
//! One job per file: [`config`] (flags and env vars), [`router`] (routes and layers), [`solve`] (the
//! shared solve path behind `/v1/*`), [`negotiate`] (JSON or SVG by `Accept`), [`extract`] (content
//! type and body reading), [`pool`] (bounded solve queue off the async runtime), [`bodies`] (bounded
//! memory of the bodies in it), [`error`] (error code -> status and JSON body),
//! [`layers`] (JSON errors, metrics, request id, tracing, compression, CORS), [`auth`] (bearer token),
//! [`metrics`] (Prometheus text), [`ops`] (health, readiness, metrics, OpenAPI), [`logging`],
//! [`shutdown`] (signals), [`timeouts`] (slow request bodies) and [`run`] (binding, serving with the
//! header timeout, graceful shutdown).

pub mod auth;
pub mod bodies;
pub mod config;
pub mod error;
pub mod extract;
pub mod layers;
pub mod logging;
pub mod metrics;
pub mod negotiate;
pub mod ops;
pub mod pool;
pub mod router;
pub mod run;
pub mod shutdown;
pub mod solve;
pub mod state;
pub mod timeouts;

pub use config::{Config, LogFormat};
pub use router::{app, served_routes};
pub use run::{serve, serve_on};
pub use state::AppState;
