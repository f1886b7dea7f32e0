//! Spatially coherent labels. Points of one rigid body cluster in the images, and on near-affine or
//! near-planar real scenes the fundamental-matrix model alone is ambiguous: two F's can explain parts
//! of both bodies better than the true split does (measured on Hopkins155: the solver's Sampson cost
//! was below that of the true segmentation's own F's in most failures). Labels therefore minimise
//!   E = sum_j min(d_{j,l_j}^2 / sigma^2, CAP) + beta sum_j #{k in N(j) : l_k != l_j},
//! a Potts prior over the k nearest neighbours in the joint (x1, x2) image space, by iterated
//! conditional modes from the nearest-motion labels (deterministic; E never increases).

use super::multibody::Problem;
use super::neighbours::JointNeighbours;

/// Neighbours per point in the Potts prior.
pub const NEIGHBOURS: usize = 8;
/// Cap on a point's normalised squared distance (3 sigma), so far points do not dominate.
const CAP: f64 = 9.0;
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
            lists: (0..n).map(|j| search.nearest(j, k, false)).collect(),
        }
    }
}

/// The labelling problem for fixed F's: distances, noise level and prior weight.
pub struct Labelling<'a> {
    /// [motion][point] squared distances, px^2.
    pub d2: &'a [Vec<f64>],
    /// Noise level, px.
    pub sigma: f64,
    /// Potts weight beta (0: nearest motion).
    pub beta: f64,
    /// Neighbour lists.
    pub graph: &'a Neighbourhood,
}

impl Labelling<'_> {
    fn unary(&self, i: usize, j: usize) -> f64 {
        let v = self.d2[i][j] / (self.sigma * self.sigma);
        if v.is_nan() {
            CAP
        } else {
            v.min(CAP)
        }
    }

    fn disagreements(&self, labels: &[usize], j: usize, i: usize) -> f64 {
        self.graph.lists[j]
            .iter()
            .filter(|&&k| labels[k] != i)
            .count() as f64
    }

    /// Nearest-motion labels, then ICM sweeps until no label changes.
    pub fn solve(&self) -> Vec<usize> {
        let n = self.d2.len();
        let points = self.d2.first().map_or(0, Vec::len);
        let mut labels: Vec<usize> = (0..points)
            .map(|j| argmin((0..n).map(|i| self.d2[i][j])))
            .collect();
        if self.beta <= 0.0 || n < 2 {
            return labels;
        }
        for _ in 0..MAX_SWEEPS {
            let mut changed = false;
            for j in 0..points {
                let best = argmin(
                    (0..n)
                        .map(|i| self.unary(i, j) + self.beta * self.disagreements(&labels, j, i)),
                );
                let current = self.unary(labels[j], j)
                    + self.beta * self.disagreements(&labels, j, labels[j]);
                let candidate =
                    self.unary(best, j) + self.beta * self.disagreements(&labels, j, best);
                if best != labels[j] && candidate < current {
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
            .map(|j| {
                self.unary(labels[j], j) + self.beta * self.disagreements(labels, j, labels[j])
            })
            .sum()
    }
}

fn argmin(values: impl Iterator<Item = f64>) -> usize {
    values
        .enumerate()
        .fold(
            (0, f64::INFINITY),
            |best, (i, v)| if v < best.1 { (i, v) } else { best },
        )
        .0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Scene, SceneSpec};
    use crate::two_view::TwoViewInput;

    #[test]
    fn icm_never_raises_the_energy_and_fixes_isolated_flips() {
        let s = Scene::generate(&SceneSpec {
            motions: 2,
            points_per_motion: 80,
            noise_px: 0.5,
            seed: 4,
            ..SceneSpec::default()
        });
        let p = Problem::new(&TwoViewInput {
            x1: s.x1.clone(),
            x2: s.x2.clone(),
        })
        .unwrap();
        let graph = Neighbourhood::new(&p);
        let d2 = crate::two_view::segment::squared_distances(&p, &s.fundamentals);
        let lab = Labelling {
            d2: &d2,
            sigma: 0.5,
            beta: 1.0,
            graph: &graph,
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
}
