//! The two-view solve for bodies that only translate (`motion_model: translation`, n given): the
//! closed form of [`crate::two_view::closed_form::translation`] made robust by least-median-of-squares
//! sampling.
//!
//! Each sample is M_n - 1 correspondences (5, 9, 14 for n = 2, 3, 4), as few as fix the n epipoles;
//! its closed form is scored by the median over the correspondences (at most [`SCORED`] of them) of
//! the squared Sampson distance to the nearest of its n motions (no threshold to choose; it tolerates
//! up to half the matches wrong). The best sample's inliers (within [`INLIER_SIGMAS`] robust sigmas
//! of their nearest motion) are fitted again in closed form, and every correspondence is labelled
//! with its nearest motion, or -1 beyond the threshold (the given one, or the same number of sigmas)
//! when rejecting outliers.

use crate::geometry::veronese;
use crate::parallel;
use crate::solve_error::SolveError;
use crate::two_view::assign::{nearest, nearest_of, Nearest};
use crate::two_view::closed_form::translation::{translations, Translations};
use crate::two_view::fit::{Fit, Start};
use crate::two_view::input::TwoViewOptions;
use crate::two_view::labelling::thresholds::Thresholds;
use crate::two_view::noise::noise_sigma;
use crate::two_view::problem::Problem;
use rand::seq::index::sample;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Samples drawn per correspondence of a sample (1 000 for two motions, 1 800 for three): enough
/// that one sample of 40 % wrong matches is all inliers with about 99 % probability for two motions.
const SAMPLES_PER_POINT: usize = 200;

/// Samples per correspondence of a sample when the translational fit is only tried against a
/// general answer ([`trial`]): an eighth of [`SAMPLES_PER_POINT`]. On the translating scenes of
/// `benches/hard_scenes.sh` (and at 0.5 px) the answers the default model gives are then the same
/// within 0.7 points, at 0.3-0.5x the time; asked for alone (`motion_model: translation`) three
/// translating bodies at 0.5 px would go 2.31 -> 4.98 %.
const TRIAL_SAMPLES_PER_POINT: usize = 25;

/// Most correspondences a sample is scored on (a seeded subset of larger requests), as the general
/// solver's scoring subset.
const SCORED: usize = 1000;

/// A correspondence farther than this many robust sigmas from its nearest motion is an outlier.
pub const INLIER_SIGMAS: f64 = 3.0;

/// Samples drawn, fitted and compared at a time between checks of the deadline.
const DEADLINE_BLOCK: usize = 64;

/// Seed offset of the sampling stream.
const STREAM: u64 = 0x5452_4E53;

/// n translating motions fitted to `problem` (n = `options.motions`, which must be given).
pub fn fit(problem: &Problem, options: &TwoViewOptions) -> Result<Fit, SolveError> {
    fit_sampled(problem, options, SAMPLES_PER_POINT)
}

/// [`fit`] with the smaller budget of a fit tried against a general answer
/// ([`TRIAL_SAMPLES_PER_POINT`]; [`crate::two_view::translation_choice`]).
pub fn trial(problem: &Problem, options: &TwoViewOptions) -> Result<Fit, SolveError> {
    fit_sampled(problem, options, TRIAL_SAMPLES_PER_POINT)
}

/// [`fit`] with `samples_per_point` samples per correspondence of a sample.
fn fit_sampled(
    problem: &Problem,
    options: &TwoViewOptions,
    samples_per_point: usize,
) -> Result<Fit, SolveError> {
    let n = options.motions.ok_or_else(|| {
        SolveError::Degenerate("motion_model translation needs the number of motions".into())
    })?;
    let m = veronese::dimension(n) - 1;
    if problem.len() < m.max(2) {
        return Err(SolveError::TooFewPoints {
            motions: n,
            needed: m.max(2),
            got: problem.len(),
            path: "x1",
        });
    }
    let best = if options.reject_outliers {
        least_median(problem, n, m, samples_per_point, options)?
    } else {
        None
    };
    let final_fit = match &best {
        // The best sample's inliers, fitted again.
        Some((fit, median_d2)) => {
            let limit = options
                .outlier_threshold_px
                .unwrap_or(INLIER_SIGMAS * robust_sigma(*median_d2));
            let d = nearest(problem, &fit.fundamentals).distances_px;
            let inliers: Vec<usize> = (0..problem.len()).filter(|&j| d[j] <= limit).collect();
            let group = problem.pixels_of(&inliers);
            translations(&group.x1, &group.x2, n, options.seed).unwrap_or_else(|_| fit.clone())
        }
        None => translations(&problem.x1, &problem.x2, n, options.seed)
            .map_err(|e| SolveError::Degenerate(e.to_string()))?,
    };
    Ok(labelled(problem, final_fit, options))
}

/// The sample whose closed form has the least median squared distance, and that median; None when
/// no sample gives one.
fn least_median(
    problem: &Problem,
    n: usize,
    m: usize,
    samples_per_point: usize,
    options: &TwoViewOptions,
) -> Result<Option<(Translations, f64)>, SolveError> {
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed ^ STREAM);
    // Samples are scored on at most SCORED correspondences (all of them up to that many).
    let scored: Vec<usize> = if problem.len() > SCORED {
        let mut s = sample(&mut rng, problem.len(), SCORED).into_vec();
        s.sort_unstable();
        s
    } else {
        (0..problem.len()).collect()
    };
    let mut best: Option<(Translations, f64)> = None;
    let total = samples_per_point * m;
    // In blocks of DEADLINE_BLOCK samples: drawn in order from the one stream, fitted and scored on
    // the thread pool, and compared in draw order (the same best whatever the number of threads).
    for start in (0..total).step_by(DEADLINE_BLOCK) {
        options.deadline.check()?;
        let block: Vec<Vec<usize>> = (start..total.min(start + DEADLINE_BLOCK))
            .map(|_| sample(&mut rng, problem.len(), m).into_vec())
            .collect();
        let scored_samples = parallel::map(&block, |idx| {
            scored_sample(problem, idx, n, &scored, options.seed)
        });
        for (fit, median) in scored_samples.into_iter().flatten() {
            if best.as_ref().is_none_or(|(_, b)| median < *b) {
                best = Some((fit, median));
            }
        }
    }
    Ok(best)
}

/// The closed form of the correspondences `idx` and the upper median over `scored` of the squared
/// Sampson distance to its nearest motion; None when the closed form fails or the median is not
/// finite.
fn scored_sample(
    problem: &Problem,
    idx: &[usize],
    n: usize,
    scored: &[usize],
    seed: u64,
) -> Option<(Translations, f64)> {
    let drawn = problem.pixels_of(idx);
    let fit = translations(&drawn.x1, &drawn.x2, n, seed).ok()?;
    let d2 = problem.squared_sampson(&fit.fundamentals, scored.iter().copied());
    let mut nearest_d2: Vec<f64> = nearest_of(&d2).distances_px.iter().map(|d| d * d).collect();
    let median = crate::stats::upper_median(&mut nearest_d2)?;
    median.is_finite().then_some((fit, median))
}

/// The noise level (px) of a median squared Sampson distance of inliers and outliers together,
/// floored at 1e-9 px: sqrt(median / 0.455), the half-normal's.
fn robust_sigma(median_d2: f64) -> f64 {
    noise_sigma(&[median_d2.sqrt()])
}

/// The fit of `t`'s motions: every correspondence with its nearest motion (`t` may be the fit of
/// the inliers alone), an outlier beyond the threshold when rejecting (the given one, or
/// [`INLIER_SIGMAS`] times the noise level of the points within that many sigmas of all of them).
fn labelled(problem: &Problem, t: Translations, options: &TwoViewOptions) -> Fit {
    let n = t.fundamentals.len();
    let Nearest {
        labels,
        distances_px: residuals_px,
    } = nearest(problem, &t.fundamentals);
    let (outliers, thresholds, sigma_px) = if options.reject_outliers {
        let all = noise_sigma(&residuals_px);
        let limit = options.outlier_threshold_px.unwrap_or(INLIER_SIGMAS * all);
        let inliers: Vec<f64> = residuals_px
            .iter()
            .copied()
            .filter(|d| *d <= limit)
            .collect();
        let sigma = noise_sigma(&inliers);
        let limit = options
            .outlier_threshold_px
            .unwrap_or(INLIER_SIGMAS * sigma);
        let outliers: Vec<bool> = residuals_px.iter().map(|d| !(*d <= limit)).collect();
        (outliers, Some(Thresholds::uniform(limit, n)), sigma)
    } else {
        (vec![false; problem.len()], None, noise_sigma(&residuals_px))
    };
    Fit {
        fundamentals: t.fundamentals,
        labels,
        outliers,
        refinement: None,
        residuals_px,
        sigma_px,
        thresholds,
        start: Start::Translation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::{misclassification, truth_classes};
    use crate::synth::{Contaminated, OutlierKind, Scene, SceneSpec};
    use crate::two_view::{solve, MotionModel, TwoViewInput};

    fn spec(motions: usize, noise_px: f64, seed: u64) -> SceneSpec {
        SceneSpec {
            motions,
            points_per_motion: 100,
            noise_px,
            seed,
            translating: true,
            ..SceneSpec::default()
        }
    }

    fn options(motions: usize) -> TwoViewOptions {
        TwoViewOptions {
            motions: Some(motions),
            motion_model: MotionModel::Translation,
            ..TwoViewOptions::default()
        }
    }

    #[test]
    fn noise_free_translations_are_solved_exactly() {
        for n in [1, 2, 3] {
            for seed in 0..3 {
                let s = Scene::generate(&spec(n, 0.0, seed));
                let input = TwoViewInput {
                    x1: s.x1.clone(),
                    x2: s.x2.clone(),
                };
                let sol = solve(&input, &options(n)).unwrap();
                let truth: Vec<i64> = s.labels.iter().map(|&l| l as i64).collect();
                let e = misclassification(&sol.signed_labels(), &truth_classes(&truth));
                assert_eq!(e, 0.0, "n={n} seed={seed}");
                for (i, f) in sol.fundamentals.iter().enumerate() {
                    assert!(
                        (f + f.transpose()).norm() < 1e-12,
                        "n={n} seed={seed} motion {i}"
                    );
                }
            }
        }
    }

    /// Three translating bodies among 40 % wrong matches at 0.5 px, 5 seeds: the translational model
    /// against the general one on the same scenes. Measured 2026-12-24: 1.60 % mean against 14.33
    /// (per seed 1.00-2.00 against 0.60-29.54); the bound is 0.3 points above.
    #[test]
    fn three_translating_bodies_among_wrong_matches() {
        let (mut ours, mut general) = (0.0, 0.0);
        for seed in 0..5 {
            let data = Contaminated::generate(&spec(3, 0.5, seed), 0.4, OutlierKind::Repaired);
            let input = TwoViewInput {
                x1: data.x1.clone(),
                x2: data.x2.clone(),
            };
            let truth = truth_classes(&data.truth());
            let t = solve(&input, &options(3)).unwrap();
            let g = solve(
                &input,
                &TwoViewOptions {
                    motion_model: MotionModel::General,
                    ..options(3)
                },
            )
            .unwrap();
            let (et, eg) = (
                100.0 * misclassification(&t.signed_labels(), &truth),
                100.0 * misclassification(&g.signed_labels(), &truth),
            );
            eprintln!("seed {seed}: translation {et:.2} %, general {eg:.2} %");
            ours += et / 5.0;
            general += eg / 5.0;
        }
        eprintln!("mean: translation {ours:.2} %, general {general:.2} %");
        assert!(ours <= 1.60 + 0.3, "{ours:.2} %");
        assert!(ours < general);
    }

    #[test]
    fn the_number_of_motions_must_be_given() {
        let s = Scene::generate(&spec(2, 0.0, 1));
        let input = TwoViewInput {
            x1: s.x1.clone(),
            x2: s.x2.clone(),
        };
        let asked = TwoViewOptions {
            motions: None,
            ..options(2)
        };
        assert!(matches!(
            solve(&input, &asked),
            Err(SolveError::Degenerate(_))
        ));
    }
}
