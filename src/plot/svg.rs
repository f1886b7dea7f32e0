//! A minimal SVG writer: the handful of elements the figures use, attributes escaped, numbers printed
//! with at most two decimals so the same figure is always the same bytes.

use std::fmt::Write;

/// An SVG document being written.
#[derive(Debug)]
pub struct Svg {
    out: String,
    open_groups: usize,
}

/// A number as SVG text: two decimals at most, no trailing zeros, never `-0`.
pub fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// `text` with the XML special characters escaped (for attributes and character data).
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Horizontal anchor of a text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// Text starts at x.
    Start,
    /// Text is centred on x.
    Middle,
    /// Text ends at x.
    End,
}

impl Svg {
    /// A `width` x `height` document (user units = pixels) on a white background.
    pub fn new(width: f64, height: f64) -> Self {
        let (w, h) = (num(width), num(height));
        let mut out = String::new();
        let _ = write!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif">"#
        );
        out.push('\n');
        let mut svg = Self {
            out,
            open_groups: 0,
        };
        svg.rect(0.0, 0.0, width, height, "#ffffff", None);
        svg
    }

    /// Open a `<g>` with the given attributes (names are trusted, values escaped).
    pub fn open_group(&mut self, attributes: &[(&str, &str)]) {
        self.out.push_str("<g");
        self.attributes(attributes);
        self.out.push_str(">\n");
        self.open_groups += 1;
    }

    /// Close the innermost open `<g>`.
    pub fn close_group(&mut self) {
        if self.open_groups > 0 {
            self.out.push_str("</g>\n");
            self.open_groups -= 1;
        }
    }

    /// A filled circle.
    pub fn circle(&mut self, cx: f64, cy: f64, r: f64, fill: &str) {
        let _ = writeln!(
            self.out,
            r#"<circle cx="{}" cy="{}" r="{}" fill="{}"/>"#,
            num(cx),
            num(cy),
            num(r),
            escape(fill)
        );
    }

    /// A rectangle, filled, and outlined when `stroke` is given.
    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, fill: &str, stroke: Option<&str>) {
        let _ = write!(
            self.out,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}""#,
            num(x),
            num(y),
            num(w),
            num(h),
            escape(fill)
        );
        if let Some(s) = stroke {
            let _ = write!(self.out, r#" stroke="{}""#, escape(s));
        }
        self.out.push_str("/>\n");
    }

    /// A rectangular clip path named `id` (use it with `clip-path="url(#id)"`).
    pub fn clip_path(&mut self, id: &str, x: f64, y: f64, w: f64, h: f64) {
        let _ = writeln!(
            self.out,
            r#"<clipPath id="{}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
            escape(id),
            num(x),
            num(y),
            num(w),
            num(h)
        );
    }

    /// A straight line segment.
    pub fn line(&mut self, (x1, y1): (f64, f64), (x2, y2): (f64, f64), stroke: &str, width: f64) {
        let _ = writeln!(
            self.out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="{}"/>"#,
            num(x1),
            num(y1),
            num(x2),
            num(y2),
            escape(stroke),
            num(width)
        );
    }

    /// An open polyline through `points`.
    pub fn polyline(&mut self, points: &[(f64, f64)], stroke: &str, width: f64) {
        self.out.push_str(r#"<polyline points=""#);
        for (i, (x, y)) in points.iter().enumerate() {
            if i > 0 {
                self.out.push(' ');
            }
            let _ = write!(self.out, "{},{}", num(*x), num(*y));
        }
        let _ = writeln!(
            self.out,
            r#"" fill="none" stroke="{}" stroke-width="{}"/>"#,
            escape(stroke),
            num(width)
        );
    }

    /// A line of text with its baseline at y.
    pub fn text(&mut self, x: f64, y: f64, size: f64, anchor: Anchor, content: &str) {
        let anchor = match anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let _ = writeln!(
            self.out,
            r#"<text x="{}" y="{}" font-size="{}" text-anchor="{anchor}">{}</text>"#,
            num(x),
            num(y),
            num(size),
            escape(content)
        );
    }

    /// The finished document (open groups closed).
    pub fn finish(mut self) -> String {
        while self.open_groups > 0 {
            self.close_group();
        }
        self.out.push_str("</svg>\n");
        self.out
    }

    fn attributes(&mut self, attributes: &[(&str, &str)]) {
        for (name, value) in attributes {
            let _ = write!(self.out, r#" {name}="{}""#, escape(value));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_stable() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(1.25), "1.25");
        assert_eq!(num(1.2), "1.2");
        assert_eq!(num(-0.001), "0");
        assert_eq!(num(123.456), "123.46");
    }

    #[test]
    fn text_and_attributes_are_escaped() {
        let mut svg = Svg::new(10.0, 10.0);
        svg.open_group(&[("id", "a\"b")]);
        svg.text(0.0, 0.0, 10.0, Anchor::Start, "<x & y>");
        let out = svg.finish();
        assert!(out.contains(r#"id="a&quot;b""#), "{out}");
        assert!(out.contains("&lt;x &amp; y&gt;"), "{out}");
        assert!(out.ends_with("</g>\n</svg>\n"), "{out}");
    }
}
