//! Stage 2 of the two-view pipeline, hypotheses from global minimal samples: a sequential a-contrario
//! RANSAC ([`peel`]) finds the most meaningful motion with an adaptive budget, sets its consensus
//! aside and searches the rest; [`split_widest`] searches a found motion that may be a union of two.

use crate::deadline::{Deadline, DeadlineExceeded};
use crate::geometry::estimator::{residuals_of, Estimator};
use crate::two_view::contrario::Background;
use crate::two_view::hypotheses::local::{
    optimise_by_samples, optimise_locally, within, Scored, DEADLINE_SAMPLES,
};
use crate::two_view::neighbours::JointNeighbours;
use crate::two_view::problem::Problem;
use nalgebra::Matrix3;
use rand::seq::index::sample;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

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

/// Minimal samples a search for two motions or more draws from its best hypothesis' consensus (its
/// correspondences within its scale), on a stream of their own, for a part of it ([`union_part`]).
/// Measured over solver seeds 0-2 (`eval --seed`, BENCHMARKS.md "Two-view hard scenes"):
/// interleaved bodies among 40 % wrong matches at 0.5 px 5.15 -> 2.42 % (n = 2) and 22.60 ->
/// 10.12 % (n = 3); Hopkins155 two-view 6.55 -> 6.56, half re-paired 10.38 -> 10.26, KT3DMoSeg 11.27
/// -> 11.19; the multi-frame benchmarks within their seed spread.
pub const PART_SAMPLES: usize = 200;

/// A part replaces the best when it is more meaningful at this fraction of its scale or finer (and
/// no coarser than the finest motion already found, the rule of [`split_widest`]): the best was then
/// one F for two bodies (a body's own F at its own noise level is several times tighter than the
/// union's; a same body's F refitted is about as wide). Without the finest motion's bound, on a
/// rendered pair of nearly noise-free planar boxes an F of 41 points of one box and 116 of the other
/// at 0.44 px replaced the boxes' union at 5.2 px (1.46 -> 6.29 % misclassified; the background was
/// found at a finer scale).
pub const PART_SCALE: f64 = 0.5;

/// A part is a body of a union only when the best explains fewer than this fraction of the part's
/// inliers at the part's scale. Without this test a plane of a body (its points fitted tighter by
/// the F's a plane leaves free) replaced the body's F: Hopkins155 two-view 6.55 -> 6.82 % over
/// seeds 0-2 (`cars2B_g12` 2.2 -> 44.6 % on seed 1), and 6.56 with it.
pub const PART_EXPLAINED: f64 = 0.5;

/// Points scored at a time in [`peel`] before its early-exit test.
const CHUNK: usize = 16;

/// Joint-space neighbours a guided sample draws from.
const NEAR_POOL: usize = 24;

/// A found motion's consensus set aside before searching for the next is its inliers within this many
/// times its a-contrario scale: the tail of a motion's noise is not evidence of another motion.
pub(crate) const SET_ASIDE: f64 = 2.0;

/// Samples needed to draw, with probability CONFIDENCE, one all-inlier 7-point sample from a set of
/// `total` correspondences of which `inliers` fit (capped at MAX_SAMPLES).
fn samples_needed(sample: usize, inliers: usize, total: usize) -> usize {
    if total == 0 || inliers < sample {
        return MAX_SAMPLES;
    }
    let w = (inliers as f64 / total as f64).powi(sample as i32);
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

/// A sample of `size` correspondences: a seed and `size - 1` of its NEAR_POOL nearest
/// correspondences in the joint image space among those `left` (a NAPSAC-style guided sample: a body's correspondences share its
/// displacement, so they are near in the joint space even where bodies interleave in each image).
/// None when too few of the seed's neighbours are left.
fn near_sample<R: Rng>(
    search: &mut NearPools,
    left: &[bool],
    seed: usize,
    size: usize,
    rng: &mut R,
) -> Option<Vec<usize>> {
    let near: Vec<usize> = search
        .of(seed)
        .iter()
        .copied()
        .filter(|&j| left[j])
        .collect();
    if near.len() < size - 1 {
        return None;
    }
    let pick = sample(rng, near.len(), size - 1);
    Some(
        std::iter::once(seed)
            .chain(pick.iter().map(|k| near[k]))
            .collect(),
    )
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
pub fn peel<M: Estimator, E: Estimator, R: Rng>(
    sampler: &Sampler<M, E>,
    local: &[Scored],
    subset: &[usize],
    motions: usize,
    rng: &mut R,
    deadline: &Deadline,
) -> Result<Peeled, DeadlineExceeded> {
    let &Sampler {
        problem,
        neighbours: search,
        background: bg,
        solvers: Solvers { minimal, refit },
        ..
    } = sampler;
    let mut remaining: Vec<usize> = subset.to_vec();
    let mut found = Vec::new();
    let mut unmet = Vec::new();
    let mut r = Vec::with_capacity(subset.len());
    let mut pools = NearPools::new(search, problem.len());
    let one_motion = motions == 1;
    let (mut x1, mut x2) = (Vec::new(), Vec::new());
    while found.len() + unmet.len() < motions && remaining.len() > M::SAMPLE_SIZE + 1 {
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
                minimal.residuals(&f, &problem.x1, &problem.x2, block, d);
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
                let r = residuals_of(minimal, &f, &problem.x1, &problem.x2, &remaining);
                let (scored, r) = if one_motion {
                    optimise_by_samples(problem, bg, refit, scored, r, &remaining, g)
                } else {
                    (scored, r)
                };
                *best = Some(optimise_locally(problem, bg, refit, scored, r, &remaining));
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
        let needed = |best: &Option<Scored>| {
            let inliers = best.map_or(0, |b| b.significance.inliers);
            samples_needed(M::SAMPLE_SIZE, inliers, remaining.len())
        };
        while drawn < needed(&best)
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
                    M::SAMPLE_SIZE,
                    rng,
                )
            } else {
                None
            }
            .unwrap_or_else(|| {
                let pick = sample(rng, remaining.len(), M::SAMPLE_SIZE);
                pick.iter().map(|k| remaining[k]).collect()
            });
            x1.clear();
            x2.clear();
            x1.extend(idx.iter().map(|&j| problem.x1[j]));
            x2.extend(idx.iter().map(|&j| problem.x2[j]));
            for f in minimal.estimate(&x1, &x2) {
                consider(f, &mut best, &mut r, rng);
            }
        }
        let Some(mut b) = best else { break };
        if !one_motion {
            let search = (found.len() + unmet.len()) as u64;
            let mut part_rng = ChaCha8Rng::seed_from_u64(sampler.part_seed ^ search);
            let finest = found
                .iter()
                .map(|s: &Scored| s.significance.scale_px)
                .reduce(f64::min);
            if let Some(part) = union_part(sampler, &b, finest, &remaining, &mut part_rng) {
                b = part;
            }
        }
        set_aside(problem, &b.f, b.significance.scale_px, &mut remaining);
        if b.significance.is_meaningful() && unmet.is_empty() {
            found.push(b);
        } else {
            unmet.push(b);
        }
    }
    Ok(Peeled { found, unmet })
}

/// The most meaningful of the hypotheses (`minimal`'s models) of [`PART_SAMPLES`] minimal samples of
/// `pool`, scored on `scored`, a residual above `finer` px counting as no inlier's (infinite: every
/// residual counts). None when `pool` is too small to draw from. Once there is a best, a hypothesis
/// that cannot beat it is told so without its logarithms ([`Background::significance_below`]); the
/// result is that of scoring each one in full.
pub fn most_meaningful_of_samples<M: Estimator, R: Rng>(
    problem: &Problem,
    bg: &Background,
    minimal: &M,
    pool: &[usize],
    scored: &[usize],
    finer: f64,
    rng: &mut R,
) -> Option<Scored> {
    if pool.len() <= M::SAMPLE_SIZE + 1 {
        return None;
    }
    let (mut x1, mut x2) = (Vec::new(), Vec::new());
    let mut r = vec![0.0; scored.len()];
    let mut best: Option<Scored> = None;
    // The NFA to beat once there is a best, as bounds on the residuals.
    let mut bar = None;
    for _ in 0..PART_SAMPLES {
        let pick = sample(rng, pool.len(), M::SAMPLE_SIZE);
        x1.clear();
        x2.clear();
        x1.extend(pick.iter().map(|k| problem.x1[pool[k]]));
        x2.extend(pick.iter().map(|k| problem.x2[pool[k]]));
        for f in minimal.estimate(&x1, &x2) {
            minimal.residuals(&f, &problem.x1, &problem.x2, scored, &mut r);
            if finer.is_finite() {
                // The significance reads only the residuals within its largest scale.
                r.iter_mut()
                    .filter(|d| !(**d <= finer))
                    .for_each(|d| *d = f64::INFINITY);
            }
            let s = match &bar {
                None => Some(bg.significance(&mut r)),
                Some(bar) => bg.significance_below(&mut r, bar),
            };
            if let Some(s) = s {
                bar = Some(bg.below(scored.len(), s.log10_nfa));
                best = Some(Scored { f, significance: s });
            }
        }
    }
    best
}

/// The most meaningful part of `best` (a motion of a search for two or more): the hypotheses of
/// [`PART_SAMPLES`] minimal samples of its consensus among `remaining`, the most meaningful polished
/// ([`optimise_locally`]), when it is more meaningful than `best` at [`PART_SCALE`] of its scale or
/// finer, no coarser than `finest` (the finest motion found), and not explained by `best`
/// ([`PART_EXPLAINED`]). Where bodies interleave and move alike, the best of a search is often one F
/// for two bodies at a coarse scale: a global sample is all from one body in about 0.05 % of draws
/// there (two bodies of 30 % each) and a guided one in 0.3-2.6 % (a match's joint-space neighbours are
/// half the other body's), a sample of the union's consensus in about 1 %. None when the consensus is
/// too small to draw from or no part qualifies.
fn union_part<M: Estimator, E: Estimator, R: Rng>(
    sampler: &Sampler<M, E>,
    best: &Scored,
    finest: Option<f64>,
    remaining: &[usize],
    rng: &mut R,
) -> Option<Scored> {
    let &Sampler {
        problem,
        background: bg,
        solvers: Solvers { minimal, refit },
        ..
    } = sampler;
    let scale = best.significance.scale_px;
    // The best's distances on `remaining`, for its consensus and for the test of the part.
    let from_best: Vec<f64> = remaining
        .iter()
        .map(|&j| problem.sampson(&best.f, j))
        .collect();
    let pool = within(remaining, &from_best, scale);
    let finer = (PART_SCALE * scale).min(finest.unwrap_or(f64::INFINITY));
    let part =
        most_meaningful_of_samples(problem, bg, minimal, &pool, remaining, f64::INFINITY, rng)?;
    let r = residuals_of(minimal, &part.f, &problem.x1, &problem.x2, remaining);
    let part = optimise_locally(problem, bg, refit, part, r, remaining);
    if !(part.significance.log10_nfa < best.significance.log10_nfa
        && part.significance.scale_px <= finer)
    {
        return None;
    }
    // A part the best already explains at the part's own scale is the same motion fitted tighter
    // (a plane of it, say), not a body of a union.
    let tight = part.significance.scale_px;
    let (mut inliers, mut explained) = (0, 0);
    for (&j, &d) in remaining.iter().zip(&from_best) {
        if problem.sampson(&part.f, j) <= tight {
            inliers += 1;
            explained += usize::from(d <= tight);
        }
    }
    ((explained as f64) < PART_EXPLAINED * inliers as f64).then_some(part)
}

/// The solvers a search draws and refits with: `minimal` for the global samples and the scoring of
/// their hypotheses, `refit` for the local optimisation of every new best (non-minimal fits).
#[derive(Debug, Clone, Copy)]
pub struct Solvers<M, E> {
    /// The minimal solver of the global samples.
    pub minimal: M,
    /// The non-minimal solver of the local optimisation.
    pub refit: E,
}

/// What a search samples from: the correspondences, their joint-space neighbours (for the guided
/// samples), the background model that scores hypotheses, and the solvers.
pub struct Sampler<'a, M, E> {
    /// The correspondences.
    pub problem: &'a Problem,
    /// Their joint-space neighbours.
    pub neighbours: &'a JointNeighbours,
    /// The a-contrario background model.
    pub background: &'a Background,
    /// The minimal and refit solvers.
    pub solvers: &'a Solvers<M, E>,
    /// The seed of the streams [`union_part`] draws from (one per motion searched).
    pub part_seed: u64,
}

impl<M, E> Clone for Sampler<'_, M, E> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<M, E> Copy for Sampler<'_, M, E> {}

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
pub fn split_widest<M: Estimator, E: Estimator, R: Rng>(
    sampler: &Sampler<M, E>,
    subset: &[usize],
    found: &[Scored],
    rng: &mut R,
    deadline: &Deadline,
) -> Result<Option<Vec<Matrix3<f64>>>, DeadlineExceeded> {
    let problem = sampler.problem;
    let scale = |s: &Scored| s.significance.scale_px;
    let Some(widest) =
        (0..found.len()).max_by(|&a, &b| scale(&found[a]).total_cmp(&scale(&found[b])))
    else {
        return Ok(None);
    };
    let finest = found.iter().map(scale).fold(f64::INFINITY, f64::min);
    let limit = scale(&found[widest]);
    let r = residuals_of(
        &sampler.solvers.minimal,
        &found[widest].f,
        &problem.x1,
        &problem.x2,
        subset,
    );
    let inliers = within(subset, &r, limit);
    let finer = sampler
        .background
        .finer_than(if finest < limit { finest } else { 0.5 * limit });
    let parts = peel(
        &Sampler {
            background: &finer,
            ..*sampler
        },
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

/// Remove from `remaining` the consensus of a found motion `f`: its correspondences within
/// [`SET_ASIDE`] times its a-contrario scale.
pub(crate) fn set_aside(
    problem: &Problem,
    f: &Matrix3<f64>,
    scale_px: f64,
    remaining: &mut Vec<usize>,
) {
    let limit = SET_ASIDE * scale_px;
    remaining.retain(|&j| !(problem.sampson(f, j) <= limit));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::estimator::{GramEightPoint, SevenPoint};
    use crate::synth::{Layout, Scene, SceneSpec};
    use crate::two_view::TwoViewInput;
    use rand::SeedableRng;

    const SOLVERS: Solvers<SevenPoint, GramEightPoint> = Solvers {
        minimal: SevenPoint,
        refit: GramEightPoint,
    };

    /// Two bodies of 100 points spanning the whole image, 0.5 px noise.
    fn interleaved(seed: u64) -> (Scene, Problem) {
        let scene = Scene::generate(&SceneSpec {
            motions: 2,
            points_per_motion: 100,
            noise_px: 0.5,
            seed,
            layout: Layout::Interleaved,
            ..SceneSpec::default()
        });
        let problem = Problem::new(&TwoViewInput {
            x1: scene.x1.clone(),
            x2: scene.x2.clone(),
        })
        .unwrap();
        (scene, problem)
    }

    /// `f` scored a contrario on every correspondence.
    fn scored(problem: &Problem, bg: &Background, f: Matrix3<f64>) -> Scored {
        let all: Vec<usize> = (0..problem.len()).collect();
        let mut r = residuals_of(&SevenPoint, &f, &problem.x1, &problem.x2, &all);
        Scored {
            f,
            significance: bg.significance(&mut r),
        }
    }

    /// The part of a union found from `best`, with the labels of its inliers (within its scale).
    fn part_of(scene: &Scene, problem: &Problem, best: &Scored) -> Option<(Scored, Vec<usize>)> {
        let bg = Background::new(problem, problem.len());
        let neighbours = JointNeighbours::new(problem);
        let sampler = Sampler {
            problem,
            neighbours: &neighbours,
            background: &bg,
            solvers: &SOLVERS,
            part_seed: 0,
        };
        let all: Vec<usize> = (0..problem.len()).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let part = union_part(&sampler, best, None, &all, &mut rng)?;
        let mut counts = vec![0; 2];
        for j in all {
            if problem.sampson(&part.f, j) <= part.significance.scale_px {
                counts[scene.labels[j]] += 1;
            }
        }
        Some((part, counts))
    }

    /// The median Sampson distance (px) of body `body`'s correspondences to `f`.
    fn median_of(scene: &Scene, problem: &Problem, f: &Matrix3<f64>, body: usize) -> f64 {
        let mut d: Vec<f64> = (0..problem.len())
            .filter(|&j| scene.labels[j] == body)
            .map(|j| problem.sampson(f, j))
            .collect();
        d.sort_by(f64::total_cmp);
        d[d.len() / 2]
    }

    /// One F fitted to two interleaved bodies together explains both at a coarse scale; the part
    /// found in its consensus is one body's F: that body within a median of 1 px (0.34 px for the
    /// true F at 0.5 px noise; the stages after the search refine it), the other far from it. A
    /// sample of the union's consensus (about 53 points of each body) is all from one body in 1.6 %
    /// of draws: measured, a part on 5 of 6 seeds with [`PART_SAMPLES`] (on 6 with 400).
    #[test]
    fn a_union_of_two_interleaved_bodies_gives_up_one_body() {
        let mut parts = 0;
        for seed in 0..6 {
            let (scene, problem) = interleaved(seed);
            let bg = Background::new(&problem, problem.len());
            let union = GramEightPoint
                .estimate(&problem.x1, &problem.x2)
                .pop()
                .unwrap();
            let best = scored(&problem, &bg, union);
            let Some((part, counts)) = part_of(&scene, &problem, &best) else {
                eprintln!("seed {seed}: no part of {:?}", best.significance);
                continue;
            };
            assert!(part.significance.scale_px <= PART_SCALE * best.significance.scale_px);
            let body = usize::from(counts[1] > counts[0]);
            let (own, other) = (
                median_of(&scene, &problem, &part.f, body),
                median_of(&scene, &problem, &part.f, 1 - body),
            );
            eprintln!(
                "seed {seed}: union at {:.2} px, part at {:.2} px, inliers per body {counts:?}, median {own:.2} / {other:.2} px",
                best.significance.scale_px, part.significance.scale_px
            );
            assert!(
                own <= 1.0 && other >= 5.0,
                "seed {seed}: {own:.2} / {other:.2} px"
            );
            parts += 1;
        }
        assert!(parts >= 5, "a part on {parts} of 6 seeds");
    }

    /// A body's own F is not a union: no part of it replaces it.
    #[test]
    fn a_body_s_own_motion_has_no_part() {
        for seed in 0..3 {
            let (scene, problem) = interleaved(seed);
            let bg = Background::new(&problem, problem.len());
            for body in 0..2 {
                let best = scored(&problem, &bg, scene.fundamentals[body]);
                assert!(
                    part_of(&scene, &problem, &best).is_none(),
                    "seed {seed}, body {body}"
                );
            }
        }
    }
}
