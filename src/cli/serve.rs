//! `multibody serve` (also what the binary does when run without arguments).

use multibody::server::{self, Config};
use std::process::ExitCode;

/// Start the logger and a multi-threaded runtime, serve until SIGTERM/SIGINT, exit 0 after a clean
/// shutdown (1 if the service could not start).
pub fn run(config: Config) -> ExitCode {
    server::logging::init(config.log_format);
    let runtime = match tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
    {
        Ok(rt) => rt,
        Err(e) => {
            tracing::error!(error = %e, "cannot start the async runtime");
            return ExitCode::FAILURE;
        }
    };
    match runtime.block_on(server::serve(config)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!(error = %e, "the service failed");
            ExitCode::FAILURE
        }
    }
}
