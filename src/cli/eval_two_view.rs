//! `multibody eval synth`: the two-view synthetic sweep (n x noise x seeds x focal length), printing
//! misclassification, F error (RMS Sampson distance, px, of the motion's noise-free correspondences
//! under the estimated F), how often n is estimated right, and time per solve.

use multibody::synth::{Scene, SceneSpec};
use multibody::two_view::{solve, Init, TwoViewInput, TwoViewOptions};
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
    /// Start of the refinement: algebraic, sampling or auto.
    #[arg(long, default_value = "auto")]
    init: String,
}

struct Settings {
    seeds: u64,
    points_per_motion: usize,
    refine: bool,
    init: Init,
}

const MOTIONS: [usize; 4] = [1, 2, 3, 4];
const NOISE: [f64; 5] = [0.0, 0.25, 0.5, 1.0, 2.0];
const FOCAL: [f64; 2] = [500.0, 900.0];

/// Two-view options of `eval DIR --two-view`.
#[derive(Debug, clap::Args)]
pub struct DatasetArgs {
    /// Two-view: start of the refinement (algebraic, sampling or auto).
    #[arg(long, default_value = "auto")]
    init: String,
    /// Two-view: closed form only (no optimal refinement).
    #[arg(long)]
    no_refine: bool,
    /// Two-view: estimate the number of motions instead of giving it.
    #[arg(long)]
    estimate_motions: bool,
}

/// The two-view solver on each sequence's first and last frame, as `eval` runs it.
pub fn dataset_solver(args: &DatasetArgs) -> Result<super::eval::Solver, String> {
    let init = parse_init(&args.init)?;
    let (refine, estimate) = (!args.no_refine, args.estimate_motions);
    Ok(super::eval::Solver {
        name: format!("two-view (first and last frame; init {}, refine {refine}, motions {})", args.init, if estimate { "estimated" } else { "given" }),
        solve: Box::new(move |seq| {
            let (first, last) = match (seq.frames.first(), seq.frames.last()) {
                (Some(f), Some(l)) => (f.clone(), l.clone()),
                _ => return Err("no frames".into()),
            };
            let options = TwoViewOptions { motions: (!estimate).then_some(seq.motions), init, refine, ..TwoViewOptions::default() };
            let sol = solve(&TwoViewInput { x1: first, x2: last }, &options).map_err(|e| e.to_string())?;
            Ok(sol.labels.iter().zip(&sol.outliers).map(|(&l, &o)| if o { -1 } else { l as i64 }).collect())
        }),
    })
}

fn parse_init(name: &str) -> Result<Init, String> {
    serde_json::from_value(serde_json::Value::String(name.to_string())).map_err(|_| format!("--init must be algebraic, sampling or auto, got {name:?}"))
}

/// Run the sweep and print one table row per (focal, n, noise).
pub fn run(args: SynthArgs) -> ExitCode {
    let init = match parse_init(&args.init) {
        Ok(i) => i,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let args = Settings { seeds: args.seeds, points_per_motion: args.points_per_motion, refine: !args.no_refine, init };
    println!("init {:?}, refine {}, {} seeds, {} points per motion", args.init, args.refine, args.seeds, args.points_per_motion);
    println!("| focal px | n | noise px | mean miscl. % | median miscl. % | median F error px | n right % | median ms/solve |");
    println!("|---|---|---|---|---|---|---|---|");
    for focal in FOCAL {
        for n in MOTIONS {
            for noise in NOISE {
                println!("{}", cell(focal, n, noise, &args));
            }
        }
    }
    ExitCode::SUCCESS
}

fn cell(focal: f64, n: usize, noise: f64, args: &Settings) -> String {
    let (mut miscl, mut f_err, mut times) = (Vec::new(), Vec::new(), Vec::new());
    let mut n_right = 0;
    for seed in 0..args.seeds {
        let spec = SceneSpec { motions: n, points_per_motion: args.points_per_motion, noise_px: noise, focal_px: focal, seed };
        let scene = Scene::generate(&spec);
        let input = TwoViewInput { x1: scene.x1.clone(), x2: scene.x2.clone() };
        let start = Instant::now();
        let base = TwoViewOptions { refine: args.refine, init: args.init, ..TwoViewOptions::default() };
        let given = solve(&input, &TwoViewOptions { motions: Some(n), ..base.clone() });
        times.push(start.elapsed().as_secs_f64() * 1e3);
        match given {
            Ok(sol) => {
                let (err, matching) = best_matching(&sol.labels, &scene.labels, n);
                miscl.push(100.0 * err);
                for (truth, est) in matching.iter().enumerate() {
                    f_err.push(scene.f_error_px(truth, &sol.fundamentals[*est]));
                }
            }
            Err(_) => miscl.push(100.0),
        }
        let estimated = solve(&input, &base);
        n_right += usize::from(estimated.map(|s| s.motions == n).unwrap_or(false));
    }
    format!(
        "| {focal} | {n} | {noise} | {:.2} | {:.2} | {:.2e} | {:.0} | {:.3} |",
        mean(&miscl),
        median(&mut miscl),
        median(&mut f_err),
        100.0 * n_right as f64 / args.seeds as f64,
        median(&mut times)
    )
}

/// Misclassification under the best one-to-one matching of estimated to true labels (n <= 5, so all
/// permutations), and that matching: matching[true motion] = estimated motion.
fn best_matching(est: &[usize], truth: &[usize], n: usize) -> (f64, Vec<usize>) {
    let mut counts = vec![vec![0usize; n]; n];
    for (&e, &t) in est.iter().zip(truth) {
        if e < n && t < n {
            counts[t][e] += 1;
        }
    }
    let mut perm: Vec<usize> = (0..n).collect();
    let mut best = (0, perm.clone());
    permutations(&mut perm, 0, &mut |p| {
        let agree = (0..n).map(|t| counts[t][p[t]]).sum::<usize>();
        if agree > best.0 {
            best = (agree, p.to_vec());
        }
    });
    (1.0 - best.0 as f64 / truth.len() as f64, best.1)
}

fn permutations(p: &mut Vec<usize>, k: usize, visit: &mut impl FnMut(&[usize])) {
    if k == p.len() {
        visit(p);
        return;
    }
    for i in k..p.len() {
        p.swap(k, i);
        permutations(p, k + 1, visit);
        p.swap(k, i);
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 { v[m] } else { 0.5 * (v[m - 1] + v[m]) }
}
