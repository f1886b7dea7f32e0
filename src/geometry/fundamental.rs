//! The fundamental matrix of one rigid motion: the normalised 8-point estimate with rank-2 projection,
//! the Sampson distance of a correspondence, and the epipoles. All in pixels: x2^T F x1 = 0 for
//! homogeneous pixel points x = (x, y, 1).

use super::eigen::symmetric_eigen;
use super::{canonical_matrix, canonical_vector, normalize, nullspace, GeometryError};
use nalgebra::{DMatrix, Matrix3, SMatrix, SVector, Vector2, Vector3};

/// Homogeneous pixel point (x, y, 1).
pub fn homogeneous(p: &Vector2<f64>) -> Vector3<f64> {
    Vector3::new(p.x, p.y, 1.0)
}

/// The row kron(x1, x2)^T of the epipolar equation x2^T F x1 = vec(F) . kron(x1, x2), with vec
/// column-major (nalgebra's storage order), so the null vector is F's column-major storage.
pub fn epipolar_row(x1: &Vector3<f64>, x2: &Vector3<f64>) -> [f64; 9] {
    let mut row = [0.0; 9];
    for s in 0..3 {
        for r in 0..3 {
            row[3 * s + r] = x1[s] * x2[r];
        }
    }
    row
}

/// Least-squares F (unit norm, not rank-projected) from homogeneous correspondences in any fixed
/// coordinates: the smallest right singular vector of the stacked epipolar rows.
pub fn linear_fundamental(x1: &[Vector3<f64>], x2: &[Vector3<f64>]) -> Matrix3<f64> {
    let mut a = DMatrix::zeros(x1.len(), 9);
    for (i, (p, q)) in x1.iter().zip(x2).enumerate() {
        for (j, v) in epipolar_row(p, q).iter().enumerate() {
            a[(i, j)] = *v;
        }
    }
    let (v, _) = nullspace::null_vector(&a);
    Matrix3::from_column_slice(v.as_slice())
}

/// Sum of r r^T over the epipolar rows r of correspondences, to fit F to many points cheaply.
#[derive(Debug, Clone, Copy)]
pub struct EpipolarGram {
    gram: SMatrix<f64, 9, 9>,
    count: usize,
}

impl Default for EpipolarGram {
    fn default() -> Self {
        Self {
            gram: SMatrix::zeros(),
            count: 0,
        }
    }
}

impl EpipolarGram {
    /// Add one homogeneous correspondence.
    pub fn add(&mut self, x1: &Vector3<f64>, x2: &Vector3<f64>) {
        let r = SVector::<f64, 9>::from(epipolar_row(x1, x2));
        self.gram.syger(1.0, &r, &r, 1.0);
        self.count += 1;
    }

    /// Correspondences added.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The least-squares F (unit norm, not rank-projected): the eigenvector of the smallest eigenvalue.
    /// Forming the Gram matrix squares the condition number, so this is for well-normalised
    /// coordinates where a hypothesis is wanted; [`linear_fundamental`] is the accurate route.
    pub fn fundamental(&self) -> Matrix3<f64> {
        let mut full = self.gram;
        full.fill_upper_triangle_with_lower_triangle();
        let eigen = symmetric_eigen(full);
        Matrix3::from_column_slice(
            eigen
                .eigenvectors
                .column(eigen.eigenvalues.imin())
                .as_slice(),
        )
    }
}

/// The closest rank-2 matrix in Frobenius norm (smallest singular value set to zero).
pub fn project_rank2(f: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = f.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return *f;
    };
    let mut s = svd.singular_values;
    let imin = s.imin();
    s[imin] = 0.0;
    u * Matrix3::from_diagonal(&s) * v_t
}

/// Normalised 8-point algorithm: Hartley-normalise each image, solve linearly, project to rank 2,
/// map back to pixels. Returns the canonical F (unit norm, largest entry positive). Needs >= 8
/// correspondences, not all identical in either image.
pub fn eight_point(
    x1: &[Vector2<f64>],
    x2: &[Vector2<f64>],
) -> Result<Matrix3<f64>, GeometryError> {
    normalised_eight_point(x1, x2, linear_fundamental)
}

/// [`eight_point`] with the linear step solved through the [`EpipolarGram`]: several times cheaper
/// on many points, slightly less accurate; for the many refits of hypotheses.
pub fn eight_point_gram(
    x1: &[Vector2<f64>],
    x2: &[Vector2<f64>],
) -> Result<Matrix3<f64>, GeometryError> {
    normalised_eight_point(x1, x2, |y1, y2| {
        let mut gram = EpipolarGram::default();
        y1.iter().zip(y2).for_each(|(p, q)| gram.add(p, q));
        gram.fundamental()
    })
}

/// Hartley-normalise each image, solve linearly with `linear`, project to rank 2, map back to pixels.
fn normalised_eight_point(
    x1: &[Vector2<f64>],
    x2: &[Vector2<f64>],
    linear: impl Fn(&[Vector3<f64>], &[Vector3<f64>]) -> Matrix3<f64>,
) -> Result<Matrix3<f64>, GeometryError> {
    if x1.len() != x2.len() {
        return Err(GeometryError::Degenerate(
            "x1 and x2 differ in length".into(),
        ));
    }
    if x1.len() < 8 {
        return Err(GeometryError::Degenerate(format!(
            "the 8-point algorithm needs at least 8 correspondences, got {}",
            x1.len()
        )));
    }
    let t1 = normalize::hartley(x1)?;
    let t2 = normalize::hartley(x2)?;
    let f = linear(
        &normalize::apply_all(&t1, x1),
        &normalize::apply_all(&t2, x2),
    );
    let f = normalize::denormalize_fundamental(&project_rank2(&f), &t1, &t2);
    Ok(canonical_matrix(&f))
}

/// Hartley-normalised 7-point algorithm: the one to three F (canonical, rank 2, pixels) through
/// exactly 7 correspondences. The 2-D null space {F1, F2} of the epipolar rows gives the pencil
/// l F1 + (1 - l) F2, whose determinant is a cubic in l; each real root is a solution. Empty when the
/// points are degenerate (identical, or a null space of more than two dimensions).
pub fn seven_point(x1: &[Vector2<f64>; 7], x2: &[Vector2<f64>; 7]) -> Vec<Matrix3<f64>> {
    let (Ok(t1), Ok(t2)) = (normalize::hartley(x1), normalize::hartley(x2)) else {
        return Vec::new();
    };
    let rows: [[f64; 9]; 7] = std::array::from_fn(|j| {
        epipolar_row(
            &normalize::apply(&t1, &x1[j]),
            &normalize::apply(&t2, &x2[j]),
        )
    });
    let Some([f1, f2]) = null_space_7x9(&rows) else {
        return Vec::new();
    };
    let (f1, f2) = (
        Matrix3::from_column_slice(&f1),
        Matrix3::from_column_slice(&f2),
    );
    let pencil = |l: f64| f1 * l + f2 * (1.0 - l);
    let cubic = cubic_through(|l| pencil(l).determinant());
    crate::geometry::polynomial::real_cubic_roots(&cubic)
        .into_iter()
        .map(|l| canonical_matrix(&normalize::denormalize_fundamental(&pencil(l), &t1, &t2)))
        .collect()
}

/// An orthonormal basis of the null space of 7 epipolar rows (a 7 x 9 matrix A), or None when A has
/// rank below 7 (its smallest pivot at most 1e-6 of its largest: the points are degenerate). Householder
/// QR with column pivoting of A^T (9 x 7): the last two columns of the orthogonal factor are orthogonal
/// to every row of A. Several times cheaper than the eigenvectors of the 9 x 9 Gram matrix A^T A, and
/// without squaring A's condition.
fn null_space_7x9(rows: &[[f64; 9]; 7]) -> Option<[[f64; 9]; 2]> {
    // cols[k] is column k of A^T, i.e. row k of A; reflected in place.
    let mut cols = *rows;
    let mut vs = [[0.0f64; 9]; 7];
    let mut pivots = [0.0f64; 7];
    for k in 0..7 {
        // Pivot: the remaining column with the largest norm below row k.
        let norm2 = |c: &[f64; 9]| c[k..].iter().map(|v| v * v).sum::<f64>();
        let best = (k..7)
            .max_by(|&a, &b| norm2(&cols[a]).total_cmp(&norm2(&cols[b])))
            .unwrap_or(k);
        cols.swap(k, best);
        let alpha = norm2(&cols[k]).sqrt();
        pivots[k] = alpha;
        if !(alpha > 0.0) || !alpha.is_finite() {
            return None;
        }
        // v = x + sign(x_k) |x| e_k; H = I - 2 v v^T / v^T v maps x to -sign(x_k) |x| e_k.
        let mut v = [0.0f64; 9];
        v[k..].copy_from_slice(&cols[k][k..]);
        v[k] += alpha.copysign(v[k]);
        let vv: f64 = v[k..].iter().map(|x| x * x).sum();
        for c in cols.iter_mut().skip(k + 1) {
            let d: f64 = (k..9).map(|i| v[i] * c[i]).sum::<f64>() * 2.0 / vv;
            for i in k..9 {
                c[i] -= d * v[i];
            }
        }
        let inv = 1.0 / vv.sqrt();
        v.iter_mut().for_each(|x| *x *= inv);
        vs[k] = v;
    }
    if pivots[6] <= 1e-6 * pivots[0] {
        return None;
    }
    // Q e_7 and Q e_8 with Q = H_0 H_1 ... H_6 (each H_k = I - 2 v_k v_k^T, v_k unit).
    Some([7, 8].map(|j| {
        let mut e = [0.0f64; 9];
        e[j] = 1.0;
        for v in vs.iter().rev() {
            let d = 2.0 * (0..9).map(|i| v[i] * e[i]).sum::<f64>();
            for i in 0..9 {
                e[i] -= d * v[i];
            }
        }
        e
    }))
}

/// Coefficients c0..c3 of the cubic p(l) from its values at l = -1, 0, 1, 2 (exact for a cubic):
/// c2 = (p(1) + p(-1)) / 2 - p(0), c1 + c3 = (p(1) - p(-1)) / 2, 2 c1 + 8 c3 = p(2) - p(0) - 4 c2.
fn cubic_through(p: impl Fn(f64) -> f64) -> [f64; 4] {
    let (m, z, o, t) = (p(-1.0), p(0.0), p(1.0), p(2.0));
    let c2 = 0.5 * (o + m) - z;
    let c3 = (t - z - 4.0 * c2 - (o - m)) / 6.0;
    let c1 = 0.5 * (o - m) - c3;
    [z, c1, c2, c3]
}

/// First-order geometric error (Sampson distance, in the units of the points) of x1 <-> x2 under F:
/// |x2^T F x1| / sqrt((F x1)_1^2 + (F x1)_2^2 + (F^T x2)_1^2 + (F^T x2)_2^2).
#[inline]
pub fn sampson_distance(f: &Matrix3<f64>, x1: &Vector3<f64>, x2: &Vector3<f64>) -> f64 {
    let fx1 = f * x1;
    let ftx2 = f.transpose() * x2;
    let r = x2.dot(&fx1);
    let g = fx1.x * fx1.x + fx1.y * fx1.y + ftx2.x * ftx2.x + ftx2.y * ftx2.y;
    if g <= 0.0 {
        return if r == 0.0 { 0.0 } else { f64::INFINITY };
    }
    r.abs() / g.sqrt()
}

/// [`sampson_distance`] of the pixel correspondences x1[j] <-> x2[j] for each j of `idx`, written to
/// `out` (as long as `idx`): the same values bit for bit (the same operations in the same order), in
/// a loop without branches that the compiler vectorises, on four lanes where the CPU has AVX2
/// ([`super::simd`]).
#[inline]
pub fn sampson_distances(
    f: &Matrix3<f64>,
    x1: &[Vector2<f64>],
    x2: &[Vector2<f64>],
    idx: &[usize],
    out: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if super::simd::avx2() {
        // SAFETY: the CPU has AVX2, the only feature the function enables.
        return unsafe { sampson_distances_avx2(f, x1, x2, idx, out) };
    }
    sampson_distances_of(f, x1, x2, idx, out)
}

/// [`sampson_distances`] compiled for AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn sampson_distances_avx2(
    f: &Matrix3<f64>,
    x1: &[Vector2<f64>],
    x2: &[Vector2<f64>],
    idx: &[usize],
    out: &mut [f64],
) {
    sampson_distances_of(f, x1, x2, idx, out)
}

/// The body of [`sampson_distances`], inlined into each of its compilations.
#[inline(always)]
fn sampson_distances_of(
    f: &Matrix3<f64>,
    x1: &[Vector2<f64>],
    x2: &[Vector2<f64>],
    idx: &[usize],
    out: &mut [f64],
) {
    const LANES: usize = 8;
    let m: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| f[(r, c)]));
    for (out, idx) in out.chunks_mut(LANES).zip(idx.chunks(LANES)) {
        // Gathered into contiguous lanes first, so that the arithmetic below is vectorised.
        let (mut px, mut py, mut qx, mut qy) =
            ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for (k, &j) in idx.iter().enumerate() {
            (px[k], py[k], qx[k], qy[k]) = (x1[j].x, x1[j].y, x2[j].x, x2[j].y);
        }
        let mut d = [0.0; LANES];
        for k in 0..LANES {
            let (px, py, qx, qy) = (px[k], py[k], qx[k], qy[k]);
            // F x1 and the first two entries of F^T x2, as nalgebra's products sum them.
            let a0 = m[0][0] * px + m[0][1] * py + m[0][2];
            let a1 = m[1][0] * px + m[1][1] * py + m[1][2];
            let a2 = m[2][0] * px + m[2][1] * py + m[2][2];
            let b0 = m[0][0] * qx + m[1][0] * qy + m[2][0];
            let b1 = m[0][1] * qx + m[1][1] * qy + m[2][1];
            let r = qx * a0 + qy * a1 + a2;
            let g = a0 * a0 + a1 * a1 + b0 * b0 + b1 * b1;
            let degenerate = if r == 0.0 { 0.0 } else { f64::INFINITY };
            d[k] = if g <= 0.0 {
                degenerate
            } else {
                r.abs() / g.sqrt()
            };
        }
        out.copy_from_slice(&d[..out.len()]);
    }
}

/// The epipoles of F as unit homogeneous vectors with canonical sign: (e1, e2) with F e1 = 0 (view 1)
/// and e2^T F = 0 (view 2), the singular vectors of the smallest singular value.
pub fn epipoles(f: &Matrix3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let svd = f.svd(true, true);
    let imin = svd.singular_values.imin();
    let mut e1 = svd
        .v_t
        .map(|v| v.row(imin).transpose())
        .unwrap_or_else(Vector3::z);
    let mut e2 = svd
        .u
        .map(|u| u.column(imin).into_owned())
        .unwrap_or_else(Vector3::z);
    canonical_vector(&mut e1);
    canonical_vector(&mut e2);
    (e1, e2)
}

/// The skew-symmetric matrix [t]x with [t]x v = t x v.
pub fn cross_matrix(t: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -t.z, t.y, t.z, 0.0, -t.x, -t.y, t.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::projective_distance;
    use crate::synth::{Scene, SceneSpec};
    use rand::{Rng, SeedableRng};

    #[test]
    fn seven_point_has_the_true_f_among_its_solutions_on_exact_data() {
        for seed in 0..10 {
            let scene = Scene::generate(&SceneSpec {
                motions: 1,
                points_per_motion: 7,
                seed,
                ..SceneSpec::default()
            });
            let x1: [Vector2<f64>; 7] = std::array::from_fn(|j| scene.x1[j]);
            let x2: [Vector2<f64>; 7] = std::array::from_fn(|j| scene.x2[j]);
            let fs = seven_point(&x1, &x2);
            assert!(
                (1..=3).contains(&fs.len()),
                "seed {seed}: {} solutions",
                fs.len()
            );
            let best = fs
                .iter()
                .map(|f| projective_distance(f, &scene.fundamentals[0]))
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-7, "seed {seed}: closest solution {best}");
            for f in &fs {
                assert!(f.determinant().abs() < 1e-9, "seed {seed}: not rank 2");
                for j in 0..7 {
                    let d = sampson_distance(f, &homogeneous(&x1[j]), &homogeneous(&x2[j]));
                    assert!(d < 1e-6, "seed {seed}: point {j} at {d} px");
                }
            }
        }
    }

    #[test]
    fn seven_point_rejects_repeated_points() {
        let p = Vector2::new(10.0, 20.0);
        let mut x1 = [p; 7];
        x1[0] = Vector2::new(30.0, 5.0);
        assert!(seven_point(&x1, &x1).is_empty());
    }

    #[test]
    fn null_space_7x9_is_orthonormal_and_orthogonal_to_every_row() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..20 {
            let rows: [[f64; 9]; 7] =
                std::array::from_fn(|_| std::array::from_fn(|_| rng.gen_range(-1.0..1.0)));
            let [u, v] = null_space_7x9(&rows).expect("a random 7 x 9 matrix has rank 7");
            let dot = |a: &[f64; 9], b: &[f64; 9]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
            assert!((dot(&u, &u) - 1.0).abs() < 1e-12 && (dot(&v, &v) - 1.0).abs() < 1e-12);
            assert!(dot(&u, &v).abs() < 1e-12);
            for r in &rows {
                assert!(dot(r, &u).abs() < 1e-12 && dot(r, &v).abs() < 1e-12);
            }
        }
        // Rank 6: one row a combination of two others.
        let mut rows: [[f64; 9]; 7] =
            std::array::from_fn(|_| std::array::from_fn(|_| rng.gen_range(-1.0..1.0)));
        rows[6] = std::array::from_fn(|i| 2.0 * rows[0][i] - rows[3][i]);
        assert!(null_space_7x9(&rows).is_none());
    }

    #[test]
    fn cubic_through_four_values_is_exact() {
        let c = [0.5, -2.0, 3.0, 1.5];
        let p = |l: f64| c[0] + c[1] * l + c[2] * l * l + c[3] * l * l * l;
        let got = cubic_through(p);
        for (a, b) in got.iter().zip(&c) {
            assert!((a - b).abs() < 1e-12);
        }
    }

    #[test]
    fn eight_point_is_exact_on_noise_free_data() {
        for seed in 0..5 {
            let scene = Scene::generate(&SceneSpec {
                motions: 1,
                points_per_motion: 40,
                noise_px: 0.0,
                seed,
                ..SceneSpec::default()
            });
            let f = eight_point(&scene.x1, &scene.x2).unwrap();
            let truth = scene.fundamentals[0];
            assert!(projective_distance(&f, &truth) < 1e-8, "seed {seed}");
            assert!(f.determinant().abs() < 1e-12);
            for (p, q) in scene.x1.iter().zip(&scene.x2) {
                assert!(sampson_distance(&f, &homogeneous(p), &homogeneous(q)) < 1e-6);
            }
            let (e1, e2) = epipoles(&f);
            assert!((f * e1).norm() < 1e-10 && (f.transpose() * e2).norm() < 1e-10);
        }
    }

    #[test]
    fn gram_eight_point_is_exact_on_noise_free_data() {
        for seed in 0..5 {
            let scene = Scene::generate(&SceneSpec {
                motions: 1,
                points_per_motion: 40,
                noise_px: 0.0,
                seed,
                ..SceneSpec::default()
            });
            let d = projective_distance(
                &eight_point_gram(&scene.x1, &scene.x2).unwrap(),
                &scene.fundamentals[0],
            );
            assert!(d < 1e-8, "seed {seed}: {d}");
        }
    }

    #[test]
    fn eight_point_rejects_too_few_and_identical_points() {
        let p = vec![Vector2::new(1.0, 2.0); 10];
        assert!(eight_point(&p, &p).is_err());
        assert!(eight_point(&p[..5], &p[..5]).is_err());
    }

    #[test]
    fn batched_sampson_distances_equal_the_single_ones_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..2000 {
            let f = Matrix3::from_fn(|_, _| {
                rng.gen_range(-1.0..1.0) * 10f64.powi(rng.gen_range(-6..3))
            });
            let pt = |rng: &mut rand_chacha::ChaCha8Rng| {
                Vector2::new(rng.gen_range(-800.0..800.0), rng.gen_range(-800.0..800.0))
            };
            let x1: Vec<Vector2<f64>> = (0..16).map(|_| pt(&mut rng)).collect();
            let x2: Vec<Vector2<f64>> = (0..16).map(|_| pt(&mut rng)).collect();
            let idx: Vec<usize> = (0..16).rev().collect();
            let mut out = [0.0; 16];
            sampson_distances(&f, &x1, &x2, &idx, &mut out);
            // The plain x86-64 compilation too (the call above takes the AVX2 one where the CPU
            // has it), on a last chunk shorter than the lanes.
            let mut plain = [0.0; 13];
            sampson_distances_of(&f, &x1, &x2, &idx[..13], &mut plain);
            for (k, &j) in idx.iter().enumerate() {
                let d = sampson_distance(&f, &homogeneous(&x1[j]), &homogeneous(&x2[j]));
                assert_eq!(out[k].to_bits(), d.to_bits(), "{f} {j}");
                if k < 13 {
                    assert_eq!(plain[k].to_bits(), d.to_bits(), "{f} {j}");
                }
            }
        }
        // Zero gradient: 0 on the variety, infinite off it.
        let mut f = Matrix3::zeros();
        let (p, q) = ([Vector2::new(1.0, 2.0)], [Vector2::new(3.0, 4.0)]);
        let mut out = [1.0];
        sampson_distances(&f, &p, &q, &[0], &mut out);
        assert_eq!(out[0], 0.0);
        f[(2, 2)] = 1.0;
        sampson_distances(&f, &p, &q, &[0], &mut out);
        assert_eq!(out[0], f64::INFINITY);
    }

    #[test]
    fn sampson_distance_of_a_shifted_point() {
        // F of a pure horizontal translation: epipolar lines are rows y2 = y1.
        let f = cross_matrix(&Vector3::new(1.0, 0.0, 0.0));
        let d = sampson_distance(
            &f,
            &Vector3::new(3.0, 5.0, 1.0),
            &Vector3::new(9.0, 7.0, 1.0),
        );
        // distance of 2 px in y, split over both images: 2 / sqrt 2
        assert!((d - 2.0 / 2f64.sqrt()).abs() < 1e-12);
    }
}
