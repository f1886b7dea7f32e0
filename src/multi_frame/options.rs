//! Multi-frame options: the methods (the perspective alternation's four variants, the affine
//! baselines, `pairwise`, `siminit-lsa` and the default `fused-lsa`) and the solver's settings with
//! their documented defaults.

use crate::deadline::Deadline;
use crate::labels::DEFAULT_MAX_MOTIONS;

/// Default cap on alternation rounds.
pub const DEFAULT_MAX_ITERATIONS: usize = 20;

/// Segmentation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// Affine GPCA of the 2F x P trajectory matrix.
    Gpca,
    /// Affine LSA of the 2F x P trajectory matrix.
    Lsa,
    /// Perspective alternation with GPCA, started from W(lambda = 1).
    DepthinitGpca,
    /// Perspective alternation with LSA, started from W(lambda = 1).
    DepthinitLsa,
    /// Perspective alternation with GPCA, started from the affine GPCA segmentation.
    SeginitGpca,
    /// Perspective alternation with LSA, started from the affine LSA segmentation.
    SeginitLsa,
    /// Two-view fits over frame pairs fused into one affinity, then spectral clustering: works on
    /// observed entries only, so tracks may have missing entries (`pairwise.rs`); n must be given.
    Pairwise,
    /// Perspective alternation with LSA, started from the shape-interaction segmentation of the affine
    /// trajectory matrix (`interaction.rs`), keeping a round only while it lowers the rank-4 residual.
    SiminitLsa,
    /// For tracks with missing entries: the perspective LSA affinity of `seginit-lsa` on the tracks
    /// filled in from their image neighbours, times the `pairwise` affinity and the preference
    /// affinity of F hypotheses over frame pairs, clustered spectrally (`fused.rs`); when n is not given,
    /// it is chosen by how the fused affinity splits and whether the motions explain each other's
    /// tracks (`motions.rs`). The default, for complete trajectories too: the most
    /// accurate method on every data set measured (BENCHMARKS.md), at 3-5 times the cost of
    /// `seginit-lsa`.
    #[default]
    FusedLsa,
}

/// Which subspace segmenter a method uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Segmenter {
    Gpca,
    Lsa,
}

impl Method {
    /// The methods for complete trajectories, baselines first (see also [`Method::INCOMPLETE`]).
    pub const ALL: [Method; 7] = [
        Method::Gpca,
        Method::Lsa,
        Method::DepthinitGpca,
        Method::DepthinitLsa,
        Method::SeginitGpca,
        Method::SeginitLsa,
        Method::SiminitLsa,
    ];

    /// The methods compared on complete trajectories (the synthetic sweep, the Hopkins155 fixtures):
    /// [`Method::ALL`] and `fused-lsa`, the default.
    pub const COMPARED: [Method; 8] = {
        let mut out = [Method::FusedLsa; 8];
        let mut i = 0;
        while i < Method::ALL.len() {
            out[i] = Method::ALL[i];
            i += 1;
        }
        out
    };

    /// The methods that also take trajectories with missing entries.
    pub const INCOMPLETE: [Method; 2] = [Method::Pairwise, Method::FusedLsa];

    /// True for the two affine baselines (no depths are estimated).
    pub fn is_affine(self) -> bool {
        matches!(self, Method::Gpca | Method::Lsa)
    }

    /// True for the methods that need complete trajectories (no missing entries).
    pub fn needs_complete_tracks(self) -> bool {
        !Method::INCOMPLETE.contains(&self)
    }

    /// True when a round is kept only if it lowers the alternation's objective (else the loop stops).
    pub(crate) fn descends(self) -> bool {
        self == Method::SiminitLsa
    }

    pub(crate) fn segmenter(self) -> Segmenter {
        match self {
            Method::Gpca | Method::DepthinitGpca | Method::SeginitGpca => Segmenter::Gpca,
            _ => Segmenter::Lsa,
        }
    }
}

/// Solver settings.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiFrameOptions {
    /// The number of motions, when known.
    pub motions: Option<usize>,
    /// Largest n tried when `motions` is None.
    pub max_motions: usize,
    /// Segmentation method.
    pub method: Method,
    /// Alternation rounds at most (perspective methods).
    pub max_iterations: usize,
    /// Return the projective depths.
    pub return_depths: bool,
    /// Mark the trajectories that no motion explains as outliers ([`outliers`]); not for `pairwise`.
    pub reject_outliers: bool,
    /// Seed of the k-means++ restarts and the Krylov start blocks.
    pub seed: u64,
    /// Cooperative compute deadline.
    pub deadline: Deadline,
}

impl Default for MultiFrameOptions {
    fn default() -> Self {
        Self {
            motions: None,
            max_motions: DEFAULT_MAX_MOTIONS,
            method: Method::default(),
            max_iterations: DEFAULT_MAX_ITERATIONS,
            return_depths: false,
            reject_outliers: false,
            seed: 0,
            deadline: Deadline::none(),
        }
    }
}
