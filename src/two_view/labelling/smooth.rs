//! Stage 5 of the two-view pipeline, labelling: the spatial prior.
//!
//! Spatially coherent labels. Points of one rigid body cluster in the images, and on near-affine or
//! near-planar real scenes the fundamental-matrix model alone is ambiguous: two F's can explain parts
//! of both bodies better than the true split does (measured on Hopkins155: the solver's Sampson cost
//! was below that of the true segmentation's own F's in most failures). Labels therefore minimise
//!   E = sum_j min(d_{j,l_j}^2 / sigma^2, CAP) + beta sum_j #{k in N(j) : l_k != l_j},
//! a Potts prior over the k nearest neighbours in the joint (x1, x2) image space, by iterated
//! conditional modes from the nearest-motion labels (deterministic; E never increases). Points beyond
//! every motion's inlier threshold may take an extra outlier label at a fixed cost; points within the
//! noise of one motion and far from the others are never moved by the prior.

use crate::two_view::input::TwoViewOptions;
use crate::two_view::neighbours::JointNeighbours;
use crate::two_view::noise::{half_normal_log_ratio, CAP};
use crate::two_view::problem::Problem;
use rayon::prelude::*;

/// Neighbours per point in the Potts prior.
pub const NEIGHBOURS: usize = 8;

/// A point within this many sigmas of its nearest motion, and beyond the cap of every other, keeps
/// its label: the prior never overrules the data.
const LOCK: f64 = 2.0;

/// Most ICM sweeps.
const MAX_SWEEPS: usize = 20;

/// Above this many points the neighbour search (O(N^2) at worst) is skipped and labels are nearest-motion.
pub const MAX_POINTS: usize = 20_000;

/// The spatial neighbourhood graph of a problem (k nearest in the joint image space, ties by index).
#[derive(Debug, Clone)]
pub struct Neighbourhood {
    lists: Vec<Vec<usize>>,
}

impl Neighbourhood {
    /// The graph a solve with `options` labels `problem` on: every point's neighbours when it
    /// refines with a prior (`smoothing` above 0), none otherwise.
    pub fn of_solve(problem: &Problem, options: &TwoViewOptions) -> Self {
        if options.refine && options.smoothing > 0.0 {
            Self::new(problem)
        } else {
            Self::none(problem.len())
        }
    }

    /// No neighbours (the prior is off).
    pub fn none(points: usize) -> Self {
        Self {
            lists: vec![Vec::new(); points],
        }
    }

    /// The k nearest neighbours of every point (empty lists above MAX_POINTS points).
    pub fn new(problem: &Problem) -> Self {
        let n = problem.len();
        if !(2..=MAX_POINTS).contains(&n) {
            return Self::none(n);
        }
        let k = NEIGHBOURS.min(n - 1);
        let search = JointNeighbours::new(problem);
        Self {
            // Each point alone, on the thread pool, in point order.
            lists: (0..n)
                .into_par_iter()
                .map(|j| search.nearest(j, k, false))
                .collect(),
        }
    }

    /// counts[l] = the number of j's neighbours labelled l, for each l < counts.len() (others are
    /// not counted); `disagreeing(labels, j, l)` is then j's neighbour count less counts[l].
    fn count_labels(&self, labels: &[usize], j: usize, counts: &mut [usize]) {
        counts.fill(0);
        for &k in &self.lists[j] {
            if let Some(c) = counts.get_mut(labels[k]) {
                *c += 1;
            }
        }
    }

    /// The neighbours of point j whose label is not `label`.
    fn disagreeing(&self, labels: &[usize], j: usize, label: usize) -> usize {
        self.lists[j]
            .iter()
            .filter(|&&k| labels[k] != label)
            .count()
    }

    /// The number of (point, neighbour) pairs with different labels, each pair counted from both
    /// ends as in [`Labelling::energy`].
    pub fn disagreements(&self, labels: &[usize]) -> usize {
        (0..self.lists.len())
            .map(|j| self.disagreeing(labels, j, labels[j]))
            .sum()
    }
}

/// The cost of the outlier label in the unary's units (squared distances over sigma^2, twice a
/// negative log-likelihood): 2 ln(sqrt(2 / pi) / (sigma p)), the log-likelihood ratio of an inlier at
/// distance 0 (half-normal, scale sigma) and a wrong match (background density p per px), at least
/// 0. A labelling that explains a few points very tightly and calls the rest outliers pays for it.
pub fn outlier_cost(sigma: f64, density: f64) -> f64 {
    half_normal_log_ratio(sigma * density).max(0.0)
}

/// The labelling problem for fixed F's: distances, noise level, prior weight and which points may be
/// outliers. Labels are 0..n-1 for the n motions and n for "outlier".
pub struct Labelling<'a> {
    /// [motion][point] squared distances, px^2.
    pub d2: &'a [Vec<f64>],
    /// Noise level, px.
    pub sigma: f64,
    /// Potts weight beta (0: nearest motion).
    pub beta: f64,
    /// Neighbour lists.
    pub graph: &'a Neighbourhood,
    /// Points beyond every motion's inlier threshold, which may take the outlier label (None: no
    /// outlier label).
    pub eligible: Option<&'a [bool]>,
    /// Cost of the outlier label, in the unary's units (see [`outlier_cost`]).
    pub outlier_cost: f64,
    /// Squared inlier threshold (px^2) of each motion for each point, [motion][point] (each point's
    /// own: its neighbours' agreement moves it, [`super::coherence`]): a point may only take a
    /// motion it is within (None: any motion). The prior chooses among the motions that explain a
    /// point, never against the data.
    pub limits: Option<&'a [Vec<f64>]>,
}

impl Labelling<'_> {
    /// The number of motions n (the outlier label).
    fn outlier(&self) -> usize {
        self.d2.len()
    }

    fn unary(&self, i: usize, j: usize) -> f64 {
        if i == self.outlier() {
            return if self.eligible.is_some_and(|e| e[j]) {
                self.outlier_cost
            } else {
                f64::INFINITY
            };
        }
        if self.limits.is_some_and(|t| !(self.d2[i][j] <= t[i][j])) {
            return f64::INFINITY;
        }
        let v = self.d2[i][j] / (self.sigma * self.sigma);
        if v.is_nan() {
            CAP
        } else {
            v.min(CAP)
        }
    }

    fn local(&self, labels: &[usize], j: usize, i: usize) -> f64 {
        self.local_of(i, j, self.graph.disagreeing(labels, j, i))
    }

    /// Point j's term of E with label i and `disagreeing` neighbours labelled otherwise.
    fn local_of(&self, i: usize, j: usize, disagreeing: usize) -> f64 {
        self.unary(i, j) + self.beta * disagreeing as f64
    }

    /// Whether point j's label is settled by the data alone: within LOCK sigmas of its nearest motion
    /// and beyond the cap of every other. The prior never moves such a point.
    fn locked(&self, j: usize, nearest: usize) -> bool {
        let s2 = self.sigma * self.sigma;
        self.d2[nearest][j] <= LOCK * LOCK * s2
            && (0..self.d2.len()).all(|i| i == nearest || self.d2[i][j] > CAP * s2)
    }

    /// Nearest-motion labels (the outlier label for eligible points), then ICM sweeps until no label
    /// changes.
    pub fn solve(&self) -> Vec<usize> {
        let n = self.d2.len();
        let points = self.d2.first().map_or(0, Vec::len);
        let nearest: Vec<usize> = (0..points)
            .map(|j| crate::stats::argmin((0..n).map(|i| self.d2[i][j])))
            .collect();
        let mut labels: Vec<usize> = (0..points)
            .map(|j| {
                if self.eligible.is_some_and(|e| e[j]) {
                    self.outlier()
                } else {
                    nearest[j]
                }
            })
            .collect();
        if self.beta <= 0.0 || n + usize::from(self.eligible.is_some()) < 2 {
            return labels;
        }
        let free: Vec<usize> = (0..points)
            .filter(|&j| !self.locked(j, nearest[j]))
            .collect();
        let choices = n + usize::from(self.eligible.is_some());
        let mut counts = vec![0; choices];
        for _ in 0..MAX_SWEEPS {
            let mut changed = false;
            for &j in &free {
                // [`Self::local`] of each label, the neighbours' labels counted once.
                self.graph.count_labels(&labels, j, &mut counts);
                let degree = self.graph.lists[j].len();
                let local = |i: usize| self.local_of(i, j, degree - counts[i]);
                let best = crate::stats::argmin((0..choices).map(local));
                if best != labels[j] && local(best) < local(labels[j]) {
                    labels[j] = best;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        labels
    }

    /// E of a labelling (each disagreeing neighbour pair counted from both ends).
    pub fn energy(&self, labels: &[usize]) -> f64 {
        (0..labels.len())
            .map(|j| self.local(labels, j, labels[j]))
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Scene, SceneSpec};
    use crate::two_view::input::TwoViewInput;

    #[test]
    fn icm_never_raises_the_energy_and_fixes_isolated_flips() {
        let s = Scene::generate(&SceneSpec {
            motions: 2,
            points_per_motion: 80,
            noise_px: 0.5,
            seed: 4,
            ..SceneSpec::default()
        });
        let p = Problem::of_scene(&s);
        let graph = Neighbourhood::new(&p);
        let d2 = p.squared_sampson(&s.fundamentals, 0..p.len());
        let lab = Labelling {
            d2: &d2,
            sigma: 0.5,
            beta: 1.0,
            graph: &graph,
            eligible: None,
            outlier_cost: 0.0,
            limits: None,
        };
        let nearest: Vec<usize> = (0..p.len())
            .map(|j| if d2[0][j] <= d2[1][j] { 0 } else { 1 })
            .collect();
        let smoothed = lab.solve();
        assert!(lab.energy(&smoothed) <= lab.energy(&nearest));
        let wrong = |l: &[usize]| l.iter().zip(&s.labels).filter(|(a, b)| a != b).count();
        assert!(
            wrong(&smoothed) <= wrong(&nearest),
            "{} > {}",
            wrong(&smoothed),
            wrong(&nearest)
        );
        // beta = 0 is the nearest motion.
        assert_eq!(Labelling { beta: 0.0, ..lab }.solve(), nearest);
    }

    #[test]
    fn the_prior_never_moves_a_point_that_fits_one_motion_exactly() {
        use crate::synth::Layout;
        for seed in 0..3 {
            let s = Scene::generate(&SceneSpec {
                motions: 3,
                points_per_motion: 60,
                seed,
                layout: Layout::Interleaved,
                ..SceneSpec::default()
            });
            let p = Problem::of_scene(&s);
            let graph = Neighbourhood::new(&p);
            let d2 = p.squared_sampson(&s.fundamentals, 0..p.len());
            // Interleaved bodies: most neighbours of a point belong to other motions.
            let lab = Labelling {
                d2: &d2,
                sigma: 1e-6,
                beta: 10.0,
                graph: &graph,
                eligible: None,
                outlier_cost: 0.0,
                limits: None,
            };
            assert_eq!(lab.solve(), s.labels, "seed {seed}");
        }
    }

    #[test]
    fn a_point_beyond_every_threshold_is_an_outlier_and_the_prior_respects_the_thresholds() {
        let s = Scene::generate(&SceneSpec {
            motions: 2,
            points_per_motion: 60,
            noise_px: 0.3,
            seed: 5,
            ..SceneSpec::default()
        });
        let mut x2 = s.x2.clone();
        // A wrong match: point 0's view-2 position is another body's point.
        let other = (0..s.labels.len())
            .find(|&j| s.labels[j] != s.labels[0])
            .unwrap();
        x2[0] = s.x2[other];
        let p = Problem::new(&TwoViewInput {
            x1: s.x1.clone(),
            x2,
        })
        .unwrap();
        let graph = Neighbourhood::new(&p);
        let d2 = p.squared_sampson(&s.fundamentals, 0..p.len());
        let limits = vec![vec![4.0; p.len()]; 2];
        let eligible: Vec<bool> = (0..p.len())
            .map(|j| (0..2).all(|i| d2[i][j] > limits[i][j]))
            .collect();
        assert!(eligible[0]);
        let labels = Labelling {
            d2: &d2,
            sigma: 0.3,
            beta: 1.0,
            graph: &graph,
            eligible: Some(&eligible),
            outlier_cost: outlier_cost(0.3, 1e-3),
            limits: Some(&limits),
        }
        .solve();
        for j in 0..p.len() {
            if eligible[j] {
                assert_eq!(labels[j], 2, "point {j} is beyond every threshold");
            } else {
                assert!(
                    d2[labels[j]][j] <= limits[labels[j]][j],
                    "point {j} took a motion it is beyond"
                );
            }
        }
        let wrong = (1..p.len()).filter(|&j| labels[j] != s.labels[j]).count();
        assert!(wrong <= 2, "{wrong} inliers mislabelled");
    }
}
