//! The two-view figure: both images side by side, each point coloured by its motion (outliers grey),
//! a few epipolar lines per motion, each motion's epipole where it lies in view, and a legend with
//! per-motion point counts and median Sampson residuals.

use super::legend::{self, Entry};
use super::panel::{clip_id, Panel, Rect};
use super::svg::{Anchor, Svg};
use super::{
    check_labels, colour, format_px, matrix3, median_sampson, point_radius, PlotError, CAPTION,
    MARGIN, TOP,
};
use crate::api::two_view::{TwoViewRequest, TwoViewResponse};
use crate::geometry::fundamental::{epipoles, homogeneous};
use nalgebra::{Matrix3, Vector3};

const GAP: f64 = 24.0;
const PANEL_WIDTH: f64 = 480.0;
const PANEL_HEIGHT: f64 = 400.0;
/// Epipolar lines drawn per motion and view.
const LINES_PER_MOTION: usize = 3;

/// The SVG of a two-view segmentation: `response` must answer `request` (same number of points,
/// labels -1 or below the number of motions).
pub fn svg(request: &TwoViewRequest, response: &TwoViewResponse) -> Result<String, PlotError> {
    let n = request.x1.len();
    if request.x2.len() != n || response.labels.len() != n {
        return Err(PlotError(format!(
            "the request has {n} and {} points, the response {} labels",
            request.x2.len(),
            response.labels.len()
        )));
    }
    let fundamentals: Vec<Matrix3<f64>> =
        response.fundamental_matrices.iter().map(matrix3).collect();
    check_labels(&response.labels, fundamentals.len(), "the response")?;
    let scene = Scene {
        x1: &request.x1,
        x2: &request.x2,
        labels: &response.labels,
        fundamentals: &fundamentals,
    };
    let shared = Rect::around(request.x1.iter().chain(&request.x2).copied());
    let image = |v: usize| {
        request
            .image_sizes
            .and_then(|s| Rect::image(s[v]))
            .or(shared)
    };
    let (Some(image1), Some(image2)) = (image(0), image(1)) else {
        return Err(PlotError("no finite points to draw".into()));
    };
    let left = Panel::fit(image1, (MARGIN, TOP), PANEL_WIDTH, PANEL_HEIGHT);
    let right = Panel::fit(
        image2,
        (MARGIN + left.width() + GAP, TOP),
        PANEL_WIDTH,
        PANEL_HEIGHT,
    );
    let entries = scene.legend();
    let legend_top = TOP + left.height().max(right.height()) + CAPTION + 8.0;
    let width = right.origin.0 + right.width() + MARGIN;
    let mut svg = Svg::new(width, legend_top + legend::height(entries.len()) + MARGIN);
    let title = format!(
        "two views: {n} correspondences, {} motion{}",
        response.motions,
        if response.motions == 1 { "" } else { "s" }
    );
    svg.text(MARGIN, 22.0, 15.0, Anchor::Start, &title);
    for (view, panel) in [left, right].iter().enumerate() {
        let sized = request
            .image_sizes
            .is_some_and(|s| Rect::image(s[view]).is_some());
        scene.draw_view(&mut svg, panel, view, sized);
    }
    legend::draw(&mut svg, (MARGIN, legend_top), &entries);
    Ok(svg.finish())
}

/// What both views draw from.
struct Scene<'a> {
    x1: &'a [[f64; 2]],
    x2: &'a [[f64; 2]],
    labels: &'a [i64],
    fundamentals: &'a [Matrix3<f64>],
}

impl Scene<'_> {
    /// One view (0 or 1): frame, caption, epipolar lines, points, epipoles.
    fn draw_view(&self, svg: &mut Svg, panel: &Panel, view: usize, sized: bool) {
        let id = format!("view{}", view + 1);
        panel.frame(svg, &id);
        let (w, h) = (panel.image.width(), panel.image.height());
        let caption = if sized {
            format!("view {} ({w} x {h} px)", view + 1)
        } else {
            format!("view {} (points' bounding box)", view + 1)
        };
        svg.text(
            panel.origin.0,
            panel.origin.1 + panel.height() + 17.0,
            13.0,
            Anchor::Start,
            &caption,
        );
        svg.open_group(&[
            ("id", &id),
            ("clip-path", &format!("url(#{})", clip_id(&id))),
        ]);
        svg.open_group(&[("class", "epipolar-lines"), ("stroke-opacity", "0.6")]);
        for (k, f) in self.fundamentals.iter().enumerate() {
            for i in self.sample(k) {
                // The line in this view of the point's partner in the other view.
                let line = if view == 0 {
                    f.transpose() * homogeneous(&self.x2[i].into())
                } else {
                    f * homogeneous(&self.x1[i].into())
                };
                if let Some((p, q)) = panel.image.clip_line(&line) {
                    svg.line(panel.map(p), panel.map(q), colour(k as i64), 1.0);
                }
            }
        }
        svg.close_group();
        let points = if view == 0 { self.x1 } else { self.x2 };
        let r = point_radius(points.len());
        svg.open_group(&[("class", "points")]);
        for (p, &label) in points.iter().zip(self.labels) {
            let (x, y) = panel.map((p[0], p[1]));
            svg.circle(x, y, r, colour(label));
        }
        svg.close_group();
        svg.open_group(&[("class", "epipoles")]);
        for (k, f) in self.fundamentals.iter().enumerate() {
            let (e1, e2) = epipoles(f);
            let e = if view == 0 { e1 } else { e2 };
            if let Some(p) = inhomogeneous(&e).filter(|p| panel.image.contains(*p)) {
                marker(svg, panel.map(p), colour(k as i64));
            }
        }
        svg.close_group();
        svg.close_group();
    }

    /// Up to [`LINES_PER_MOTION`] points of motion `k`, spread evenly over its points in index order.
    fn sample(&self, k: usize) -> Vec<usize> {
        let members: Vec<usize> = (0..self.labels.len())
            .filter(|&i| self.labels[i] == k as i64)
            .collect();
        let m = members.len().min(LINES_PER_MOTION);
        (0..m)
            .map(|j| members[(2 * j + 1) * members.len() / (2 * m)])
            .collect()
    }

    /// One row per motion (points, median Sampson residual under its F), and one for outliers if any.
    fn legend(&self) -> Vec<Entry> {
        let mut entries: Vec<Entry> = self
            .fundamentals
            .iter()
            .enumerate()
            .map(|(k, f)| {
                let count = self.labels.iter().filter(|&&l| l == k as i64).count();
                let residual = median_sampson(f, self.x1, self.x2, self.labels, k);
                let text = format!(
                    "motion {k}: {count} points, median Sampson residual {}",
                    format_px(residual)
                );
                Entry {
                    colour: colour(k as i64),
                    text,
                }
            })
            .collect();
        entries.extend(legend::outliers(self.labels));
        entries
    }
}

/// An epipole marker: a cross in the motion's colour on a white halo.
fn marker(svg: &mut Svg, (x, y): (f64, f64), colour: &str) {
    const S: f64 = 7.0;
    for (stroke, width) in [("#ffffff", 5.0), (colour, 2.5)] {
        svg.line((x - S, y - S), (x + S, y + S), stroke, width);
        svg.line((x - S, y + S), (x + S, y - S), stroke, width);
    }
}

/// (x / z, y / z), unless the point is at infinity.
fn inhomogeneous(e: &Vector3<f64>) -> Option<(f64, f64)> {
    (e.z.abs() > 1e-12 * e.norm()).then(|| (e.x / e.z, e.y / e.z))
}
