//! After the choice between starts, with n given (stage 7's last step): the model of bodies that
//! only translate ([`crate::two_view::translating`]) when the data favour it.
//!
//! Where translating bodies interleave across the image, the general model's answer is often one F
//! for two of them beside a motion of a few points (BENCHMARKS.md, "Two-view hard scenes": 27-28 %
//! mislabelled at 1 px, 3.0-7.5 with the translational model). So when the general answer has a
//! weak motion ([`crate::two_view::solution::MIN_MOTION_POINTS`]), the translational fit is made
//! too, and it is answered when it explains the points better, counted as GRIC does (Torr 1998):
//! twice the negative log-likelihood of each answer's own labels at each motion's noise level, plus
//! ln(4 N) per parameter, 7 per general F and 2 per translation. No translational motion may be
//! noisier than the general answer's noisiest: where bodies rotate, a translation that takes in
//! wrong matches at a wide noise level can pay less for them than their wrong-match cost (a small
//! body beside two among half the matches wrong: 8.8 -> 19.9 % on one scene, with the full budget
//! of samples). The spatial prior is left out of the comparison: it charges the boundary between
//! interleaved bodies, which the merged answer does not have (docs/experiments.md, entry 7).
//!
//! Only for weak answers, and with an eighth of the samples of the translational model asked for
//! ([`translating::trial`]): the full fit costs 3-6x a general solve, and an answer that finds
//! every body has no gap for it to fill.

use crate::solve_error::SolveError;
use crate::two_view::choice::energy;
use crate::two_view::fit::Fit;
use crate::two_view::hypotheses::search::Search;
use crate::two_view::input::{MotionModel, TwoViewOptions};
use crate::two_view::labelling::smooth::Neighbourhood;
use crate::two_view::noise::motion_sigma;
use crate::two_view::problem::Problem;
use crate::two_view::solution::weak_motions_among;
use crate::two_view::translating;

/// Parameters of a general fundamental matrix.
const GENERAL_PARAMETERS: f64 = 7.0;

/// Parameters of a translation's F = [e]x (its epipole).
const TRANSLATION_PARAMETERS: f64 = 2.0;

/// `general` (the chosen fit of n given motions), or the translational fit of `problem` when
/// `general` has a weak motion and the translational fit has none, no motion noisier than the
/// noisiest of `general`, and the lower [`gric`]. Only without intrinsics (the translational model
/// has no calibrated form).
pub fn favoured(
    problem: &Problem,
    search: &Search,
    general: Fit,
    options: &TwoViewOptions,
) -> Result<Fit, SolveError> {
    if options.motions.is_none() || options.intrinsics.is_some() || !has_weak_motion(&general) {
        return Ok(general);
    }
    let asked = TwoViewOptions {
        motion_model: MotionModel::Translation,
        ..options.clone()
    };
    let translational = match translating::trial(problem, &asked) {
        Ok(t) => t,
        Err(SolveError::DeadlineExceeded(d)) => return Err(d.into()),
        Err(_) => return Ok(general),
    };
    let g = gric(problem, search, &general, GENERAL_PARAMETERS);
    let t = gric(problem, search, &translational, TRANSLATION_PARAMETERS);
    let noisiest = |f: &Fit| noise_levels(problem, f).into_iter().reduce(f64::max);
    let tighter = match (noisiest(&translational), noisiest(&general)) {
        (Some(t), Some(g)) => t <= g,
        _ => false,
    };
    Ok(if tighter && !has_weak_motion(&translational) && t < g {
        translational
    } else {
        general
    })
}

/// The noise level (px) of each motion of `fit` with more than 7 inliers of its own
/// ([`motion_sigma`]).
fn noise_levels(problem: &Problem, fit: &Fit) -> Vec<f64> {
    (0..fit.fundamentals.len())
        .filter_map(|i| {
            let own: Vec<f64> = (0..problem.len())
                .filter(|&j| fit.labels[j] == i && !fit.outliers[j])
                .map(|j| fit.residuals_px[j])
                .collect();
            motion_sigma(&own)
        })
        .collect()
}

/// Whether some motion of `fit` has fewer than [`crate::two_view::solution::MIN_MOTION_POINTS`]
/// inliers of its own.
fn has_weak_motion(fit: &Fit) -> bool {
    !weak_motions_among(&fit.labels, &fit.outliers, fit.fundamentals.len()).is_empty()
}

/// The data term of `fit`'s labelling energy without the spatial prior ([`energy`] with no
/// neighbours), plus ln(4 N) per parameter, `parameters` per motion.
fn gric(problem: &Problem, search: &Search, fit: &Fit, parameters: f64) -> f64 {
    let data = energy(
        problem,
        &Neighbourhood::none(problem.len()),
        fit,
        search,
        0.0,
    );
    let per_parameter = (4.0 * problem.len() as f64).ln();
    data + fit.fundamentals.len() as f64 * parameters * per_parameter
}

#[cfg(test)]
mod tests {
    use crate::synth::{Contaminated, OutlierKind, SceneSpec};
    use crate::two_view::{solve, MotionModel, Start, TwoViewInput, TwoViewOptions};

    fn solved(
        data: &Contaminated,
        motions: usize,
        model: MotionModel,
    ) -> crate::two_view::TwoViewSolution {
        let input = TwoViewInput {
            x1: data.x1.clone(),
            x2: data.x2.clone(),
        };
        let options = TwoViewOptions {
            motions: Some(motions),
            motion_model: model,
            ..TwoViewOptions::default()
        };
        solve(&input, &options).unwrap()
    }

    /// A small body beside two that rotate, among half the matches wrong (1 px, seed 1): the general
    /// answer loses the small body, and the translational fit, tried for that weak answer, must not
    /// replace it (with the full budget of the translational model and no noise bound it did, at
    /// noise levels of 4.0-7.7 px against the general answer's 1.9-3.6: 8.8 -> 19.9 % on this scene).
    #[test]
    fn rotating_bodies_keep_their_general_answer_when_one_is_lost() {
        let spec = SceneSpec {
            motions: 3,
            body_points: vec![150, 150, 30],
            noise_px: 1.0,
            seed: 1,
            ..SceneSpec::default()
        };
        let data = Contaminated::generate(&spec, 0.5, OutlierKind::Repaired);
        let general = solved(&data, 3, MotionModel::General);
        assert!(!general.weak_motions().is_empty());
        let auto = solved(&data, 3, MotionModel::Auto);
        assert_eq!(auto.start, Start::Sampling);
        assert_eq!(auto.labels, general.labels);
        assert_eq!(auto.fundamentals, general.fundamentals);
    }
}
