//! Hartley normalisation of image points (centroid to the origin, mean distance sqrt 2) and the maps
//! that carry quantities estimated in normalised coordinates back to pixels.

use super::GeometryError;
use nalgebra::{Matrix3, Vector2, Vector3};

/// The Hartley similarity T of a point set: T x has centroid 0 and mean distance sqrt 2 from it.
/// Fails when the points are empty, non-finite or all identical.
pub fn hartley(points: &[Vector2<f64>]) -> Result<Matrix3<f64>, GeometryError> {
    if points.is_empty() {
        return Err(GeometryError::Degenerate("no points".into()));
    }
    let n = points.len() as f64;
    let centroid = points.iter().fold(Vector2::zeros(), |acc, p| acc + p) / n;
    let mean_dist = points.iter().map(|p| (p - centroid).norm()).sum::<f64>() / n;
    let scale_limit = f64::EPSILON * (1.0 + centroid.amax());
    if !mean_dist.is_finite() || mean_dist <= scale_limit {
        return Err(GeometryError::Degenerate("all points are identical".into()));
    }
    let s = std::f64::consts::SQRT_2 / mean_dist;
    Ok(Matrix3::new(
        s,
        0.0,
        -s * centroid.x,
        0.0,
        s,
        -s * centroid.y,
        0.0,
        0.0,
        1.0,
    ))
}

/// Homogeneous image of a pixel point under T: T (x, y, 1)^T.
pub fn apply(t: &Matrix3<f64>, p: &Vector2<f64>) -> Vector3<f64> {
    Vector3::new(
        t[(0, 0)] * p.x + t[(0, 2)],
        t[(1, 1)] * p.y + t[(1, 2)],
        1.0,
    )
}

/// Normalised homogeneous points of a whole set.
pub fn apply_all(t: &Matrix3<f64>, points: &[Vector2<f64>]) -> Vec<Vector3<f64>> {
    points.iter().map(|p| apply(t, p)).collect()
}

/// Inverse of a Hartley similarity (closed form, no general inversion).
pub fn inverse(t: &Matrix3<f64>) -> Matrix3<f64> {
    let s = t[(0, 0)];
    Matrix3::new(
        1.0 / s,
        0.0,
        -t[(0, 2)] / s,
        0.0,
        1.0 / s,
        -t[(1, 2)] / s,
        0.0,
        0.0,
        1.0,
    )
}

/// A fundamental matrix estimated between normalised points (x2n^T Fn x1n = 0, xn = T x) as a pixel
/// fundamental matrix: F = T2^T Fn T1.
pub fn denormalize_fundamental(
    f: &Matrix3<f64>,
    t1: &Matrix3<f64>,
    t2: &Matrix3<f64>,
) -> Matrix3<f64> {
    t2.transpose() * f * t1
}

/// A line l_n in normalised coordinates (l_n^T T x = 0) as a pixel line: T^T l_n.
pub fn denormalize_line(l: &Vector3<f64>, t: &Matrix3<f64>) -> Vector3<f64> {
    t.transpose() * l
}

/// A homogeneous point (e.g. an epipole) in normalised coordinates as a pixel point: T^-1 e.
pub fn denormalize_point(e: &Vector3<f64>, t: &Matrix3<f64>) -> Vector3<f64> {
    inverse(t) * e
}

/// Whether a point set (at least 2 points) is collinear to within a relative tolerance: the smaller
/// eigenvalue of its 2x2 scatter is negligible against the larger.
pub fn is_collinear(points: &[Vector2<f64>]) -> bool {
    let n = points.len() as f64;
    let c = points.iter().fold(Vector2::zeros(), |acc, p| acc + p) / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in points {
        let d = p - c;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
    }
    let trace = sxx + syy;
    let det = sxx * syy - sxy * sxy;
    // smaller eigenvalue / larger ~ det / trace^2 when small
    trace <= 0.0 || det <= 1e-12 * trace * trace
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points() -> Vec<Vector2<f64>> {
        vec![
            Vector2::new(10.0, 20.0),
            Vector2::new(300.0, 40.0),
            Vector2::new(120.0, 400.0),
            Vector2::new(600.0, 470.0),
        ]
    }

    #[test]
    fn normalised_points_have_zero_centroid_and_mean_distance_sqrt2() {
        let pts = points();
        let t = hartley(&pts).unwrap();
        let xn = apply_all(&t, &pts);
        let c: Vector3<f64> = xn.iter().sum::<Vector3<f64>>() / 4.0;
        assert!(c.x.abs() < 1e-12 && c.y.abs() < 1e-12);
        let md = xn.iter().map(|x| x.xy().norm()).sum::<f64>() / 4.0;
        assert!((md - 2f64.sqrt()).abs() < 1e-12);
        assert!((inverse(&t) * t - Matrix3::identity()).amax() < 1e-12);
    }

    #[test]
    fn identical_points_are_degenerate() {
        let pts = vec![Vector2::new(5.0, 5.0); 10];
        assert!(hartley(&pts).is_err());
        assert!(hartley(&[]).is_err());
    }

    #[test]
    fn fundamental_lines_and_points_map_back_consistently() {
        let pts = points();
        let t1 = hartley(&pts).unwrap();
        let t2 = hartley(&pts[1..]).unwrap();
        let fn_ = Matrix3::new(0.1, -0.4, 0.3, 0.2, 0.5, -0.1, -0.3, 0.2, 0.05);
        let f = denormalize_fundamental(&fn_, &t1, &t2);
        let (p1, p2) = (pts[0], pts[2]);
        let h = |p: Vector2<f64>| Vector3::new(p.x, p.y, 1.0);
        let direct = h(p2).dot(&(f * h(p1)));
        let normalised = apply(&t2, &p2).dot(&(fn_ * apply(&t1, &p1)));
        assert!((direct - normalised).abs() < 1e-12);
        let l = fn_ * apply(&t1, &p1);
        let lp = denormalize_line(&l, &t2);
        assert!((lp.dot(&h(p2)) - l.dot(&apply(&t2, &p2))).abs() < 1e-12);
        let e = Vector3::new(0.3, -0.2, 1.0);
        let ep = denormalize_point(&e, &t2);
        assert!((t2 * ep - e).amax() < 1e-12);
    }

    #[test]
    fn collinearity_is_detected() {
        let line: Vec<_> = (0..10)
            .map(|i| Vector2::new(i as f64, 2.0 * i as f64 + 1.0))
            .collect();
        assert!(is_collinear(&line));
        assert!(!is_collinear(&points()));
    }
}
