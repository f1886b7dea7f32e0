//! Why a solve failed: the one error type of both solvers (the api turns it into the JSON error).

use crate::deadline::DeadlineExceeded;

/// Why a solve failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The input is malformed (lengths differ, non-finite, ragged frames, motions out of range).
    #[error("{message}")]
    InvalidInput {
        /// What is wrong.
        message: String,
        /// Where, e.g. `x1[3][0]` or `frames[3][17][0]`.
        path: Option<String>,
    },
    /// Fewer points than the number of motions needs.
    #[error("{motions} motion(s) need at least {needed} points, got {got}")]
    TooFewPoints {
        /// Motions requested, or the fewest (or most) that could be tried.
        motions: usize,
        /// Points needed.
        needed: usize,
        /// Points given.
        got: usize,
        /// The input field holding the points (`x1`, `frames`).
        path: &'static str,
    },
    /// The method needs complete trajectories and some have missing entries.
    #[error(
        "this method needs complete trajectories, but {incomplete} of the {points} trajectories have \
         missing (null) entries (the methods fused-lsa and pairwise take them)"
    )]
    IncompleteTracks {
        /// Trajectories with a missing entry.
        incomplete: usize,
        /// All trajectories.
        points: usize,
        /// The first missing entry, frame by frame (`frames[f][p]`).
        path: String,
    },
    /// The points cannot determine the motions (identical, collinear, rank deficient).
    #[error("{0}")]
    Degenerate(String),
    /// The deadline passed.
    #[error(transparent)]
    DeadlineExceeded(#[from] DeadlineExceeded),
}

impl SolveError {
    /// `invalid_input` at `path`: the value is not in `min..=max` (the one wording of a range rule).
    pub fn out_of_range(path: &str, min: usize, max: usize, got: usize) -> Self {
        SolveError::InvalidInput {
            message: format!("{path} must be between {min} and {max}, got {got}"),
            path: Some(path.into()),
        }
    }

    /// `invalid_input` at `path` unless `value` is in `min..=max`.
    pub fn check_range(path: &str, value: usize, min: usize, max: usize) -> Result<(), Self> {
        if (min..=max).contains(&value) {
            Ok(())
        } else {
            Err(Self::out_of_range(path, min, max, value))
        }
    }

    /// `invalid_input` at `path`, a coordinate that is not a finite number.
    pub fn not_finite(path: String) -> Self {
        SolveError::InvalidInput {
            message: format!("{path} is not a finite number"),
            path: Some(path),
        }
    }
}
