//! Stage 1 of the two-view pipeline, the data every later stage reads: the correspondences in pixels
//! and in Hartley-normalised coordinates, their Sampson distances to a fundamental matrix, and the
//! rows of their Veronese embedding.

use crate::geometry::fundamental::{homogeneous, sampson_distance, sampson_distances};
use crate::geometry::{normalize, veronese::Veronese, GeometryError};
use crate::solve_error::SolveError;
use crate::two_view::input::TwoViewInput;
use nalgebra::{Matrix3, Vector2, Vector3};

/// Validated correspondences with their Hartley normalisations.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Pixel points, view 1.
    pub x1: Vec<Vector2<f64>>,
    /// Pixel points, view 2.
    pub x2: Vec<Vector2<f64>>,
    /// Hartley normalisation of view 1.
    pub t1: Matrix3<f64>,
    /// Hartley normalisation of view 2.
    pub t2: Matrix3<f64>,
    /// Normalised homogeneous points T1 x1.
    pub y1: Vec<Vector3<f64>>,
    /// Normalised homogeneous points T2 x2.
    pub y2: Vec<Vector3<f64>>,
}

impl Problem {
    /// Check the input (same lengths, finite, not all identical or collinear in either view) and
    /// normalise it.
    pub fn new(input: &TwoViewInput) -> Result<Self, SolveError> {
        input.check()?;
        let t1 = hartley(&input.x1, "x1")?;
        let t2 = hartley(&input.x2, "x2")?;
        Ok(Self {
            y1: normalize::apply_all(&t1, &input.x1),
            y2: normalize::apply_all(&t2, &input.x2),
            x1: input.x1.clone(),
            x2: input.x2.clone(),
            t1,
            t2,
        })
    }

    /// The same correspondences normalised by given maps (e.g. K^-1 for calibrated cameras): y = T x.
    /// Checks only that every normalised point is finite.
    pub fn normalised_by(
        input: &TwoViewInput,
        t1: Matrix3<f64>,
        t2: Matrix3<f64>,
    ) -> Result<Self, SolveError> {
        let map = |t: &Matrix3<f64>, pts: &[Vector2<f64>]| -> Option<Vec<Vector3<f64>>> {
            pts.iter()
                .map(|p| {
                    let y = t * Vector3::new(p.x, p.y, 1.0);
                    (y.z != 0.0 && y.iter().all(|v| v.is_finite())).then(|| y / y.z)
                })
                .collect()
        };
        let (Some(y1), Some(y2)) = (map(&t1, &input.x1), map(&t2, &input.x2)) else {
            return Err(SolveError::Degenerate(
                "a point has no finite normalised coordinates".into(),
            ));
        };
        Ok(Self {
            x1: input.x1.clone(),
            x2: input.x2.clone(),
            t1,
            t2,
            y1,
            y2,
        })
    }

    /// The correspondences `idx` as a problem of their own (Hartley-normalised anew).
    pub fn subset(&self, idx: &[usize]) -> Result<Self, SolveError> {
        Self::new(&self.pixels_of(idx))
    }

    /// The pixel correspondences `idx`, in that order.
    pub fn pixels_of(&self, idx: &[usize]) -> TwoViewInput {
        let pick = |pts: &[Vector2<f64>]| idx.iter().map(|&j| pts[j]).collect();
        TwoViewInput {
            x1: pick(&self.x1),
            x2: pick(&self.x2),
        }
    }

    /// Number of correspondences.
    pub fn len(&self) -> usize {
        self.x1.len()
    }

    /// Sampson distance (px) of correspondence `j` to the pixel F `f`: the solver's one Sampson
    /// routine.
    #[inline]
    pub fn sampson(&self, f: &Matrix3<f64>, j: usize) -> f64 {
        sampson_distance(f, &homogeneous(&self.x1[j]), &homogeneous(&self.x2[j]))
    }

    /// Sampson distances (px) of the correspondences `points` to `f`.
    pub fn sampson_of(&self, f: &Matrix3<f64>, points: &[usize]) -> Vec<f64> {
        let mut out = vec![0.0; points.len()];
        sampson_distances(f, &self.x1, &self.x2, points, &mut out);
        out
    }

    /// Squared Sampson distances (px^2) of the correspondences `points` to each F: [F][point].
    pub fn squared_sampson(
        &self,
        fundamentals: &[Matrix3<f64>],
        points: impl Iterator<Item = usize> + Clone,
    ) -> Vec<Vec<f64>> {
        fundamentals
            .iter()
            .map(|f| points.clone().map(|j| self.sampson(f, j).powi(2)).collect())
            .collect()
    }

    /// Whether there are no correspondences (never true for a constructed problem).
    pub fn is_empty(&self) -> bool {
        self.x1.is_empty()
    }
}

#[cfg(test)]
impl Problem {
    /// The problem of a synthetic scene's correspondences (tests).
    pub(crate) fn of_scene(scene: &crate::synth::Scene) -> Self {
        Self::new(&TwoViewInput {
            x1: scene.x1.clone(),
            x2: scene.x2.clone(),
        })
        .expect("a synthetic scene is a valid problem")
    }
}

fn hartley(points: &[Vector2<f64>], name: &str) -> Result<Matrix3<f64>, SolveError> {
    let t = normalize::hartley(points)
        .map_err(|GeometryError::Degenerate(m)| SolveError::Degenerate(format!("{name}: {m}")))?;
    if normalize::is_collinear(points) {
        return Err(SolveError::Degenerate(format!(
            "{name}: all points are collinear"
        )));
    }
    Ok(t)
}

/// Call `f(j, row j of L_n)` for every correspondence in order, without holding L_n (N x M_n^2, row j
/// kron(nu_n(y1_j), nu_n(y2_j))^T, so that L_n vec(M) = 0 with vec column-major); stop at the first
/// error `f` returns.
pub fn try_for_each_embedded_row<E>(
    problem: &Problem,
    n: usize,
    mut f: impl FnMut(usize, &[f64]) -> Result<(), E>,
) -> Result<(), E> {
    let map = Veronese::new(3, n);
    let m = map.dim();
    let (mut row, mut a, mut b) = (vec![0.0; m * m], vec![0.0; m], vec![0.0; m]);
    for (j, (p, q)) in problem.y1.iter().zip(&problem.y2).enumerate() {
        map.embed_into(p.as_slice(), &mut a);
        map.embed_into(q.as_slice(), &mut b);
        for (chunk, &as_) in row.chunks_exact_mut(m).zip(&a) {
            for (cell, &br) in chunk.iter_mut().zip(&b) {
                *cell = as_ * br;
            }
        }
        f(j, &row)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn problem_rejects_bad_input() {
        let pts = |v: &[(f64, f64)]| {
            v.iter()
                .map(|&(x, y)| Vector2::new(x, y))
                .collect::<Vec<_>>()
        };
        let good = pts(&[(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (3.0, 2.0)]);
        let short = TwoViewInput {
            x1: good.clone(),
            x2: good[..3].to_vec(),
        };
        assert!(matches!(
            Problem::new(&short),
            Err(SolveError::InvalidInput { .. })
        ));
        let mut nan = good.clone();
        nan[2].y = f64::NAN;
        match Problem::new(&TwoViewInput {
            x1: good.clone(),
            x2: nan,
        }) {
            Err(SolveError::InvalidInput { path, .. }) => {
                assert_eq!(path.as_deref(), Some("x2[2][1]"))
            }
            other => panic!("{other:?}"),
        }
        let same = vec![Vector2::new(4.0, 4.0); 4];
        assert!(matches!(
            Problem::new(&TwoViewInput {
                x1: same,
                x2: good.clone()
            }),
            Err(SolveError::Degenerate(_))
        ));
        let line = pts(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 3.0)]);
        assert!(matches!(
            Problem::new(&TwoViewInput {
                x1: good.clone(),
                x2: line
            }),
            Err(SolveError::Degenerate(_))
        ));
    }
}
