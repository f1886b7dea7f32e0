//! multibody: segment a dynamic scene into independently moving rigid bodies from point correspondences.
//!
//! Two solvers share the [`geometry`] toolbox: [`two_view`] (the multibody 8-point algorithm) and
//! `multi_frame` (projective factorisation of multiple rigid-body motions). [`api`] holds the JSON
//! request/response types and their validation, shared by the CLI and the HTTP [`server`]; [`plot`]
//! draws segmentations as SVG.

#![warn(missing_docs)]

pub mod api;
pub mod deadline;
pub mod eval;
pub mod geometry;
pub mod labels;
pub mod multi_frame;
pub mod parallel;
pub mod plot;
pub mod server;
pub mod solve_error;
pub mod stats;
pub mod synth;
pub mod two_view;
