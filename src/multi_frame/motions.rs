//! The number of motions: checked when given; estimated when not, by the largest eigengap of the
//! normalised LSA affinity of the trajectory matrix (projected to 4 max_motions dimensions).

use super::{lsa, spectral, MultiFrameOptions, SolveError, MAX_MOTIONS, MIN_POINTS_PER_MOTION};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// How n was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionEvidence {
    /// The chosen n.
    pub motions: usize,
    /// True when n was estimated (not given).
    pub estimated: bool,
    /// Largest eigenvalues of D^-1/2 A D^-1/2 (descending, max_motions + 1 of them) when estimated.
    pub eigenvalues: Vec<f64>,
}

/// Check the given n against the points, or estimate it in 1..=max_motions (capped by the points).
pub fn choose(points: usize, trajectories: &DMatrix<f64>, options: &MultiFrameOptions) -> Result<MotionEvidence, SolveError> {
    if let Some(n) = options.motions {
        if n == 0 || n > MAX_MOTIONS {
            return Err(SolveError::InvalidInput {
                message: format!("motions must be between 1 and {MAX_MOTIONS}, got {n}"),
                path: Some("motions".into()),
            });
        }
        check_points(n, points)?;
        return Ok(MotionEvidence { motions: n, estimated: false, eigenvalues: Vec::new() });
    }
    check_points(1, points)?;
    let max = options.max_motions.clamp(1, MAX_MOTIONS).min(points / MIN_POINTS_PER_MOTION);
    if max == 1 {
        return Ok(MotionEvidence { motions: 1, estimated: true, eigenvalues: Vec::new() });
    }
    let laplacian = spectral::normalized_affinity(&lsa::affinity(trajectories, lsa::DIMS_PER_MOTION * max));
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let (eigenvalues, _) = spectral::top_eigenpairs(&laplacian, max + 1, &mut rng);
    let motions = (1..=max)
        .max_by(|&a, &b| gap(&eigenvalues, a).total_cmp(&gap(&eigenvalues, b)).then(b.cmp(&a)))
        .unwrap_or(1);
    Ok(MotionEvidence { motions, estimated: true, eigenvalues })
}

/// lambda_k - lambda_{k+1} (1-based k); 0 past the end.
fn gap(values: &[f64], k: usize) -> f64 {
    match (values.get(k - 1), values.get(k)) {
        (Some(a), Some(b)) => a - b,
        _ => 0.0,
    }
}

fn check_points(n: usize, points: usize) -> Result<(), SolveError> {
    let needed = n * MIN_POINTS_PER_MOTION;
    if points < needed {
        return Err(SolveError::TooFewPoints { motions: n, needed, got: points });
    }
    Ok(())
}
