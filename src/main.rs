//! The `multibody` command line: thin shells over the library (see `multibody --help`).

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    cli::run(cli::Cli::parse())
}
