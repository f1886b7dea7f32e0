//! The scaled Veronese map nu_n: R^K -> R^{M}, M = C(n + K - 1, K - 1), its Jacobian, and polynomial
//! arithmetic in the same pinned monomial basis.
//!
//! Monomial order (pinned, used everywhere): degree-lexicographic with the first variable's exponent
//! falling first; for K = 3, n = 2: x^2, xy, xz, y^2, yz, z^2. Monomial x^a y^b z^c is scaled by
//! sqrt(n! / (a! b! c!)), so that nu_n(u)^T nu_n(v) = (u^T v)^n (the map is an isometry of the symmetric
//! tensor power, which keeps the embedded data well conditioned).

use nalgebra::{DMatrix, DVector, Vector3};

/// Number of monomials of degree `n` in `k` variables: C(n + k - 1, k - 1).
pub fn dimension_in(k: usize, n: usize) -> usize {
    binomial(n + k - 1, k - 1)
}

/// Number of monomials of degree `n` in 3 variables: M_n = C(n + 2, 2) (3, 6, 10, 15, 21 for n = 1..5).
pub fn dimension(n: usize) -> usize {
    dimension_in(3, n)
}

/// Exponent vectors of all monomials of degree `n` in `k` variables, in the pinned order.
pub fn exponents(k: usize, n: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::with_capacity(dimension_in(k, n));
    let mut current = vec![0; k];
    fill_exponents(&mut current, 0, n, &mut out);
    out
}

fn fill_exponents(current: &mut [usize], var: usize, left: usize, out: &mut Vec<Vec<usize>>) {
    if var + 1 == current.len() {
        current[var] = left;
        out.push(current.to_vec());
        return;
    }
    for e in (0..=left).rev() {
        current[var] = e;
        fill_exponents(current, var + 1, left - e, out);
    }
    current[var] = 0;
}

/// Position of an exponent vector (summing to n) in the pinned order of [`exponents`].
pub fn monomial_index(exps: &[usize]) -> usize {
    // Count the monomials that precede `exps`: for each variable, those with the same earlier exponents
    // and a larger exponent here.
    let mut left: usize = exps.iter().sum();
    let mut index = 0;
    let k = exps.len();
    for (var, &e) in exps.iter().enumerate().take(k.saturating_sub(1)) {
        let rest_vars = k - var - 1;
        for larger in (e + 1)..=left {
            index += dimension_in(rest_vars, left - larger);
        }
        left -= e;
    }
    index
}

/// Scale sqrt(n! / prod e_i!) of each monomial, in the pinned order.
pub fn scales(k: usize, n: usize) -> Vec<f64> {
    if k == 3 {
        // The hot case (polynomial arithmetic in the plane): no exponent vectors to allocate.
        return monomials3(n)
            .map(|(x, y)| multinomial(&[x, y, n - x - y]).sqrt())
            .collect();
    }
    exponents(k, n)
        .iter()
        .map(|e| multinomial(e).sqrt())
        .collect()
}

/// A precomputed Veronese map of degree `n` on R^k: exponents and scales, evaluated many times.
#[derive(Debug, Clone)]
pub struct Veronese {
    /// Number of variables K.
    pub vars: usize,
    /// Degree n.
    pub degree: usize,
    /// Exponent vectors, `vars` per monomial, in the pinned order (flat: one allocation).
    exps: Vec<usize>,
    scales: Vec<f64>,
}

impl Veronese {
    /// The map of degree `degree` on R^`vars`.
    pub fn new(vars: usize, degree: usize) -> Self {
        Self {
            vars,
            degree,
            exps: exponents(vars, degree).concat(),
            scales: scales(vars, degree),
        }
    }

    /// Number of monomials M.
    pub fn dim(&self) -> usize {
        self.scales.len()
    }

    /// Scale of each monomial in the pinned order.
    pub fn scales(&self) -> &[f64] {
        &self.scales
    }

    /// nu_n(x): the scaled monomials of `x` (length must equal `vars`).
    pub fn embed(&self, x: &[f64]) -> DVector<f64> {
        let mut out = DVector::zeros(self.dim());
        self.embed_into(x, out.as_mut_slice());
        out
    }

    /// nu_n(x) written to `out` (length M): the allocation-free form of [`Veronese::embed`].
    pub fn embed_into(&self, x: &[f64], out: &mut [f64]) {
        let stride = self.degree + 1;
        self.with_powers(x, |pow| {
            for ((o, e), s) in out
                .iter_mut()
                .zip(self.exps.chunks_exact(self.vars.max(1)))
                .zip(&self.scales)
            {
                *o = s * e
                    .iter()
                    .enumerate()
                    .map(|(v, &p)| pow[v * stride + p])
                    .product::<f64>();
            }
        })
    }

    /// D nu_n(x): the M x K Jacobian, by the exponent rule.
    pub fn jacobian(&self, x: &[f64]) -> DMatrix<f64> {
        let mut j = DMatrix::zeros(self.dim(), self.vars);
        self.for_each_derivative(x, |row, d, value| j[(row, d)] = value);
        j
    }

    /// D nu_n(x)^T c (length K): the gradient at x of the polynomial c^T nu_n(x), without the Jacobian.
    pub fn gradient(&self, x: &[f64], c: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        self.for_each_derivative(x, |row, d, value| out[d] += c[row] * value);
    }

    /// Call `f(row, d, d nu_row / d x_d)` for every nonzero derivative, rows in order.
    fn for_each_derivative(&self, x: &[f64], mut f: impl FnMut(usize, usize, f64)) {
        let stride = self.degree + 1;
        self.with_powers(x, |pow| {
            for (row, (e, s)) in self
                .exps
                .chunks_exact(self.vars.max(1))
                .zip(&self.scales)
                .enumerate()
            {
                for d in 0..self.vars {
                    if e[d] == 0 {
                        continue;
                    }
                    let mut value = s * e[d] as f64;
                    for (v, &p) in e.iter().enumerate() {
                        value *= pow[v * stride + if v == d { p - 1 } else { p }];
                    }
                    f(row, d, value);
                }
            }
        })
    }

    /// Run `f` on the table pow[v * (n + 1) + p] = x_v^p (v < K, p <= n), on the stack when small
    /// (the hot path: one table per embedded point).
    fn with_powers<T>(&self, x: &[f64], f: impl FnOnce(&[f64]) -> T) -> T {
        let stride = self.degree + 1;
        let len = self.vars * stride;
        let mut stack = [0.0f64; 64];
        let mut heap = Vec::new();
        let table: &mut [f64] = if len <= stack.len() {
            &mut stack[..len]
        } else {
            heap.resize(len, 0.0);
            &mut heap
        };
        for (v, &xv) in x.iter().enumerate().take(self.vars) {
            let mut acc = 1.0;
            for p in 0..stride {
                table[v * stride + p] = acc;
                acc *= xv;
            }
        }
        f(table)
    }
}

/// nu_n(x) for a 3-vector.
pub fn embed3(x: &Vector3<f64>, n: usize) -> DVector<f64> {
    Veronese::new(3, n).embed(x.as_slice())
}

/// Unscaled monomial coefficients (pinned order, degree = number of forms) of prod_i (b_i^T x) in 3
/// variables. With no forms, the constant polynomial 1.
pub fn product_of_linear_forms(forms: &[Vector3<f64>]) -> Vec<f64> {
    let mut coeffs = vec![1.0];
    for (deg, b) in forms.iter().enumerate() {
        coeffs = multiply_by_linear(&coeffs, deg, b);
    }
    coeffs
}

/// Multiply a degree-`deg` polynomial (unscaled coefficients, pinned order) by the linear form b^T x.
pub fn multiply_by_linear(coeffs: &[f64], deg: usize, b: &Vector3<f64>) -> Vec<f64> {
    let mut out = vec![0.0; dimension(deg + 1)];
    for ((x, y), &c) in monomials3(deg).zip(coeffs) {
        if c == 0.0 {
            continue;
        }
        out[index3(deg + 1, x + 1, y)] += c * b[0];
        out[index3(deg + 1, x, y + 1)] += c * b[1];
        out[index3(deg + 1, x, y)] += c * b[2];
    }
    out
}

/// The (x, y) exponents of the degree-`deg` monomials in 3 variables, in the pinned order (the z
/// exponent is the rest): x falling, then y falling.
fn monomials3(deg: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..=deg)
        .rev()
        .flat_map(move |x| (0..=deg - x).rev().map(move |y| (x, y)))
}

/// Position of x^a y^b z^(deg - a - b) in the pinned order: the T(deg - a) monomials with a larger x
/// exponent come first (T: triangular numbers), then those with the same x and a larger y.
fn index3(deg: usize, a: usize, b: usize) -> usize {
    let k = deg - a;
    k * (k + 1) / 2 + (k - b)
}

/// Convert unscaled monomial coefficients p to the vector c with c^T nu_n(x) = p(x) (c_m = p_m / s_m).
pub fn scaled_from_unscaled(unscaled: &[f64], n: usize) -> DVector<f64> {
    let s = scales(3, n);
    DVector::from_iterator(unscaled.len(), unscaled.iter().zip(&s).map(|(p, s)| p / s))
}

/// Convert c (with c^T nu_n(x) = p(x)) back to unscaled monomial coefficients (p_m = c_m s_m).
pub fn unscaled_from_scaled(c: &DVector<f64>, n: usize) -> Vec<f64> {
    c.iter().zip(scales(3, n)).map(|(c, s)| c * s).collect()
}

/// The M_n x M_n matrix Lift(A) with nu_n(A x) = Lift(A) nu_n(x) for a 3 x 3 map A.
pub fn lift(a: &nalgebra::Matrix3<f64>, n: usize) -> DMatrix<f64> {
    let exps = exponents(3, n);
    let s = scales(3, n);
    let m = exps.len();
    let rows: Vec<Vector3<f64>> = (0..3).map(|r| a.row(r).transpose()).collect();
    let mut out = DMatrix::zeros(m, m);
    for (k, e) in exps.iter().enumerate() {
        let forms: Vec<Vector3<f64>> = (0..3)
            .flat_map(|v| std::iter::repeat_n(rows[v], e[v]))
            .collect();
        let unscaled = product_of_linear_forms(&forms);
        for (col, u) in unscaled.iter().enumerate() {
            out[(k, col)] = s[k] * u / s[col];
        }
    }
    out
}

fn binomial(n: usize, k: usize) -> usize {
    if k > n {
        return 0;
    }
    let k = k.min(n - k);
    (0..k).fold(1usize, |acc, i| acc * (n - i) / (i + 1))
}

fn multinomial(e: &[usize]) -> f64 {
    let n: usize = e.iter().sum();
    factorial(n) / e.iter().map(|&x| factorial(x)).product::<f64>()
}

fn factorial(n: usize) -> f64 {
    (1..=n).map(|i| i as f64).product()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_vec(rng: &mut ChaCha8Rng, k: usize) -> Vec<f64> {
        (0..k).map(|_| rng.gen_range(-1.5..1.5)).collect()
    }

    #[test]
    fn pinned_order_for_degree_two() {
        let e = exponents(3, 2);
        let expected = vec![
            vec![2, 0, 0],
            vec![1, 1, 0],
            vec![1, 0, 1],
            vec![0, 2, 0],
            vec![0, 1, 1],
            vec![0, 0, 2],
        ];
        assert_eq!(e, expected);
        assert_eq!(
            (1..=5).map(dimension).collect::<Vec<_>>(),
            vec![3, 6, 10, 15, 21]
        );
    }

    #[test]
    fn three_variable_order_and_index_match_the_general_ones() {
        for deg in 0..=6 {
            let general = exponents(3, deg);
            let fast: Vec<Vec<usize>> = monomials3(deg)
                .map(|(x, y)| vec![x, y, deg - x - y])
                .collect();
            assert_eq!(fast, general, "deg {deg}");
            for (k, e) in general.iter().enumerate() {
                assert_eq!(index3(deg, e[0], e[1]), k, "deg {deg} {e:?}");
            }
        }
    }

    #[test]
    fn monomial_index_inverts_exponents() {
        for k in 1..=5 {
            for n in 0..=5 {
                for (i, e) in exponents(k, n).iter().enumerate() {
                    assert_eq!(monomial_index(e), i, "k={k} n={n} e={e:?}");
                }
            }
        }
    }

    #[test]
    fn inner_product_is_power_of_inner_product() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for k in [2, 3, 5] {
            for n in 1..=5 {
                let map = Veronese::new(k, n);
                let u = random_vec(&mut rng, k);
                let v = random_vec(&mut rng, k);
                let lhs = map.embed(&u).dot(&map.embed(&v));
                let dot: f64 = u.iter().zip(&v).map(|(a, b)| a * b).sum();
                let rhs = dot.powi(n as i32);
                assert!(
                    (lhs - rhs).abs() <= 1e-12 * (1.0 + rhs.abs()),
                    "k={k} n={n}"
                );
            }
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for n in 1..=5 {
            let map = Veronese::new(3, n);
            let x = random_vec(&mut rng, 3);
            let j = map.jacobian(&x);
            let h = 1e-6;
            for d in 0..3 {
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[d] += h;
                xm[d] -= h;
                let fd = (map.embed(&xp) - map.embed(&xm)) / (2.0 * h);
                let err = (fd - j.column(d)).amax();
                assert!(err < 1e-7, "n={n} d={d} err={err}");
            }
        }
    }

    #[test]
    fn product_of_forms_evaluates_correctly() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for n in 1..=5 {
            let forms: Vec<Vector3<f64>> = (0..n)
                .map(|_| Vector3::from_vec(random_vec(&mut rng, 3)))
                .collect();
            let c = scaled_from_unscaled(&product_of_linear_forms(&forms), n);
            let x = Vector3::from_vec(random_vec(&mut rng, 3));
            let direct: f64 = forms.iter().map(|b| b.dot(&x)).product();
            let via = c.dot(&embed3(&x, n));
            assert!((direct - via).abs() < 1e-12 * (1.0 + direct.abs()));
        }
    }

    #[test]
    fn lift_commutes_with_embedding() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for n in 1..=4 {
            let a = nalgebra::Matrix3::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            let x = Vector3::from_vec(random_vec(&mut rng, 3));
            let lhs = embed3(&(a * x), n);
            let rhs = lift(&a, n) * embed3(&x, n);
            assert!((lhs - rhs).amax() < 1e-12);
        }
    }
}
