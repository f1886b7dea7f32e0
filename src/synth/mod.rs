//! Synthetic scenes with ground truth, for tests, benchmarks and the `synth` subcommand. Every scene is
//! a pure function of its spec (seeded ChaCha8 RNG).

mod multi_frame;
mod two_view;

pub use multi_frame::{MultiFrameScene, MultiFrameSpec};
pub use two_view::{Contaminated, Layout, OutlierKind, Scene, SceneSpec};

/// `[width, height]` in pixels of every synthetic image (principal point at its centre).
pub const IMAGE_SIZE: [f64; 2] = [640.0, 480.0];

/// The calibration matrix of every synthetic camera: focal length `focal_px`, square pixels, principal
/// point at the image centre.
pub fn intrinsics(focal_px: f64) -> nalgebra::Matrix3<f64> {
    let [w, h] = IMAGE_SIZE;
    nalgebra::Matrix3::new(
        focal_px,
        0.0,
        w / 2.0,
        0.0,
        focal_px,
        h / 2.0,
        0.0,
        0.0,
        1.0,
    )
}
