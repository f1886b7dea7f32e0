//! Stage 5 of the two-view pipeline, labelling by fixed motions: each motion's inlier-outlier mixture
//! ([`inliers`]) and thresholds ([`thresholds`]), the spatial prior ([`smooth`]), and the labels they
//! give together ([`label`]).

pub mod exp_integral;
pub mod inliers;
pub mod label;
pub mod smooth;
pub mod thresholds;
