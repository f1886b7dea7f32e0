//! Reading the project's SVG pictures back in tests: parse as XML, collect the point circles.
#![allow(dead_code)] // each test crate uses a different subset

/// A point circle: centre and fill colour.
#[derive(Debug, Clone, PartialEq)]
pub struct Dot {
    pub cx: f64,
    pub cy: f64,
    pub fill: String,
}

/// Parse `svg` (panics with the parser's error if it is not well-formed XML with an `<svg>` root) and
/// return the circles of every `<g class="points">` group, one list per group, in document order.
pub fn point_groups(svg: &str) -> Vec<Vec<Dot>> {
    let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("not XML: {e}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert_eq!(
        doc.root_element().tag_name().namespace(),
        Some("http://www.w3.org/2000/svg")
    );
    doc.descendants()
        .filter(|n| n.has_tag_name("g") && n.attribute("class") == Some("points"))
        .map(|g| {
            g.children()
                .filter(|c| c.is_element())
                .map(|c| {
                    assert!(
                        c.has_tag_name("circle"),
                        "a points group holds only circles, found {:?}",
                        c.tag_name()
                    );
                    let number = |name: &str| {
                        c.attribute(name)
                            .and_then(|v| v.parse().ok())
                            .expect("numeric attribute")
                    };
                    Dot {
                        cx: number("cx"),
                        cy: number("cy"),
                        fill: c.attribute("fill").expect("fill").to_string(),
                    }
                })
                .collect()
        })
        .collect()
}

/// Every circle in the document (points or not).
pub fn circle_count(svg: &str) -> usize {
    let doc = roxmltree::Document::parse(svg).unwrap_or_else(|e| panic!("not XML: {e}"));
    doc.descendants()
        .filter(|n| n.has_tag_name("circle"))
        .count()
}

/// The fill each label must have.
pub fn expected_fill(label: i64) -> &'static str {
    multibody::plot::colour(label)
}

/// Assert that `groups` has one group per view, each with one circle per label in the label's colour.
pub fn assert_points_coloured(groups: &[Vec<Dot>], views: usize, labels: &[i64]) {
    assert_eq!(groups.len(), views, "one points group per view");
    for (v, group) in groups.iter().enumerate() {
        assert_eq!(group.len(), labels.len(), "view {v}: one circle per point");
        for (i, (dot, &label)) in group.iter().zip(labels).enumerate() {
            assert_eq!(
                dot.fill,
                expected_fill(label),
                "view {v}, point {i} (label {label})"
            );
        }
    }
}
