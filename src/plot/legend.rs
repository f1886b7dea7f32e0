//! The colour key under a figure: one row per motion (and outliers), a swatch and a line of text.

use super::svg::{Anchor, Svg};
use super::OUTLIER_COLOUR;

/// Height of one legend row.
pub const ROW_HEIGHT: f64 = 18.0;

/// One row: the swatch colour and its text.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Swatch colour.
    pub colour: &'static str,
    /// What the row says.
    pub text: String,
}

/// The row counting the outliers (negative labels), if there are any.
pub fn outliers(labels: &[i64]) -> Option<Entry> {
    let count = labels.iter().filter(|&&l| l < 0).count();
    (count > 0).then(|| Entry {
        colour: OUTLIER_COLOUR,
        text: format!("outliers: {count} points"),
    })
}

/// Height of a legend of `rows` rows.
pub fn height(rows: usize) -> f64 {
    rows as f64 * ROW_HEIGHT
}

/// Draw `entries` with the first row's top at (x, y).
pub fn draw(svg: &mut Svg, (x, y): (f64, f64), entries: &[Entry]) {
    svg.open_group(&[("class", "legend")]);
    for (i, entry) in entries.iter().enumerate() {
        let top = y + i as f64 * ROW_HEIGHT;
        svg.rect(x, top + 3.0, 12.0, 12.0, entry.colour, None);
        svg.text(x + 18.0, top + 13.5, 13.0, Anchor::Start, &entry.text);
    }
    svg.close_group();
}
