//! Stage 6 of the two-view pipeline, the choice between starts: each start (the closed form, the
//! sampling starts) refined, relabelled and refitted per motion, labelled as it would be answered, and
//! the one with the lowest labelling energy kept.

use crate::parallel;
use crate::solve_error::SolveError;
use crate::two_view::closed_form::multibody::Multibody;
use crate::two_view::closed_form::segment;
use crate::two_view::contrario::wrong_match_cost;
use crate::two_view::fit::{labelled_fit, Fit, Start};
use crate::two_view::hypotheses::search::Search;
use crate::two_view::input::{Init, TwoViewOptions};
use crate::two_view::labelling::label::{label, Labelled};
use crate::two_view::labelling::smooth::Neighbourhood;
use crate::two_view::labelling::thresholds::Tails;
use crate::two_view::noise::{motion_sigma, CAP};
use crate::two_view::problem::Problem;
use crate::two_view::refine::cost::MultibodyCost;
use crate::two_view::refine::{refine, RefineOptions, Refinement};
use crate::two_view::regroup;
use crate::two_view::selection::starts::{self, Choices, Handicapped};
use nalgebra::Matrix3;

/// Most rounds of relabelling and per-motion refits after the multibody refinement.
const RELABEL_ROUNDS: usize = 5;

/// Most LM steps of one per-motion refit: the labels change between rounds, so each refit only needs
/// to follow them (the multibody refinement before it runs to convergence).
const REFIT_ITERATIONS: usize = 10;

/// Fit n motions as `options.init` says, label each start as it would be answered
/// ([`final_labels`]), and return the answer whose [`energy`] (twice its negative log-likelihood,
/// each motion at its own noise level, plus the spatial prior) plus its handicap ([`model_cost`]
/// for the choice among distinct hypotheses and for the split start, 0 for the others) is lowest.
/// The starts are judged by the labels they would be answered with, not by the half-normal labels
/// of their refinement: those keep motions that the final thresholds cut down (an F through
/// clustered wrong matches with a 20 px noise level), and on Hopkins155 with half the matches
/// re-paired the comparison on the final labels gives 14.56 % against 15.18 (BENCHMARKS.md).
/// Each motion's own noise level matters: at one scale common to the motions (the
/// smallest any start reached), a small motion tracked less precisely than the background cost more
/// inside than outside its threshold, and a start splitting the background in two while calling the
/// small motion's points wrong matches won (Hopkins155 two-view 7.16 against 6.32 %, BENCHMARKS.md);
/// at one scale per start, a closed form explaining a few points very tightly made a correct
/// sampling start's inliers look like outliers (80 % wrong matches: 14 tight points beat 108). The
/// closed form is a start only when `mb` is given (enough points for it). With `Auto`, a start that
/// fails is skipped as long as another succeeds.
pub fn fit_motions(
    problem: &Problem,
    graph: &Neighbourhood,
    mb: Option<&Multibody>,
    search: &Search,
    n: usize,
    choices: Choices,
    options: &TwoViewOptions,
) -> Result<Fit, SolveError> {
    let mut starts: Vec<(Start, Handicapped)> = Vec::new();
    let tau = threshold(options, search.scale_px(n));
    if let (Some(mb), true) = (mb, options.init != Init::Sampling) {
        starts.push((
            Start::Algebraic,
            (
                0.0,
                segment::segment(problem, mb, tau, options).map(|s| s.fundamentals),
            ),
        ));
    }
    if options.init != Init::Algebraic {
        for fs in starts::sampling_starts(problem, search, n, tau, choices, options) {
            starts.push((Start::Sampling, fs));
        }
    }
    // Each start is refined on its own (on the thread pool), then read in start order.
    let refined = parallel::map(&starts, |(start, (_, fs))| {
        options.deadline.check()?;
        fs.clone()
            .and_then(|fs| refine_start(problem, graph, fs, *start, search, options))
    });
    let (mut fits, mut handicaps) = (Vec::new(), Vec::new());
    let mut first_error = None;
    for ((_, (handicap, _)), outcome) in starts.iter().zip(refined) {
        match outcome {
            Ok(f) => {
                fits.push(f);
                handicaps.push(*handicap);
            }
            Err(SolveError::DeadlineExceeded(d)) => return Err(d.into()),
            Err(e) => first_error = first_error.or(Some(e)),
        }
    }
    // Each start is answered with its final labels (`final_labels`) and judged by them, computed
    // once per distinct set of motions (several starts often refine to the same F's), the distinct
    // ones on the thread pool.
    let first_same: Vec<usize> = (0..fits.len())
        .map(|i| {
            (0..i)
                .find(|&k| fits[k].fundamentals == fits[i].fundamentals)
                .unwrap_or(i)
        })
        .collect();
    let indices: Vec<usize> = (0..fits.len()).collect();
    let labelled = parallel::map(&indices, |&i| {
        (first_same[i] == i).then(|| {
            let mut answer = fits[i].clone();
            final_labels(problem, graph, &mut answer, search, options);
            let e = energy(problem, graph, &answer, search, options.smoothing);
            (answer, e)
        })
    });
    let mut answers: Vec<Fit> = Vec::with_capacity(fits.len());
    let mut energies: Vec<f64> = Vec::with_capacity(fits.len());
    for ((fit, own), k) in fits.into_iter().zip(labelled).zip(first_same) {
        let (answer, e) = match own {
            Some(labelled) => labelled,
            // The same labels as the earlier fit k; its own start and refinement record.
            None => (
                Fit {
                    start: fit.start,
                    refinement: fit.refinement,
                    ..answers[k].clone()
                },
                energies[k],
            ),
        };
        answers.push(answer);
        energies.push(e);
    }
    let handicapped = |i: usize| energies[i] + handicaps[i];
    let best = (0..answers.len()).min_by(|&a, &b| handicapped(a).total_cmp(&handicapped(b)));
    match best {
        Some(i) => Ok(answers.swap_remove(i)),
        None => Err(first_error
            .unwrap_or_else(|| SolveError::Degenerate("no start could be fitted".into()))),
    }
}

/// The fit `chosen`, or the regrouping start ([`regroup::starts`]) of lowest energy among those
/// whose fit is `acceptable`, refined and labelled as every start is, where its energy is lower
/// (ties keep the fit).
pub(crate) fn regrouped(
    problem: &Problem,
    graph: &Neighbourhood,
    search: &Search,
    chosen: Fit,
    acceptable: impl Fn(&Fit) -> bool,
    options: &TwoViewOptions,
) -> Result<Fit, SolveError> {
    let energy = energy(problem, graph, &chosen, search, options.smoothing);
    let starts = regroup::starts(problem, search, &chosen, options.seed);
    // Each on its own (on the thread pool), then read in start order.
    let tried = parallel::map(&starts, |fs| {
        options.deadline.check()?;
        let mut fit = refine_start(problem, graph, fs.clone(), Start::Sampling, search, options)?;
        final_labels(problem, graph, &mut fit, search, options);
        let e = self::energy(problem, graph, &fit, search, options.smoothing);
        Ok::<_, SolveError>((fit, e))
    });
    let mut best = (chosen, energy);
    for outcome in tried {
        match outcome {
            Ok((fit, e)) if e < best.1 && acceptable(&fit) => best = (fit, e),
            Err(SolveError::DeadlineExceeded(d)) => return Err(d.into()),
            _ => {}
        }
    }
    Ok(best.0)
}

/// Twice the negative log-likelihood of a fit, each motion at its own noise level, plus the spatial
/// prior (in the units of [`Labelling::energy`]): an inlier of motion i costs min(d^2 / sigma_i^2,
/// CAP) + 2 ln sigma_i, a wrong match 2 ln(sqrt(2 / pi) / p) (the half-normal's and the background's
/// densities at distance 0, p per px), and each disagreeing neighbour pair `beta`. sigma_i is the
/// robust noise level of motion i's inliers, corrected for the 7 degrees of freedom their F took
/// from them (the factor sqrt(m / (m - 7)) for m inliers); the points of a motion with at most 7
/// inliers, which any F through a sample explains, cost as wrong matches.
pub(crate) fn energy(
    problem: &Problem,
    graph: &Neighbourhood,
    f: &Fit,
    search: &Search,
    beta: f64,
) -> f64 {
    let n = f.fundamentals.len();
    let wrong = wrong_match_cost(&search.background);
    let mut energy = f.outliers.iter().filter(|&&o| o).count() as f64 * wrong;
    for i in 0..n {
        let mine: Vec<f64> = (0..problem.len())
            .filter(|&j| f.labels[j] == i && !f.outliers[j])
            .map(|j| f.residuals_px[j])
            .collect();
        let Some(sigma) = motion_sigma(&mine) else {
            energy += mine.len() as f64 * wrong;
            continue;
        };
        let (s2, log) = (sigma * sigma, 2.0 * sigma.ln());
        energy += mine
            .iter()
            .map(|d| (d * d / s2).min(CAP) + log)
            .sum::<f64>();
    }
    let labels: Vec<usize> = f
        .labels
        .iter()
        .zip(&f.outliers)
        .map(|(&l, &o)| if o { n } else { l })
        .collect();
    energy + beta * graph.disagreements(&labels) as f64
}

/// The threshold (px) of the robust steps: the given one; with rejection on, the search's scale;
/// none with rejection off.
fn threshold(options: &TwoViewOptions, scale_px: Option<f64>) -> Option<f64> {
    options
        .outlier_threshold_px
        .or(scale_px.filter(|_| options.reject_outliers))
}

/// The threshold (px) of a start's robust steps ([`threshold`]): at the search's scale for its
/// motions, or, where the search found none (or did not run), at the start's own scale
/// ([`start_scale`]).
fn start_threshold(
    problem: &Problem,
    search: &Search,
    start: &[Matrix3<f64>],
    options: &TwoViewOptions,
) -> Option<f64> {
    let scale = search
        .scale_px(start.len())
        .or_else(|| start_scale(search, problem, start));
    threshold(options, scale)
}

/// Refine a start (when asked): the multibody refinement (truncated Cauchy loss at the threshold),
/// then relabelling (with the outlier label when rejecting) and per-motion refits ([`settle`]).
fn refine_start(
    problem: &Problem,
    graph: &Neighbourhood,
    start: Vec<Matrix3<f64>>,
    kind: Start,
    search: &Search,
    options: &TwoViewOptions,
) -> Result<Fit, SolveError> {
    let tau = start_threshold(problem, search, &start, options);
    let settings = RefineOptions {
        outlier_threshold_px: tau,
        ..RefineOptions::default()
    };
    let refinement = if options.refine {
        Some(refine(problem, &start, &settings, &options.deadline)?)
    } else {
        None
    };
    let fundamentals = match &refinement {
        Some(r) => r.fundamentals.clone(),
        None => start,
    };
    let found = Found {
        fundamentals,
        refinement,
        kind,
    };
    settle(problem, graph, found, tau, search, options)
}

/// Motions to label: their F's, the record of their refinement and the start they came from.
pub(crate) struct Found {
    /// Pixel F_i.
    pub fundamentals: Vec<Matrix3<f64>>,
    /// What their refinement did (None when refinement is off).
    pub refinement: Option<Refinement>,
    /// The start they came from.
    pub kind: Start,
}

/// The motions `found` relabelled and refitted per motion ([`relabel_and_refit`]; labelled only,
/// without refinement), and their record's labelled cost at the robust scale `tau`.
fn settle(
    problem: &Problem,
    graph: &Neighbourhood,
    found: Found,
    tau: Option<f64>,
    search: &Search,
    options: &TwoViewOptions,
) -> Result<Fit, SolveError> {
    let Found {
        fundamentals,
        refinement,
        kind,
    } = found;
    let (fundamentals, labelled) = if options.refine {
        relabel_and_refit(problem, graph, fundamentals, search, options)?
    } else {
        let beta = smoothing(options);
        let labelled = label(
            problem,
            graph,
            &fundamentals,
            search,
            beta,
            Tails::Light,
            options,
        );
        (fundamentals, labelled)
    };
    let mut fit = labelled_fit(problem, fundamentals, labelled, refinement, kind);
    if let Some(r) = fit.refinement.as_mut() {
        let model = MultibodyCost::new(problem, tau);
        let own = &fit.residuals_px;
        r.labelled_cost_px2 =
            own.iter().map(|d| model.loss(d * d)).sum::<f64>() / own.len().max(1) as f64;
    }
    Ok(fit)
}

/// The answer of motions found elsewhere (on a sample of `problem`'s matches,
/// [`crate::two_view::sampled`]): relabelled and refitted per motion on every match as a refined
/// start is, then given their final labels.
pub(crate) fn answer_found(
    problem: &Problem,
    graph: &Neighbourhood,
    found: Found,
    search: &Search,
    options: &TwoViewOptions,
) -> Result<Fit, SolveError> {
    let tau = start_threshold(problem, search, &found.fundamentals, options);
    let mut fit = settle(problem, graph, found, tau, search, options)?;
    final_labels(problem, graph, &mut fit, search, options);
    Ok(fit)
}

/// The weight of the spatial prior in the labelling: the option's, only when refining.
fn smoothing(options: &TwoViewOptions) -> f64 {
    if options.refine {
        options.smoothing
    } else {
        0.0
    }
}

/// The final labelling of a fit (with rejection on and no threshold given): its motions kept, each
/// motion's threshold from the inlier model its distances favour, half-normal or with the noise
/// scale spread ([`inliers`]), so that the heavier tail of real matches is not cut off. The fits
/// are refined with half-normal thresholds only (on Hopkins155 with half the matches re-paired,
/// letting the spread model into the refinement's labels cost 1.7 points, BENCHMARKS.md), and
/// compared on these labels ([`fit_motions`]).
fn final_labels(
    problem: &Problem,
    graph: &Neighbourhood,
    fit: &mut Fit,
    search: &Search,
    options: &TwoViewOptions,
) {
    if !options.reject_outliers || options.outlier_threshold_px.is_some() {
        return;
    }
    let labelled = label(
        problem,
        graph,
        &fit.fundamentals,
        search,
        smoothing(options),
        Tails::Heavy,
        options,
    );
    let fundamentals = std::mem::take(&mut fit.fundamentals);
    let refinement = fit.refinement.take();
    *fit = labelled_fit(problem, fundamentals, labelled, refinement, fit.start);
}

/// The inlier scale of a start when the search found nothing meaningful: the largest a-contrario
/// scale of its meaningful motions.
fn start_scale(search: &Search, problem: &Problem, fs: &[Matrix3<f64>]) -> Option<f64> {
    fs.iter()
        .map(|f| search.background.of(problem, f, &search.subset))
        .filter(|s| s.is_meaningful())
        .map(|s| s.scale_px)
        .reduce(f64::max)
}

/// Alternate labelling (see [`label`]) and refining each F_i alone on its labelled inliers (the n = 1
/// case of the same cost and LM), until the labels stop changing. The multibody cost blurs motions
/// whose varieties pass near a point; given labels, each F_i is fitted to its own points only.
fn relabel_and_refit(
    problem: &Problem,
    graph: &Neighbourhood,
    mut fundamentals: Vec<Matrix3<f64>>,
    search: &Search,
    options: &TwoViewOptions,
) -> Result<(Vec<Matrix3<f64>>, Labelled), SolveError> {
    let relabel = |fs: &[Matrix3<f64>]| {
        label(
            problem,
            graph,
            fs,
            search,
            options.smoothing,
            Tails::Light,
            options,
        )
    };
    let mut labelled = relabel(&fundamentals);
    for _ in 0..RELABEL_ROUNDS {
        for (i, f) in fundamentals.iter_mut().enumerate() {
            let idx: Vec<usize> = (0..problem.len())
                .filter(|&j| labelled.labels[j] == i && !labelled.outliers[j])
                .collect();
            if idx.len() < 8 {
                continue;
            }
            let Ok(group) = problem.subset(&idx) else {
                continue;
            };
            let settings = RefineOptions {
                outlier_threshold_px: labelled.thresholds.as_ref().map(|t| t.reference[i]),
                max_iterations: REFIT_ITERATIONS,
                ..RefineOptions::default()
            };
            *f = refine(&group, &[*f], &settings, &options.deadline)?.fundamentals[0];
        }
        let next = relabel(&fundamentals);
        let done = next.labels == labelled.labels && next.outliers == labelled.outliers;
        labelled = next;
        if done {
            break;
        }
    }
    Ok((fundamentals, labelled))
}
