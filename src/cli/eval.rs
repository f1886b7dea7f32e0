//! `multibody eval DIR --method M [--json OUT]`: run a method over every sequence of a data folder and
//! print the benchmark table (progress on stderr).

use multibody::eval::{self, SequenceResult};
use multibody::multi_frame::{self, Method, MultiFrameInput, MultiFrameOptions};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Data folder with `index.json` and one `NAME.json` per sequence (e.g. ../shared/data/hopkins155).
    dir: PathBuf,
    /// Method: gpca | lsa | depthinit-gpca | depthinit-lsa | seginit-gpca | seginit-lsa.
    #[arg(long, default_value = "seginit-lsa")]
    method: String,
    /// Write the per-sequence results (name, category, motions, error, seconds) as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Only sequences whose name contains this string.
    #[arg(long)]
    only: Option<String>,
    /// Evaluate the two-view solver on the first and last frame of each sequence instead.
    #[arg(long)]
    two_view: bool,
    /// Two-view options (see `multibody eval synth --help`).
    #[command(flatten)]
    two_view_options: super::eval_two_view::DatasetArgs,
}

/// Evaluate and print the table.
pub fn run(args: Args) -> ExitCode {
    let solver: Solver = if args.two_view {
        match super::eval_two_view::dataset_solver(&args.two_view_options) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::from(2);
            }
        }
    } else {
        let Some(method) = Method::from_name(&args.method) else {
            eprintln!("unknown method {:?}; expected one of {:?}", args.method, Method::ALL.map(Method::name));
            return ExitCode::from(2);
        };
        multi_frame_solver(method)
    };
    let sequences = match eval::load_dir(&args.dir) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let selected: Vec<_> = sequences.iter().filter(|s| args.only.as_ref().map_or(true, |o| s.name.contains(o.as_str()))).collect();
    let mut results = Vec::with_capacity(selected.len());
    for (i, seq) in selected.iter().enumerate() {
        progress(i, selected.len(), &seq.name);
        let start = Instant::now();
        let outcome = (solver.solve)(seq);
        let seconds = start.elapsed().as_secs_f64();
        let error = match outcome {
            Ok(labels) => eval::misclassification(&labels, &seq.labels),
            Err(e) => {
                eprintln!("\n{}: {e}", seq.name);
                1.0
            }
        };
        results.push(SequenceResult { name: seq.name.clone(), category: seq.category.clone(), motions: seq.motions, error, seconds });
    }
    progress(selected.len(), selected.len(), "done");
    eprintln!();
    println!("method {}\n\n{}", solver.name, eval::format_table(&results));
    if let Some(path) = &args.json {
        let written = serde_json::to_string_pretty(&results).map_err(|e| e.to_string()).and_then(|s| std::fs::write(path, s).map_err(|e| e.to_string()));
        if let Err(e) = written {
            eprintln!("cannot write {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}

/// A named way to label one sequence.
pub struct Solver {
    /// What the table header says.
    pub name: String,
    /// Labels (-1: outlier) of every trajectory, or why there are none.
    pub solve: Box<dyn Fn(&eval::Sequence) -> Result<Vec<i64>, String>>,
}

fn multi_frame_solver(method: Method) -> Solver {
    Solver {
        name: method.name().to_string(),
        solve: Box::new(move |seq| {
            let options = MultiFrameOptions { motions: Some(seq.motions), method, ..MultiFrameOptions::default() };
            multi_frame::segment(&MultiFrameInput { frames: seq.frames.clone() }, &options)
                .map(|s| s.labels.iter().map(|&l| l as i64).collect())
                .map_err(|e| e.to_string())
        }),
    }
}

/// A one-line progress bar on stderr.
fn progress(done: usize, total: usize, name: &str) {
    const WIDTH: usize = 30;
    let filled = if total == 0 { WIDTH } else { done * WIDTH / total };
    eprint!("\r[{}{}] {done}/{total} {name:<24}", "#".repeat(filled), " ".repeat(WIDTH - filled));
    let _ = std::io::stderr().flush();
}
