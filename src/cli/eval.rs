//! `multibody eval DIR --method M [--json OUT] [--plot OUT.svg]`: run a method over every sequence of a
//! data folder and print the benchmark table (progress on stderr), optionally its histogram as SVG.

use multibody::eval::{self, SequenceResult};
use multibody::multi_frame::{self, Method, MultiFrameInput, MultiFrameOptions};
use multibody::plot::histogram::{self, Series};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `eval`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Data folder with `index.json` and one `NAME.json` per sequence (e.g. ../shared/data/hopkins155).
    dir: Option<PathBuf>,
    /// Method: gpca | lsa | depthinit-gpca | depthinit-lsa | seginit-gpca | seginit-lsa, or for tracks
    /// with missing entries (e.g. KT3DMoSeg) fused-lsa | pairwise (pairwise needs n, not
    /// --estimate-motions). Omitted: what the service uses, seginit-lsa for complete sequences and
    /// fused-lsa for sequences with missing entries.
    #[arg(long)]
    method: Option<String>,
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
    /// Do not give the solver the true number of motions; estimate it and report how often it is right.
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
}

/// The sequence seen through the simulated tracker of `--missing` (see [`Args`]).
fn tracked(seq: &eval::Sequence, missing: f64, seed: u64) -> eval::Sequence {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (frames, points) = (seq.frames.len(), seq.labels.len());
    let mut visible: Vec<Vec<bool>> = (0..frames)
        .map(|f| (0..points).map(|p| seq.is_visible(f, p)).collect())
        .collect();
    if frames >= 2 {
        for p in 0..points {
            let u: f64 = rng.gen::<f64>() * 2.0 * missing.clamp(0.0, 1.0);
            let len = ((frames as f64 * (1.0 - u)).round() as usize).clamp(2, frames);
            let start = rng.gen_range(0..=frames - len);
            for (f, row) in visible.iter_mut().enumerate() {
                if f < start || f >= start + len {
                    row[p] = false;
                }
            }
        }
    }
    let nan = nalgebra::Vector2::new(f64::NAN, f64::NAN);
    let frames_out = seq
        .frames
        .iter()
        .zip(&visible)
        .map(|(frame, seen)| {
            frame
                .iter()
                .zip(seen)
                .map(|(&x, &s)| if s { x } else { nan })
                .collect()
        })
        .collect();
    eval::Sequence {
        frames: frames_out,
        visible: Some(visible),
        ..seq.clone()
    }
}

/// Evaluate and print the table.
pub fn run(args: Args) -> ExitCode {
    let solver: Solver = if args.two_view {
        match super::eval_two_view::dataset_solver(&args.two_view_options, args.estimate_motions) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{e}");
                return ExitCode::from(2);
            }
        }
    } else {
        let method = match args.method.as_deref() {
            None => None,
            Some(name) => match Method::from_name(name) {
                Some(m) => Some(m),
                None => {
                    eprintln!(
                        "unknown method {name:?}; expected one of {:?}",
                        Method::ALL
                            .iter()
                            .chain(&Method::INCOMPLETE)
                            .map(|m| m.name())
                            .collect::<Vec<_>>()
                    );
                    return ExitCode::from(2);
                }
            },
        };
        multi_frame_solver(method, args.estimate_motions)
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
    let tracked_seqs: Vec<eval::Sequence>;
    let selected: Vec<&eval::Sequence> = if args.missing > 0.0 {
        tracked_seqs = selected
            .iter()
            .enumerate()
            .map(|(i, s)| tracked(s, args.missing, i as u64))
            .collect();
        let (gone, all) = tracked_seqs.iter().fold((0, 0), |(g, a), s| {
            let v = s
                .visible
                .as_ref()
                .map_or(0, |v| v.iter().flatten().filter(|&&b| !b).count());
            (g + v, a + s.frames.len() * s.labels.len())
        });
        println!(
            "simulated tracker: {:.1}% of the entries missing",
            100.0 * gone as f64 / all.max(1) as f64
        );
        tracked_seqs.iter().collect()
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
    let mut right_motions = 0;
    let bar = super::progress::bar(selected.len() as u64);
    for seq in &selected {
        bar.set_message(seq.name.clone());
        let start = Instant::now();
        let outcome = (solver.solve)(seq);
        let seconds = start.elapsed().as_secs_f64();
        let error = match outcome {
            Ok(labels) => {
                right_motions += usize::from(distinct_labels(&labels) == seq.motions);
                eval::misclassification(&labels, &seq.labels)
            }
            Err(e) => {
                bar.suspend(|| eprintln!("{}: {e}", seq.name));
                1.0
            }
        };
        results.push(SequenceResult {
            name: seq.name.clone(),
            category: seq.category.clone(),
            motions: seq.motions,
            error,
            seconds,
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    println!("method {}\n\n{}", solver.name, eval::format_table(&results));
    if args.estimate_motions {
        println!(
            "number of motions estimated correctly on {right_motions} of {} sequences",
            results.len()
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

/// Labels (-1: outlier) of every trajectory of a sequence, or why there are none.
pub type SolveSequence = dyn Fn(&eval::Sequence) -> Result<Vec<i64>, String>;

/// A named way to label one sequence.
pub struct Solver {
    /// What the table header says.
    pub name: String,
    /// Labels (-1: outlier) of every trajectory, or why there are none.
    pub solve: Box<SolveSequence>,
}

/// The multi-frame solver with `method`, given the true number of motions unless `estimate_motions`.
fn multi_frame_solver(method: Option<Method>, estimate_motions: bool) -> Solver {
    let name = method.map_or_else(
        || {
            format!(
                "{} (complete) / {} (missing entries)",
                Method::for_tracks(true).name(),
                Method::for_tracks(false).name()
            )
        },
        |m| m.name().to_string(),
    );
    Solver {
        name,
        solve: Box::new(move |seq| {
            let motions = (!estimate_motions).then_some(seq.motions);
            let method = method.unwrap_or_else(|| Method::for_tracks(seq.visible.is_none()));
            let options = MultiFrameOptions {
                motions,
                method,
                ..MultiFrameOptions::default()
            };
            // Tracks seen in fewer than 2 frames cannot be solved: they are left out and count as
            // mislabelled (-1).
            let tracks = seq.tracks();
            let kept: Vec<usize> = (0..seq.labels.len())
                .filter(|&p| tracks.frames.iter().filter(|f| f[p].is_some()).count() >= 2)
                .collect();
            let input = multi_frame::TrackInput {
                frames: tracks
                    .frames
                    .iter()
                    .map(|f| kept.iter().map(|&p| f[p]).collect())
                    .collect(),
            };
            let labels =
                multi_frame::segment_tracks(&input, &options).map_err(|e| e.to_string())?;
            let mut out = vec![-1i64; seq.labels.len()];
            for (&p, &l) in kept.iter().zip(&labels.labels) {
                out[p] = l as i64;
            }
            Ok(out)
        }),
    }
}

/// Number of distinct non-negative labels (the number of motions a solver found).
fn distinct_labels(labels: &[i64]) -> usize {
    let mut l: Vec<i64> = labels.iter().copied().filter(|&v| v >= 0).collect();
    l.sort_unstable();
    l.dedup();
    l.len()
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
        Method::ALL.map(Method::name).join(" | "),
        "---|".repeat(Method::ALL.len())
    );
    let mut errors: [Vec<f64>; 6] = Default::default();
    let bar = super::progress::bar((args.motions.len() * args.noise.len()) as u64 * args.scenes);
    for &motions in &args.motions {
        for &noise in &args.noise {
            bar.set_message(format!("{motions} motions, noise {noise} px"));
            let mut sums = [0.0; 6];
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
                for ((sum, errors), method) in sums.iter_mut().zip(&mut errors).zip(Method::ALL) {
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
        let series: Vec<Series> = Method::ALL
            .iter()
            .zip(errors)
            .map(|(m, errors)| Series {
                name: m.name().to_string(),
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

#[cfg(test)]
mod tests {
    use super::*;

    fn sequence(frames: usize, points: usize) -> eval::Sequence {
        eval::Sequence {
            name: "s".into(),
            category: String::new(),
            motions: 1,
            frames: (0..frames)
                .map(|f| {
                    (0..points)
                        .map(|p| nalgebra::Vector2::new(p as f64, f as f64))
                        .collect()
                })
                .collect(),
            visible: None,
            labels: vec![0; points],
        }
    }

    #[test]
    fn the_simulated_tracker_removes_about_the_asked_fraction_in_runs() {
        let seq = sequence(20, 500);
        for missing in [0.1, 0.3, 0.5] {
            let t = tracked(&seq, missing, 7);
            assert_eq!(t.visible, tracked(&seq, missing, 7).visible, "seeded");
            let visible = t.visible.clone().expect("a mask");
            let gone = visible.iter().flatten().filter(|&&v| !v).count() as f64 / 10_000.0;
            assert!((gone - missing).abs() < 0.05, "{missing}: {gone}");
            for p in 0..500 {
                let seen: Vec<usize> = (0..20).filter(|&f| visible[f][p]).collect();
                assert!(seen.len() >= 2, "track {p}");
                assert_eq!(seen.last().unwrap() - seen[0] + 1, seen.len(), "one run");
                assert!(seen.iter().all(|&f| t.frames[f][p] == seq.frames[f][p]));
                assert!((0..20)
                    .filter(|f| !seen.contains(f))
                    .all(|f| t.frames[f][p].x.is_nan()));
            }
        }
    }
}
