//! A solve warm-started from labels: the motions of points labelled elsewhere (the same tracks in a
//! neighbouring frame pair, [`crate::multi_frame::pairwise`]) fitted on this problem, then relabelled,
//! refitted per motion and given their final labels as a refined start is, without the search, the
//! closed form or the multibody refinement of several starts.

use crate::geometry::estimator::{EightPoint, Estimator};
use crate::solve_error::SolveError;
use crate::two_view::choice::{self, Found};
use crate::two_view::fit::{Fit, Start};
use crate::two_view::hypotheses::search::Search;
use crate::two_view::input::{TwoViewInput, TwoViewOptions};
use crate::two_view::labelling::smooth::Neighbourhood;
use crate::two_view::problem::Problem;
use crate::two_view::solution::{self, ModelSelection, TwoViewSolution};
use nalgebra::Matrix3;

/// Fewest labelled points a motion needs for its first F (the 8-point algorithm's sample).
const MIN_LABELLED: usize = EightPoint::SAMPLE_SIZE;

/// The solution of `input` with n motions warm-started from each labelling of `starts` (`labels[j]`
/// the motion of point j, None: not labelled): each motion's first F the 8-point fit of the points
/// labelled with it, then relabelled, refitted per motion and given the final labels
/// ([`choice::answer_found`]); of the answers without a weak motion
/// ([`solution::weak_motions_among`]), the one of lowest [`choice::energy`] (the first on a tie).
/// A start is skipped where a motion has fewer than [`MIN_LABELLED`] labelled points or a
/// degenerate first F. None when no start gives such an answer: then the caller solves from scratch.
pub fn solve_from_labels(
    input: &TwoViewInput,
    starts: &[Vec<Option<usize>>],
    n: usize,
    options: &TwoViewOptions,
) -> Result<Option<TwoViewSolution>, SolveError> {
    let problem = Problem::new(input)?;
    let graph = Neighbourhood::of_solve(&problem, options);
    let search = Search::none(&problem, options);
    let mut best: Option<(Fit, f64)> = None;
    for labels in starts {
        options.deadline.check()?;
        let Some(fundamentals) = first_fundamentals(&problem, labels, n) else {
            continue;
        };
        let found = Found {
            fundamentals,
            refinement: None,
            // Reported nowhere: the frame pairs' solutions give their labels only.
            kind: Start::Sampling,
        };
        let fit = choice::answer_found(&problem, &graph, found, &search, options)?;
        if !solution::weak_motions_among(&fit.labels, &fit.outliers, n).is_empty() {
            continue;
        }
        let e = choice::energy(&problem, &graph, &fit, &search, options.smoothing);
        if best.as_ref().is_none_or(|(_, b)| e < *b) {
            best = Some((fit, e));
        }
    }
    Ok(best.map(|(fit, _)| solution::finish(&problem, None, fit, None, ModelSelection::given())))
}

/// Each motion's 8-point F of the points `labels` gives it; None when a motion has fewer than
/// [`MIN_LABELLED`] or its fit is degenerate.
fn first_fundamentals(
    problem: &Problem,
    labels: &[Option<usize>],
    n: usize,
) -> Option<Vec<Matrix3<f64>>> {
    (0..n)
        .map(|motion| {
            let idx: Vec<usize> = (0..problem.len())
                .filter(|&j| labels.get(j).copied().flatten() == Some(motion))
                .collect();
            if idx.len() < MIN_LABELLED {
                return None;
            }
            let group = problem.pixels_of(&idx);
            EightPoint.estimate(&group.x1, &group.x2).into_iter().next()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Scene, SceneSpec};

    fn scene(noise_px: f64, seed: u64) -> Scene {
        Scene::generate(&SceneSpec {
            motions: 2,
            points_per_motion: 80,
            noise_px,
            seed,
            ..SceneSpec::default()
        })
    }

    fn options() -> TwoViewOptions {
        TwoViewOptions {
            motions: Some(2),
            reject_outliers: true,
            ..TwoViewOptions::default()
        }
    }

    /// Labels of `truth` with every `wrong_every`-th point given the other motion and every
    /// `unknown_every`-th left unlabelled: what a neighbouring pair's answer gives.
    fn start_labels(
        truth: &[usize],
        wrong_every: usize,
        unknown_every: usize,
    ) -> Vec<Option<usize>> {
        truth
            .iter()
            .enumerate()
            .map(|(j, &l)| match j {
                j if j % unknown_every == 0 => None,
                j if j % wrong_every == 0 => Some(1 - l),
                _ => Some(l),
            })
            .collect()
    }

    fn wrong_fraction(solution: &TwoViewSolution, truth: &[usize]) -> f64 {
        let predicted: Vec<i64> = solution
            .labels
            .iter()
            .zip(&solution.outliers)
            .map(|(&l, &o)| if o { -1 } else { l as i64 })
            .collect();
        crate::eval::metrics::misclassification(&predicted, truth)
    }

    /// The error of the warm-started answer on a scene of `noise_px` from `starts` made of its true
    /// labels.
    fn warm_error(
        noise_px: f64,
        seed: u64,
        starts: impl Fn(&[usize]) -> Vec<Vec<Option<usize>>>,
    ) -> f64 {
        let s = scene(noise_px, seed);
        let input = TwoViewInput {
            x1: s.x1.clone(),
            x2: s.x2.clone(),
        };
        let solution = solve_from_labels(&input, &starts(&s.labels), 2, &options())
            .unwrap()
            .expect("an answer");
        wrong_fraction(&solution, &s.labels)
    }

    #[test]
    fn exact_scenes_are_labelled_exactly_from_labels_with_a_tenth_wrong() {
        for seed in 0..3 {
            let wrong = warm_error(0.0, seed, |t| vec![start_labels(t, 10, 7)]);
            assert_eq!(wrong, 0.0, "seed {seed}");
        }
    }

    /// Measured: no point wrong on seeds 0-2; one point of the 160 is allowed.
    #[test]
    fn noisy_scenes_are_labelled_within_one_point_from_labels_with_a_tenth_wrong() {
        for seed in 0..3 {
            let wrong = warm_error(0.5, seed, |t| vec![start_labels(t, 10, 7)]);
            assert!(wrong <= 1.0 / 160.0, "seed {seed}: {wrong}");
        }
    }

    /// Of a start with the motions swapped on every second point (each first F through both
    /// bodies; alone its answer is 1.9 / 47.5 / 0 % wrong on seeds 0-2) and a start with a tenth
    /// wrong, the lower energy's answer is returned, in either order.
    #[test]
    fn of_two_starts_the_answer_of_lower_energy_is_returned() {
        let mixed = |t: &[usize]| -> Vec<Option<usize>> {
            t.iter()
                .enumerate()
                .map(|(j, &l)| Some(if j % 2 == 0 { 1 - l } else { l }))
                .collect()
        };
        for seed in 0..3 {
            let first = warm_error(0.5, seed, |t| vec![mixed(t), start_labels(t, 10, 7)]);
            let second = warm_error(0.5, seed, |t| vec![start_labels(t, 10, 7), mixed(t)]);
            let alone = warm_error(0.5, seed, |t| vec![start_labels(t, 10, 7)]);
            assert_eq!((first, second), (alone, alone), "seed {seed}");
        }
    }

    #[test]
    fn a_motion_with_fewer_than_eight_labelled_points_gives_no_answer() {
        let s = scene(0.5, 0);
        let input = TwoViewInput {
            x1: s.x1.clone(),
            x2: s.x2.clone(),
        };
        let mut seen_of_1 = 0;
        let labels: Vec<Option<usize>> = s
            .labels
            .iter()
            .map(|&l| {
                seen_of_1 += usize::from(l == 1);
                (l == 0 || seen_of_1 < MIN_LABELLED).then_some(l)
            })
            .collect();
        assert_eq!(
            labels.iter().filter(|&&l| l == Some(1)).count(),
            MIN_LABELLED - 1
        );
        assert!(solve_from_labels(&input, &[labels], 2, &options())
            .unwrap()
            .is_none());
    }
}
