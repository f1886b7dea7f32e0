//! Fit n motions: from the closed-form start, from local-sample hypotheses, or both; refine each
//! start; keep the one with the lowest cost mean_j rho(min_i d_ij^2) (it needs no labels, so starts
//! compare fairly).

use super::multibody::{Multibody, Problem};
use super::refine::{polish_by_labels, refine, MultibodyCost, RefineOptions, Refinement};
use super::{sampling, segment, Init, SolveError, TwoViewOptions};
use nalgebra::Matrix3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Seed offset so the sampling stream differs from the factorisation stream.
const SAMPLING_STREAM: u64 = 0x5A4D_504C;

/// The fit of one candidate n.
#[derive(Debug, Clone)]
pub struct Fit {
    /// Pixel F_i.
    pub fundamentals: Vec<Matrix3<f64>>,
    /// The refinement of the kept start (None when refinement is off).
    pub refinement: Option<Refinement>,
    /// Each point's Sampson distance (px) to its nearest motion.
    pub residuals_px: Vec<f64>,
    /// Mean loss of the residuals (px^2; robust when an outlier threshold is set): how starts compare.
    pub cost_px2: f64,
}

/// Fit n = mb.n motions as `options.init` says. With `Auto`, a start that fails is skipped as long as
/// the other succeeds.
pub fn fit_motions(problem: &Problem, mb: &Multibody, options: &TwoViewOptions) -> Result<Fit, SolveError> {
    let mut starts: Vec<Result<Vec<Matrix3<f64>>, SolveError>> = Vec::new();
    if options.init != Init::Sampling {
        starts.push(segment::segment(problem, mb, options).map(|s| s.fundamentals));
    }
    if options.init != Init::Algebraic {
        starts.push(sampling_start(problem, mb.n, options));
    }
    let mut best: Option<Fit> = None;
    let mut first_error = None;
    for start in starts {
        options.deadline.check()?;
        let fit = start.and_then(|fs| polish(problem, fs, options));
        match fit {
            Ok(f) if best.as_ref().is_none_or(|b| f.cost_px2 < b.cost_px2) => best = Some(f),
            Ok(_) => {}
            Err(SolveError::DeadlineExceeded(d)) => return Err(d.into()),
            Err(e) => first_error = first_error.or(Some(e)),
        }
    }
    best.ok_or_else(|| first_error.unwrap_or_else(|| SolveError::Degenerate("no start could be fitted".into())))
}

/// n hypotheses from local samples, grown over their bodies and selected under a Sampson cost
/// truncated at the outlier threshold (or a noise-level estimate), then polished by Sampson
/// reassignment and per-group 8-point.
fn sampling_start(problem: &Problem, n: usize, options: &TwoViewOptions) -> Result<Vec<Matrix3<f64>>, SolveError> {
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed ^ SAMPLING_STREAM);
    let local = sampling::hypotheses(problem, options.max_hypotheses.max(n), &mut rng);
    let cap = options.outlier_threshold_px.unwrap_or_else(|| sampling::truncation_px(&sampling::distances(problem, &local)));
    let grow_px = options.outlier_threshold_px.unwrap_or(cap.max(sampling::MIN_GROW_PX));
    let hyps: Vec<Matrix3<f64>> = local.into_iter().map(|f| sampling::grow(problem, f, grow_px)).collect();
    let dist = sampling::distances(problem, &hyps);
    let chosen = sampling::select(&dist, n, cap);
    if chosen.len() < n {
        return Err(SolveError::Degenerate(format!("only {} distinct local hypotheses for {n} motions", chosen.len())));
    }
    let fundamentals: Vec<Matrix3<f64>> = chosen.iter().map(|&h| hyps[h]).collect();
    let labels = segment::nearest_motion(problem, &fundamentals);
    Ok(segment::reassign(problem, segment::Segmentation { labels, fundamentals }, options)?.fundamentals)
}

/// Refine a start (when asked) and measure it.
fn polish(problem: &Problem, start: Vec<Matrix3<f64>>, options: &TwoViewOptions) -> Result<Fit, SolveError> {
    let model = MultibodyCost::new(problem, options.outlier_threshold_px);
    let (fundamentals, refinement) = if options.refine {
        let settings = RefineOptions { outlier_threshold_px: options.outlier_threshold_px, ..RefineOptions::default() };
        let mut r = refine(problem, &start, &settings, &options.deadline)?;
        let (polished, labelled_cost) = polish_by_labels(problem, r.fundamentals.clone(), &settings, &options.deadline)?;
        r.labelled_cost_px2 = labelled_cost;
        (polished, Some(r))
    } else {
        (start, None)
    };
    let residuals_px = segment::nearest_distances(problem, &fundamentals);
    let cost_px2 = residuals_px.iter().map(|d| model.loss(d * d)).sum::<f64>() / residuals_px.len().max(1) as f64;
    Ok(Fit { fundamentals, refinement, residuals_px, cost_px2 })
}
