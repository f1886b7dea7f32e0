//! `multibody synth multi-frame ...`: a synthetic perspective multi-frame request with ground truth.

use multibody::api::multi_frame::MultiFrameRequest;
use multibody::multi_frame::Method;
use multibody::synth::{MultiFrameScene, MultiFrameSpec, IMAGE_SIZE};
use std::process::ExitCode;

/// Arguments of `synth multi-frame`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Number of motions.
    #[arg(long, default_value_t = 2)]
    motions: usize,
    /// Points per motion.
    #[arg(long, default_value_t = 60)]
    points: usize,
    /// Number of frames.
    #[arg(long, default_value_t = 8)]
    frames: usize,
    /// Gaussian pixel noise (standard deviation).
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Focal length in pixels.
    #[arg(long, default_value_t = 500.0)]
    focal: f64,
    /// Method written into the request.
    #[arg(long, default_value = "seginit-lsa")]
    method: String,
    /// Include `motions` in the request (otherwise the solver estimates it).
    #[arg(long)]
    give_motions: bool,
    /// Write the ground truth (labels, depths) to this file.
    #[arg(long)]
    truth: Option<String>,
}

/// Print the request; optionally write the truth.
pub fn run(a: Args) -> ExitCode {
    let Some(method) = Method::from_name(&a.method) else {
        eprintln!("unknown method {:?}", a.method);
        return ExitCode::from(2);
    };
    if a.motions == 0 || a.frames < 2 || !a.noise.is_finite() || a.noise < 0.0 || !(a.focal > 0.0) {
        eprintln!("need motions >= 1, frames >= 2, noise >= 0 and focal > 0");
        return ExitCode::from(2);
    }
    let spec = MultiFrameSpec {
        motions: a.motions,
        points_per_motion: a.points,
        frames: a.frames,
        noise_px: a.noise,
        focal_px: a.focal,
        seed: a.seed,
    };
    let scene = MultiFrameScene::generate(&spec);
    let request = MultiFrameRequest {
        frames: scene
            .frames
            .iter()
            .map(|f| f.iter().map(|p| Some([p.x, p.y])).collect())
            .collect(),
        motions: a.give_motions.then_some(a.motions),
        method: Some(method),
        options: Default::default(),
        image_size: Some(IMAGE_SIZE),
    };
    if let Some(path) = &a.truth {
        let truth = serde_json::json!({ "labels": scene.labels, "depths": scene.depths });
        if let Err(e) = std::fs::write(path, truth.to_string()) {
            eprintln!("cannot write {path}: {e}");
            return ExitCode::FAILURE;
        }
    }
    super::print_json(&request)
}
