//! `multibody eval synth`: the two-view synthetic sweep (n x noise x seeds x focal length), printing
//! misclassification, F error (RMS Sampson distance, px, of the motion's noise-free correspondences
//! under the estimated F), how often n is estimated right (and what it is estimated to be), and time
//! per solve.

use multibody::api::two_view::InitDto;
use multibody::synth::{Contaminated, OutlierKind, SceneSpec};
use multibody::two_view::{solve, Init, MotionModel, TwoViewInput, TwoViewOptions};
use multibody::{eval, stats};
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of the synthetic sweep.
#[derive(Debug, clap::Args)]
pub struct SynthArgs {
    /// Seeds per cell.
    #[arg(long, default_value_t = 20)]
    seeds: u64,
    /// Points per motion.
    #[arg(long, default_value_t = 100)]
    points_per_motion: usize,
    /// Closed form only (no optimal refinement).
    #[arg(long)]
    no_refine: bool,
    /// Start of the refinement.
    #[arg(long, value_enum, default_value_t = InitDto::Auto)]
    init: InitDto,
    /// Fraction (0..0.95) of all points that are wrong matches (see --outlier-kind).
    #[arg(long, default_value_t = 0.0)]
    outliers: f64,
    /// How wrong matches are made: `repaired` (the view-1 point of one scene point with the view-2
    /// point of another) or `uniform` (both drawn uniformly in the images).
    #[arg(long, value_enum, default_value_t = OutlierKindArg::Repaired)]
    outlier_kind: OutlierKindArg,
    /// Where the bodies lie in the image.
    #[arg(long, value_enum, default_value_t = super::synth::LayoutArg::Regions)]
    layout: super::synth::LayoutArg,
    /// Outlier threshold (px) passed to the solver.
    #[arg(long)]
    threshold: Option<f64>,
    /// Turn outlier rejection off.
    #[arg(long)]
    no_reject: bool,
    /// Numbers of motions, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3,4")]
    motions: Vec<usize>,
    /// Pixel noise levels, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "0,0.25,0.5,1,2")]
    noise: Vec<f64>,
    /// Focal lengths (px), comma separated.
    #[arg(long, value_delimiter = ',', default_value = "500,900")]
    focal: Vec<f64>,
}

/// `--outlier-kind` of the synthetic sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OutlierKindArg {
    /// Both points uniform in the images.
    Uniform,
    /// Two real image points joined wrongly.
    Repaired,
}

struct Settings {
    seeds: u64,
    points_per_motion: usize,
    refine: bool,
    init: Init,
    outliers: f64,
    kind: OutlierKind,
    layout: multibody::synth::Layout,
    threshold: Option<f64>,
    reject: bool,
}

/// Two-view options of `eval DIR --two-view`.
#[derive(Debug, clap::Args)]
pub struct DatasetArgs {
    /// Two-view: start of the refinement.
    #[arg(long, value_enum, default_value_t = InitDto::Auto)]
    init: InitDto,
    /// Two-view: closed form only (no optimal refinement).
    #[arg(long)]
    no_refine: bool,
    /// Two-view: weight of the spatial prior on labels.
    #[arg(long, default_value_t = multibody::two_view::DEFAULT_SMOOTHING)]
    smoothing: f64,
    /// Two-view: local-sample hypotheses per solve.
    #[arg(long, default_value_t = multibody::two_view::DEFAULT_MAX_HYPOTHESES)]
    max_hypotheses: usize,
    /// Two-view: turn outlier rejection off.
    #[arg(long)]
    no_reject: bool,
    /// Two-view: a fixed outlier threshold (px) instead of the a-contrario scale.
    #[arg(long)]
    threshold: Option<f64>,
    /// Two-view: the model of bodies that only translate (`motion_model: translation`, F_i = [e_i]x;
    /// n must be given), to see where it fits.
    #[arg(long, conflicts_with = "general")]
    translation: bool,
    /// Two-view: the general model only (`motion_model: general`: never the translational fit that
    /// the default, `auto`, answers where the data favour it).
    #[arg(long)]
    general: bool,
}

/// The two-view solver on each sequence's first and last frame, as `eval` runs it, with solver seed
/// `seed`.
pub fn dataset_solver(args: &DatasetArgs, seed: u64) -> super::eval_solver::Solver {
    let init: Init = args.init.into();
    let (refine, max_hypotheses, smoothing) =
        (!args.no_refine, args.max_hypotheses, args.smoothing);
    let (reject_outliers, outlier_threshold_px) = (!args.no_reject, args.threshold);
    let motion_model = match (args.translation, args.general) {
        (true, _) => MotionModel::Translation,
        (false, true) => MotionModel::General,
        (false, false) => MotionModel::Auto,
    };
    super::eval_solver::Solver {
        name: format!(
            "two-view (first and last frame; motion model {motion_model:?}, init {}, refine {refine}, smoothing {smoothing}, {max_hypotheses} hypotheses, reject outliers {reject_outliers}, threshold {outlier_threshold_px:?})",
            multibody::api::contract_name(&args.init),
        ),
        solve: Box::new(move |seq, motions| {
            let (first, last) = match (seq.frames.first(), seq.frames.last()) {
                (Some(f), Some(l)) => (f.clone(), l.clone()),
                _ => return Err("no frames".into()),
            };
            let options = TwoViewOptions {
                motions,
                init,
                refine,
                max_hypotheses,
                smoothing,
                reject_outliers,
                outlier_threshold_px,
                motion_model,
                seed,
                ..TwoViewOptions::default()
            };
            let sol = solve(&TwoViewInput { x1: first, x2: last }, &options).map_err(|e| e.to_string())?;
            Ok(sol.signed_labels())
        }),
    }
}

/// Run the sweep and print one table row per (focal, n, noise).
pub fn run(args: SynthArgs) -> ExitCode {
    let init: Init = args.init.into();
    let (motions, noises, focals) = (args.motions.clone(), args.noise.clone(), args.focal.clone());
    let args = Settings {
        seeds: args.seeds,
        points_per_motion: args.points_per_motion,
        refine: !args.no_refine,
        init,
        outliers: args.outliers,
        kind: match args.outlier_kind {
            OutlierKindArg::Uniform => OutlierKind::Uniform,
            OutlierKindArg::Repaired => OutlierKind::Repaired,
        },
        layout: args.layout.into(),
        threshold: args.threshold,
        reject: !args.no_reject,
    };
    println!(
        "init {:?}, refine {}, {} seeds, {} points per motion, layout {:?}, outliers {:.0}% ({:?}), threshold {:?} px, reject {}; misclassification counts wrong matches as a class (a wrong match must get -1)",
        args.init,
        args.refine,
        args.seeds,
        args.points_per_motion,
        args.layout,
        100.0 * args.outliers,
        args.kind,
        args.threshold,
        args.reject
    );
    println!("| focal px | n | noise px | mean miscl. % | median miscl. % | median F error px | n right % | n found | mean miscl. % n estimated | outlier precision | outlier recall | median ms/solve |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let bar = super::progress::bar((focals.len() * motions.len() * noises.len()) as u64);
    for &focal in &focals {
        for &n in &motions {
            for &noise in &noises {
                bar.set_message(format!("focal {focal} px, {n} motions, noise {noise} px"));
                let row = cell(focal, n, noise, &args);
                bar.suspend(|| println!("{row}"));
                bar.inc(1);
            }
        }
    }
    bar.finish_and_clear();
    ExitCode::SUCCESS
}

fn cell(focal: f64, n: usize, noise: f64, args: &Settings) -> String {
    let (mut miscl, mut f_err, mut times) = (Vec::new(), Vec::new(), Vec::new());
    // The error a user gets without `motions`.
    let mut miscl_estimated = Vec::new();
    let (mut n_right, mut outliers) = (0, eval::OutlierCounts::default());
    // How often each n was estimated (index n; 0: the solve failed).
    let mut found = [0usize; multibody::labels::MAX_MOTIONS + 1];
    for seed in 0..args.seeds {
        let spec = SceneSpec {
            motions: n,
            points_per_motion: args.points_per_motion,
            noise_px: noise,
            focal_px: focal,
            seed,
            layout: args.layout,
            ..SceneSpec::default()
        };
        let data = Contaminated::generate(&spec, args.outliers, args.kind);
        let input = TwoViewInput {
            x1: data.x1.clone(),
            x2: data.x2.clone(),
        };
        let base = TwoViewOptions {
            refine: args.refine,
            init: args.init,
            outlier_threshold_px: args.threshold,
            reject_outliers: args.reject,
            ..TwoViewOptions::default()
        };
        let start = Instant::now();
        let given = solve(
            &input,
            &TwoViewOptions {
                motions: Some(n),
                ..base.clone()
            },
        );
        times.push(start.elapsed().as_secs_f64() * 1e3);
        let truth = eval::truth_classes(&data.truth());
        match given {
            Ok(sol) => {
                miscl.push(100.0 * eval::misclassification(&sol.signed_labels(), &truth));
                for truth in 0..n {
                    f_err.push(eval::best_f_error_px(&data.scene, truth, &sol.fundamentals));
                }
                outliers.add(&sol.outliers, &data.outlier);
            }
            Err(_) => {
                miscl.push(100.0);
                outliers.add_missed(&data.outlier);
            }
        }
        let estimated = match solve(&input, &base) {
            Ok(sol) => {
                miscl_estimated.push(100.0 * eval::misclassification(&sol.signed_labels(), &truth));
                sol.motions
            }
            Err(_) => {
                miscl_estimated.push(100.0);
                0
            }
        };
        n_right += usize::from(estimated == n);
        found[estimated.min(multibody::labels::MAX_MOTIONS)] += 1;
    }
    let ratio = |r: Option<f64>| r.map_or_else(|| "-".to_string(), |r| format!("{r:.2}"));
    // "n x count" for every n found, "failed x count" for failed solves.
    let found = found
        .iter()
        .enumerate()
        .filter(|(_, &c)| c > 0)
        .map(|(k, c)| match k {
            0 => format!("failed x{c}"),
            k => format!("{k} x{c}"),
        })
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        "| {focal} | {n} | {noise} | {:.2} | {:.2} | {:.2e} | {:.0} | {found} | {:.2} | {} | {} | {:.3} |",
        stats::mean(&miscl),
        stats::median(&miscl),
        stats::median(&f_err),
        100.0 * n_right as f64 / args.seeds as f64,
        stats::mean(&miscl_estimated),
        ratio(outliers.precision()),
        ratio(outliers.recall()),
        stats::median(&times)
    )
}
