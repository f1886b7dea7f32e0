//! Multi-frame input: trajectories with every entry (`MultiFrameInput`) or with missing entries
//! (`TrackInput`), and the shape and value rules every request passes (the one place they are written).

use crate::solve_error::SolveError;
use nalgebra::Vector2;

/// Most trajectories per solve: the segmenters build one dense P x P affinity (5000 points: 200 MB).
pub const MAX_POINTS: usize = 5000;

/// Points every motion needs at least.
pub const MIN_POINTS_PER_MOTION: usize = 5;

/// Frames a track must be seen in to be solved: a track seen in fewer is short (no motion can be read
/// off one observation), left out of the solve and labelled -1.
pub const MIN_OBSERVED_FRAMES: usize = 2;

/// Trajectories: `frames[f][p]` is point p in frame f, pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiFrameInput {
    /// F frames of P points each.
    pub frames: Vec<Vec<Vector2<f64>>>,
}

/// Trajectories that may have missing entries: `frames[f][p]` is point p in frame f (pixels), or `None`
/// where track p is not seen in frame f. A track seen in fewer than [`MIN_OBSERVED_FRAMES`] frames is
/// short: it is left out of the solve and labelled -1.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackInput {
    /// F frames of P entries each.
    pub frames: Vec<Vec<Option<Vector2<f64>>>>,
}

impl TrackInput {
    /// Which tracks are short: seen in fewer than [`MIN_OBSERVED_FRAMES`] frames (tracks: the length of
    /// frame 0).
    pub fn short_tracks(&self) -> Vec<bool> {
        let points = self.frames.first().map_or(0, Vec::len);
        (0..points)
            .map(|p| {
                let seen = self
                    .frames
                    .iter()
                    .filter(|frame| frame.get(p).is_some_and(Option::is_some))
                    .count();
                seen < MIN_OBSERVED_FRAMES
            })
            .collect()
    }

    /// The tracks that are not `dropped`, in their order.
    pub fn without(&self, dropped: &[bool]) -> Self {
        Self {
            frames: self
                .frames
                .iter()
                .map(|frame| {
                    frame
                        .iter()
                        .zip(dropped)
                        .filter(|(_, &d)| !d)
                        .map(|(x, _)| *x)
                        .collect()
                })
                .collect(),
        }
    }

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

/// The complete input of a method that needs it, for tracks that passed [`TrackInput::check`].
pub(crate) fn complete_for(input: &TrackInput) -> Result<MultiFrameInput, SolveError> {
    input.complete().ok_or_else(|| incomplete_error(input, &[]))
}

/// [`SolveError::IncompleteTracks`] of `input` without the `dropped` tracks (none when empty), at the
/// first missing entry of a kept track (`frames[f][p]`, frame by frame, p in `input`'s numbering).
pub(crate) fn incomplete_error(input: &TrackInput, dropped: &[bool]) -> SolveError {
    let kept = |p: usize| !dropped.get(p).copied().unwrap_or(false);
    let points = input.frames.first().map_or(0, Vec::len);
    let incomplete = (0..points)
        .filter(|&p| kept(p) && input.frames.iter().any(|frame| frame[p].is_none()))
        .count();
    let first = input.frames.iter().enumerate().find_map(|(f, frame)| {
        (0..frame.len())
            .find(|&p| kept(p) && frame[p].is_none())
            .map(|p| format!("frames[{f}][{p}]"))
    });
    SolveError::IncompleteTracks {
        incomplete,
        points: (0..points).filter(|&p| kept(p)).count(),
        path: first.unwrap_or_else(|| "frames".into()),
    }
}

/// The shape and value rules of trajectories (the one place they are written): at least 2 frames of
/// equally many entries (at most [`MAX_POINTS`]), finite where present. `entry` reads an entry as a
/// point (None: missing).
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
            }
        }
    }
    Ok(())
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
