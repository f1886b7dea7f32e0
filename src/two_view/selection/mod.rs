//! Stage 3 of the two-view pipeline, n motions out of the hypotheses: the joint choices ([`choose`])
//! and the sampling starts they give ([`starts`]).

pub mod choose;
pub mod starts;
