//! Stage 5 of the two-view pipeline, the labels of fixed motions: each point's nearest motion, the
//! outlier label beyond every threshold, and the spatial prior deciding among the labels a point's
//! residuals allow.

use crate::two_view::assign::{self, Nearest};
use crate::two_view::hypotheses::search::Search;
use crate::two_view::input::TwoViewOptions;
use crate::two_view::labelling::smooth::{self, Labelling, Neighbourhood};
use crate::two_view::labelling::thresholds::{thresholds, Tails, Thresholds};
use crate::two_view::noise::noise_sigma;
use crate::two_view::problem::Problem;
use nalgebra::Matrix3;

/// A labelling of the points by fixed motions.
pub(crate) struct Labelled {
    /// Motion of each point (for an outlier: its nearest motion).
    pub(crate) labels: Vec<usize>,
    /// Points with the outlier label.
    pub(crate) outliers: Vec<bool>,
    /// The motions' inlier thresholds (None with rejection off).
    pub(crate) thresholds: Option<Thresholds>,
}

/// Label the points by `fs`: each motion's inlier thresholds from the points nearest to it, each
/// point judged at its own support level ([`Thresholds`]); points beyond every threshold may be
/// outliers; the spatial prior (weight `beta`) decides among the labels, never against a point that
/// fits one motion alone.
pub(crate) fn label(
    problem: &Problem,
    graph: &Neighbourhood,
    fs: &[Matrix3<f64>],
    search: &Search,
    beta: f64,
    tails: Tails,
    options: &TwoViewOptions,
) -> Labelled {
    let d2 = problem.squared_sampson(fs, 0..problem.len());
    let Nearest {
        labels: nearest,
        distances_px: distance,
    } = assign::nearest_of(&d2);
    let thresholds = thresholds(search, fs.len(), &nearest, &distance, tails, options);
    // [motion][point] squared thresholds: each point's at its support level.
    let limits: Option<Vec<Vec<f64>>> = thresholds
        .as_ref()
        .map(|t| t.squared_limits(&search.coherence));
    let eligible: Option<Vec<bool>> = limits.as_ref().map(|t| {
        (0..problem.len())
            .map(|j| (0..fs.len()).all(|i| !(d2[i][j] <= t[i][j])))
            .collect()
    });
    let inlier_distances: Vec<f64> = distance
        .iter()
        .enumerate()
        .filter(|(j, _)| !eligible.as_ref().is_some_and(|e| e[*j]))
        .map(|(_, d)| *d)
        .collect();
    let sigma = noise_sigma(&inlier_distances);
    let labels = Labelling {
        d2: &d2,
        sigma,
        beta,
        graph,
        eligible: eligible.as_deref(),
        outlier_cost: smooth::outlier_cost(sigma, search.background.density_per_px()),
        limits: limits.as_deref(),
    }
    .solve();
    let outliers: Vec<bool> = labels.iter().map(|&l| l == fs.len()).collect();
    let labels = labels
        .iter()
        .zip(&nearest)
        .map(|(&l, &near)| if l == fs.len() { near } else { l })
        .collect();
    Labelled {
        labels,
        outliers,
        thresholds,
    }
}
