//! One shape for the solvers the samplers drive (DESIGN.md §3 step 9), as sample-consensus estimator
//! traits have it: a minimal sample size, an estimate from a sample to zero or more models, and a
//! residual per correspondence. The samplers, their scoring and local optimisation take any
//! [`Estimator`], so a calibrated 5-point or a homography solver plugs into them as the 7- and 8-point
//! solvers do.

use super::fundamental::{eight_point, eight_point_gram, sampson_distances, seven_point};
use nalgebra::{Matrix3, Vector2};

/// A solver of 3 x 3 two-view models (a fundamental, essential or homography matrix, in pixels) from
/// correspondences x1[k] <-> x2[k].
pub trait Estimator {
    /// Correspondences in a minimal sample.
    const SAMPLE_SIZE: usize;

    /// The models fitted to the correspondences: zero (degenerate), one or several (a minimal sample
    /// may leave several). At least [`Self::SAMPLE_SIZE`] correspondences; a non-minimal solver fits
    /// more in the least-squares sense.
    fn estimate(&self, x1: &[Vector2<f64>], x2: &[Vector2<f64>]) -> Vec<Matrix3<f64>>;

    /// The residual (px) of each correspondence `idx[k]` of (x1, x2) under `model`, into `out[k]`
    /// (as long as `idx`). By default the Sampson distance, for a fundamental-matrix model; a solver
    /// of another kind of model (a homography, an essential matrix in normalised coordinates) gives
    /// its own.
    fn residuals(
        &self,
        model: &Matrix3<f64>,
        x1: &[Vector2<f64>],
        x2: &[Vector2<f64>],
        idx: &[usize],
        out: &mut [f64],
    ) {
        sampson_distances(model, x1, x2, idx, out);
    }
}

/// The Hartley-normalised 7-point solver: the one to three F through exactly 7 correspondences
/// ([`seven_point`]); Sampson residuals.
#[derive(Debug, Clone, Copy, Default)]
pub struct SevenPoint;

/// The normalised 8-point solver, least squares on 8 or more correspondences ([`eight_point`]);
/// Sampson residuals.
#[derive(Debug, Clone, Copy, Default)]
pub struct EightPoint;

/// The normalised 8-point solver through the epipolar Gram matrix ([`eight_point_gram`]): several
/// times cheaper on many correspondences, slightly less accurate; for the many refits of local
/// optimisation. Sampson residuals.
#[derive(Debug, Clone, Copy, Default)]
pub struct GramEightPoint;

impl Estimator for SevenPoint {
    const SAMPLE_SIZE: usize = 7;

    fn estimate(&self, x1: &[Vector2<f64>], x2: &[Vector2<f64>]) -> Vec<Matrix3<f64>> {
        match (
            <&[Vector2<f64>; 7]>::try_from(x1),
            <&[Vector2<f64>; 7]>::try_from(x2),
        ) {
            (Ok(a), Ok(b)) => seven_point(a, b),
            _ => Vec::new(),
        }
    }
}

impl Estimator for EightPoint {
    const SAMPLE_SIZE: usize = 8;

    fn estimate(&self, x1: &[Vector2<f64>], x2: &[Vector2<f64>]) -> Vec<Matrix3<f64>> {
        eight_point(x1, x2).into_iter().collect()
    }
}

impl Estimator for GramEightPoint {
    const SAMPLE_SIZE: usize = 8;

    fn estimate(&self, x1: &[Vector2<f64>], x2: &[Vector2<f64>]) -> Vec<Matrix3<f64>> {
        eight_point_gram(x1, x2).into_iter().collect()
    }
}

/// The residuals (px) of the correspondences `idx` under `model`, as a new vector.
pub fn residuals_of<E: Estimator>(
    estimator: &E,
    model: &Matrix3<f64>,
    x1: &[Vector2<f64>],
    x2: &[Vector2<f64>],
    idx: &[usize],
) -> Vec<f64> {
    let mut out = vec![0.0; idx.len()];
    estimator.residuals(model, x1, x2, idx, &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::fundamental::{homogeneous, sampson_distance};
    use crate::synth::{Scene, SceneSpec};

    /// Noise-free correspondences of one rigid motion, with its true F.
    fn one_motion() -> (Vec<Vector2<f64>>, Vec<Vector2<f64>>, Matrix3<f64>) {
        let s = Scene::generate(&SceneSpec {
            motions: 1,
            points_per_motion: 40,
            noise_px: 0.0,
            seed: 5,
            ..SceneSpec::default()
        });
        (s.x1.clone(), s.x2.clone(), s.fundamentals[0])
    }

    /// Largest residual of the true correspondences under `f`, relative to the image scale.
    fn worst<E: Estimator>(
        e: &E,
        f: &Matrix3<f64>,
        x1: &[Vector2<f64>],
        x2: &[Vector2<f64>],
    ) -> f64 {
        let idx: Vec<usize> = (0..x1.len()).collect();
        residuals_of(e, f, x1, x2, &idx)
            .into_iter()
            .fold(0.0, f64::max)
    }

    #[test]
    fn every_solver_recovers_a_noise_free_motion_from_its_minimal_sample() {
        let (x1, x2, _) = one_motion();
        let seven = SevenPoint.estimate(&x1[..7], &x2[..7]);
        assert!(!seven.is_empty() && seven.len() <= 3);
        // One of the 7-point roots is the motion: it explains all 40 points, not only its sample.
        let best = seven
            .iter()
            .map(|f| worst(&SevenPoint, f, &x1, &x2))
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-6, "7-point: {best} px");
        for (name, fs) in [
            ("8-point", EightPoint.estimate(&x1[..8], &x2[..8])),
            ("Gram 8-point", GramEightPoint.estimate(&x1, &x2)),
        ] {
            assert_eq!(fs.len(), 1, "{name}");
            let d = worst(&EightPoint, &fs[0], &x1, &x2);
            assert!(d < 1e-6, "{name}: {d} px");
        }
    }

    #[test]
    fn too_few_or_degenerate_correspondences_give_no_model() {
        let (x1, x2, _) = one_motion();
        assert!(SevenPoint.estimate(&x1[..6], &x2[..6]).is_empty());
        assert!(SevenPoint.estimate(&x1[..8], &x2[..8]).is_empty());
        assert!(EightPoint.estimate(&x1[..7], &x2[..7]).is_empty());
        let same = vec![Vector2::new(3.0, 4.0); 10];
        assert!(EightPoint.estimate(&same, &same).is_empty());
        assert!(GramEightPoint.estimate(&same, &same).is_empty());
    }

    #[test]
    fn residuals_are_the_sampson_distances_in_index_order() {
        let (x1, x2, f) = one_motion();
        let f = f + Matrix3::from_element(1e-4);
        let idx = [5, 0, 17, 3];
        let got = residuals_of(&SevenPoint, &f, &x1, &x2, &idx);
        for (k, &j) in idx.iter().enumerate() {
            let want = sampson_distance(&f, &homogeneous(&x1[j]), &homogeneous(&x2[j]));
            assert_eq!(got[k], want);
        }
    }
}
