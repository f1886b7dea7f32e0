//! The SVG pictures: well-formed XML, one circle per point in its motion's colour (outliers grey),
//! points where the request puts them, epipoles marked exactly when in view, the same bytes for the
//! same input, and clear errors when a response does not fit its request.

mod common;
mod svg;

use common::repo_file;
use multibody::api::multi_frame::{MultiFrameRequest, MultiFrameResponse};
use multibody::api::two_view::{EpipolePair, TwoViewRequest, TwoViewResponse};
use multibody::plot::{self, histogram, OUTLIER_COLOUR};
use svg::{assert_points_coloured, circle_count, point_groups};

fn load<T: serde::de::DeserializeOwned>(path: &str) -> T {
    serde_json::from_slice(&repo_file(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Every id occurs once, and every `url(#id)` reference names a clip path.
fn assert_ids_unique_and_resolved(svg: &str) {
    let doc = roxmltree::Document::parse(svg).expect("XML");
    let ids: Vec<&str> = doc
        .descendants()
        .filter_map(|n| n.attribute("id"))
        .collect();
    let unique: std::collections::BTreeSet<&str> = ids.iter().copied().collect();
    assert_eq!(unique.len(), ids.len(), "duplicate ids: {ids:?}");
    for node in doc.descendants() {
        if let Some(clip) = node.attribute("clip-path") {
            let id = clip.trim_start_matches("url(#").trim_end_matches(')');
            let target = doc
                .descendants()
                .find(|n| n.attribute("id") == Some(id))
                .expect("the clip path exists");
            assert!(
                target.has_tag_name("clipPath"),
                "{clip} names a <{}>",
                target.tag_name().name()
            );
        }
    }
}

fn two_view_example() -> (TwoViewRequest, TwoViewResponse) {
    (
        load("examples/two_view.json"),
        load("examples/two_view.response.json"),
    )
}

fn cars1_two_view() -> (TwoViewRequest, TwoViewResponse) {
    (
        load("examples/hopkins155_cars1_two_view.json"),
        load("examples/hopkins155_cars1_two_view.response.json"),
    )
}

#[test]
fn two_view_picture_has_one_circle_per_point_per_view_in_its_motions_colour() {
    let (request, response) = two_view_example();
    let out = plot::two_view::svg(&request, &response).expect("draws");
    assert_ids_unique_and_resolved(&out);
    let groups = point_groups(&out);
    assert_points_coloured(&groups, 2, &response.labels);
    assert_eq!(
        circle_count(&out),
        2 * request.x1.len(),
        "no circles besides the points"
    );
    // Two motions, two different colours, neither grey.
    let colours: std::collections::BTreeSet<&str> =
        groups[0].iter().map(|d| d.fill.as_str()).collect();
    assert_eq!(colours.len(), 2, "{colours:?}");
    assert!(!colours.contains(OUTLIER_COLOUR));
    // 640 x 480 images in 480-wide panels: 0.75 units per pixel, view 1 at x = 20, view 2 at x = 524.
    let [w, _] = request.image_sizes.expect("the example has image sizes")[0];
    let scale = 480.0 / w;
    for (dots, points, left) in [
        (&groups[0], &request.x1, 20.0),
        (&groups[1], &request.x2, 20.0 + 480.0 + 24.0),
    ] {
        for (dot, p) in dots.iter().zip(points) {
            assert!(
                (dot.cx - (left + p[0] * scale)).abs() <= 0.006
                    && (dot.cy - (34.0 + p[1] * scale)).abs() <= 0.006,
                "{dot:?} {p:?}"
            );
        }
    }
    for k in 0..response.motions {
        let count = response.labels.iter().filter(|&&l| l == k as i64).count();
        assert!(
            out.contains(&format!(
                "motion {k}: {count} points, median Sampson residual"
            )),
            "legend of motion {k}"
        );
    }
}

#[test]
fn outliers_are_grey_and_counted_in_the_legend() {
    let (request, mut response) = two_view_example();
    for i in [0, 7, 42] {
        response.labels[i] = -1;
    }
    let out = plot::two_view::svg(&request, &response).expect("draws");
    assert_ids_unique_and_resolved(&out);
    let groups = point_groups(&out);
    assert_points_coloured(&groups, 2, &response.labels);
    assert_eq!(groups[1][7].fill, OUTLIER_COLOUR);
    assert!(out.contains("outliers: 3 points"));
}

#[test]
fn epipoles_are_marked_exactly_when_they_lie_in_the_image() {
    let (request, response) = cars1_two_view();
    let out = plot::two_view::svg(&request, &response).expect("draws");
    let doc = roxmltree::Document::parse(&out).expect("XML");
    let markers: Vec<usize> = doc
        .descendants()
        .filter(|n| n.has_tag_name("g") && n.attribute("class") == Some("epipoles"))
        .map(|g| g.children().filter(|c| c.has_tag_name("line")).count())
        .collect();
    let [w, h] = request.image_sizes.expect("the example has image sizes")[0];
    let inside = |e: [f64; 3]| {
        e[2] != 0.0 && (0.0..=w).contains(&(e[0] / e[2])) && (0.0..=h).contains(&(e[1] / e[2]))
    };
    let views: [fn(&EpipolePair) -> [f64; 3]; 2] = [|p| p.view1, |p| p.view2];
    let expected: Vec<usize> = views
        .iter()
        .map(|view| {
            response
                .epipoles
                .iter()
                .filter(|pair| inside(view(pair)))
                .count()
                * 4
        })
        .collect();
    assert_eq!(
        markers, expected,
        "4 lines (a haloed cross) per epipole in view"
    );
    assert!(
        expected.iter().sum::<usize>() > 0,
        "cars1 has an epipole in view; the test would prove nothing otherwise"
    );
}

#[test]
fn without_image_sizes_the_points_bounding_box_is_framed() {
    let (mut request, response) = two_view_example();
    request.image_sizes = None;
    let out = plot::two_view::svg(&request, &response).expect("draws");
    assert!(out.contains("points&apos; bounding box"));
    for dots in point_groups(&out) {
        for d in dots {
            assert!(d.cx >= 20.0 && d.cy >= 34.0, "{d:?} outside its panel");
        }
    }
}

#[test]
fn same_input_same_bytes() {
    let (request, response) = two_view_example();
    let a = plot::two_view::svg(&request, &response).expect("draws");
    let b = plot::two_view::svg(&request.clone(), &response.clone()).expect("draws");
    assert_eq!(a, b);
    let (request, response) = multi_frame_example();
    assert_eq!(
        plot::multi_frame::svg(&request, &response).expect("draws"),
        plot::multi_frame::svg(&request, &response).expect("draws")
    );
}

#[test]
fn a_response_that_does_not_fit_its_request_is_an_error() {
    let (request, response) = two_view_example();
    let mut short = response.clone();
    short.labels.pop();
    assert!(plot::two_view::svg(&request, &short)
        .expect_err("too few labels")
        .0
        .contains("labels"));
    let mut unknown = response.clone();
    unknown.labels[3] = 2;
    let e = plot::two_view::svg(&request, &unknown).expect_err("label without a motion");
    assert!(e.0.contains("point 3"), "{e}");
    let (request, response) = multi_frame_example();
    let mut ragged = request.clone();
    ragged.frames[2].pop();
    assert!(plot::multi_frame::svg(&ragged, &response).is_err());
    let mut none = request.clone();
    none.frames.clear();
    assert!(plot::multi_frame::svg(&none, &response).is_err());
}

fn multi_frame_example() -> (MultiFrameRequest, MultiFrameResponse) {
    (
        load("examples/hopkins155_cars1_multi_frame.json"),
        load("examples/hopkins155_cars1_multi_frame.response.json"),
    )
}

#[test]
fn multi_frame_picture_has_one_circle_and_one_trajectory_per_point() {
    let (request, response) = multi_frame_example();
    let out = plot::multi_frame::svg(&request, &response).expect("draws");
    assert_ids_unique_and_resolved(&out);
    assert_points_coloured(&point_groups(&out), 1, &response.labels);
    assert_eq!(circle_count(&out), response.labels.len());
    let doc = roxmltree::Document::parse(&out).expect("XML");
    let tracks: Vec<roxmltree::Node> = doc
        .descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .collect();
    assert_eq!(tracks.len(), response.labels.len());
    for (track, &label) in tracks.iter().zip(&response.labels) {
        assert_eq!(track.attribute("stroke"), Some(plot::colour(label)));
        let vertices = track
            .attribute("points")
            .expect("points")
            .split(' ')
            .count();
        assert_eq!(vertices, request.frames.len(), "one vertex per frame");
    }
    assert!(out.contains(&format!(
        "{} frames: {} trajectories, 2 motions",
        request.frames.len(),
        response.labels.len()
    )));
}

#[test]
fn histogram_counts_every_sequence_once() {
    let series = [
        histogram::Series {
            name: "a <b>".into(),
            errors: vec![0.0, 0.0, 0.03, 0.4],
        },
        histogram::Series {
            name: "c".into(),
            errors: vec![0.6],
        },
    ];
    let out = histogram::svg("title & more", &series);
    let doc = roxmltree::Document::parse(&out).expect("XML");
    let bars: Vec<roxmltree::Node> = doc
        .descendants()
        .filter(|n| n.has_tag_name("g") && n.attribute("class") == Some("histogram"))
        .collect();
    assert_eq!(bars.len(), 2, "one panel per method");
    let heights = |g: &roxmltree::Node| -> Vec<f64> {
        g.children()
            .filter(|c| c.has_tag_name("rect"))
            .map(|r| {
                r.attribute("height")
                    .and_then(|h| h.parse().ok())
                    .expect("height")
            })
            .collect()
    };
    let first = heights(&bars[0]);
    assert_eq!(first.len(), 10);
    // Bins 0, 2-5 % and 30-40 % (upper edges included) hold 2, 1 and 1 sequences; the tallest bar is
    // the full 140 units.
    assert_eq!(first.iter().filter(|&&h| h > 0.0).count(), 3);
    assert_eq!(first[0], 140.0);
    assert_eq!(first[3], 70.0);
    assert_eq!(first[7], 70.0);
    assert!(out.contains("a &lt;b&gt;: 4 sequences"));
}
