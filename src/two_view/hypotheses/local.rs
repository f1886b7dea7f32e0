//! Stage 2 of the two-view pipeline, hypotheses from local samples: an 8-point fit to each sampled
//! point's joint-space (x1, x2) neighbourhood (points of one rigid body cluster in the images), and the
//! local optimisation that polishes every hypothesis (refits to its own a-contrario inliers, and in a
//! one-motion search first to non-minimal samples of its consensus, as LO-RANSAC does).

use crate::deadline::{Deadline, DeadlineExceeded};
use crate::geometry::estimator::{residuals_of, Estimator};
use crate::two_view::contrario::{Background, Significance, SAMPLE};
use crate::two_view::neighbours::JointNeighbours;
use crate::two_view::problem::Problem;
use nalgebra::{Matrix3, Vector2};
use rand::seq::index::sample;
use rand::Rng;
use rayon::prelude::*;

/// Points in each local sample (the 8-point minimum plus slack against noise).
pub const NEIGHBOURS: usize = 12;

/// Most correspondences a hypothesis is scored on: above this, a seeded subset of this size.
pub const SCORE_POINTS: usize = 1000;

/// Most rounds of local optimisation of a hypothesis.
const LO_ROUNDS: usize = 3;

/// Non-minimal samples of the inner local optimisation of a one-motion search ([`peel`] with one
/// motion asked): 8-point fits to LO_SAMPLE_SIZE points drawn from a new best hypothesis' consensus
/// (as LO-RANSAC does: Chum, Matas and Kittler 2003; Lebeda, Matas and Chum 2012). With most matches
/// wrong, no 7-point sample of inliers alone is drawn within the budget; a rough F from a sample
/// with a wrong match or two has a consensus that holds much of the motion and some wrong matches,
/// refits to all of it are pulled by the wrong matches (the plain local optimisation stalls at a
/// weakly meaningful F), fits to a part of it often miss them. Measured on one-motion pairs with 75 %
/// wrong matches (`benches/synth_pairs.sh`, 400 points): 10.74 -> 2.94 % on seeds 0-19, 8.38 -> 2.92
/// % on seeds 0-59 (motion missed on 13 of 60 -> 2); 10 samples: 6.15 / 4.45 %, 30: 2.36 % on 0-59.
/// Not with more motions: there the wider consensus also holds part of another body and the search
/// finds more F's spanning two (Hopkins155 two-view 7.30 -> 7.38 %, and 9.48 % when the local
/// hypotheses are optimised so too).
pub const LO_SAMPLES: usize = 20;

/// Points in each non-minimal sample of the inner local optimisation (twice the minimal sample).
pub const LO_SAMPLE_SIZE: usize = 2 * SAMPLE;

/// The inner local optimisation draws from the points within this many times the hypothesis'
/// a-contrario scale (as LO-RANSAC draws from the inliers at a wider threshold).
pub const LO_WIDEN: f64 = 2.0;

/// Samples between deadline checks.
pub(crate) const DEADLINE_SAMPLES: usize = 64;

/// A hypothesis with its significance on the correspondences it was scored on.
#[derive(Debug, Clone, Copy)]
pub struct Scored {
    /// Pixel F.
    pub f: Matrix3<f64>,
    /// Its a-contrario significance.
    pub significance: Significance,
}

/// Up to `count` pixel F hypotheses, each fitted to a seed point and its nearest neighbours in the
/// joint (x1, x2) image space (`search`, the problem's tree). Degenerate samples are skipped.
pub fn hypotheses<E: Estimator + Sync, R: Rng>(
    problem: &Problem,
    search: &JointNeighbours,
    fit: &E,
    count: usize,
    rng: &mut R,
) -> Vec<Matrix3<f64>> {
    let n = problem.len();
    if n < 8 {
        return Vec::new();
    }
    let k = NEIGHBOURS.min(n);
    let seeds: Vec<usize> = if count >= n {
        (0..n).collect()
    } else {
        sample(rng, n, count).into_vec()
    };
    // Each seed's fit alone, on the thread pool, collected in seed order.
    seeds
        .par_iter()
        .filter_map(|&seed| {
            let near = problem.pixels_of(&search.nearest(seed, k, true));
            fit.estimate(&near.x1, &near.x2).into_iter().next()
        })
        .collect()
}

/// The correspondences hypotheses are scored on: all, or a seeded subset of [`SCORE_POINTS`].
pub fn scoring_subset<R: Rng>(points: usize, rng: &mut R) -> Vec<usize> {
    if points <= SCORE_POINTS {
        return (0..points).collect();
    }
    let mut idx = sample(rng, points, SCORE_POINTS).into_vec();
    idx.sort_unstable();
    idx
}

/// Local optimisation: refit F (Gram 8-point) to its a-contrario inliers among `subset` while that
/// makes it more meaningful, at most LO_ROUNDS times.
pub fn polish<E: Estimator>(
    problem: &Problem,
    bg: &Background,
    refit: &E,
    f: Matrix3<f64>,
    subset: &[usize],
) -> Scored {
    let r = residuals_of(refit, &f, &problem.x1, &problem.x2, subset);
    let mut sorted = r.clone();
    let significance = bg.significance(&mut sorted);
    optimise_locally(problem, bg, refit, Scored { f, significance }, r, subset)
}

/// The local hypotheses polished on `subset`, most meaningful first.
pub fn polished<E: Estimator + Sync>(
    problem: &Problem,
    bg: &Background,
    refit: &E,
    local: &[Matrix3<f64>],
    subset: &[usize],
    deadline: &Deadline,
) -> Result<Vec<Scored>, DeadlineExceeded> {
    // Each hypothesis polished alone, on the thread pool, collected in the order of `local` (the
    // stable sort below then breaks ties as before).
    let mut scored = local
        .par_chunks(DEADLINE_SAMPLES)
        .map(|chunk| {
            deadline.check()?;
            Ok(chunk
                .iter()
                .map(|&f| polish(problem, bg, refit, f, subset))
                .collect::<Vec<_>>())
        })
        .collect::<Result<Vec<_>, DeadlineExceeded>>()?
        .concat();
    scored.sort_by(|a, b| {
        a.significance
            .log10_nfa
            .total_cmp(&b.significance.log10_nfa)
    });
    Ok(scored)
}

/// The inner local optimisation of a one-motion search: the most meaningful of `best` and of
/// LO_SAMPLES 8-point fits to LO_SAMPLE_SIZE points drawn from its correspondences within LO_WIDEN
/// times its scale, with that fit's residuals on `subset` (`r`: those of `best`). `best` as it is
/// when that consensus is too small to draw from.
pub fn optimise_by_samples<E: Estimator, R: Rng>(
    problem: &Problem,
    bg: &Background,
    refit: &E,
    mut best: Scored,
    mut r: Vec<f64>,
    subset: &[usize],
    rng: &mut R,
) -> (Scored, Vec<f64>) {
    let limit = LO_WIDEN * best.significance.scale_px;
    let consensus = within(subset, &r, limit);
    if consensus.len() <= LO_SAMPLE_SIZE {
        return (best, r);
    }
    let mut sorted = Vec::with_capacity(subset.len());
    for _ in 0..LO_SAMPLES {
        let pick = sample(rng, consensus.len(), LO_SAMPLE_SIZE);
        let (x1, x2): (Vec<Vector2<f64>>, Vec<Vector2<f64>>) = pick
            .iter()
            .map(|i| (problem.x1[consensus[i]], problem.x2[consensus[i]]))
            .unzip();
        let Some((g, r_g)) = refit_scored(problem, bg, refit, (&x1, &x2), subset, &mut sorted)
        else {
            continue;
        };
        if g.significance.log10_nfa < best.significance.log10_nfa {
            (best, r) = (g, r_g);
        }
    }
    (best, r)
}

/// The correspondences of `points` whose residual (`r`, in `points` order) is at most `limit`: a
/// hypothesis' consensus at a scale.
pub(crate) fn within(points: &[usize], r: &[f64], limit: f64) -> Vec<usize> {
    points
        .iter()
        .zip(r)
        .filter(|(_, d)| **d <= limit)
        .map(|(&j, _)| j)
        .collect()
}

/// [`polish`] from a hypothesis already scored on `subset`, whose residuals there (in `subset`
/// order) are `r`: each round's residuals are those of the refit that scored it, not computed again.
pub fn optimise_locally<E: Estimator>(
    problem: &Problem,
    bg: &Background,
    refit: &E,
    mut best: Scored,
    mut r: Vec<f64>,
    subset: &[usize],
) -> Scored {
    let mut sorted = Vec::with_capacity(subset.len());
    for _ in 0..LO_ROUNDS {
        let limit = best.significance.scale_px;
        let (x1, x2): (Vec<Vector2<f64>>, Vec<Vector2<f64>>) = subset
            .iter()
            .zip(&r)
            .filter(|(_, d)| **d <= limit)
            .map(|(&j, _)| (problem.x1[j], problem.x2[j]))
            .unzip();
        let Some((g, r_g)) = refit_scored(problem, bg, refit, (&x1, &x2), subset, &mut sorted)
        else {
            break;
        };
        if !(g.significance.log10_nfa < best.significance.log10_nfa) {
            break;
        }
        (best, r) = (g, r_g);
    }
    best
}

/// The model `refit` fits to the correspondences `x` (view 1, view 2), scored on `subset`, with its
/// residuals there (in `subset` order); None when the fit is degenerate. `sorted`: scratch space.
fn refit_scored<E: Estimator>(
    problem: &Problem,
    bg: &Background,
    refit: &E,
    x: (&[Vector2<f64>], &[Vector2<f64>]),
    subset: &[usize],
    sorted: &mut Vec<f64>,
) -> Option<(Scored, Vec<f64>)> {
    let f = refit.estimate(x.0, x.1).into_iter().next()?;
    let r = residuals_of(refit, &f, &problem.x1, &problem.x2, subset);
    sorted.clear();
    sorted.extend_from_slice(&r);
    let significance = bg.significance(sorted);
    Some((Scored { f, significance }, r))
}
