//! Shared by the stages (scores hypotheses, sets scales, tests motions).
//!
//! A-contrario significance of one fundamental matrix (AC-RANSAC / ORSA: Moisan and Stival, IJCV
//! 2004; Moisan, Moulon and Monasse, IPOL 2012). No inlier threshold is given: for a hypothesis F and
//! the sorted Sampson distances r_(1) <= ... <= r_(N) of N correspondences to it, the number of false
//! alarms of "the k nearest are inliers" is
//!   NFA(k) = N_models (N - s) C(N, k) C(k, s) alpha(r_(k))^(k - s),
//! the expected number of equally good hypotheses if the correspondences were random (s = 7 points
//! per sample, up to 3 models per sample). alpha(eps) is the chance that a random correspondence lies
//! within eps of the epipolar variety: a band of half-width sqrt 2 eps about an epipolar line that
//! crosses the image, 2 sqrt 2 eps D / A for the image's diagonal D and area A (of the bounding box
//! of the points; the geometric mean over the two views). The best k gives both the inlier set and its scale r_(k); a hypothesis with
//! NFA < 1 is meaningful, and the smaller the better. Scales are bounded by 1 % of the diagonal.

use crate::geometry::estimator::{Estimator, SevenPoint};
use crate::stats;
use crate::two_view::problem::Problem;
use nalgebra::{Matrix3, Vector2};

/// Correspondences in a minimal sample (the 7-point algorithm, whose hypotheses the search scores).
pub const SAMPLE: usize = SevenPoint::SAMPLE_SIZE;

/// Most models one sample yields (the 7-point cubic's real roots).
const MODELS_PER_SAMPLE: f64 = 3.0;

/// Largest inlier scale considered, as a fraction of the image diagonal (as AC-RANSAC bounds its
/// precision): beyond about 1 % of the image the uniform background no longer describes real
/// correspondences (they cluster, so a wide band around a line holds more than its share of them),
/// and a coarse model of everything would look meaningful.
const MAX_SCALE: f64 = 0.01;

/// Smallest residual (px) the background model distinguishes: exact data have residuals at rounding
/// level, and log alpha must stay finite.
const MIN_EPS_PX: f64 = 1e-12;

/// The background model of a problem: log alpha(eps) = log eps + `log_density`.
#[derive(Debug, Clone)]
pub struct Background {
    log_density: f64,
    max_scale_px: f64,
    /// ln k! for k = 0..=N.
    log_factorial: Vec<f64>,
}

/// How meaningful a hypothesis is on a set of correspondences.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Significance {
    /// log10 NFA at the best k (below 0: meaningful).
    pub log10_nfa: f64,
    /// The best k: correspondences within `scale_px`.
    pub inliers: usize,
    /// r_(k), px: the inlier threshold the data chose.
    pub scale_px: f64,
}

impl Significance {
    /// Nothing significant (fewer correspondences than a sample).
    pub const NONE: Significance = Significance {
        log10_nfa: f64::INFINITY,
        inliers: 0,
        scale_px: 0.0,
    };

    /// Whether the hypothesis is meaningful (NFA < 1).
    pub fn is_meaningful(&self) -> bool {
        self.log10_nfa < 0.0
    }
}

impl Background {
    /// The background of a problem with up to `points` correspondences tested at once.
    pub fn new(problem: &Problem, points: usize) -> Self {
        // Both views' extents, so that swapping the views changes nothing.
        let ((d1, a1), (d2, a2)) = (extent(&problem.x1), extent(&problem.x2));
        let (d, a) = ((d1 * d2).sqrt(), (a1 * a2).sqrt());
        let log_density = (2.0 * std::f64::consts::SQRT_2 * d / a).ln();
        let mut log_factorial = Vec::with_capacity(points + 1);
        let mut acc = 0.0;
        log_factorial.push(0.0);
        for k in 1..=points {
            acc += (k as f64).ln();
            log_factorial.push(acc);
        }
        Self {
            log_density,
            max_scale_px: MAX_SCALE * d,
            log_factorial,
        }
    }

    /// The same background with scales at most `px` (for a search of structure finer than a
    /// motion already found).
    pub fn finer_than(&self, px: f64) -> Self {
        Self {
            max_scale_px: self.max_scale_px.min(px),
            ..self.clone()
        }
    }

    /// The largest inlier scale (px) the background describes (1 % of the image diagonal).
    pub fn max_scale_px(&self) -> f64 {
        self.max_scale_px
    }

    /// The background's density (per px) of Sampson distances near 0: alpha(eps) / eps.
    pub fn density_per_px(&self) -> f64 {
        self.log_density.exp()
    }

    fn log_choose(&self, n: usize, k: usize) -> f64 {
        self.log_factorial[n] - self.log_factorial[k] - self.log_factorial[n - k]
    }

    /// ln alpha(eps), at most 0.
    fn log_alpha(&self, eps: f64) -> f64 {
        (eps.max(MIN_EPS_PX).ln() + self.log_density).min(0.0)
    }

    /// The significance of residuals `r` (px, any order). `r` is reordered: the residuals within the
    /// largest scale first, sorted (a sorted `r` stays sorted). `r.len()` must not exceed the `points`
    /// the background was made for.
    pub fn significance(&self, r: &mut [f64]) -> Significance {
        self.best_k(r, |_, _| true)
    }

    /// The bounds that decide, without its logarithms, whether a hypothesis on `n` residuals is more
    /// meaningful than `log10_nfa` ([`Self::significance_below`]).
    pub fn below(&self, n: usize, log10_nfa: f64) -> Below {
        let n = n.min(self.log_factorial.len() - 1);
        let target = log10_nfa * std::f64::consts::LN_10;
        let base = (MODELS_PER_SAMPLE * n.saturating_sub(SAMPLE) as f64).ln();
        let eps = (0..=n)
            .map(|k| {
                if k <= SAMPLE || !target.is_finite() {
                    return f64::INFINITY;
                }
                // NFA(k) < target needs log alpha(r_(k)) below `need`; log alpha is at most 0, so a
                // need above 0 (less a margin) holds for any residual.
                let fixed = base + self.log_choose(n, k) + self.log_choose(k, SAMPLE);
                let need = (target - fixed) / (k - SAMPLE) as f64;
                if need >= -BELOW_MARGIN {
                    f64::INFINITY
                } else {
                    (need + BELOW_MARGIN - self.log_density).exp()
                }
            })
            .collect();
        Below { log10_nfa, eps }
    }

    /// [`Self::significance`] of `r` when its log10 NFA is below `below`'s (the same value bit for
    /// bit), None otherwise. A k whose residual r_(k) is at least `below`'s bound for k cannot give
    /// an NFA below it (by a margin far above rounding), so its logarithm is not taken: the NFA is
    /// computed only at the k that could win. `below` must be made for `r.len()` residuals.
    pub fn significance_below(&self, r: &mut [f64], below: &Below) -> Option<Significance> {
        let s = self.best_k(r, |k, eps| eps < below.eps[k]);
        (s.log10_nfa < below.log10_nfa).then_some(s)
    }

    /// The best k among those `consider(k, r_(k))` accepts (see [`Self::significance`]).
    #[inline(always)]
    fn best_k(&self, r: &mut [f64], consider: impl Fn(usize, f64) -> bool) -> Significance {
        let n = r.len().min(self.log_factorial.len() - 1);
        if n <= SAMPLE {
            return Significance::NONE;
        }
        // Only the residuals within the largest scale are ever read, in order: sort just those.
        let mut within = 0;
        for k in 0..r.len() {
            if r[k] <= self.max_scale_px {
                r.swap(k, within);
                within += 1;
            }
        }
        stats::sort_total(&mut r[..within]);
        let base = (MODELS_PER_SAMPLE * (n - SAMPLE) as f64).ln();
        let mut best = Significance::NONE;
        let mut best_ln = f64::INFINITY;
        for k in SAMPLE + 1..=n {
            let eps = r[k - 1];
            if !(eps <= self.max_scale_px) {
                break;
            }
            if !consider(k, eps) {
                continue;
            }
            let ln_nfa = base
                + self.log_choose(n, k)
                + self.log_choose(k, SAMPLE)
                + (k - SAMPLE) as f64 * self.log_alpha(eps);
            if ln_nfa < best_ln {
                best_ln = ln_nfa;
                best = Significance {
                    log10_nfa: ln_nfa / std::f64::consts::LN_10,
                    inliers: k,
                    scale_px: eps,
                };
            }
        }
        best
    }

    /// The significance of F on the correspondences `subset` of the problem.
    pub fn of(&self, problem: &Problem, f: &Matrix3<f64>, subset: &[usize]) -> Significance {
        let mut r = problem.sampson_of(f, subset);
        self.significance(&mut r)
    }
}

/// The margin (in log alpha, per inlier beyond the sample) by which [`Below`]'s bounds keep clear of
/// the NFA they test: a k skipped has NFA at least the bound's times e^(margin (k - 7)), far beyond
/// the rounding of the logarithms summed.
const BELOW_MARGIN: f64 = 1e-9;

/// For one number of residuals and one log10 NFA to beat, the residual r_(k) at or above which k
/// cannot beat it (infinite where any residual might; see [`Background::below`]).
#[derive(Debug, Clone)]
pub struct Below {
    /// The log10 NFA to beat.
    log10_nfa: f64,
    /// The bound of each k = 0..=n.
    eps: Vec<f64>,
}

/// Diagonal and area (at least 1 px a side) of the rectangle with the points' second moments: W x H
/// with W^2 / 12 and H^2 / 12 the eigenvalues of their covariance (exact for points uniform in a
/// rectangle; unlike a bounding box, unchanged by a rotation of the image).
fn extent(points: &[Vector2<f64>]) -> (f64, f64) {
    let count = points.len().max(1) as f64;
    let mean = points.iter().fold(Vector2::zeros(), |a, p| a + p) / count;
    let cov = points.iter().fold(nalgebra::Matrix2::zeros(), |a, p| {
        let d = p - mean;
        a + d * d.transpose()
    }) / count;
    let (tr, det) = (cov.trace(), cov.determinant());
    let disc = (0.25 * tr * tr - det).max(0.0).sqrt();
    let side = |lambda: f64| {
        let s = (12.0 * lambda.max(0.0)).sqrt();
        if s.is_finite() {
            s.max(1.0)
        } else {
            1.0
        }
    };
    let (w, h) = (side(0.5 * tr + disc), side(0.5 * tr - disc));
    ((w * w + h * h).sqrt(), w * h)
}

/// A wrong match's term in [`energy`]: 2 ln(sqrt(2 / pi) / p), p the background's density per px.
pub(crate) fn wrong_match_cost(background: &Background) -> f64 {
    crate::two_view::noise::half_normal_log_ratio(background.density_per_px())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Contaminated, Layout, OutlierKind, SceneSpec};
    use crate::two_view::input::TwoViewInput;

    fn problem(x1: &[Vector2<f64>], x2: &[Vector2<f64>]) -> Problem {
        Problem::new(&TwoViewInput {
            x1: x1.to_vec(),
            x2: x2.to_vec(),
        })
        .unwrap()
    }

    #[test]
    fn the_true_motion_is_meaningful_and_its_scale_separates_the_outliers() {
        let spec = SceneSpec {
            motions: 1,
            points_per_motion: 150,
            noise_px: 0.5,
            seed: 2,
            layout: Layout::Interleaved,
            ..SceneSpec::default()
        };
        let data = Contaminated::generate(&spec, 0.5, OutlierKind::Repaired);
        let p = problem(&data.x1, &data.x2);
        let all: Vec<usize> = (0..p.len()).collect();
        let bg = Background::new(&p, p.len());
        let s = bg.of(&p, &data.scene.fundamentals[0], &all);
        assert!(s.is_meaningful(), "{s:?}");
        // 150 inliers at 0.5 px: the chosen scale is a few sigma, and it keeps nearly every inlier.
        assert!(s.scale_px > 0.5 && s.scale_px < 4.0, "{s:?}");
        assert!(s.inliers >= 140 && s.inliers <= 175, "{s:?}");
    }

    /// The bounded significance is the significance whenever it is below the bound, and None
    /// otherwise: on residuals from hypotheses near and far from the truth (many tied at the
    /// bound's own scale), against bounds just above, at and just below each one's own NFA, and
    /// against the NFA of others.
    #[test]
    fn the_bounded_significance_is_the_significance_below_the_bound() {
        use rand::{Rng, SeedableRng};
        let spec = SceneSpec {
            motions: 1,
            points_per_motion: 150,
            noise_px: 0.5,
            seed: 4,
            ..SceneSpec::default()
        };
        let data = Contaminated::generate(&spec, 0.4, OutlierKind::Repaired);
        let p = problem(&data.x1, &data.x2);
        let all: Vec<usize> = (0..p.len()).collect();
        let bg = Background::new(&p, p.len());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let truth = data.scene.fundamentals[0];
        let residuals: Vec<Vec<f64>> = (0..60)
            .map(|i| {
                let shake = 1e-4 * (i % 12) as f64 * truth.amax();
                let f = truth + Matrix3::from_fn(|_, _| rng.gen_range(-shake..=shake));
                let mut r = p.sampson_of(&f, &all);
                if i % 5 == 0 {
                    // Ties: a tenth of the residuals equal.
                    r.iter_mut().step_by(10).for_each(|v| *v = 0.75);
                }
                r
            })
            .collect();
        let own: Vec<f64> = residuals
            .iter()
            .map(|r| bg.significance(&mut r.clone()).log10_nfa)
            .collect();
        let (mut below, mut above) = (0, 0);
        for r in &residuals {
            let whole = bg.significance(&mut r.clone());
            let at = whole.log10_nfa;
            let bounds = [at + 1e-6, at, at - 1e-6, at + 1.0, at - 1.0];
            for bound in bounds.into_iter().chain(own.iter().copied()) {
                let bar = bg.below(r.len(), bound);
                match bg.significance_below(&mut r.clone(), &bar) {
                    Some(s) => {
                        assert_eq!(s, whole, "bound {bound}");
                        assert!(s.log10_nfa < bound);
                        below += 1;
                    }
                    None => {
                        assert!(!(whole.log10_nfa < bound), "{whole:?} against {bound}");
                        above += 1;
                    }
                }
            }
        }
        assert!(below > 100 && above > 100, "{below} below, {above} above");
    }

    #[test]
    fn a_random_f_is_not_meaningful() {
        let spec = SceneSpec {
            motions: 1,
            points_per_motion: 200,
            noise_px: 0.5,
            seed: 3,
            ..SceneSpec::default()
        };
        let data = Contaminated::generate(&spec, 0.0, OutlierKind::Repaired);
        let p = problem(&data.x1, &data.x2);
        let all: Vec<usize> = (0..p.len()).collect();
        let bg = Background::new(&p, p.len());
        let wrong = Matrix3::new(0.0, -1e-3, 0.2, 1e-3, 0.0, -0.5, -0.3, 0.4, 0.01);
        assert!(!bg.of(&p, &wrong, &all).is_meaningful());
    }

    #[test]
    fn exact_inliers_give_a_rounding_level_scale() {
        let spec = SceneSpec {
            motions: 1,
            points_per_motion: 60,
            seed: 4,
            ..SceneSpec::default()
        };
        let data = Contaminated::generate(&spec, 0.3, OutlierKind::Repaired);
        let p = problem(&data.x1, &data.x2);
        let all: Vec<usize> = (0..p.len()).collect();
        let s = Background::new(&p, p.len()).of(&p, &data.scene.fundamentals[0], &all);
        assert_eq!(s.inliers, 60);
        assert!(s.scale_px < 1e-6, "{s:?}");
    }
}
