//! Stage 5 of the two-view pipeline, labelling: each motion's inlier-outlier mixture.
//!
//! Which correspondences a motion explains. Its own points' Sampson distances r are modelled as a
//! mixture of inliers and wrong matches, f(r) = w g(r) + (1 - w) p, the wrong matches uniform with
//! the density p of the a-contrario background (a random correspondence falls within r of the
//! epipolar variety with probability about p r). EM from the a-contrario start fits w and the
//! inliers' scale by maximum likelihood (as in MLESAC, Torr and Zisserman 2000), and a point is an
//! inlier when the inlier term is the larger: the Bayes threshold. Two inlier models:
//!
//! - half-normal, g(r) = N+(r; sigma): the threshold is sigma sqrt(2 ln(w sqrt(2 / pi) / ((1 - w)
//!   p sigma))), about 6 sigma on clean data (w = 1 - 1e-6) and 3 sigma with many wrong matches;
//! - spread: the half-normal's sigma uniform over (0, S], as in MAGSAC++'s sigma-marginalisation
//!   (Barath et al., CVPR 2020): g(r) = sqrt(2 / pi) E1(r^2 / 2 S^2) / (2 S), E1 the exponential
//!   integral. Real matches mix well-localised points with a heavier tail (on real SIFT pairs the
//!   inliers' 90th percentile distance is 3-6 times their median; a half-normal's is 2.4 times), and
//!   a half-normal fitted to them sets its threshold inside that tail.
//!
//! With the spread model allowed, the more likely model is kept (both have two parameters), if its
//! threshold is the wider.
//!
//! Each point may bring its odds o_j of being a correct match rather than a wrong one from other
//! evidence (its neighbours' agreement, [`super::coherence`]). The points a motion does not explain
//! are then of two kinds: wrong matches (a fraction phi of them), whose density there is p / o_j,
//! and correct matches of other motions, p. So the outlier term at point j is (1 - w) p (phi / o_j +
//! 1 - phi), and EM fits phi with w and the scale: where every unexplained point is another
//! motion's (clean data) phi is 0 and the odds change nothing; where they are all wrong matches, a
//! well-supported point gets a wider threshold and an isolated one a narrower
//! ([`Mixture::threshold_px_at`]).

use crate::two_view::labelling::exp_integral::{
    exp_integral, exp_integral_and_ratio, EXP_UNDERFLOW,
};
use crate::two_view::noise::noise_sigma;

/// EM iterations (each O(points)); the fit settles in a few.
const ITERATIONS: usize = 30;

/// The inlier weight is kept within [W_MIN, 1 - W_MIN].
const W_MIN: f64 = 1e-6;

/// A fitted mixture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixture {
    /// Inlier weight w.
    pub weight: f64,
    /// The inliers' RMS distance (px): sigma for half-normal inliers, S / sqrt(3) for spread ones.
    pub sigma_px: f64,
    /// The Bayes threshold (px) at odds 1: the inliers of a point whose other evidence says nothing
    /// are within it ([`Mixture::threshold_px_at`] for other odds).
    pub threshold_px: f64,
    /// Whether the inliers' scale is spread over (0, S] (else one half-normal sigma).
    pub spread: bool,
    /// Of the points the motion does not explain, the fraction of wrong matches phi (the rest are
    /// other motions' points); 1 when no odds were given. With every odds 1 the two kinds cannot be
    /// told apart and phi keeps its start, 1/2, without effect (the outlier density is p either way).
    pub wrong: f64,
    /// The fitted inlier model.
    model: Inliers,
    /// The outliers' density (per px) at odds 1.
    density: f64,
}

impl Mixture {
    /// The Bayes threshold (px) of a point whose odds of being a correct match rather than a wrong
    /// one, from evidence other than its distance, are `odds` (1: `threshold_px`).
    pub fn threshold_px_at(&self, odds: f64) -> f64 {
        threshold(
            self.model,
            self.weight,
            self.density * outlier_factor(self.wrong, odds),
        )
    }
}

/// The outlier density's factor at a point of odds `odds` when a fraction `wrong` of the outliers
/// are wrong matches: phi / o + 1 - phi.
fn outlier_factor(wrong: f64, odds: f64) -> f64 {
    wrong / odds + (1.0 - wrong)
}

/// The inlier model of a mixture.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Inliers {
    /// Half-normal with this sigma (px).
    HalfNormal(f64),
    /// The half-normal's sigma uniform over (0, S], S in px.
    Spread(f64),
}

impl Inliers {
    /// The density (per px) at distance d.
    fn density(self, d: f64) -> f64 {
        match self {
            Inliers::HalfNormal(sigma) => {
                let z = d / sigma;
                (2.0 / std::f64::consts::PI).sqrt() / sigma * (-0.5 * z * z).exp()
            }
            Inliers::Spread(s) => {
                (2.0 / std::f64::consts::PI).sqrt() * exp_integral(d * d / (2.0 * s * s))
                    / (2.0 * s)
            }
        }
    }

    /// [`Self::density`] at distance d, and the factor u(d) of one fixed-point step of the likelihood
    /// equation of the scale, sum_j q_j (u(d_j) - 1) = 0: scale^2 <- scale^2 x the weighted mean of
    /// u. For the half-normal u = d^2 / sigma^2 (the step is then exact: sigma^2 = the weighted mean
    /// of d^2); for spread inliers u = 2 e^-x / E1(x), x = d^2 / 2 S^2, from the same E1 as the
    /// density (the EM's inner loop needs both).
    fn density_and_step(self, d: f64) -> (f64, f64) {
        match self {
            Inliers::HalfNormal(sigma) => (self.density(d), (d / sigma).powi(2)),
            Inliers::Spread(s) => {
                let x = d * d / (2.0 * s * s);
                if x > EXP_UNDERFLOW {
                    // e^-x is 0 here, so is the density: the step is never weighted.
                    return (0.0, 0.0);
                }
                let (e1, ratio) = exp_integral_and_ratio(x);
                (
                    (2.0 / std::f64::consts::PI).sqrt() * e1 / (2.0 * s),
                    2.0 * ratio,
                )
            }
        }
    }

    /// The scale parameter (sigma or S).
    fn scale(self) -> f64 {
        match self {
            Inliers::HalfNormal(v) | Inliers::Spread(v) => v,
        }
    }

    /// The same model at another scale.
    fn with_scale(self, v: f64) -> Self {
        match self {
            Inliers::HalfNormal(_) => Inliers::HalfNormal(v),
            Inliers::Spread(_) => Inliers::Spread(v),
        }
    }
}

/// Fit the mixture to residuals `r` (px) with background density `density` (per px); with `odds`
/// (indexed like `r`: point j's odds of being a correct match rather than a wrong one, from other
/// evidence) the outlier density at point j is p (phi / odds[j] + 1 - phi), phi fitted too; from the
/// start (`sigma0`: the inliers' RMS distance, `w0`), with half-normal inliers; with `spread =
/// Some(cap)`, also with spread inliers, which are kept when they are the more likely (both models
/// have two parameters) and their threshold is the wider. S is free (the maximum-likelihood S, at
/// least the half-normal's floor): capping it at the a-contrario scale, which on real matches sits
/// at the inliers' well-localised core, cut their tail (adelaide_static 3.73 against 3.33 %,
/// BENCHMARKS.md). `cap` (px) bounds the threshold the caller uses: where the half-normal's
/// threshold already reaches it, the spread model, kept only if wider, could not change that
/// threshold and is not fitted.
pub fn fit(
    r: &[f64],
    odds: Option<&[f64]>,
    density: f64,
    sigma0: f64,
    w0: f64,
    spread: Option<f64>,
) -> Mixture {
    debug_assert!(odds.is_none_or(|o| o.len() == r.len()));
    // Each point's distance and odds.
    let points: Vec<(f64, f64)> = r
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .map(|(j, &v)| (v, odds.map_or(1.0, |o| o[j])))
        .collect();
    let floor = noise_sigma(&[]);
    let sigma0 = sigma0.max(floor);
    let fitted = em(
        &points,
        density,
        odds.is_some(),
        Inliers::HalfNormal(sigma0),
        w0,
        (floor, f64::INFINITY),
    );
    let mut mixture = Mixture {
        weight: fitted.weight,
        sigma_px: fitted.model.scale(),
        threshold_px: threshold(fitted.model, fitted.weight, density),
        spread: false,
        wrong: fitted.wrong,
        model: fitted.model,
        density,
    };
    if spread.is_some_and(|cap| mixture.threshold_px < cap) {
        // S of spread inliers whose RMS distance is the half-normal's floor.
        let least = 3f64.sqrt() * floor;
        let start = Inliers::Spread((3f64.sqrt() * sigma0).max(least));
        let spread = em(
            &points,
            density,
            odds.is_some(),
            start,
            w0,
            (least, f64::INFINITY),
        );
        let t = threshold(spread.model, spread.weight, density);
        if spread.loglik > fitted.loglik && t > mixture.threshold_px {
            mixture = Mixture {
                weight: spread.weight,
                sigma_px: spread.model.scale() / 3f64.sqrt(),
                threshold_px: t,
                spread: true,
                wrong: spread.wrong,
                model: spread.model,
                density,
            };
        }
    }
    mixture
}

/// What [`em`] fits.
struct Fitted {
    model: Inliers,
    weight: f64,
    /// phi (1 when not fitted).
    wrong: f64,
    /// The log-likelihood of the distances under the mixture.
    loglik: f64,
}

/// EM for the weight and the scale of `model` (started there and at `w0`; the scale kept within
/// `bounds`), and with `split` the wrong matches' fraction phi of the outliers (from 1/2), on
/// `points` (distance, odds) with outlier density `density` at odds 1.
fn em(
    points: &[(f64, f64)],
    density: f64,
    split: bool,
    mut model: Inliers,
    w0: f64,
    bounds: (f64, f64),
) -> Fitted {
    let mut w = w0.clamp(W_MIN, 1.0 - W_MIN);
    let mut wrong = if split { 0.5 } else { 1.0 };
    let outlier = |wrong: f64, odds: f64| density * outlier_factor(wrong, odds);
    for _ in 0..ITERATIONS {
        let (mut sw, mut swu, mut s_wrong, mut s_rest) = (0.0, 0.0, 0.0, 0.0);
        for &(d, odds) in points {
            let (g, u) = model.density_and_step(d);
            // phi / o, the wrong-match term of `outlier_factor` (computed once for both uses).
            let bad = wrong / odds;
            let q = responsibility(w * g, (1.0 - w) * (density * (bad + (1.0 - wrong))));
            sw += q;
            swu += q * u;
            if split {
                // The outlier's share that is a wrong match.
                let share = bad / (bad + 1.0 - wrong);
                s_wrong += (1.0 - q) * share;
                s_rest += (1.0 - q) * (1.0 - share);
            }
        }
        if !(sw > 0.0) {
            break;
        }
        let scale = model.scale();
        let next = (scale * (swu / sw).sqrt()).clamp(bounds.0, bounds.1);
        let next_w = (sw / points.len() as f64).clamp(W_MIN, 1.0 - W_MIN);
        let next_wrong = if split && s_wrong + s_rest > 0.0 {
            s_wrong / (s_wrong + s_rest)
        } else {
            wrong
        };
        let settled = (next - scale).abs() <= 1e-9 * scale
            && (next_w - w).abs() <= 1e-9
            && (next_wrong - wrong).abs() <= 1e-9;
        (model, w, wrong) = (model.with_scale(next), next_w, next_wrong);
        if settled {
            break;
        }
    }
    let loglik = points
        .iter()
        .map(|&(d, odds)| (w * model.density(d) + (1.0 - w) * outlier(wrong, odds)).ln())
        .sum();
    Fitted {
        model,
        weight: w,
        wrong,
        loglik,
    }
}

/// Posterior probability that a point is an inlier, from the two weighted densities there.
fn responsibility(inlier: f64, outlier: f64) -> f64 {
    if inlier.is_infinite() {
        1.0
    } else if inlier + outlier > 0.0 {
        inlier / (inlier + outlier)
    } else {
        0.0
    }
}

/// Where the two terms of the mixture are equal (0 when the background wins everywhere; the
/// inlier density falls with the distance): in closed form for the half-normal, by bisection for
/// spread inliers (whose density is infinite at 0, so there is always such a distance).
fn threshold(model: Inliers, w: f64, density: f64) -> f64 {
    let outlier = (1.0 - w) * density;
    let s = match model {
        Inliers::HalfNormal(sigma) => {
            let ratio = w * (2.0 / std::f64::consts::PI).sqrt() / (outlier * sigma);
            return if ratio > 1.0 {
                sigma * (2.0 * ratio.ln()).sqrt()
            } else {
                0.0
            };
        }
        Inliers::Spread(s) => s,
    };
    let inside = |d: f64| w * model.density(d) > outlier;
    // The density is below sqrt(2 / pi) e^-x / (2 S x), x = d^2 / 2 S^2: beyond 40 S below any
    // representable background.
    let (mut lo, mut hi) = (0.0, 40.0 * s);
    if inside(hi) {
        return hi;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if inside(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * hi {
            break;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    /// `inliers` half-normal distances with sigma 0.5 and `outliers` uniform on [0, 200) px.
    fn sample(inliers: usize, outliers: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let normal = Normal::new(0.0f64, 0.5).unwrap();
        let mut r: Vec<f64> = (0..inliers)
            .map(|_| normal.sample(&mut rng).abs())
            .collect();
        r.extend((0..outliers).map(|_| rng.gen_range(0.0..200.0)));
        r
    }

    #[test]
    fn recovers_the_noise_and_weight_of_a_contaminated_sample() {
        // Uniform on [0, 200) px: density 1/200 per px.
        let m = fit(&sample(400, 600, 1), None, 1.0 / 200.0, 0.3, 0.2, None);
        assert!((m.sigma_px - 0.5).abs() < 0.05, "{m:?}");
        assert!((m.weight - 0.4).abs() < 0.03, "{m:?}");
        // Where the inlier term falls below the background: between 3 and 4.5 sigma here.
        assert!(m.threshold_px > 1.5 && m.threshold_px < 2.25, "{m:?}");
    }

    #[test]
    fn half_normal_inliers_keep_the_half_normal_model() {
        let light = fit(&sample(400, 600, 1), None, 1.0 / 200.0, 0.3, 0.2, None);
        let either = fit(
            &sample(400, 600, 1),
            None,
            1.0 / 200.0,
            0.3,
            0.2,
            Some(f64::INFINITY),
        );
        assert!(!either.spread, "{either:?}");
        assert_eq!(either, light);
    }

    #[test]
    fn spread_inliers_get_the_spread_model_and_a_wider_threshold() {
        // 400 inliers, each half-normal with its own sigma uniform on (0, 1] px, and 600 wrong
        // matches uniform on [0, 200) px.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let inliers: Vec<f64> = (0..400)
            .map(|_| {
                let sigma: f64 = rng.gen_range(1e-9..1.0);
                Normal::new(0.0, sigma).unwrap().sample(&mut rng).abs()
            })
            .collect();
        let mut r = inliers.clone();
        r.extend((0..600).map(|_| rng.gen_range(0.0..200.0)));
        let light = fit(&r, None, 1.0 / 200.0, 0.3, 0.2, None);
        let either = fit(&r, None, 1.0 / 200.0, 0.3, 0.2, Some(f64::INFINITY));
        assert!(either.spread, "{either:?}");
        assert!((either.weight - 0.4).abs() < 0.03, "{either:?}");
        // S = 1: the RMS distance is 1 / sqrt(3).
        assert!(
            (either.sigma_px - 1.0 / 3f64.sqrt()).abs() < 0.06,
            "{either:?}"
        );
        assert!(
            either.threshold_px > light.threshold_px,
            "{either:?} {light:?}"
        );
        // The true model's Bayes threshold is about 2.3 px, beyond which about 0.3 % of the
        // inliers lie; the half-normal's cuts off more of the tail.
        let missed = |t: f64| inliers.iter().filter(|&&d| d > t).count();
        assert!(
            missed(either.threshold_px) <= 4,
            "{}",
            missed(either.threshold_px)
        );
        assert!(missed(light.threshold_px) > missed(either.threshold_px));
    }

    #[test]
    fn odds_move_the_thresholds_where_the_outliers_are_wrong_matches() {
        // 400 inliers at 0.5 px, 600 wrong matches on [0, 200) px; the wrong matches' odds 1/20 and
        // the inliers' 20 (the evidence of their neighbourhoods), in the same order as the sample.
        let r = sample(400, 600, 1);
        let odds: Vec<f64> = (0..r.len())
            .map(|j| if j < 400 { 20.0 } else { 0.05 })
            .collect();
        let plain = fit(&r, None, 1.0 / 200.0, 0.3, 0.2, None);
        assert_eq!(plain.wrong, 1.0);
        let m = fit(&r, Some(&odds), 1.0 / 200.0, 0.3, 0.2, None);
        assert!((m.sigma_px - 0.5).abs() < 0.05, "{m:?}");
        assert!((m.weight - 0.4).abs() < 0.03, "{m:?}");
        // Every outlier is a wrong match.
        assert!(m.wrong > 0.99, "{m:?}");
        assert_eq!(m.threshold_px_at(1.0), m.threshold_px);
        // Half-normal inliers: t(o)^2 = t(1)^2 - 2 sigma^2 ln(phi / o + 1 - phi).
        for o in [0.05, 0.5, 2.0, 20.0] {
            let factor = m.wrong / o + 1.0 - m.wrong;
            let want = (m.threshold_px.powi(2) - 2.0 * m.sigma_px.powi(2) * factor.ln()).sqrt();
            let got = m.threshold_px_at(o);
            assert!(
                (got - want).abs() <= 1e-9 * want,
                "odds {o}: {got} against {want}"
            );
        }
        assert!(m.threshold_px_at(20.0) > 1.2 * m.threshold_px);
        assert!(m.threshold_px_at(0.05) < 0.8 * m.threshold_px);
    }

    #[test]
    fn phi_is_the_wrong_matches_share_of_the_outliers() {
        // 400 inliers (odds 20); of the 600 outliers 480 wrong matches (odds 1/20) and 120 other
        // motions' points (odds 20): phi about 0.8, and the fitted phi weighs each kind so.
        let r = sample(400, 600, 1);
        let odds: Vec<f64> = (0..r.len())
            .map(|j| if (400..880).contains(&j) { 0.05 } else { 20.0 })
            .collect();
        let m = fit(&r, Some(&odds), 1.0 / 200.0, 0.3, 0.2, None);
        assert!((m.wrong - 0.8).abs() < 0.05, "{m:?}");
        assert!((m.weight - 0.4).abs() < 0.03, "{m:?}");
    }

    #[test]
    fn spread_inliers_thresholds_follow_the_odds() {
        // The spread model's thresholds (by bisection): where the two weighted densities are equal
        // at the odds' outlier density, and rising with the odds.
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut r: Vec<f64> = (0..400)
            .map(|_| {
                let sigma: f64 = rng.gen_range(1e-9..1.0);
                Normal::new(0.0, sigma).unwrap().sample(&mut rng).abs()
            })
            .collect();
        r.extend((0..600).map(|_| rng.gen_range(0.0..200.0)));
        let odds: Vec<f64> = (0..r.len())
            .map(|j| if j < 400 { 20.0 } else { 0.05 })
            .collect();
        let m = fit(&r, Some(&odds), 1.0 / 200.0, 0.3, 0.2, Some(f64::INFINITY));
        assert!(m.spread, "{m:?}");
        let t: Vec<f64> = [0.05, 1.0, 20.0]
            .iter()
            .map(|&o| m.threshold_px_at(o))
            .collect();
        assert!(t[0] < t[1] && t[1] < t[2], "{t:?}");
        for (&o, &t) in [0.05, 1.0, 20.0].iter().zip(&t) {
            let inlier = m.weight * m.model.density(t);
            let outlier = (1.0 - m.weight) * m.density * outlier_factor(m.wrong, o);
            assert!(
                (inlier - outlier).abs() <= 1e-6 * outlier,
                "odds {o}: {inlier} {outlier}"
            );
        }
    }

    #[test]
    fn odds_change_nothing_where_the_outliers_are_other_motions_points() {
        // The 600 outliers are well supported too (correct matches of other motions): phi goes to 0
        // and every point keeps about the threshold it has without odds.
        let r = sample(400, 600, 1);
        let odds = vec![20.0; r.len()];
        let plain = fit(&r, None, 1.0 / 200.0, 0.3, 0.2, None);
        let m = fit(&r, Some(&odds), 1.0 / 200.0, 0.3, 0.2, None);
        assert!(m.wrong < 0.01, "{m:?}");
        assert!((m.threshold_px - plain.threshold_px).abs() < 0.01 * plain.threshold_px);
        let wide = m.threshold_px_at(20.0);
        assert!(
            (wide - plain.threshold_px).abs() < 0.02 * plain.threshold_px,
            "{wide}"
        );
    }

    #[test]
    fn clean_data_get_a_wide_threshold() {
        let m = fit(&sample(500, 0, 2), None, 1.0 / 200.0, 0.4, 0.9, None);
        assert!(m.weight > 0.99, "{m:?}");
        assert!(m.threshold_px > 5.0 * 0.5, "{m:?}");
    }

    #[test]
    fn the_exponential_integral_matches_tabulated_values() {
        // Abramowitz and Stegun, table 5.1.
        for (x, e1) in [
            (0.1, 1.822_923_958_419_39),
            (0.5, 0.559_773_594_776_16),
            (1.0, 0.219_383_934_395_52),
            (2.0, 0.048_900_510_708_06),
            (5.0, 1.148_295_591_275_33e-3),
            (10.0, 4.156_968_929_685_32e-6),
        ] {
            let got = exp_integral(x);
            assert!((got - e1).abs() <= 1e-12 * e1, "E1({x}) = {got}, not {e1}");
        }
    }

    #[test]
    fn the_inlier_density_integrates_to_one_with_mean_square_s2_over_3() {
        // Midpoint rule on (0, 20 S] after the substitution d = S u^2 (the log singularity at 0).
        let s = 0.7;
        let (mut mass, mut second) = (0.0, 0.0);
        let steps = 200_000;
        let top = (20.0f64).sqrt();
        for i in 0..steps {
            let u = (i as f64 + 0.5) * top / steps as f64;
            let d = s * u * u;
            let dd = 2.0 * s * u * top / steps as f64;
            mass += Inliers::Spread(s).density(d) * dd;
            second += d * d * Inliers::Spread(s).density(d) * dd;
        }
        assert!((mass - 1.0).abs() < 1e-6, "{mass}");
        assert!((second - s * s / 3.0).abs() < 1e-6, "{second}");
    }

    #[test]
    fn exact_data_stay_exact() {
        let r = vec![1e-12; 50];
        let m = fit(&r, None, 1.0 / 200.0, 1e-12, 0.9, Some(f64::INFINITY));
        assert!(m.threshold_px > 1e-12 && m.threshold_px < 1e-6, "{m:?}");
    }
}
