//! Running the service: bind, serve until SIGTERM/SIGINT, let in-flight requests finish.

use super::config::Config;
use super::router::app;
use super::shutdown;

/// Serve `config` until a shutdown signal, then wait for in-flight requests (their solves included)
/// to finish. Errors: the address cannot be bound, or the server fails.
pub async fn serve(config: Config) -> std::io::Result<()> {
    let listener = tokio::net::TcpListener::bind(config.addr).await?;
    let addr = listener.local_addr()?;
    let (router, _state) = app(&config);
    tracing::info!(
        %addr,
        workers = config.worker_count(),
        queue = config.queue,
        deadline_ms = config.deadline_ms,
        auth = config.api_token.is_some(),
        "listening"
    );
    axum::serve(listener, router).with_graceful_shutdown(shutdown::signal()).await?;
    tracing::info!("shut down cleanly");
    Ok(())
}
