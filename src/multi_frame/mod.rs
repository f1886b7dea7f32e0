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
//! preference of `preference.rs`; above 2 000 tracks it does so on a seeded sample of 1 000 and labels
//! the other tracks after (`sampled.rs`). With `reject_outliers`, tracks that no motion's reconstruction
//! explains are then marked (`outliers.rs`) and every motion is refactorised without them.

// The contract: input and its checks, options and methods, the result.
pub mod input;
pub mod options;
pub mod solution;

// The data every method reads, and the pieces the methods share.
mod depths;
mod details;
mod normalized;
pub mod project;
pub mod spectral;
pub mod sturm_triggs;

// Subspace separation.
pub mod gpca;
pub mod interaction;
pub mod lsa;

// The methods: the perspective alternation (its four variants, `siminit-lsa` and the affine
// baselines), `pairwise` and `fused-lsa` (the default, with the pieces it fuses).
mod alternation;
mod fused;
mod merge_split;
mod neighbour_fill;
pub mod pairwise;
mod preference;
mod sampled;

// After a segmentation: n (with the epipolar energy that judges the candidates), and the outlier
// trajectories.
pub mod epipolar;
mod motions;
pub mod outliers;

use crate::labels;
use alternation::run;
use input::complete_for;
use normalized::Normalized;
use solution::{factorised, rejected};

pub use crate::solve_error::SolveError;
pub use details::MotionDetail;
pub use input::{MultiFrameInput, TrackInput, MAX_POINTS, MIN_POINTS_PER_MOTION};
pub use motions::{Criterion, MotionEvidence, MotionScore, Split};
pub use options::{Method, MultiFrameOptions, DEFAULT_MAX_ITERATIONS};
pub use sampled::{tracks_clustered, SAMPLED_ABOVE, SAMPLE_TRACKS};
pub use solution::{MultiFrameSolution, Segmentation};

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
/// (`frames[f][p]`, frame by frame) that counts the incomplete tracks. Short tracks (seen in fewer
/// than [`input::MIN_OBSERVED_FRAMES`] frames) are left out of the solve and labelled -1.
pub fn solve_tracks(
    input: &TrackInput,
    options: &MultiFrameOptions,
) -> Result<MultiFrameSolution, SolveError> {
    leaving_out_short_tracks(
        input,
        |kept| solve_observed(kept, options),
        MultiFrameSolution::with_short_tracks,
    )
}

/// Segment trajectories that may have missing entries (see [`solve_tracks`]; what the benchmark times).
pub fn segment_tracks(
    input: &TrackInput,
    options: &MultiFrameOptions,
) -> Result<Segmentation, SolveError> {
    leaving_out_short_tracks(
        input,
        |kept| segment_observed(kept, options),
        Segmentation::with_short_tracks,
    )
}

/// The checks of `input`, then `solve` of its tracks that are not short, its answer `spread` back
/// over all tracks (the short ones labelled -1); 422 at `frames` when every track is short.
fn leaving_out_short_tracks<T>(
    input: &TrackInput,
    solve: impl FnOnce(&TrackInput) -> Result<T, SolveError>,
    spread: impl FnOnce(T, &[bool]) -> T,
) -> Result<T, SolveError> {
    input.check()?;
    let short = input.short_tracks();
    if !short.contains(&true) {
        return solve(input);
    }
    if !short.contains(&false) {
        return Err(SolveError::InvalidInput {
            message: format!(
                "no trajectory is seen in {} frames or more: there is nothing to segment",
                input::MIN_OBSERVED_FRAMES
            ),
            path: Some("frames".into()),
        });
    }
    solve(&input.without(&short))
        .map(|s| spread(s, &short))
        .map_err(|e| numbered_as(e, input, &short))
}

/// An error of the solve of `input` without its `short` tracks, with the paths of `input`: the missing
/// entry of [`SolveError::IncompleteTracks`] is the only one that names a track.
fn numbered_as(e: SolveError, input: &TrackInput, short: &[bool]) -> SolveError {
    match e {
        SolveError::IncompleteTracks { .. } => input::incomplete_error(input, short),
        e => e,
    }
}

/// [`solve_tracks`] of checked tracks that are all seen in enough frames.
fn solve_observed(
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
        let (segmentation, factorizations, data) = fused::segment(input, options)?;
        return Ok(factorised(segmentation, &factorizations, &data, options));
    }
    solve(&complete_for(input)?, options)
}

/// [`segment_tracks`] of checked tracks that are all seen in enough frames.
fn segment_observed(
    input: &TrackInput,
    options: &MultiFrameOptions,
) -> Result<Segmentation, SolveError> {
    if options.method == Method::Pairwise {
        return segment_pairwise(input, options);
    }
    if options.method == Method::FusedLsa {
        return Ok(fused::segment(input, options)?.0);
    }
    segment(&complete_for(input)?, options)
}

/// The `pairwise` segmentation of checked tracks (n given, else a 422 at `motions`).
fn segment_pairwise(
    input: &TrackInput,
    options: &MultiFrameOptions,
) -> Result<Segmentation, SolveError> {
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
    Ok(Segmentation::new(labels, n, 0, true, evidence))
}
