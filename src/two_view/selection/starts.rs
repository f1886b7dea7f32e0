//! Stage 3 of the two-view pipeline, the sampling starts: n motions chosen from the pool of hypotheses
//! in up to four ways (and the split of a union), each polished by robust Sampson reassignment and
//! per-group 8-point, with the handicap each pays when the starts are compared.

use crate::solve_error::SolveError;
use crate::two_view::assign::{self, Assignment};
use crate::two_view::contrario::wrong_match_cost;
use crate::two_view::hypotheses::search::Search;
use crate::two_view::input::TwoViewOptions;
use crate::two_view::noise::motion_sigma;
use crate::two_view::problem::Problem;
use crate::two_view::selection::choose;
use nalgebra::Matrix3;

/// Which sampling starts a fit refines (see [`sampling_starts`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Choices {
    /// The facility-location choice alone (how the candidates of an estimated n are compared: their
    /// unique support is measured on it).
    Single,
    /// All three choices for two motions or more (the fit that is returned).
    Diverse,
}

/// A start's motions, or why it has none.
pub(crate) type StartResult = Result<Vec<Matrix3<f64>>, SolveError>;

/// A start and its handicap: what its refined fit adds to the labelling energy when the starts are
/// compared (see [`model_cost`]).
pub(crate) type Handicapped = (f64, StartResult);

/// The sampling starts: n motions chosen from the pool ([`choose::pool`]) in one or four ways
/// (`choices`; distinct choices only, the labelling energy decides among them after refinement),
/// each polished by robust Sampson reassignment and per-group 8-point. The choices: the n that
/// minimise the Sampson cost truncated at the inlier scale (or a noise-level estimate when nothing
/// meaningful was found); the most meaningful hypothesis in turn on the points not yet explained
/// ([`choose::select_sequential`]); the first choice among hypotheses distinct in consensus space
/// ([`choose::select_distinct`]); the n that minimise the energy's likelihood terms, each
/// meaningful hypothesis at the noise level of its a-contrario inliers ([`choose::select_likely`]).
/// The truncated cost alone is fooled by near-duplicates of a large motion, which split its noise
/// between them, where a small motion among many wrong matches gains less (measured on Hopkins155
/// with half the matches re-paired: the choices are about as good alone, but fail on different
/// pairs; dropping any one of the four costs 0.1-1.0 points there or on the clean pairs). The last
/// two pay [`model_cost`]: each drops hypotheses (the last, those not meaningful, and it may take a
/// tight part of a motion for the whole), so each replaces the others' fit only when it gains more
/// than one more F's worth (Hopkins155 two-view 6.41 -> 6.00 % with the handicap on the last,
/// BENCHMARKS.md).
pub(crate) fn sampling_starts(
    problem: &Problem,
    search: &Search,
    n: usize,
    tau: Option<f64>,
    choices: Choices,
    options: &TwoViewOptions,
) -> Vec<Handicapped> {
    let pool = choose::pool(&search.found, &search.unmet, &search.local);
    let dist = problem.squared_sampson(&pool, search.subset.iter().copied());
    let cap = search
        .scale_px(n)
        .or(tau)
        .unwrap_or_else(|| choose::truncation_px(&dist));
    let mut chosen = vec![(0.0, choose::select(&dist, n, cap))];
    // With one motion there is no second slot for a near-duplicate to take: one choice.
    if choices == Choices::Diverse && n > 1 {
        let sequential =
            choose::select_sequential(problem, &search.background, &pool, &search.subset, n);
        chosen.push((0.0, sequential));
        chosen.push((
            model_cost(problem.len()),
            choose::select_distinct(&dist, n, cap),
        ));
        let sigmas: Vec<Option<f64>> = dist
            .iter()
            .map(|row| {
                let mut r: Vec<f64> = row.iter().map(|d| d.sqrt()).collect();
                let s = search.background.significance(&mut r);
                // `r` now starts with the distances within the largest scale, sorted.
                if !s.is_meaningful() {
                    return None;
                }
                motion_sigma(&r[..s.inliers])
            })
            .collect();
        chosen.push((
            model_cost(problem.len()),
            choose::select_likely(&dist, &sigmas, wrong_match_cost(&search.background), n),
        ));
    }
    let (mut distinct, mut seen) = (Vec::with_capacity(chosen.len()), Vec::new());
    for (handicap, chosen) in chosen {
        let mut key = chosen.clone();
        key.sort_unstable();
        if !seen.contains(&key) {
            seen.push(key);
            distinct.push((handicap, chosen));
        }
    }
    let mut starts: Vec<Handicapped> = distinct
        .into_iter()
        .map(|(handicap, chosen)| {
            let start = sampling_start(problem, &pool, &chosen, n, tau, options);
            (handicap, start)
        })
        .collect();
    if let Some(split) = search
        .split
        .as_ref()
        .filter(|s| s.len() == n && choices == Choices::Diverse)
    {
        let all: Vec<usize> = (0..n).collect();
        starts.push((
            model_cost(problem.len()),
            sampling_start(problem, split, &all, n, tau, options),
        ));
    }
    starts
}

/// The model cost of one fundamental matrix in GRIC (Torr 1998), in the labelling energy's units:
/// 7 parameters at ln(4 N) each for N correspondences (4 coordinates each). The choice among
/// distinct hypotheses ([`choose::select_distinct`]) pays it, as the choice by likelihood does
/// ([`sampling_starts`]): that choice drops hypotheses, and a true motion whose consensus overlaps
/// another's (a short baseline, where every F explains most points) is dropped too, so its fit
/// replaces the others only when it gains more than one more F's worth. Measured without it: the multi-frame `pairwise` method lost 6.25 % of a synthetic 3-motion
/// scene (5.00 before), from frame pairs one frame apart, labelled worse at a lower energy.
pub(crate) fn model_cost(points: usize) -> f64 {
    7.0 * (4.0 * points as f64).ln()
}

/// One sampling start: the chosen hypotheses of `pool`, polished by robust Sampson reassignment and
/// per-group 8-point.
fn sampling_start(
    problem: &Problem,
    pool: &[Matrix3<f64>],
    chosen: &[usize],
    n: usize,
    tau: Option<f64>,
    options: &TwoViewOptions,
) -> StartResult {
    if chosen.len() < n {
        return Err(SolveError::Degenerate(format!(
            "only {} distinct hypotheses for {n} motions",
            chosen.len()
        )));
    }
    let fundamentals: Vec<Matrix3<f64>> = chosen.iter().map(|&h| pool[h]).collect();
    let labels = assign::nearest(problem, &fundamentals).labels;
    Ok(assign::reassign(
        problem,
        Assignment {
            labels,
            fundamentals,
        },
        tau,
        options,
    )?
    .fundamentals)
}
