//! The multibody 8-point pipeline: from correspondences in two views of n rigid bodies to n, one label
//! per point and one fundamental matrix per motion (DESIGN.md §3). The modules in the order a request
//! passes them; each imports only from those above it in this list, and from the shared ones.

// 1. Input checks and options, and the normalised data every stage reads.
pub mod input;
pub mod problem;

// Shared by the stages: the noise model, assignment by Sampson distance, the joint-space neighbours,
// each match's neighbourhood consensus, and the a-contrario significance of one F.
pub mod assign;
pub mod coherence;
pub mod contrario;
pub mod neighbours;
pub mod noise;

// 2. Hypotheses: the closed form (the multibody F and its factorisation into epipoles), local and
//    global samples.
pub mod closed_form;
pub mod hypotheses;

// 3. Selection of n motions among the hypotheses: the sampling starts.
pub mod selection;

// 4. Refinement of the multibody Sampson error on the manifold of fundamental matrices.
pub mod refine;

// 5. Labelling: thresholds, outliers, the spatial prior.
pub mod labelling;

// 6. The choice between starts, on the fit of one candidate n, and the starts that regroup the
//    chosen fit.
pub mod choice;
pub mod fit;
pub mod regroup;

// 7. The number of motions, then the calibrated refinement and the solution.
pub mod calibrated;
pub mod motions;
pub mod solution;

// 8. Large problems: the motions found on a sample, every match labelled at the end.
pub mod sampled;

// A solve warm-started from the labels of the same points elsewhere (the multi-frame solvers'
// neighbouring frame pairs).
pub mod warm;

// Bodies that only translate (`motion_model: translation`): the robust closed form, instead of
// stages 2-7.
pub mod translating;

// With n given, the translational fit instead of a general answer with a weak motion, when the data
// favour it.
pub mod translation_choice;

// The stages in order, and the translating solve when asked.
mod solve;

pub use crate::solve_error::SolveError;
pub use fit::Start;
pub use input::{
    points_needed, points_sampled, Init, MotionModel, Transfer, TwoViewInput, TwoViewOptions,
    DEFAULT_MAX_HYPOTHESES, DEFAULT_SMOOTHING,
};
pub use solution::{CandidateScore, Criterion, ModelSelection, TwoViewSolution};
pub use solve::solve;
