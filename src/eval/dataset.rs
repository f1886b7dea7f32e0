//! Evaluation data: the motion-segmentation data sets as JSON sequences (DESIGN.md §5), loaded with
//! their truth labels, visibility and image size.

use nalgebra::Vector2;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Ground-truth label of a point the data set marks as an outlier (Hopkins label 0).
pub const OUTLIER: usize = usize::MAX;

/// One multi-frame sequence with ground truth.
#[derive(Debug, Clone, PartialEq)]
pub struct Sequence {
    /// File stem, e.g. `1R2RC`.
    pub name: String,
    /// Category from the data set's index (e.g. checkerboard, traffic, articulated).
    pub category: String,
    /// Number of motions (distinct non-outlier labels).
    pub motions: usize,
    /// Pixel coordinates, frames x points; NaN where the entry is missing (see `visible`).
    pub frames: Vec<Vec<Vector2<f64>>>,
    /// `visible[f][p]`: whether point p is seen in frame f; None when every entry is (complete tracks).
    pub visible: Option<Vec<Vec<bool>>>,
    /// Ground-truth motion of each point, 0..motions-1 (data-set labels 1..n minus 1), or [`OUTLIER`].
    pub labels: Vec<usize>,
}

/// Why a data folder could not be read.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// A file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file is not the expected JSON.
    #[error("cannot parse {path}: {source}")]
    Json {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: serde_json::Error,
    },
    /// A sequence is inconsistent (ragged frames, a `visible` mask that disagrees with the null entries,
    /// labels of the wrong length).
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

#[derive(Deserialize)]
struct IndexFile {
    sequences: Vec<IndexEntry>,
}

#[derive(Deserialize)]
struct IndexEntry {
    name: String,
    #[serde(default)]
    category: String,
}

/// A sequence: `frames` (multi-frame), or `x1`, `x2` (a two-view pair, read as two frames).
#[derive(Deserialize)]
struct SequenceFile {
    #[serde(default)]
    frames: Vec<Vec<Option<[f64; 2]>>>,
    #[serde(default)]
    x1: Option<Vec<Option<[f64; 2]>>>,
    #[serde(default)]
    x2: Option<Vec<Option<[f64; 2]>>>,
    labels: Vec<i64>,
    #[serde(default)]
    visible: Option<Vec<Vec<bool>>>,
}

fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, LoadError> {
    let bytes = std::fs::read(path).map_err(|source| LoadError::Io {
        path: path.into(),
        source,
    })?;
    serde_json::from_slice(&bytes).map_err(|source| LoadError::Json {
        path: path.into(),
        source,
    })
}

/// Every sequence listed in `dir/index.json` (`sequences`, in index order), with its category.
pub fn load_dir(dir: &Path) -> Result<Vec<Sequence>, LoadError> {
    let index: IndexFile = read_json(&dir.join("index.json"))?;
    index
        .sequences
        .into_iter()
        .map(|e| load_sequence(&dir.join(format!("{}.json", e.name)), &e.name, &e.category))
        .collect()
}

/// One `NAME.json` sequence file (multi-frame `frames`, or a two-view `x1`, `x2` pair as two
/// frames); labels > 0 become 0-based, label 0 becomes [`OUTLIER`]. An entry is missing where it is
/// null or where the optional `visible` mask (frames x points) says false; a null entry the mask calls
/// visible is an error. Missing entries are NaN in [`Sequence::frames`] and false in
/// [`Sequence::visible`] (None when nothing is missing).
pub fn load_sequence(path: &Path, name: &str, category: &str) -> Result<Sequence, LoadError> {
    let mut file: SequenceFile = read_json(path)?;
    if let (true, Some(x1), Some(x2)) = (file.frames.is_empty(), file.x1.take(), file.x2.take()) {
        file.frames = vec![x1, x2];
    }
    let invalid = |message: String| LoadError::Invalid {
        path: path.into(),
        message,
    };
    let points = file.labels.len();
    if let Some(mask) = &file.visible {
        if mask.len() != file.frames.len() {
            return Err(invalid(format!(
                "visible has {} frames, frames {}",
                mask.len(),
                file.frames.len()
            )));
        }
    }
    let mut frames = Vec::with_capacity(file.frames.len());
    let mut visible = Vec::with_capacity(file.frames.len());
    for (f, frame) in file.frames.iter().enumerate() {
        if frame.len() != points {
            return Err(invalid(format!(
                "frame {f} has {} points, labels {points}",
                frame.len()
            )));
        }
        let mask = file.visible.as_ref().map(|m| &m[f]);
        if let Some(mask) = mask.filter(|m| m.len() != points) {
            return Err(invalid(format!(
                "visible[{f}] has {} points, labels {points}",
                mask.len()
            )));
        }
        let mut pts = Vec::with_capacity(points);
        let mut seen = Vec::with_capacity(points);
        for (p, entry) in frame.iter().enumerate() {
            let marked = mask.is_none_or(|m| m[p]);
            match (entry, marked) {
                (Some([x, y]), true) => {
                    pts.push(Vector2::new(*x, *y));
                    seen.push(true);
                }
                (None, true) if mask.is_some() => {
                    return Err(invalid(format!(
                        "frames[{f}][{p}] is null but visible[{f}][{p}] is true"
                    )));
                }
                _ => {
                    pts.push(Vector2::new(f64::NAN, f64::NAN));
                    seen.push(false);
                }
            }
        }
        frames.push(pts);
        visible.push(seen);
    }
    let complete = visible.iter().flatten().all(|&v| v);
    let labels: Vec<usize> = file
        .labels
        .iter()
        .map(|&l| if l > 0 { (l - 1) as usize } else { OUTLIER })
        .collect();
    let mut distinct: Vec<usize> = labels.iter().copied().filter(|&l| l != OUTLIER).collect();
    distinct.sort_unstable();
    distinct.dedup();
    Ok(Sequence {
        name: name.into(),
        category: category.into(),
        motions: distinct.len(),
        frames,
        visible: (!complete).then_some(visible),
        labels,
    })
}

impl Sequence {
    /// The trajectories as solver input, with the missing entries as None.
    pub fn tracks(&self) -> crate::multi_frame::TrackInput {
        crate::multi_frame::TrackInput {
            frames: self
                .frames
                .iter()
                .enumerate()
                .map(|(f, frame)| {
                    frame
                        .iter()
                        .enumerate()
                        .map(|(p, &x)| self.is_visible(f, p).then_some(x))
                        .collect()
                })
                .collect(),
        }
    }

    /// Whether point p is seen in frame f (true for complete sequences).
    pub fn is_visible(&self, f: usize, p: usize) -> bool {
        self.visible.as_ref().is_none_or(|v| v[f][p])
    }
}
