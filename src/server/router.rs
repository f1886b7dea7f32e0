//! The application: routes, their middleware, and the state behind them.

use super::auth::{require_bearer, Token};
use super::config::Config;
use super::layers;
use super::ops;
use super::solve;
use super::state::AppState;
use axum::extract::DefaultBodyLimit;
use axum::middleware::{from_fn, from_fn_with_state};
use axum::routing::{get, post};
use axum::Router;
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};

/// Every route the service serves, as (method, path): the OpenAPI test checks each is documented.
pub const ROUTES: [(&str, &str); 5] = [
    ("post", "/v1/two-view"),
    ("get", "/healthz"),
    ("get", "/readyz"),
    ("get", "/metrics"),
    ("get", "/openapi.yaml"),
];

/// The router for `config`, and the state it shares (for metrics and tests).
pub fn app(config: &Config) -> (Router, AppState) {
    let state = AppState::new(config);
    let mut v1 = Router::new()
        .route("/v1/two-view", post(solve::two_view))
        .route_layer(RequestBodyLimitLayer::new(config.max_body_bytes))
        .route_layer(DefaultBodyLimit::disable());
    if let Some(token) = &config.api_token {
        v1 = v1.route_layer(from_fn_with_state(Token::new(token), require_bearer));
    }
    let mut router = Router::new()
        .merge(v1)
        .route("/healthz", get(ops::healthz))
        .route("/readyz", get(ops::readyz))
        .route("/metrics", get(ops::metrics))
        .route("/openapi.yaml", get(ops::openapi))
        .fallback(ops::not_found)
        .layer(from_fn(layers::json_errors))
        .layer(from_fn_with_state(state.clone(), layers::record_metrics))
        .with_state(state.clone());
    router = router
        .layer(layers::compression())
        .layer(PropagateRequestIdLayer::new(layers::REQUEST_ID.clone()))
        .layer(layers::trace())
        .layer(SetRequestIdLayer::new(layers::REQUEST_ID.clone(), MakeRequestUuid));
    if let Some(cors) = layers::cors(&config.cors_origins) {
        router = router.layer(cors);
    }
    (router, state)
}
