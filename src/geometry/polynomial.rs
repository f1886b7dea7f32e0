//! Univariate roots, and factoring a product of n linear forms in 3 variables (DESIGN.md §3 step 6).
//!
//! A homogeneous polynomial of degree n in x = (x0, x1, x2) is held as its coefficient vector c in the
//! scaled Veronese basis: p(x) = c^T nu_n(x).

use super::veronese::{self, monomial_index};
use super::GeometryError;
use nalgebra::{Complex, DMatrix, DVector, Matrix3, Rotation3, Unit, Vector3};
use rand::Rng;

/// Random rotations of the variables tried for the closed-form factors.
const ROTATIONS: usize = 4;
/// A closed-form residual below which no other rotation is tried (a product up to rounding).
const CLEAN_RESIDUAL: f64 = 1e-8;
/// Gauss-Newton polishing stops when a step lowers the squared residual by less than this fraction.
const POLISH_TOLERANCE: f64 = 1e-12;

/// Roots of c[0] + c[1] t + ... + c[d] t^d, by the eigenvalues of the companion matrix. Leading
/// coefficients that are zero (or negligible against the largest) lower the degree.
pub fn roots(coeffs: &[f64]) -> Vec<Complex<f64>> {
    let scale = coeffs.iter().fold(0.0f64, |a, c| a.max(c.abs()));
    if scale == 0.0 {
        return Vec::new();
    }
    let mut degree = coeffs.len() - 1;
    while degree > 0 && coeffs[degree].abs() <= 1e-14 * scale {
        degree -= 1;
    }
    if degree == 0 {
        return Vec::new();
    }
    let lead = coeffs[degree];
    let mut companion = DMatrix::zeros(degree, degree);
    for i in 1..degree {
        companion[(i, i - 1)] = 1.0;
    }
    for i in 0..degree {
        companion[(i, degree - 1)] = -coeffs[i] / lead;
    }
    companion.complex_eigenvalues().iter().copied().collect()
}

/// Newton steps that polish each closed-form real root of a cubic.
const CUBIC_POLISH: usize = 2;

/// The real roots of c[0] + c[1] t + c[2] t^2 + c[3] t^3, in closed form (Cardano, with the
/// trigonometric form for three real roots), each polished by Newton steps on the cubic: for the
/// 7-point solver's inner loop, where the eigenvalues of a heap-allocated companion matrix
/// ([`roots`]) cost about as much as the rest of the solver. A leading coefficient that is zero (or
/// negligible against the largest) lowers the degree, as in [`roots`]; no roots when a coefficient
/// is not finite. A double root may come out once or twice.
pub fn real_cubic_roots(c: &[f64; 4]) -> Vec<f64> {
    let scale = c.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if !(scale > 0.0) || !c.iter().all(|v| v.is_finite()) {
        return Vec::new();
    }
    let negligible = |v: f64| v.abs() <= 1e-14 * scale;
    if negligible(c[3]) {
        return real_quadratic_roots(c[0], c[1], c[2], &negligible);
    }
    // t^3 + a t^2 + b t + d; t = x - a / 3 gives x^3 + p x + q.
    let (a, b, d) = (c[2] / c[3], c[1] / c[3], c[0] / c[3]);
    let p = b - a * a / 3.0;
    let q = 2.0 * a * a * a / 27.0 - a * b / 3.0 + d;
    let shift = -a / 3.0;
    let disc = 0.25 * q * q + p * p * p / 27.0;
    let mut out = if disc > 0.0 {
        // One real root; the two cube roots' terms without cancellation.
        let u = (-0.5 * q - (0.5 * q).signum() * disc.sqrt()).cbrt();
        let x = if u == 0.0 { 0.0 } else { u - p / (3.0 * u) };
        vec![x + shift]
    } else if p == 0.0 {
        vec![shift]
    } else {
        let m = 2.0 * (-p / 3.0).sqrt();
        let theta = (3.0 * q / (p * m)).clamp(-1.0, 1.0).acos() / 3.0;
        (0..3)
            .map(|k| m * (theta - 2.0 * std::f64::consts::PI * k as f64 / 3.0).cos() + shift)
            .collect()
    };
    out.retain(|t| t.is_finite());
    for t in out.iter_mut() {
        for _ in 0..CUBIC_POLISH {
            let value = ((c[3] * *t + c[2]) * *t + c[1]) * *t + c[0];
            let slope = (3.0 * c[3] * *t + 2.0 * c[2]) * *t + c[1];
            let step = value / slope;
            if step.is_finite() {
                *t -= step;
            }
        }
    }
    out
}

/// The real roots of c0 + c1 t + c2 t^2 (lower degree when the leading coefficients are negligible).
fn real_quadratic_roots(c0: f64, c1: f64, c2: f64, negligible: &dyn Fn(f64) -> bool) -> Vec<f64> {
    if negligible(c2) {
        return if negligible(c1) {
            Vec::new()
        } else {
            vec![-c0 / c1]
        };
    }
    let disc = c1 * c1 - 4.0 * c2 * c0;
    if disc < 0.0 {
        return Vec::new();
    }
    // The root of larger magnitude without cancellation, the other from the product c0 / c2.
    let big = -0.5 * (c1 + c1.signum() * disc.sqrt());
    if big == 0.0 {
        return vec![0.0, 0.0];
    }
    vec![big / c2, c0 / big]
}

/// Factor p(x) = c^T nu_n(x) into n linear forms b_i^T x. Returns unit b_i (largest entry positive)
/// sorted by the pinned order of their entries, and the relative residual |c - c(prod b_i)| / |c| of
/// the best scaled product. Uses seeded random rotations of the variables so that no coefficient the
/// method divides by vanishes, then polishes the best closed-form factors by Gauss–Newton.
/// Not-quite-products (noise) give the nearest product found.
pub fn factor_linear_forms<R: Rng>(
    c: &DVector<f64>,
    n: usize,
    rng: &mut R,
) -> Result<(Vec<Vector3<f64>>, f64), GeometryError> {
    if n == 0
        || c.len() != veronese::dimension(n)
        || c.norm() == 0.0
        || !c.iter().all(|v| v.is_finite())
    {
        return Err(GeometryError::Degenerate(
            "not a nonzero polynomial of the given degree".into(),
        ));
    }
    let c = c.normalize();
    if n == 1 {
        return Ok((vec![canonical(c.fixed_rows::<3>(0).into_owned())], 0.0));
    }
    // The closed-form factors of up to ROTATIONS rotations; the best one is polished.
    let mut best: Option<(Vec<Vector3<f64>>, f64)> = None;
    for _ in 0..ROTATIONS {
        let rotation = random_rotation(rng);
        let rotated = veronese::lift(&rotation, n).transpose() * &c;
        let Some(forms) = factor_rotated(&veronese::unscaled_from_scaled(&rotated, n), n) else {
            continue;
        };
        let forms: Vec<Vector3<f64>> = forms.iter().map(|b| rotation * b).collect();
        let residual = relative_residual(&forms, &c);
        if best.as_ref().is_none_or(|(_, r)| residual < *r) {
            best = Some((forms, residual));
        }
        if residual < CLEAN_RESIDUAL {
            break;
        }
    }
    let (forms, _) = best
        .ok_or_else(|| GeometryError::Degenerate("the polynomial could not be factored".into()))?;
    let forms = polish(forms, &c, n);
    let residual = relative_residual(&forms, &c);
    let mut forms: Vec<Vector3<f64>> = forms.into_iter().map(canonical).collect();
    forms.sort_by(|a, b| {
        a.iter()
            .zip(b.iter())
            .map(|(x, y)| y.total_cmp(x))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok((forms, residual))
}

/// Coefficients (scaled basis) of prod_i b_i^T x.
pub fn product_coefficients(forms: &[Vector3<f64>]) -> DVector<f64> {
    veronese::scaled_from_unscaled(&veronese::product_of_linear_forms(forms), forms.len())
}

/// Closed-form factors of a polynomial given by unscaled coefficients u, assuming no coefficient the
/// method divides by vanishes: the binary form free of x0 gives each factor's x1 : x2 ratio; the
/// coefficients linear in x0 give each factor's x0 coefficient by an n x n linear solve.
fn factor_rotated(u: &[f64], n: usize) -> Option<Vec<Vector3<f64>>> {
    // p(0, t, 1) = sum_b u[0, b, n-b] t^b = K prod_i (t - t_i).
    let binary: Vec<f64> = (0..=n).map(|b| u[monomial_index(&[0, b, n - b])]).collect();
    let lead = binary[n];
    let t: Vec<f64> = roots(&binary).iter().map(|z| z.re).collect();
    if t.len() != n || lead == 0.0 {
        return None;
    }
    // Coefficient of x0 x1^b x2^(n-1-b) is K sum_i a_i [prod_{j != i} (x1 - t_j x2)]_b.
    let mut system = DMatrix::zeros(n, n);
    for i in 0..n {
        let others: Vec<Vector3<f64>> = (0..n)
            .filter(|&j| j != i)
            .map(|j| Vector3::new(0.0, 1.0, -t[j]))
            .collect();
        let prod = veronese::product_of_linear_forms(&others);
        for b in 0..n {
            system[(b, i)] = prod[monomial_index(&[0, b, n - 1 - b])];
        }
    }
    let rhs = DVector::from_iterator(
        n,
        (0..n).map(|b| u[monomial_index(&[1, b, n - 1 - b])] / lead),
    );
    let a = system.svd(true, true).solve(&rhs, 1e-12).ok()?;
    let mut forms: Vec<Vector3<f64>> = (0..n).map(|i| Vector3::new(a[i], 1.0, -t[i])).collect();
    forms[0] *= lead;
    Some(forms)
}

/// Gauss–Newton on |c(prod b_i) - c|^2 over all 3n entries (pseudo-inverse handles the scale gauge).
fn polish(mut forms: Vec<Vector3<f64>>, c: &DVector<f64>, n: usize) -> Vec<Vector3<f64>> {
    let mut cost = (product_coefficients(&forms) - c).norm_squared();
    for _ in 0..20 {
        let residual = product_coefficients(&forms) - c;
        let mut jac = DMatrix::zeros(c.len(), 3 * n);
        for i in 0..n {
            let others: Vec<Vector3<f64>> = (0..n).filter(|&j| j != i).map(|j| forms[j]).collect();
            let rest = veronese::product_of_linear_forms(&others);
            for k in 0..3 {
                let col = veronese::scaled_from_unscaled(
                    &veronese::multiply_by_linear(&rest, n - 1, &Vector3::ith(k, 1.0)),
                    n,
                );
                jac.set_column(3 * i + k, &col);
            }
        }
        let Ok(step) = jac.svd(true, true).solve(&residual, 1e-12) else {
            break;
        };
        let trial: Vec<Vector3<f64>> = forms
            .iter()
            .enumerate()
            .map(|(i, b)| b - step.fixed_rows::<3>(3 * i))
            .collect();
        let trial_cost = (product_coefficients(&trial) - c).norm_squared();
        if !(trial_cost < cost) {
            break;
        }
        forms = trial;
        let done = cost - trial_cost <= POLISH_TOLERANCE * cost.max(1e-300);
        cost = trial_cost;
        if done || cost < 1e-30 {
            break;
        }
    }
    forms
}

/// |c - s c(prod b_i)| / |c| with the best scalar s.
fn relative_residual(forms: &[Vector3<f64>], c: &DVector<f64>) -> f64 {
    let p = product_coefficients(forms);
    let pp = p.norm_squared();
    if pp == 0.0 {
        return f64::INFINITY;
    }
    let s = p.dot(c) / pp;
    (c - p * s).norm() / c.norm()
}

fn canonical(mut b: Vector3<f64>) -> Vector3<f64> {
    super::canonical_vector(&mut b);
    b
}

fn random_rotation<R: Rng>(rng: &mut R) -> Matrix3<f64> {
    let axis = Vector3::new(
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
    );
    let axis = Unit::try_new(axis, 1e-6).unwrap_or_else(Vector3::x_axis);
    Rotation3::from_axis_angle(&axis, rng.gen_range(0.3..2.8)).into_inner()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn roots_of_known_polynomials() {
        // (t - 1)(t + 2)(t - 3) = t^3 - 2t^2 - 5t + 6
        let mut r: Vec<f64> = roots(&[6.0, -5.0, -2.0, 1.0])
            .iter()
            .map(|z| z.re)
            .collect();
        r.sort_by(f64::total_cmp);
        for (got, want) in r.iter().zip([-2.0, 1.0, 3.0]) {
            assert!((got - want).abs() < 1e-12);
        }
        // t^2 + 1: roots +-i
        let z = roots(&[1.0, 0.0, 1.0]);
        assert!(z
            .iter()
            .all(|z| z.re.abs() < 1e-12 && (z.im.abs() - 1.0).abs() < 1e-12));
        // leading zero lowers the degree: 2 + t (+ 0 t^2)
        assert_eq!(roots(&[2.0, 1.0, 0.0]).len(), 1);
    }

    #[test]
    fn real_cubic_roots_agree_with_the_companion_matrix() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..2000 {
            let c: [f64; 4] = std::array::from_fn(|_| rng.gen_range(-1.0..1.0));
            let mut want: Vec<f64> = roots(&c)
                .iter()
                .filter(|z| z.im.abs() <= 1e-9 * (1.0 + z.re.abs()))
                .map(|z| z.re)
                .collect();
            let mut got = real_cubic_roots(&c);
            want.sort_by(f64::total_cmp);
            got.sort_by(f64::total_cmp);
            assert_eq!(got.len(), want.len(), "{c:?}: {got:?} against {want:?}");
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g - w).abs() <= 1e-9 * (1.0 + w.abs()),
                    "{c:?}: {got:?} against {want:?}"
                );
            }
        }
        // Known roots, a lowered degree and a triple root.
        let mut r = real_cubic_roots(&[6.0, -5.0, -2.0, 1.0]);
        r.sort_by(f64::total_cmp);
        for (got, want) in r.iter().zip([-2.0, 1.0, 3.0]) {
            assert!((got - want).abs() < 1e-12);
        }
        assert_eq!(real_cubic_roots(&[2.0, 1.0, 0.0, 0.0]), vec![-2.0]);
        assert!(real_cubic_roots(&[1.0, 0.0, 1.0, 0.0]).is_empty());
        assert!(real_cubic_roots(&[-1.0, 3.0, -3.0, 1.0])
            .iter()
            .all(|t| (t - 1.0).abs() < 1e-5));
        // Coefficients that are not finite have no roots.
        assert!(real_cubic_roots(&[1.0, f64::NAN, 0.0, 1.0]).is_empty());
        assert!(real_cubic_roots(&[1.0, 0.0, f64::INFINITY, 1.0]).is_empty());
    }

    fn matches_up_to_sign(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        (a - b).norm().min((a + b).norm())
    }

    #[test]
    fn factoring_random_products_recovers_the_forms() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for n in 1..=5 {
            for _trial in 0..10 {
                let truth: Vec<Vector3<f64>> = (0..n)
                    .map(|_| {
                        Vector3::new(
                            rng.gen_range(-1.0..1.0),
                            rng.gen_range(-1.0..1.0),
                            rng.gen_range(-1.0..1.0),
                        )
                        .normalize()
                    })
                    .collect();
                let c = product_coefficients(&truth) * rng.gen_range(0.5..3.0);
                let (forms, residual) = factor_linear_forms(&c, n, &mut rng).unwrap();
                assert!(residual < 1e-10, "n={n} residual={residual}");
                for t in &truth {
                    let best = forms
                        .iter()
                        .map(|f| matches_up_to_sign(f, t))
                        .fold(f64::INFINITY, f64::min);
                    assert!(best < 1e-9, "n={n} best={best}");
                }
            }
        }
    }

    #[test]
    fn factoring_rejects_zero_and_wrong_length() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        assert!(factor_linear_forms(&DVector::zeros(6), 2, &mut rng).is_err());
        assert!(factor_linear_forms(&DVector::from_element(5, 1.0), 2, &mut rng).is_err());
    }
}
