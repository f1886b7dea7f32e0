//! Stage 6 of the two-view pipeline, after the choice between starts: starts that regroup the chosen
//! fit's noisiest motion.
//!
//! Where bodies interleave, the chosen fit can hold one F for a body and part of another, at a noise
//! level several times a body's, beside a motion of that other body's remaining points and wrong
//! matches: the search never drew the second body's F, and no start had it (on such scenes a start of
//! the true F's has the lower energy by hundreds: docs/experiments.md, entry 4). So the noisiest
//! motion's most meaningful part at [`PART_SCALE`] of its scale or finer becomes a motion, and the
//! rest of its points join each other motion in turn, that group's most meaningful F the other
//! motion: n - 1 starts, refined and judged as every start is ([`super::choice::fit_motions`]).

use crate::geometry::estimator::SevenPoint;
use crate::two_view::contrario::Background;
use crate::two_view::fit::Fit;
use crate::two_view::hypotheses::local::Scored;
use crate::two_view::hypotheses::peel::{most_meaningful_of_samples, PART_SCALE};
use crate::two_view::hypotheses::search::Search;
use crate::two_view::noise::motion_sigma;
use crate::two_view::problem::Problem;
use nalgebra::Matrix3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The random stream of the regrouping samples (xor the solve's seed).
const STREAM: u64 = 0x5e9e_0a11;

/// A part is a motion of its own only with at least this many of the noisiest motion's inliers, and
/// as many left to it.
const MIN_PART: usize = 16;

/// The starts that regroup `fit` (n motions; empty for one motion, or when the noisiest motion has no
/// part): the other motions but one, the part, and the F of the rest of the noisiest motion with
/// the motion left out, for each motion left out in turn. The samples are drawn from and scored on
/// the search's scoring subset (every correspondence up to 1 000). Deterministic for `seed`.
pub fn starts(problem: &Problem, search: &Search, fit: &Fit, seed: u64) -> Vec<Vec<Matrix3<f64>>> {
    let n = fit.fundamentals.len();
    if n < 2 {
        return Vec::new();
    }
    let bg = &search.background;
    // Each motion's inliers and the wrong matches, among the scoring subset.
    let subset = search.subset.iter().copied();
    let inliers: Vec<Vec<usize>> = (0..n)
        .map(|m| {
            subset
                .clone()
                .filter(|&j| fit.labels[j] == m && !fit.outliers[j])
                .collect()
        })
        .collect();
    let wrong: Vec<usize> = subset.filter(|&j| fit.outliers[j]).collect();
    let Some(noisiest) = noisiest(fit, &inliers) else {
        return Vec::new();
    };
    let own = &inliers[noisiest];
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ STREAM);
    // The part: drawn from the motion's inliers, scored on them and the wrong matches, at half the
    // motion's own scale there or finer.
    let scored = union(own, &wrong);
    let mut r = problem.sampson_of(&fit.fundamentals[noisiest], &scored);
    let finer = PART_SCALE * bg.significance(&mut r).scale_px;
    let Some(part) = most_meaningful(problem, bg, own, &scored, finer, &mut rng) else {
        return Vec::new();
    };
    let rest: Vec<usize> = own
        .iter()
        .copied()
        .filter(|&j| problem.sampson(&part.f, j) > part.significance.scale_px)
        .collect();
    if own.len() - rest.len() < MIN_PART || rest.len() < MIN_PART {
        return Vec::new();
    }
    (0..n)
        .filter(|&other| other != noisiest)
        .filter_map(|other| {
            let pool = union(&rest, &inliers[other]);
            let scored = union(&pool, &wrong);
            let joined = most_meaningful(problem, bg, &pool, &scored, f64::INFINITY, &mut rng)?;
            let mut fs: Vec<Matrix3<f64>> = (0..n)
                .filter(|&k| k != noisiest && k != other)
                .map(|k| fit.fundamentals[k])
                .collect();
            fs.extend([part.f, joined.f]);
            Some(fs)
        })
        .collect()
}

/// The motion of largest noise level ([`motion_sigma`] of its `inliers`' distances; the first of
/// equals), None when no motion has one.
fn noisiest(fit: &Fit, inliers: &[Vec<usize>]) -> Option<usize> {
    inliers
        .iter()
        .enumerate()
        .filter_map(|(m, own)| {
            let d: Vec<f64> = own.iter().map(|&j| fit.residuals_px[j]).collect();
            motion_sigma(&d).map(|s| (m, s))
        })
        .fold(None, |best: Option<(usize, f64)>, (m, s)| match best {
            Some((_, b)) if b >= s => best,
            _ => Some((m, s)),
        })
        .map(|(m, _)| m)
}

/// The most meaningful F of the 7-point samples of `pool` scored on `scored` at `finer` px or finer
/// ([`most_meaningful_of_samples`], the search's parts of a union), when it is meaningful.
fn most_meaningful(
    problem: &Problem,
    bg: &Background,
    pool: &[usize],
    scored: &[usize],
    finer: f64,
    rng: &mut ChaCha8Rng,
) -> Option<Scored> {
    most_meaningful_of_samples(problem, bg, &SevenPoint, pool, scored, finer, rng)
        .filter(|s| s.significance.is_meaningful())
}

/// The sorted union of two sets of correspondences.
fn union(a: &[usize], b: &[usize]) -> Vec<usize> {
    let mut out: Vec<usize> = a.iter().chain(b).copied().collect();
    out.sort_unstable();
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::fundamental::eight_point;
    use crate::synth::{Layout, Scene, SceneSpec};
    use crate::two_view::fit::Start;
    use crate::two_view::input::TwoViewOptions;

    /// Three interleaved bodies, and a fit that merges body 1 with half of body 2 under one F (fitted
    /// to that union) beside a motion of body 2's other half: a start of the regrouping holds, for
    /// each of bodies 1 and 2, an F that explains it (exactly without noise; within 2 px for 95 % of
    /// its points at 0.5 px).
    #[test]
    fn the_noisiest_motion_is_split_and_its_rest_joins_the_body_it_belongs_to() {
        for (noise, tolerance, share) in [(0.0, 1e-6, 1.0), (0.5, 2.0, 0.95)] {
            let s = Scene::generate(&SceneSpec {
                motions: 3,
                points_per_motion: 100,
                noise_px: noise,
                seed: 2,
                layout: Layout::Interleaved,
                ..SceneSpec::default()
            });
            let problem = Problem::of_scene(&s);
            let of = |m: usize| -> Vec<usize> {
                (0..s.labels.len()).filter(|&j| s.labels[j] == m).collect()
            };
            let half: Vec<usize> = of(2)[..50].to_vec();
            // Motion 0: body 0; motion 1: body 1 and the first half of body 2; motion 2: the rest.
            let labels: Vec<usize> = (0..s.labels.len())
                .map(|j| match s.labels[j] {
                    0 => 0,
                    1 => 1,
                    _ if half.contains(&j) => 1,
                    _ => 2,
                })
                .collect();
            let fitted = |m: usize| {
                let g: Vec<usize> = (0..labels.len()).filter(|&j| labels[j] == m).collect();
                let x = problem.pixels_of(&g);
                eight_point(&x.x1, &x.x2).unwrap()
            };
            let fundamentals: Vec<Matrix3<f64>> = (0..3).map(fitted).collect();
            let residuals_px: Vec<f64> = (0..labels.len())
                .map(|j| problem.sampson(&fundamentals[labels[j]], j))
                .collect();
            let fit = Fit {
                fundamentals,
                labels,
                outliers: vec![false; s.labels.len()],
                refinement: None,
                residuals_px,
                sigma_px: noise.max(1e-3),
                thresholds: None,
                start: Start::Sampling,
            };
            let search = Search::none(&problem, &TwoViewOptions::default());
            let starts = starts(&problem, &search, &fit, 0);
            assert!(!starts.is_empty(), "noise {noise}: no start");
            let explains = |f: &Matrix3<f64>, body: usize| {
                let points = of(body);
                let within = points
                    .iter()
                    .filter(|&&j| problem.sampson(f, j) <= tolerance)
                    .count();
                within as f64 >= share * points.len() as f64
            };
            let found = starts.iter().any(|fs| {
                (1..=2).all(|body| fs.iter().any(|f| explains(f, body)))
                    && fs.iter().any(|f| explains(f, 0))
            });
            assert!(found, "noise {noise}: no start explains bodies 0, 1 and 2");
        }
    }
}
