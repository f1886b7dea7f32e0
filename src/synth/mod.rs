//! Synthetic scenes with ground truth, for tests, benchmarks and the `synth` subcommand. Every scene is
//! a pure function of its spec (seeded ChaCha8 RNG).

mod multi_frame;
mod two_view;

pub use multi_frame::{MultiFrameScene, MultiFrameSpec};
pub use two_view::{Contaminated, Layout, OutlierKind, Scene, SceneSpec};

/// `[width, height]` in pixels of every synthetic image (principal point at its centre).
pub const IMAGE_SIZE: [f64; 2] = [640.0, 480.0];
