//! Stage 4 of the two-view pipeline, refinement.
//!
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

use crate::solve_error::SolveError;
use crate::two_view::problem::Problem;
pub mod cost;

use crate::deadline::Deadline;
use crate::geometry::manifold::{RankTwo, DIM};
use crate::geometry::{canonical_matrix, normalize};
use crate::two_view::refine::cost::{Evaluation, MultibodyCost, COST_FLOOR_PX2};
use nalgebra::Matrix3;

/// The default relative decrease below which the refinement stops: 1e-8 of the cost. 1e-10 ran up
/// to 65 steps of ever smaller gains on 300-point pairs, about 4 % of a solve, and the mean errors
/// moved by at most 0.22 points on every set measured (BENCHMARKS.md).
const RELATIVE_TOLERANCE: f64 = 1e-8;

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
    let mut probe = Probe::Whole;
    while history.len() <= options.max_iterations && here.cost > COST_FLOOR_PX2 {
        deadline.check()?;
        let Some((next, there)) = damped_step(
            &cost_model,
            &points,
            &here,
            frozen,
            options.relative_tolerance,
            &mut lambda,
            &mut probe,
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

/// How a step's first trial is evaluated. A trial that fails needs only its cost, and the cost alone is
/// about a quarter of an evaluation's work (on Hopkins155's frame pairs): so every trial is costed
/// first and evaluated whole (cost and system) only if kept, except a first trial while first trials
/// are kept. Where the damping just lowered is too little, a step's first trial fails and the next, at
/// ten times the damping, is kept: on Hopkins155's frame pairs of two and three motions 39-47 % of the
/// trials fail. Where the damping is at its floor (two views of many matches) no trial fails and
/// none is costed twice. Every trial is judged by the same cost, bit for bit ([`MultibodyCost::cost`]),
/// so the steps are the same either way.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Probe {
    /// The last step's first trial was kept: this step's first trial is evaluated whole.
    Whole,
    /// It failed: this step's first trial is costed first.
    CostFirst,
}

/// One LM step: solve (A + lambda diag A) delta = -g with the system at the current points, raising
/// lambda until the step lowers the cost. A kept trial is evaluated whole, so it carries the system
/// the next step needs; a trial is costed alone first but where [`Probe`] says. None when converged
/// (the step's predicted decrease is below `tolerance` of the cost) or when no damping up to lambda =
/// 1e10 helps.
fn damped_step(
    model: &MultibodyCost,
    points: &[RankTwo],
    here: &Evaluation,
    frozen: Option<usize>,
    tolerance: f64,
    lambda: &mut f64,
    probe: &mut Probe,
) -> Option<(Vec<RankTwo>, Evaluation)> {
    let (a, g, cost) = (&here.a, &here.g, here.cost);
    let floor = 1e-12 * a.diagonal().amax().max(f64::MIN_POSITIVE);
    let n = model.problem.len().max(1) as f64;
    let mut first = true;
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
            let kept = if !first || *probe == Probe::CostFirst {
                (model.cost(&trial) < cost).then(|| model.evaluate(&trial, frozen))
            } else {
                Some(model.evaluate(&trial, frozen)).filter(|there| there.cost < cost)
            };
            if first {
                *probe = if kept.is_some() {
                    Probe::Whole
                } else {
                    Probe::CostFirst
                };
                first = false;
            }
            if let Some(there) = kept {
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
    use nalgebra::{DVector, Vector2, Vector3};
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
        let both = Problem::new(&crate::two_view::input::TwoViewInput { x1, x2 }).unwrap();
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
