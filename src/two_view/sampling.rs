//! Robust starting points, with no assumption on where the bodies lie in the images.
//!
//! Two kinds of hypotheses. Local samples: points of one rigid body usually cluster in the images, so
//! an 8-point fit to a small joint-space (x1, x2) neighbourhood is usually a fit to one motion, and a
//! wrong match is far from its neighbours in that space. Global minimal samples: 7-point fits to
//! correspondences drawn from anywhere, in a sequential a-contrario RANSAC ([`peel`]): find the most
//! meaningful motion (see [`contrario`](super::contrario)) with an adaptive budget, set its
//! consensus aside, search the rest. Every hypothesis is polished by local optimisation (refits to its
//! own a-contrario inliers; in a one-motion search, first fits to non-minimal samples of its
//! consensus, as LO-RANSAC does). The n motions are then chosen among all hypotheses jointly
//! ([`select`]): the n that together minimise the Sampson cost truncated at the inlier scale, a
//! facility location over the hypotheses' consensus sets (greedy additions, then swaps); as a second
//! choice, the
//! most meaningful hypothesis in turn on the points not yet explained ([`select_sequential`]); as a
//! third, the same facility location among distinct hypotheses only ([`select_distinct`]: a
//! near-duplicate of a more meaningful hypothesis in consensus space is dropped first).

use super::contrario::{Background, Significance, SAMPLE};
use super::multibody::Problem;
use super::neighbours::JointNeighbours;
use super::smooth::CAP;
use crate::deadline::{Deadline, DeadlineExceeded};
use crate::geometry::fundamental::{eight_point, eight_point_gram, sampson_distances, seven_point};
use nalgebra::{Matrix3, Vector2};
use rand::seq::index::sample;
use rand::Rng;

/// Points in each local sample (the 8-point minimum plus slack against noise).
pub const NEIGHBOURS: usize = 12;
/// Confidence of the adaptive budget: a motion's search stops once a sample of 7 of its best
/// hypothesis' inliers would have been drawn with this probability.
pub const CONFIDENCE: f64 = 0.99;
/// Most samples drawn per motion: the budget when the adaptive rule asks for more. Measured: 300
/// and 500 give the same Hopkins155 errors (21.3 % with half the matches re-paired: the local and
/// guided samples find most motions there), but 13.4 and 8.4 % on interleaved 3-motion scenes at
/// 1 px (20 seeds), at 23 and 30 ms for 300 points with 40 % wrong matches.
pub const MAX_SAMPLES: usize = 500;
/// Most samples a one-motion search ([`peel`] with one motion asked) draws while its best hypothesis
/// is not meaningful: with one motion there is no other body for more samples to merge it with, and
/// the motion is there to be found (the guided samples, the only ones likely to be all inliers among
/// mostly wrong matches, are so in 0.3-1.2 % of draws with 75 % wrong). Measured on 60 one-motion
/// pairs with 80 % wrong matches (`benches/synth_pairs.sh`, 500 points): 8.59 % (motion missed on
/// 21) -> 6.71 % (15), 7.35 % at 1000 and 5.81 % at 4000 samples; nothing else measured changes (75 %
/// wrong matches, adelaide_static, 40-70 %).
pub const ONE_MOTION_MAX_SAMPLES: usize = 2000;
/// Points scored at a time in [`peel`] before its early-exit test.
const CHUNK: usize = 16;
/// Joint-space neighbours a guided sample draws from.
const NEAR_POOL: usize = 24;
/// Most correspondences a hypothesis is scored on: above this, a seeded subset of this size.
pub const SCORE_POINTS: usize = 1000;
/// Most hypotheses the joint selection chooses from (the most meaningful ones).
const POOL: usize = 256;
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
/// Rounds of swap improvement after the greedy selection.
const SWAP_ROUNDS: usize = 5;
/// Samples between deadline checks.
const DEADLINE_SAMPLES: usize = 64;
/// A found motion's consensus set aside before searching for the next is its inliers within this many
/// times its a-contrario scale: the tail of a motion's noise is not evidence of another motion.
const SET_ASIDE: f64 = 2.0;
/// Most overlap (Jaccard index of the consensus sets) a hypothesis may have with a more meaningful
/// one and still count as another motion in [`select_distinct`]: above it, the two are one motion.
const MAX_OVERLAP: f64 = 0.5;

/// A hypothesis with its significance on the correspondences it was scored on.
#[derive(Debug, Clone, Copy)]
pub struct Scored {
    /// Pixel F.
    pub f: Matrix3<f64>,
    /// Its a-contrario significance.
    pub significance: Significance,
}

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
            let near = problem.pixels_of(&search.nearest(seed, k, true));
            eight_point(&near.x1, &near.x2).ok()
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
pub fn polish(problem: &Problem, bg: &Background, f: Matrix3<f64>, subset: &[usize]) -> Scored {
    let r = problem.sampson_of(&f, subset);
    let mut sorted = r.clone();
    let significance = bg.significance(&mut sorted);
    optimise_locally(problem, bg, Scored { f, significance }, r, subset)
}

/// The inner local optimisation of a one-motion search: the most meaningful of `best` and of
/// LO_SAMPLES 8-point fits to LO_SAMPLE_SIZE points drawn from its correspondences within LO_WIDEN
/// times its scale, with that fit's residuals on `subset` (`r`: those of `best`). `best` as it is
/// when that consensus is too small to draw from.
fn optimise_by_samples<R: Rng>(
    problem: &Problem,
    bg: &Background,
    mut best: Scored,
    mut r: Vec<f64>,
    subset: &[usize],
    rng: &mut R,
) -> (Scored, Vec<f64>) {
    let limit = LO_WIDEN * best.significance.scale_px;
    let consensus: Vec<usize> = subset
        .iter()
        .zip(&r)
        .filter(|(_, d)| **d <= limit)
        .map(|(&j, _)| j)
        .collect();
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
        let Ok(g) = eight_point_gram(&x1, &x2) else {
            continue;
        };
        let refit = problem.sampson_of(&g, subset);
        sorted.clear();
        sorted.extend_from_slice(&refit);
        let s = bg.significance(&mut sorted);
        if s.log10_nfa < best.significance.log10_nfa {
            best = Scored {
                f: g,
                significance: s,
            };
            r = refit;
        }
    }
    (best, r)
}

/// [`polish`] from a hypothesis already scored on `subset`, whose residuals there (in `subset`
/// order) are `r`: each round's residuals are those of the refit that scored it, not computed again.
fn optimise_locally(
    problem: &Problem,
    bg: &Background,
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
        let Ok(g) = eight_point_gram(&x1, &x2) else {
            break;
        };
        let refit = problem.sampson_of(&g, subset);
        sorted.clear();
        sorted.extend_from_slice(&refit);
        let s = bg.significance(&mut sorted);
        if !(s.log10_nfa < best.significance.log10_nfa) {
            break;
        }
        best = Scored {
            f: g,
            significance: s,
        };
        r = refit;
    }
    best
}

/// Samples needed to draw, with probability CONFIDENCE, one all-inlier 7-point sample from a set of
/// `total` correspondences of which `inliers` fit (capped at MAX_SAMPLES).
fn samples_needed(inliers: usize, total: usize) -> usize {
    if total == 0 || inliers < SAMPLE {
        return MAX_SAMPLES;
    }
    let w = (inliers as f64 / total as f64).powi(SAMPLE as i32);
    if w >= 1.0 {
        return 1;
    }
    let k = (1.0 - CONFIDENCE).ln() / (1.0 - w).ln();
    if k.is_finite() {
        (k.ceil() as usize).clamp(1, MAX_SAMPLES)
    } else {
        MAX_SAMPLES
    }
}

/// A 7-point sample of a seed and 6 of its NEAR_POOL nearest correspondences in the joint image
/// space among those `left` (a NAPSAC-style guided sample: a body's correspondences share its
/// displacement, so they are near in the joint space even where bodies interleave in each image).
/// None when too few of the seed's neighbours are left.
fn near_sample<R: Rng>(
    search: &mut NearPools,
    left: &[bool],
    seed: usize,
    rng: &mut R,
) -> Option<[usize; SAMPLE]> {
    let near: Vec<usize> = search
        .of(seed)
        .iter()
        .copied()
        .filter(|&j| left[j])
        .collect();
    if near.len() < SAMPLE - 1 {
        return None;
    }
    let pick = sample(rng, near.len(), SAMPLE - 1);
    Some(std::array::from_fn(|i| {
        if i == 0 {
            seed
        } else {
            near[pick.index(i - 1)]
        }
    }))
}

/// The NEAR_POOL nearest correspondences of each seed in the joint image space, searched once per
/// seed (a seed is drawn again and again across the samples and motions of [`peel`]).
struct NearPools<'a> {
    search: &'a JointNeighbours,
    pools: Vec<Option<Vec<usize>>>,
}

impl<'a> NearPools<'a> {
    /// No pool searched yet, for the `points` correspondences of `search`.
    fn new(search: &'a JointNeighbours, points: usize) -> Self {
        Self {
            search,
            pools: vec![None; points],
        }
    }

    /// The pool of `seed`, nearest first.
    fn of(&mut self, seed: usize) -> &[usize] {
        let search = self.search;
        self.pools[seed].get_or_insert_with(|| search.nearest(seed, NEAR_POOL, false))
    }
}

/// Sequential a-contrario RANSAC over `subset`: up to `motions` times, the most meaningful of the
/// (polished) local hypotheses and of 7-point samples drawn from the correspondences not yet set
/// aside (alternately uniform and guided by the joint-space neighbourhood of a random seed), with
/// the adaptive budget of uniform samples; its consensus is then set aside. When one motion is asked,
/// every new best is first optimised by non-minimal samples of its consensus ([`LO_SAMPLES`]), and
/// the search goes on to [`ONE_MOTION_MAX_SAMPLES`] while nothing meaningful is found. Once a search
/// finds nothing meaningful, its best hypothesis and those of the searches after it (each one's
/// consensus set aside in turn) are [`Peeled::unmet`]. Stops early when fewer than a sample's worth
/// of correspondences remain.
#[allow(clippy::too_many_arguments)]
pub fn peel<R: Rng>(
    problem: &Problem,
    search: &JointNeighbours,
    bg: &Background,
    local: &[Scored],
    subset: &[usize],
    motions: usize,
    rng: &mut R,
    deadline: &Deadline,
) -> Result<Peeled, DeadlineExceeded> {
    let mut remaining: Vec<usize> = subset.to_vec();
    let mut found = Vec::new();
    let mut unmet = Vec::new();
    let mut r = Vec::with_capacity(subset.len());
    let mut pools = NearPools::new(search, problem.len());
    let one_motion = motions == 1;
    while found.len() + unmet.len() < motions && remaining.len() > SAMPLE + 1 {
        let mut best: Option<Scored> = None;
        let consider = |f: Matrix3<f64>, best: &mut Option<Scored>, r: &mut Vec<f64>, g: &mut R| {
            r.clear();
            // A hypothesis with under half the best one's consensus at its scale cannot win: stop as
            // soon as the points left cannot bring it there.
            let (scale, need) = best.as_ref().map_or((f64::INFINITY, 0), |b| {
                (b.significance.scale_px, b.significance.inliers.div_ceil(2))
            });
            // In blocks of CHUNK points (the distances computed without branches); the test is
            // the same, made less often: once true it stays true.
            let (mut within, mut d) = (0, [0.0; CHUNK]);
            let mut done = 0;
            for block in remaining.chunks(CHUNK) {
                let d = &mut d[..block.len()];
                sampson_distances(&f, &problem.x1, &problem.x2, block, d);
                within += d.iter().filter(|&&d| d <= scale).count();
                done += block.len();
                if within + (remaining.len() - done) < need {
                    return;
                }
                r.extend_from_slice(d);
            }
            let s = bg.significance(r);
            if best.is_none_or(|b| s.log10_nfa < b.significance.log10_nfa) {
                let scored = Scored { f, significance: s };
                let r = problem.sampson_of(&f, &remaining);
                let (scored, r) = if one_motion {
                    optimise_by_samples(problem, bg, scored, r, &remaining, g)
                } else {
                    (scored, r)
                };
                *best = Some(optimise_locally(problem, bg, scored, r, &remaining));
            }
        };
        for s in local {
            consider(s.f, &mut best, &mut r, rng);
        }
        deadline.check()?;
        let mut drawn = 0;
        let mut left = vec![false; problem.len()];
        remaining.iter().for_each(|&j| left[j] = true);
        let budget = if one_motion {
            ONE_MOTION_MAX_SAMPLES
        } else {
            0
        };
        while drawn < samples_needed(best.map_or(0, |b| b.significance.inliers), remaining.len())
            || (drawn < budget && !best.is_some_and(|b| b.significance.is_meaningful()))
        {
            if drawn % DEADLINE_SAMPLES == 0 {
                deadline.check()?;
            }
            drawn += 1;
            let idx = if drawn % 2 == 0 {
                near_sample(
                    &mut pools,
                    &left,
                    remaining[rng.gen_range(0..remaining.len())],
                    rng,
                )
            } else {
                None
            }
            .unwrap_or_else(|| {
                let pick = sample(rng, remaining.len(), SAMPLE);
                std::array::from_fn(|i| remaining[pick.index(i)])
            });
            let x1: [Vector2<f64>; SAMPLE] = std::array::from_fn(|i| problem.x1[idx[i]]);
            let x2: [Vector2<f64>; SAMPLE] = std::array::from_fn(|i| problem.x2[idx[i]]);
            for f in seven_point(&x1, &x2) {
                consider(f, &mut best, &mut r, rng);
            }
        }
        let Some(b) = best else { break };
        set_aside(problem, &b.f, b.significance.scale_px, &mut remaining);
        if b.significance.is_meaningful() && unmet.is_empty() {
            found.push(b);
        } else {
            unmet.push(b);
        }
    }
    Ok(Peeled { found, unmet })
}

/// What [`peel`] found: at most the number of motions asked, `found` and `unmet` together.
pub struct Peeled {
    /// The meaningful motions, in the order found (each scored on the correspondences that remained
    /// when it was found).
    pub found: Vec<Scored>,
    /// The best hypotheses of the searches from the first that found nothing meaningful on. A
    /// motion of 20-30 matches among hundreds of wrong ones is not meaningful a contrario (the
    /// choice of its k inliers among N costs C(N, k)), but with n given it is there, and the best
    /// hypothesis on what is left is the likeliest part of it: these join the hypotheses the
    /// starts are chosen from ([`pool`]), never the found motions (Hopkins155 with half the matches
    /// re-paired: 17.59 -> 16.63 %, BENCHMARKS.md).
    pub unmet: Vec<Scored>,
}

/// When the search found fewer motions than asked, the widest found motion may be a union of
/// bodies: one F explains two bodies within a coarse scale, and a contrario that union is more
/// meaningful than either body (on interleaved scenes the union's scale is several times a body's).
/// Its inliers are searched for two motions at scales no coarser than the finest motion found, or
/// than half the widest's when it is the only one (at its own scale the search finds the union
/// again; Hopkins155 with half the matches re-paired: 18.18 % with this rule, 19.09 without,
/// BENCHMARKS.md). The found motions with the widest replaced by the two parts, when both are found
/// (None otherwise), are one more start, which the comparison of starts may keep or not.
pub fn split_widest<R: Rng>(
    problem: &Problem,
    search: &JointNeighbours,
    bg: &Background,
    subset: &[usize],
    found: &[Scored],
    rng: &mut R,
    deadline: &Deadline,
) -> Result<Option<Vec<Matrix3<f64>>>, DeadlineExceeded> {
    let scale = |s: &Scored| s.significance.scale_px;
    let Some(widest) =
        (0..found.len()).max_by(|&a, &b| scale(&found[a]).total_cmp(&scale(&found[b])))
    else {
        return Ok(None);
    };
    let finest = found.iter().map(scale).fold(f64::INFINITY, f64::min);
    let limit = scale(&found[widest]);
    let inliers: Vec<usize> = subset
        .iter()
        .zip(problem.sampson_of(&found[widest].f, subset))
        .filter(|(_, d)| *d <= limit)
        .map(|(&j, _)| j)
        .collect();
    let parts = peel(
        problem,
        search,
        &bg.finer_than(if finest < limit { finest } else { 0.5 * limit }),
        &[],
        &inliers,
        2,
        rng,
        deadline,
    )?
    .found;
    if parts.len() < 2 {
        return Ok(None);
    }
    Ok(Some(
        found
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != widest)
            .map(|(_, s)| s.f)
            .chain(parts.iter().map(|s| s.f))
            .collect(),
    ))
}

/// The local hypotheses polished on `subset`, most meaningful first.
pub fn polished(
    problem: &Problem,
    bg: &Background,
    local: &[Matrix3<f64>],
    subset: &[usize],
    deadline: &Deadline,
) -> Result<Vec<Scored>, DeadlineExceeded> {
    let mut scored = Vec::with_capacity(local.len());
    for (k, &f) in local.iter().enumerate() {
        if k % DEADLINE_SAMPLES == 0 {
            deadline.check()?;
        }
        scored.push(polish(problem, bg, f, subset));
    }
    scored.sort_by(|a, b| {
        a.significance
            .log10_nfa
            .total_cmp(&b.significance.log10_nfa)
    });
    Ok(scored)
}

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

/// Remove from `remaining` the consensus of a found motion `f`: its correspondences within
/// [`SET_ASIDE`] times its a-contrario scale.
fn set_aside(problem: &Problem, f: &Matrix3<f64>, scale_px: f64, remaining: &mut Vec<usize>) {
    let limit = SET_ASIDE * scale_px;
    remaining.retain(|&j| !(problem.sampson(f, j) <= limit));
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
        let p = Problem::of_scene(&s);
        let hyps = hypotheses(&p, 64, &mut ChaCha8Rng::seed_from_u64(1));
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
