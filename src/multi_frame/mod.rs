//! Projective factorisation of multiple rigid-body motions (DESIGN.md §4), with the affine GPCA and
//! LSA baselines: `solve(&MultiFrameInput, &MultiFrameOptions)`.
//!
//! Pipeline: Hartley-normalise each frame; initialise a segmentation (affine GPCA/LSA of the 2F x P
//! trajectory matrix for `seginit-*`, GPCA/LSA of W(lambda = 1) for `depthinit-*`); then alternate
//! per-motion Sturm–Triggs factorisation and GPCA/LSA segmentation of the depth-scaled 3F x P matrix
//! (columns normalised) until the labels stop changing or `max_iterations` is reached. The depths of each
//! point in that matrix are those under the motion whose camera subspace it fits best (`depths.rs`), so a
//! point wrongly assigned in one round is scaled consistently with its own motion in the next. The GPCA variants
//! end with a few rounds of reassignment to the best-fitting motion (projective K-subspaces), which fixes
//! GPCA's errors near subspace intersections; for LSA it does not help on Hopkins155 (BENCHMARKS.md).
//! `siminit-lsa` starts from the shape-interaction segmentation of the affine matrix (`interaction.rs`)
//! and keeps a round only while it lowers the total rank-4 residual: a descent from that start, which
//! stops before the alternation can drift away from it. `fused-lsa` (`fused.rs`), the default, runs
//! `seginit-lsa` on the tracks (filled where entries are missing) and clusters its LSA affinity times
//! two affinities of frame pairs: the two-view co-membership of `pairwise.rs` and the F-hypothesis
//! preference of `preference.rs`. With `reject_outliers`, tracks that no motion's reconstruction
//! explains are then marked (`outliers.rs`) and every motion is refactorised without them.

mod depths;
mod details;
mod fused;
pub mod gpca;
pub mod interaction;
pub mod lsa;
mod motions;
mod neighbour_fill;
pub mod outliers;
pub mod pairwise;
mod preference;
pub mod project;
pub mod spectral;
pub mod sturm_triggs;

use crate::deadline::Deadline;
use crate::geometry::normalize;
use nalgebra::{DMatrix, Matrix3, Vector2, Vector3};
use sturm_triggs::Factorization;

pub use details::MotionDetail;
pub use motions::{MotionEvidence, MotionScore, Split};

use crate::labels::{self, DEFAULT_MAX_MOTIONS, MAX_MOTIONS};
/// Most trajectories per solve: the segmenters build one dense P x P affinity (5000 points: 200 MB).
pub const MAX_POINTS: usize = 5000;
/// Points every motion needs at least.
pub const MIN_POINTS_PER_MOTION: usize = 5;
/// Reassignment rounds at most after the alternation.
const POLISH_ROUNDS: usize = 10;
/// Default cap on alternation rounds.
pub const DEFAULT_MAX_ITERATIONS: usize = 20;

/// Trajectories: `frames[f][p]` is point p in frame f, pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiFrameInput {
    /// F frames of P points each.
    pub frames: Vec<Vec<Vector2<f64>>>,
}

/// Trajectories that may have missing entries: `frames[f][p]` is point p in frame f (pixels), or `None`
/// where track p is not seen in frame f. Every track needs at least 2 observed frames.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackInput {
    /// F frames of P entries each.
    pub frames: Vec<Vec<Option<Vector2<f64>>>>,
}

impl TrackInput {
    /// The number of tracks with at least one missing entry (tracks: the length of frame 0).
    pub fn incomplete_tracks(&self) -> usize {
        let points = self.frames.first().map_or(0, Vec::len);
        (0..points)
            .filter(|&p| {
                self.frames
                    .iter()
                    .any(|frame| frame.get(p).is_none_or(Option::is_none))
            })
            .count()
    }

    /// The complete trajectories, when no entry is missing (None otherwise).
    pub fn complete(&self) -> Option<MultiFrameInput> {
        let frames: Option<Vec<Vec<Vector2<f64>>>> = self
            .frames
            .iter()
            .map(|frame| frame.iter().copied().collect())
            .collect();
        frames.map(|frames| MultiFrameInput { frames })
    }
}

impl From<&MultiFrameInput> for TrackInput {
    fn from(input: &MultiFrameInput) -> Self {
        Self {
            frames: input
                .frames
                .iter()
                .map(|frame| frame.iter().copied().map(Some).collect())
                .collect(),
        }
    }
}

/// Segmentation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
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
    /// Two-view fits over frame pairs fused into one affinity, then spectral clustering: works on
    /// observed entries only, so tracks may have missing entries (`pairwise.rs`); n must be given.
    Pairwise,
    /// Perspective alternation with LSA, started from the shape-interaction segmentation of the affine
    /// trajectory matrix (`interaction.rs`), keeping a round only while it lowers the rank-4 residual.
    SiminitLsa,
    /// For tracks with missing entries: the perspective LSA affinity of `seginit-lsa` on the tracks
    /// filled in from their image neighbours, times the `pairwise` affinity and the preference
    /// affinity of F hypotheses over frame pairs, clustered spectrally (`fused.rs`); n is estimated as
    /// `seginit-lsa` does when not given. The default, for complete trajectories too: the most
    /// accurate method on every data set measured (BENCHMARKS.md), at 3-5 times the cost of
    /// `seginit-lsa`.
    #[default]
    FusedLsa,
}

/// Which subspace segmenter a method uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Segmenter {
    Gpca,
    Lsa,
}

impl Method {
    /// The methods for complete trajectories, baselines first (see also [`Method::INCOMPLETE`]).
    pub const ALL: [Method; 7] = [
        Method::Gpca,
        Method::Lsa,
        Method::DepthinitGpca,
        Method::DepthinitLsa,
        Method::SeginitGpca,
        Method::SeginitLsa,
        Method::SiminitLsa,
    ];

    /// The methods compared on complete trajectories (the synthetic sweep, the Hopkins155 fixtures):
    /// [`Method::ALL`] and `fused-lsa`, the default.
    pub const COMPARED: [Method; 8] = {
        let mut out = [Method::FusedLsa; 8];
        let mut i = 0;
        while i < Method::ALL.len() {
            out[i] = Method::ALL[i];
            i += 1;
        }
        out
    };

    /// The methods that also take trajectories with missing entries.
    pub const INCOMPLETE: [Method; 2] = [Method::Pairwise, Method::FusedLsa];

    /// True for the two affine baselines (no depths are estimated).
    pub fn is_affine(self) -> bool {
        matches!(self, Method::Gpca | Method::Lsa)
    }

    /// True for the methods that need complete trajectories (no missing entries).
    pub fn needs_complete_tracks(self) -> bool {
        !Method::INCOMPLETE.contains(&self)
    }

    /// True when a round is kept only if it lowers the alternation's objective (else the loop stops).
    fn descends(self) -> bool {
        self == Method::SiminitLsa
    }

    fn segmenter(self) -> Segmenter {
        match self {
            Method::Gpca | Method::DepthinitGpca | Method::SeginitGpca => Segmenter::Gpca,
            _ => Segmenter::Lsa,
        }
    }
}

/// Solver settings.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiFrameOptions {
    /// The number of motions, when known.
    pub motions: Option<usize>,
    /// Largest n tried when `motions` is None.
    pub max_motions: usize,
    /// Segmentation method.
    pub method: Method,
    /// Alternation rounds at most (perspective methods).
    pub max_iterations: usize,
    /// Return the projective depths.
    pub return_depths: bool,
    /// Mark the trajectories that no motion explains as outliers ([`outliers`]); not for `pairwise`.
    pub reject_outliers: bool,
    /// Seed of the k-means++ restarts and the Krylov start blocks.
    pub seed: u64,
    /// Cooperative compute deadline.
    pub deadline: Deadline,
}

impl Default for MultiFrameOptions {
    fn default() -> Self {
        Self {
            motions: None,
            max_motions: DEFAULT_MAX_MOTIONS,
            method: Method::default(),
            max_iterations: DEFAULT_MAX_ITERATIONS,
            return_depths: false,
            reject_outliers: false,
            seed: 0,
            deadline: Deadline::none(),
        }
    }
}

/// Labels and how the alternation went.
#[derive(Debug, Clone, PartialEq)]
pub struct Segmentation {
    /// Number of motions n.
    pub motions: usize,
    /// Motion of each point, 0..n-1 by first appearance.
    pub labels: Vec<usize>,
    /// Alternation rounds run (0 for the affine baselines).
    pub iterations: usize,
    /// True when the labels stopped changing, or (`siminit-lsa`) the next round would not have lowered
    /// the rank-4 residual (always true for the affine baselines).
    pub converged: bool,
    /// How n was chosen.
    pub evidence: MotionEvidence,
    /// The outlier trajectories, when they were rejected (`reject_outliers`).
    pub rejection: Option<outliers::Rejection>,
}

impl Segmentation {
    /// Whether trajectory j is an outlier.
    pub fn is_outlier(&self, j: usize) -> bool {
        self.rejection.as_ref().is_some_and(|r| r.outliers[j])
    }

    /// The contract's labels: the motion of each trajectory, -1 for an outlier.
    pub fn signed_labels(&self) -> Vec<i64> {
        match &self.rejection {
            Some(r) => labels::signed(&self.labels, &r.outliers),
            None => self.labels.iter().map(|&l| l as i64).collect(),
        }
    }

    /// The labels with every outlier moved past the motions (so [`labels::groups`] leaves it out).
    fn inlier_labels(&self) -> Vec<usize> {
        match &self.rejection {
            Some(r) => outliers::inlier_labels(&self.labels, &r.outliers),
            None => self.labels.clone(),
        }
    }
}

/// The full result of a multi-frame solve.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiFrameSolution {
    /// The segmentation.
    pub segmentation: Segmentation,
    /// Method used.
    pub method: Method,
    /// Per motion, in label order: cameras, fundamental matrices, residual.
    pub details: Vec<MotionDetail>,
    /// Projective depths F x P (each motion in its own gauge), when asked for.
    pub depths: Option<DMatrix<f64>>,
}

pub use crate::solve_error::SolveError;

/// Solve: segment, then factorise every motion and derive its cameras and fundamental matrices
/// (`pairwise`: as [`solve_tracks`] does).
pub fn solve(
    input: &MultiFrameInput,
    options: &MultiFrameOptions,
) -> Result<MultiFrameSolution, SolveError> {
    if !options.method.needs_complete_tracks() {
        return solve_tracks(&TrackInput::from(input), options);
    }
    let data = Normalized::new(input)?;
    let (segmentation, factorizations) = run(&data, options, true)?;
    let (segmentation, factorizations) =
        rejected(segmentation, factorizations, &data, None, options)?;
    Ok(factorised(segmentation, &factorizations, &data, options))
}

/// The solution of a segmentation and its motions' factorisations: cameras and fundamental matrices
/// per motion, and the depths when asked for.
fn factorised(
    segmentation: Segmentation,
    factorizations: &[Factorization],
    data: &Normalized,
    options: &MultiFrameOptions,
) -> MultiFrameSolution {
    let details = factorizations
        .iter()
        .map(|f| details::detail(f, &data.transforms))
        .collect();
    let depths = options
        .return_depths
        .then(|| data.depths(&segmentation.inlier_labels(), factorizations));
    MultiFrameSolution {
        segmentation,
        method: options.method,
        details,
        depths,
    }
}

/// With `reject_outliers`: the outlier trajectories of the segmentation (`observed`: which entries
/// count, None for all), and every motion refactorised without them; else the input unchanged.
fn rejected(
    mut segmentation: Segmentation,
    factorizations: Vec<Factorization>,
    data: &Normalized,
    observed: Option<&[Vec<bool>]>,
    options: &MultiFrameOptions,
) -> Result<(Segmentation, Vec<Factorization>), SolveError> {
    if !options.reject_outliers {
        return Ok((segmentation, factorizations));
    }
    let deadline = &options.deadline;
    let rejection = outliers::find(
        data,
        observed,
        &segmentation.labels,
        &factorizations,
        deadline,
    )?;
    let any = rejection.outliers.iter().any(|&o| o);
    segmentation.rejection = Some(rejection);
    if !any {
        return Ok((segmentation, factorizations));
    }
    let facts = data.factorize(
        &segmentation.inlier_labels(),
        segmentation.motions,
        deadline,
    )?;
    Ok((segmentation, facts))
}

/// Segment only (what the benchmark times): labels, without the final per-motion factorisations of the
/// affine baselines.
pub fn segment(
    input: &MultiFrameInput,
    options: &MultiFrameOptions,
) -> Result<Segmentation, SolveError> {
    if !options.method.needs_complete_tracks() {
        return segment_tracks(&TrackInput::from(input), options);
    }
    let data = Normalized::new(input)?;
    let (segmentation, factorizations) = run(&data, options, options.reject_outliers)?;
    Ok(rejected(segmentation, factorizations, &data, None, options)?.0)
}

/// Solve trajectories that may have missing entries: complete ones as [`solve`] does; incomplete ones
/// with a method that handles them, else [`SolveError::IncompleteTracks`] at the first missing entry
/// (`frames[f][p]`, frame by frame) that counts the incomplete tracks.
pub fn solve_tracks(
    input: &TrackInput,
    options: &MultiFrameOptions,
) -> Result<MultiFrameSolution, SolveError> {
    if options.method == Method::Pairwise {
        let segmentation = segment_pairwise(input, options)?;
        let details = labels::groups(&segmentation.labels, segmentation.motions)
            .iter()
            .map(|group| MotionDetail {
                points: group.len(),
                cameras: Vec::new(),
                fundamentals: pairwise::fundamentals(&input.frames, group),
                rank4_residual: None,
                iterations: 0,
            })
            .collect();
        return Ok(MultiFrameSolution {
            segmentation,
            method: options.method,
            details,
            depths: None,
        });
    }
    if options.method == Method::FusedLsa {
        input.check()?;
        let (segmentation, factorizations, data) = fused::segment(input, options)?;
        return Ok(factorised(segmentation, &factorizations, &data, options));
    }
    solve(&complete_for(input)?, options)
}

/// Segment trajectories that may have missing entries (see [`solve_tracks`]; what the benchmark times).
pub fn segment_tracks(
    input: &TrackInput,
    options: &MultiFrameOptions,
) -> Result<Segmentation, SolveError> {
    if options.method == Method::Pairwise {
        return segment_pairwise(input, options);
    }
    if options.method == Method::FusedLsa {
        input.check()?;
        return Ok(fused::segment(input, options)?.0);
    }
    segment(&complete_for(input)?, options)
}

/// The `pairwise` segmentation (n given, else a 422 at `motions`).
fn segment_pairwise(
    input: &TrackInput,
    options: &MultiFrameOptions,
) -> Result<Segmentation, SolveError> {
    input.check()?;
    let Some(n) = options.motions else {
        return Err(SolveError::InvalidInput {
            message:
                "method pairwise needs the number of motions (motions): it does not estimate it"
                    .into(),
            path: Some("motions".into()),
        });
    };
    if options.reject_outliers {
        return Err(SolveError::InvalidInput {
            message: "method pairwise does not reject outliers: it reconstructs no motion".into(),
            path: Some("options.reject_outliers".into()),
        });
    }
    let points = input.frames.first().map_or(0, Vec::len);
    let evidence = motions::given(n, points)?;
    let labels = pairwise::segment(&input.frames, n, options.seed, &options.deadline)?;
    Ok(Segmentation {
        motions: n,
        labels,
        iterations: 0,
        converged: true,
        evidence,
        rejection: None,
    })
}

/// The complete input of a method that needs it, after the shape checks of [`TrackInput::check`].
fn complete_for(input: &TrackInput) -> Result<MultiFrameInput, SolveError> {
    input.check()?;
    match input.complete() {
        Some(complete) => Ok(complete),
        None => {
            let incomplete = input.incomplete_tracks();
            let points = input.frames.first().map_or(0, Vec::len);
            let first = input.frames.iter().enumerate().find_map(|(f, frame)| {
                frame
                    .iter()
                    .position(Option::is_none)
                    .map(|p| format!("frames[{f}][{p}]"))
            });
            Err(SolveError::IncompleteTracks {
                incomplete,
                points,
                path: first.unwrap_or_else(|| "frames".into()),
            })
        }
    }
}

/// The shape and value rules of trajectories (the one place they are written): at least 2 frames of
/// equally many entries (at most [`MAX_POINTS`]), finite where present, every track seen in at least
/// 2 frames. `entry` reads an entry as a point (None: missing).
fn check_frames<T>(
    frames: &[Vec<T>],
    entry: impl Fn(&T) -> Option<&Vector2<f64>>,
) -> Result<(), SolveError> {
    let invalid = |message: String, path: String| SolveError::InvalidInput {
        message,
        path: Some(path),
    };
    if frames.len() < 2 {
        return Err(invalid(
            format!("need at least 2 frames, got {}", frames.len()),
            "frames".into(),
        ));
    }
    let p = frames[0].len();
    if p > MAX_POINTS {
        return Err(invalid(
            format!("{p} trajectories exceed the solver's limit of {MAX_POINTS}"),
            "frames[0]".into(),
        ));
    }
    let mut seen = vec![0usize; p];
    for (f, frame) in frames.iter().enumerate() {
        if frame.len() != p {
            return Err(invalid(
                format!("frame {f} has {} points, frame 0 has {p}", frame.len()),
                format!("frames[{f}]"),
            ));
        }
        for (j, x) in frame.iter().enumerate() {
            if let Some(x) = entry(x) {
                if let Some(k) = x.iter().position(|v| !v.is_finite()) {
                    return Err(SolveError::not_finite(format!("frames[{f}][{j}][{k}]")));
                }
                seen[j] += 1;
            }
        }
    }
    match seen.iter().position(|&k| k < 2) {
        Some(j) => Err(invalid(
            format!(
                "trajectory {j} is seen in {} frame(s) (frames[f][{j}] is null elsewhere): a \
                 trajectory needs at least 2 observed frames",
                seen[j]
            ),
            "frames".into(),
        )),
        None => Ok(()),
    }
}

impl TrackInput {
    /// The shape and value rules (see [`check_frames`]).
    pub fn check(&self) -> Result<(), SolveError> {
        check_frames(&self.frames, |x| x.as_ref())
    }
}

impl MultiFrameInput {
    /// The shape and value rules (see [`check_frames`]).
    pub fn check(&self) -> Result<(), SolveError> {
        check_frames(&self.frames, |x| Some(x))
    }
}

/// The input in Hartley-normalised homogeneous coordinates, one similarity per frame.
struct Normalized {
    pixels: Vec<Vec<Vector2<f64>>>,
    points: Vec<Vec<Vector3<f64>>>,
    transforms: Vec<Matrix3<f64>>,
}

impl Normalized {
    fn new(input: &MultiFrameInput) -> Result<Self, SolveError> {
        input.check()?;
        let mut points = Vec::with_capacity(input.frames.len());
        let mut transforms = Vec::with_capacity(input.frames.len());
        for (f, frame) in input.frames.iter().enumerate() {
            let t = normalize::hartley(frame)
                .map_err(|e| SolveError::Degenerate(format!("frame {f}: {e}")))?;
            points.push(normalize::apply_all(&t, frame));
            transforms.push(t);
        }
        Ok(Self {
            pixels: input.frames.clone(),
            points,
            transforms,
        })
    }

    fn frames(&self) -> usize {
        self.points.len()
    }

    fn len(&self) -> usize {
        self.points.first().map_or(0, Vec::len)
    }

    /// The 2F x P affine trajectory matrix in pixels (uncentred: the whitened projection of GPCA and LSA
    /// is what the published baselines use, and it is not invariant to re-centring).
    fn affine(&self) -> DMatrix<f64> {
        DMatrix::from_fn(2 * self.frames(), self.len(), |r, j| {
            self.pixels[r / 2][j][r % 2]
        })
    }

    /// W(lambda) with unit columns, from per-point depths (frames x P).
    fn scaled(&self, depths: &DMatrix<f64>) -> DMatrix<f64> {
        project::unit_columns(sturm_triggs::measurement(&self.points, depths))
    }

    /// The trajectories of the points in `group`.
    fn subset(&self, group: &[usize]) -> Vec<Vec<Vector3<f64>>> {
        self.points
            .iter()
            .map(|frame| group.iter().map(|&j| frame[j]).collect())
            .collect()
    }

    /// Depths of every point under the motion whose camera subspace it fits best (the trajectory's
    /// column of W(lambda) then lies in that motion's subspace when the point belongs to it).
    fn best_depths(
        &self,
        factorizations: &[Factorization],
        deadline: &Deadline,
    ) -> Result<DMatrix<f64>, SolveError> {
        let mut out = DMatrix::from_element(self.frames(), self.len(), 1.0);
        for j in 0..self.len() {
            deadline.check()?;
            let track: Vec<Vector3<f64>> = self.points.iter().map(|frame| frame[j]).collect();
            let best = factorizations
                .iter()
                .filter(|f| f.depths.ncols() > 0)
                .map(|f| depths::fit_track(&track, &f.cameras))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((d, _)) = best {
                out.set_column(j, &d);
            }
        }
        Ok(out)
    }

    /// Reassign every point to the motion whose camera subspace it fits best and refactorise, while
    /// that lowers the objective (at most [`POLISH_ROUNDS`] rounds, no motion below the minimum size):
    /// projective K-subspaces, the usual remedy for GPCA's errors near subspace intersections.
    fn polish(
        &self,
        mut labels: Vec<usize>,
        mut facts: Vec<Factorization>,
        n: usize,
        deadline: &Deadline,
    ) -> Result<(Vec<usize>, Vec<Factorization>), SolveError> {
        for _ in 0..POLISH_ROUNDS {
            let next = labels::canonical(&self.best_motion(&facts, deadline)?);
            if next == labels
                || labels::groups(&next, n)
                    .iter()
                    .any(|g| g.len() < MIN_POINTS_PER_MOTION)
            {
                break;
            }
            let next_facts = self.factorize(&next, n, deadline)?;
            if objective(&next_facts) >= objective(&facts) {
                break;
            }
            (labels, facts) = (next, next_facts);
        }
        Ok((labels, facts))
    }

    /// The motion whose camera subspace each point fits best.
    fn best_motion(
        &self,
        factorizations: &[Factorization],
        deadline: &Deadline,
    ) -> Result<Vec<usize>, SolveError> {
        (0..self.len())
            .map(|j| {
                deadline.check()?;
                let track: Vec<Vector3<f64>> = self.points.iter().map(|frame| frame[j]).collect();
                let best = factorizations
                    .iter()
                    .enumerate()
                    .map(|(i, f)| (i, depths::fit_track(&track, &f.cameras).1))
                    .fold(
                        (0, f64::INFINITY),
                        |best, cur| if cur.1 < best.1 { cur } else { best },
                    )
                    .0;
                Ok(best)
            })
            .collect()
    }

    /// Depths of all points (frames x P) from the per-motion factorisations.
    fn depths(&self, labels: &[usize], factorizations: &[Factorization]) -> DMatrix<f64> {
        let mut out = DMatrix::from_element(self.frames(), self.len(), 1.0);
        for (group, fact) in labels::groups(labels, factorizations.len())
            .iter()
            .zip(factorizations)
        {
            for (c, &j) in group.iter().enumerate() {
                out.set_column(j, &fact.depths.column(c));
            }
        }
        out
    }

    /// Sturm–Triggs per motion.
    fn factorize(
        &self,
        labels: &[usize],
        n: usize,
        deadline: &Deadline,
    ) -> Result<Vec<Factorization>, SolveError> {
        labels::groups(labels, n)
            .iter()
            .map(|g| Ok(sturm_triggs::factorize(&self.subset(g), deadline)?))
            .collect()
    }
}

/// Choose n (given, or the best of the candidates by the residual drop), then segment. With
/// `factorize_affine`, the affine baselines also return the per-motion factorisations of their labels.
fn run(
    data: &Normalized,
    options: &MultiFrameOptions,
    factorize_affine: bool,
) -> Result<(Segmentation, Vec<Factorization>), SolveError> {
    run_with(data, options, factorize_affine, |_, _| Ok(None))
}

/// [`run`], where, when n is estimated, `relabel` may replace each candidate's labels and score how
/// they split (`fused-lsa`); the chosen candidate is then factorised with its new labels.
fn run_with(
    data: &Normalized,
    options: &MultiFrameOptions,
    factorize_affine: bool,
    mut relabel: impl FnMut(usize, &[Factorization]) -> Result<Option<(Vec<usize>, Split)>, SolveError>,
) -> Result<(Segmentation, Vec<Factorization>), SolveError> {
    if let Some(n) = options.motions {
        let evidence = motions::given(n, data.len())?;
        return alternate(data, options, evidence, factorize_affine);
    }
    let mut results = Vec::new();
    let evidence = motions::estimate(data.len(), options.max_motions, |n| {
        let mut result = alternate(
            data,
            options,
            MotionEvidence {
                motions: n,
                estimated: true,
                scores: Vec::new(),
            },
            true,
        )?;
        let residual = (objective(&result.1) / data.len() as f64).sqrt();
        let split = if n >= 2 && residual >= motions::EXACT {
            relabel(n, &result.1)?.map(|(labels, split)| {
                result.0.labels = labels;
                split
            })
        } else {
            None
        };
        results.push(result);
        Ok(MotionScore {
            motions: n,
            residual,
            split,
        })
    })?;
    let n = evidence.motions;
    let relabelled = evidence.scores[n - 1].split.is_some();
    let (mut segmentation, mut facts) = results.swap_remove(n - 1);
    if relabelled {
        facts = data.factorize(&segmentation.labels, n, &options.deadline)?;
    }
    segmentation.evidence = evidence;
    Ok((segmentation, facts))
}

/// Initialise and alternate for the n of `evidence`.
fn alternate(
    data: &Normalized,
    options: &MultiFrameOptions,
    evidence: MotionEvidence,
    factorize_affine: bool,
) -> Result<(Segmentation, Vec<Factorization>), SolveError> {
    let n = evidence.motions;
    let deadline = &options.deadline;
    let segment_with = |m: &DMatrix<f64>| -> Result<Vec<usize>, SolveError> {
        Ok(labels::canonical(&match options.method.segmenter() {
            Segmenter::Gpca => gpca::segment(m, n, options.seed, deadline)?,
            Segmenter::Lsa => lsa::segment(m, n, options.seed, deadline)?,
        }))
    };
    let mut labels = match options.method {
        Method::DepthinitGpca | Method::DepthinitLsa => {
            segment_with(&data.scaled(&DMatrix::from_element(data.frames(), data.len(), 1.0)))?
        }
        Method::SiminitLsa => labels::canonical(&interaction::segment(
            &data.affine(),
            n,
            options.seed,
            deadline,
        )?),
        _ => segment_with(&data.affine())?,
    };
    options.deadline.check()?;
    if options.method.is_affine() {
        let facts = if factorize_affine {
            data.factorize(&labels, n, &options.deadline)?
        } else {
            Vec::new()
        };
        return Ok((
            Segmentation {
                motions: n,
                labels,
                iterations: 0,
                converged: true,
                evidence,
                rejection: None,
            },
            facts,
        ));
    }
    let (mut iterations, mut converged) = (0, false);
    let mut facts = data.factorize(&labels, n, &options.deadline)?;
    while iterations < options.max_iterations {
        options.deadline.check()?;
        iterations += 1;
        let next = segment_with(&data.scaled(&data.best_depths(&facts, deadline)?))?;
        if next == labels {
            converged = true;
            break;
        }
        let next_facts = data.factorize(&next, n, &options.deadline)?;
        if options.method.descends() && objective(&next_facts) >= objective(&facts) {
            converged = true;
            break;
        }
        (labels, facts) = (next, next_facts);
    }
    if options.method.segmenter() == Segmenter::Gpca {
        (labels, facts) = data.polish(labels, facts, n, &options.deadline)?;
    }
    Ok((
        Segmentation {
            motions: n,
            labels,
            iterations,
            converged,
            evidence,
            rejection: None,
        },
        facts,
    ))
}

/// The alternation's objective: the total squared rank-4 residual of the balanced per-motion matrices
/// (each has squared norm equal to its number of points).
fn objective(facts: &[Factorization]) -> f64 {
    facts
        .iter()
        .map(|f| f.residual * f.residual * f.depths.ncols() as f64)
        .sum()
}
