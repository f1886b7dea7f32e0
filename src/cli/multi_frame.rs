//! `multibody multi-frame FILE|-`.

use multibody::api::{self, ApiError, ErrorCode};
use multibody::deadline::Deadline;
use std::process::ExitCode;

/// Arguments of `multi-frame`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Request JSON file, or `-` for stdin.
    input: String,
}

/// Solve one request and print the response (or the JSON error on stderr, exit 2).
pub fn run(args: Args) -> ExitCode {
    let body = match super::read_input(&args.input) {
        Ok(b) => b,
        Err(e) => return super::fail(&ApiError::new(ErrorCode::InvalidInput, format!("cannot read {}: {e}", args.input))),
    };
    match api::multi_frame::run(&body, &api::Limits::default(), Deadline::none()) {
        Ok(response) => super::print_json(&response),
        Err(e) => super::fail(&e),
    }
}
