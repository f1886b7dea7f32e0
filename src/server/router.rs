//! The application: one table of routes (what the router serves is exactly what [`served_routes`]
//! lists), their middleware, and the state behind them.

use super::auth::{require_bearer, Token};
use super::config::Config;
use super::layers;
use super::ops;
use super::solve;
use super::state::AppState;
use super::timeouts;
use axum::extract::DefaultBodyLimit;
use axum::http::Method;
use axum::middleware::{from_fn, from_fn_with_state};
use axum::routing::{get, post, MethodRouter};
use axum::Router;
use tower_http::limit::RequestBodyLimitLayer;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};

/// (method, path, handler) of every route.
fn endpoints(config: &Config) -> Vec<(Method, &'static str, MethodRouter<AppState>)> {
    vec![
        (
            Method::POST,
            "/v1/two-view",
            v1(config, post(solve::two_view)),
        ),
        (
            Method::POST,
            "/v1/multi-frame",
            v1(config, post(solve::multi_frame)),
        ),
        (Method::GET, "/healthz", get(ops::healthz)),
        (Method::GET, "/readyz", get(ops::readyz)),
        (Method::GET, "/metrics", get(ops::metrics)),
        (Method::GET, "/openapi.yaml", get(ops::openapi)),
    ]
}

/// The middleware of `/v1/*`: bearer auth when a token is configured, then the body size limit, then
/// the body read timeout.
fn v1(config: &Config, route: MethodRouter<AppState>) -> MethodRouter<AppState> {
    let route: MethodRouter<AppState> = route.layer(from_fn_with_state(
        config.body_timeout(),
        timeouts::read_body_within,
    ));
    let route: MethodRouter<AppState> =
        route.layer(RequestBodyLimitLayer::new(config.max_body_bytes));
    let route: MethodRouter<AppState> = route.layer(DefaultBodyLimit::disable());
    match &config.api_token {
        Some(token) => route.layer(from_fn_with_state(Token::new(token), require_bearer)),
        None => route,
    }
}

/// (method, path) of every route the router for `config` serves.
pub fn served_routes(config: &Config) -> Vec<(Method, &'static str)> {
    endpoints(config)
        .into_iter()
        .map(|(method, path, _)| (method, path))
        .collect()
}

/// The router for `config`, and the state it shares (for metrics and tests).
pub fn app(config: &Config) -> (Router, AppState) {
    let state = AppState::new(config);
    let routes = endpoints(config)
        .into_iter()
        .fold(Router::new(), |r, (_, path, route)| r.route(path, route));
    let mut router = routes
        .fallback(ops::not_found)
        .layer(from_fn(layers::json_errors))
        .layer(from_fn_with_state(state.clone(), layers::record_metrics))
        .with_state(state.clone())
        .layer(layers::compression())
        .layer(PropagateRequestIdLayer::new(layers::REQUEST_ID.clone()))
        .layer(layers::trace())
        .layer(SetRequestIdLayer::new(
            layers::REQUEST_ID.clone(),
            MakeRequestUuid,
        ));
    if let Some(cors) = layers::cors(&config.cors_origins) {
        router = router.layer(cors);
    }
    (router, state)
}
