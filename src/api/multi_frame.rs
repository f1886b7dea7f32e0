//! `POST /v1/multi-frame`: request, validation into solver input, response.

use super::two_view::{rows3, Rows3, Timings};
use super::{check_image_size, check_range, present, ApiError, ErrorCode, ImageSize, Limits};
use crate::deadline::Deadline;
use crate::multi_frame::{
    self, Method, MotionDetail, MultiFrameOptions, MultiFrameSolution, TrackInput,
};
use crate::solve_error::SolveError;
use nalgebra::{Matrix3x4, Vector2};
use serde::{Deserialize, Serialize};

/// Most alternation rounds a request may ask for.
pub const MAX_ITERATIONS_LIMIT: usize = 100;

/// `method`: the segmentation method, by its contract name (the CLI's `--method` reads the same
/// names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum MethodDto {
    /// Affine GPCA of the 2F x P trajectory matrix.
    Gpca,
    /// Affine LSA of the 2F x P trajectory matrix.
    Lsa,
    /// Perspective alternation with GPCA, started from W(lambda = 1).
    DepthinitGpca,
    /// Perspective alternation with LSA, started from W(lambda = 1).
    DepthinitLsa,
    /// Perspective alternation with GPCA, started from the affine GPCA segmentation.
    SeginitGpca,
    /// Perspective alternation with LSA, started from the affine LSA segmentation.
    SeginitLsa,
    /// Two-view fits over frame pairs fused into one affinity: takes missing entries; n must be given.
    Pairwise,
    /// Perspective alternation with LSA, started from the shape-interaction segmentation and kept only
    /// while it lowers the rank-4 residual (1.47 % on Hopkins155 at 0.08 s per sequence; BENCHMARKS.md).
    SiminitLsa,
    /// The perspective LSA affinity on neighbour-filled tracks times the `pairwise` affinity and the
    /// F-hypothesis preference affinity: takes missing entries; the default (the most accurate on
    /// every data set measured; BENCHMARKS.md).
    FusedLsa,
}

impl MethodDto {
    /// The contract's name, e.g. `seginit-lsa`.
    pub fn name(self) -> String {
        super::contract_name(&self)
    }
}

impl From<MethodDto> for Method {
    fn from(method: MethodDto) -> Self {
        match method {
            MethodDto::Gpca => Method::Gpca,
            MethodDto::Lsa => Method::Lsa,
            MethodDto::DepthinitGpca => Method::DepthinitGpca,
            MethodDto::DepthinitLsa => Method::DepthinitLsa,
            MethodDto::SeginitGpca => Method::SeginitGpca,
            MethodDto::SeginitLsa => Method::SeginitLsa,
            MethodDto::Pairwise => Method::Pairwise,
            MethodDto::SiminitLsa => Method::SiminitLsa,
            MethodDto::FusedLsa => Method::FusedLsa,
        }
    }
}

impl From<Method> for MethodDto {
    fn from(method: Method) -> Self {
        match method {
            Method::Gpca => MethodDto::Gpca,
            Method::Lsa => MethodDto::Lsa,
            Method::DepthinitGpca => MethodDto::DepthinitGpca,
            Method::DepthinitLsa => MethodDto::DepthinitLsa,
            Method::SeginitGpca => MethodDto::SeginitGpca,
            Method::SeginitLsa => MethodDto::SeginitLsa,
            Method::Pairwise => MethodDto::Pairwise,
            Method::SiminitLsa => MethodDto::SiminitLsa,
            Method::FusedLsa => MethodDto::FusedLsa,
        }
    }
}

/// The request body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MultiFrameRequest {
    /// `frames[f][p] = [x, y]`, pixels, or `null` where track p is not seen in frame f: F >= 2 frames
    /// of the same P tracks; a track seen in fewer than 2 frames is short (labelled -1).
    pub frames: Vec<Vec<Option<[f64; 2]>>>,
    /// Number of motions; omitted: estimated.
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub motions: Option<usize>,
    /// Segmentation method; omitted: `fused-lsa` ([`Method::default`]), for complete trajectories
    /// and for those with null entries.
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub method: Option<MethodDto>,
    /// Solver options; all optional.
    #[serde(default)]
    pub options: MultiFrameRequestOptions,
    /// `[w, h]`: the images' size in pixels, for pictures only (the solve ignores it).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub image_size: Option<ImageSize>,
}

/// `options` of a multi-frame request.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MultiFrameRequestOptions {
    /// Alternation rounds at most (default 20, at most 100).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub max_iterations: Option<usize>,
    /// Return the projective depths (F x P).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub return_depths: Option<bool>,
    /// Largest n tried when `motions` is omitted (default 4).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub max_motions: Option<usize>,
    /// Seed of the solver's random choices (default 0).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub seed: Option<u64>,
    /// Label the trajectories that no motion's reconstruction explains -1 (default false; not with
    /// `method: pairwise`).
    #[serde(
        default,
        deserialize_with = "present",
        skip_serializing_if = "Option::is_none"
    )]
    pub reject_outliers: Option<bool>,
}

impl MultiFrameRequest {
    /// Check shapes, values and limits; produce the solver's input and options (deadline unset).
    pub fn validate(&self, limits: &Limits) -> Result<(TrackInput, MultiFrameOptions), ApiError> {
        let frames = self.checked_frames(limits)?;
        if let Some(size) = &self.image_size {
            check_image_size("image_size", size)?;
        }
        let max_allowed = limits.max_motions.min(crate::labels::MAX_MOTIONS);
        check_range("motions", self.motions, 1, max_allowed)?;
        check_range(
            "options.max_motions",
            self.options.max_motions,
            1,
            max_allowed,
        )?;
        check_range(
            "options.max_iterations",
            self.options.max_iterations,
            0,
            MAX_ITERATIONS_LIMIT,
        )?;
        let options = MultiFrameOptions {
            motions: self.motions,
            max_motions: self
                .options
                .max_motions
                .unwrap_or(crate::labels::DEFAULT_MAX_MOTIONS)
                .min(max_allowed),
            method: self.method.map_or_else(Method::default, Into::into),
            max_iterations: self
                .options
                .max_iterations
                .unwrap_or(multi_frame::DEFAULT_MAX_ITERATIONS),
            return_depths: self.options.return_depths.unwrap_or(false),
            reject_outliers: self.options.reject_outliers.unwrap_or(false),
            seed: self.options.seed.unwrap_or(0),
            deadline: Deadline::none(),
        };
        Ok((TrackInput { frames }, options))
    }

    /// The trajectories, within the limits (and the solver's [`multi_frame::MAX_POINTS`]) and
    /// checked by the solver's rules ([`TrackInput::check`]).
    fn checked_frames(&self, limits: &Limits) -> Result<Vec<Vec<Option<Vector2<f64>>>>, ApiError> {
        let points = self.frames.first().map_or(0, Vec::len);
        let max_points = limits.max_points.min(multi_frame::MAX_POINTS);
        if points > max_points || points.saturating_mul(self.frames.len()) > limits.max_frame_points
        {
            return Err(ApiError::new(
                ErrorCode::PayloadTooLarge,
                format!(
                    "{} frames x {points} points exceed the limits ({} points, {} frames x points)",
                    self.frames.len(),
                    max_points,
                    limits.max_frame_points
                ),
            ));
        }
        let input = TrackInput {
            frames: self
                .frames
                .iter()
                .map(|frame| {
                    frame
                        .iter()
                        .map(|xy| xy.map(|[x, y]| Vector2::new(x, y)))
                        .collect()
                })
                .collect(),
        };
        input.check()?;
        Ok(input.frames)
    }
}

/// A 3x4 camera as rows.
pub type Rows3x4 = [[f64; 4]; 3];

/// The response body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MultiFrameResponse {
    /// Number of motions n.
    pub motions: usize,
    /// Motion of each point, 0..n-1 by first appearance; -1 for an outlier (`reject_outliers`) or a
    /// short track.
    pub labels: Vec<i64>,
    /// Tracks seen in fewer than 2 frames (short): left out of the solve and labelled -1; only when
    /// there are some.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub short_tracks: usize,
    /// Method used.
    pub method: MethodDto,
    /// What outlier rejection did; only with `reject_outliers`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outliers: Option<TrackOutliersDto>,
    /// Alternation rounds run (0 for the affine baselines).
    pub iterations: usize,
    /// True when the labels stopped changing (`siminit-lsa`: or the next round would not have lowered
    /// the rank-4 residual).
    pub converged: bool,
    /// Per motion, in label order.
    pub motions_detail: Vec<MotionDetailDto>,
    /// Projective depths F x P (each motion in its own gauge), only when asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depths: Option<Vec<Vec<Option<f64>>>>,
    /// How n was chosen.
    pub model_selection: MultiFrameModelSelection,
    /// Wall time spent, milliseconds.
    pub timings_ms: Timings,
}

/// The outlier trajectories of a multi-frame solve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackOutliersDto {
    /// Trajectories labelled -1.
    pub count: usize,
    /// Per motion, label order: the error (px; RMS reprojection error, or with missing entries RMS
    /// Sampson distance over frame pairs) above which a trajectory fits it no more (the larger of 4 x
    /// the median of the motion's trajectories, at least 1 px, and the median plus 5 robust
    /// deviations); -1 when it fits none.
    pub thresholds_px: Vec<f64>,
}

/// One motion's reconstruction, pixels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionDetailDto {
    /// Points labelled with this motion (outliers not counted).
    pub points: usize,
    /// One 3x4 camera per frame: depth (x, y, 1)^T = P_f X, in one projective frame per motion.
    pub cameras: Vec<Rows3x4>,
    /// F from frame 0 to frame f, f = 1..F-1: x_f^T F x_0 = 0, unit norm, largest entry positive; all
    /// zeros when the motion's cameras do not determine it (e.g. a motion of very few points).
    pub fundamental_matrices: Vec<Rows3>,
    /// Relative rank-4 residual of the motion's balanced depth-scaled measurement matrix (omitted for
    /// `pairwise`, which factorises nothing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank4_residual: Option<f64>,
}

/// Evidence for the number of motions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MultiFrameModelSelection {
    /// True when n was estimated.
    pub estimated: bool,
    /// Which rule decided n.
    pub criterion: MotionCriterionDto,
    /// Per candidate n (when estimated): the RMS relative rank-4 residual of its segmentation (for
    /// `fused-lsa`, the lower of its `seginit-lsa` step's and its answer's), and for `fused-lsa` how its fused affinity
    /// splits; `criterion` says which rule chose among them.
    pub scores: Vec<MotionScoreDto>,
    /// `fused-lsa`: how much lower the chosen candidate's `epipolar_score` is than the next lowest
    /// among those it was compared with (the split rules' choice and the larger candidates): the
    /// larger, the surer; absent when fewer than two finite scores were compared.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
}

/// `model_selection.criterion` of a multi-frame answer: which rule decided n.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionCriterionDto {
    /// n was given.
    Given,
    /// A candidate fitted exactly (residual at rounding level).
    Exact,
    /// `fused-lsa`: the largest separation among the candidates whose motions are all distinct.
    Separation,
    /// `fused-lsa`: past the largest separation, the largest candidate whose motions are distinct
    /// and whose residual is lower by 2x per extra motion.
    MoreMotions,
    /// `fused-lsa`: no candidate of two or more motions had distinct motions.
    NoDistinctMotions,
    /// `fused-lsa`: more motions than the rules above chose, whose labels have the lowest
    /// `epipolar_score` among that choice and the larger candidates.
    Epipolar,
    /// The other methods: the largest residual drop of at least 2x, else 1.
    ResidualDrop,
}

impl From<crate::multi_frame::Criterion> for MotionCriterionDto {
    fn from(criterion: crate::multi_frame::Criterion) -> Self {
        use crate::multi_frame::Criterion as C;
        match criterion {
            C::Given => Self::Given,
            C::Exact => Self::Exact,
            C::Separation => Self::Separation,
            C::MoreMotions => Self::MoreMotions,
            C::NoDistinctMotions => Self::NoDistinctMotions,
            C::Epipolar => Self::Epipolar,
            C::ResidualDrop => Self::ResidualDrop,
        }
    }
}

/// One candidate number of motions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionScoreDto {
    /// Candidate n.
    pub motions: usize,
    /// RMS relative rank-4 residual.
    pub residual: f64,
    /// `fused-lsa`, n >= 2: the n-th and (n+1)-th largest eigenvalues of the normalised fused affinity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eigenvalues: Option<[f64; 2]>,
    /// `fused-lsa`, n >= 2: (1 - λ_{n+1}) / (1 - λ_n), how cleanly the affinity splits into n groups.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub separation: Option<f64>,
    /// `fused-lsa`, n >= 2: the smallest, over the motions, fraction of a motion's tracks that every
    /// other motion rejects.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unique_support: Option<f64>,
    /// `fused-lsa`: the epipolar energy of the candidate's labels over a few wide frame pairs (one
    /// robust F per motion and pair) plus its motions' model cost; absent when some motion has fewer
    /// than 8 tracks seen in both frames of a pair.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epipolar_score: Option<f64>,
}

fn rows3x4(m: &Matrix3x4<f64>) -> Rows3x4 {
    [0, 1, 2].map(|r| [m[(r, 0)], m[(r, 1)], m[(r, 2)], m[(r, 3)]])
}

impl MotionDetailDto {
    fn from_detail(d: &MotionDetail) -> Self {
        Self {
            points: d.points,
            cameras: d.cameras.iter().map(rows3x4).collect(),
            fundamental_matrices: d.fundamentals.iter().map(rows3).collect(),
            rank4_residual: d.rank4_residual,
        }
    }
}

impl MultiFrameResponse {
    /// The response for a solution that took `total_ms`.
    pub fn from_solution(s: &MultiFrameSolution, total_ms: f64) -> Self {
        let seg = &s.segmentation;
        Self {
            motions: seg.motions,
            labels: seg.signed_labels(),
            short_tracks: seg.short_tracks(),
            method: s.method.into(),
            outliers: seg.rejection.as_ref().map(|r| TrackOutliersDto {
                count: r.outliers.iter().filter(|&&o| o).count(),
                thresholds_px: r.thresholds_px.clone(),
            }),
            iterations: seg.iterations,
            converged: seg.converged,
            motions_detail: s.details.iter().map(MotionDetailDto::from_detail).collect(),
            depths: s.depths.as_ref().map(|d| {
                d.row_iter()
                    .map(|r| r.iter().map(|&v| v.is_finite().then_some(v)).collect())
                    .collect()
            }),
            model_selection: MultiFrameModelSelection {
                estimated: seg.evidence.estimated(),
                criterion: seg.evidence.criterion.into(),
                scores: seg
                    .evidence
                    .scores
                    .iter()
                    .map(|c| MotionScoreDto {
                        motions: c.motions,
                        residual: c.residual,
                        eigenvalues: c.split.map(|s| s.eigenvalues),
                        separation: c.split.map(|s| s.separation),
                        unique_support: c.split.map(|s| s.unique_support),
                        epipolar_score: c.epipolar.filter(|v| v.is_finite()),
                    })
                    .collect(),
                margin: seg.evidence.margin,
            },
            timings_ms: Timings { total: total_ms },
        }
    }
}

/// Whether a count is 0 (serde's `skip_serializing_if`).
fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// Parse, validate and solve a multi-frame request body under `limits` and `deadline`. Returns the
/// response or the contract error.
pub fn run(
    body: &[u8],
    limits: &Limits,
    deadline: Deadline,
) -> Result<MultiFrameResponse, ApiError> {
    solve(&super::parse_json(body)?, limits, deadline)
}

/// Validate and solve a parsed multi-frame request under `limits` and `deadline`.
pub fn solve(
    request: &MultiFrameRequest,
    limits: &Limits,
    deadline: Deadline,
) -> Result<MultiFrameResponse, ApiError> {
    let (input, mut options) = request.validate(limits)?;
    options.deadline = deadline;
    let start = std::time::Instant::now();
    let solution = multi_frame::solve_tracks(&input, &options).map_err(|e| {
        let incomplete = matches!(e, SolveError::IncompleteTracks { .. });
        let mut error = ApiError::from(e);
        if incomplete {
            let method = MethodDto::from(options.method).name();
            error.message = format!("method {method}: {}", error.message);
        }
        error
    })?;
    Ok(MultiFrameResponse::from_solution(
        &solution,
        start.elapsed().as_secs_f64() * 1e3,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::ValueEnum;

    #[test]
    fn every_method_has_one_name_for_json_and_the_cli_and_maps_both_ways() {
        for &m in MethodDto::value_variants() {
            assert_eq!(serde_json::to_value(m).unwrap(), m.name().as_str());
            assert_eq!(MethodDto::from(Method::from(m)), m);
        }
        assert_eq!(MethodDto::SeginitLsa.name(), "seginit-lsa");
        assert_eq!(
            MethodDto::from(MultiFrameOptions::default().method),
            MethodDto::FusedLsa
        );
    }
}
