//! The multi-frame data every method reads: each frame Hartley-normalised to homogeneous coordinates,
//! with its similarity, and what the alternation asks of it (the affine and depth-scaled matrices, each
//! track's best depths, the per-motion factorisations).

use crate::deadline::Deadline;
use crate::geometry::normalize;
use crate::labels;
use crate::multi_frame::input::{MultiFrameInput, MIN_POINTS_PER_MOTION};
use crate::multi_frame::sturm_triggs::{self, Factorization};
use crate::multi_frame::{depths, project};
use crate::parallel;
use crate::solve_error::SolveError;
use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};

/// The input in Hartley-normalised homogeneous coordinates, one similarity per frame.
pub(crate) struct Normalized {
    /// [frame][point] the input, pixels.
    pub(crate) pixels: Vec<Vec<Vector2<f64>>>,
    /// [frame][point] the normalised homogeneous points.
    pub(crate) points: Vec<Vec<Vector3<f64>>>,
    /// Each frame's Hartley similarity (pixels to normalised).
    pub(crate) transforms: Vec<Matrix3<f64>>,
}

impl Normalized {
    pub(crate) fn new(input: &MultiFrameInput) -> Result<Self, SolveError> {
        input.check()?;
        let mut points = Vec::with_capacity(input.frames.len());
        let mut transforms = Vec::with_capacity(input.frames.len());
        for (f, frame) in input.frames.iter().enumerate() {
            let t = normalize::hartley(frame)
                .map_err(|e| SolveError::Degenerate(format!("frame {f}: {e}")))?;
            points.push(normalize::apply_all(&t, frame));
            transforms.push(t);
        }
        Ok(Self {
            pixels: input.frames.clone(),
            points,
            transforms,
        })
    }

    pub(crate) fn frames(&self) -> usize {
        self.points.len()
    }

    pub(crate) fn len(&self) -> usize {
        self.points.first().map_or(0, Vec::len)
    }

    /// The 2F x P affine trajectory matrix in pixels (uncentred: the whitened projection of GPCA and LSA
    /// is what the published baselines use, and it is not invariant to re-centring).
    pub(crate) fn affine(&self) -> DMatrix<f64> {
        DMatrix::from_fn(2 * self.frames(), self.len(), |r, j| {
            self.pixels[r / 2][j][r % 2]
        })
    }

    /// W(lambda) with unit columns, from per-point depths (frames x P).
    pub(crate) fn scaled(&self, depths: &DMatrix<f64>) -> DMatrix<f64> {
        project::unit_columns(sturm_triggs::measurement(&self.points, depths))
    }

    /// The trajectories of the points in `group`.
    pub(crate) fn subset(&self, group: &[usize]) -> Vec<Vec<Vector3<f64>>> {
        self.points
            .iter()
            .map(|frame| group.iter().map(|&j| frame[j]).collect())
            .collect()
    }

    /// Depths of every point under the motion whose camera subspace it fits best (the trajectory's
    /// column of W(lambda) then lies in that motion's subspace when the point belongs to it).
    pub(crate) fn best_depths(
        &self,
        factorizations: &[Factorization],
        deadline: &Deadline,
    ) -> Result<DMatrix<f64>, SolveError> {
        let mut out = DMatrix::from_element(self.frames(), self.len(), 1.0);
        // Each track on its own, on the thread pool.
        let tracks: Vec<usize> = (0..self.len()).collect();
        let best = parallel::try_map(&tracks, |&j| {
            deadline.check()?;
            let track: Vec<Vector3<f64>> = self.points.iter().map(|frame| frame[j]).collect();
            Ok::<_, SolveError>(
                factorizations
                    .iter()
                    .filter(|f| f.depths.ncols() > 0)
                    .map(|f| depths::fit_track(&track, &f.cameras))
                    .min_by(|a, b| a.1.total_cmp(&b.1)),
            )
        })?;
        for (j, best) in best.into_iter().enumerate() {
            if let Some((d, _)) = best {
                out.set_column(j, &d);
            }
        }
        Ok(out)
    }

    /// Reassign every point to the motion whose camera subspace it fits best and refactorise, while
    /// that lowers the objective (at most [`POLISH_ROUNDS`] rounds, no motion below the minimum size):
    /// projective K-subspaces, the usual remedy for GPCA's errors near subspace intersections.
    pub(crate) fn polish(
        &self,
        mut labels: Vec<usize>,
        mut facts: Vec<Factorization>,
        n: usize,
        deadline: &Deadline,
    ) -> Result<(Vec<usize>, Vec<Factorization>), SolveError> {
        for _ in 0..POLISH_ROUNDS {
            let next = labels::canonical(&self.best_motion(&facts, deadline)?);
            if next == labels
                || labels::groups(&next, n)
                    .iter()
                    .any(|g| g.len() < MIN_POINTS_PER_MOTION)
            {
                break;
            }
            let next_facts = self.factorize(&next, n, deadline)?;
            if objective(&next_facts) >= objective(&facts) {
                break;
            }
            (labels, facts) = (next, next_facts);
        }
        Ok((labels, facts))
    }

    /// The motion whose camera subspace each point fits best.
    pub(crate) fn best_motion(
        &self,
        factorizations: &[Factorization],
        deadline: &Deadline,
    ) -> Result<Vec<usize>, SolveError> {
        // Each track on its own, on the thread pool.
        let tracks: Vec<usize> = (0..self.len()).collect();
        parallel::try_map(&tracks, |&j| {
            deadline.check()?;
            let track: Vec<Vector3<f64>> = self.points.iter().map(|frame| frame[j]).collect();
            let best = factorizations
                .iter()
                .enumerate()
                .map(|(i, f)| (i, depths::fit_track(&track, &f.cameras).1))
                .fold(
                    (0, f64::INFINITY),
                    |best, cur| if cur.1 < best.1 { cur } else { best },
                )
                .0;
            Ok(best)
        })
    }

    /// Depths of all points (frames x P) from the per-motion factorisations.
    pub(crate) fn depths(
        &self,
        labels: &[usize],
        factorizations: &[Factorization],
    ) -> DMatrix<f64> {
        let mut out = DMatrix::from_element(self.frames(), self.len(), 1.0);
        for (group, fact) in labels::groups(labels, factorizations.len())
            .iter()
            .zip(factorizations)
        {
            for (c, &j) in group.iter().enumerate() {
                out.set_column(j, &fact.depths.column(c));
            }
        }
        out
    }

    /// Sturm–Triggs per motion.
    pub(crate) fn factorize(
        &self,
        labels: &[usize],
        n: usize,
        deadline: &Deadline,
    ) -> Result<Vec<Factorization>, SolveError> {
        // Each motion on its own, on the thread pool.
        parallel::try_map(&labels::groups(labels, n), |g| {
            Ok(sturm_triggs::factorize(&self.subset(g), deadline)?)
        })
    }

    /// [`Self::factorize`], where a motion whose tracks are those of a motion of `known` (labels
    /// and their factorisations) takes that motion's factorisation: a factorisation is a function of
    /// its tracks alone, so the result is the same.
    pub(crate) fn refactorize(
        &self,
        labels: &[usize],
        n: usize,
        known: (&[usize], &[Factorization]),
        deadline: &Deadline,
    ) -> Result<Vec<Factorization>, SolveError> {
        let (known_labels, known_facts) = known;
        let before = labels::groups(known_labels, known_facts.len());
        parallel::try_map(&labels::groups(labels, n), |g| {
            match before.iter().position(|b| b == g) {
                Some(i) => Ok(known_facts[i].clone()),
                None => Ok(sturm_triggs::factorize(&self.subset(g), deadline)?),
            }
        })
    }
}

/// Reassignment rounds at most after the alternation.
pub(crate) const POLISH_ROUNDS: usize = 10;

/// The alternation's objective: the total squared rank-4 residual of the balanced per-motion matrices
/// (each has squared norm equal to its number of points).
pub(crate) fn objective(facts: &[Factorization]) -> f64 {
    facts
        .iter()
        .map(|f| f.residual * f.residual * f.depths.ncols() as f64)
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{MultiFrameScene, MultiFrameSpec};

    /// Motions whose tracks are unchanged take the known factorisations, the others are factorised:
    /// the same as factorising every motion, whichever motions changed and however they are numbered.
    #[test]
    fn refactorize_equals_factorize() {
        let scene = MultiFrameScene::generate(&MultiFrameSpec {
            motions: 3,
            points_per_motion: 30,
            frames: 6,
            noise_px: 0.5,
            seed: 3,
            ..MultiFrameSpec::default()
        });
        let data = Normalized::new(&MultiFrameInput {
            frames: scene.frames,
        })
        .unwrap();
        let deadline = Deadline::none();
        let truth = scene.labels;
        let known = data.factorize(&truth, 3, &deadline).unwrap();
        // Two tracks of motion 0 moved to motion 1 (motion 2 unchanged); the motions renumbered;
        // nothing moved.
        let mut moved = truth.clone();
        let of_0: Vec<usize> = (0..moved.len()).filter(|&p| moved[p] == 0).collect();
        moved[of_0[0]] = 1;
        moved[of_0[1]] = 1;
        let renumbered: Vec<usize> = truth.iter().map(|&l| (l + 1) % 3).collect();
        for labels in [moved, renumbered, truth.clone()] {
            let reused = data
                .refactorize(&labels, 3, (&truth, &known), &deadline)
                .unwrap();
            assert_eq!(reused, data.factorize(&labels, 3, &deadline).unwrap());
        }
    }
}
