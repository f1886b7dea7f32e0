//! Stage 2 of the two-view pipeline, the closed form.
//!
//! The multibody fundamental matrix M (nu_n(x2)^T M nu_n(x1) = prod_i x2^T F_i x1), epipolar transfer
//! by both routes, and the multibody epipole (DESIGN.md §3 steps 2, 4, 5). All in Hartley-normalised
//! coordinates of the [`Problem`].

use crate::geometry::{nullspace, polynomial, veronese::Veronese};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use rand::Rng;

/// The multibody F of n motions.
#[derive(Debug, Clone)]
pub struct Multibody {
    /// Number of motions n.
    pub n: usize,
    /// M (M_n x M_n), unit Frobenius norm, largest entry positive.
    pub matrix: DMatrix<f64>,
    map: Veronese,
}

impl Multibody {
    /// Wrap an M_n x M_n matrix, scaling it to canonical form.
    pub fn from_matrix(matrix: DMatrix<f64>, n: usize) -> Self {
        let norm = matrix.norm();
        let largest = matrix
            .iter()
            .copied()
            .fold(0.0f64, |a, v| if v.abs() > a.abs() { v } else { a });
        let matrix = if norm > 0.0 {
            matrix * (largest.signum() / norm)
        } else {
            matrix
        };
        Self {
            n,
            matrix,
            map: Veronese::new(3, n),
        }
    }

    /// From the right singular vector of L_n (column-major vec(M)).
    pub fn from_null_vector(v: &DVector<f64>, n: usize) -> Self {
        let m = Veronese::new(3, n).dim();
        Self::from_matrix(DMatrix::from_column_slice(m, m, v.as_slice()), n)
    }

    /// Derivative route: the epipolar line of y1 <-> y2 in view 2, D nu_n(y2)^T M nu_n(y1) (unit),
    /// parallel to F_i y1 for the point's own motion i. None when the gradient vanishes.
    pub fn line_by_derivative(&self, y1: &Vector3<f64>, y2: &Vector3<f64>) -> Option<Vector3<f64>> {
        let coeffs = &self.matrix * self.map.embed(y1.as_slice());
        let mut l = Vector3::zeros();
        self.map
            .gradient(y2.as_slice(), coeffs.as_slice(), l.as_mut_slice());
        let norm = l.norm();
        (norm > 0.0 && norm.is_finite()).then(|| l / norm)
    }

    /// Factorisation route: M nu_n(y1) is the product of the n epipolar lines of y1 in view 2; factor
    /// it and keep the line closest to y2 (unit).
    pub fn line_by_factorization<R: Rng>(
        &self,
        y1: &Vector3<f64>,
        y2: &Vector3<f64>,
        rng: &mut R,
    ) -> Option<Vector3<f64>> {
        let coeffs = &self.matrix * self.map.embed(y1.as_slice());
        let (lines, _) = polynomial::factor_linear_forms(&coeffs, self.n, rng).ok()?;
        lines
            .into_iter()
            .min_by(|a, b| point_line_distance(y2, a).total_cmp(&point_line_distance(y2, b)))
    }
}

/// Distance from a homogeneous point (w = 1) to a line l, in the point's units.
pub fn point_line_distance(y: &Vector3<f64>, l: &Vector3<f64>) -> f64 {
    l.dot(y).abs() / l.xy().norm().max(f64::MIN_POSITIVE)
}

/// The multibody epipole: the coefficient vector e (M_n) of prod_i (e_i^T l), the least-squares null
/// vector of the matrix with rows nu_n(l_j)^T.
pub fn multibody_epipole(lines: &[Vector3<f64>], n: usize) -> DVector<f64> {
    let map = Veronese::new(3, n);
    let mut a = DMatrix::zeros(map.dim(), lines.len());
    for (mut column, l) in a.column_iter_mut().zip(lines) {
        map.embed_into(l.as_slice(), column.as_mut_slice());
    }
    let a = a.transpose();
    nullspace::null_vector(&a).0
}

/// The multibody F of known F_i (in the coordinates the F_i map between): the M_n x M_n matrix with
/// nu_n(x2)^T M nu_n(x1) = prod_i x2^T F_i x1, by expanding the product of bilinear forms.
pub fn from_fundamentals(fs: &[Matrix3<f64>]) -> DMatrix<f64> {
    use crate::geometry::veronese::{dimension, exponents, monomial_index, scales};
    // P[(alpha, beta)]: unscaled coefficient of x2^alpha x1^beta.
    let mut p = DMatrix::from_element(1, 1, 1.0);
    for (k, f) in fs.iter().enumerate() {
        let m = dimension(k + 1);
        let mut next = DMatrix::zeros(m, m);
        let exps = exponents(3, k);
        for (a, ea) in exps.iter().enumerate() {
            for (b, eb) in exps.iter().enumerate() {
                for r in 0..3 {
                    for s in 0..3 {
                        let (mut ra, mut sb) = (ea.clone(), eb.clone());
                        ra[r] += 1;
                        sb[s] += 1;
                        next[(monomial_index(&ra), monomial_index(&sb))] += p[(a, b)] * f[(r, s)];
                    }
                }
            }
        }
        p = next;
    }
    let s = scales(3, fs.len());
    DMatrix::from_fn(p.nrows(), p.ncols(), |a, b| p[(a, b)] / (s[a] * s[b]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::fundamental::epipoles;
    use crate::geometry::normalize;
    use crate::geometry::veronese::embed3;
    use crate::synth::{Scene, SceneSpec};
    use crate::two_view::problem::{try_for_each_embedded_row, Problem};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The embedded data matrix L_n (N x M_n^2) held whole, row j as `try_for_each_embedded_row` gives it.
    fn embedded_data(problem: &Problem, n: usize) -> DMatrix<f64> {
        let m = Veronese::new(3, n).dim();
        let mut l = DMatrix::zeros(problem.len(), m * m);
        try_for_each_embedded_row(problem, n, |j, row| {
            l.row_mut(j).copy_from_slice(row);
            Ok::<(), ()>(())
        })
        .unwrap();
        l
    }

    fn scene(n: usize, seed: u64) -> (Scene, Problem) {
        let s = Scene::generate(&SceneSpec {
            motions: n,
            points_per_motion: 260 / n + 20,
            seed,
            ..SceneSpec::default()
        });
        let p = Problem::of_scene(&s);
        (s, p)
    }

    /// The true F_i in the problem's normalised coordinates.
    fn normalised_truth(s: &Scene, p: &Problem) -> Vec<Matrix3<f64>> {
        let (i1, i2) = (normalize::inverse(&p.t1), normalize::inverse(&p.t2));
        s.fundamentals
            .iter()
            .map(|f| i2.transpose() * f * i1)
            .collect()
    }

    #[test]
    fn multibody_matrix_of_known_fundamentals_reproduces_the_product() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for n in 1..=5 {
            let fs: Vec<Matrix3<f64>> = (0..n)
                .map(|_| Matrix3::from_fn(|_, _| rng.gen_range(-1.0..1.0)))
                .collect();
            let m = from_fundamentals(&fs);
            for _ in 0..20 {
                let x1 = Vector3::from_fn(|_, _| rng.gen_range(-2.0..2.0));
                let x2 = Vector3::from_fn(|_, _| rng.gen_range(-2.0..2.0));
                let direct: f64 = fs.iter().map(|f| x2.dot(&(f * x1))).product();
                let via = embed3(&x2, n).dot(&(&m * embed3(&x1, n)));
                assert!(
                    (direct - via).abs() <= 1e-12 * direct.abs().max(1e-3),
                    "n={n}"
                );
            }
        }
    }

    #[test]
    fn epipoles_annihilate_the_multibody_matrix() {
        for n in 1..=4 {
            let (s, p) = scene(n, 3);
            let fs = normalised_truth(&s, &p);
            let m = from_fundamentals(&fs);
            for f in &fs {
                let (e1, e2) = epipoles(f);
                assert!(
                    (embed3(&e2, n).transpose() * &m).amax() < 1e-10 * m.amax(),
                    "n={n}"
                );
                assert!((&m * embed3(&e1, n)).amax() < 1e-10 * m.amax(), "n={n}");
            }
        }
    }

    #[test]
    fn null_vector_of_embedded_data_is_the_true_multibody_matrix() {
        for n in 1..=4 {
            let (s, p) = scene(n, 5);
            let truth = Multibody::from_matrix(from_fundamentals(&normalised_truth(&s, &p)), n);
            let (v, sigma) = nullspace::null_vector(&embedded_data(&p, n));
            let est = Multibody::from_null_vector(&v, n);
            assert!(sigma < 1e-10, "n={n} sigma={sigma}");
            assert!((est.matrix - truth.matrix).amax() < 1e-8, "n={n}");
        }
    }

    #[test]
    fn both_transfer_routes_give_the_own_motions_epipolar_line() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for n in 2..=4 {
            let (s, p) = scene(n, 8);
            let fs = normalised_truth(&s, &p);
            let mb = Multibody::from_matrix(from_fundamentals(&fs), n);
            for j in (0..p.len()).step_by(17) {
                let truth = (fs[s.labels[j]] * p.y1[j]).normalize();
                let d = mb.line_by_derivative(&p.y1[j], &p.y2[j]).unwrap();
                let f = mb
                    .line_by_factorization(&p.y1[j], &p.y2[j], &mut rng)
                    .unwrap();
                for l in [d, f] {
                    assert!(
                        (l - truth).norm().min((l + truth).norm()) < 1e-8,
                        "n={n} j={j}"
                    );
                }
            }
        }
    }

    #[test]
    fn multibody_epipole_factors_into_the_view2_epipoles() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for n in 2..=4 {
            let (s, p) = scene(n, 9);
            let fs = normalised_truth(&s, &p);
            let lines: Vec<Vector3<f64>> = (0..p.len())
                .map(|j| (fs[s.labels[j]] * p.y1[j]).normalize())
                .collect();
            let (found, residual) =
                polynomial::factor_linear_forms(&multibody_epipole(&lines, n), n, &mut rng)
                    .unwrap();
            assert!(residual < 1e-9);
            for f in &fs {
                let e2 = epipoles(f).1;
                let best = found
                    .iter()
                    .map(|e| (e - e2).norm().min((e + e2).norm()))
                    .fold(f64::INFINITY, f64::min);
                assert!(best < 1e-8, "n={n} best={best}");
            }
        }
    }
}
