//! Stage 2 of the two-view pipeline, hypotheses in closed form (DESIGN.md §3 steps 2-7): the multibody
//! fundamental matrix from the embedded data, epipolar transfer, the multibody epipole factored into
//! the epipoles, and one F per motion from the points assigned to each; and the closed form of bodies
//! that only translate.

pub mod multibody;
pub mod segment;
pub mod translation;
