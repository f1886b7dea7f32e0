//! Large problems: the motions are found on a seeded sample of the matches, and every match is
//! labelled once at the end, as USAC and MAGSAC score on a sample when N is large. Above
//! [`SAMPLED_ABOVE`] matches, stages 2-7 (the search, the closed form, the choice of n, the starts,
//! their refinement and the choice between them) run on [`SAMPLE_POINTS`] of them. The motions
//! they find are then relabelled and refitted per motion on all the matches, as a refined start is,
//! and given their final labels.
//!
//! The search already scores its hypotheses on a subset of that size. What the sample saves is the
//! multibody refinement of every start over every match, and the labels of each start. Their passes
//! grow with N.
//!
//! Measured (BENCHMARKS.md, "Two-view speed"): synthetic pairs of 10 000 and 30 000 matches (40 %
//! re-paired) are 5x and 4x faster and mislabel fewer points. A rendered pair of planar boxes gains at
//! 9 800 matches and loses at 2 941: where the sample is a third of the matches, a planar body's
//! ambiguous F is chosen on too few of them. So only problems of more than four samples are sampled.

use crate::solve_error::SolveError;
use crate::two_view::calibrated;
use crate::two_view::choice::{self, Found};
use crate::two_view::hypotheses::local::SCORE_POINTS;
use crate::two_view::hypotheses::search::Search;
use crate::two_view::input::TwoViewOptions;
use crate::two_view::labelling::smooth::Neighbourhood;
use crate::two_view::problem::Problem;
use crate::two_view::solution::{finish, TwoViewSolution};
use rand::seq::index::sample;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Matches the motions are found on when there are more than [`SAMPLED_ABOVE`]: as many as the
/// search scores its hypotheses on.
pub const SAMPLE_POINTS: usize = SCORE_POINTS;

/// Matches above which the motions are found on a sample of [`SAMPLE_POINTS`]: four samples.
pub const SAMPLED_ABOVE: usize = 4 * SAMPLE_POINTS;

/// Seed offset of the sample's stream.
const STREAM: u64 = 0x5341_4D50;

/// The matches the motions are found on: a seeded sample of [`SAMPLE_POINTS`], in index order;
/// None when the problem has at most [`SAMPLED_ABOVE`].
pub fn sample_of(problem: &Problem, options: &TwoViewOptions) -> Option<Vec<usize>> {
    if problem.len() <= SAMPLED_ABOVE {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed ^ STREAM);
    let mut idx = sample(&mut rng, problem.len(), SAMPLE_POINTS).into_vec();
    idx.sort_unstable();
    Some(idx)
}

/// The options the sample is solved with: `options` without intrinsics, since the essential
/// matrices are refined once, on every match ([`label_all`]).
pub fn on_sample(options: &TwoViewOptions) -> TwoViewOptions {
    TwoViewOptions {
        intrinsics: None,
        ..options.clone()
    }
}

/// The solution on every match of `problem` from `found`, the solution on a sample of them. Its
/// motions are relabelled and refitted per motion on all matches and given their final labels
/// ([`choice::answer_found`]), and the essential matrices are refined when intrinsics are given.
/// How n was chosen and what the refinement did are the sample's.
pub fn label_all(
    problem: &Problem,
    found: TwoViewSolution,
    options: &TwoViewOptions,
) -> Result<TwoViewSolution, SolveError> {
    options.deadline.check()?;
    let graph = Neighbourhood::of_solve(problem, options);
    let search = Search::none(problem, options);
    let motions = Found {
        fundamentals: found.fundamentals,
        refinement: found.refinement,
        kind: found.start,
    };
    let mut fit = choice::answer_found(problem, &graph, motions, &search, options)?;
    let essentials = calibrated::essentials(problem, &mut fit, options)?;
    Ok(finish(
        problem,
        None,
        fit,
        essentials,
        found.model_selection,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Scene, SceneSpec};
    use crate::two_view::TwoViewInput;

    fn problem(points: usize) -> Problem {
        let s = Scene::generate(&SceneSpec {
            motions: 1,
            points_per_motion: points,
            noise_px: 0.5,
            seed: 1,
            ..SceneSpec::default()
        });
        Problem::new(&TwoViewInput { x1: s.x1, x2: s.x2 }).unwrap()
    }

    #[test]
    fn only_problems_of_more_than_four_samples_are_sampled_and_the_sample_is_seeded() {
        let options = TwoViewOptions::default();
        assert_eq!(sample_of(&problem(SAMPLED_ABOVE), &options), None);
        let large = problem(SAMPLED_ABOVE + 1);
        let idx = sample_of(&large, &options).unwrap();
        assert_eq!(idx.len(), SAMPLE_POINTS);
        assert!(idx.windows(2).all(|w| w[0] < w[1]));
        assert!(idx.iter().all(|&j| j < large.len()));
        assert_eq!(sample_of(&large, &options), Some(idx.clone()));
        let other = TwoViewOptions {
            seed: 7,
            ..TwoViewOptions::default()
        };
        assert_ne!(sample_of(&large, &other), Some(idx));
    }
}
