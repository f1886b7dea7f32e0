//! Service configuration: command-line flags with environment-variable fallbacks (clap).

use crate::api::{Limits, DEFAULT_MAX_REQUEST_MEMORY_MB};
use clap::builder::TypedValueParser as _;
use std::net::SocketAddr;
use std::time::Duration;

/// Log line format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum LogFormat {
    /// Human-readable lines.
    #[default]
    Text,
    /// One JSON object per line.
    Json,
}

/// Flags of `multibody serve` (each also read from the environment variable named in `--help`).
#[derive(Debug, Clone, PartialEq, Eq, clap::Args)]
pub struct Config {
    /// Address to listen on (port 0 picks a free port; the bound address is logged).
    #[arg(long, env = "MULTIBODY_ADDR", default_value = "0.0.0.0:8080")]
    pub addr: SocketAddr,
    /// Largest accepted request body, bytes (larger: 413 payload_too_large).
    #[arg(long, env = "MULTIBODY_MAX_BODY_BYTES", default_value_t = 16 * 1024 * 1024)]
    pub max_body_bytes: usize,
    /// Most correspondences (two-view) or trajectories (multi-frame) per request.
    #[arg(long, env = "MULTIBODY_MAX_POINTS", default_value_t = Limits::default().max_points)]
    pub max_points: usize,
    /// Most frames x points per multi-frame request.
    #[arg(long, env = "MULTIBODY_MAX_FRAME_POINTS", default_value_t = Limits::default().max_frame_points)]
    pub max_frame_points: usize,
    /// Most motions per request (1..=5).
    #[arg(long, env = "MULTIBODY_MAX_MOTIONS", default_value_t = Limits::default().max_motions,
          value_parser = clap::value_parser!(u8).range(1..=5).map(usize::from))]
    pub max_motions: usize,
    /// Per-request memory budget, MiB: a request whose estimated peak memory is larger gets 413
    /// too_costly (the message names the dimension to reduce). Keep workers x budget within the
    /// memory limit, with room for the process and the queued bodies.
    #[arg(long, env = "MULTIBODY_MAX_REQUEST_MEMORY_MB", default_value_t = DEFAULT_MAX_REQUEST_MEMORY_MB,
          value_parser = clap::value_parser!(u64).range(1..=1 << 20))]
    pub max_request_memory_mb: u64,
    /// Compute deadline per request, milliseconds, counted from admission to the solve queue
    /// (exceeded: 504 deadline_exceeded).
    #[arg(long, env = "MULTIBODY_DEADLINE_MS", default_value_t = 30_000,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub deadline_ms: u64,
    /// Most time a client may take to send a request's headers, milliseconds (slower: the connection
    /// is closed).
    #[arg(long, env = "MULTIBODY_HEADER_TIMEOUT_MS", default_value_t = 10_000,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub header_timeout_ms: u64,
    /// Most time a client may take to send a `/v1/*` request body, milliseconds (slower: 408
    /// request_timeout).
    #[arg(long, env = "MULTIBODY_BODY_TIMEOUT_MS", default_value_t = 30_000,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub body_timeout_ms: u64,
    /// Solves run at once, each on its own worker thread (default: the number of CPU cores).
    #[arg(long, env = "MULTIBODY_WORKERS", value_parser = clap::value_parser!(u16).range(1..).map(usize::from))]
    pub workers: Option<usize>,
    /// Threads each solve runs its independent pieces on (frame pairs, hypotheses, LSA columns); the
    /// answers are the same for any number. The default, 1, keeps the throughput under load, where
    /// `--workers` solves already fill the cores; more speeds up one request at low load, and the
    /// memory budget then counts a multi-frame solve's P x P affinities that can be held at once
    /// (each further thread may also hold one more frame pair's working memory).
    #[arg(long, env = "MULTIBODY_THREADS_PER_SOLVE", default_value_t = 1,
          value_parser = clap::value_parser!(u16).range(1..).map(usize::from))]
    pub threads_per_solve: usize,
    /// Solves allowed to wait for a worker; beyond it requests get 503 overloaded.
    #[arg(long, env = "MULTIBODY_QUEUE", default_value_t = 64)]
    pub queue: usize,
    /// Most MiB of request bodies held by admitted solves (waiting or running) at once; a body that
    /// does not fit gets 503 overloaded (one body always fits when none is held).
    #[arg(long, env = "MULTIBODY_MAX_HELD_BODY_MB", default_value_t = 64,
          value_parser = clap::value_parser!(u64).range(1..=1 << 20))]
    pub max_held_body_mb: u64,
    /// Log format.
    #[arg(long, env = "MULTIBODY_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    pub log_format: LogFormat,
    /// Origins allowed by CORS, comma-separated (`*` for any); CORS is off when empty.
    #[arg(long, env = "MULTIBODY_CORS_ORIGINS", value_delimiter = ',', value_parser = parse_origin)]
    pub cors_origins: Vec<String>,
    /// When set, /v1/* requires `Authorization: Bearer <token>`.
    #[arg(long, env = "MULTIBODY_API_TOKEN", hide_env_values = true, value_parser = parse_token)]
    pub api_token: Option<String>,
}

/// An origin such as `https://example.org` (or `*`): must be a valid header value.
fn parse_origin(s: &str) -> Result<String, String> {
    let s = s.trim();
    axum::http::HeaderValue::from_str(s).map_err(|e| format!("invalid origin {s:?}: {e}"))?;
    Ok(s.to_owned())
}

/// A bearer token: any non-empty header-safe string.
fn parse_token(s: &str) -> Result<String, String> {
    if s.is_empty() {
        return Err("the API token must not be empty (unset it to turn auth off)".into());
    }
    axum::http::HeaderValue::from_str(s)
        .map_err(|_| "the API token must be printable ASCII".to_owned())?;
    Ok(s.to_owned())
}

impl Config {
    /// The validation limits these flags set.
    pub fn limits(&self) -> Limits {
        Limits {
            max_points: self.max_points,
            max_frame_points: self.max_frame_points,
            max_motions: self.max_motions,
            max_request_bytes: self.max_request_memory_mb << 20,
            threads_per_solve: self.threads_per_solve,
        }
    }

    /// The per-request compute budget.
    pub fn deadline(&self) -> Duration {
        Duration::from_millis(self.deadline_ms)
    }

    /// How long a client may take to send its headers.
    pub fn header_timeout(&self) -> Duration {
        Duration::from_millis(self.header_timeout_ms)
    }

    /// How long a client may take to send a request body.
    pub fn body_timeout(&self) -> Duration {
        Duration::from_millis(self.body_timeout_ms)
    }

    /// Most bytes of bodies held by admitted solves.
    pub fn max_held_body_bytes(&self) -> usize {
        usize::try_from(self.max_held_body_mb << 20).unwrap_or(usize::MAX)
    }

    /// Number of concurrent solves.
    pub fn worker_count(&self) -> usize {
        self.workers
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
    }
}

impl Default for Config {
    /// The defaults `multibody serve` runs with when no flag or variable is set.
    fn default() -> Self {
        let limits = Limits::default();
        Self {
            addr: SocketAddr::from(([0, 0, 0, 0], 8080)),
            max_body_bytes: 16 * 1024 * 1024,
            max_points: limits.max_points,
            max_frame_points: limits.max_frame_points,
            max_motions: limits.max_motions,
            max_request_memory_mb: DEFAULT_MAX_REQUEST_MEMORY_MB,
            deadline_ms: 30_000,
            header_timeout_ms: 10_000,
            body_timeout_ms: 30_000,
            workers: None,
            threads_per_solve: 1,
            queue: 64,
            max_held_body_mb: 64,
            log_format: LogFormat::Text,
            cors_origins: Vec::new(),
            api_token: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{CommandFactory, FromArgMatches, Parser};

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        config: Config,
    }

    /// `args` parsed as flags alone: every argument's environment variable is detached, so no
    /// `MULTIBODY_*` variable of the environment the tests run in can change the result.
    fn parse(args: &[&str]) -> Result<Config, clap::Error> {
        let matches = Cli::command()
            .mut_args(|arg| arg.env(None))
            .try_get_matches_from(std::iter::once("serve").chain(args.iter().copied()))?;
        Cli::from_arg_matches(&matches).map(|c| c.config)
    }

    #[test]
    fn defaults_match_the_flags_defaults() {
        // Whatever MULTIBODY_* variables are set where the test runs (`parse` ignores them).
        assert_eq!(parse(&[]).expect("no flags parse"), Config::default());
    }

    #[test]
    fn every_flag_has_its_environment_variable() {
        let mut flags = 0;
        for arg in Cli::command().get_arguments() {
            let Some(long) = arg.get_long() else { continue };
            if long == "help" {
                continue;
            }
            flags += 1;
            let expected = format!("MULTIBODY_{}", long.to_uppercase().replace('-', "_"));
            assert_eq!(
                arg.get_env().and_then(|v| v.to_str()),
                Some(expected.as_str()),
                "--{long}"
            );
        }
        assert_eq!(flags, 16);
    }

    #[test]
    fn flags_are_validated() {
        for bad in [
            &["--max-motions", "6"][..],
            &["--max-motions", "0"],
            &["--deadline-ms", "0"],
            &["--max-request-memory-mb", "0"],
            &["--max-held-body-mb", "0"],
            &["--header-timeout-ms", "0"],
            &["--body-timeout-ms", "0"],
            &["--workers", "0"],
            &["--threads-per-solve", "0"],
            &["--api-token", ""],
            &["--cors-origins", "https://a.example,bad\u{7f}"],
            &["--log-format", "xml"],
            &["--addr", "localhost"],
        ] {
            assert!(parse(bad).is_err(), "{bad:?}");
        }
        let c = parse(&[
            "--cors-origins",
            "https://a.example,https://b.example",
            "--workers",
            "3",
            "--threads-per-solve",
            "2",
        ])
        .expect("parses");
        assert_eq!(c.cors_origins, ["https://a.example", "https://b.example"]);
        assert_eq!((c.worker_count(), c.threads_per_solve), (3, 2));
    }
}
