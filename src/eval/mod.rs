//! Evaluation on motion-segmentation data sets (DESIGN.md §5): loading the JSON sequences
//! ([`dataset`]), making them harder ([`corrupt`]: missing entries, wrong tracks, re-paired matches),
//! and the misclassification metric and benchmark tables ([`metrics`]).

pub mod corrupt;
pub mod dataset;
pub mod metrics;

pub use corrupt::{first_last_pair, missing_fraction, repaired, switched, tracked};
pub use dataset::{load_dir, load_sequence, LoadError, Sequence, OUTLIER};
pub use metrics::{
    best_f_error_px, distinct_motions, format_estimate_cost, format_motion_counts, format_table,
    format_weak_motions, misclassification, truth_classes, OutlierCounts, SequenceResult,
};
