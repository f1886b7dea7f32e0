//! Depths of any trajectory under a motion's reconstruction: the unit depth vector lambda that brings
//! the column (lambda_f x_f)_f closest in angle to the motion's 4-dim camera subspace span(U).
//!
//! With unit x̂_f = x_f / |x_f| and mu_f = lambda_f |x_f|, the squared sine of the angle between
//! (mu_f x̂_f)_f and span(U) is 1 - |A mu|^2 / |mu|^2 with A = [U_f^T x̂_f]_f (4 x F), minimised by the
//! top right singular vector of A: a 4 x 4 eigenproblem per point and motion.

use crate::geometry::eigen::symmetric_eigen;
use nalgebra::{DMatrix, DVector, Matrix3x4, Matrix4, Vector3};

/// The best depths of a trajectory `track[f]` under the motion with orthonormal stacked cameras
/// `cameras` (3F x 4 with orthonormal columns, split per frame), and the squared sine of the remaining
/// angle (0 when the trajectory is exactly a point of the motion). Depths have positive sum.
pub fn fit_track(track: &[Vector3<f64>], cameras: &[Matrix3x4<f64>]) -> (DVector<f64>, f64) {
    let frames = track.len();
    let a = DMatrix::from_fn(4, frames, |r, f| {
        let x = track[f] / track[f].norm();
        cameras[f].column(r).dot(&x)
    });
    let eig = symmetric_eigen(Matrix4::from_iterator((&a * a.transpose()).iter().copied()));
    let top = eig.eigenvalues.imax();
    let v = eig.eigenvectors.column(top);
    let sigma2 = eig.eigenvalues[top].clamp(0.0, 1.0);
    let mut mu = a.tr_mul(&v);
    let norm = mu.norm();
    if norm > 0.0 {
        mu /= norm;
    }
    if mu.sum() < 0.0 {
        mu = -mu;
    }
    let depths = DVector::from_fn(frames, |f, _| mu[f] / track[f].norm());
    (depths, 1.0 - sigma2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_depths_of_an_exact_point() {
        // Cameras: 3 frames, random-ish; orthonormalise their stacked columns (same column space).
        let stacked = DMatrix::from_fn(9, 4, |r, c| {
            ((r * 5 + c * 3) as f64 * 0.7).sin() + if r % 3 == 2 && c == 3 { 4.0 } else { 0.0 }
        });
        let q = stacked.clone().qr().q();
        let cameras: Vec<Matrix3x4<f64>> = (0..3)
            .map(|f| Matrix3x4::from_fn(|r, c| q[(3 * f + r, c)]))
            .collect();
        let x = nalgebra::Vector4::new(0.2, -0.4, 0.9, 0.3);
        let true_depths: Vec<f64> = (0..3).map(|f| (cameras[f] * x).z).collect();
        let track: Vec<Vector3<f64>> = (0..3).map(|f| cameras[f] * x / true_depths[f]).collect();
        let (depths, sin2) = fit_track(&track, &cameras);
        assert!(sin2 < 1e-12);
        let scale = depths[0] / true_depths[0];
        for f in 0..3 {
            assert!((depths[f] - scale * true_depths[f]).abs() < 1e-10);
        }
    }
}
