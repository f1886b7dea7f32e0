//! The manifold of rank-2, unit-Frobenius-norm 3x3 matrices (fundamental matrices up to scale), as
//! F = U diag(cos t, sin t, 0) V^T with U, V in SO(3): 7 degrees of freedom, tangent steps by the
//! exponential map of SO(3), so every iterate is exactly rank 2 and unit norm.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// Number of tangent coordinates: 3 (U) + 3 (V) + 1 (t).
pub const DIM: usize = 7;

/// A point F = U diag(cos t, sin t, 0) V^T.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankTwo {
    /// Left rotation.
    pub u: Matrix3<f64>,
    /// Right rotation.
    pub v: Matrix3<f64>,
    /// Angle setting the ratio of the two nonzero singular values.
    pub t: f64,
}

impl RankTwo {
    /// The nearest point to a nonzero 3x3 matrix (its rank-2, unit-norm projection). None for a zero
    /// or non-finite matrix.
    pub fn from_matrix(f: &Matrix3<f64>) -> Option<Self> {
        if !(f.norm() > 0.0) || !f.iter().all(|v| v.is_finite()) {
            return None;
        }
        let svd = f.svd(true, true);
        let (mut u, v_t) = (svd.u?, svd.v_t?);
        let mut v = v_t.transpose();
        let mut order = [0usize, 1, 2];
        order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
        let perm = |m: &Matrix3<f64>| {
            Matrix3::from_columns(&[m.column(order[0]), m.column(order[1]), m.column(order[2])])
        };
        u = perm(&u);
        v = perm(&v);
        // Third columns multiply the zero singular value: flipping them makes U, V rotations.
        if u.determinant() < 0.0 {
            u.set_column(2, &(-u.column(2)));
        }
        if v.determinant() < 0.0 {
            v.set_column(2, &(-v.column(2)));
        }
        let (s1, s2) = (svd.singular_values[order[0]], svd.singular_values[order[1]]);
        Some(Self {
            u,
            v,
            t: s2.atan2(s1),
        })
    }

    /// The matrix F.
    pub fn matrix(&self) -> Matrix3<f64> {
        self.u
            * Matrix3::from_diagonal(&Vector3::new(self.t.cos(), self.t.sin(), 0.0))
            * self.v.transpose()
    }

    /// The 7 tangent basis directions dF/dxi_k at this point: U [e_k]x S V^T (k = 0..3),
    /// -U S [e_k]x V^T (k = 0..3), U S' V^T.
    pub fn tangent_basis(&self) -> [Matrix3<f64>; DIM] {
        let s = Matrix3::from_diagonal(&Vector3::new(self.t.cos(), self.t.sin(), 0.0));
        let ds = Matrix3::from_diagonal(&Vector3::new(-self.t.sin(), self.t.cos(), 0.0));
        let vt = self.v.transpose();
        let mut out = [Matrix3::zeros(); DIM];
        for k in 0..3 {
            let e = super::fundamental::cross_matrix(&Vector3::ith(k, 1.0));
            out[k] = self.u * e * s * vt;
            out[3 + k] = -(self.u * s * e * vt);
        }
        out[6] = self.u * ds * vt;
        out
    }

    /// The point reached by the tangent step xi: U exp([xi_0..3]x), V exp([xi_3..6]x), t + xi_6.
    pub fn retract(&self, xi: &[f64]) -> Self {
        let rot = |w: Vector3<f64>| Rotation3::from_scaled_axis(w).into_inner();
        Self {
            u: self.u * rot(Vector3::new(xi[0], xi[1], xi[2])),
            v: self.v * rot(Vector3::new(xi[3], xi[4], xi[5])),
            t: self.t + xi[6],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Matrix3<f64> {
        Matrix3::new(0.3, -0.2, 0.5, 0.1, 0.4, -0.3, -0.25, 0.15, 0.2)
    }

    #[test]
    fn projection_is_rank_two_unit_norm_and_nearest() {
        let f = sample();
        let p = RankTwo::from_matrix(&f).unwrap();
        let m = p.matrix();
        assert!((m.norm() - 1.0).abs() < 1e-12);
        assert!(m.determinant().abs() < 1e-12);
        assert!((p.u.determinant() - 1.0).abs() < 1e-12 && (p.v.determinant() - 1.0).abs() < 1e-12);
        let expected = crate::geometry::fundamental::project_rank2(&f);
        let expected = expected / expected.norm();
        assert!((m - expected).amax() < 1e-12);
        assert!(RankTwo::from_matrix(&Matrix3::zeros()).is_none());
    }

    #[test]
    fn retraction_stays_on_the_manifold_and_matches_the_tangent_basis() {
        let p = RankTwo::from_matrix(&sample()).unwrap();
        let basis = p.tangent_basis();
        for k in 0..DIM {
            let h = 1e-6;
            let mut xi = [0.0; DIM];
            xi[k] = h;
            let plus = p.retract(&xi).matrix();
            xi[k] = -h;
            let minus = p.retract(&xi).matrix();
            let fd = (plus - minus) / (2.0 * h);
            assert!((fd - basis[k]).amax() < 1e-8, "direction {k}");
            assert!((plus.norm() - 1.0).abs() < 1e-12 && plus.determinant().abs() < 1e-12);
        }
    }
}
