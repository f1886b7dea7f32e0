//! Subcommands of the `multibody` binary. Each reads input, calls the library, prints JSON.

mod eval;
mod multi_frame;
mod synth;
mod synth_multi_frame;
mod two_view;

use clap::{Parser, Subcommand};
use std::io::Read;
use std::process::ExitCode;

/// Multibody structure from motion: segment correspondences into rigid motions.
#[derive(Debug, Parser)]
#[command(name = "multibody", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Solve a two-view request (JSON file, or `-` for stdin) and print the response JSON.
    TwoView(two_view::Args),
    /// Solve a multi-frame request (JSON file, or `-` for stdin) and print the response JSON.
    MultiFrame(multi_frame::Args),
    /// Evaluate a multi-frame method on a data folder (e.g. Hopkins155) and print the benchmark table.
    Eval(eval::Args),
    /// Compare all multi-frame methods on synthetic perspective scenes (mean misclassification %).
    EvalSynth(eval::SynthArgs),
    /// Print a synthetic request with known ground truth.
    #[command(subcommand)]
    Synth(synth::Command),
}

/// Run a parsed command line.
pub fn run(cli: Cli) -> ExitCode {
    match cli.command {
        Command::TwoView(args) => two_view::run(args),
        Command::MultiFrame(args) => multi_frame::run(args),
        Command::Eval(args) => eval::run(args),
        Command::EvalSynth(args) => eval::run_synth(args),
        Command::Synth(cmd) => synth::run(cmd),
    }
}

/// Read a request body from a file path, or stdin for `-`.
pub(crate) fn read_input(path: &str) -> std::io::Result<Vec<u8>> {
    if path == "-" {
        let mut buf = Vec::new();
        std::io::stdin().read_to_end(&mut buf)?;
        Ok(buf)
    } else {
        std::fs::read(path)
    }
}

/// Print a contract error as JSON on stderr; exit status 2.
pub(crate) fn fail(error: &multibody::api::ApiError) -> ExitCode {
    eprintln!("{}", serde_json::to_string(&error.body()).unwrap_or_else(|_| error.message.clone()));
    ExitCode::from(2)
}

/// Print a value as JSON on stdout.
pub(crate) fn print_json<T: serde::Serialize>(value: &T) -> ExitCode {
    match serde_json::to_string(value) {
        Ok(s) => {
            println!("{s}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
