//! Evaluation on motion-segmentation data sets (DESIGN.md §5): loading the JSON sequences, the
//! misclassification metric under the best one-to-one label matching, and the benchmark table.

use crate::stats::{mean, median};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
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

/// The sequence seen through a seeded simulated tracker: each track is seen on one run of frames, of
/// length round(F (1 - u)) with u uniform in [0, 2 `missing`] (at least 2 frames), at a uniform start;
/// about `missing` of the entries go for `missing` <= 0.5. Missing entries become NaN and not visible.
pub fn tracked(seq: &Sequence, missing: f64, seed: u64) -> Sequence {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let (frames, points) = (seq.frames.len(), seq.labels.len());
    let mut visible: Vec<Vec<bool>> = (0..frames)
        .map(|f| (0..points).map(|p| seq.is_visible(f, p)).collect())
        .collect();
    if frames >= 2 {
        for p in 0..points {
            let u: f64 = rng.gen::<f64>() * 2.0 * missing.clamp(0.0, 1.0);
            let len = ((frames as f64 * (1.0 - u)).round() as usize).clamp(2, frames);
            let start = rng.gen_range(0..=frames - len);
            for (f, row) in visible.iter_mut().enumerate() {
                if f < start || f >= start + len {
                    row[p] = false;
                }
            }
        }
    }
    let nan = nalgebra::Vector2::new(f64::NAN, f64::NAN);
    let frames_out = seq
        .frames
        .iter()
        .zip(&visible)
        .map(|(frame, seen)| {
            frame
                .iter()
                .zip(seen)
                .map(|(&x, &s)| if s { x } else { nan })
                .collect()
        })
        .collect();
    Sequence {
        frames: frames_out,
        visible: Some(visible),
        ..seq.clone()
    }
}

/// The fraction of entries missing over all the sequences' frames.
pub fn missing_fraction(sequences: &[Sequence]) -> f64 {
    let (gone, all) = sequences.iter().fold((0, 0), |(g, a), s| {
        let v = s
            .visible
            .as_ref()
            .map_or(0, |v| v.iter().flatten().filter(|&&b| !b).count());
        (g + v, a + s.frames.len() * s.labels.len())
    });
    gone as f64 / all.max(1) as f64
}

/// The two-view pair of a sequence: its first and last frames, cut to the tracks seen in both (all of
/// them for complete tracks), with `motions` the number of motions left among those tracks.
pub fn first_last_pair(seq: &Sequence) -> Sequence {
    let (Some(first), Some(last)) = (seq.frames.first(), seq.frames.last()) else {
        return seq.clone();
    };
    let seen = |p: &Vector2<f64>| p.iter().all(|v| v.is_finite());
    let keep: Vec<usize> = (0..seq.labels.len())
        .filter(|&j| seen(&first[j]) && seen(&last[j]))
        .collect();
    let labels: Vec<usize> = keep.iter().map(|&j| seq.labels[j]).collect();
    let mut distinct: Vec<usize> = labels.iter().copied().filter(|&l| l != OUTLIER).collect();
    distinct.sort_unstable();
    distinct.dedup();
    Sequence {
        name: seq.name.clone(),
        category: seq.category.clone(),
        motions: distinct.len(),
        frames: vec![
            keep.iter().map(|&j| first[j]).collect(),
            keep.iter().map(|&j| last[j]).collect(),
        ],
        visible: None,
        labels,
    }
}

/// The sequence with wrong matches between its first and last frames: `fraction` of the points
/// (chosen with a seeded RNG) have their last-frame positions re-paired among themselves (a cyclic
/// shift over a random order, so none keeps its own), and become [`OUTLIER`]s. The first and last
/// frames only (a two-view pair); `motions` keeps the true number of motions.
pub fn repaired(seq: &Sequence, fraction: f64, seed: u64) -> Sequence {
    use rand::{seq::SliceRandom, SeedableRng};
    let points = seq.labels.len();
    let chosen_count = ((points as f64 * fraction.clamp(0.0, 1.0)).round() as usize).min(points);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut order: Vec<usize> = (0..points).collect();
    order.shuffle(&mut rng);
    let chosen = &order[..chosen_count];
    let (Some(first), Some(last)) = (seq.frames.first(), seq.frames.last()) else {
        return seq.clone();
    };
    let mut moved = last.clone();
    let mut labels = seq.labels.clone();
    if chosen.len() >= 2 {
        for (k, &j) in chosen.iter().enumerate() {
            moved[j] = last[chosen[(k + 1) % chosen.len()]];
            labels[j] = OUTLIER;
        }
    }
    let visible = seq.visible.as_ref().and_then(|v| {
        let pair = vec![v[0].clone(), v[v.len() - 1].clone()];
        (!pair.iter().flatten().all(|&b| b)).then_some(pair)
    });
    Sequence {
        frames: vec![first.clone(), moved],
        visible,
        labels,
        ..seq.clone()
    }
}

/// The sequence with wrong trajectories, as a tracker that jumps to another feature makes them:
/// `fraction` of the tracks (seeded choice) follow their own point up to a uniform frame s in
/// 0..F-2, then the motion of another random track q (any motion), continuing from where they were:
/// x_p(f) = x_q(f) - x_q(s) + x_p(s) for f > s. They become [`OUTLIER`]s. The visibility mask is
/// kept; a track whose frames after s are not all seen in q, or that is not seen with q at s, is
/// left as it is.
pub fn switched(seq: &Sequence, fraction: f64, seed: u64) -> Sequence {
    use rand::{seq::SliceRandom, Rng, SeedableRng};
    let (frames, points) = (seq.frames.len(), seq.labels.len());
    let count = ((points as f64 * fraction.clamp(0.0, 1.0)).round() as usize).min(points);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut order: Vec<usize> = (0..points).collect();
    order.shuffle(&mut rng);
    let mut out = seq.clone();
    if frames < 2 || points < 2 {
        return out;
    }
    for &p in &order[..count] {
        let s = rng.gen_range(0..frames - 1);
        let mut q = rng.gen_range(0..points - 1);
        if q >= p {
            q += 1;
        }
        let followable = seq.is_visible(s, p)
            && seq.is_visible(s, q)
            && (s + 1..frames).all(|f| seq.is_visible(f, q) || !seq.is_visible(f, p));
        if !followable {
            continue;
        }
        for f in s + 1..frames {
            if seq.is_visible(f, p) {
                out.frames[f][p] = seq.frames[f][q] - seq.frames[s][q] + seq.frames[s][p];
            }
        }
        out.labels[p] = OUTLIER;
    }
    out
}

/// Fraction of points mislabelled under the best one-to-one matching of predicted labels to true
/// labels (maximum matched count, by dynamic programming over subsets of true labels). Outliers are a
/// class of their own: a point whose true label is [`OUTLIER`] is right only when predicted -1, and a
/// predicted -1 is right only on a true outlier. 0 for no points.
pub fn misclassification(predicted: &[i64], truth: &[usize]) -> f64 {
    let n = predicted.len().min(truth.len());
    if n == 0 {
        return 0.0;
    }
    let mut pred_ids: Vec<i64> = predicted.iter().copied().filter(|&l| l >= 0).collect();
    pred_ids.sort_unstable();
    pred_ids.dedup();
    let mut true_ids: Vec<usize> = truth.iter().copied().filter(|&l| l != OUTLIER).collect();
    true_ids.sort_unstable();
    true_ids.dedup();
    let t = true_ids.len().min(20);
    let mut counts = vec![vec![0usize; t]; pred_ids.len()];
    for (p, l) in predicted.iter().zip(truth) {
        if let (Ok(i), Ok(j)) = (pred_ids.binary_search(p), true_ids.binary_search(l)) {
            if j < t {
                counts[i][j] += 1;
            }
        }
    }
    let outliers_found = predicted
        .iter()
        .zip(truth)
        .filter(|(&p, &l)| p < 0 && l == OUTLIER)
        .count();
    let correct = best_matching(&counts, t) + outliers_found;
    (n - correct) as f64 / n as f64
}

/// max over one-to-one matchings of sum counts[i][match(i)]; DP over bitmasks of used columns.
fn best_matching(counts: &[Vec<usize>], t: usize) -> usize {
    let mut best = vec![0usize; 1 << t];
    for row in counts {
        let mut next = best.clone();
        for mask in 0..(1usize << t) {
            for (j, &c) in row.iter().enumerate() {
                if mask & (1 << j) == 0 {
                    let m = mask | (1 << j);
                    next[m] = next[m].max(best[mask] + c);
                }
            }
        }
        best = next;
    }
    best.into_iter().max().unwrap_or(0)
}

/// Number of distinct motions among labels (-1, an outlier, is not a motion): the n a solver found.
pub fn distinct_motions(labels: &[i64]) -> usize {
    let mut l: Vec<i64> = labels.iter().copied().filter(|&v| v >= 0).collect();
    l.sort_unstable();
    l.dedup();
    l.len()
}

/// Ground truth as [`misclassification`] reads it: the contract's signed labels with -1 as
/// [`OUTLIER`].
pub fn truth_classes(truth: &[i64]) -> Vec<usize> {
    truth
        .iter()
        .map(|&l| if l < 0 { OUTLIER } else { l as usize })
        .collect()
}

/// How well outliers were found, summed over solves.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct OutlierCounts {
    /// Points the solver flagged.
    pub flagged: usize,
    /// Flagged points that are true outliers.
    pub flagged_right: usize,
    /// True outliers.
    pub outliers: usize,
}

impl OutlierCounts {
    /// Add one solve: the solver's flags and the true ones.
    pub fn add(&mut self, flagged: &[bool], truth: &[bool]) {
        self.flagged += flagged.iter().filter(|o| **o).count();
        self.flagged_right += flagged
            .iter()
            .zip(truth)
            .filter(|(a, b)| **a && **b)
            .count();
        self.outliers += truth.iter().filter(|o| **o).count();
    }

    /// Count true outliers only (for a solve that failed: nothing flagged).
    pub fn add_missed(&mut self, truth: &[bool]) {
        self.outliers += truth.iter().filter(|o| **o).count();
    }

    /// Fraction of the flagged points that are outliers (None when none was flagged).
    pub fn precision(&self) -> Option<f64> {
        ratio(self.flagged_right, self.flagged)
    }

    /// Fraction of the outliers that were flagged (None when there were none).
    pub fn recall(&self) -> Option<f64> {
        ratio(self.flagged_right, self.outliers)
    }
}

fn ratio(a: usize, b: usize) -> Option<f64> {
    (b > 0).then(|| a as f64 / b as f64)
}

/// The F error (px, [`crate::synth::Scene::f_error_px`]) of the true motion `motion` under the best
/// of the estimated `fundamentals` (infinite when there are none).
pub fn best_f_error_px(
    scene: &crate::synth::Scene,
    motion: usize,
    fundamentals: &[nalgebra::Matrix3<f64>],
) -> f64 {
    fundamentals
        .iter()
        .map(|f| scene.f_error_px(motion, f))
        .fold(f64::INFINITY, f64::min)
}

/// The outcome of one method on one sequence.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SequenceResult {
    /// Sequence name.
    pub name: String,
    /// Sequence category.
    pub category: String,
    /// True number of motions.
    pub motions: usize,
    /// Misclassification, a fraction in [0, 1].
    pub error: f64,
    /// Wall time of the solve, seconds.
    pub seconds: f64,
    /// Number of motions the solver found (None when it failed).
    #[serde(default)]
    pub found_motions: Option<usize>,
}

/// How often the number of motions was found right, and the counts of (true, found) pairs.
pub fn format_motion_counts(results: &[SequenceResult]) -> String {
    let right = results
        .iter()
        .filter(|r| r.found_motions == Some(r.motions))
        .count();
    let mut pairs: Vec<(usize, Option<usize>)> = results
        .iter()
        .map(|r| (r.motions, r.found_motions))
        .collect();
    pairs.sort_unstable();
    let mut out = format!(
        "number of motions estimated correctly on {right} of {} sequences\n",
        results.len()
    );
    let mut k = 0;
    while k < pairs.len() {
        let same = pairs[k..].iter().take_while(|p| **p == pairs[k]).count();
        let found = pairs[k].1.map_or("failed".to_string(), |f| f.to_string());
        out += &format!("  true {} found {found}: {same}\n", pairs[k].0);
        k += same;
    }
    out
}

/// The benchmark table: mean and median misclassification (%) for 2 motions, 3 motions and all, per
/// category and overall, with the number of sequences, and the total and mean time per sequence.
pub fn format_table(results: &[SequenceResult]) -> String {
    let mut categories: Vec<&str> = results.iter().map(|r| r.category.as_str()).collect();
    categories.sort_unstable();
    categories.dedup();
    let mut out = String::from(
        "| subset | motions | sequences | mean % | median % |\n|---|---|---|---|---|\n",
    );
    for cat in categories
        .iter()
        .copied()
        .map(Some)
        .chain(std::iter::once(None))
    {
        for motions in [Some(2), Some(3), None] {
            let errors: Vec<f64> = results
                .iter()
                .filter(|r| {
                    cat.is_none_or(|c| r.category == c) && motions.is_none_or(|m| r.motions == m)
                })
                .map(|r| r.error * 100.0)
                .collect();
            if errors.is_empty() {
                continue;
            }
            let m = motions.map_or("all".to_string(), |m| m.to_string());
            out += &format!(
                "| {} | {m} | {} | {:.2} | {:.2} |\n",
                cat.unwrap_or("all"),
                errors.len(),
                mean(&errors),
                median(&errors)
            );
        }
    }
    let total: f64 = results.iter().map(|r| r.seconds).sum();
    let per = if results.is_empty() {
        0.0
    } else {
        total / results.len() as f64
    };
    out += &format!(
        "\ntime: {total:.2} s in all, {:.1} ms per sequence\n",
        per * 1e3
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sequence(frames: usize, points: usize) -> Sequence {
        Sequence {
            name: "s".into(),
            category: String::new(),
            motions: 1,
            frames: (0..frames)
                .map(|f| {
                    (0..points)
                        .map(|p| nalgebra::Vector2::new(p as f64, f as f64))
                        .collect()
                })
                .collect(),
            visible: None,
            labels: vec![0; points],
        }
    }

    #[test]
    fn the_simulated_tracker_removes_about_the_asked_fraction_in_runs() {
        let seq = sequence(20, 500);
        for missing in [0.1, 0.3, 0.5] {
            let t = tracked(&seq, missing, 7);
            assert_eq!(t.visible, tracked(&seq, missing, 7).visible, "seeded");
            let visible = t.visible.clone().expect("a mask");
            let gone = visible.iter().flatten().filter(|&&v| !v).count() as f64 / 10_000.0;
            assert!((gone - missing).abs() < 0.05, "{missing}: {gone}");
            for p in 0..500 {
                let seen: Vec<usize> = (0..20).filter(|&f| visible[f][p]).collect();
                assert!(seen.len() >= 2, "track {p}");
                assert_eq!(seen.last().unwrap() - seen[0] + 1, seen.len(), "one run");
                assert!(seen.iter().all(|&f| t.frames[f][p] == seq.frames[f][p]));
                assert!((0..20)
                    .filter(|f| !seen.contains(f))
                    .all(|f| t.frames[f][p].x.is_nan()));
            }
        }
    }

    #[test]
    fn switched_tracks_jump_to_another_motion_continuously() {
        let mut seq = sequence(10, 200);
        for (f, frame) in seq.frames.iter_mut().enumerate() {
            for (p, x) in frame.iter_mut().enumerate() {
                x.y = (f * p) as f64;
            }
        }
        let t = switched(&seq, 0.25, 3);
        assert_eq!(t.frames, switched(&seq, 0.25, 3).frames, "seeded");
        let wrong: Vec<usize> = (0..200).filter(|&p| t.labels[p] == OUTLIER).collect();
        assert_eq!(wrong.len(), 50);
        for p in 0..200 {
            let changed: Vec<usize> = (0..10)
                .filter(|&f| t.frames[f][p] != seq.frames[f][p])
                .collect();
            if wrong.contains(&p) {
                // Its own point up to some frame s, then another track's (other) speed.
                let first = *changed.first().expect("the track changes");
                assert!(
                    first >= 1 && changed == (first..10).collect::<Vec<_>>(),
                    "{p}"
                );
            } else {
                assert!(changed.is_empty(), "{p}");
            }
        }
    }

    #[test]
    fn misclassification_uses_the_best_matching() {
        assert_eq!(misclassification(&[1, 1, 0, 0], &[0, 0, 1, 1]), 0.0);
        assert_eq!(misclassification(&[0, 0, 0, 1], &[0, 0, 1, 1]), 0.25);
        assert_eq!(misclassification(&[-1, 0, 1, 1], &[0, 0, 1, 1]), 0.25);
        // one predicted cluster cannot cover two true motions
        assert_eq!(
            misclassification(&[0, 0, 0, 0, 0, 0], &[0, 0, 1, 1, 2, 2]),
            4.0 / 6.0
        );
        assert_eq!(misclassification(&[2, 0, 1], &[0, 1, 2]), 0.0);
        assert_eq!(misclassification(&[0, 0], &[OUTLIER, 0]), 0.5);
        assert_eq!(misclassification(&[-1, 0], &[OUTLIER, 0]), 0.0);
        assert_eq!(misclassification(&[-1, 0], &[1, 0]), 0.5);
    }

    #[test]
    fn table_reports_means_and_medians() {
        let r = |name: &str, cat: &str, motions, error| SequenceResult {
            name: name.into(),
            category: cat.into(),
            motions,
            error,
            seconds: 0.5,
            found_motions: Some(motions),
        };
        let t = format_table(&[
            r("a", "x", 2, 0.1),
            r("b", "x", 2, 0.3),
            r("c", "y", 3, 0.0),
        ]);
        assert!(t.contains("| x | 2 | 2 | 20.00 | 20.00 |"), "{t}");
        assert!(t.contains("| all | all | 3 | 13.33 | 10.00 |"), "{t}");
        assert!(t.contains("1.50 s in all, 500.0 ms per sequence"), "{t}");
    }
}
