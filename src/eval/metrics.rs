//! Evaluation metrics: misclassification under the best one-to-one label matching, outlier precision
//! and recall, the F error of a motion, and the benchmark tables.

use crate::eval::dataset::OUTLIER;
use crate::stats::{mean, median};
use crate::two_view::solution::MIN_MOTION_POINTS;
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
    /// With n given: how many of the n motions have fewer than [`MIN_MOTION_POINTS`] points labelled
    /// with them ([`weak_motions_of`](crate::two_view::solution::weak_motions_of); None when n was
    /// estimated or the solve failed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weak_motions: Option<usize>,
    /// The same count for the true labels: bodies with fewer than 8 correct points, which no answer
    /// can find (None when `weak_motions` is).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weak_truth: Option<usize>,
    /// Misclassification with the true number of motions given, when the row's solve estimated it
    /// (`eval --estimate-motions`): what the estimate costs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_given: Option<f64>,
}

/// With n given: how many answers have a weak motion ([`SequenceResult::weak_motions`]); None when
/// no row says.
pub fn format_weak_motions(results: &[SequenceResult]) -> Option<String> {
    let rated: Vec<&SequenceResult> = results
        .iter()
        .filter(|r| r.weak_motions.is_some())
        .collect();
    if rated.is_empty() {
        return None;
    }
    let with = |f: fn(&SequenceResult) -> Option<usize>| {
        rated.iter().filter(|r| f(r).unwrap_or(0) > 0).count()
    };
    Some(format!(
        "answers with a motion of fewer than {MIN_MOTION_POINTS} points: {} of {} (true labels with such a motion: {})\n",
        with(|r| r.weak_motions),
        rated.len(),
        with(|r| r.weak_truth),
    ))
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

/// What estimating n costs, per true n and in all: the sequences, how many estimates are right, too
/// few and too many, the mean error (%) with n estimated and with n given, and the mean error of the
/// wrong estimates (a failed solve counts as too few, error 1).
pub fn format_estimate_cost(results: &[SequenceResult]) -> String {
    let mut ns: Vec<usize> = results.iter().map(|r| r.motions).collect();
    ns.sort_unstable();
    ns.dedup();
    let mut out = String::from(
        "| true n | sequences | n right | too few | too many | mean % n estimated | mean % n given | mean % when wrong |\n|---|---|---|---|---|---|---|---|\n",
    );
    let percent = |v: Vec<f64>| {
        if v.is_empty() {
            "-".to_string()
        } else {
            format!("{:.2}", 100.0 * mean(&v))
        }
    };
    for n in ns.iter().copied().map(Some).chain(std::iter::once(None)) {
        let rows: Vec<&SequenceResult> = results
            .iter()
            .filter(|r| n.is_none_or(|n| r.motions == n))
            .collect();
        let found = |r: &SequenceResult| r.found_motions.unwrap_or(0);
        let count =
            |keep: &dyn Fn(&SequenceResult) -> bool| rows.iter().filter(|r| keep(r)).count();
        let right = count(&|r| found(r) == r.motions);
        let few = count(&|r| found(r) < r.motions);
        let many = count(&|r| found(r) > r.motions);
        let estimated = percent(rows.iter().map(|r| r.error).collect());
        let given = percent(rows.iter().filter_map(|r| r.error_given).collect());
        let wrong = percent(
            rows.iter()
                .filter(|r| found(r) != r.motions)
                .map(|r| r.error)
                .collect(),
        );
        out += &format!(
            "| {} | {} | {right} | {few} | {many} | {estimated} | {given} | {wrong} |\n",
            n.map_or("all".to_string(), |n| n.to_string()),
            rows.len()
        );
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
    fn estimate_cost_counts_each_way_of_being_wrong() {
        let r = |motions, found, error, given| SequenceResult {
            name: "s".into(),
            category: "c".into(),
            motions,
            error,
            seconds: 0.1,
            found_motions: found,
            weak_motions: None,
            weak_truth: None,
            error_given: Some(given),
        };
        let t = format_estimate_cost(&[
            r(2, Some(2), 0.0, 0.0),
            r(2, Some(3), 0.1, 0.0),
            r(3, Some(2), 0.3, 0.1),
            r(3, None, 1.0, 0.1),
        ]);
        assert!(
            t.contains("| 2 | 2 | 1 | 0 | 1 | 5.00 | 0.00 | 10.00 |"),
            "{t}"
        );
        assert!(
            t.contains("| 3 | 2 | 0 | 2 | 0 | 65.00 | 10.00 | 65.00 |"),
            "{t}"
        );
        assert!(
            t.contains("| all | 4 | 1 | 2 | 1 | 35.00 | 5.00 | 46.67 |"),
            "{t}"
        );
    }

    #[test]
    fn answers_with_weak_motions_are_counted_beside_the_truth() {
        let r = |weak, truth| SequenceResult {
            name: "s".into(),
            category: "c".into(),
            motions: 2,
            error: 0.0,
            seconds: 0.1,
            found_motions: Some(2),
            weak_motions: weak,
            weak_truth: truth,
            error_given: None,
        };
        assert_eq!(format_weak_motions(&[r(None, None)]), None);
        let t = format_weak_motions(&[r(Some(1), Some(0)), r(Some(0), Some(1)), r(None, None)]);
        assert_eq!(
            t.as_deref(),
            Some("answers with a motion of fewer than 8 points: 1 of 2 (true labels with such a motion: 1)\n")
        );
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
            weak_motions: None,
            weak_truth: None,
            error_given: None,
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
