//! Robust starting points from local samples: points of one rigid body cluster in the images, so an
//! 8-point fit to a small spatial neighbourhood is usually a fit to one motion. Many such hypotheses
//! are generated (seeded), and the n that together explain the most points under a truncated Sampson
//! cost are kept (greedy selection, then swaps: a k-medoids on hypotheses).

use super::multibody::Problem;
use super::neighbours::JointNeighbours;
use crate::geometry::fundamental::{eight_point, eight_point_gram, homogeneous, sampson_distance};
use nalgebra::{Matrix3, Vector2};
use rand::seq::index::sample;
use rand::Rng;

/// Points in each local sample (the 8-point minimum plus slack against noise).
pub const NEIGHBOURS: usize = 12;
/// Smallest inlier distance (px) used to grow a hypothesis when no outlier threshold is given: local
/// fits underestimate the noise, and growing needs every inlier of a body at 1-2 px noise.
pub const MIN_GROW_PX: f64 = 3.0;
/// Rounds of growing.
const GROW_ROUNDS: usize = 2;
/// Rounds of swap improvement after the greedy selection.
const SWAP_ROUNDS: usize = 5;

/// Up to `count` pixel F hypotheses, each fitted to a seed point and its nearest neighbours in the
/// joint (x1, x2) image space. Degenerate samples are skipped.
pub fn hypotheses<R: Rng>(problem: &Problem, count: usize, rng: &mut R) -> Vec<Matrix3<f64>> {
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
    let search = JointNeighbours::new(problem);
    seeds
        .iter()
        .filter_map(|&seed| {
            let near = search.nearest(seed, k, true);
            let pick = |pts: &[Vector2<f64>]| near.iter().map(|&j| pts[j]).collect::<Vec<_>>();
            eight_point(&pick(&problem.x1), &pick(&problem.x2)).ok()
        })
        .collect()
}

/// Grow a local hypothesis over its body: refit F to the points within `inlier_px` (Sampson) of it,
/// GROW_ROUNDS times, keeping the last good fit (by the Gram-matrix 8-point: these refits are many).
pub fn grow(problem: &Problem, mut f: Matrix3<f64>, inlier_px: f64) -> Matrix3<f64> {
    for _ in 0..GROW_ROUNDS {
        let (x1, x2): (Vec<Vector2<f64>>, Vec<Vector2<f64>>) = problem
            .x1
            .iter()
            .zip(&problem.x2)
            .filter(|(p, q)| sampson_distance(&f, &homogeneous(p), &homogeneous(q)) < inlier_px)
            .map(|(p, q)| (*p, *q))
            .unzip();
        match eight_point_gram(&x1, &x2) {
            Ok(g) => f = g,
            Err(_) => break,
        }
    }
    f
}

/// A truncation scale (px) for the selection: three times the median, over points, of the distance to
/// the point's best hypothesis (a noise-level estimate), at least 0.5 px.
pub fn truncation_px(dist: &[Vec<f64>]) -> f64 {
    let Some(first) = dist.first() else {
        return 1.0;
    };
    let mut best: Vec<f64> = (0..first.len())
        .map(|j| {
            dist.iter()
                .map(|row| row[j])
                .fold(f64::INFINITY, f64::min)
                .sqrt()
        })
        .collect();
    if best.is_empty() {
        return 1.0;
    }
    let mid = best.len() / 2;
    best.select_nth_unstable_by(mid, f64::total_cmp);
    (3.0 * best[mid]).max(0.5)
}

/// Indices of n hypotheses minimising sum_j min_i min(d_ij, c^2): greedy additions, then swaps while
/// they lower the cost. Fewer than n when there are fewer hypotheses.
pub fn select(dist: &[Vec<f64>], n: usize, truncation_px: f64) -> Vec<usize> {
    let cap = truncation_px * truncation_px;
    let capped: Vec<Vec<f64>> = dist
        .iter()
        .map(|row| {
            row.iter()
                .map(|d| if d.is_nan() { cap } else { d.min(cap) })
                .collect()
        })
        .collect();
    let cost = |chosen: &[usize]| -> f64 {
        let points = capped.first().map_or(0, Vec::len);
        (0..points)
            .map(|j| chosen.iter().map(|&h| capped[h][j]).fold(cap, f64::min))
            .sum()
    };
    let mut chosen: Vec<usize> = Vec::with_capacity(n);
    while chosen.len() < n.min(capped.len()) {
        let next = (0..capped.len())
            .filter(|h| !chosen.contains(h))
            .map(|h| {
                let mut trial = chosen.clone();
                trial.push(h);
                (cost(&trial), h)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let Some((_, h)) = next else { break };
        chosen.push(h);
    }
    let mut current = cost(&chosen);
    for _ in 0..SWAP_ROUNDS {
        let mut improved = false;
        for slot in 0..chosen.len() {
            for h in 0..capped.len() {
                if chosen.contains(&h) {
                    continue;
                }
                let mut trial = chosen.clone();
                trial[slot] = h;
                let c = cost(&trial);
                if c < current {
                    current = c;
                    chosen = trial;
                    improved = true;
                }
            }
        }
        if !improved {
            break;
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Scene, SceneSpec};
    use crate::two_view::{solve, Init, TwoViewInput, TwoViewOptions};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn most_selected_hypotheses_fit_one_motion_exactly() {
        let s = Scene::generate(&SceneSpec {
            motions: 3,
            points_per_motion: 60,
            seed: 3,
            ..SceneSpec::default()
        });
        let p = Problem::new(&TwoViewInput {
            x1: s.x1.clone(),
            x2: s.x2.clone(),
        })
        .unwrap();
        let hyps = hypotheses(&p, 64, &mut ChaCha8Rng::seed_from_u64(1));
        assert_eq!(hyps.len(), 64);
        let dist = crate::two_view::segment::squared_distances(&p, &hyps);
        let chosen = select(&dist, 3, truncation_px(&dist));
        assert_eq!(chosen.len(), 3);
        let exact = chosen
            .iter()
            .filter(|&&h| {
                s.fundamentals
                    .iter()
                    .any(|t| crate::geometry::projective_distance(&hyps[h], t) < 1e-6)
            })
            .count();
        assert!(
            exact >= 2,
            "only {exact} of 3 selected hypotheses are exact"
        );
    }

    #[test]
    fn sampling_start_alone_recovers_clean_scenes() {
        for n in 1..=4 {
            for seed in 0..3 {
                let s = Scene::generate(&SceneSpec {
                    motions: n,
                    points_per_motion: 100,
                    seed,
                    ..SceneSpec::default()
                });
                let options = TwoViewOptions {
                    motions: Some(n),
                    init: Init::Sampling,
                    ..TwoViewOptions::default()
                };
                let sol = solve(
                    &TwoViewInput {
                        x1: s.x1.clone(),
                        x2: s.x2.clone(),
                    },
                    &options,
                )
                .unwrap();
                assert_eq!(sol.labels, s.labels, "n={n} seed={seed}");
                for (f, t) in sol.fundamentals.iter().zip(&s.fundamentals) {
                    assert!(
                        crate::geometry::projective_distance(f, t) < 1e-8,
                        "n={n} seed={seed}"
                    );
                }
            }
        }
    }
}
