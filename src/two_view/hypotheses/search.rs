//! Stage 2 of the two-view pipeline, the robust search that every candidate n shares: the scoring
//! subset, its background model, each point's neighbourhood consensus, the local hypotheses and the
//! sequentially found motions.

use crate::geometry::estimator::{EightPoint, GramEightPoint, SevenPoint};
use crate::solve_error::SolveError;
use crate::two_view::coherence::Coherence;
use crate::two_view::contrario::Background;
use crate::two_view::hypotheses::local::{self, Scored};
use crate::two_view::hypotheses::peel::{self, Peeled, Sampler, Solvers};
use crate::two_view::input::TwoViewOptions;
use crate::two_view::neighbours::JointNeighbours;
use crate::two_view::problem::Problem;
use nalgebra::Matrix3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Seed offset so the sampling stream differs from the factorisation stream.
const SAMPLING_STREAM: u64 = 0x5A4D_504C;

/// Seed offset of the streams that search a found motion for a part of it ([`peel::PART_SAMPLES`]).
const PART_STREAM: u64 = 0x5041_5254;

/// The solvers of the search: 7-point minimal samples, refitted by the Gram 8-point (the local
/// samples' neighbourhoods are fitted by the 8-point, [`EightPoint`]).
const SOLVERS: Solvers<SevenPoint, GramEightPoint> = Solvers {
    minimal: SevenPoint,
    refit: GramEightPoint,
};

/// The robust search of a problem, shared by every candidate n: the scoring subset, its background
/// model, each point's neighbourhood consensus, the local hypotheses and the sequentially found
/// motions.
pub struct Search {
    /// The correspondences hypotheses are scored on ([`local::scoring_subset`]).
    pub subset: Vec<usize>,
    /// The background model of the problem (for a-contrario tests on all its correspondences).
    pub background: Background,
    /// Each point's neighbourhood consensus, which moves its inlier thresholds.
    pub coherence: Coherence,
    /// The polished local hypotheses, most meaningful first.
    pub local: Vec<Scored>,
    /// The motions found by the sequential a-contrario RANSAC, most meaningful first.
    pub found: Vec<Scored>,
    /// The best hypotheses of the searches after the last meaningful motion ([`Peeled`]).
    pub unmet: Vec<Scored>,
    /// With fewer motions found than searched for: the found motions with the widest split in two
    /// ([`peel::split_widest`]), one more sampling start.
    pub split: Option<Vec<Matrix3<f64>>>,
}

impl Search {
    /// Search for up to `motions` motions.
    pub fn run(
        problem: &Problem,
        motions: usize,
        options: &TwoViewOptions,
    ) -> Result<Self, SolveError> {
        let mut rng = ChaCha8Rng::seed_from_u64(options.seed ^ SAMPLING_STREAM);
        // The joint-space tree, for the local hypotheses and the guided samples.
        let neighbours = JointNeighbours::new(problem);
        let raw = local::hypotheses(
            problem,
            &neighbours,
            &EightPoint,
            options.max_hypotheses.max(motions),
            &mut rng,
        );
        let subset = local::scoring_subset(problem.len(), &mut rng);
        let background = Background::new(problem, problem.len());
        let local = local::polished(
            problem,
            &background,
            &SOLVERS.refit,
            &raw,
            &subset,
            &options.deadline,
        )?;
        let sampler = Sampler {
            problem,
            neighbours: &neighbours,
            background: &background,
            solvers: &SOLVERS,
            part_seed: options.seed ^ PART_STREAM,
        };
        let Peeled { found, unmet } = peel::peel(
            &sampler,
            &local,
            &subset,
            motions,
            &mut rng,
            &options.deadline,
        )?;
        // Only with n given: there must be n motions, so fewer found means a union; with n
        // estimated, fewer found may mean the candidate is too large.
        let split = if options.motions.is_some() && !found.is_empty() && found.len() < motions {
            peel::split_widest(&sampler, &subset, &found, &mut rng, &options.deadline)?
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
        let subset = local::scoring_subset(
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
