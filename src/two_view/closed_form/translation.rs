//! The closed form for bodies that only translate (DESIGN.md §3, special cases): F_i = [e_i]x, so the
//! line l_j = x1_j x x2_j through a correspondence's two image points passes through its motion's
//! epipole e_i (the same in both views), and prod_i e_i^T l_j = 0 for every j. That is one polynomial
//! of degree n in l, hyperplane clustering in R^3: its M_n coefficients (the multibody epipole of the
//! lines) are the null vector of the embedded lines, so M_n - 1 correspondences in general position
//! determine it (5, 9, 14 for n = 2, 3, 4, against M_n^2 - 1 = 35, 99, 224 for general motions), and
//! factoring it gives the epipoles. Each point then goes to the epipole of least Sampson distance and
//! each epipole is refitted to its points, to a fixed point.
//!
//! The two views share one similarity normalisation (of all their points together), so that a skew
//! F stays skew: with x' = T x in both views, l' = det(T) T^-T l and e' = T e, and e'^T l' = det(T)
//! e^T l.

use crate::geometry::fundamental::{cross_matrix, sampson_distances};
use crate::geometry::polynomial::factor_linear_forms;
use crate::geometry::{canonical_matrix, canonical_vector, normalize, GeometryError};
use crate::two_view::assign::nearest_of;
use crate::two_view::closed_form::multibody::multibody_epipole;
use nalgebra::{Matrix3, Vector2, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A line x1 x x2 (normalised coordinates) shorter than this is a correspondence that does not move.
const STILL: f64 = 1e-12;

/// Most rounds of reassignment and refits after the factorisation.
const ROUNDS: usize = 10;

/// n translating motions fitted in closed form.
#[derive(Debug, Clone, PartialEq)]
pub struct Translations {
    /// Each motion's epipole (pixels, homogeneous, unit norm, largest entry positive).
    pub epipoles: Vec<Vector3<f64>>,
    /// Each motion's pixel F = [e_i]x (canonical form).
    pub fundamentals: Vec<Matrix3<f64>>,
    /// Each correspondence's motion (least Sampson distance).
    pub labels: Vec<usize>,
    /// Relative residual of the multibody epipole's factorisation (0 for exact data).
    pub factor_residual: f64,
}

/// Fit n translating motions to the correspondences x1[j] <-> x2[j] (at least M_n - 1 of them):
/// the multibody epipole of their lines, factored (seeded by `seed`) into n epipoles, then
/// reassignment by Sampson distance and per-motion least-squares epipoles until the labels stop
/// changing.
pub fn translations(
    x1: &[Vector2<f64>],
    x2: &[Vector2<f64>],
    n: usize,
    seed: u64,
) -> Result<Translations, GeometryError> {
    let needed = crate::geometry::veronese::dimension(n.max(1)) - 1;
    if n == 0 || x1.len() != x2.len() || x1.len() < needed.max(2) {
        return Err(GeometryError::Degenerate(format!(
            "{n} translating motions need at least {} correspondences, got {}",
            needed.max(2),
            x1.len().min(x2.len())
        )));
    }
    let both: Vec<Vector2<f64>> = x1.iter().chain(x2).copied().collect();
    let t = normalize::hartley(&both)?;
    let lines: Vec<Vector3<f64>> = x1
        .iter()
        .zip(x2)
        .map(|(a, b)| normalize::apply(&t, a).cross(&normalize::apply(&t, b)))
        .collect();
    // A correspondence that does not move lies on every epipolar line: it tells nothing of e.
    let moving = lines.iter().filter(|l| l.norm() > STILL).count();
    if moving < needed.max(2) {
        return Err(GeometryError::Degenerate(format!(
            "{n} translating motions need at least {} correspondences that move between the views, got {moving}",
            needed.max(2)
        )));
    }
    let c = multibody_epipole(&lines, n);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (normalised, factor_residual) = factor_linear_forms(&c, n, &mut rng)?;
    let inverse = normalize::inverse(&t);
    let mut epipoles: Vec<Vector3<f64>> = normalised.iter().map(|e| inverse * e).collect();
    let mut labels = nearest(x1, x2, &epipoles);
    for _ in 0..ROUNDS {
        for (i, e) in epipoles.iter_mut().enumerate() {
            let own: Vec<Vector3<f64>> = (0..lines.len())
                .filter(|&j| labels[j] == i)
                .map(|j| lines[j])
                .collect();
            if let Some(fit) = through(&own) {
                *e = inverse * fit;
            }
        }
        let next = nearest(x1, x2, &epipoles);
        if next == labels {
            break;
        }
        labels = next;
    }
    for e in &mut epipoles {
        canonical_vector(e);
    }
    if !epipoles.iter().flatten().all(|v| v.is_finite()) {
        return Err(GeometryError::Degenerate(
            "the correspondences do not determine the epipoles".into(),
        ));
    }
    Ok(Translations {
        fundamentals: epipoles
            .iter()
            .map(|e| canonical_matrix(&cross_matrix(e)))
            .collect(),
        epipoles,
        labels,
        factor_residual,
    })
}

/// The point (normalised coordinates) nearest, in the least-squares sense, to lying on every line
/// of `lines` (at least 2): the right singular vector of their smallest singular value.
fn through(lines: &[Vector3<f64>]) -> Option<Vector3<f64>> {
    if lines.len() < 2 {
        return None;
    }
    let lines: Vec<&Vector3<f64>> = lines.iter().filter(|l| l.norm() > STILL).collect();
    if lines.len() < 2 {
        return None;
    }
    let scatter = lines
        .iter()
        .map(|l| l.normalize())
        .fold(Matrix3::zeros(), |a, l| a + l * l.transpose());
    let eigen = scatter.symmetric_eigen();
    let k = eigen.eigenvalues.imin();
    Some(eigen.eigenvectors.column(k).into_owned())
}

/// Each correspondence's motion: the epipole whose F = [e]x is nearest by Sampson distance
/// ([`nearest_of`]).
fn nearest(x1: &[Vector2<f64>], x2: &[Vector2<f64>], epipoles: &[Vector3<f64>]) -> Vec<usize> {
    let all: Vec<usize> = (0..x1.len()).collect();
    let d2: Vec<Vec<f64>> = epipoles
        .iter()
        .map(|e| {
            let mut d = vec![0.0; all.len()];
            sampson_distances(&cross_matrix(e), x1, x2, &all, &mut d);
            d.iter().map(|v| v * v).collect()
        })
        .collect();
    nearest_of(&d2).labels
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::fundamental::{epipoles, homogeneous, sampson_distance};
    use crate::synth::{Scene, SceneSpec};

    fn scene(motions: usize, points: usize, noise_px: f64, seed: u64) -> Scene {
        Scene::generate(&SceneSpec {
            motions,
            points_per_motion: points,
            noise_px,
            seed,
            translating: true,
            ..SceneSpec::default()
        })
    }

    /// The angle (radians) between two epipoles as directions in R^3, sign aside.
    fn angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        (a.normalize().dot(&b.normalize()).abs().min(1.0)).acos()
    }

    /// The true epipoles of a scene, label order.
    fn truth(s: &Scene) -> Vec<Vector3<f64>> {
        s.fundamentals.iter().map(|f| epipoles(f).0).collect()
    }

    /// The found motion matching each true one (the epipole nearest in angle).
    fn matched(found: &[Vector3<f64>], truth: &[Vector3<f64>]) -> Vec<usize> {
        truth
            .iter()
            .map(|t| crate::stats::argmin(found.iter().map(|f| angle(f, t))))
            .collect()
    }

    #[test]
    fn translating_scenes_give_one_skew_f_each() {
        let s = scene(2, 50, 0.0, 1);
        for f in &s.fundamentals {
            assert!((f + f.transpose()).norm() < 1e-12 * f.norm(), "{f}");
        }
    }

    #[test]
    fn noise_free_translations_are_recovered_exactly() {
        for n in 1..=3 {
            for seed in 0..3 {
                let s = scene(n, 40, 0.0, seed);
                let fit = translations(&s.x1, &s.x2, n, 7).unwrap();
                let t = truth(&s);
                let m = matched(&fit.epipoles, &t);
                let mut distinct = m.clone();
                distinct.sort_unstable();
                distinct.dedup();
                assert_eq!(distinct.len(), n, "n={n} seed={seed}");
                for (i, &k) in m.iter().enumerate() {
                    assert!(angle(&fit.epipoles[k], &t[i]) < 1e-9, "n={n} seed={seed}");
                }
                let relabelled: Vec<usize> = fit
                    .labels
                    .iter()
                    .map(|&l| m.iter().position(|&k| k == l).unwrap())
                    .collect();
                assert_eq!(relabelled, s.labels, "n={n} seed={seed}");
                assert!(fit.factor_residual < 1e-9, "n={n} seed={seed}");
            }
        }
    }

    #[test]
    fn correspondences_that_do_not_move_are_degenerate() {
        let s = scene(2, 20, 0.0, 5);
        assert!(translations(&s.x1, &s.x1, 2, 0).is_err());
        // Still points beside moving ones tell nothing, and do not spoil the fit.
        let mut x2 = s.x2.clone();
        x2[0] = s.x1[0];
        x2[1] = s.x1[1];
        let fit = translations(&s.x1, &x2, 2, 0).unwrap();
        assert!(fit.epipoles.iter().flatten().all(|v| v.is_finite()));
    }

    /// M_n - 1 correspondences determine the multibody epipole: 5 for two motions, 9 for three.
    #[test]
    fn the_fewest_correspondences_suffice() {
        for (n, few) in [(2, 5), (3, 9)] {
            for seed in 0..3 {
                let s = scene(n, 30, 0.0, 20 + seed);
                // `few` correspondences taken from the motions in turn: with all but one of them on
                // one motion, the lines through its epipole would leave a family of solutions (two
                // motions: a conic through 3 collinear points of the dual plane holds their line).
                let mut by_motion: Vec<Vec<usize>> = (0..n)
                    .map(|i| (0..s.labels.len()).filter(|&j| s.labels[j] == i).collect())
                    .collect();
                let idx: Vec<usize> = (0..few).map(|k| by_motion[k % n].remove(0)).collect();
                let x1: Vec<Vector2<f64>> = idx.iter().map(|&j| s.x1[j]).collect();
                let x2: Vec<Vector2<f64>> = idx.iter().map(|&j| s.x2[j]).collect();
                let fit = translations(&x1, &x2, n, 3).unwrap();
                let t = truth(&s);
                assert!(fit.factor_residual < 1e-9, "n={n} seed={seed}");
                for (i, &k) in matched(&fit.epipoles, &t).iter().enumerate() {
                    assert!(angle(&fit.epipoles[k], &t[i]) < 1e-8, "n={n} seed={seed}");
                }
                assert!(translations(&x1[..few - 1], &x2[..few - 1], n, 3).is_err());
            }
        }
    }

    /// 0.5 px noise, 100 correspondences per body: each F within a fraction of a pixel of the
    /// noise-free correspondences (RMS Sampson distance), and every correspondence that the true F's
    /// tell apart (farther than 2 px from every other motion's) labelled right; the others lie near
    /// the line through two epipoles, where both motions explain them.
    #[test]
    fn noisy_translations_are_segmented() {
        for n in [2, 3] {
            for seed in 0..3 {
                let s = scene(n, 100, 0.5, 40 + seed);
                let fit = translations(&s.x1, &s.x2, n, 7).unwrap();
                let m = matched(&fit.epipoles, &truth(&s));
                let apart = |j: usize| {
                    let (a, b) = (homogeneous(&s.x1[j]), homogeneous(&s.x2[j]));
                    (0..n)
                        .filter(|&i| i != s.labels[j])
                        .all(|i| sampson_distance(&s.fundamentals[i], &a, &b) > 2.0)
                };
                let told: Vec<usize> = (0..s.labels.len()).filter(|&j| apart(j)).collect();
                let wrong = told
                    .iter()
                    .filter(|&&j| fit.labels[j] != m[s.labels[j]])
                    .count();
                let worst = (0..n)
                    .map(|i| s.f_error_px(i, &fit.fundamentals[m[i]]))
                    .fold(0.0, f64::max);
                eprintln!(
                    "n={n} seed={seed}: {wrong} of {} told apart wrong, worst F {worst:.3} px",
                    told.len()
                );
                assert_eq!(wrong, 0, "n={n} seed={seed}");
                // The test means something only if most correspondences are told apart.
                assert!(told.len() * 2 >= s.labels.len(), "n={n} seed={seed}");
                assert!(worst < 0.5, "n={n} seed={seed}: {worst} px");
            }
        }
    }
}
