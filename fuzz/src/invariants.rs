//! The invariants every answer must keep, checked by the fuzz targets and by the property and
//! regression tests (which include this file by path): no `internal` error, no non-finite number in a
//! response, one label per point and each in range, every fundamental matrix unit norm and rank <= 2
//! (or, for a multi-frame motion whose cameras do not determine it, all zeros as documented).
#![allow(dead_code)] // each including crate uses a subset

use multibody::api::multi_frame::MultiFrameResponse;
use multibody::api::two_view::TwoViewResponse;
use multibody::api::{ApiError, ErrorCode};
use nalgebra::Matrix3;

/// A refusal: a documented code other than `internal`, with a message.
pub fn check_error(e: &ApiError) {
    assert_ne!(e.code, ErrorCode::Internal, "{e:?}");
    assert!(!e.message.is_empty());
}

/// A two-view answer for `points` correspondences.
pub fn check_two_view(r: &TwoViewResponse, points: usize) {
    check_finite(
        &serde_json::to_value(r).expect("serialises"),
        "two-view response",
    );
    check_labels(&r.labels, r.motions, points, true);
    assert_eq!(r.fundamental_matrices.len(), r.motions);
    r.fundamental_matrices.iter().for_each(check_fundamental);
    assert_eq!(r.residuals_px.len(), points);
}

/// A multi-frame answer for `points` trajectories.
pub fn check_multi_frame(r: &MultiFrameResponse, points: usize) {
    // Short tracks (seen in fewer than 2 frames) are the only -1 labels without outlier rejection,
    // and the only null depths: whole columns.
    let mut json = serde_json::to_value(r).expect("serialises");
    if let Some(depths) = json.as_object_mut().and_then(|o| o.remove("depths")) {
        let rows = depths.as_array().expect("depths are rows");
        let null_columns: Vec<usize> = (0..points)
            .filter(|&j| rows.iter().all(|row| row[j].is_null()))
            .collect();
        assert_eq!(
            null_columns.len(),
            r.short_tracks,
            "a null depth column per short track"
        );
        assert!(null_columns.iter().all(|&j| r.labels[j] == -1));
        for (f, row) in rows.iter().enumerate() {
            for (j, v) in row.as_array().expect("a row").iter().enumerate() {
                if !null_columns.contains(&j) {
                    check_finite(v, &format!("depths[{f}][{j}]"));
                }
            }
        }
    }
    check_finite(&json, "multi-frame response");
    let minus_one = r.labels.iter().filter(|&&l| l == -1).count();
    if r.outliers.is_none() {
        assert_eq!(minus_one, r.short_tracks, "-1 labels are the short tracks");
    }
    check_labels(
        &r.labels,
        r.motions,
        points,
        r.short_tracks > 0 || r.outliers.is_some(),
    );
    assert_eq!(r.motions_detail.len(), r.motions);
    // All zeros is the documented answer when a motion's cameras do not determine F.
    let determined = |f: &&[[f64; 3]; 3]| f.iter().flatten().any(|&v| v != 0.0);
    r.motions_detail
        .iter()
        .flat_map(|d| &d.fundamental_matrices)
        .filter(determined)
        .for_each(check_fundamental);
}

/// No null (serde_json's rendering of NaN and infinities) and no non-finite number anywhere.
fn check_finite(v: &serde_json::Value, at: &str) {
    match v {
        serde_json::Value::Null => panic!("null (a non-finite number) at {at}"),
        serde_json::Value::Number(n) => {
            assert!(n.as_f64().is_some_and(f64::is_finite), "{n} at {at}")
        }
        serde_json::Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, x)| check_finite(x, &format!("{at}[{i}]"))),
        serde_json::Value::Object(o) => o
            .iter()
            .for_each(|(k, x)| check_finite(x, &format!("{at}.{k}"))),
        _ => {}
    }
}

fn check_labels(labels: &[i64], motions: usize, points: usize, outliers_allowed: bool) {
    assert_eq!(labels.len(), points, "one label per point");
    assert!(
        (1..=multibody::labels::MAX_MOTIONS).contains(&motions),
        "{motions} motions"
    );
    let lowest = if outliers_allowed { -1 } else { 0 };
    assert!(
        labels.iter().all(|&l| l >= lowest && l < motions as i64),
        "labels {labels:?} for {motions} motions"
    );
}

/// Unit Frobenius norm and rank <= 2 (the smallest singular value negligible against the largest).
pub fn check_fundamental(f: &[[f64; 3]; 3]) {
    let m = Matrix3::from_fn(|r, c| f[r][c]);
    assert!(
        (m.norm() - 1.0).abs() < 1e-9,
        "|F| = {} for {f:?}",
        m.norm()
    );
    let s = m.singular_values();
    assert!(
        s.min() <= 1e-6 * s.max(),
        "F has rank 3 (singular values {s:?}): {f:?}"
    );
}
