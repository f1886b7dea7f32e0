//! Spatially coherent labels. Points of one rigid body cluster in the images, and on near-affine or
//! near-planar real scenes the fundamental-matrix model alone is ambiguous: two F's can explain parts
//! of both bodies better than the true split does (measured on Hopkins155: the solver's Sampson cost
//! was below that of the true segmentation's own F's in most failures). Labels therefore minimise
//!   E = sum_j min(d_{j,l_j}^2 / sigma^2, CAP) + beta sum_j #{k in N(j) : l_k != l_j},
//! a Potts prior over the k nearest neighbours in the joint (x1, x2) image space, by iterated
//! conditional modes from the nearest-motion labels (deterministic; E never increases).

use super::multibody::Problem;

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
        Self { lists: vec![Vec::new(); points] }
    }

    /// The k nearest neighbours of every point (empty lists above MAX_POINTS points).
    pub fn new(problem: &Problem) -> Self {
        let n = problem.len();
        if n > MAX_POINTS || n < 2 {
            return Self::none(n);
        }
        let k = NEIGHBOURS.min(n - 1);
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| problem.x1[a].x.total_cmp(&problem.x1[b].x).then(a.cmp(&b)));
        let mut lists = vec![Vec::new(); n];
        for pos in 0..n {
            lists[order[pos]] = k_nearest(problem, &order, pos, k);
        }
        Self { lists }
    }
}

/// The k nearest points to point order[pos] by (squared joint distance, index), with `order` sorted
/// by x1.x: a sweep outwards from pos, nearest x first, that stops once the x gap alone exceeds the
/// k-th distance found.
fn k_nearest(problem: &Problem, order: &[usize], pos: usize, k: usize) -> Vec<usize> {
    let j = order[pos];
    let (a1, a2) = (problem.x1[j], problem.x2[j]);
    let gap = |i: usize| (problem.x1[i].x - a1.x).powi(2);
    // The k best so far, sorted by (distance, index): an insertion step per candidate.
    let mut best = [(f64::INFINITY, usize::MAX); NEIGHBOURS];
    let mut found = 0;
    let (mut below, mut above) = (pos, pos + 1);
    loop {
        let down = below.checked_sub(1).map(|b| (gap(order[b]), b));
        let up = order.get(above).map(|&i| (gap(i), above));
        let (g, at) = match (down, up) {
            (Some(d), Some(u)) => if d.0 <= u.0 { d } else { u },
            (Some(d), None) => d,
            (None, Some(u)) => u,
            (None, None) => break,
        };
        let bound = if found == k { best[k - 1].0 } else { f64::INFINITY };
        if g > bound {
            break;
        }
        if at < pos { below = at } else { above = at + 1 }
        let i = order[at];
        let d = (problem.x1[i] - a1).norm_squared() + (problem.x2[i] - a2).norm_squared();
        if found == k && (d, i) >= best[k - 1] {
            continue;
        }
        let mut slot = found.min(k - 1);
        while slot > 0 && best[slot - 1] > (d, i) {
            best[slot] = best[slot - 1];
            slot -= 1;
        }
        best[slot] = (d, i);
        found = (found + 1).min(k);
    }
    best[..found].iter().map(|&(_, i)| i).collect()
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
        if v.is_nan() { CAP } else { v.min(CAP) }
    }

    fn disagreements(&self, labels: &[usize], j: usize, i: usize) -> f64 {
        self.graph.lists[j].iter().filter(|&&k| labels[k] != i).count() as f64
    }

    /// Nearest-motion labels, then ICM sweeps until no label changes.
    pub fn solve(&self) -> Vec<usize> {
        let n = self.d2.len();
        let points = self.d2.first().map_or(0, Vec::len);
        let mut labels: Vec<usize> = (0..points).map(|j| argmin((0..n).map(|i| self.d2[i][j]))).collect();
        if self.beta <= 0.0 || n < 2 {
            return labels;
        }
        for _ in 0..MAX_SWEEPS {
            let mut changed = false;
            for j in 0..points {
                let best = argmin((0..n).map(|i| self.unary(i, j) + self.beta * self.disagreements(&labels, j, i)));
                let current = self.unary(labels[j], j) + self.beta * self.disagreements(&labels, j, labels[j]);
                let candidate = self.unary(best, j) + self.beta * self.disagreements(&labels, j, best);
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
        (0..labels.len()).map(|j| self.unary(labels[j], j) + self.beta * self.disagreements(labels, j, labels[j])).sum()
    }
}

fn argmin(values: impl Iterator<Item = f64>) -> usize {
    values.enumerate().fold((0, f64::INFINITY), |best, (i, v)| if v < best.1 { (i, v) } else { best }).0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Scene, SceneSpec};
    use crate::two_view::TwoViewInput;

    #[test]
    fn sweep_finds_the_same_neighbours_as_brute_force() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        // Coordinates on a coarse grid so that distances and x values tie often.
        let mut pt = || nalgebra::Vector2::new(rng.gen_range(0..12) as f64, rng.gen_range(0..12) as f64);
        let (x1, x2): (Vec<_>, Vec<_>) = (0..150).map(|_| (pt(), pt())).unzip();
        let p = Problem::new(&TwoViewInput { x1, x2 }).unwrap();
        let graph = Neighbourhood::new(&p);
        for j in 0..p.len() {
            let mut d: Vec<(f64, usize)> = (0..p.len())
                .filter(|&i| i != j)
                .map(|i| ((p.x1[i] - p.x1[j]).norm_squared() + (p.x2[i] - p.x2[j]).norm_squared(), i))
                .collect();
            d.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let brute: Vec<usize> = d[..NEIGHBOURS].iter().map(|e| e.1).collect();
            assert_eq!(graph.lists[j], brute, "point {j}");
        }
    }

    #[test]
    fn icm_never_raises_the_energy_and_fixes_isolated_flips() {
        let s = Scene::generate(&SceneSpec { motions: 2, points_per_motion: 80, noise_px: 0.5, seed: 4, ..SceneSpec::default() });
        let p = Problem::new(&TwoViewInput { x1: s.x1.clone(), x2: s.x2.clone() }).unwrap();
        let graph = Neighbourhood::new(&p);
        let d2 = crate::two_view::segment::squared_distances(&p, &s.fundamentals);
        let lab = Labelling { d2: &d2, sigma: 0.5, beta: 1.0, graph: &graph };
        let nearest: Vec<usize> = (0..p.len()).map(|j| if d2[0][j] <= d2[1][j] { 0 } else { 1 }).collect();
        let smoothed = lab.solve();
        assert!(lab.energy(&smoothed) <= lab.energy(&nearest));
        let wrong = |l: &[usize]| l.iter().zip(&s.labels).filter(|(a, b)| a != b).count();
        assert!(wrong(&smoothed) <= wrong(&nearest), "{} > {}", wrong(&smoothed), wrong(&nearest));
        // beta = 0 is the nearest motion.
        assert_eq!(Labelling { beta: 0.0, ..lab }.solve(), nearest);
    }
}
