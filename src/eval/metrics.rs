//! Evaluation metrics: misclassification under the best one-to-one label matching, outlier precision
//! and recall, the F error of a motion, and the benchmark tables.

use crate::eval::dataset::OUTLIER;
use crate::stats::{mean, median};
use serde::{Deserialize, Serialize};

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
