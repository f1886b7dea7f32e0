//! Stage 5 of the two-view pipeline, each motion's inlier thresholds: the Bayes threshold of the
//! inlier-outlier mixture of the distances of the points nearest to it, at each support level of the
//! neighbourhood consensus.

use crate::two_view::coherence::{self, Coherence};
use crate::two_view::contrario::Background;
use crate::two_view::hypotheses::search::Search;
use crate::two_view::input::TwoViewOptions;
use crate::two_view::labelling::inliers;
use crate::two_view::noise::noise_sigma;

/// Most distances of one motion its inlier-outlier mixture is fitted on: beyond, every k-th in
/// sorted order ([`quantile_sample`]), which keeps the shape of their distribution (the mixture's
/// EM is the cost of a labelling, and at 30 000 matches a third of a solve's). Of the real pairs
/// measured only adelaide_static's largest (2 084 matches, one motion) has more, and its error did
/// not move (BENCHMARKS.md, "Two-view speed").
const MIXTURE_POINTS: usize = 2000;

/// Which inlier models the thresholds may use ([`inliers::fit`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Tails {
    /// Half-normal inliers only: the robust steps of the search and the refinement, which a broad
    /// inlier term would let wrong matches and neighbouring motions bend.
    Light,
    /// Half-normal or spread inliers, whichever is more likely: the final outlier decision.
    Heavy,
}

/// The motions' inlier thresholds (px): each motion's for a point of each support level of the
/// neighbourhood consensus ([`super::coherence`]), and at odds 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Thresholds {
    /// Each motion's for a point whose neighbourhood tells nothing (odds 1): the one reported, and
    /// the truncation of the per-motion refits. A point whose neighbours agree with it may be an
    /// inlier beyond it, an isolated one an outlier within it.
    pub reference: Vec<f64>,
    /// [motion][s]: each motion's for a point of support level s (0..=K).
    by_level: Vec<Vec<f64>>,
}

impl Thresholds {
    /// The same threshold for every motion and point (a given one).
    pub fn uniform(t: f64, motions: usize) -> Self {
        Self {
            reference: vec![t; motions],
            by_level: vec![vec![t; coherence::NEIGHBOURS + 1]; motions],
        }
    }

    /// [motion][point] the squared threshold (px^2) of each point at its support level: whether
    /// point j is within motion i is d2[i][j] <= this[i][j], wherever that is asked.
    pub fn squared_limits(&self, coherence: &Coherence) -> Vec<Vec<f64>> {
        self.by_level
            .iter()
            .map(|levels| {
                coherence
                    .supports()
                    .iter()
                    .map(|&s| levels[s].powi(2))
                    .collect()
            })
            .collect()
    }
}

/// Each motion's inlier threshold (px): the given threshold for all; with rejection on, the Bayes
/// threshold of the inlier-outlier mixture of the distances of the points nearest to it (see
/// [`inliers`]), started from the scale those distances choose a contrario, with each point's
/// odds from its neighbourhood consensus ([`super::coherence`]): where the motion's outliers are
/// wrong matches, a point whose neighbours agree with it gets a wider threshold and an isolated one
/// a narrower (Hopkins155 with half the matches re-paired 14.54 -> 9.98 %, adelaide_static 2.51 ->
/// 1.82 %, BENCHMARKS.md); a motion nearest to too few points for that gets the largest
/// thresholds of the others (or the search's scale). None with rejection off. The final thresholds
/// (`Tails::Heavy`) are at most the background's largest scale ([`Background::max_scale_px`], 1 %
/// of the image diagonal): beyond it the uniform density no longer describes wrong matches (they
/// cluster), and a wider Bayes threshold is a motion that found nothing absorbing them (Hopkins155
/// with half the matches re-paired: thresholds of 20-90 px, 18.18 % misclassified, 17.59 with the
/// cap, BENCHMARKS.md).
pub(crate) fn thresholds(
    search: &Search,
    motions: usize,
    nearest: &[usize],
    distance_px: &[f64],
    tails: Tails,
    options: &TwoViewOptions,
) -> Option<Thresholds> {
    if let Some(t) = options.outlier_threshold_px {
        return Some(Thresholds::uniform(t, motions));
    }
    if !options.reject_outliers {
        return None;
    }
    let (density, cap) = match tails {
        Tails::Light => (search.background.density_per_px(), None),
        Tails::Heavy => (
            wrong_match_density(distance_px, &search.background),
            Some(search.background.max_scale_px()),
        ),
    };
    let capped = |t: f64| cap.map_or(t, |c| t.min(c));
    let own: Vec<Option<(f64, Vec<f64>)>> = (0..motions)
        .map(|i| {
            // (A NaN distance says nothing, and would move in the sort below.)
            let mut mine: Vec<(f64, usize)> = (0..nearest.len())
                .filter(|&j| nearest[j] == i && !distance_px[j].is_nan())
                .map(|j| (distance_px[j], j))
                .collect();
            mine.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut r: Vec<f64> = mine.iter().map(|m| m.0).collect();
            let odds: Vec<f64> = mine.iter().map(|m| search.coherence.odds(m.1)).collect();
            let s = search.background.significance(&mut r);
            if s.inliers == 0 {
                return None;
            }
            // `r` is sorted: the first s.inliers are within the scale.
            let sigma0 = noise_sigma(&r[..s.inliers]);
            let w0 = s.inliers as f64 / r.len() as f64;
            let spread = (tails == Tails::Heavy).then(|| cap.unwrap_or(f64::INFINITY));
            let (r, odds) = (quantile_sample(&r), quantile_sample(&odds));
            let m = inliers::fit(&r, Some(&odds), density, sigma0, w0, spread);
            let by_level = search
                .coherence
                .odds_by_level()
                .iter()
                .map(|&odds| capped(m.threshold_px_at(odds)))
                .collect();
            Some((capped(m.threshold_px), by_level))
        })
        .collect();
    let widest = |level: Option<usize>| {
        own.iter()
            .flatten()
            .map(|(t, by)| level.map_or(*t, |s| by[s]))
            .reduce(f64::max)
    };
    let fallback = widest(None).or(search.scale_px(motions))?;
    let fallback_by_level: Vec<f64> = (0..=coherence::NEIGHBOURS)
        .map(|s| widest(Some(s)).unwrap_or(fallback))
        .collect();
    Some(Thresholds {
        reference: own
            .iter()
            .map(|o| o.as_ref().map_or(fallback, |o| o.0))
            .collect(),
        by_level: own
            .into_iter()
            .map(|o| o.map_or_else(|| fallback_by_level.clone(), |o| o.1))
            .collect(),
    })
}

/// At most [`MIXTURE_POINTS`] of `values` (sorted by the caller), evenly spaced in their order:
/// all of them when there are no more, otherwise the middle one of each of MIXTURE_POINTS equal
/// runs (a deterministic sample of their quantiles).
fn quantile_sample(values: &[f64]) -> Vec<f64> {
    let (n, m) = (values.len(), MIXTURE_POINTS);
    if n <= m {
        return values.to_vec();
    }
    (0..m).map(|i| values[(2 * i + 1) * n / (2 * m)]).collect()
}

/// The density (per px) of wrong matches near the motions' varieties for the final thresholds: the
/// background's uniform density, or the one the data show when it is lower. Of the m points whose
/// nearest motion is farther than the background's largest scale S (none explains them), k are
/// within 2 S, a density of (k + 1) / (m S). Real wrong matches often lie far from every epipolar
/// line (adelaide_static: most beyond 20 px), and at the uniform density the Bayes threshold then
/// falls inside the correct matches' tail (3.11 % against 2.82 % misclassified, BENCHMARKS.md). It is
/// never raised above the uniform density: with few far points (clean data) that estimate is noise.
fn wrong_match_density(distance_px: &[f64], background: &Background) -> f64 {
    let uniform = background.density_per_px();
    let s = background.max_scale_px();
    let far = distance_px.iter().filter(|&&d| d > s).count();
    if far == 0 {
        return uniform;
    }
    let near = distance_px
        .iter()
        .filter(|&&d| d > s && d <= 2.0 * s)
        .count();
    uniform.min((near as f64 + 1.0) / (far as f64 * s))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Scene, SceneSpec};
    use crate::two_view::problem::Problem;

    #[test]
    fn wrong_matches_far_from_every_motion_lower_the_density_and_crowded_ones_do_not_raise_it() {
        let s = Scene::generate(&SceneSpec::default());
        let bg = Background::new(&Problem::of_scene(&s), 10);
        let (uniform, scale) = (bg.density_per_px(), bg.max_scale_px());
        // Nothing beyond the largest scale: the uniform density.
        assert_eq!(wrong_match_density(&[0.1, 0.2], &bg), uniform);
        // 50 far points, none within twice the scale: 1 / (50 S).
        let mut far = vec![0.1; 20];
        far.extend((0..50).map(|k| 10.0 * scale + k as f64));
        let low = wrong_match_density(&far, &bg);
        assert!((low - 1.0 / (50.0 * scale)).abs() <= 1e-12 * low, "{low}");
        assert!(low < uniform);
        // Every far point just beyond the scale: the estimate exceeds the uniform one, which is kept.
        let crowded = vec![1.5 * scale; 50];
        assert_eq!(wrong_match_density(&crowded, &bg), uniform);
    }

    #[test]
    fn a_quantile_sample_keeps_few_values_whole_and_spreads_over_many() {
        let few: Vec<f64> = (0..MIXTURE_POINTS).map(|v| v as f64).collect();
        assert_eq!(quantile_sample(&few), few);
        // Ten times as many: the middle of each run of ten, so every value is within 5 places of
        // its quantile and the median is kept.
        let many: Vec<f64> = (0..10 * MIXTURE_POINTS).map(|v| v as f64).collect();
        let sample = quantile_sample(&many);
        assert_eq!(sample.len(), MIXTURE_POINTS);
        for (i, v) in sample.iter().enumerate() {
            assert_eq!(*v, (10 * i + 5) as f64);
        }
        // One more than fits: each value taken once, in order.
        let odd: Vec<f64> = (0..=MIXTURE_POINTS).map(|v| v as f64).collect();
        let sample = quantile_sample(&odd);
        assert_eq!(sample.len(), MIXTURE_POINTS);
        assert!(sample.windows(2).all(|w| w[0] < w[1]));
    }
}
