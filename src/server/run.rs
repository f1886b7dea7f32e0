//! Running the service: bind, serve HTTP/1.1 connections (with a header read timeout, which
//! `axum::serve` lacks) until SIGTERM/SIGINT, then let in-flight requests finish within their
//! deadline (and exit anyway after it).

use super::config::Config;
use super::router::app;
use super::shutdown;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::server::graceful::GracefulShutdown;
use hyper_util::service::TowerToHyperService;
use std::future::Future;
use std::time::Duration;
use tokio::net::TcpListener;

/// Pause after a failed accept (e.g. out of file descriptors) before trying again.
const ACCEPT_RETRY: Duration = Duration::from_millis(100);

/// Serve `config` until a shutdown signal, then wait for in-flight requests (their solves included)
/// to finish. Errors: the address cannot be bound.
pub async fn serve(config: Config) -> std::io::Result<()> {
    let listener = TcpListener::bind(config.addr).await?;
    serve_on(listener, &config, shutdown::signal()).await
}

/// Serve `config` on `listener` until `stop` completes; then accept no more connections, let open
/// ones finish the request they are on (and close) for at most the compute deadline plus its slack,
/// and return. Errors: the listener has no address.
pub async fn serve_on(
    listener: TcpListener,
    config: &Config,
    stop: impl Future<Output = ()>,
) -> std::io::Result<()> {
    let addr = listener.local_addr()?;
    let (router, _state) = app(config);
    tracing::info!(
        %addr,
        workers = config.worker_count(),
        queue = config.queue,
        deadline_ms = config.deadline_ms,
        header_timeout_ms = config.header_timeout_ms,
        body_timeout_ms = config.body_timeout_ms,
        auth = config.api_token.is_some(),
        "listening"
    );
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(config.header_timeout());
    let graceful = GracefulShutdown::new();
    let mut stop = std::pin::pin!(stop);
    loop {
        let stream = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => stream,
                Err(e) => {
                    tracing::warn!(error = %e, "accept failed");
                    tokio::time::sleep(ACCEPT_RETRY).await;
                    continue;
                }
            },
            () = &mut stop => break,
        };
        let connection = graceful.watch(http.serve_connection(
            TokioIo::new(stream),
            TowerToHyperService::new(router.clone()),
        ));
        tokio::spawn(async move {
            if let Err(e) = connection.await {
                tracing::debug!(error = %e, "connection closed with an error");
            }
        });
    }
    drop(listener);
    // Every in-flight solve is answered by its deadline plus slack (counted from its admission, so
    // at most that long from now); connections still open after that (e.g. a client still sending a
    // body) do not hold the exit.
    let grace = config.deadline() + crate::deadline::slack(config.deadline());
    match tokio::time::timeout(grace, graceful.shutdown()).await {
        Ok(()) => tracing::info!("shut down cleanly"),
        Err(_) => tracing::warn!(
            grace_ms = grace.as_millis() as u64,
            "connections still open after the solve deadline and its slack: exiting anyway"
        ),
    }
    Ok(())
}
