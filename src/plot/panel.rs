//! A panel: a rectangle of image coordinates (pixels, y down) drawn at a uniform scale into a rectangle
//! of the figure, with the clipping of epipolar lines to it.

use super::svg::Svg;
use nalgebra::Vector3;

/// An axis-aligned rectangle of image coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Left edge.
    pub x0: f64,
    /// Top edge.
    pub y0: f64,
    /// Right edge (> x0).
    pub x1: f64,
    /// Bottom edge (> y0).
    pub y1: f64,
}

impl Rect {
    /// The image `[0, w] x [0, h]`, when both sides are finite and positive.
    pub fn image(size: [f64; 2]) -> Option<Self> {
        size.iter()
            .all(|v| v.is_finite() && *v > 0.0)
            .then(|| Self {
                x0: 0.0,
                y0: 0.0,
                x1: size[0],
                y1: size[1],
            })
    }

    /// The bounding box of the finite points, padded by 5 % of its larger side (at least 1 px), so
    /// that no point sits on the border. None without finite points.
    pub fn around(points: impl IntoIterator<Item = [f64; 2]>) -> Option<Self> {
        let mut bounds: Option<Self> = None;
        for [x, y] in points
            .into_iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
        {
            let b = bounds.get_or_insert(Self {
                x0: x,
                y0: y,
                x1: x,
                y1: y,
            });
            *b = Self {
                x0: b.x0.min(x),
                y0: b.y0.min(y),
                x1: b.x1.max(x),
                y1: b.y1.max(y),
            };
        }
        bounds.map(|b| {
            let pad = (0.05 * (b.x1 - b.x0).max(b.y1 - b.y0)).max(1.0);
            Self {
                x0: b.x0 - pad,
                y0: b.y0 - pad,
                x1: b.x1 + pad,
                y1: b.y1 + pad,
            }
        })
    }

    /// Width.
    pub fn width(&self) -> f64 {
        self.x1 - self.x0
    }

    /// Height.
    pub fn height(&self) -> f64 {
        self.y1 - self.y0
    }

    /// Whether (x, y) lies inside (edges included).
    pub fn contains(&self, (x, y): (f64, f64)) -> bool {
        (self.x0..=self.x1).contains(&x) && (self.y0..=self.y1).contains(&y)
    }

    /// The segment of the line a x + b y + c = 0 inside the rectangle, if it crosses it.
    pub fn clip_line(&self, line: &Vector3<f64>) -> Option<((f64, f64), (f64, f64))> {
        let (a, b, c) = (line.x, line.y, line.z);
        let mut hits: Vec<(f64, f64)> = Vec::with_capacity(4);
        if b.abs() > f64::EPSILON * a.abs() {
            for x in [self.x0, self.x1] {
                hits.push((x, -(a * x + c) / b));
            }
        }
        if a.abs() > f64::EPSILON * b.abs() {
            for y in [self.y0, self.y1] {
                hits.push((-(b * y + c) / a, y));
            }
        }
        let slack = 1e-9 * self.width().max(self.height());
        let grown = Self {
            x0: self.x0 - slack,
            y0: self.y0 - slack,
            x1: self.x1 + slack,
            y1: self.y1 + slack,
        };
        hits.retain(|&p| p.0.is_finite() && p.1.is_finite() && grown.contains(p));
        // The two hits farthest apart along the line's direction (-b, a).
        let along = |p: &(f64, f64)| -b * p.0 + a * p.1;
        let first = hits
            .iter()
            .copied()
            .min_by(|p, q| along(p).total_cmp(&along(q)))?;
        let last = hits
            .iter()
            .copied()
            .max_by(|p, q| along(p).total_cmp(&along(q)))?;
        (first != last).then_some((first, last))
    }
}

/// An image rectangle placed in the figure at `origin`, scaled uniformly to fit a box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Panel {
    /// The image coordinates shown.
    pub image: Rect,
    /// Figure position of the image's top-left corner.
    pub origin: (f64, f64),
    /// Figure units per pixel.
    pub scale: f64,
}

impl Panel {
    /// `image` at `origin`, as large as fits in `max_width` x `max_height`.
    pub fn fit(image: Rect, origin: (f64, f64), max_width: f64, max_height: f64) -> Self {
        let scale = (max_width / image.width()).min(max_height / image.height());
        Self {
            image,
            origin,
            scale,
        }
    }

    /// Width in the figure.
    pub fn width(&self) -> f64 {
        self.image.width() * self.scale
    }

    /// Height in the figure.
    pub fn height(&self) -> f64 {
        self.image.height() * self.scale
    }

    /// Figure position of an image point.
    pub fn map(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (
            self.origin.0 + (x - self.image.x0) * self.scale,
            self.origin.1 + (y - self.image.y0) * self.scale,
        )
    }

    /// Draw the panel's frame and define the clip path [`clip_id`]`(id)` for what is drawn inside it.
    pub fn frame(&self, svg: &mut Svg, id: &str) {
        svg.clip_path(
            &clip_id(id),
            self.origin.0,
            self.origin.1,
            self.width(),
            self.height(),
        );
        svg.rect(
            self.origin.0,
            self.origin.1,
            self.width(),
            self.height(),
            "#f7f7f7",
            Some("#444444"),
        );
    }
}

/// The id of the clip path of the panel drawn as `id` (ids must be unique in a document).
pub fn clip_id(id: &str) -> String {
    format!("{id}-clip")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_clipped_to_the_rectangle() {
        let r = Rect {
            x0: 0.0,
            y0: 0.0,
            x1: 10.0,
            y1: 5.0,
        };
        // The segment's endpoints, in lexicographic order.
        let ends = |a: f64, b: f64, c: f64| {
            r.clip_line(&Vector3::new(a, b, c)).map(|(p, q)| {
                if p.0 < q.0 || (p.0 == q.0 && p.1 < q.1) {
                    (p, q)
                } else {
                    (q, p)
                }
            })
        };
        // y = 2: horizontal through the whole width; x = 3: vertical through the whole height.
        assert_eq!(ends(0.0, 1.0, -2.0), Some(((0.0, 2.0), (10.0, 2.0))));
        assert_eq!(ends(1.0, 0.0, -3.0), Some(((3.0, 0.0), (3.0, 5.0))));
        // The diagonal y = x leaves through the bottom edge at (5, 5).
        assert_eq!(ends(1.0, -1.0, 0.0), Some(((0.0, 0.0), (5.0, 5.0))));
        // y = 7 misses; so does the line at infinity.
        assert_eq!(ends(0.0, 1.0, -7.0), None);
        assert_eq!(ends(0.0, 0.0, 1.0), None);
    }

    #[test]
    fn bounding_boxes_and_fitting() {
        let r = Rect::around([[0.0, 0.0], [100.0, 50.0], [f64::NAN, 1.0]]).expect("points");
        assert_eq!(
            r,
            Rect {
                x0: -5.0,
                y0: -5.0,
                x1: 105.0,
                y1: 55.0
            }
        );
        assert_eq!(Rect::around([[f64::NAN, 0.0]]), None);
        assert_eq!(Rect::image([0.0, 10.0]), None);
        let p = Panel::fit(
            Rect::image([640.0, 480.0]).expect("size"),
            (10.0, 20.0),
            320.0,
            320.0,
        );
        assert_eq!((p.width(), p.height()), (320.0, 240.0));
        assert_eq!(p.map((640.0, 480.0)), (330.0, 260.0));
    }
}
