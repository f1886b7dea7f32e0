//! Misclassification histograms of benchmark runs: per method, how many sequences fall in each error
//! range (exactly 0, then ranges that widen with the error, since most errors are small).

use super::svg::{Anchor, Svg};
use super::MOTION_COLOURS;

/// One method's misclassification per sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// The method, as the panel's title names it.
    pub name: String,
    /// Misclassification of each sequence, a fraction in [0, 1].
    pub errors: Vec<f64>,
}

/// Upper edges (%) of the bins after the first (exactly 0): (0, 1], (1, 2], (2, 5], ...
const EDGES: [f64; 9] = [1.0, 2.0, 5.0, 10.0, 20.0, 30.0, 40.0, 50.0, 100.0];
const BIN_LABELS: [&str; 10] = [
    "0", "0-1", "1-2", "2-5", "5-10", "10-20", "20-30", "30-40", "40-50", "50-100",
];

const WIDTH: f64 = 640.0;
const LEFT: f64 = 56.0;
const RIGHT: f64 = 20.0;
const PANEL_HEIGHT: f64 = 230.0;
const BARS_TOP: f64 = 40.0;
const BARS_HEIGHT: f64 = 140.0;

/// Sequences per bin; an error above 100 % or not a number counts in the last bin.
pub fn counts(errors: &[f64]) -> [usize; 10] {
    let mut counts = [0; 10];
    for &e in errors {
        let percent = 100.0 * e;
        let bin = if percent <= 0.0 {
            0
        } else {
            1 + EDGES
                .iter()
                .position(|&hi| percent <= hi)
                .unwrap_or(EDGES.len() - 1)
        };
        counts[bin] += 1;
    }
    counts
}

/// The SVG: `title`, then one histogram panel per series, stacked.
pub fn svg(title: &str, series: &[Series]) -> String {
    let mut svg = Svg::new(WIDTH, 40.0 + PANEL_HEIGHT * series.len() as f64);
    svg.text(20.0, 24.0, 15.0, Anchor::Start, title);
    for (i, s) in series.iter().enumerate() {
        panel(
            &mut svg,
            40.0 + PANEL_HEIGHT * i as f64,
            s,
            MOTION_COLOURS[i % MOTION_COLOURS.len()],
        );
    }
    svg.finish()
}

/// One histogram with its top at `top`.
fn panel(svg: &mut Svg, top: f64, series: &Series, fill: &str) {
    let counts = counts(&series.errors);
    let percents: Vec<f64> = series.errors.iter().map(|e| 100.0 * e).collect();
    let heading = format!(
        "{}: {} sequences, mean {:.2} %, median {:.2} %",
        series.name,
        percents.len(),
        crate::stats::mean(&percents),
        crate::stats::median(&percents)
    );
    svg.text(20.0, top + 18.0, 13.0, Anchor::Start, &heading);
    let highest = counts.iter().copied().max().unwrap_or(0).max(1) as f64;
    let base = top + BARS_TOP + BARS_HEIGHT;
    let slot = (WIDTH - LEFT - RIGHT) / counts.len() as f64;
    svg.open_group(&[("class", "histogram")]);
    for (b, &count) in counts.iter().enumerate() {
        let x = LEFT + slot * b as f64;
        let h = BARS_HEIGHT * count as f64 / highest;
        svg.rect(x + 4.0, base - h, slot - 8.0, h, fill, None);
        if count > 0 {
            svg.text(
                x + slot / 2.0,
                base - h - 4.0,
                11.0,
                Anchor::Middle,
                &count.to_string(),
            );
        }
        svg.text(
            x + slot / 2.0,
            base + 15.0,
            11.0,
            Anchor::Middle,
            BIN_LABELS[b],
        );
    }
    svg.close_group();
    svg.line((LEFT, base), (WIDTH - RIGHT, base), "#444444", 1.0);
    svg.text(
        WIDTH / 2.0,
        base + 32.0,
        11.0,
        Anchor::Middle,
        "misclassification %",
    );
    svg.text(
        LEFT - 6.0,
        top + BARS_TOP + 4.0,
        11.0,
        Anchor::End,
        &format!("{}", highest as usize),
    );
    svg.text(LEFT - 6.0, base, 11.0, Anchor::End, "0");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_fall_in_their_bins() {
        let c = counts(&[0.0, 0.005, 0.01, 0.011, 0.3, 0.5, 0.51, 1.0, f64::NAN]);
        assert_eq!(c, [1, 2, 1, 0, 0, 0, 1, 0, 1, 3]);
        assert_eq!(c.iter().sum::<usize>(), 9);
    }
}
