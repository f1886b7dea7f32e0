//! Shared by the stages (read by the labelling thresholds).
//!
//! Neighbourhood consensus: whether a correspondence's neighbours agree with it. Motion is locally
//! smooth, so most of the K nearest neighbours of a correct match in view 1 are again among its K
//! nearest in view 2, while a wrong match joins two unrelated places and its neighbourhoods share
//! almost nothing (the locality cue of LPM, Ma et al., IJCV 2019, and of GMS, Bian et al., CVPR
//! 2017). The support of point j is S_j = |N1(j) ∩ N2(j)|, its K nearest in each view.
//!
//! Under the wrong-match hypothesis the two views of j are unrelated, so each of N1(j) is among
//! N2(j) with probability q = K / (N - 1): S ~ Binomial(K, q), fixed by N alone (an a-contrario
//! null). Correct matches: S ~ Binomial(K, p), with p and their fraction fitted to the supports by
//! EM. The evidence of S_j for "correct" over "wrong" is the log-likelihood ratio L(S_j), bounded
//! by ln N in size: the binomials count the K memberships as independent, which they are not (real
//! wrong matches on repeated texture agree with their neighbours, correct ones in sparse regions
//! have few), and unbounded they overstate it (on real SIFT pairs, adelaide_static, the binomials
//! give L = 4-30 at supports 3-8 where the ground truth's ratio is -0.3-3.3; BENCHMARKS.md). The
//! odds e^L_j enter each motion's inlier-outlier mixture ([`super::inliers`]), where they weigh
//! only the wrong matches among a motion's outliers (not the other motions' points).

use crate::two_view::neighbours::JointNeighbours;
use crate::two_view::neighbours::View;
use crate::two_view::problem::Problem;
use rayon::prelude::*;

/// Neighbours per view (K).
pub const NEIGHBOURS: usize = 8;

/// EM iterations at most (each O(K)); the fit settles in a few dozen.
const ITERATIONS: usize = 200;

/// Each correspondence's neighbourhood support and the evidence it gives.
#[derive(Debug, Clone)]
pub struct Coherence {
    /// S_j of every point.
    support: Vec<usize>,
    /// e^L(s) for s = 0..=K (all 1: no evidence).
    odds: Vec<f64>,
}

impl Coherence {
    /// The supports of the points of `problem` and the evidence they give. No evidence (every
    /// L = 0) when the neighbourhoods cover half the points or more (q >= 1/2, N <= 2K + 1: the
    /// null and the correct matches cannot be told apart).
    pub fn new(problem: &Problem) -> Self {
        let n = problem.len();
        if n <= 2 * NEIGHBOURS + 1 {
            return Self::neutral(n);
        }
        let (one, two) = (
            JointNeighbours::in_one_view(problem, View::First),
            JointNeighbours::in_one_view(problem, View::Second),
        );
        // Each point alone, on the thread pool, in point order.
        let support: Vec<usize> = (0..n)
            .into_par_iter()
            .map(|j| {
                let near2 = two.nearest(j, NEIGHBOURS, false);
                one.nearest(j, NEIGHBOURS, false)
                    .iter()
                    .filter(|k| near2.contains(k))
                    .count()
            })
            .collect();
        let odds = log_odds(&support, n).iter().map(|l| l.exp()).collect();
        Self { support, odds }
    }

    /// No evidence for any of `points` points.
    pub fn neutral(points: usize) -> Self {
        Self {
            support: vec![0; points],
            odds: vec![1.0; NEIGHBOURS + 1],
        }
    }

    /// The support S_j of every point j.
    pub fn supports(&self) -> &[usize] {
        &self.support
    }

    /// e^L(s) of each support level s = 0..=K.
    pub fn odds_by_level(&self) -> &[f64] {
        &self.odds
    }

    /// e^L(S_j): point j's odds of being a correct match rather than a wrong one, from its support.
    pub fn odds(&self, j: usize) -> f64 {
        self.odds[self.support[j]]
    }
}

/// ln Binomial(s; k, p), without the binomial coefficient (it cancels in every ratio here).
fn log_binomial(s: usize, k: usize, p: f64) -> f64 {
    s as f64 * p.ln() + (k - s) as f64 * (1.0 - p).ln()
}

/// L(s) for s = 0..=K from the supports of N points: EM for the correct matches' fraction and p
/// (p > q), the wrong matches at the null q = K / (N - 1); bounded by ln N.
fn log_odds(support: &[usize], n: usize) -> Vec<f64> {
    let k = NEIGHBOURS;
    let q = k as f64 / (n - 1) as f64;
    let mut count = vec![0.0; k + 1];
    for &s in support {
        count[s] += 1.0;
    }
    let wrong: Vec<f64> = (0..=k).map(|s| log_binomial(s, k, q)).collect();
    let (mut fraction, mut p) = (0.5, 0.5_f64.max(q));
    for _ in 0..ITERATIONS {
        let (mut sr, mut srs) = (0.0, 0.0);
        for s in 0..=k {
            let c = fraction * log_binomial(s, k, p).exp();
            let w = (1.0 - fraction) * wrong[s].exp();
            let r = if c + w > 0.0 { c / (c + w) } else { 0.0 };
            sr += count[s] * r;
            srs += count[s] * r * s as f64;
        }
        let next_fraction = sr / support.len() as f64;
        let next_p = if sr > 0.0 { srs / (k as f64 * sr) } else { q };
        let next_p = next_p.clamp(q, 1.0 - 1e-9);
        let settled = (next_p - p).abs() <= 1e-12 && (next_fraction - fraction).abs() <= 1e-12;
        (fraction, p) = (next_fraction, next_p);
        if settled {
            break;
        }
    }
    let bound = (n as f64).ln();
    (0..=k)
        .map(|s| (log_binomial(s, k, p) - wrong[s]).clamp(-bound, bound))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Contaminated, Layout, OutlierKind, SceneSpec};
    use crate::two_view::input::TwoViewInput;

    /// A synthetic scene with a fraction of its matches re-paired, and which are wrong.
    fn scene(outliers: f64, layout: Layout, seed: u64) -> (Problem, Vec<bool>) {
        let spec = SceneSpec {
            seed,
            noise_px: 0.5,
            layout,
            ..SceneSpec::default()
        };
        let data = Contaminated::generate(&spec, outliers, OutlierKind::Repaired);
        let p = Problem::new(&TwoViewInput {
            x1: data.x1,
            x2: data.x2,
        })
        .unwrap();
        (p, data.outlier)
    }

    #[test]
    fn wrong_matches_have_negative_evidence_and_correct_ones_positive() {
        for (seed, layout) in [Layout::Regions, Layout::Interleaved]
            .into_iter()
            .enumerate()
        {
            let (p, wrong) = scene(0.5, layout, seed as u64);
            let c = Coherence::new(&p);
            let mean = |w: bool| {
                let v: Vec<f64> = (0..p.len())
                    .filter(|&j| wrong[j] == w)
                    .map(|j| c.odds(j).ln())
                    .collect();
                v.iter().sum::<f64>() / v.len() as f64
            };
            let (bad, good) = (mean(true), mean(false));
            assert!(
                bad < -1.0 && good > 1.0,
                "seed {seed}: wrong {bad}, correct {good}"
            );
            // L is bounded by ln N.
            let bound = (p.len() as f64).ln();
            let levels = c.odds_by_level();
            assert!(levels.iter().all(|o| o.ln().abs() <= bound + 1e-12));
        }
    }

    #[test]
    fn small_problems_give_no_evidence() {
        let (p, _) = scene(0.0, Layout::Regions, 0);
        // Up to 2K + 1 points (q >= 1/2) no evidence; from 2K + 2 on, some.
        let first = |n: usize| p.subset(&(0..n).collect::<Vec<_>>()).unwrap();
        let few = first(2 * NEIGHBOURS + 1);
        let c = Coherence::new(&few);
        assert_eq!(c.supports().len(), few.len());
        assert!((0..few.len()).all(|j| c.odds(j) == 1.0));
        let more = Coherence::new(&first(2 * NEIGHBOURS + 2));
        assert!(more.odds_by_level().iter().any(|&o| o != 1.0));
    }

    #[test]
    fn the_fit_recovers_the_binomials_it_is_given() {
        // Supports drawn exactly in the proportions of 60 % Binomial(8, 0.5) and 40 % of the null.
        let n = 1001;
        let q = NEIGHBOURS as f64 / (n - 1) as f64;
        let pmf = |s: usize, p: f64| {
            let c = (0..s).fold(1.0, |c, i| c * (NEIGHBOURS - i) as f64 / (i + 1) as f64);
            c * log_binomial(s, NEIGHBOURS, p).exp()
        };
        let mut support = Vec::new();
        for s in 0..=NEIGHBOURS {
            let m = (0.6 * pmf(s, 0.5) + 0.4 * pmf(s, q)) * n as f64;
            support.extend(std::iter::repeat_n(s, m.round() as usize));
        }
        let l = log_odds(&support, n);
        let bound = (n as f64).ln();
        for (s, &got) in l.iter().enumerate() {
            let want = (log_binomial(s, NEIGHBOURS, 0.5) - log_binomial(s, NEIGHBOURS, q))
                .clamp(-bound, bound);
            assert!((got - want).abs() < 0.15, "s {s}: {got} against {want}");
        }
    }
}
