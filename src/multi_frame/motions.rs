//! The number of motions: checked when given; estimated when not by the drop of the per-motion rank-4
//! residual. For each candidate n the trajectories are segmented with the requested method and every
//! group is factorised (Sturm–Triggs); e(n) is the RMS relative rank-4 residual. n is the candidate with the
//! largest drop e(n-1) / e(n), if that drop is at least [`MIN_DROP`]; otherwise 1.

use super::{SolveError, MAX_MOTIONS, MIN_POINTS_PER_MOTION};

/// Smallest residual drop that justifies one more motion.
pub const MIN_DROP: f64 = 2.0;
/// Residuals below this count as exact (avoids dividing rounding noise by rounding noise).
const EXACT: f64 = 1e-12;

/// The residual of one candidate n.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionScore {
    /// Candidate n.
    pub motions: usize,
    /// RMS relative rank-4 residual of the n-motion segmentation.
    pub residual: f64,
}

/// How n was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionEvidence {
    /// The chosen n.
    pub motions: usize,
    /// True when n was estimated (not given).
    pub estimated: bool,
    /// One entry per candidate examined (empty when n was given).
    pub scores: Vec<MotionScore>,
}

/// Check a given n against the number of points.
pub fn given(n: usize, points: usize) -> Result<MotionEvidence, SolveError> {
    SolveError::check_range("motions", n, 1, MAX_MOTIONS)?;
    check_points(n, points)?;
    Ok(MotionEvidence {
        motions: n,
        estimated: false,
        scores: Vec::new(),
    })
}

/// Estimate n in 1..=max_motions (capped by the points): `residual(n)` gives e(n).
pub fn estimate(
    points: usize,
    max_motions: usize,
    mut residual: impl FnMut(usize) -> Result<f64, SolveError>,
) -> Result<MotionEvidence, SolveError> {
    check_points(1, points)?;
    let max = max_motions
        .clamp(1, MAX_MOTIONS)
        .min(points / MIN_POINTS_PER_MOTION);
    let mut scores = Vec::with_capacity(max);
    for n in 1..=max {
        scores.push(MotionScore {
            motions: n,
            residual: residual(n)?,
        });
        if scores[n - 1].residual < EXACT {
            break;
        }
    }
    let drop = |s: &[MotionScore]| s[0].residual.max(EXACT) / s[1].residual.max(EXACT);
    let motions = scores
        .windows(2)
        .filter(|w| drop(w) >= MIN_DROP)
        .max_by(|a, b| drop(a).total_cmp(&drop(b)))
        .map_or(1, |w| w[1].motions);
    Ok(MotionEvidence {
        motions,
        estimated: true,
        scores,
    })
}

fn check_points(n: usize, points: usize) -> Result<(), SolveError> {
    let needed = n * MIN_POINTS_PER_MOTION;
    if points < needed {
        return Err(SolveError::TooFewPoints {
            motions: n,
            needed,
            got: points,
            path: "frames",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn picks_the_largest_drop() {
        let pick = |e: Vec<f64>| estimate(100, e.len(), |n| Ok(e[n - 1])).unwrap().motions;
        assert_eq!(pick(vec![0.3, 0.2, 0.19, 0.18]), 1);
        assert_eq!(pick(vec![0.3, 0.01, 0.009, 0.008]), 2);
        assert_eq!(pick(vec![0.3, 0.1, 1e-15]), 3);
        assert!(matches!(
            estimate(3, 4, |_| Ok(1.0)),
            Err(SolveError::TooFewPoints { .. })
        ));
        assert!(given(6, 100).is_err() && given(0, 100).is_err() && given(3, 14).is_err());
    }
}
