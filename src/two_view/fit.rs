//! Fit n motions: from the closed-form start, from local-sample hypotheses, or both; refine each start
//! (multibody refinement, then relabelling with the spatial prior and per-motion refits); keep the
//! start with the lowest labelling energy.

use super::motions::noise_sigma;
use super::multibody::{Multibody, Problem};
use super::refine::{refine, MultibodyCost, RefineOptions, Refinement};
use super::smooth::{Labelling, Neighbourhood};
use super::{sampling, segment, Init, SolveError, TwoViewInput, TwoViewOptions};
use crate::geometry::fundamental::{homogeneous, sampson_distance};
use nalgebra::{Matrix3, Vector2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Seed offset so the sampling stream differs from the factorisation stream.
const SAMPLING_STREAM: u64 = 0x5A4D_504C;

/// Most rounds of relabelling and per-motion refits after the multibody refinement.
const RELABEL_ROUNDS: usize = 5;

/// The fit of one candidate n.
#[derive(Debug, Clone)]
pub struct Fit {
    /// Pixel F_i.
    pub fundamentals: Vec<Matrix3<f64>>,
    /// Motion of each point (nearest, or spatially smoothed when refining with a prior).
    pub labels: Vec<usize>,
    /// The refinement of the kept start (None when refinement is off).
    pub refinement: Option<Refinement>,
    /// Each point's Sampson distance (px) to its own motion.
    pub residuals_px: Vec<f64>,
    /// Robust noise level (px) of each point's distance to its nearest motion.
    pub sigma_px: f64,
}

/// Fit n = mb.n motions as `options.init` says, and keep the start whose labelling energy (smoothed
/// truncated Sampson cost, at the smallest noise level any start reached) is lowest. With `Auto`, a
/// start that fails is skipped as long as the other succeeds.
pub fn fit_motions(
    problem: &Problem,
    graph: &Neighbourhood,
    mb: &Multibody,
    options: &TwoViewOptions,
) -> Result<Fit, SolveError> {
    let mut starts: Vec<Result<Vec<Matrix3<f64>>, SolveError>> = Vec::new();
    if options.init != Init::Sampling {
        starts.push(segment::segment(problem, mb, options).map(|s| s.fundamentals));
    }
    if options.init != Init::Algebraic {
        starts.push(sampling_start(problem, mb.n, options));
    }
    let mut fits = Vec::new();
    let mut first_error = None;
    for start in starts {
        options.deadline.check()?;
        match start.and_then(|fs| refine_start(problem, graph, fs, options)) {
            Ok(f) => fits.push(f),
            Err(SolveError::DeadlineExceeded(d)) => return Err(d.into()),
            Err(e) => first_error = first_error.or(Some(e)),
        }
    }
    if fits.len() == 1 {
        return Ok(fits.swap_remove(0));
    }
    let sigma = fits
        .iter()
        .map(|f| f.sigma_px)
        .fold(f64::INFINITY, f64::min);
    let energy = |f: &Fit| {
        let d2 = segment::squared_distances(problem, &f.fundamentals);
        Labelling {
            d2: &d2,
            sigma,
            beta: options.smoothing,
            graph,
        }
        .energy(&f.labels)
    };
    let energies: Vec<f64> = fits.iter().map(energy).collect();
    let best = (0..fits.len()).min_by(|&a, &b| energies[a].total_cmp(&energies[b]));
    match best {
        Some(i) => Ok(fits.swap_remove(i)),
        None => Err(first_error
            .unwrap_or_else(|| SolveError::Degenerate("no start could be fitted".into()))),
    }
}
/// n hypotheses from local samples, grown over their bodies and selected under a Sampson cost
/// truncated at the outlier threshold (or a noise-level estimate), then polished by Sampson
/// reassignment and per-group 8-point.
fn sampling_start(
    problem: &Problem,
    n: usize,
    options: &TwoViewOptions,
) -> Result<Vec<Matrix3<f64>>, SolveError> {
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed ^ SAMPLING_STREAM);
    let local = sampling::hypotheses(problem, options.max_hypotheses.max(n), &mut rng);
    let cap = options
        .outlier_threshold_px
        .unwrap_or_else(|| sampling::truncation_px(&segment::squared_distances(problem, &local)));
    let grow_px = options
        .outlier_threshold_px
        .unwrap_or(cap.max(sampling::MIN_GROW_PX));
    let hyps: Vec<Matrix3<f64>> = local
        .into_iter()
        .map(|f| sampling::grow(problem, f, grow_px))
        .collect();
    let dist = segment::squared_distances(problem, &hyps);
    let chosen = sampling::select(&dist, n, cap);
    if chosen.len() < n {
        return Err(SolveError::Degenerate(format!(
            "only {} distinct local hypotheses for {n} motions",
            chosen.len()
        )));
    }
    let fundamentals: Vec<Matrix3<f64>> = chosen.iter().map(|&h| hyps[h]).collect();
    let labels = segment::nearest(problem, &fundamentals).0;
    Ok(segment::reassign(
        problem,
        segment::Segmentation {
            labels,
            fundamentals,
        },
        options,
    )?
    .fundamentals)
}

/// Refine a start (when asked): the multibody refinement, then relabelling and per-motion refits.
fn refine_start(
    problem: &Problem,
    graph: &Neighbourhood,
    start: Vec<Matrix3<f64>>,
    options: &TwoViewOptions,
) -> Result<Fit, SolveError> {
    let model = MultibodyCost::new(problem, options.outlier_threshold_px);
    let settings = RefineOptions {
        outlier_threshold_px: options.outlier_threshold_px,
        ..RefineOptions::default()
    };
    let (fundamentals, labels, refinement) = if options.refine {
        let mut r = refine(problem, &start, &settings, &options.deadline)?;
        let (fs, labels) =
            relabel_and_refit(problem, graph, r.fundamentals.clone(), &settings, options)?;
        let own = own_distances(problem, &fs, &labels);
        r.labelled_cost_px2 =
            own.iter().map(|d| model.loss(d * d)).sum::<f64>() / own.len().max(1) as f64;
        (fs, labels, Some(r))
    } else {
        let labels = segment::nearest(problem, &start).0;
        (start, labels, None)
    };
    let residuals_px = own_distances(problem, &fundamentals, &labels);
    let sigma_px = noise_sigma(&segment::nearest(problem, &fundamentals).1);
    Ok(Fit {
        fundamentals,
        labels,
        refinement,
        residuals_px,
        sigma_px,
    })
}

/// Alternate labelling (nearest motion smoothed by the spatial prior, see [`smooth`]) and refining each
/// F_i alone on its labelled points (the n = 1 case of the same cost and LM), until the labels stop
/// changing. Points beyond the outlier threshold take no part in the refits. The multibody cost blurs
/// motions whose varieties pass near a point; given labels, each F_i is fitted to its own points only.
fn relabel_and_refit(
    problem: &Problem,
    graph: &Neighbourhood,
    mut fundamentals: Vec<Matrix3<f64>>,
    settings: &RefineOptions,
    options: &TwoViewOptions,
) -> Result<(Vec<Matrix3<f64>>, Vec<usize>), SolveError> {
    let label = |fs: &[Matrix3<f64>]| {
        let d2 = segment::squared_distances(problem, fs);
        let sigma = noise_sigma(&segment::nearest(problem, fs).1);
        Labelling {
            d2: &d2,
            sigma,
            beta: options.smoothing,
            graph,
        }
        .solve()
    };
    let mut labels = label(&fundamentals);
    for _ in 0..RELABEL_ROUNDS {
        let own = own_distances(problem, &fundamentals, &labels);
        for (i, f) in fundamentals.iter_mut().enumerate() {
            let idx: Vec<usize> = (0..problem.len())
                .filter(|&j| {
                    labels[j] == i && settings.outlier_threshold_px.is_none_or(|t| own[j] <= t)
                })
                .collect();
            if idx.len() < 8 {
                continue;
            }
            let pick = |pts: &[Vector2<f64>]| idx.iter().map(|&j| pts[j]).collect::<Vec<_>>();
            let Ok(group) = Problem::new(&TwoViewInput {
                x1: pick(&problem.x1),
                x2: pick(&problem.x2),
            }) else {
                continue;
            };
            *f = refine(&group, &[*f], settings, &options.deadline)?.fundamentals[0];
        }
        let next = label(&fundamentals);
        let done = next == labels;
        labels = next;
        if done {
            break;
        }
    }
    Ok((fundamentals, labels))
}

/// Each point's Sampson distance (px) to the F of its label.
pub fn own_distances(
    problem: &Problem,
    fundamentals: &[Matrix3<f64>],
    labels: &[usize],
) -> Vec<f64> {
    (0..problem.len())
        .map(|j| {
            sampson_distance(
                &fundamentals[labels[j]],
                &homogeneous(&problem.x1[j]),
                &homogeneous(&problem.x2[j]),
            )
        })
        .collect()
}
