//! Synthetic scenes with ground truth, for tests, benchmarks and the `synth` subcommand. Every scene is
//! a pure function of its spec (seeded ChaCha8 RNG).

mod two_view;

pub use two_view::{Contaminated, Scene, SceneSpec};
