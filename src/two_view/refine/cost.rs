//! Stage 4 of the two-view pipeline, the cost the refinement minimises: the label-free multibody Sampson
//! error, its Gauss-Newton model (J^T W J and J^T W e over each motion's 7 tangent coordinates) and the
//! truncated Cauchy loss that makes it robust.

use crate::geometry::manifold::{RankTwo, DIM};
use crate::geometry::normalize;
use crate::geometry::simd;
use crate::labels::MAX_MOTIONS;
use crate::two_view::problem::Problem;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, SMatrix, SVector, Vector2, Vector3};

/// Beyond this many Cauchy scales a squared distance costs a constant and pulls no more (a
/// redescending loss, as MAGSAC++'s weights vanish beyond its largest threshold). The Cauchy weight
/// tau^2 / e^2 of a far point decays slowly, and hundreds of wrong matches a few scales from the
/// epipolar lines bent each F towards them: refined from the true inliers' F, one real pair with 69 %
/// wrong matches came out at 0.9 px median inlier distance against the start's 0.39. Measured
/// (BENCHMARKS.md, twelfth session): adelaide_static 2.82 -> 2.51 %, Hopkins155 two-view 6.00 ->
/// 5.83, half re-paired 16.10 -> 15.12; at 2 scales 2.37, 6.17 and 15.68, at 5 scales 2.73 on
/// adelaide_static.
pub const TRUNCATION: f64 = 3.0;

/// A cost (mean px^2) below which there is nothing left to refine: rounding error of exact data.
pub(crate) const COST_FLOOR_PX2: f64 = 1e-20;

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
    /// The correspondences the cost is over.
    pub(crate) problem: &'a Problem,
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
    #[inline]
    pub fn loss(&self, e2: f64) -> f64 {
        match self.tau {
            // Beyond the truncation the loss is its value there (flat_loss), without the logarithm.
            Some(_) if e2 >= self.truncated_e2 => self.flat_loss,
            Some(t) => t * t * (e2 / (t * t)).ln_1p(),
            None => e2,
        }
    }

    /// IRLS weight rho'(e^2): 0 beyond the truncation.
    #[inline]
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
    /// Compiled twice, for plain x86-64 and for AVX2 (chosen at run time: [`simd`]), with the same
    /// answers bit for bit.
    pub fn evaluate(&self, points: &[RankTwo], frozen: Option<usize>) -> Evaluation {
        #[cfg(target_arch = "x86_64")]
        if simd::avx2() {
            // SAFETY: the CPU has AVX2, the only feature the function enables.
            return unsafe { self.evaluate_avx2(points, frozen) };
        }
        self.evaluate_any(points, frozen)
    }

    /// [`Self::evaluate`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn evaluate_avx2(&self, points: &[RankTwo], frozen: Option<usize>) -> Evaluation {
        self.evaluate_any(points, frozen)
    }

    /// The body of [`Self::evaluate`], inlined into each of its compilations.
    #[inline(always)]
    fn evaluate_any(&self, points: &[RankTwo], frozen: Option<usize>) -> Evaluation {
        // The same arithmetic for every n; a known n unrolls the loops over the motions.
        match points.len() {
            1 => self.evaluate_of::<1>(points, frozen),
            2 => self.evaluate_of::<2>(points, frozen),
            3 => self.evaluate_of::<3>(points, frozen),
            _ => self.evaluate_of::<DYNAMIC>(points, frozen),
        }
    }

    /// [`Self::evaluate`] for N motions (N = [`DYNAMIC`]: as many as `points`, at most MAX_MOTIONS).
    #[inline(always)]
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

    /// The cost alone at `points` (mean loss, px^2): the sum [`Self::evaluate`] makes, bit for bit,
    /// without the system (at two motions about half of an evaluation's work). Compiled twice, as
    /// [`Self::evaluate`] is.
    pub fn cost(&self, points: &[RankTwo]) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if simd::avx2() {
            // SAFETY: the CPU has AVX2, the only feature the function enables.
            return unsafe { self.cost_avx2(points) };
        }
        self.cost_any(points)
    }

    /// [`Self::cost`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn cost_avx2(&self, points: &[RankTwo]) -> f64 {
        self.cost_any(points)
    }

    /// The body of [`Self::cost`], inlined into each of its compilations.
    #[inline(always)]
    fn cost_any(&self, points: &[RankTwo]) -> f64 {
        match points.len() {
            1 => self.cost_of::<1>(points),
            2 => self.cost_of::<2>(points),
            3 => self.cost_of::<3>(points),
            _ => self.cost_of::<DYNAMIC>(points),
        }
    }

    /// [`Self::cost`] for N motions: the loop of [`Self::evaluate_of`] without the system.
    #[inline(always)]
    fn cost_of<const N: usize>(&self, points: &[RankTwo]) -> f64 {
        let n = motions::<N>(points.len());
        let fs: Vec<Matrix3<f64>> = points[..n].iter().map(RankTwo::matrix).collect();
        let mut t = Terms::<N>::default();
        let mut total = 0.0;
        for (y1, y2) in self.problem.y1.iter().zip(&self.problem.y2) {
            if self.terms(&mut t, &fs, y1, y2) {
                total += self.loss(t.e * t.e);
            }
        }
        total / self.problem.len().max(1) as f64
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
    #[inline]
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::{Scene, SceneSpec};

    /// The AVX2 and the plain x86-64 compilations of the evaluation give the same cost, system and
    /// gradient bit for bit: 1-4 motions (each unrolled count and the dynamic one), with and
    /// without the robust loss, with a frozen coordinate, away from the truth (so that some
    /// correspondences are beyond the truncation). Where the CPU has no AVX2 only one path exists.
    #[test]
    fn both_compilations_agree_bit_for_bit() {
        if !simd::avx2() {
            eprintln!("no AVX2 on this CPU: one compilation only");
            return;
        }
        for n in 1..=4 {
            let scene = Scene::generate(&SceneSpec {
                motions: n,
                points_per_motion: 37,
                noise_px: 1.0,
                seed: 50 + n as u64,
                ..SceneSpec::default()
            });
            let problem = Problem::of_scene(&scene);
            for tau in [None, Some(1.5)] {
                let model = MultibodyCost::new(&problem, tau);
                let points: Vec<RankTwo> = scene
                    .fundamentals
                    .iter()
                    .map(|f| {
                        RankTwo::from_matrix(&model.to_normalised(f))
                            .unwrap()
                            .retract(&[0.02, -0.01, 0.01, 0.03, -0.02, 0.01, 0.02])
                    })
                    .collect();
                for frozen in [None, Some(DIM - 1)] {
                    let plain = model.evaluate_any(&points, frozen);
                    // SAFETY: the CPU has AVX2 (checked above).
                    let wide = unsafe { model.evaluate_avx2(&points, frozen) };
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    let case = format!("n={n} tau={tau:?} frozen={frozen:?}");
                    assert_eq!(plain.cost.to_bits(), wide.cost.to_bits(), "{case}");
                    assert_eq!(bits(plain.a.as_slice()), bits(wide.a.as_slice()), "{case}");
                    assert_eq!(bits(plain.g.as_slice()), bits(wide.g.as_slice()), "{case}");
                    // The cost alone is the evaluation's cost, on both compilations.
                    assert_eq!(
                        model.cost_any(&points).to_bits(),
                        plain.cost.to_bits(),
                        "{case}"
                    );
                    // SAFETY: as above.
                    let wide_cost = unsafe { model.cost_avx2(&points) };
                    assert_eq!(wide_cost.to_bits(), plain.cost.to_bits(), "{case}");
                }
            }
        }
    }
}
