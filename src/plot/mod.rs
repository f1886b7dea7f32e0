//! Pictures of segmentations as SVG, written by hand (no plotting dependency): [`two_view`] (both images
//! side by side with epipoles and epipolar lines), [`multi_frame`] (trajectories over the first frame)
//! and [`histogram`] (misclassification of benchmark runs). [`svg`] is the writer, [`panel`] maps image
//! coordinates into a figure, [`legend`] draws the colour key. Same input, same bytes.

pub mod histogram;
pub mod legend;
pub mod multi_frame;
pub mod panel;
pub mod svg;
pub mod two_view;

use crate::api::two_view::Rows3;
use crate::geometry::fundamental::{homogeneous, sampson_distance};
use nalgebra::Matrix3;

/// Colours of motions 0..4 (Okabe-Ito, distinguishable with the common colour-vision deficiencies).
pub const MOTION_COLOURS: [&str; 5] = ["#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00"];

/// Figure margin.
const MARGIN: f64 = 20.0;
/// Top of the panels (the title is above).
const TOP: f64 = 34.0;
/// Room for a caption under a panel.
const CAPTION: f64 = 24.0;

/// Colour of outliers (label -1).
pub const OUTLIER_COLOUR: &str = "#9a9a9a";

/// The colour of a label: its motion's, grey for an outlier (any negative label).
pub fn colour(label: i64) -> &'static str {
    match usize::try_from(label) {
        Ok(l) => MOTION_COLOURS[l % MOTION_COLOURS.len()],
        Err(_) => OUTLIER_COLOUR,
    }
}

/// Why a request and a response cannot be drawn together.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct PlotError(pub String);

/// Point radius for `n` points: smaller when there are many, so dense clouds stay readable.
fn point_radius(n: usize) -> f64 {
    match n {
        0..=400 => 3.0,
        401..=3000 => 2.0,
        _ => 1.2,
    }
}

/// Check that every label is -1 or a motion below `motions`; `what` names the response for messages.
fn check_labels(labels: &[i64], motions: usize, what: &str) -> Result<(), PlotError> {
    match labels.iter().position(|&l| l < -1 || l >= motions as i64) {
        Some(i) => Err(PlotError(format!(
            "{what}: label {} of point {i} is neither -1 nor a motion below {motions}",
            labels[i]
        ))),
        None => Ok(()),
    }
}

/// The median Sampson distance (px) under `f` of the correspondences `x1[i] <-> x2[i]` labelled `k`.
fn median_sampson(
    f: &Matrix3<f64>,
    x1: &[[f64; 2]],
    x2: &[[f64; 2]],
    labels: &[i64],
    k: usize,
) -> Option<f64> {
    let residuals: Vec<f64> = (0..labels.len())
        .filter(|&i| labels[i] == k as i64)
        .map(|i| sampson_distance(f, &homogeneous(&x1[i].into()), &homogeneous(&x2[i].into())))
        .collect();
    finite_median(&residuals)
}

/// A 3x3 matrix from its rows.
fn matrix3(rows: &Rows3) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| rows[r][c])
}

/// Median of the finite values (None when there are none).
fn finite_median(values: &[f64]) -> Option<f64> {
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    (!finite.is_empty()).then(|| crate::stats::median(&finite))
}

/// A residual in pixels for a legend: three decimals, or scientific when tiny.
fn format_px(v: Option<f64>) -> String {
    match v {
        Some(v) if v != 0.0 && v.abs() < 1e-3 => format!("{v:.1e} px"),
        Some(v) => format!("{v:.3} px"),
        None => "n/a".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_and_medians() {
        assert_eq!(colour(-1), OUTLIER_COLOUR);
        assert_eq!(colour(1), MOTION_COLOURS[1]);
        assert_eq!(finite_median(&[3.0, 1.0, f64::INFINITY, 2.0]), Some(2.0));
        assert_eq!(finite_median(&[4.0, 1.0]), Some(2.5));
        assert_eq!(finite_median(&[]), None);
        assert_eq!(format_px(Some(2.5e-12)), "2.5e-12 px");
        assert_eq!(format_px(Some(0.25)), "0.250 px");
        assert!(check_labels(&[0, -1, 1], 2, "r").is_ok());
        assert!(check_labels(&[0, 2], 2, "r").is_err());
    }
}
