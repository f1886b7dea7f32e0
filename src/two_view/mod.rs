//! The multibody 8-point pipeline: from correspondences in two views of n rigid bodies to n, one label
//! per point and one fundamental matrix per motion (DESIGN.md §3).


pub mod motions;
pub mod multibody;
pub mod refine;
pub mod segment;

use crate::deadline::{Deadline, DeadlineExceeded};
use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Largest number of motions the solver accepts (M_5^2 - 1 = 440 points already).
pub const MAX_MOTIONS: usize = 5;
/// Default cap on the number of motions tried when it is not given.
pub const DEFAULT_MAX_MOTIONS: usize = 4;

/// Correspondences x1[j] <-> x2[j], pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoViewInput {
    /// Points in view 1.
    pub x1: Vec<Vector2<f64>>,
    /// Points in view 2, same length.
    pub x2: Vec<Vector2<f64>>,
}

/// How each point's epipolar line is computed from the multibody F.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Transfer {
    /// Gradient of nu(x2)^T M nu(x1) with respect to x2 (no factoring).
    #[default]
    Derivative,
    /// Factor M nu(x1) into n lines and keep the one closest to x2.
    Factorization,
}

/// Solver settings.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoViewOptions {
    /// The number of motions, when known.
    pub motions: Option<usize>,
    /// Largest n tried when `motions` is None. None: the largest n (<= DEFAULT_MAX_MOTIONS) that the
    /// number of points supports.
    pub max_motions: Option<usize>,
    /// Epipolar transfer route.
    pub transfer: Transfer,
    /// Seed of the random variable rotation used by polynomial factorisation.
    pub seed: u64,
    /// Refine by minimising the multibody Sampson error (DESIGN.md §3 step 8).
    pub refine: bool,
    /// Outlier threshold (px): robust refinement, and points farther from every motion are outliers.
    pub outlier_threshold_px: Option<f64>,
    /// Cooperative compute deadline.
    pub deadline: Deadline,
}

impl Default for TwoViewOptions {
    fn default() -> Self {
        Self {
            motions: None,
            max_motions: None,
            transfer: Transfer::Derivative,
            seed: 0,
            refine: true,
            outlier_threshold_px: None,
            deadline: Deadline::none(),
        }
    }
}

/// Evidence for one candidate number of motions.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionScore {
    /// Candidate n.
    pub motions: usize,
    /// Relative energy of the smallest singular value of L_n: sigma_min^2 / sum sigma^2.
    pub score: f64,
    /// Rank of L_n chosen by model selection.
    pub rank: usize,
}

/// How n was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSelection {
    /// True when n was estimated (not given).
    pub estimated: bool,
    /// One entry per candidate examined.
    pub scores: Vec<MotionScore>,
}

/// The result of a two-view solve. Motions are numbered by first appearance (point 0 has label 0).
#[derive(Debug, Clone, PartialEq)]
pub struct TwoViewSolution {
    /// Number of motions n.
    pub motions: usize,
    /// Nearest motion of each point (Sampson distance), 0..n-1.
    pub labels: Vec<usize>,
    /// Points farther than the outlier threshold from every motion (all false without a threshold).
    pub outliers: Vec<bool>,
    /// Pixel F_i, unit norm, largest entry positive, x2^T F_i x1 = 0.
    pub fundamentals: Vec<Matrix3<f64>>,
    /// (view-1, view-2) epipoles of each F_i in pixels, unit norm: F e1 = 0, e2^T F = 0.
    pub epipoles: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// The multibody F in Hartley-normalised coordinates: nu_n(T2 x2)^T M nu_n(T1 x1) = 0.
    pub multibody: DMatrix<f64>,
    /// Hartley normalisation of view 1.
    pub t1: Matrix3<f64>,
    /// Hartley normalisation of view 2.
    pub t2: Matrix3<f64>,
    /// Sampson distance (px) of each point to its own motion's F.
    pub residuals_px: Vec<f64>,
    /// How n was chosen.
    pub model_selection: ModelSelection,
    /// What the optimal refinement did (None when it was off).
    pub refinement: Option<refine::Refinement>,
}

/// Why a solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The input is malformed (lengths differ, non-finite, motions out of range).
    #[error("{message}")]
    InvalidInput {
        /// What is wrong.
        message: String,
        /// Where, e.g. `x1[3][0]`.
        path: Option<String>,
    },
    /// Fewer points than the number of motions needs.
    #[error("{motions} motion(s) need at least {needed} points, got {got}")]
    TooFewPoints {
        /// Motions requested or the maximum tried.
        motions: usize,
        /// Points needed: M_n^2 - 1.
        needed: usize,
        /// Points given.
        got: usize,
    },
    /// The points cannot determine the motions.
    #[error("{0}")]
    Degenerate(String),
    /// The deadline passed.
    #[error(transparent)]
    DeadlineExceeded(#[from] DeadlineExceeded),
}

/// Points needed to estimate the multibody F of n motions: M_n^2 - 1 (8, 35, 99, 224, 440).
pub fn points_needed(n: usize) -> usize {
    let m = crate::geometry::veronese::dimension(n);
    m * m - 1
}

/// Solve the two-view problem: estimate (or take) n, the multibody F, epipolar lines, epipoles, labels
/// and per-motion F.
pub fn solve(input: &TwoViewInput, options: &TwoViewOptions) -> Result<TwoViewSolution, SolveError> {
    let problem = multibody::Problem::new(input)?;
    let (mb, model_selection) = motions::choose(&problem, options)?;
    options.deadline.check()?;
    let seg = segment::segment(&problem, &mb, options)?;
    let refinement = if options.refine {
        let settings = refine::RefineOptions { outlier_threshold_px: options.outlier_threshold_px, ..Default::default() };
        Some(refine::refine(&problem, &seg.fundamentals, &settings, &options.deadline)?)
    } else {
        None
    };
    let fundamentals = refinement.as_ref().map_or(&seg.fundamentals, |r| &r.fundamentals).clone();
    Ok(segment::finish(&problem, mb, &fundamentals, options.outlier_threshold_px, model_selection, refinement))
}
