//! The k nearest correspondences of a correspondence in the joint (x1, x2) image space, by (squared
//! distance, index): points of one rigid body cluster in both images. Used by the spatial prior and by
//! the local samples of the sampling start.

use super::multibody::Problem;

/// The points of a problem sorted by x1.x, for sweeps outwards from any point.
#[derive(Debug, Clone)]
pub struct JointNeighbours {
    /// Joint coordinates (x1, y1, x2, y2) in sorted order: a sweep reads them contiguously.
    sorted: Vec<[f64; 4]>,
    /// Point indices sorted by (x1.x, index).
    order: Vec<usize>,
    /// Where each point is in `order`.
    position: Vec<usize>,
}

impl JointNeighbours {
    /// Sort the points of `problem` once.
    pub fn new(problem: &Problem) -> Self {
        let mut order: Vec<usize> = (0..problem.len()).collect();
        order.sort_by(|&a, &b| problem.x1[a].x.total_cmp(&problem.x1[b].x).then(a.cmp(&b)));
        let mut position = vec![0; order.len()];
        for (pos, &j) in order.iter().enumerate() {
            position[j] = pos;
        }
        let sorted = order
            .iter()
            .map(|&j| {
                [
                    problem.x1[j].x,
                    problem.x1[j].y,
                    problem.x2[j].x,
                    problem.x2[j].y,
                ]
            })
            .collect();
        Self {
            sorted,
            order,
            position,
        }
    }

    /// The k (at most [`MAX_K`]) points nearest to point j, nearest first (ties by index), j itself
    /// among the candidates when `include_self`. Sweeps outwards from j along x1.x that stop once the
    /// x gap alone exceeds the k-th distance found.
    pub fn nearest(&self, j: usize, k: usize, include_self: bool) -> Vec<usize> {
        if k == 0 {
            return Vec::new();
        }
        let (sorted, pos) = (&self.sorted, self.position[j]);
        let a = sorted[pos];
        let sq = |c: usize, b: &[f64; 4]| (b[c] - a[c]) * (b[c] - a[c]);
        let gap = |at: usize| sq(0, &sorted[at]);
        let distance = |b: &[f64; 4]| (sq(0, b) + sq(1, b)) + (sq(2, b) + sq(3, b));
        let candidate = |at: usize| (distance(&sorted[at]), self.order[at]);
        // The k best so far, sorted by (distance, index): an insertion step per candidate.
        let mut best = Best::new(k);
        if include_self {
            best.offer((0.0, j));
        }
        // Seed the bound with the 2k slots next to pos (k on each side, alternating), then sweep each
        // side outwards: straight loops, few mispredictions.
        let (mut below, mut above) = (pos, pos + 1);
        for _ in 0..best.k {
            if below > 0 {
                below -= 1;
                best.offer(candidate(below));
            }
            if above < sorted.len() {
                best.offer(candidate(above));
                above += 1;
            }
        }
        best.sweep((0..below).rev(), gap, candidate);
        best.sweep(above..sorted.len(), gap, candidate);
        best.entries[..best.found].iter().map(|&(_, i)| i).collect()
    }
}

/// Most neighbours a search returns.
pub const MAX_K: usize = 12;

/// The k best (distance, index) pairs so far, sorted, in a fixed array (this runs once per point).
struct Best {
    entries: [(f64, usize); MAX_K],
    found: usize,
    k: usize,
}

impl Best {
    /// k is at least 1 (callers ask for none without a search).
    fn new(k: usize) -> Self {
        Self {
            entries: [(f64::INFINITY, usize::MAX); MAX_K],
            found: 0,
            k: k.clamp(1, MAX_K),
        }
    }

    /// The k-th distance, or infinity while fewer than k are held (empty slots hold infinity).
    #[inline(always)]
    fn bound(&self) -> f64 {
        self.entries[self.k - 1].0
    }

    /// Offer `candidate(at)` for each slot in turn, until the gap along the sort axis alone, `gap(at)`
    /// (growing along `slots`), exceeds the k-th distance.
    #[inline(always)]
    fn sweep(
        &mut self,
        slots: impl Iterator<Item = usize>,
        gap: impl Fn(usize) -> f64,
        candidate: impl Fn(usize) -> (f64, usize),
    ) {
        for at in slots {
            if gap(at) > self.bound() {
                break;
            }
            self.offer(candidate(at));
        }
    }

    /// Keep `candidate` if it is among the k best: an insertion step over the last slot.
    #[inline(always)]
    fn offer(&mut self, candidate: (f64, usize)) {
        let last = self.k - 1;
        if candidate.0 > self.entries[last].0 || candidate >= self.entries[last] {
            return;
        }
        let mut slot = last;
        while slot > 0 && self.entries[slot - 1] > candidate {
            self.entries[slot] = self.entries[slot - 1];
            slot -= 1;
        }
        self.entries[slot] = candidate;
        self.found = (self.found + 1).min(self.k);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::two_view::TwoViewInput;
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_sweep_finds_the_same_neighbours_as_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        // Coordinates on a coarse grid so that distances and x values tie often (and points repeat).
        let mut pt =
            || nalgebra::Vector2::new(rng.gen_range(0..12) as f64, rng.gen_range(0..12) as f64);
        let (x1, x2): (Vec<_>, Vec<_>) = (0..150).map(|_| (pt(), pt())).unzip();
        let p = Problem::new(&TwoViewInput { x1, x2 }).unwrap();
        let search = JointNeighbours::new(&p);
        assert!(search.nearest(0, 0, true).is_empty());
        for k in [1, 8, 12] {
            for include_self in [false, true] {
                for j in 0..p.len() {
                    let mut d: Vec<(f64, usize)> = (0..p.len())
                        .filter(|&i| include_self || i != j)
                        .map(|i| {
                            (
                                (p.x1[i] - p.x1[j]).norm_squared()
                                    + (p.x2[i] - p.x2[j]).norm_squared(),
                                i,
                            )
                        })
                        .collect();
                    d.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                    let brute: Vec<usize> = d[..k].iter().map(|e| e.1).collect();
                    assert_eq!(
                        search.nearest(j, k, include_self),
                        brute,
                        "point {j}, k {k}, self {include_self}"
                    );
                }
            }
        }
    }
}
