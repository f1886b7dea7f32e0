//! Fit n motions: from the closed-form start, from the robust sampling start, or both; refine each
//! start (multibody refinement, robust at the inlier scale, then relabelling with the spatial prior and
//! per-motion refits); keep the start with the lowest labelling energy; then mark the points that no
//! motion explains as outliers.

use super::coherence::{self, Coherence};
use super::contrario::{self, Background};
use super::motions::noise_sigma;
use super::multibody::{Multibody, Problem};
use super::refine::{refine, MultibodyCost, RefineOptions, Refinement};
use super::sampling::{self, Scored};
use super::smooth::{self, Labelling, Neighbourhood};
use super::{inliers, segment, Init, SolveError, TwoViewOptions};
use nalgebra::Matrix3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Seed offset so the sampling stream differs from the factorisation stream.
const SAMPLING_STREAM: u64 = 0x5A4D_504C;

/// Most rounds of relabelling and per-motion refits after the multibody refinement.
const RELABEL_ROUNDS: usize = 5;
/// Most LM steps of one per-motion refit: the labels change between rounds, so each refit only needs
/// to follow them (the multibody refinement before it runs to convergence).
const REFIT_ITERATIONS: usize = 10;

/// Which start a fit came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// The closed-form multibody 8-point solution.
    Algebraic,
    /// The robust sampling start (local and global samples, joint selection).
    Sampling,
}

/// The fit of one candidate n.
#[derive(Debug, Clone)]
pub struct Fit {
    /// Pixel F_i.
    pub fundamentals: Vec<Matrix3<f64>>,
    /// Motion of each point (nearest, or spatially smoothed when refining with a prior).
    pub labels: Vec<usize>,
    /// Points no motion explains (all false when outlier rejection is off).
    pub outliers: Vec<bool>,
    /// The refinement of the kept start (None when refinement is off).
    pub refinement: Option<Refinement>,
    /// Each point's Sampson distance (px) to its own motion.
    pub residuals_px: Vec<f64>,
    /// Robust noise level (px) of the inliers' distances to their own motion.
    pub sigma_px: f64,
    /// The motions' inlier thresholds: given, or chosen from the data (None: no rejection).
    pub thresholds: Option<Thresholds>,
    /// The start the fit came from.
    pub start: Start,
}

/// A start's motions, or why it has none.
type StartResult = Result<Vec<Matrix3<f64>>, SolveError>;

/// A start and its handicap: what its refined fit adds to the labelling energy when the starts are
/// compared (see [`model_cost`]).
type Handicapped = (f64, StartResult);

/// The robust search of a problem, shared by every candidate n: the scoring subset, its background
/// model, each point's neighbourhood consensus, the local hypotheses and the sequentially found
/// motions.
pub struct Search {
    subset: Vec<usize>,
    background: Background,
    /// Each point's neighbourhood consensus, which moves its inlier thresholds.
    coherence: Coherence,
    local: Vec<Scored>,
    /// The motions found by the sequential a-contrario RANSAC, most meaningful first.
    pub found: Vec<Scored>,
    /// The best hypotheses of the searches after the last meaningful motion ([`sampling::Peeled`]).
    unmet: Vec<Scored>,
    /// With fewer motions found than searched for: the found motions with the widest split in two
    /// ([`sampling::split_widest`]), one more sampling start.
    split: Option<Vec<Matrix3<f64>>>,
}

impl Search {
    /// Search for up to `motions` motions.
    pub fn run(
        problem: &Problem,
        motions: usize,
        options: &TwoViewOptions,
    ) -> Result<Self, SolveError> {
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed ^ SAMPLING_STREAM);
        let raw = sampling::hypotheses(problem, options.max_hypotheses.max(motions), &mut rng);
        let subset = sampling::scoring_subset(problem.len(), &mut rng);
        let background = Background::new(problem, problem.len());
        let local = sampling::polished(problem, &background, &raw, &subset, &options.deadline)?;
        let neighbours = super::neighbours::JointNeighbours::new(problem);
        let sampling::Peeled { found, unmet } = sampling::peel(
            problem,
            &neighbours,
            &background,
            &local,
            &subset,
            motions,
            &mut rng,
            &options.deadline,
        )?;
        // Only with n given: there must be n motions, so fewer found means a union; with n
        // estimated, fewer found may mean the candidate is too large.
        let split = if options.motions.is_some() && !found.is_empty() && found.len() < motions {
            sampling::split_widest(
                problem,
                &neighbours,
                &background,
                &subset,
                &found,
                &mut rng,
                &options.deadline,
            )?
        } else {
            None
        };
        Ok(Self {
            subset,
            background,
            coherence: consensus(problem, options),
            local,
            found,
            unmet,
            split,
        })
    }

    /// No search (the closed form alone, n given): the background model and the consensus only.
    pub fn none(problem: &Problem, options: &TwoViewOptions) -> Self {
        let subset = sampling::scoring_subset(
            problem.len(),
            &mut ChaCha8Rng::seed_from_u64(SAMPLING_STREAM),
        );
        Self {
            background: Background::new(problem, problem.len()),
            coherence: consensus(problem, options),
            subset,
            local: Vec::new(),
            found: Vec::new(),
            unmet: Vec::new(),
            split: None,
        }
    }

    /// The background model of the problem (for a-contrario tests on all its correspondences).
    pub fn background(&self) -> &Background {
        &self.background
    }

    /// The inlier scale (px) of n motions: the widest a-contrario scale among the first n found
    /// (bodies differ in noise, and a robust step must not treat a noisier body as outliers).
    pub fn scale_px(&self, n: usize) -> Option<f64> {
        self.found
            .iter()
            .take(n)
            .map(|s| s.significance.scale_px)
            .reduce(f64::max)
    }
}

/// The neighbourhood consensus of `problem` when the thresholds are chosen from the data (it moves
/// only those); no evidence with a given threshold or with rejection off.
fn consensus(problem: &Problem, options: &TwoViewOptions) -> Coherence {
    if options.reject_outliers && options.outlier_threshold_px.is_none() {
        Coherence::new(problem)
    } else {
        Coherence::neutral(problem.len())
    }
}

/// Which sampling starts a fit refines (see [`sampling_starts`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Choices {
    /// The facility-location choice alone (how the candidates of an estimated n are compared: their
    /// unique support is measured on it).
    Single,
    /// All three choices for two motions or more (the fit that is returned).
    Diverse,
}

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
        for fs in sampling_starts(problem, search, n, tau, choices, options) {
            starts.push((Start::Sampling, fs));
        }
    }
    let (mut fits, mut handicaps) = (Vec::new(), Vec::new());
    let mut first_error = None;
    for (start, (handicap, fs)) in starts {
        options.deadline.check()?;
        match fs.and_then(|fs| refine_start(problem, graph, fs, start, search, options)) {
            Ok(f) => {
                fits.push(f);
                handicaps.push(handicap);
            }
            Err(SolveError::DeadlineExceeded(d)) => return Err(d.into()),
            Err(e) => first_error = first_error.or(Some(e)),
        }
    }
    // Each start is answered with its final labels (`final_labels`) and judged by them, computed
    // once per distinct set of motions (several starts often refine to the same F's).
    let mut answers: Vec<Fit> = Vec::with_capacity(fits.len());
    let mut energies: Vec<f64> = Vec::with_capacity(fits.len());
    for fit in fits {
        let same = answers
            .iter()
            .position(|a| a.fundamentals == fit.fundamentals);
        let (answer, e) = match same {
            Some(k) => (
                // The same labels; its own start and refinement record.
                Fit {
                    start: fit.start,
                    refinement: fit.refinement,
                    ..answers[k].clone()
                },
                energies[k],
            ),
            None => {
                let mut answer = fit;
                final_labels(problem, graph, &mut answer, search, options);
                let e = energy(problem, graph, &answer, search, options.smoothing);
                (answer, e)
            }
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

/// Twice the negative log-likelihood of a fit, each motion at its own noise level, plus the spatial
/// prior (in the units of [`Labelling::energy`]): an inlier of motion i costs min(d^2 / sigma_i^2,
/// CAP) + 2 ln sigma_i, a wrong match 2 ln(sqrt(2 / pi) / p) (the half-normal's and the background's
/// densities at distance 0, p per px), and each disagreeing neighbour pair `beta`. sigma_i is the
/// robust noise level of motion i's inliers, corrected for the 7 degrees of freedom their F took
/// from them (the factor sqrt(m / (m - 7)) for m inliers); the points of a motion with at most 7
/// inliers, which any F through a sample explains, cost as wrong matches.
fn energy(problem: &Problem, graph: &Neighbourhood, f: &Fit, search: &Search, beta: f64) -> f64 {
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
            .map(|d| (d * d / s2).min(smooth::CAP) + log)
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

/// A wrong match's term in [`energy`]: 2 ln(sqrt(2 / pi) / p), p the background's density per px.
fn wrong_match_cost(background: &Background) -> f64 {
    smooth::half_normal_log_ratio(background.density_per_px())
}

/// The noise level (px) of a motion in [`energy`], from its inliers' distances: their robust sigma
/// corrected for the 7 degrees of freedom the motion's F took from them (sqrt(m / (m - 7)) for m
/// inliers). None with at most 7 inliers, which any F through a sample explains.
fn motion_sigma(inliers_px: &[f64]) -> Option<f64> {
    let m = inliers_px.len();
    (m > contrario::SAMPLE)
        .then(|| noise_sigma(inliers_px) * (m as f64 / (m - contrario::SAMPLE) as f64).sqrt())
}

/// The threshold (px) of the robust steps: the given one; with rejection on, the search's scale;
/// none with rejection off.
fn threshold(options: &TwoViewOptions, scale_px: Option<f64>) -> Option<f64> {
    options
        .outlier_threshold_px
        .or(scale_px.filter(|_| options.reject_outliers))
}

/// The sampling starts: n motions chosen from the pool ([`sampling::pool`]) in one or four ways
/// (`choices`; distinct choices only, the labelling energy decides among them after refinement),
/// each polished by robust Sampson reassignment and per-group 8-point. The choices: the n that
/// minimise the Sampson cost truncated at the inlier scale (or a noise-level estimate when nothing
/// meaningful was found); the most meaningful hypothesis in turn on the points not yet explained
/// ([`sampling::select_sequential`]); the first choice among hypotheses distinct in consensus space
/// ([`sampling::select_distinct`]); the n that minimise the energy's likelihood terms, each
/// meaningful hypothesis at the noise level of its a-contrario inliers ([`sampling::select_likely`]).
/// The truncated cost alone is fooled by near-duplicates of a large motion, which split its noise
/// between them, where a small motion among many wrong matches gains less (measured on Hopkins155
/// with half the matches re-paired: the choices are about as good alone, but fail on different
/// pairs; dropping any one of the four costs 0.1-1.0 points there or on the clean pairs). The last
/// two pay [`model_cost`]: each drops hypotheses (the last, those not meaningful, and it may take a
/// tight part of a motion for the whole), so each replaces the others' fit only when it gains more
/// than one more F's worth (Hopkins155 two-view 6.41 -> 6.00 % with the handicap on the last,
/// BENCHMARKS.md).
fn sampling_starts(
    problem: &Problem,
    search: &Search,
    n: usize,
    tau: Option<f64>,
    choices: Choices,
    options: &TwoViewOptions,
) -> Vec<Handicapped> {
    let pool = sampling::pool(&search.found, &search.unmet, &search.local);
    let dist = problem.squared_sampson(&pool, search.subset.iter().copied());
    let cap = search
        .scale_px(n)
        .or(tau)
        .unwrap_or_else(|| sampling::truncation_px(&dist));
    let mut chosen = vec![(0.0, sampling::select(&dist, n, cap))];
    // With one motion there is no second slot for a near-duplicate to take: one choice.
    if choices == Choices::Diverse && n > 1 {
        let sequential =
            sampling::select_sequential(problem, &search.background, &pool, &search.subset, n);
        chosen.push((0.0, sequential));
        chosen.push((
            model_cost(problem.len()),
            sampling::select_distinct(&dist, n, cap),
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
            sampling::select_likely(&dist, &sigmas, wrong_match_cost(&search.background), n),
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
/// distinct hypotheses ([`sampling::select_distinct`]) pays it, as the choice by likelihood does
/// ([`sampling_starts`]): that choice drops hypotheses, and a true motion whose consensus overlaps
/// another's (a short baseline, where every F explains most points) is dropped too, so its fit
/// replaces the others only when it gains more than one more F's worth. Measured without it: the multi-frame `pairwise` method lost 6.25 % of a synthetic 3-motion
/// scene (5.00 before), from frame pairs one frame apart, labelled worse at a lower energy.
fn model_cost(points: usize) -> f64 {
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
    let labels = segment::nearest(problem, &fundamentals).labels;
    Ok(segment::reassign(
        problem,
        segment::Assignment {
            labels,
            fundamentals,
        },
        tau,
        options,
    )?
    .fundamentals)
}

/// Refine a start (when asked): the multibody refinement (truncated Cauchy loss at the threshold),
/// then relabelling (with the outlier label when rejecting) and per-motion refits.
fn refine_start(
    problem: &Problem,
    graph: &Neighbourhood,
    start: Vec<Matrix3<f64>>,
    kind: Start,
    search: &Search,
    options: &TwoViewOptions,
) -> Result<Fit, SolveError> {
    let tau = threshold(
        options,
        search
            .scale_px(start.len())
            .or_else(|| start_scale(search, problem, &start)),
    );
    let model = MultibodyCost::new(problem, tau);
    let settings = RefineOptions {
        outlier_threshold_px: tau,
        ..RefineOptions::default()
    };
    let (fundamentals, labelled, refinement) = if options.refine {
        let r = refine(problem, &start, &settings, &options.deadline)?;
        let (fs, labelled) =
            relabel_and_refit(problem, graph, r.fundamentals.clone(), search, options)?;
        (fs, labelled, Some(r))
    } else {
        let beta = smoothing(options);
        let labelled = label(problem, graph, &start, search, beta, Tails::Light, options);
        (start, labelled, None)
    };
    let mut fit = labelled_fit(problem, fundamentals, labelled, refinement, kind);
    if let Some(r) = fit.refinement.as_mut() {
        let own = &fit.residuals_px;
        r.labelled_cost_px2 =
            own.iter().map(|d| model.loss(d * d)).sum::<f64>() / own.len().max(1) as f64;
    }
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

/// The fit of motions `fundamentals` labelled `labelled`: each point's distance to its own motion,
/// and the noise level of the inliers' distances.
fn labelled_fit(
    problem: &Problem,
    fundamentals: Vec<Matrix3<f64>>,
    labelled: Labelled,
    refinement: Option<Refinement>,
    start: Start,
) -> Fit {
    let residuals_px = own_distances(problem, &fundamentals, &labelled.labels);
    let inliers: Vec<f64> = residuals_px
        .iter()
        .zip(&labelled.outliers)
        .filter(|(_, o)| !**o)
        .map(|(d, _)| *d)
        .collect();
    Fit {
        fundamentals,
        labels: labelled.labels,
        outliers: labelled.outliers,
        refinement,
        residuals_px,
        sigma_px: noise_sigma(&inliers),
        thresholds: labelled.thresholds,
        start,
    }
}

/// Which inlier models the thresholds may use ([`inliers::fit`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tails {
    /// Half-normal inliers only: the robust steps of the search and the refinement, which a broad
    /// inlier term would let wrong matches and neighbouring motions bend.
    Light,
    /// Half-normal or spread inliers, whichever is more likely: the final outlier decision.
    Heavy,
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

/// A labelling of the points by fixed motions.
struct Labelled {
    /// Motion of each point (for an outlier: its nearest motion).
    labels: Vec<usize>,
    /// Points with the outlier label.
    outliers: Vec<bool>,
    /// The motions' inlier thresholds (None with rejection off).
    thresholds: Option<Thresholds>,
}

/// Label the points by `fs`: each motion's inlier thresholds from the points nearest to it, each
/// point judged at its own support level ([`Thresholds`]); points beyond every threshold may be
/// outliers; the spatial prior (weight `beta`) decides among the labels, never against a point that
/// fits one motion alone.
fn label(
    problem: &Problem,
    graph: &Neighbourhood,
    fs: &[Matrix3<f64>],
    search: &Search,
    beta: f64,
    tails: Tails,
    options: &TwoViewOptions,
) -> Labelled {
    let d2 = problem.squared_sampson(fs, 0..problem.len());
    let segment::Nearest {
        labels: nearest,
        distances_px: distance,
    } = segment::nearest_of(&d2);
    let thresholds = thresholds(search, fs.len(), &nearest, &distance, tails, options);
    // [motion][point] squared thresholds: each point's at its support level.
    let limits: Option<Vec<Vec<f64>>> = thresholds
        .as_ref()
        .map(|t| t.squared_limits(&search.coherence));
    let eligible: Option<Vec<bool>> = limits.as_ref().map(|t| {
        (0..problem.len())
            .map(|j| (0..fs.len()).all(|i| !(d2[i][j] <= t[i][j])))
            .collect()
    });
    let inlier_distances: Vec<f64> = distance
        .iter()
        .enumerate()
        .filter(|(j, _)| !eligible.as_ref().is_some_and(|e| e[*j]))
        .map(|(_, d)| *d)
        .collect();
    let sigma = noise_sigma(&inlier_distances);
    let labels = Labelling {
        d2: &d2,
        sigma,
        beta,
        graph,
        eligible: eligible.as_deref(),
        outlier_cost: smooth::outlier_cost(sigma, search.background.density_per_px()),
        limits: limits.as_deref(),
    }
    .solve();
    let outliers: Vec<bool> = labels.iter().map(|&l| l == fs.len()).collect();
    let labels = labels
        .iter()
        .zip(&nearest)
        .map(|(&l, &near)| if l == fs.len() { near } else { l })
        .collect();
    Labelled {
        labels,
        outliers,
        thresholds,
    }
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

/// The motions' inlier thresholds (px): each motion's for a point of each support level of the
/// neighbourhood consensus ([`super::coherence`]), and at odds 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Thresholds {
    /// Each motion's for a point whose neighbourhood tells nothing (odds 1): the one reported, and
    /// the truncation of the per-motion refits. A point whose neighbours agree with it may be an
    /// inlier beyond it, an isolated one an outlier within it.
    pub reference: Vec<f64>,
    /// [motion][s]: each motion's for a point of support level s (0..=K).
    by_level: Vec<Vec<f64>>,
}

impl Thresholds {
    /// The same threshold for every motion and point (a given one).
    pub fn uniform(t: f64, motions: usize) -> Self {
        Self {
            reference: vec![t; motions],
            by_level: vec![vec![t; coherence::NEIGHBOURS + 1]; motions],
        }
    }

    /// [motion][point] the squared threshold (px^2) of each point at its support level: whether
    /// point j is within motion i is d2[i][j] <= this[i][j], wherever that is asked.
    pub fn squared_limits(&self, coherence: &Coherence) -> Vec<Vec<f64>> {
        self.by_level
            .iter()
            .map(|levels| {
                coherence
                    .supports()
                    .iter()
                    .map(|&s| levels[s].powi(2))
                    .collect()
            })
            .collect()
    }
}

/// Each motion's inlier threshold (px): the given threshold for all; with rejection on, the Bayes
/// threshold of the inlier-outlier mixture of the distances of the points nearest to it (see
/// [`inliers`]), started from the scale those distances choose a contrario, with each point's
/// odds from its neighbourhood consensus ([`super::coherence`]): where the motion's outliers are
/// wrong matches, a point whose neighbours agree with it gets a wider threshold and an isolated one
/// a narrower (Hopkins155 with half the matches re-paired 14.54 -> 9.98 %, adelaide_static 2.51 ->
/// 1.82 %, BENCHMARKS.md); a motion nearest to too few points for that gets the largest
/// thresholds of the others (or the search's scale). None with rejection off. The final thresholds
/// (`Tails::Heavy`) are at most the background's largest scale ([`Background::max_scale_px`], 1 %
/// of the image diagonal): beyond it the uniform density no longer describes wrong matches (they
/// cluster), and a wider Bayes threshold is a motion that found nothing absorbing them (Hopkins155
/// with half the matches re-paired: thresholds of 20-90 px, 18.18 % misclassified, 17.59 with the
/// cap, BENCHMARKS.md).
fn thresholds(
    search: &Search,
    motions: usize,
    nearest: &[usize],
    distance_px: &[f64],
    tails: Tails,
    options: &TwoViewOptions,
) -> Option<Thresholds> {
    if let Some(t) = options.outlier_threshold_px {
        return Some(Thresholds::uniform(t, motions));
    }
    if !options.reject_outliers {
        return None;
    }
    let (density, cap) = match tails {
        Tails::Light => (search.background.density_per_px(), None),
        Tails::Heavy => (
            wrong_match_density(distance_px, &search.background),
            Some(search.background.max_scale_px()),
        ),
    };
    let capped = |t: f64| cap.map_or(t, |c| t.min(c));
    let own: Vec<Option<(f64, Vec<f64>)>> = (0..motions)
        .map(|i| {
            // (A NaN distance says nothing, and would move in the sort below.)
            let mut mine: Vec<(f64, usize)> = (0..nearest.len())
                .filter(|&j| nearest[j] == i && !distance_px[j].is_nan())
                .map(|j| (distance_px[j], j))
                .collect();
            mine.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut r: Vec<f64> = mine.iter().map(|m| m.0).collect();
            let odds: Vec<f64> = mine.iter().map(|m| search.coherence.odds(m.1)).collect();
            let s = search.background.significance(&mut r);
            if s.inliers == 0 {
                return None;
            }
            // `r` is sorted: the first s.inliers are within the scale.
            let sigma0 = noise_sigma(&r[..s.inliers]);
            let w0 = s.inliers as f64 / r.len() as f64;
            let spread = (tails == Tails::Heavy).then(|| cap.unwrap_or(f64::INFINITY));
            let m = inliers::fit(&r, Some(&odds), density, sigma0, w0, spread);
            let by_level = search
                .coherence
                .odds_by_level()
                .iter()
                .map(|&odds| capped(m.threshold_px_at(odds)))
                .collect();
            Some((capped(m.threshold_px), by_level))
        })
        .collect();
    let widest = |level: Option<usize>| {
        own.iter()
            .flatten()
            .map(|(t, by)| level.map_or(*t, |s| by[s]))
            .reduce(f64::max)
    };
    let fallback = widest(None).or(search.scale_px(motions))?;
    let fallback_by_level: Vec<f64> = (0..=coherence::NEIGHBOURS)
        .map(|s| widest(Some(s)).unwrap_or(fallback))
        .collect();
    Some(Thresholds {
        reference: own
            .iter()
            .map(|o| o.as_ref().map_or(fallback, |o| o.0))
            .collect(),
        by_level: own
            .into_iter()
            .map(|o| o.map_or_else(|| fallback_by_level.clone(), |o| o.1))
            .collect(),
    })
}

/// The density (per px) of wrong matches near the motions' varieties for the final thresholds: the
/// background's uniform density, or the one the data show when it is lower. Of the m points whose
/// nearest motion is farther than the background's largest scale S (none explains them), k are
/// within 2 S, a density of (k + 1) / (m S). Real wrong matches often lie far from every epipolar
/// line (adelaide_static: most beyond 20 px), and at the uniform density the Bayes threshold then
/// falls inside the correct matches' tail (3.11 % against 2.82 % misclassified, BENCHMARKS.md). It is
/// never raised above the uniform density: with few far points (clean data) that estimate is noise.
fn wrong_match_density(distance_px: &[f64], background: &Background) -> f64 {
    let uniform = background.density_per_px();
    let s = background.max_scale_px();
    let far = distance_px.iter().filter(|&&d| d > s).count();
    if far == 0 {
        return uniform;
    }
    let near = distance_px
        .iter()
        .filter(|&&d| d > s && d <= 2.0 * s)
        .count();
    uniform.min((near as f64 + 1.0) / (far as f64 * s))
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

/// Each point's Sampson distance (px) to the F of its label.
pub fn own_distances(
    problem: &Problem,
    fundamentals: &[Matrix3<f64>],
    labels: &[usize],
) -> Vec<f64> {
    (0..problem.len())
        .map(|j| problem.sampson(&fundamentals[labels[j]], j))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Scene, SceneSpec};

    #[test]
    fn wrong_matches_far_from_every_motion_lower_the_density_and_crowded_ones_do_not_raise_it() {
        let s = Scene::generate(&SceneSpec::default());
        let bg = Background::new(&Problem::of_scene(&s), 10);
        let (uniform, scale) = (bg.density_per_px(), bg.max_scale_px());
        // Nothing beyond the largest scale: the uniform density.
        assert_eq!(wrong_match_density(&[0.1, 0.2], &bg), uniform);
        // 50 far points, none within twice the scale: 1 / (50 S).
        let mut far = vec![0.1; 20];
        far.extend((0..50).map(|k| 10.0 * scale + k as f64));
        let low = wrong_match_density(&far, &bg);
        assert!((low - 1.0 / (50.0 * scale)).abs() <= 1e-12 * low, "{low}");
        assert!(low < uniform);
        // Every far point just beyond the scale: the estimate exceeds the uniform one, which is kept.
        let crowded = vec![1.5 * scale; 50];
        assert_eq!(wrong_match_density(&crowded, &bg), uniform);
    }
}
