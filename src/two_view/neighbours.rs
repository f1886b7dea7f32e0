//! Shared by the stages (hypotheses, consensus, spatial prior).
//!
//! The k nearest correspondences of a correspondence in the joint (x1, x2) image space, by (squared
//! distance, index): points of one rigid body cluster in both images. Used by the spatial prior and by
//! the local samples of the sampling start; the same tree over one view's points gives the
//! neighbourhoods of the neighbourhood consensus ([`super::coherence`]).
//!
//! A k-d tree over the 4-D joint points: built in O(N log N), a search visits O(log N + k) points on
//! spread-out data. Pruning is exact, also on ties: a subtree is skipped only when its lower bound
//! (squared gap to the splitting plane, smallest index in it) is not below the k-th best
//! (distance, index) held, so the result is the brute-force one, many identical points included.

use crate::two_view::problem::Problem;

/// One of the two views.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// x1.
    First,
    /// x2.
    Second,
}

/// Points per leaf.
const LEAF: usize = 8;

/// A k-d tree of the points of a problem in the joint (x1, y1, x2, y2) space, or of one view's
/// points as (x, y, 0, 0) ([`JointNeighbours::in_one_view`]).
#[derive(Debug, Clone)]
pub struct JointNeighbours {
    /// Joint coordinates of every point, by point index.
    points: Vec<[f64; 4]>,
    /// Point indices, arranged so that every node covers a contiguous range.
    order: Vec<usize>,
    /// The nodes; node 0 is the root.
    nodes: Vec<Node>,
}

/// A node: the range of `order` it covers, the smallest point index in it, and its split (leaves
/// have none).
#[derive(Debug, Clone)]
struct Node {
    start: usize,
    end: usize,
    min_index: usize,
    split: Option<Split>,
}

/// Points of the left child have coordinate `dim` at most `value`, those of the right child at least.
#[derive(Debug, Clone)]
struct Split {
    dim: usize,
    value: f64,
    left: usize,
    right: usize,
}

impl JointNeighbours {
    /// Build the tree over the points of `problem` once.
    pub fn new(problem: &Problem) -> Self {
        Self::over(
            (0..problem.len())
                .map(|j| {
                    [
                        problem.x1[j].x,
                        problem.x1[j].y,
                        problem.x2[j].x,
                        problem.x2[j].y,
                    ]
                })
                .collect(),
        )
    }

    /// The same search over the points of one view only: the neighbourhoods of
    /// [`super::coherence`].
    pub fn in_one_view(problem: &Problem, view: View) -> Self {
        let view = match view {
            View::First => &problem.x1,
            View::Second => &problem.x2,
        };
        Self::over(view.iter().map(|p| [p.x, p.y, 0.0, 0.0]).collect())
    }

    /// The tree over these 4-D points.
    fn over(points: Vec<[f64; 4]>) -> Self {
        let mut tree = Self {
            order: (0..points.len()).collect(),
            points,
            nodes: Vec::new(),
        };
        tree.build(0, tree.order.len());
        tree
    }

    /// Add the node over `order[start..end]` (and its subtree); returns its index.
    fn build(&mut self, start: usize, end: usize) -> usize {
        let at = self.nodes.len();
        let min_index = self.order[start..end]
            .iter()
            .copied()
            .min()
            .unwrap_or(usize::MAX);
        self.nodes.push(Node {
            start,
            end,
            min_index,
            split: None,
        });
        if end - start <= LEAF {
            return at;
        }
        // Split the widest coordinate at the median of (coordinate, index).
        let spread = |d: usize| {
            let (lo, hi) = self.order[start..end]
                .iter()
                .map(|&j| self.points[j][d])
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                });
            hi - lo
        };
        let dim = (1..4).fold(0, |best, d| if spread(d) > spread(best) { d } else { best });
        let mid = start + (end - start) / 2;
        let points = &self.points;
        self.order[start..end].select_nth_unstable_by(mid - start, |&a, &b| {
            points[a][dim].total_cmp(&points[b][dim]).then(a.cmp(&b))
        });
        let value = self.points[self.order[mid]][dim];
        let left = self.build(start, mid);
        let right = self.build(mid, end);
        self.nodes[at].split = Some(Split {
            dim,
            value,
            left,
            right,
        });
        at
    }

    /// The k (at most [`MAX_K`]) points nearest to point j, nearest first (ties by index), j itself
    /// among the candidates when `include_self`.
    pub fn nearest(&self, j: usize, k: usize, include_self: bool) -> Vec<usize> {
        if k == 0 {
            return Vec::new();
        }
        let mut best = Best::new(k);
        if include_self {
            best.offer((0.0, j));
        }
        if !self.nodes.is_empty() {
            self.search(0, j, &self.points[j], &mut best);
        }
        best.entries[..best.found].iter().map(|&(_, i)| i).collect()
    }

    /// How many points the search for the k nearest to point j examines (a measure of its cost).
    #[cfg(test)]
    fn examined(&self, j: usize, k: usize) -> usize {
        let mut best = Best::new(k);
        self.search(0, j, &self.points[j], &mut best)
    }

    /// Offer every point of node `at` other than j that can still be among the k best; returns how
    /// many points it examined.
    fn search(&self, at: usize, j: usize, a: &[f64; 4], best: &mut Best) -> usize {
        let node = &self.nodes[at];
        let Some(split) = &node.split else {
            let sq = |c: usize, b: &[f64; 4]| (b[c] - a[c]) * (b[c] - a[c]);
            for &i in &self.order[node.start..node.end] {
                if i != j {
                    let b = &self.points[i];
                    best.offer(((sq(0, b) + sq(1, b)) + (sq(2, b) + sq(3, b)), i));
                }
            }
            return node.end - node.start;
        };
        let gap = a[split.dim] - split.value;
        // On the splitting plane the left side first: among points tied there it holds the smaller
        // indices, which win ties, so a point repeated many times prunes the right side at once
        // (right first, each search visited every copy: 100 000 points with 99 900 at one place in
        // view 1 took 136 s in the neighbourhood consensus).
        let (near, far) = if gap <= 0.0 {
            (split.left, split.right)
        } else {
            (split.right, split.left)
        };
        let mut examined = self.search(near, j, a, best);
        // Every point of the far side is at least |gap| away along the split coordinate (rounding
        // is monotone, so this holds for the computed distances too) and has an index at least the
        // far side's smallest.
        let far_bound = (gap * gap, self.nodes[far].min_index);
        if far_bound < best.worst() {
            examined += self.search(far, j, a, best);
        }
        examined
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

    /// The k-th best (distance, index), or (infinity, usize::MAX) while fewer than k are held.
    #[inline(always)]
    fn worst(&self) -> (f64, usize) {
        self.entries[self.k - 1]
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
    use crate::two_view::input::TwoViewInput;
    use nalgebra::Vector2;
    use rand::{Rng, SeedableRng};

    /// The k nearest to j among `n` points by sorting all squared distances `d(i, j)` (ties by
    /// index), j itself among them when `include_self`.
    fn brute_force(
        n: usize,
        j: usize,
        k: usize,
        include_self: bool,
        d: impl Fn(usize) -> f64,
    ) -> Vec<usize> {
        let mut d: Vec<(f64, usize)> = (0..n)
            .filter(|&i| include_self || i != j)
            .map(|i| (d(i), i))
            .collect();
        d.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        d[..k.min(d.len())].iter().map(|e| e.1).collect()
    }

    fn check(x1: Vec<Vector2<f64>>, x2: Vec<Vector2<f64>>, ks: &[usize]) {
        let p = Problem::new(&TwoViewInput { x1, x2 }).unwrap();
        for (view, points) in [(View::First, &p.x1), (View::Second, &p.x2)] {
            let one = JointNeighbours::in_one_view(&p, view);
            for j in 0..p.len() {
                let d = |i: usize| (points[i] - points[j]).norm_squared();
                let want = brute_force(p.len(), j, 8, false, d);
                assert_eq!(one.nearest(j, 8, false), want, "{view:?} {j}");
            }
        }
        let search = JointNeighbours::new(&p);
        assert!(search.nearest(0, 0, true).is_empty());
        for &k in ks {
            for include_self in [false, true] {
                for j in 0..p.len() {
                    let d = |i: usize| {
                        (p.x1[i] - p.x1[j]).norm_squared() + (p.x2[i] - p.x2[j]).norm_squared()
                    };
                    assert_eq!(
                        search.nearest(j, k, include_self),
                        brute_force(p.len(), j, k, include_self, d),
                        "point {j}, k {k}, self {include_self}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_tree_finds_the_same_neighbours_as_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        // Coordinates on a coarse grid so that distances and coordinates tie often (and points repeat).
        let mut pt = || Vector2::new(rng.gen_range(0..12) as f64, rng.gen_range(0..12) as f64);
        let (x1, x2): (Vec<_>, Vec<_>) = (0..150).map(|_| (pt(), pt())).unzip();
        check(x1, x2, &[1, 8, 12]);
    }

    #[test]
    fn a_point_repeated_many_times_is_searched_in_logarithmic_time() {
        // 20 000 copies of one point in view 1 (the one-view tree of the neighbourhood consensus)
        // and 100 spread-out ones: the k smallest indices win the ties and every search examines a
        // few leaves (each search examined every copy when the right side came first).
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut x1 = vec![Vector2::new(5.0, 5.0); 20_000];
        x1.extend((0..100).map(|_| Vector2::new(rng.gen::<f64>() * 640.0, 7.0)));
        let x2 = (0..x1.len())
            .map(|_| Vector2::new(rng.gen::<f64>() * 640.0, rng.gen::<f64>() * 480.0))
            .collect();
        let p = Problem::new(&TwoViewInput { x1, x2 }).unwrap();
        let search = JointNeighbours::in_one_view(&p, View::First);
        for j in [0, 1, 9_999, 19_999] {
            let near = search.nearest(j, 8, false);
            let want: Vec<usize> = (0..9).filter(|&i| i != j).take(8).collect();
            assert_eq!(near, want, "point {j}");
            let examined = search.examined(j, 8);
            assert!(examined <= 20 * LEAF, "point {j}: {examined} examined");
        }
    }

    #[test]
    fn ties_and_degenerate_layouts_keep_the_brute_force_order() {
        // A deep tree over: a grid with many ties, 300 copies of one point, 300 points sharing x1
        // (the layout that made a sweep along x1.x quadratic), and spread-out points.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let mut x1 = Vec::new();
        let mut x2 = Vec::new();
        for _ in 0..900 {
            x1.push(Vector2::new(
                rng.gen_range(0..30) as f64,
                rng.gen_range(0..30) as f64,
            ));
            x2.push(Vector2::new(
                rng.gen_range(0..30) as f64,
                rng.gen_range(0..30) as f64,
            ));
        }
        for _ in 0..300 {
            x1.push(Vector2::new(7.0, 7.0));
            x2.push(Vector2::new(3.0, 3.0));
        }
        for i in 0..300 {
            x1.push(Vector2::new(100.0, i as f64 * 0.5));
            x2.push(Vector2::new(rng.gen::<f64>() * 50.0, 20.0));
        }
        for _ in 0..300 {
            x1.push(Vector2::new(
                rng.gen::<f64>() * 640.0,
                rng.gen::<f64>() * 480.0,
            ));
            x2.push(Vector2::new(
                rng.gen::<f64>() * 640.0,
                rng.gen::<f64>() * 480.0,
            ));
        }
        // Interleave the groups so indices do not follow the layout.
        let mut order: Vec<usize> = (0..x1.len()).collect();
        order.sort_by_key(|&i| (i * 7919) % x1.len());
        let x1 = order.iter().map(|&i| x1[i]).collect();
        let x2 = order.iter().map(|&i| x2[i]).collect();
        check(x1, x2, &[8, 12]);
    }
}
