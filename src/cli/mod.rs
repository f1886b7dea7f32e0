//! Subcommands of the `multibody` binary. Each reads input, calls the library, prints JSON (or, for
//! `plot`, SVG).

mod eval;
mod eval_solver;
mod eval_two_view;
mod plot;
mod progress;
mod scene_args;
mod serve;
mod synth;
mod synth_multi_frame;

use clap::builder::TypedValueParser as _;
use clap::{Parser, Subcommand};
use multibody::api::{self, ApiError, ErrorCode};
use multibody::deadline::Deadline;
use std::io::Read;
use std::process::ExitCode;

/// Multibody structure from motion: segment correspondences into rigid motions.
#[derive(Debug, Parser)]
#[command(name = "multibody", version, about)]
pub struct Cli {
    /// What to do; none: `serve` with its defaults (flags' env vars still apply).
    #[command(subcommand)]
    command: Option<Command>,
    /// Threads one solve runs its independent pieces on (`two-view`, `multi-frame`, `eval`); the
    /// answers are the same for any number. Default: one per CPU core. `serve` has
    /// `--threads-per-solve` instead.
    #[arg(long, global = true, env = "MULTIBODY_THREADS",
          value_parser = clap::value_parser!(u16).range(1..).map(usize::from))]
    threads: Option<usize>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the HTTP service (the default command).
    Serve(multibody::server::Config),
    /// Solve a two-view request (JSON file, or `-` for stdin) and print the response JSON.
    TwoView(RequestArgs),
    /// Solve a multi-frame request (JSON file, or `-` for stdin) and print the response JSON.
    MultiFrame(RequestArgs),
    /// Draw a request and its response as SVG: both views side by side, or the trajectories over the
    /// first frame, coloured by motion.
    Plot(plot::Args),
    /// Benchmarks: `eval DIR --method M` (multi-frame), `eval DIR --two-view` (first and last frames),
    /// `eval synth` (two-view synthetic sweep), `eval synth-multi-frame` (multi-frame sweep).
    #[command(args_conflicts_with_subcommands = true)]
    Eval(EvalArgs),
    /// Print a synthetic request with known ground truth.
    #[command(subcommand)]
    Synth(synth::Command),
}

#[derive(Debug, clap::Args)]
struct EvalArgs {
    #[command(subcommand)]
    sweep: Option<EvalCommand>,
    #[command(flatten)]
    data: eval::Args,
}

#[derive(Debug, Subcommand)]
enum EvalCommand {
    /// Two-view synthetic sweep: n x noise x seeds x focal length.
    Synth(eval_two_view::SynthArgs),
    /// Multi-frame sweep: all methods on synthetic perspective scenes (mean misclassification %).
    SynthMultiFrame(eval::SynthArgs),
}

/// Run a parsed command line.
pub fn run(cli: Cli) -> ExitCode {
    // The global pool, which the library's parallel pieces run on outside `serve` (whose workers
    // have pools of their own).
    let serving = matches!(cli.command, None | Some(Command::Serve(_)));
    if let Some(threads) = cli.threads.filter(|_| !serving) {
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global()
        {
            return fail(&ApiError::new(
                ErrorCode::Internal,
                format!("cannot start {threads} threads: {e}"),
            ));
        }
    }
    match cli.command {
        Some(Command::Serve(config)) => serve::run(config),
        Some(Command::TwoView(args)) => run_request(&args.input, api::two_view::run),
        Some(Command::MultiFrame(args)) => run_request(&args.input, api::multi_frame::run),
        Some(Command::Plot(args)) => plot::run(args),
        Some(Command::Eval(EvalArgs {
            sweep: Some(EvalCommand::Synth(args)),
            ..
        })) => eval_two_view::run(args),
        Some(Command::Eval(EvalArgs {
            sweep: Some(EvalCommand::SynthMultiFrame(args)),
            ..
        })) => eval::run_synth(args),
        Some(Command::Eval(EvalArgs { data, .. })) => eval::run(data),
        Some(Command::Synth(cmd)) => synth::run(cmd),
        None => run(Cli::parse_from(["multibody", "serve"])),
    }
}

/// Arguments of `two-view` and `multi-frame`.
#[derive(Debug, clap::Args)]
struct RequestArgs {
    /// Request JSON file, or `-` for stdin.
    input: String,
}

/// Solve one request body and print the response, or the JSON error on stderr with exit status 2.
fn run_request<T: serde::Serialize>(
    input: &str,
    run: fn(&[u8], &api::Limits, Deadline) -> Result<T, ApiError>,
) -> ExitCode {
    match read_input(input) {
        Ok(body) => {
            let spinner = progress::spinner("solving");
            let solved = run(&body, &api::Limits::default(), Deadline::none());
            spinner.finish_and_clear();
            match solved {
                Ok(response) => print_json(&response),
                Err(e) => fail(&e),
            }
        }
        Err(e) => fail(&ApiError::new(
            ErrorCode::InvalidInput,
            format!("cannot read {input}: {e}"),
        )),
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
pub(crate) fn fail(error: &ApiError) -> ExitCode {
    eprintln!(
        "{}",
        serde_json::to_string(&error.body()).unwrap_or_else(|_| error.message.clone())
    );
    ExitCode::from(2)
}

/// Print a value as JSON on stdout. A closed stdout (e.g. `| head`) ends the command quietly.
pub(crate) fn print_json<T: serde::Serialize>(value: &T) -> ExitCode {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let written = serde_json::to_writer(&mut out, value)
        .map_err(std::io::Error::from)
        .and_then(|()| writeln!(out));
    match written {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
