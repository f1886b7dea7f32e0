//! Stage 3 of the two-view pipeline, n motions chosen jointly among the hypotheses: the n that
//! together minimise the Sampson cost truncated at the inlier scale (a facility location over the
//! hypotheses' consensus sets: greedy additions, then swaps, [`select`]); the most meaningful
//! hypothesis in turn on the points not yet explained ([`select_sequential`]); the same facility
//! location among distinct hypotheses only ([`select_distinct`]); and the n most likely, each at its
//! own noise level ([`select_likely`]).

use crate::two_view::contrario::{Background, SAMPLE};
use crate::two_view::hypotheses::local::Scored;
use crate::two_view::hypotheses::peel::{set_aside, SET_ASIDE};
use crate::two_view::noise::CAP;
use crate::two_view::problem::Problem;
use nalgebra::Matrix3;

/// Most hypotheses the joint selection chooses from (the most meaningful ones).
const POOL: usize = 256;

/// Rounds of swap improvement after the greedy selection.
const SWAP_ROUNDS: usize = 5;

/// Most overlap (Jaccard index of the consensus sets) a hypothesis may have with a more meaningful
/// one and still count as another motion in [`select_distinct`]: above it, the two are one motion.
const MAX_OVERLAP: f64 = 0.5;

/// The hypotheses the joint selection chooses from: the found motions, the search's unmeaningful
/// bests (`unmet`, [`Peeled::unmet`]), then the polished local hypotheses (most meaningful first),
/// at most POOL in all.
pub fn pool(found: &[Scored], unmet: &[Scored], local: &[Scored]) -> Vec<Matrix3<f64>> {
    found
        .iter()
        .chain(unmet)
        .chain(local)
        .take(POOL)
        .map(|s| s.f)
        .collect()
}

/// A truncation scale (px) for the selection when nothing meaningful was found: three times the
/// median, over points, of the distance to the point's best hypothesis, at least 0.5 px.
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
    crate::stats::upper_median(&mut best).map_or(1.0, |m| (3.0 * m).max(0.5))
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
    choose(&capped, cap, n)
}

/// Indices of n hypotheses minimising the labelling energy's likelihood terms (see
/// `fit::energy`) at fixed noise levels: each point costs the least of a wrong match's `wrong` and,
/// for each chosen hypothesis h, min(d_hj / sigma_h^2, CAP) + 2 ln sigma_h (`dist` holds squared
/// distances; a hypothesis with no noise level, None, explains nothing). Unlike the truncated cost
/// of [`select`], each motion is at its own noise level, so a small motion tracked less precisely
/// than the background gains what its points gain over being wrong matches, not less than a
/// near-duplicate of the background does by splitting its noise.
pub fn select_likely(
    dist: &[Vec<f64>],
    sigma_px: &[Option<f64>],
    wrong: f64,
    n: usize,
) -> Vec<usize> {
    let costs: Vec<Vec<f64>> = dist
        .iter()
        .zip(sigma_px)
        .map(|(row, sigma)| {
            let Some(s) = sigma else {
                return vec![wrong; row.len()];
            };
            let (s2, log) = (s * s, 2.0 * s.ln());
            row.iter()
                .map(|d| {
                    if d.is_nan() {
                        wrong
                    } else {
                        (d / s2).min(CAP) + log
                    }
                })
                .collect()
        })
        .collect();
    choose(&costs, wrong, n)
}

/// Indices of n rows of `costs` (a cost per hypothesis and point) minimising sum_j min(baseline,
/// min over the chosen h of costs[h][j]): greedy additions, then swaps while they lower the sum.
/// Fewer than n when there are fewer hypotheses.
fn choose(costs: &[Vec<f64>], baseline: f64, n: usize) -> Vec<usize> {
    let cost = |chosen: &[usize]| -> f64 {
        let points = costs.first().map_or(0, Vec::len);
        (0..points)
            .map(|j| chosen.iter().map(|&h| costs[h][j]).fold(baseline, f64::min))
            .sum()
    };
    let mut chosen: Vec<usize> = Vec::with_capacity(n);
    while chosen.len() < n.min(costs.len()) {
        let next = (0..costs.len())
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
            for h in 0..costs.len() {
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

/// Indices of n hypotheses chosen as [`select`] does, but among distinct ones only ([`distinct`],
/// consensus sets the points within [`SET_ASIDE`] times the truncation): the truncated cost is lowered
/// by a near-duplicate of a large motion, which splits its noise, more than by a small motion among
/// many wrong matches; without the duplicates the small motion's hypothesis is what is left to take.
pub fn select_distinct(dist: &[Vec<f64>], n: usize, truncation_px: f64) -> Vec<usize> {
    let kept = distinct(dist, SET_ASIDE * truncation_px);
    let rows: Vec<Vec<f64>> = kept.iter().map(|&h| dist[h].clone()).collect();
    select(&rows, n, truncation_px)
        .into_iter()
        .map(|k| kept[k])
        .collect()
}

/// Non-maximum suppression in consensus space: the hypotheses (rows of squared distances, most
/// meaningful first) whose consensus set (the points within `radius_px`) overlaps that of every more
/// meaningful one kept by at most [`MAX_OVERLAP`].
fn distinct(dist: &[Vec<f64>], radius_px: f64) -> Vec<usize> {
    let limit = radius_px * radius_px;
    let sets: Vec<Consensus> = dist
        .iter()
        .map(|row| Consensus::within(row, limit))
        .collect();
    let mut kept: Vec<usize> = Vec::new();
    for (h, set) in sets.iter().enumerate() {
        if kept.iter().all(|&k| set.jaccard(&sets[k]) <= MAX_OVERLAP) {
            kept.push(h);
        }
    }
    kept
}

/// A hypothesis' consensus set: one bit per point.
struct Consensus(Vec<u64>);

impl Consensus {
    /// The points whose squared distance is at most `limit` (NaN: outside).
    fn within(row: &[f64], limit: f64) -> Self {
        let mut bits = vec![0u64; row.len().div_ceil(64)];
        for (j, d) in row.iter().enumerate() {
            if *d <= limit {
                bits[j / 64] |= 1 << (j % 64);
            }
        }
        Self(bits)
    }

    /// |A ∩ B| / |A ∪ B| (0 for two empty sets).
    fn jaccard(&self, other: &Self) -> f64 {
        let (mut both, mut either) = (0u32, 0u32);
        for (a, b) in self.0.iter().zip(&other.0) {
            both += (a & b).count_ones();
            either += (a | b).count_ones();
        }
        if either == 0 {
            0.0
        } else {
            f64::from(both) / f64::from(either)
        }
    }
}

/// Indices of up to n hypotheses of `pool` chosen in turn as the most meaningful on the points of
/// `subset` not yet explained, each one's consensus within SET_ASIDE times its scale then set aside
/// (as [`peel`] does, but over the pool only). Stops early when no point is left.
pub fn select_sequential(
    problem: &Problem,
    bg: &Background,
    pool: &[Matrix3<f64>],
    subset: &[usize],
    n: usize,
) -> Vec<usize> {
    let mut remaining = subset.to_vec();
    let mut chosen: Vec<usize> = Vec::with_capacity(n);
    while chosen.len() < n.min(pool.len()) && remaining.len() > SAMPLE {
        let next = (0..pool.len())
            .filter(|h| !chosen.contains(h))
            .map(|h| (bg.of(problem, &pool[h], &remaining), h))
            .min_by(|a, b| a.0.log10_nfa.total_cmp(&b.0.log10_nfa).then(a.1.cmp(&b.1)));
        let Some((s, h)) = next else { break };
        set_aside(problem, &pool[h], s.scale_px, &mut remaining);
        chosen.push(h);
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::estimator::EightPoint;
    use crate::synth::{Scene, SceneSpec};
    use crate::two_view::hypotheses::local::hypotheses;
    use crate::two_view::neighbours::JointNeighbours;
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
        let p = Problem::of_scene(&s);
        let hyps = hypotheses(
            &p,
            &JointNeighbours::new(&p),
            &EightPoint,
            64,
            &mut ChaCha8Rng::seed_from_u64(1),
        );
        assert_eq!(hyps.len(), 64);
        let dist = p.squared_sampson(&hyps, 0..p.len());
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

    /// A noise-free two-motion scene (60 points each) and its problem.
    fn two_motions() -> (Scene, Problem) {
        let s = Scene::generate(&SceneSpec {
            motions: 2,
            points_per_motion: 60,
            seed: 5,
            ..SceneSpec::default()
        });
        let p = Problem::of_scene(&s);
        (s, p)
    }

    #[test]
    fn sequential_selection_skips_a_copy_of_a_motion_already_chosen() {
        let (s, p) = two_motions();
        let (f0, f1) = (s.fundamentals[0], s.fundamentals[1]);
        let copy = f0 + Matrix3::from_element(1e-3 * f0.norm());
        let pool = [f0, copy, f1];
        let all: Vec<usize> = (0..p.len()).collect();
        let mut chosen = select_sequential(&p, &Background::new(&p, p.len()), &pool, &all, 2);
        chosen.sort_unstable();
        assert_eq!(chosen, vec![0, 2]);
    }

    #[test]
    fn consensus_suppression_drops_only_the_copy_of_a_motion() {
        let (s, p) = two_motions();
        let (f0, f1) = (s.fundamentals[0], s.fundamentals[1]);
        // A copy of f0 with its own noise: F33 moved so that motion 0 is at most 0.5 px from it (the
        // Sampson distance is about linear in a small change).
        let mut unit = Matrix3::zeros();
        unit[(2, 2)] = 1e-9 * f0.norm();
        let own: Vec<usize> = (0..p.len()).filter(|&j| s.labels[j] == 0).collect();
        let moved = p
            .sampson_of(&(f0 + unit), &own)
            .into_iter()
            .fold(0.0, f64::max);
        let copy = f0 + unit * (0.5 / moved);
        let dist = p.squared_sampson(&[f0, copy, f1], 0..p.len());
        assert!(dist[1]
            .iter()
            .zip(&s.labels)
            .any(|(d, &l)| l == 0 && *d > 0.01));
        assert_eq!(distinct(&dist, 1.0), vec![0, 2]);
        // The copy first: it is kept, and the exact F becomes the duplicate.
        let dist = p.squared_sampson(&[copy, f0, f1], 0..p.len());
        assert_eq!(distinct(&dist, 1.0), vec![0, 2]);
        let mut chosen = select_distinct(&dist, 2, 1.0);
        chosen.sort_unstable();
        assert_eq!(chosen, vec![0, 2]);
    }

    #[test]
    fn the_choice_by_likelihood_keeps_a_noisier_motion_the_truncated_cost_splits_away() {
        // 100 points of a precise motion (0.1 px), 20 of a noisier one (1 px); hypothesis 0 fits
        // the first, 1 is a near-duplicate of it splitting its noise (half at 0.05, half at 0.15
        // px), 2 fits the second; every other distance 30 px. Squared distances, as in a pool.
        let row = |a: f64, b: f64, c: f64| -> Vec<f64> {
            (0..120)
                .map(|j| match j {
                    0..=49 => a,
                    50..=99 => b,
                    _ => c,
                })
                .map(|d: f64| d * d)
                .collect()
        };
        let dist = vec![
            row(0.1, 0.1, 30.0),
            row(0.05, 0.15, 30.0),
            row(30.0, 30.0, 1.0),
        ];
        // At the precise motion's scale the noisier motion's points cost the cap either way.
        let mut truncated = select(&dist, 2, 0.3);
        truncated.sort_unstable();
        assert_eq!(truncated, vec![0, 1]);
        let mut likely = select_likely(&dist, &[Some(0.1), Some(0.1), Some(1.0)], 9.36, 2);
        likely.sort_unstable();
        assert_eq!(likely, vec![0, 2]);
        // A hypothesis with no noise level explains nothing: the next best takes its place.
        let mut without = select_likely(&dist, &[Some(0.1), Some(0.1), None], 9.36, 2);
        without.sort_unstable();
        assert_eq!(without, vec![0, 1]);
    }

    #[test]
    fn jaccard_counts_shared_points_over_either() {
        let a = Consensus::within(&[0.0, 0.0, 5.0, 0.0], 1.0);
        let b = Consensus::within(&[0.0, 5.0, 0.0, f64::NAN], 1.0);
        assert_eq!(a.jaccard(&b), 0.25);
        assert_eq!(a.jaccard(&a), 1.0);
        let empty = Consensus::within(&[5.0; 70], 1.0);
        assert_eq!(empty.jaccard(&empty), 0.0);
    }
}
