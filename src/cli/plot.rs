//! `multibody plot REQUEST RESPONSE [-o out.svg]`: draw a solved request as SVG. Two-view or
//! multi-frame is read off the request (`x1` or `frames`).

use multibody::api::multi_frame::{MultiFrameRequest, MultiFrameResponse};
use multibody::api::two_view::{TwoViewRequest, TwoViewResponse};
use multibody::api::{parse_json, ApiError, ErrorCode, Limits};
use multibody::plot;
use serde::de::DeserializeOwned;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `plot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The request JSON file (two-view or multi-frame), or `-` for stdin.
    request: String,
    /// The response JSON file the service (or `multibody two-view` / `multi-frame`) answered.
    response: String,
    /// Write the SVG here instead of stdout.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

/// Draw and write the SVG; errors are JSON on stderr with exit status 2.
pub fn run(args: Args) -> ExitCode {
    let svg = match draw(&args.request, &args.response) {
        Ok(svg) => svg,
        Err(e) => return super::fail(&e),
    };
    let written = match &args.output {
        Some(path) => {
            std::fs::write(path, svg).map_err(|e| format!("cannot write {}: {e}", path.display()))
        }
        None => {
            use std::io::Write;
            std::io::stdout()
                .lock()
                .write_all(svg.as_bytes())
                .map_err(|e| e.to_string())
        }
    };
    match written {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

/// The SVG of the request and response files.
fn draw(request_path: &str, response_path: &str) -> Result<String, ApiError> {
    let request = read(request_path)?;
    let response = read(response_path)?;
    let kind: serde_json::Value = parse_json(&request).map_err(|e| within(request_path, e))?;
    let drawn = if kind.get("frames").is_some() {
        let request: MultiFrameRequest = parse(request_path, &request)?;
        request
            .validate(&Limits::default())
            .map_err(|e| within(request_path, e))?;
        plot::multi_frame::svg(
            &request,
            &parse::<MultiFrameResponse>(response_path, &response)?,
        )
    } else if kind.get("x1").is_some() {
        let request: TwoViewRequest = parse(request_path, &request)?;
        request
            .validate(&Limits::default())
            .map_err(|e| within(request_path, e))?;
        plot::two_view::svg(
            &request,
            &parse::<TwoViewResponse>(response_path, &response)?,
        )
    } else {
        let message = format!("{request_path}: neither a two-view request (x1, x2) nor a multi-frame request (frames)");
        return Err(ApiError::new(ErrorCode::InvalidInput, message));
    };
    drawn.map_err(|e| {
        ApiError::new(
            ErrorCode::InvalidInput,
            format!("{request_path} and {response_path} do not fit together: {e}"),
        )
    })
}

fn read(path: &str) -> Result<Vec<u8>, ApiError> {
    super::read_input(path)
        .map_err(|e| ApiError::new(ErrorCode::InvalidInput, format!("cannot read {path}: {e}")))
}

fn parse<T: DeserializeOwned>(path: &str, bytes: &[u8]) -> Result<T, ApiError> {
    parse_json(bytes).map_err(|e| within(path, e))
}

/// The error with the file it is about in front of its message.
fn within(path: &str, e: ApiError) -> ApiError {
    ApiError {
        message: format!("{path}: {}", e.message),
        ..e
    }
}
