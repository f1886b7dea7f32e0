//! What `multibody eval DIR` runs on each sequence: a named way to label it, made by the two-view or the
//! multi-frame evaluation and run by the dataset loop.

use multibody::eval;

/// Labels (-1: outlier) of every trajectory of a sequence, with the number of motions given (Some)
/// or estimated (None), or why there are none.
pub type SolveSequence = dyn Fn(&eval::Sequence, Option<usize>) -> Result<Vec<i64>, String>;

/// A named way to label one sequence.
pub struct Solver {
    /// What the table header says.
    pub name: String,
    /// Labels (-1: outlier) of every trajectory, or why there are none.
    pub solve: Box<SolveSequence>,
}
