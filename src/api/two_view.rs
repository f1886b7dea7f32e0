//! `POST /v1/two-view`: request, validation into solver input, response.

use super::{check_image_size, check_range, present, ApiError, ErrorCode, ImageSize, Limits};
use crate::solve_error::SolveError;
use crate::two_view::{self, ModelSelection, TwoViewInput, TwoViewOptions, TwoViewSolution};
use nalgebra::{Matrix3, Vector2};
use serde::{Deserialize, Serialize};

/// `options.transfer`: how each point's epipolar line is computed from the multibody F.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum TransferDto {
    /// Gradient of nu(x2)^T M nu(x1) with respect to x2 (the default).
    Derivative,
    /// Factor M nu(x1) into n lines and keep the one closest to x2.
    Factorization,
}

impl From<TransferDto> for two_view::Transfer {
    fn from(transfer: TransferDto) -> Self {
        match transfer {
            TransferDto::Derivative => Self::Derivative,
            TransferDto::Factorization => Self::Factorization,
        }
    }
}

/// `options.init`: where the refinement starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum InitDto {
    /// The closed-form multibody 8-point solution.
    Algebraic,
    /// The robust sampling start.
    Sampling,
    /// Both; keep the better (the default).
    Auto,
}

impl From<InitDto> for two_view::Init {
    fn from(init: InitDto) -> Self {
        match init {
            InitDto::Algebraic => Self::Algebraic,
            InitDto::Sampling => Self::Sampling,
            InitDto::Auto => Self::Auto,
        }
    }
}

/// `options.motion_model`: which rigid motions the bodies may make.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionModelDto {
    /// Any rigid motion, or with `motions` given bodies that only translate where the data favour
    /// it (the default).
    Auto,
    /// Any rigid motion.
    General,
    /// Translations only: F_i = [e_i]x (`motions` must be given).
    Translation,
}

impl From<MotionModelDto> for two_view::MotionModel {
    fn from(m: MotionModelDto) -> Self {
        match m {
            MotionModelDto::Auto => Self::Auto,
            MotionModelDto::General => Self::General,
            MotionModelDto::Translation => Self::Translation,
        }
    }
}

/// `model_selection.criterion`: which evidence decided n.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CriterionDto {
    /// n was given.
    Given,
    /// A clean rank deficiency of L_n (exact data).
    Rank,
    /// The lowest `score` (labelling energy plus one F's model cost per motion) among the candidates
    /// whose every motion is meaningful a contrario (NFA < 1, at least 16 inliers) on the
    /// correspondences no other motion explains; one motion competes only when no candidate of more
    /// has a consensus of at least 16 points there for every motion.
    Score,
}

impl From<two_view::Criterion> for CriterionDto {
    fn from(criterion: two_view::Criterion) -> Self {
        match criterion {
            two_view::Criterion::Given => Self::Given,
            two_view::Criterion::Rank => Self::Rank,
            two_view::Criterion::Score => Self::Score,
        }
    }
}

/// The request body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwoViewRequest {
    /// Points in view 1, pixels, `[[x, y], ...]`.
    pub x1: Vec<[f64; 2]>,
    /// Points in view 2, same length.
    pub x2: Vec<[f64; 2]>,
    /// Number of motions; omitted: estimated.
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub motions: Option<usize>,
    /// Solver options; all optional.
    #[serde(default)]
    pub options: TwoViewRequestOptions,
    /// Intrinsics of calibrated cameras; with them the response has `essential_matrices`.
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub intrinsics: Option<Intrinsics>,
    /// `[[w, h], [w, h]]`: the two images' sizes in pixels, for pictures only (the solve ignores them).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub image_sizes: Option<[ImageSize; 2]>,
}

/// Camera intrinsics of the two views (upper triangular, positive focal lengths).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Intrinsics {
    /// K of view 1.
    #[serde(rename = "K1")]
    pub k1: Rows3,
    /// K of view 2.
    #[serde(rename = "K2")]
    pub k2: Rows3,
}

/// `options` of a two-view request.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TwoViewRequestOptions {
    /// Largest n tried when `motions` is omitted (1..=5).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub max_motions: Option<usize>,
    /// `derivative` (default) or `factorization`.
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub transfer: Option<TransferDto>,
    /// Seed of the solver's random choices (default 0).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub seed: Option<u64>,
    /// Start of the refinement: `algebraic`, `sampling` or `auto` (default: both, keep the better).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub init: Option<InitDto>,
    /// Most local-sample hypotheses for `sampling` / `auto` (1..=10000, default 64).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub max_hypotheses: Option<usize>,
    /// Weight (>= 0) of the spatial prior on labels when refining (default 1; 0: nearest motion).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub smoothing: Option<f64>,
    /// Optimal refinement of the multibody Sampson error (default true).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub refine: Option<bool>,
    /// Outlier threshold in pixels (1e-6..=1e6): robust refinement, and points farther than this from
    /// their motion get label -1. Default: each motion's threshold is chosen from the data (a contrario).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub outlier_threshold_px: Option<f64>,
    /// Label -1 the points no motion explains (default true); false: every point gets a motion and
    /// the fit is plain least squares. Cannot be false with `outlier_threshold_px`.
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub reject_outliers: Option<bool>,
    /// `auto` (default: any rigid motion, and with `motions` given and no intrinsics the
    /// translational fit instead of an answer with a motion of fewer than 8 points when it explains
    /// the points better), `general` (any rigid motion, never the translational fit) or
    /// `translation` (bodies that only translate, F_i = [e_i]x: a robust closed form from M_n - 1
    /// correspondences per sample; `motions` must be given, no intrinsics; `init`, `refine`,
    /// `transfer`, `smoothing` and `max_hypotheses` do not apply).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub motion_model: Option<MotionModelDto>,
}

impl TwoViewRequest {
    /// Check shapes, values and limits; produce the solver's input and options (deadline unset).
    pub fn validate(&self, limits: &Limits) -> Result<(TwoViewInput, TwoViewOptions), ApiError> {
        let input = TwoViewInput {
            x1: self.x1.iter().map(|p| Vector2::new(p[0], p[1])).collect(),
            x2: self.x2.iter().map(|p| Vector2::new(p[0], p[1])).collect(),
        };
        input.check()?;
        if input.x1.len() > limits.max_points {
            return Err(ApiError::new(
                ErrorCode::PayloadTooLarge,
                format!(
                    "{} points exceed the limit of {}",
                    input.x1.len(),
                    limits.max_points
                ),
            ));
        }
        let max_allowed = limits.max_motions.min(crate::labels::MAX_MOTIONS);
        check_range("motions", self.motions, 1, max_allowed)?;
        check_range(
            "options.max_motions",
            self.options.max_motions,
            1,
            max_allowed,
        )?;
        if let Some(t) = self.options.outlier_threshold_px {
            if !OUTLIER_THRESHOLD_PX.contains(&t) {
                let (lo, hi) = (OUTLIER_THRESHOLD_PX.start(), OUTLIER_THRESHOLD_PX.end());
                return Err(ApiError::invalid_at("options.outlier_threshold_px", format!("options.outlier_threshold_px must be between {lo:e} and {hi:e} pixels, got {t}")));
            }
            if self.options.reject_outliers == Some(false) {
                return Err(ApiError::invalid_at(
                    "options.reject_outliers",
                    "options.reject_outliers cannot be false when options.outlier_threshold_px is given",
                ));
            }
        }
        check_range(
            "options.max_hypotheses",
            self.options.max_hypotheses,
            1,
            MAX_HYPOTHESES,
        )?;
        if let Some(b) = self.options.smoothing {
            if !(b.is_finite() && b >= 0.0) {
                return Err(ApiError::invalid_at(
                    "options.smoothing",
                    format!("options.smoothing must be a finite number >= 0, got {b}"),
                ));
            }
        }
        for (view, size) in self.image_sizes.iter().flatten().enumerate() {
            check_image_size(&format!("image_sizes[{view}]"), size)?;
        }
        let intrinsics = match &self.intrinsics {
            Some(k) => Some((
                intrinsic_matrix("intrinsics.K1", &k.k1)?,
                intrinsic_matrix("intrinsics.K2", &k.k2)?,
            )),
            None => None,
        };
        let motion_model = self
            .options
            .motion_model
            .map_or(two_view::MotionModel::Auto, Into::into);
        if motion_model == two_view::MotionModel::Translation {
            if self.motions.is_none() {
                return Err(ApiError::invalid_at(
                    "motions",
                    "options.motion_model translation needs motions (the number of motions is not estimated for it)",
                ));
            }
            if self.intrinsics.is_some() {
                return Err(ApiError::invalid_at(
                    "intrinsics",
                    "options.motion_model translation does not take intrinsics",
                ));
            }
        }
        let defaults = TwoViewOptions::default();
        let options = TwoViewOptions {
            motions: self.motions,
            max_motions: self.options.max_motions,
            transfer: self.options.transfer.map_or(defaults.transfer, Into::into),
            seed: self.options.seed.unwrap_or(defaults.seed),
            refine: self.options.refine.unwrap_or(defaults.refine),
            init: self.options.init.map_or(defaults.init, Into::into),
            max_hypotheses: self
                .options
                .max_hypotheses
                .unwrap_or(defaults.max_hypotheses),
            smoothing: self.options.smoothing.unwrap_or(defaults.smoothing),
            outlier_threshold_px: self.options.outlier_threshold_px,
            reject_outliers: self
                .options
                .reject_outliers
                .unwrap_or(defaults.reject_outliers),
            intrinsics,
            motion_model,
            ..defaults
        };
        Ok((input, options))
    }
}

/// A calibration matrix: finite, upper triangular with K[2][2] = 1 after scaling, positive focal
/// lengths.
fn intrinsic_matrix(path: &str, k: &Rows3) -> Result<Matrix3<f64>, ApiError> {
    for (r, row) in k.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            if !v.is_finite() {
                return Err(SolveError::not_finite(format!("{path}[{r}][{c}]")).into());
            }
        }
    }
    let bad = |what: &str| {
        Err(ApiError::invalid_at(
            path,
            format!("{path} must be a calibration matrix: {what}"),
        ))
    };
    if k[1][0] != 0.0 || k[2][0] != 0.0 || k[2][1] != 0.0 {
        return bad("upper triangular");
    }
    if !(k[2][2] > 0.0) {
        return bad("K[2][2] > 0");
    }
    let m = Matrix3::from_fn(|r, c| k[r][c] / k[2][2]);
    if !(m[(0, 0)] > 0.0 && m[(1, 1)] > 0.0) {
        return bad("positive focal lengths");
    }
    Ok(m)
}

/// Accepted `options.outlier_threshold_px`: beyond these the squared threshold of the robust cost
/// underflows or overflows (found by fuzzing: NaN costs at 1e-200 and 1e160 px).
pub const OUTLIER_THRESHOLD_PX: std::ops::RangeInclusive<f64> = 1e-6..=1e6;

/// Largest accepted `options.max_hypotheses`.
pub const MAX_HYPOTHESES: usize = 10_000;

/// A 3x3 matrix as rows.
pub type Rows3 = [[f64; 3]; 3];

/// The response body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TwoViewResponse {
    /// Number of motions n.
    pub motions: usize,
    /// Motion of each point, 0..n-1 by first appearance; -1 marks an outlier.
    pub labels: Vec<i64>,
    /// Per-motion pixel F (unit norm, largest entry positive), in label order.
    pub fundamental_matrices: Vec<Rows3>,
    /// Per-motion essential matrices K2^T F K1 (unit norm, largest entry positive), when intrinsics
    /// were given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub essential_matrices: Option<Vec<Rows3>>,
    /// Per-motion epipoles in pixels (unit homogeneous vectors).
    pub epipoles: Vec<EpipolePair>,
    /// The multibody F and the normalisations it is expressed in.
    pub multibody: MultibodyMatrix,
    /// Sampson distance (px) of each point to its own motion.
    pub residuals_px: Vec<f64>,
    /// How n was chosen.
    pub model_selection: ModelSelectionDto,
    /// What the refinement did; absent when `options.refine` is false.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refinement: Option<RefinementDto>,
    /// Outlier rejection: how many points got -1, and at which scale.
    pub outliers: OutliersDto,
    /// The start the kept fit came from: `algebraic` (closed form) or `sampling`.
    pub start: StartDto,
    /// Wall time spent, milliseconds.
    pub timings_ms: Timings,
}

/// What outlier rejection did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutliersDto {
    /// Points labelled -1.
    pub count: usize,
    /// Inlier threshold (px) of each motion, label order: the given `outlier_threshold_px`, or the
    /// one chosen from its residuals, for a point whose neighbourhood tells nothing (a point whose
    /// neighbours agree with it gets a wider one, an isolated point a narrower); absent with
    /// `reject_outliers: false`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thresholds_px: Option<Vec<f64>>,
    /// Robust noise level (px) of the inliers' Sampson distances to their motion.
    pub noise_px: f64,
}

/// The start of the kept fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartDto {
    /// The closed-form multibody 8-point solution.
    Algebraic,
    /// The robust sampling start.
    Sampling,
    /// The robust closed form of bodies that only translate (asked for, or favoured by the data).
    Translation,
}

impl From<two_view::Start> for StartDto {
    fn from(start: two_view::Start) -> Self {
        match start {
            two_view::Start::Algebraic => Self::Algebraic,
            two_view::Start::Sampling => Self::Sampling,
            two_view::Start::Translation => Self::Translation,
        }
    }
}

/// The epipoles of one motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpipolePair {
    /// Right null vector: F e1 = 0.
    pub view1: [f64; 3],
    /// Left null vector: e2^T F = 0.
    pub view2: [f64; 3],
}

/// nu_n(T2 x2)^T M nu_n(T1 x1) = 0, with the scaled Veronese map of DESIGN.md §3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MultibodyMatrix {
    /// M_n x M_n rows.
    pub matrix: Vec<Vec<f64>>,
    /// Hartley normalisation of view 1 (pixels -> normalised).
    #[serde(rename = "T1")]
    pub t1: Rows3,
    /// Hartley normalisation of view 2.
    #[serde(rename = "T2")]
    pub t2: Rows3,
}

/// Model-selection evidence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelSelectionDto {
    /// True when n was estimated.
    pub estimated: bool,
    /// What decided: `given`, `rank` (clean rank deficiency of L_n) or `score` (the lowest score
    /// among the candidates whose every motion is meaningful on the correspondences the others
    /// leave).
    pub criterion: CriterionDto,
    /// Per candidate n.
    pub scores: Vec<ScoreDto>,
    /// With `score`: how much lower the chosen candidate's score is than the next eligible
    /// candidate's (twice a log-likelihood ratio: the larger, the surer); absent when no other
    /// candidate was eligible or n was not chosen by score.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
    /// Motions (labels) with fewer than 8 inliers of their own: bodies the solver did not find
    /// (their F's describe almost nothing); empty when every motion is found.
    #[serde(default)]
    pub weak_motions: Vec<usize>,
}

/// One candidate n.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScoreDto {
    /// Candidate n.
    pub motions: usize,
    /// log10 of the number of false alarms of the n-th motion the robust search found (below 0:
    /// meaningful); absent when the search did not reach n.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log10_nfa: Option<f64>,
    /// That motion's inliers (0 when not reached).
    pub inliers: usize,
    /// sigma_min / sigma_next of the embedded data matrix L_n (near 0: a clean fit); absent when
    /// there are too few points for the closed form.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank_gap: Option<f64>,
    /// Rank of L_n read off its singular-value gaps (M_n^2 - 1 at the true n on exact data).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank: Option<usize>,
    /// The smallest fraction of any motion's inliers that it alone explains in the robust fit of n
    /// motions (reported; no longer the criterion); absent when n was not fitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support: Option<f64>,
    /// The largest, over the motions of the robust fit of n motions, log10 NFA of a motion on the
    /// correspondences no other motion explains (a candidate may be chosen below 0); absent when n
    /// was not fitted or a motion has fewer than 16 inliers (infinite).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log10_nfa_alone: Option<f64>,
    /// The smallest, over the motions, a-contrario consensus on the correspondences no other motion
    /// explains; absent when n was not fitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub consensus_alone: Option<usize>,
    /// Labelling energy (twice the negative log-likelihood of the answer's labels, plus the spatial
    /// prior) plus one F's model cost per motion: with `score`, the lowest eligible candidate is
    /// chosen; absent when n was not fitted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub score: Option<f64>,
}

/// The refinement's report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RefinementDto {
    /// Accepted Levenberg–Marquardt steps.
    pub iterations: usize,
    /// Multibody Sampson cost before, mean px^2 (robust when an outlier threshold is set).
    pub initial_cost_px2: f64,
    /// The same after refinement (never larger).
    pub final_cost_px2: f64,
    /// After relabelling and per-motion refits: mean px^2 distance of each point to its own motion.
    pub labelled_cost_px2: f64,
}

/// Timings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    /// Solve time, milliseconds.
    pub total: f64,
}

/// Rows of a 3x3 matrix.
pub fn rows3(m: &Matrix3<f64>) -> Rows3 {
    [0, 1, 2].map(|r| [m[(r, 0)], m[(r, 1)], m[(r, 2)]])
}

impl TwoViewResponse {
    /// The response for a solution that took `total_ms`.
    pub fn from_solution(s: &TwoViewSolution, total_ms: f64) -> Self {
        let ModelSelection {
            estimated,
            criterion,
            scores,
            margin,
        } = &s.model_selection;
        Self {
            motions: s.motions,
            labels: s.signed_labels(),
            fundamental_matrices: s.fundamentals.iter().map(rows3).collect(),
            essential_matrices: s
                .essentials
                .as_ref()
                .map(|es| es.iter().map(rows3).collect()),
            epipoles: s
                .epipoles
                .iter()
                .map(|(e1, e2)| EpipolePair {
                    view1: [e1.x, e1.y, e1.z],
                    view2: [e2.x, e2.y, e2.z],
                })
                .collect(),
            multibody: MultibodyMatrix {
                matrix: s
                    .multibody
                    .row_iter()
                    .map(|r| r.iter().copied().collect())
                    .collect(),
                t1: rows3(&s.t1),
                t2: rows3(&s.t2),
            },
            residuals_px: s.residuals_px.clone(),
            model_selection: ModelSelectionDto {
                estimated: *estimated,
                criterion: (*criterion).into(),
                scores: scores
                    .iter()
                    .map(|c| ScoreDto {
                        motions: c.motions,
                        log10_nfa: c.log10_nfa,
                        inliers: c.inliers,
                        rank_gap: c.rank_gap,
                        rank: c.rank,
                        support: c.support,
                        log10_nfa_alone: c.log10_nfa_alone.filter(|v| v.is_finite()),
                        consensus_alone: c.consensus_alone,
                        score: c.score,
                    })
                    .collect(),
                margin: *margin,
                weak_motions: s.weak_motions(),
            },
            refinement: s.refinement.as_ref().map(|r| RefinementDto {
                iterations: r.iterations,
                initial_cost_px2: r.initial_cost_px2,
                final_cost_px2: r.final_cost_px2,
                labelled_cost_px2: r.labelled_cost_px2,
            }),
            outliers: OutliersDto {
                count: s.outliers.iter().filter(|o| **o).count(),
                thresholds_px: s.inlier_thresholds_px.clone(),
                noise_px: s.noise_px,
            },
            start: s.start.into(),
            timings_ms: Timings { total: total_ms },
        }
    }
}

/// Parse, validate and solve a two-view request body under `limits` and `deadline` (the whole CLI and
/// server path). Returns the response or the contract error.
pub fn run(
    body: &[u8],
    limits: &Limits,
    deadline: crate::deadline::Deadline,
) -> Result<TwoViewResponse, ApiError> {
    solve(&super::parse_json(body)?, limits, deadline)
}

/// Validate and solve a parsed two-view request under `limits` and `deadline`.
pub fn solve(
    request: &TwoViewRequest,
    limits: &Limits,
    deadline: crate::deadline::Deadline,
) -> Result<TwoViewResponse, ApiError> {
    let (input, mut options) = request.validate(limits)?;
    options.deadline = deadline;
    let start = std::time::Instant::now();
    let solution = two_view::solve(&input, &options)?;
    Ok(TwoViewResponse::from_solution(
        &solution,
        start.elapsed().as_secs_f64() * 1e3,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    fn json_name(v: impl Serialize) -> String {
        serde_json::to_value(v)
            .unwrap()
            .as_str()
            .unwrap()
            .to_string()
    }

    #[test]
    fn options_have_one_name_for_json_and_the_cli() {
        for &v in InitDto::value_variants() {
            assert_eq!(json_name(v), crate::api::contract_name(&v));
        }
        for &v in TransferDto::value_variants() {
            assert_eq!(json_name(v), crate::api::contract_name(&v));
        }
        assert_eq!(json_name(InitDto::Auto), "auto");
        assert_eq!(json_name(TransferDto::Factorization), "factorization");
    }
}
