//! The multi-frame figure: every trajectory over the first frame, coloured by its motion, with a dot
//! at its first-frame position and a legend with per-motion point counts, rank-4 residuals and the
//! median Sampson residual from the first to the last frame.

use super::legend::{self, Entry};
use super::panel::{clip_id, Panel, Rect};
use super::svg::{Anchor, Svg};
use super::{
    check_labels, colour, format_px, matrix3, median_sampson, point_radius, PlotError, CAPTION,
    MARGIN, TOP,
};
use crate::api::multi_frame::{MultiFrameRequest, MultiFrameResponse};

const PANEL_WIDTH: f64 = 720.0;
const PANEL_HEIGHT: f64 = 540.0;

/// The SVG of a multi-frame segmentation: `response` must answer `request` (one label per
/// trajectory, labels -1 or below the number of motions).
pub fn svg(
    request: &MultiFrameRequest,
    response: &MultiFrameResponse,
) -> Result<String, PlotError> {
    let frames = &request.frames;
    if frames.is_empty() {
        return Err(PlotError("the request has no frames".into()));
    }
    let points = frames.first().map_or(0, Vec::len);
    if let Some(f) = frames.iter().position(|frame| frame.len() != points) {
        return Err(PlotError(format!(
            "frame {f} of the request has {} points, frame 0 has {points}",
            frames[f].len()
        )));
    }
    if response.labels.len() != points {
        return Err(PlotError(format!(
            "the request has {points} trajectories, the response {} labels",
            response.labels.len()
        )));
    }
    let labels = &response.labels;
    check_labels(labels, response.motions_detail.len(), "the response")?;
    let sized = request.image_size.and_then(Rect::image);
    let Some(image) = sized.or_else(|| Rect::around(frames.iter().flatten().copied())) else {
        return Err(PlotError("no finite points to draw".into()));
    };
    let panel = Panel::fit(image, (MARGIN, TOP), PANEL_WIDTH, PANEL_HEIGHT);
    let entries = legend_entries(request, response);
    let legend_top = TOP + panel.height() + CAPTION + 8.0;
    let mut svg = Svg::new(
        panel.width() + 2.0 * MARGIN,
        legend_top + legend::height(entries.len()) + MARGIN,
    );
    let motions = response.motions;
    let title = format!(
        "{} frames: {points} trajectories, {motions} motion{} ({})",
        frames.len(),
        if motions == 1 { "" } else { "s" },
        response.method.name()
    );
    svg.text(MARGIN, 22.0, 15.0, Anchor::Start, &title);
    panel.frame(&mut svg, "frames");
    let caption = match sized {
        Some(r) => format!(
            "trajectories over frame 0 ({} x {} px); dots: frame 0",
            r.width(),
            r.height()
        ),
        None => "trajectories over frame 0 (points' bounding box); dots: frame 0".to_string(),
    };
    svg.text(
        MARGIN,
        TOP + panel.height() + 17.0,
        13.0,
        Anchor::Start,
        &caption,
    );
    svg.open_group(&[
        ("id", "frames"),
        ("clip-path", &format!("url(#{})", clip_id("frames"))),
    ]);
    svg.open_group(&[("class", "trajectories"), ("stroke-opacity", "0.6")]);
    for (p, &label) in labels.iter().enumerate() {
        let track: Vec<(f64, f64)> = frames
            .iter()
            .map(|frame| panel.map((frame[p][0], frame[p][1])))
            .collect();
        svg.polyline(&track, colour(label), 1.0);
    }
    svg.close_group();
    svg.open_group(&[("class", "points")]);
    let r = point_radius(points);
    for (p, &label) in frames[0].iter().zip(labels) {
        let (x, y) = panel.map((p[0], p[1]));
        svg.circle(x, y, r, colour(label));
    }
    svg.close_group();
    svg.close_group();
    legend::draw(&mut svg, (MARGIN, legend_top), &entries);
    Ok(svg.finish())
}

/// One row per motion, and one for outliers if any.
fn legend_entries(request: &MultiFrameRequest, response: &MultiFrameResponse) -> Vec<Entry> {
    let labels = &response.labels;
    let (first, last) = (
        &request.frames[0],
        &request.frames[request.frames.len() - 1],
    );
    let mut entries: Vec<Entry> = response
        .motions_detail
        .iter()
        .enumerate()
        .map(|(k, detail)| {
            let count = labels.iter().filter(|&&l| l == k as i64).count();
            let sampson = detail.fundamental_matrices.last().and_then(|f| median_sampson(&matrix3(f), first, last, labels, k));
            let text = format!(
                "motion {k}: {count} points, rank-4 residual {:.2e}, median Sampson residual frame 0 to {} {}",
                detail.rank4_residual,
                request.frames.len() - 1,
                format_px(sampson)
            );
            Entry { colour: colour(k as i64), text }
        })
        .collect();
    entries.extend(legend::outliers(labels));
    entries
}
