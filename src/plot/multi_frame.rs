//! The multi-frame figure: every trajectory over the first frame (drawn over the frames where it is
//! seen), coloured by its motion, with a dot at its first observed position and a legend with per-motion point counts, rank-4 residuals and the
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
    let Some(image) = sized.or_else(|| Rect::around(frames.iter().flatten().flatten().copied()))
    else {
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
    let complete = frames.iter().flatten().all(Option::is_some);
    let dots = if complete {
        "dots: frame 0"
    } else {
        "dots: first frame seen"
    };
    let caption = match sized {
        Some(r) => format!(
            "trajectories over frame 0 ({} x {} px); {dots}",
            r.width(),
            r.height()
        ),
        None => format!("trajectories over frame 0 (points' bounding box); {dots}"),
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
        // One polyline per run of consecutive frames where the track is seen.
        let mut run: Vec<(f64, f64)> = Vec::new();
        for entry in frames.iter().map(|frame| frame[p]) {
            match entry {
                Some(xy) => run.push(panel.map((xy[0], xy[1]))),
                None => {
                    if run.len() >= 2 {
                        svg.polyline(&run, colour(label), 1.0);
                    }
                    run.clear();
                }
            }
        }
        if run.len() >= 2 {
            svg.polyline(&run, colour(label), 1.0);
        }
    }
    svg.close_group();
    svg.open_group(&[("class", "points")]);
    let r = point_radius(points);
    for (p, &label) in labels.iter().enumerate() {
        if let Some(xy) = frames.iter().find_map(|frame| frame[p]) {
            let (x, y) = panel.map((xy[0], xy[1]));
            svg.circle(x, y, r, colour(label));
        }
    }
    svg.close_group();
    svg.close_group();
    legend::draw(&mut svg, (MARGIN, legend_top), &entries);
    Ok(svg.finish())
}

/// One row per motion, and one for outliers if any.
fn legend_entries(request: &MultiFrameRequest, response: &MultiFrameResponse) -> Vec<Entry> {
    let labels = &response.labels;
    // Missing entries as NaN: their Sampson residuals are not finite and the median skips them.
    let pixels = |frame: &[Option<[f64; 2]>]| -> Vec<[f64; 2]> {
        frame
            .iter()
            .map(|xy| xy.unwrap_or([f64::NAN, f64::NAN]))
            .collect()
    };
    let (first, last) = (
        pixels(&request.frames[0]),
        pixels(&request.frames[request.frames.len() - 1]),
    );
    let mut entries: Vec<Entry> = response
        .motions_detail
        .iter()
        .enumerate()
        .map(|(k, detail)| {
            let count = labels.iter().filter(|&&l| l == k as i64).count();
            let sampson = detail
                .fundamental_matrices
                .last()
                .and_then(|f| median_sampson(&matrix3(f), &first, &last, labels, k));
            let residual = detail
                .rank4_residual
                .map_or(String::new(), |r| format!(", rank-4 residual {r:.2e}"));
            let text = format!(
                "motion {k}: {count} points{residual}, median Sampson residual frame 0 to {} {}",
                request.frames.len() - 1,
                format_px(sampson)
            );
            Entry {
                colour: colour(k as i64),
                text,
            }
        })
        .collect();
    entries.extend(legend::outliers(labels));
    entries
}
