//! Content negotiation of the `/v1/*` endpoints: the `Accept` header chooses JSON (the default) or an
//! SVG picture of the segmentation; anything else is 406 `not_acceptable`.

use super::error::ErrorResponse;
use crate::api::{ApiError, ErrorCode};
use axum::extract::FromRequestParts;
use axum::http::request::Parts;
use axum::http::{header, HeaderMap};

/// What a solve endpoint answers with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The response JSON.
    Json,
    /// An SVG picture of the segmentation.
    Svg,
}

impl Format {
    /// The media type, as sent in `Content-Type`.
    pub fn media_type(self) -> &'static str {
        match self {
            Format::Json => "application/json",
            Format::Svg => "image/svg+xml",
        }
    }
}

/// The format the request's `Accept` header asks for (an extractor: 406 when it admits neither).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Accepts(pub Format);

impl<S: Send + Sync> FromRequestParts<S> for Accepts {
    type Rejection = ErrorResponse;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, Self::Rejection> {
        negotiate(&parts.headers)
            .map(Accepts)
            .map_err(ErrorResponse)
    }
}

/// The offered format with the highest quality; on a tie the one matched by the more specific range
/// (`image/svg+xml` beats `*/*`), then JSON. No `Accept` header (or an empty one) means JSON.
pub fn negotiate(headers: &HeaderMap) -> Result<Format, ApiError> {
    let ranges: Vec<MediaRange> = headers
        .get_all(header::ACCEPT)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .filter_map(MediaRange::parse)
        .collect();
    if ranges.is_empty() {
        return Ok(Format::Json);
    }
    [Format::Json, Format::Svg]
        .into_iter()
        .filter_map(|format| preference(&ranges, format.media_type()).map(|p| (format, p)))
        .filter(|(_, (q, _))| *q > 0.0)
        // max_by keeps the last of equal elements; reversed, so that JSON wins a full tie.
        .rev()
        .max_by(|(_, (q1, s1)), (_, (q2, s2))| q1.total_cmp(q2).then(s1.cmp(s2)))
        .map(|(format, _)| format)
        .ok_or_else(|| {
            ApiError::new(
                ErrorCode::NotAcceptable,
                "responses are application/json or image/svg+xml; the Accept header excludes both",
            )
        })
}

/// (quality, specificity) of `media` under the most specific range that matches it, if any does.
fn preference(ranges: &[MediaRange], media: &str) -> Option<(f64, u8)> {
    ranges
        .iter()
        .filter_map(|r| r.specificity(media).map(|s| (s, r.q)))
        .max_by_key(|(s, _)| *s)
        .map(|(s, q)| (q, s))
}

/// One element of an `Accept` header: `type/subtype` (either may be `*`) and its quality.
#[derive(Debug, Clone, PartialEq)]
struct MediaRange {
    kind: String,
    subtype: String,
    q: f64,
}

impl MediaRange {
    /// Parse e.g. ` Image/SVG+XML ; q=0.5`; None for an empty or malformed element. A malformed or
    /// out-of-range q counts as 0 (the range then excludes its types rather than admitting them).
    fn parse(text: &str) -> Option<Self> {
        let mut parts = text.split(';');
        let media = parts.next()?.trim().to_ascii_lowercase();
        let (kind, subtype) = media.split_once('/')?;
        if kind.is_empty() || subtype.is_empty() || (kind == "*" && subtype != "*") {
            return None;
        }
        let mut q = 1.0;
        for param in parts {
            if let Some((name, value)) = param.split_once('=') {
                if name.trim().eq_ignore_ascii_case("q") {
                    q = value
                        .trim()
                        .parse::<f64>()
                        .ok()
                        .filter(|q| (0.0..=1.0).contains(q))
                        .unwrap_or(0.0);
                }
            }
        }
        Some(Self {
            kind: kind.to_string(),
            subtype: subtype.to_string(),
            q,
        })
    }

    /// 2 for an exact match of `media`, 1 for `type/*`, 0 for `*/*`, None when it does not match.
    fn specificity(&self, media: &str) -> Option<u8> {
        let (kind, subtype) = media.split_once('/')?;
        match (self.kind.as_str(), self.subtype.as_str()) {
            ("*", "*") => Some(0),
            (k, "*") if k == kind => Some(1),
            (k, s) if k == kind && s == subtype => Some(2),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;

    fn with_accept(values: &[&str]) -> Result<Format, ApiError> {
        let mut headers = HeaderMap::new();
        for v in values {
            headers.append(header::ACCEPT, HeaderValue::from_str(v).expect("header"));
        }
        negotiate(&headers)
    }

    #[test]
    fn json_by_default() {
        for accept in [
            &[][..],
            &[""],
            &["*/*"],
            &["application/json"],
            &["application/*"],
            &[" Application/JSON; charset=utf-8"],
        ] {
            assert_eq!(with_accept(accept).ok(), Some(Format::Json), "{accept:?}");
        }
        assert_eq!(
            with_accept(&["image/svg+xml, application/json"]).ok(),
            Some(Format::Json)
        );
        assert_eq!(
            with_accept(&["text/html, application/json;q=0.5"]).ok(),
            Some(Format::Json)
        );
    }

    #[test]
    fn svg_when_asked_for() {
        for accept in [
            &["image/svg+xml"][..],
            &["image/*"],
            &["IMAGE/SVG+XML;q=0.9"],
            &["application/json;q=0.5, image/svg+xml"],
            &["image/svg+xml, */*;q=0.8"],
            &["image/svg+xml, */*"],
            &["text/html", "image/svg+xml"],
        ] {
            assert_eq!(with_accept(accept).ok(), Some(Format::Svg), "{accept:?}");
        }
    }

    #[test]
    fn q_values_are_respected() {
        assert_eq!(
            with_accept(&["*/*, application/json;q=0"]).ok(),
            Some(Format::Svg)
        );
        assert_eq!(
            with_accept(&["image/*;q=0.9, image/svg+xml;q=0, */*;q=0.1"]).ok(),
            Some(Format::Json)
        );
        assert_eq!(
            with_accept(&["application/json;q=0.3, image/svg+xml;q=0.2"]).ok(),
            Some(Format::Json)
        );
    }

    #[test]
    fn anything_else_is_not_acceptable() {
        for accept in [
            &["text/html"][..],
            &["application/json;q=0"],
            &["image/png"],
            &["application/jsonx"],
            &["*/*;q=0"],
            &["image/svg+xml;q=abc"],
        ] {
            let e = with_accept(accept).expect_err(accept[0]);
            assert_eq!(e.code, ErrorCode::NotAcceptable);
        }
    }
}
