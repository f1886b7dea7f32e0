//! What the response reports per motion: pixel cameras, the fundamental matrices from frame 0 to every
//! later frame derived from them, and the rank-4 residual.

use super::sturm_triggs::Factorization;
use crate::geometry::{canonical_matrix, fundamental::cross_matrix, normalize};
use nalgebra::{Matrix3, Matrix3x4, Matrix4x3, Vector4};

/// One motion's projective reconstruction, in pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionDetail {
    /// Points in the motion.
    pub points: usize,
    /// Camera of every frame in pixels: lambda_fp (x, y, 1)^T = P_f X_p, one projective frame per motion.
    pub cameras: Vec<Matrix3x4<f64>>,
    /// F_{0f} for f = 1..F-1: x_f^T F x_0 = 0 in pixels, unit norm, largest entry positive (zero when
    /// the cameras do not determine it).
    pub fundamentals: Vec<Matrix3<f64>>,
    /// Relative rank-4 residual |W - W_4|_F / |W|_F of the balanced measurement matrix (None for
    /// `pairwise`, which factorises nothing).
    pub rank4_residual: Option<f64>,
    /// Sturm–Triggs refinement iterations.
    pub iterations: usize,
}

/// The pixel-coordinate report of a factorisation made in Hartley-normalised coordinates
/// (`transforms[f]` maps frame f's pixels to normalised coordinates).
pub fn detail(fact: &Factorization, transforms: &[nalgebra::Matrix3<f64>]) -> MotionDetail {
    let cameras: Vec<Matrix3x4<f64>> = fact
        .cameras
        .iter()
        .zip(transforms)
        .map(|(p, t)| normalize::inverse(t) * p)
        .collect();
    let fundamentals = match cameras.first() {
        Some(first) => cameras
            .iter()
            .skip(1)
            .map(|p| fundamental_from_cameras(first, p))
            .collect(),
        None => Vec::new(),
    };
    MotionDetail {
        points: fact.depths.ncols(),
        cameras,
        fundamentals,
        rank4_residual: Some(fact.residual),
        iterations: fact.iterations,
    }
}

/// F with x2^T F x1 = 0 for the cameras P1, P2: F = [P2 C]x P2 P1^+, C the centre of P1 (its null
/// vector, by cofactors) and P1^+ = P1^T (P1 P1^T)^-1. Canonical form; zero if P1 has rank < 3.
pub fn fundamental_from_cameras(p1: &Matrix3x4<f64>, p2: &Matrix3x4<f64>) -> Matrix3<f64> {
    let centre = camera_centre(p1);
    let Some(inv) = (p1 * p1.transpose()).try_inverse() else {
        return Matrix3::zeros();
    };
    let pinv: Matrix4x3<f64> = p1.transpose() * inv;
    let f = cross_matrix(&(p2 * centre)) * p2 * pinv;
    if f.iter().all(|v| v.is_finite()) {
        canonical_matrix(&f)
    } else {
        Matrix3::zeros()
    }
}

/// The null vector of a 3x4 camera by signed 3x3 minors (exact for rank 3, zero for lower rank).
fn camera_centre(p: &Matrix3x4<f64>) -> Vector4<f64> {
    let minor = |skip: usize| {
        let cols: Vec<usize> = (0..4).filter(|&c| c != skip).collect();
        Matrix3::from_fn(|r, c| p[(r, cols[c])]).determinant()
    };
    Vector4::new(minor(0), -minor(1), minor(2), -minor(3))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn fundamental_from_cameras_satisfies_the_epipolar_constraint() {
        let p1 = Matrix3x4::new(
            500.0, 0.0, 320.0, 10.0, 0.0, 500.0, 240.0, -5.0, 0.0, 0.0, 1.0, 0.2,
        );
        let p2 = Matrix3x4::new(
            480.0, 30.0, 300.0, 80.0, -20.0, 510.0, 250.0, 15.0, 0.05, -0.02, 1.0, 0.5,
        );
        let f = fundamental_from_cameras(&p1, &p2);
        assert!((f.norm() - 1.0).abs() < 1e-12);
        assert!((p1 * camera_centre(&p1)).norm() < 1e-9 * p1.norm().powi(3));
        for x in [
            Vector4::new(0.3, -0.2, 4.0, 1.0),
            Vector4::new(-1.0, 0.5, 6.0, 1.0),
            Vector4::new(2.0, 1.0, 8.0, 1.0),
        ] {
            let (a, b): (Vector3<f64>, Vector3<f64>) = (p1 * x, p2 * x);
            assert!(b.dot(&(f * a)).abs() < 1e-9 * a.norm() * b.norm());
        }
    }
}
