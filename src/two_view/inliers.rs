//! Which correspondences a motion explains. Its own points' Sampson distances r are modelled as a
//! mixture of inliers, half-normal with scale sigma, and wrong matches, uniform with the density p of
//! the a-contrario background (a random correspondence falls within r of the epipolar variety with
//! probability about p r): f(r) = w N+(r; sigma) + (1 - w) p. EM from the a-contrario start fits w
//! and sigma (as in MLESAC, Torr and Zisserman 2000), and a point is an inlier when the inlier term
//! is the larger: r below sigma sqrt(2 ln(w sqrt(2 / pi) / ((1 - w) p sigma))). On clean data w tends
//! to 1 and the threshold widens (about 6 sigma at w = 1 - 1e-6), so a heavy noise tail is kept; with
//! many wrong matches it closes in to about 3 sigma.

use super::motions::noise_sigma;

/// EM iterations (each O(points)); the fit settles in a few.
const ITERATIONS: usize = 30;
/// The inlier weight is kept within [W_MIN, 1 - W_MIN].
const W_MIN: f64 = 1e-6;

/// A fitted mixture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixture {
    /// Inlier weight w.
    pub weight: f64,
    /// Inlier noise sigma (px).
    pub sigma_px: f64,
    /// The Bayes threshold (px): inliers are within it.
    pub threshold_px: f64,
}

/// Fit the mixture to residuals `r` (px) with background density `density` (per px), from the
/// start (`sigma0`, `w0`).
pub fn fit(r: &[f64], density: f64, sigma0: f64, w0: f64) -> Mixture {
    let r: Vec<f64> = r.iter().copied().filter(|v| v.is_finite()).collect();
    let floor = noise_sigma(&[]);
    let (mut sigma, mut w) = (sigma0.max(floor), w0.clamp(W_MIN, 1.0 - W_MIN));
    for _ in 0..ITERATIONS {
        let (mut sw, mut swr2) = (0.0, 0.0);
        for &d in &r {
            let q = responsibility(d, sigma, w, density);
            sw += q;
            swr2 += q * d * d;
        }
        if !(sw > 0.0) {
            break;
        }
        let next_sigma = (swr2 / sw).sqrt().max(floor);
        let next_w = (sw / r.len() as f64).clamp(W_MIN, 1.0 - W_MIN);
        let settled = (next_sigma - sigma).abs() <= 1e-9 * sigma && (next_w - w).abs() <= 1e-9;
        (sigma, w) = (next_sigma, next_w);
        if settled {
            break;
        }
    }
    Mixture {
        weight: w,
        sigma_px: sigma,
        threshold_px: threshold(sigma, w, density),
    }
}

/// Posterior probability that a point at distance d is an inlier.
fn responsibility(d: f64, sigma: f64, w: f64, density: f64) -> f64 {
    let z = d / sigma;
    let inlier = w * (2.0 / std::f64::consts::PI).sqrt() / sigma * (-0.5 * z * z).exp();
    let outlier = (1.0 - w) * density;
    if inlier + outlier > 0.0 {
        inlier / (inlier + outlier)
    } else {
        0.0
    }
}

/// Where the two terms of the mixture are equal (0 when the background wins everywhere).
fn threshold(sigma: f64, w: f64, density: f64) -> f64 {
    let ratio = w * (2.0 / std::f64::consts::PI).sqrt() / ((1.0 - w) * density * sigma);
    if ratio > 1.0 {
        sigma * (2.0 * ratio.ln()).sqrt()
    } else {
        0.0
    }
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
        let m = fit(&sample(400, 600, 1), 1.0 / 200.0, 0.3, 0.2);
        assert!((m.sigma_px - 0.5).abs() < 0.05, "{m:?}");
        assert!((m.weight - 0.4).abs() < 0.03, "{m:?}");
        // Where the inlier term falls below the background: between 3 and 4.5 sigma here.
        assert!(m.threshold_px > 1.5 && m.threshold_px < 2.25, "{m:?}");
    }

    #[test]
    fn clean_data_get_a_wide_threshold() {
        let m = fit(&sample(500, 0, 2), 1.0 / 200.0, 0.4, 0.9);
        assert!(m.weight > 0.99, "{m:?}");
        assert!(m.threshold_px > 5.0 * 0.5, "{m:?}");
    }

    #[test]
    fn exact_data_stay_exact() {
        let r = vec![1e-12; 50];
        let m = fit(&r, 1.0 / 200.0, 1e-12, 0.9);
        assert!(m.threshold_px > 1e-12 && m.threshold_px < 1e-6, "{m:?}");
    }
}
