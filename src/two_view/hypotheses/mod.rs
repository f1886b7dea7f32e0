//! Stage 2 of the two-view pipeline, robust hypotheses with no assumption on where the bodies lie in
//! the images: local samples ([`local`]: points of one rigid body usually cluster in the images, so an
//! 8-point fit to a small joint-space neighbourhood is usually a fit to one motion), global minimal
//! samples in a sequential a-contrario RANSAC ([`peel`]), and the search that runs both once for every
//! candidate n ([`search`]). The minimal and non-minimal solvers are any
//! [`Estimator`](crate::geometry::estimator::Estimator).

pub mod local;
pub mod peel;
pub mod search;
