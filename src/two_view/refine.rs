//! Optimal refinement (DESIGN.md §3 step 8): minimise the label-free multibody Sampson error
//!   C = mean_j rho(e_j^2),  e_j = q_j / |grad_px q_j|,  q_j = prod_i x2j^T F_i x1j,
//! the first-order pixel distance of correspondence j to the union of the n epipolar varieties, over
//! (F_1..F_n) on the manifold of rank-2 unit-norm matrices, by Riemannian Levenberg–Marquardt. A step is
//! kept only when it lowers C, so the cost never increases. rho is the identity, or the Cauchy loss
//! tau^2 log(1 + s / tau^2) truncated at s = (TRUNCATION tau)^2 when an outlier threshold tau is given.
//!
//! The F_i are held in the problem's normalised coordinates (Hartley, or K^-1 in calibrated mode: well
//! conditioned); the gradient of q is taken with respect to pixel coordinates (through the
//! normalisation's linear part), so e_j is in pixels. In calibrated mode each F is an essential matrix,
//! t = pi/4 (equal singular values) and only U, V move.

use super::multibody::Problem;
use super::{SolveError, MAX_MOTIONS};
use crate::deadline::Deadline;
use crate::geometry::manifold::{RankTwo, DIM};
use crate::geometry::{canonical_matrix, normalize};
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, SMatrix, SVector, Vector2, Vector3};

/// A cost (mean px^2) below which there is nothing left to refine: rounding error of exact data.
const COST_FLOOR_PX2: f64 = 1e-20;
/// The default relative decrease below which the refinement stops: 1e-8 of the cost. 1e-10 ran up
/// to 65 steps of ever smaller gains on 300-point pairs, about 4 % of a solve, and the mean errors
/// moved by at most 0.22 points on every set measured (BENCHMARKS.md).
const RELATIVE_TOLERANCE: f64 = 1e-8;
/// Beyond this many Cauchy scales a squared distance costs a constant and pulls no more (a
/// redescending loss, as MAGSAC++'s weights vanish beyond its largest threshold). The Cauchy weight
/// tau^2 / e^2 of a far point decays slowly, and hundreds of wrong matches a few scales from the
/// epipolar lines bent each F towards them: refined from the true inliers' F, one real pair with 69 %
/// wrong matches came out at 0.9 px median inlier distance against the start's 0.39. Measured
/// (BENCHMARKS.md, twelfth session): adelaide_static 2.82 -> 2.51 %, Hopkins155 two-view 6.00 ->
/// 5.83, half re-paired 16.10 -> 15.12; at 2 scales 2.37, 6.17 and 15.68, at 5 scales 2.73 on
/// adelaide_static.
pub const TRUNCATION: f64 = 3.0;

/// Settings of the refinement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineOptions {
    /// Most accepted LM steps.
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction.
    pub relative_tolerance: f64,
    /// Cauchy scale tau (px) of the robust loss (truncated at [`TRUNCATION`] tau); None: plain
    /// least squares.
    pub outlier_threshold_px: Option<f64>,
    /// Refine essential matrices (equal singular values, t = pi/4 fixed) instead of fundamental ones;
    /// the problem's normalisations must then be K^-1.
    pub essential: bool,
}

impl Default for RefineOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            relative_tolerance: RELATIVE_TOLERANCE,
            outlier_threshold_px: None,
            essential: false,
        }
    }
}

/// What the refinement did.
#[derive(Debug, Clone, PartialEq)]
pub struct Refinement {
    /// Refined pixel F_i (canonical form), in the order given.
    pub fundamentals: Vec<Matrix3<f64>>,
    /// Accepted LM steps.
    pub iterations: usize,
    /// Cost at the start (mean px^2, robust when a threshold is set).
    pub initial_cost_px2: f64,
    /// Cost at the end.
    pub final_cost_px2: f64,
    /// Cost after each accepted step, starting with the initial cost (non-increasing).
    pub cost_history: Vec<f64>,
    /// After relabelling and per-motion refits: mean loss of each point's Sampson distance to its own
    /// motion (set by the caller that does them; equal to `final_cost_px2` otherwise).
    pub labelled_cost_px2: f64,
}

/// The cost and the Gauss–Newton system at one set of manifold points (see [`MultibodyCost::evaluate`]).
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Mean loss (px^2).
    pub cost: f64,
    /// J^T W J (7n x 7n).
    pub a: DMatrix<f64>,
    /// J^T W e (7n).
    pub g: DVector<f64>,
}

/// The multibody Sampson cost of a problem, in pixels.
#[derive(Debug, Clone, Copy)]
pub struct MultibodyCost<'a> {
    problem: &'a Problem,
    /// W = A A^T with A = d(normalised xy)/d(pixel xy) of each view: |grad_px q|^2 = G^T W G.
    w1: Matrix2<f64>,
    w2: Matrix2<f64>,
    tau: Option<f64>,
    /// (TRUNCATION tau)^2: the squared distance beyond which the loss is flat (with tau).
    truncated_e2: f64,
    /// The loss there.
    flat_loss: f64,
}

impl<'a> MultibodyCost<'a> {
    /// The cost of `problem`, robust with Cauchy scale `tau` px (truncated at [`TRUNCATION`] tau)
    /// when given.
    pub fn new(problem: &'a Problem, tau: Option<f64>) -> Self {
        let weight = |t: &Matrix3<f64>| {
            let a = t.fixed_view::<2, 2>(0, 0).into_owned();
            a * a.transpose()
        };
        let tau = tau.filter(|t| *t > 0.0);
        let truncated_e2 = tau.map_or(f64::INFINITY, |t| TRUNCATION * TRUNCATION * t * t);
        let flat_loss = tau.map_or(f64::INFINITY, |t| t * t * (truncated_e2 / (t * t)).ln_1p());
        Self {
            problem,
            w1: weight(&problem.t1),
            w2: weight(&problem.t2),
            tau,
            truncated_e2,
            flat_loss,
        }
    }

    /// Pixel F_i -> the problem's normalised coordinates: T2^-T F T1^-1.
    pub fn to_normalised(&self, f: &Matrix3<f64>) -> Matrix3<f64> {
        let inverse = |t: &Matrix3<f64>| t.try_inverse().unwrap_or_else(|| normalize::inverse(t));
        inverse(&self.problem.t2).transpose() * f * inverse(&self.problem.t1)
    }

    /// The robust loss of a squared distance.
    pub fn loss(&self, e2: f64) -> f64 {
        match self.tau {
            // Beyond the truncation the loss is its value there (flat_loss), without the logarithm.
            Some(_) if e2 >= self.truncated_e2 => self.flat_loss,
            Some(t) => t * t * (e2 / (t * t)).ln_1p(),
            None => e2,
        }
    }

    /// IRLS weight rho'(e^2): 0 beyond the truncation.
    fn weight(&self, e2: f64) -> f64 {
        match self.tau {
            Some(_) if e2 > self.truncated_e2 => 0.0,
            Some(t) => 1.0 / (1.0 + e2 / (t * t)),
            None => 1.0,
        }
    }

    /// The products and gradients of q at one correspondence, written to `t` (a buffer reused across
    /// points); false where grad q vanishes (e = 0 there).
    #[inline(always)]
    fn terms<const N: usize>(
        &self,
        t: &mut Terms<N>,
        fs: &[Matrix3<f64>],
        y1: &Vector3<f64>,
        y2: &Vector3<f64>,
    ) -> bool {
        let n = motions::<N>(fs.len());
        (t.n, t.y1, t.y2) = (n, *y1, *y2);
        for i in 0..n {
            t.a[i] = fs[i] * y1;
            t.b[i] = fs[i].tr_mul(y2);
            t.r[i] = y2.dot(&t.a[i]);
        }
        t.q = t.r[..n].iter().product();
        (t.g1, t.g2) = (Vector3::zeros(), Vector3::zeros());
        for i in 0..n {
            let pi = t.product_except(i, i);
            t.g1 += t.b[i] * pi;
            t.g2 += t.a[i] * pi;
        }
        t.u1 = self.w1 * t.g1.xy();
        t.u2 = self.w2 * t.g2.xy();
        t.g = t.g1.xy().dot(&t.u1) + t.g2.xy().dot(&t.u2);
        if !(t.g > 0.0) || !t.g.is_finite() {
            return false;
        }
        t.inv_sg = 1.0 / t.g.sqrt();
        t.inv_g_sg = t.inv_sg * t.inv_sg * t.inv_sg;
        t.e = t.q * t.inv_sg;
        true
    }

    /// The cost at `points` and the IRLS-weighted Gauss–Newton system there, in one pass over the
    /// correspondences: A = J^T W J and g = J^T W e, with e the residuals, J their Jacobian (N x 7n)
    /// in the tangent coordinates of each point and W = rho'(e^2). Coordinates listed in `frozen`
    /// (index within a point's 7) get zero Jacobian columns. Built one row at a time in fixed-size
    /// 7 x 7 blocks (one per pair of motions), so J is never stored.
    pub fn evaluate(&self, points: &[RankTwo], frozen: Option<usize>) -> Evaluation {
        // The same arithmetic for every n; a known n unrolls the loops over the motions.
        match points.len() {
            1 => self.evaluate_of::<1>(points, frozen),
            2 => self.evaluate_of::<2>(points, frozen),
            3 => self.evaluate_of::<3>(points, frozen),
            _ => self.evaluate_of::<DYNAMIC>(points, frozen),
        }
    }

    /// [`Self::evaluate`] for N motions (N = [`DYNAMIC`]: as many as `points`, at most MAX_MOTIONS).
    fn evaluate_of<const N: usize>(&self, points: &[RankTwo], frozen: Option<usize>) -> Evaluation {
        let n = motions::<N>(points.len());
        let fs: Vec<Matrix3<f64>> = points[..n].iter().map(RankTwo::matrix).collect();
        let frames: Vec<Frame> = points[..n].iter().map(Frame::new).collect();
        let mut blocks = [[Block::zeros(); MAX_MOTIONS]; MAX_MOTIONS];
        let mut grad = [Row::zeros(); MAX_MOTIONS];
        let mut rows = [Row::zeros(); MAX_MOTIONS];
        let mut t = Terms::<N>::default();
        let mut total = 0.0;
        for (y1, y2) in self.problem.y1.iter().zip(&self.problem.y2) {
            if !self.terms(&mut t, &fs, y1, y2) {
                continue;
            }
            total += self.loss(t.e * t.e);
            let w = self.weight(t.e * t.e);
            if w == 0.0 {
                // Beyond the truncation: the loss is flat, so no gradient and no curvature.
                continue;
            }
            for (m, frame) in frames[..n].iter().enumerate() {
                rows[m] = t.tangent_row(m, frame);
                if let Some(k) = frozen {
                    rows[m][k] = 0.0;
                }
            }
            for m1 in 0..n {
                let weighted = rows[m1] * w;
                grad[m1] += weighted * t.e;
                for m2 in 0..m1 {
                    add_outer(&mut blocks[m1][m2], &weighted, &rows[m2], false);
                }
                add_outer(&mut blocks[m1][m1], &weighted, &rows[m1], true);
            }
        }
        let dim = DIM * n;
        let mut a = DMatrix::zeros(dim, dim);
        for m1 in 0..n {
            for m2 in 0..=m1 {
                a.fixed_view_mut::<DIM, DIM>(DIM * m1, DIM * m2)
                    .copy_from(&blocks[m1][m2]);
            }
        }
        a.fill_upper_triangle_with_lower_triangle();
        let g = DVector::from_iterator(dim, grad[..n].iter().flat_map(|g| g.iter().copied()));
        Evaluation {
            cost: total / self.problem.len().max(1) as f64,
            a,
            g,
        }
    }

    /// Cost of a set of manifold points.
    pub fn cost(&self, points: &[RankTwo]) -> f64 {
        let fs: Vec<Matrix3<f64>> = points.iter().map(RankTwo::matrix).collect();
        let p = self.problem;
        let mut t = Terms::<DYNAMIC>::default();
        let total: f64 =
            p.y1.iter()
                .zip(&p.y2)
                .map(|(y1, y2)| {
                    if self.terms(&mut t, &fs, y1, y2) {
                        self.loss(t.e * t.e)
                    } else {
                        0.0
                    }
                })
                .sum();
        total / p.len().max(1) as f64
    }
}

/// The motion count of a [`Terms`] whose count is not known at compile time.
const DYNAMIC: usize = 0;

/// The number of motions of `Terms<N>` given `len` of them: N, or for N = DYNAMIC at most MAX_MOTIONS.
#[inline(always)]
fn motions<const N: usize>(len: usize) -> usize {
    if N == DYNAMIC {
        len.min(MAX_MOTIONS)
    } else {
        N
    }
}

/// The quantities of one correspondence: a_i = F_i y1, b_i = F_i^T y2, r_i = y2^T a_i, q = prod r_i,
/// G1 = grad_y1 q, G2 = grad_y2 q, g = |grad_px q|^2, e = q / sqrt g.
/// N is the number of motions, or DYNAMIC (then `n`).
#[derive(Default)]
struct Terms<const N: usize> {
    n: usize,
    y1: Vector3<f64>,
    y2: Vector3<f64>,
    a: [Vector3<f64>; MAX_MOTIONS],
    b: [Vector3<f64>; MAX_MOTIONS],
    r: [f64; MAX_MOTIONS],
    q: f64,
    g1: Vector3<f64>,
    g2: Vector3<f64>,
    g: f64,
    /// 1 / sqrt g and 1 / g^1.5.
    inv_sg: f64,
    inv_g_sg: f64,
    e: f64,
    /// W1 G1 and W2 G2 (first two coordinates).
    u1: Vector2<f64>,
    u2: Vector2<f64>,
}

impl<const N: usize> Terms<N> {
    /// The number of motions (a constant when N is known).
    #[inline(always)]
    fn count(&self) -> usize {
        if N == DYNAMIC {
            self.n
        } else {
            N
        }
    }

    /// prod_{k != i, k != m} r_k.
    #[inline(always)]
    fn product_except(&self, i: usize, m: usize) -> f64 {
        let mut p = 1.0;
        for k in 0..self.count() {
            if k != i && k != m {
                p *= self.r[k];
            }
        }
        p
    }

    /// The derivatives of e along the 7 tangent directions of motion m (see
    /// [`RankTwo::tangent_basis`]), written to `out`. With G = de/dF_m = alpha y2 y1^T + beta (y2 w1^T +
    /// w2 y1^T) (w = (W G)_xy padded with 0) and a basis direction U M V^T, the derivative is
    /// G' . M with G' = U^T G V = a p^T + beta d b^T (a = U^T y2, b = V^T y1, c = V^T w1, d = U^T w2,
    /// p = alpha b + beta c); for M = [e_k]x S, -S [e_k]x and S' these are cross and dot products.
    #[inline(always)]
    fn tangent_row(&self, m: usize, frame: &Frame) -> Row {
        let (y1, y2) = (&self.y1, &self.y2);
        let pi_m = self.product_except(m, m);
        // h = sum_{i != m} pi_im a_i, k = sum_{i != m} pi_im b_i: how G2, G1 move with r_m.
        let (mut h, mut k) = (Vector3::zeros(), Vector3::zeros());
        for i in (0..self.count()).filter(|&i| i != m) {
            let pim = self.product_except(i, m);
            h += self.a[i] * pim;
            k += self.b[i] * pim;
        }
        let q_over = self.q * self.inv_g_sg;
        let alpha = pi_m * self.inv_sg - q_over * (self.u1.dot(&k.xy()) + self.u2.dot(&h.xy()));
        let beta = -q_over * pi_m;
        let a = frame.ut * y2;
        let b = frame.vt * y1;
        let c = frame.vt * Vector3::new(self.u1.x, self.u1.y, 0.0);
        let d = frame.ut * Vector3::new(self.u2.x, self.u2.y, 0.0);
        let p = b * alpha + c * beta;
        let (s, ds) = (&frame.s, &frame.ds);
        let left = s.component_mul(&p).cross(&a) + s.component_mul(&b).cross(&d) * beta;
        let right = -(p.cross(&s.component_mul(&a)) + b.cross(&s.component_mul(&d)) * beta);
        let turn = a.dot(&ds.component_mul(&p)) + beta * d.dot(&ds.component_mul(&b));
        Row::from([left.x, left.y, left.z, right.x, right.y, right.z, turn])
    }
}

/// One motion's 7 tangent coordinates of a Jacobian row.
type Row = SVector<f64, DIM>;

/// One motion pair's block of J^T W J.
type Block = SMatrix<f64, DIM, DIM>;

/// block += u v^T, only its lower triangle when `lower` (a diagonal block: the upper triangle is
/// filled at the end).
#[inline(always)]
fn add_outer(block: &mut Block, u: &Row, v: &Row, lower: bool) {
    for c in 0..DIM {
        for r in if lower { c } else { 0 }..DIM {
            block[(r, c)] += u[r] * v[c];
        }
    }
}

/// What the tangent derivatives need of one manifold point: U^T, V^T, S = diag(cos t, sin t, 0) and
/// dS/dt, as vectors of the diagonals.
struct Frame {
    ut: Matrix3<f64>,
    vt: Matrix3<f64>,
    s: Vector3<f64>,
    ds: Vector3<f64>,
}

impl Frame {
    fn new(point: &RankTwo) -> Self {
        let (sin, cos) = point.t.sin_cos();
        Self {
            ut: point.u.transpose(),
            vt: point.v.transpose(),
            s: Vector3::new(cos, sin, 0.0),
            ds: Vector3::new(-sin, cos, 0.0),
        }
    }
}

/// Refine pixel F_i by Riemannian Levenberg–Marquardt on the multibody Sampson cost.
pub fn refine(
    problem: &Problem,
    fundamentals: &[Matrix3<f64>],
    options: &RefineOptions,
    deadline: &Deadline,
) -> Result<Refinement, SolveError> {
    let cost_model = MultibodyCost::new(problem, options.outlier_threshold_px);
    let mut points: Vec<RankTwo> = fundamentals
        .iter()
        .map(|f| {
            RankTwo::from_matrix(&cost_model.to_normalised(f)).map(|p| {
                if options.essential {
                    RankTwo {
                        t: std::f64::consts::FRAC_PI_4,
                        ..p
                    }
                } else {
                    p
                }
            })
        })
        .collect::<Option<_>>()
        .ok_or_else(|| {
            SolveError::Degenerate("a starting fundamental matrix is zero or not finite".into())
        })?;
    // In essential mode t stays at pi/4: its coordinate does not move.
    let frozen = options.essential.then_some(DIM - 1);
    let mut here = cost_model.evaluate(&points, frozen);
    let mut history = vec![here.cost];
    let mut lambda = 1e-3;
    while history.len() <= options.max_iterations && here.cost > COST_FLOOR_PX2 {
        deadline.check()?;
        let Some((next, there)) = damped_step(
            &cost_model,
            &points,
            &here,
            frozen,
            options.relative_tolerance,
            &mut lambda,
        ) else {
            break;
        };
        let decrease = (here.cost - there.cost) / here.cost;
        points = next;
        here = there;
        history.push(here.cost);
        if decrease < options.relative_tolerance {
            break;
        }
    }
    let cost = here.cost;
    Ok(Refinement {
        fundamentals: points
            .iter()
            .map(|p| {
                canonical_matrix(&normalize::denormalize_fundamental(
                    &p.matrix(),
                    &problem.t1,
                    &problem.t2,
                ))
            })
            .collect(),
        iterations: history.len() - 1,
        initial_cost_px2: history[0],
        final_cost_px2: cost,
        labelled_cost_px2: cost,
        cost_history: history,
    })
}

/// One LM step: solve (A + lambda diag A) delta = -g with the system at the current points, raising
/// lambda until the step lowers the cost. Each trial is evaluated whole (cost and system), so an
/// accepted step already carries the system the next step needs. None when converged (the step's
/// predicted decrease is below `tolerance` of the cost) or when no damping up to lambda = 1e10 helps.
fn damped_step(
    model: &MultibodyCost,
    points: &[RankTwo],
    here: &Evaluation,
    frozen: Option<usize>,
    tolerance: f64,
    lambda: &mut f64,
) -> Option<(Vec<RankTwo>, Evaluation)> {
    let (a, g, cost) = (&here.a, &here.g, here.cost);
    let floor = 1e-12 * a.diagonal().amax().max(f64::MIN_POSITIVE);
    let n = model.problem.len().max(1) as f64;
    while *lambda <= 1e10 {
        let mut damped = a.clone();
        for i in 0..a.nrows() {
            damped[(i, i)] += *lambda * a[(i, i)].max(floor);
        }
        if let Some(delta) = damped.cholesky().map(|c| -c.solve(g)) {
            // Decrease of the (weighted) Gauss-Newton model: -(2 g.delta + delta^T A delta) / N.
            let predicted = -(2.0 * g.dot(&delta) + delta.dot(&(a * &delta))) / n;
            if predicted < tolerance * cost {
                return None;
            }
            let trial: Vec<RankTwo> = points
                .iter()
                .enumerate()
                .map(|(m, p)| p.retract(&delta.as_slice()[DIM * m..DIM * (m + 1)]))
                .collect();
            let there = model.evaluate(&trial, frozen);
            if there.cost < cost {
                *lambda = (*lambda * 0.1).max(1e-12);
                return Some((trial, there));
            }
        }
        *lambda *= 10.0;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Scene, SceneSpec};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn problem(n: usize, noise: f64, seed: u64) -> (Scene, Problem) {
        let s = Scene::generate(&SceneSpec {
            motions: n,
            points_per_motion: 60,
            noise_px: noise,
            seed,
            ..SceneSpec::default()
        });
        let p = Problem::of_scene(&s);
        (s, p)
    }

    #[test]
    fn riemannian_gradient_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for n in 1..=3 {
            for tau in [None, Some(2.0)] {
                let (s, p) = problem(n, 1.0, 10 + n as u64);
                let model = MultibodyCost::new(&p, tau);
                // Start away from the truth so the gradient is not tiny.
                let points: Vec<RankTwo> = s
                    .fundamentals
                    .iter()
                    .map(|f| {
                        RankTwo::from_matrix(&model.to_normalised(f))
                            .unwrap()
                            .retract(&[0.01, -0.02, 0.01, 0.02, 0.01, -0.01, 0.01])
                    })
                    .collect();
                // d/dh mean rho(e^2) = (2 / N) sum_j w_j e_j J_j . xi = (2 / N) g . xi
                let here = model.evaluate(&points, None);
                assert!(
                    (here.cost - model.cost(&points)).abs() <= 1e-14 * here.cost,
                    "n={n}: one-pass cost"
                );
                let grad = here.g * (2.0 / p.len() as f64);
                for _ in 0..5 {
                    let xi = DVector::from_fn(DIM * n, |_, _| rng.gen_range(-1.0..1.0));
                    let h = 1e-6;
                    let step = |sign: f64| -> Vec<RankTwo> {
                        points
                            .iter()
                            .enumerate()
                            .map(|(m, p)| {
                                p.retract(&(&xi * (sign * h)).as_slice()[DIM * m..DIM * (m + 1)])
                            })
                            .collect()
                    };
                    let fd = (model.cost(&step(1.0)) - model.cost(&step(-1.0))) / (2.0 * h);
                    let analytic = grad.dot(&xi);
                    assert!(
                        (fd - analytic).abs() <= 1e-5 * (1.0 + analytic.abs()),
                        "n={n} tau={tau:?}: fd {fd} analytic {analytic}"
                    );
                }
            }
        }
    }

    #[test]
    fn wrong_matches_beyond_the_truncation_do_not_move_the_refinement() {
        // One motion at 0.5 px refined with tau = 1 px from the truth: alone, and with as many wrong
        // matches again, each a correct match with its second point moved 12-30 px off its
        // epipolar line along F x1's normal (Sampson distances beyond three scales, where the Cauchy
        // weight tau^2 / e^2 alone still pulls F towards them).
        let (s, p) = problem(1, 0.5, 41);
        let settings = RefineOptions {
            outlier_threshold_px: Some(1.0),
            ..RefineOptions::default()
        };
        let alone = refine(&p, &s.fundamentals, &settings, &Deadline::none()).unwrap();
        let f = s.fundamentals[0];
        let (mut x1, mut x2) = (p.x1.clone(), p.x2.clone());
        for j in 0..p.len() {
            let line = f * Vector3::new(p.x1[j].x, p.x1[j].y, 1.0);
            let normal = Vector2::new(line.x, line.y).normalize();
            let shift = 12.0 + 18.0 * (j as f64 * 0.618).fract();
            x1.push(p.x1[j]);
            x2.push(p.x2[j] + normal * shift);
        }
        let both = Problem::new(&crate::two_view::TwoViewInput { x1, x2 }).unwrap();
        let with = refine(&both, &s.fundamentals, &settings, &Deadline::none()).unwrap();
        let (e_alone, e_with) = (
            s.f_error_px(0, &alone.fundamentals[0]),
            s.f_error_px(0, &with.fundamentals[0]),
        );
        assert!(
            (e_with - e_alone).abs() <= 1e-3,
            "F error {e_with} px with the wrong matches, {e_alone} px without"
        );
    }

    #[test]
    fn cost_never_increases_and_noise_free_truth_stays_put() {
        for n in 1..=3 {
            let (s, p) = problem(n, 1.0, 20 + n as u64);
            let perturbed: Vec<Matrix3<f64>> = s
                .fundamentals
                .iter()
                .map(|f| f + Matrix3::from_fn(|r, c| 1e-4 * ((r * 3 + c) as f64).sin() * f.amax()))
                .collect();
            let out = refine(&p, &perturbed, &RefineOptions::default(), &Deadline::none()).unwrap();
            assert!(
                out.cost_history.windows(2).all(|w| w[1] <= w[0]),
                "n={n}: {:?}",
                out.cost_history
            );
            assert!(out.final_cost_px2 < out.initial_cost_px2, "n={n}");

            let (s, p) = problem(n, 0.0, 30 + n as u64);
            let out = refine(
                &p,
                &s.fundamentals,
                &RefineOptions::default(),
                &Deadline::none(),
            )
            .unwrap();
            assert!(out.final_cost_px2 < 1e-18, "n={n}: {}", out.final_cost_px2);
            for (f, truth) in out.fundamentals.iter().zip(&s.fundamentals) {
                assert!(
                    crate::geometry::projective_distance(f, truth) < 1e-8,
                    "n={n}"
                );
            }
        }
    }
}
