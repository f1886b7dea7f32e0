//! `multibody eval DIR --method M [--json OUT] [--plot OUT.svg]`: run a method over every sequence of a
//! data folder and print the benchmark table (progress on stderr), optionally its histogram as SVG.

use super::eval_solver::Solver;
use multibody::api::multi_frame::MethodDto;
use multibody::eval::{self, SequenceResult};
use multibody::multi_frame::{self, Method, MultiFrameInput, MultiFrameOptions};
use multibody::plot::histogram::{self, Series};
use multibody::two_view::solution::weak_motions_of;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Data folder with `index.json` and one `NAME.json` per sequence (e.g. ../shared/data/hopkins155).
    dir: Option<PathBuf>,
    /// Multi-frame method; `fused-lsa` and `pairwise` take tracks with missing entries (e.g.
    /// KT3DMoSeg; pairwise needs n, not --estimate-motions). Omitted: what the service uses,
    /// fused-lsa.
    #[arg(long, value_enum)]
    method: Option<MethodDto>,
    /// Write the per-sequence results (name, category, motions, error, seconds) as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write the histogram of per-sequence misclassification as SVG to this file.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Only sequences whose name contains this string.
    #[arg(long)]
    only: Option<String>,
    /// Evaluate the two-view solver on the first and last frame of each sequence instead.
    #[arg(long)]
    two_view: bool,
    /// Two-view options (see `multibody eval synth --help`).
    #[command(flatten)]
    two_view_options: super::eval_two_view::DatasetArgs,
    /// Do not give the solver the true number of motions; estimate it and report how often it is right,
    /// which way it is wrong, and what it costs: each sequence is solved again with n given, and the
    /// mean errors are printed side by side (and in the JSON, `error_given`).
    #[arg(long)]
    estimate_motions: bool,
    /// With --two-view: re-pair this fraction (0..1) of the correspondences among themselves (seeded
    /// per sequence), making them wrong matches that must be labelled -1.
    #[arg(long, default_value_t = 0.0)]
    repair: f64,
    /// With --two-view: also write each sequence's (re-paired) first and last frames to this folder
    /// as two-view files (x1, x2, labels with 0 for a wrong match, motions) with an index.json, so
    /// that other tools (benches/two_view_ransac_baseline.py) score the very same pairs.
    #[arg(long)]
    write_pairs: Option<PathBuf>,
    /// Multi-frame: remove entries with a seeded simulated tracker first (per sequence i, seed i): each
    /// track is seen on one run of frames, of length round(F (1 - u)) with u uniform in [0, 2 M]
    /// (at least 2 frames), at a uniform start; about M of the entries go for M <= 0.5. The table
    /// reports the fraction actually removed.
    #[arg(long, default_value_t = 0.0)]
    missing: f64,
    /// Multi-frame: make this fraction (0..1) of the tracks wrong first (seeded per sequence): each
    /// follows its point up to a random frame, then another track's motion (a tracker that jumped),
    /// and must be labelled -1 (outliers count as a class in the error).
    #[arg(long, default_value_t = 0.0)]
    switched: f64,
    /// Multi-frame: reject outlier trajectories (`options.reject_outliers`).
    #[arg(long)]
    reject_outliers: bool,
    /// Multi-frame, with --missing or --switched: draw another simulation (sequence i is seeded
    /// i + 1000 S; 0, the default, is the simulation of the tables), to measure how much an answer
    /// moves with which entries are removed or which tracks are wrong.
    #[arg(long, default_value_t = 0)]
    corruption_seed: u64,
    /// The solver's seed (`options.seed` of every solve; 0, the default, is the seed of the
    /// tables), to measure how much the answers move with the solver's random draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// Evaluate and print the table.
pub fn run(args: Args) -> ExitCode {
    let solver: Solver = if args.two_view {
        super::eval_two_view::dataset_solver(&args.two_view_options, args.seed)
    } else {
        multi_frame_solver(args.method.map(Into::into), args.reject_outliers, args.seed)
    };
    let Some(dir) = &args.dir else {
        eprintln!("eval needs a data folder DIR (or `eval synth` / `eval synth-multi-frame`)");
        return ExitCode::from(2);
    };
    let sequences = match eval::load_dir(dir) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let selected: Vec<_> = sequences
        .iter()
        .filter(|s| {
            args.only
                .as_ref()
                .is_none_or(|o| s.name.contains(o.as_str()))
        })
        .collect();
    // The simulated tracker (missing entries), then tracker jumps (wrong tracks), when asked.
    let simulated: Vec<eval::Sequence>;
    let selected: Vec<&eval::Sequence> = if args.missing > 0.0 || args.switched > 0.0 {
        simulated = selected
            .iter()
            .enumerate()
            .map(|(i, &s)| {
                let seed = i as u64 + 1000 * args.corruption_seed;
                let seen = if args.missing > 0.0 {
                    eval::tracked(s, args.missing, seed)
                } else {
                    s.clone()
                };
                eval::switched(&seen, args.switched, seed)
            })
            .collect();
        if args.missing > 0.0 {
            println!(
                "simulated tracker: {:.1}% of the entries missing",
                100.0 * eval::missing_fraction(&simulated)
            );
        }
        simulated.iter().collect()
    } else {
        selected
    };
    // Two views: each sequence's first and last frames, cut to the tracks seen in both, re-paired
    // when asked.
    let pairs: Vec<eval::Sequence>;
    let selected: Vec<&eval::Sequence> = if args.two_view {
        pairs = selected
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let pair = eval::first_last_pair(s);
                if args.repair > 0.0 {
                    eval::repaired(&pair, args.repair, i as u64)
                } else {
                    pair
                }
            })
            .collect();
        pairs.iter().collect()
    } else {
        selected
    };
    if let Some(out) = &args.write_pairs {
        if let Err(e) = write_pairs(out, &selected) {
            eprintln!("cannot write pairs to {}: {e}", out.display());
            return ExitCode::FAILURE;
        }
    }
    let mut results = Vec::with_capacity(selected.len());
    let mut outliers = eval::OutlierCounts::default();
    let bar = super::progress::bar(selected.len() as u64);
    for seq in &selected {
        bar.set_message(seq.name.clone());
        let given = (!args.estimate_motions).then_some(seq.motions);
        let start = Instant::now();
        let outcome = (solver.solve)(seq, given);
        let seconds = start.elapsed().as_secs_f64();
        let truth: Vec<bool> = seq.labels.iter().map(|&l| l == eval::OUTLIER).collect();
        let (error, found_motions, weak_motions) = match outcome {
            Ok(labels) => {
                outliers.add(&labels.iter().map(|&l| l < 0).collect::<Vec<_>>(), &truth);
                (
                    eval::misclassification(&labels, &seq.labels),
                    Some(eval::distinct_motions(&labels)),
                    given.map(|n| {
                        let own = labels.iter().map(|&l| usize::try_from(l).ok());
                        weak_motions_of(own, n).len()
                    }),
                )
            }
            Err(e) => {
                outliers.add_missed(&truth);
                bar.suspend(|| eprintln!("{}: {e}", seq.name));
                (1.0, None, None)
            }
        };
        // With n estimated, the same sequence with n given: what the estimate costs.
        let error_given = args.estimate_motions.then(|| {
            (solver.solve)(seq, Some(seq.motions))
                .map_or(1.0, |labels| eval::misclassification(&labels, &seq.labels))
        });
        results.push(SequenceResult {
            name: seq.name.clone(),
            category: seq.category.clone(),
            motions: seq.motions,
            error,
            seconds,
            found_motions,
            weak_motions,
            weak_truth: weak_motions.and(given).map(|n| {
                let truth = seq
                    .labels
                    .iter()
                    .map(|&l| (l != eval::OUTLIER).then_some(l));
                weak_motions_of(truth, n).len()
            }),
            error_given,
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    let motions = if args.estimate_motions {
        "estimated"
    } else {
        "given"
    };
    println!(
        "method {}, motions {motions}\n\n{}",
        solver.name,
        eval::format_table(&results)
    );
    if let Some(weak) = eval::format_weak_motions(&results) {
        print!("\n{weak}");
    }
    if args.estimate_motions {
        print!("{}", eval::format_motion_counts(&results));
        print!("\n{}", eval::format_estimate_cost(&results));
    }
    if outliers.flagged + outliers.outliers > 0 {
        let percent = |r: Option<f64>| r.map_or("-".into(), |r| format!("{:.1} %", 100.0 * r));
        println!(
            "outliers: {} flagged, {} true; precision {}, recall {}",
            outliers.flagged,
            outliers.outliers,
            percent(outliers.precision()),
            percent(outliers.recall())
        );
    }
    let json = args.json.as_ref().map(|path| {
        (
            path,
            serde_json::to_string_pretty(&results).map_err(|e| e.to_string()),
        )
    });
    let series = Series {
        name: solver.name.clone(),
        errors: results.iter().map(|r| r.error).collect(),
    };
    let plot = args.plot.as_ref().map(|path| {
        (
            path,
            Ok(histogram::svg(
                &format!(
                    "misclassification per sequence, {}",
                    dir.file_name().unwrap_or(dir.as_os_str()).to_string_lossy()
                ),
                &[series],
            )),
        )
    });
    write_outputs(json.into_iter().chain(plot))
}

/// Write the first and last frames of each sequence as a two-view file, and an index.
fn write_pairs(out: &std::path::Path, sequences: &[&eval::Sequence]) -> std::io::Result<()> {
    std::fs::create_dir_all(out)?;
    let xy = |f: &[nalgebra::Vector2<f64>]| f.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    let mut index = Vec::with_capacity(sequences.len());
    for seq in sequences {
        let (Some(first), Some(last)) = (seq.frames.first(), seq.frames.last()) else {
            continue;
        };
        let labels: Vec<i64> = seq
            .labels
            .iter()
            .map(|&l| if l == eval::OUTLIER { 0 } else { l as i64 + 1 })
            .collect();
        let file = serde_json::json!({
            "name": seq.name, "motions": seq.motions, "x1": xy(first), "x2": xy(last), "labels": labels,
        });
        std::fs::write(out.join(format!("{}.json", seq.name)), file.to_string())?;
        index.push(
            serde_json::json!({"name": seq.name, "category": seq.category, "motions": seq.motions}),
        );
    }
    std::fs::write(
        out.join("index.json"),
        serde_json::json!({ "sequences": index }).to_string(),
    )
}

/// Write each (file, contents); a failure is reported and makes the exit status 1.
fn write_outputs<'a>(
    outputs: impl IntoIterator<Item = (&'a PathBuf, Result<String, String>)>,
) -> ExitCode {
    let mut status = ExitCode::SUCCESS;
    for (path, contents) in outputs {
        if let Err(e) = contents.and_then(|s| std::fs::write(path, s).map_err(|e| e.to_string())) {
            eprintln!("cannot write {}: {e}", path.display());
            status = ExitCode::FAILURE;
        }
    }
    status
}

/// The multi-frame solver with `method` (None: the default).
fn multi_frame_solver(method: Option<Method>, reject_outliers: bool, seed: u64) -> Solver {
    let method = method.unwrap_or_default();
    Solver {
        name: MethodDto::from(method).name(),
        solve: Box::new(move |seq, motions| {
            let options = MultiFrameOptions {
                motions,
                method,
                reject_outliers,
                seed,
                ..MultiFrameOptions::default()
            };
            // Short tracks (seen in fewer than 2 frames) are labelled -1 by the solver, so they
            // count as mislabelled.
            let segmentation =
                multi_frame::segment_tracks(&seq.tracks(), &options).map_err(|e| e.to_string())?;
            Ok(segmentation.signed_labels())
        }),
    }
}

/// Arguments of `eval synth-multi-frame`: a sweep over synthetic perspective scenes.
#[derive(Debug, clap::Args)]
pub struct SynthArgs {
    /// Numbers of motions, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "2,3")]
    motions: Vec<usize>,
    /// Pixel noise levels, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "0,0.5,1,2")]
    noise: Vec<f64>,
    /// Scenes (seeds 0..N) per cell.
    #[arg(long, default_value_t = 10)]
    scenes: u64,
    /// Frames per scene.
    #[arg(long, default_value_t = 15)]
    frames: usize,
    /// Points per motion.
    #[arg(long, default_value_t = 60)]
    points: usize,
    /// Focal length in pixels (500: strong perspective).
    #[arg(long, default_value_t = 500.0)]
    focal: f64,
    /// Write each method's histogram of per-scene misclassification (all cells) as SVG to this file.
    #[arg(long)]
    plot: Option<PathBuf>,
}

/// Mean misclassification (%) of every method per (motions, noise) cell, with the motions given.
pub fn run_synth(args: SynthArgs) -> ExitCode {
    use multibody::synth::{MultiFrameScene, MultiFrameSpec};
    let mut out = format!(
        "| motions | noise px | {} |\n|---|---|{}\n",
        Method::COMPARED
            .map(|m| MethodDto::from(m).name())
            .join(" | "),
        "---|".repeat(Method::COMPARED.len())
    );
    let mut errors: [Vec<f64>; Method::COMPARED.len()] = Default::default();
    let bar = super::progress::bar((args.motions.len() * args.noise.len()) as u64 * args.scenes);
    for &motions in &args.motions {
        for &noise in &args.noise {
            bar.set_message(format!("{motions} motions, noise {noise} px"));
            let mut sums = [0.0; Method::COMPARED.len()];
            for seed in 0..args.scenes {
                let spec = MultiFrameSpec {
                    motions,
                    points_per_motion: args.points,
                    frames: args.frames,
                    noise_px: noise,
                    focal_px: args.focal,
                    seed,
                };
                let scene = MultiFrameScene::generate(&spec);
                let input = MultiFrameInput {
                    frames: scene.frames.clone(),
                };
                for ((sum, errors), method) in
                    sums.iter_mut().zip(&mut errors).zip(Method::COMPARED)
                {
                    let options = MultiFrameOptions {
                        motions: Some(motions),
                        method,
                        ..MultiFrameOptions::default()
                    };
                    let error = match multi_frame::segment(&input, &options) {
                        Ok(s) => eval::misclassification(
                            &s.labels.iter().map(|&l| l as i64).collect::<Vec<_>>(),
                            &scene.labels,
                        ),
                        Err(_) => 1.0,
                    };
                    *sum += error;
                    errors.push(error);
                }
                bar.inc(1);
            }
            let cells: Vec<String> = sums
                .iter()
                .map(|s| format!("{:.2}", 100.0 * s / args.scenes.max(1) as f64))
                .collect();
            out += &format!("| {motions} | {noise} | {} |\n", cells.join(" | "));
        }
    }
    bar.finish_and_clear();
    println!("{out}");
    let plot = args.plot.as_ref().map(|path| {
        let series: Vec<Series> = Method::COMPARED
            .iter()
            .zip(errors)
            .map(|(m, errors)| Series {
                name: MethodDto::from(*m).name(),
                errors,
            })
            .collect();
        (
            path,
            Ok(histogram::svg(
                "misclassification per synthetic scene, all cells of the sweep",
                &series,
            )),
        )
    });
    write_outputs(plot)
}
