//! `multibody synth multi-frame ...`: a synthetic perspective multi-frame request with ground truth.

use multibody::api::multi_frame::{MethodDto, MultiFrameRequest};
use multibody::eval::{switched, tracked, Sequence, OUTLIER};
use multibody::synth::{MultiFrameScene, MultiFrameSpec, IMAGE_SIZE};
use std::process::ExitCode;

/// Arguments of `synth multi-frame`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Motions, noise, seed, focal length.
    #[command(flatten)]
    scene: super::scene_args::SceneArgs,
    /// Points per motion.
    #[arg(long, default_value_t = 60)]
    points: usize,
    /// Number of frames.
    #[arg(long, default_value_t = 8)]
    frames: usize,
    /// Method written into the request (default: the service's default).
    #[arg(long, value_enum, default_value_t = MethodDto::FusedLsa)]
    method: MethodDto,
    /// Remove about this fraction (0..1) of the entries with the seeded simulated tracker of `eval
    /// --missing` (each track seen on one run of frames; the scene's seed); removed entries are null.
    #[arg(long, default_value_t = 0.0)]
    missing: f64,
    /// Make about this fraction (0..1) of the tracks wrong with the tracker jumps of `eval
    /// --switched` (the scene's seed); their true label is -1.
    #[arg(long, default_value_t = 0.0)]
    switched: f64,
    /// Write the ground truth (labels, depths) to this file.
    #[arg(long)]
    truth: Option<String>,
}

/// Print the request; optionally write the truth.
pub fn run(a: Args) -> ExitCode {
    if let Err(e) = a.scene.check() {
        eprintln!("{e}");
        return ExitCode::from(2);
    }
    if a.frames < 2 {
        eprintln!("need frames >= 2");
        return ExitCode::from(2);
    }
    if !(0.0..1.0).contains(&a.missing) || !(0.0..1.0).contains(&a.switched) {
        eprintln!("need 0 <= missing < 1 and 0 <= switched < 1");
        return ExitCode::from(2);
    }
    let c = &a.scene;
    let spec = MultiFrameSpec {
        motions: c.motions,
        points_per_motion: a.points,
        frames: a.frames,
        noise_px: c.noise,
        focal_px: c.focal,
        seed: c.seed,
    };
    let scene = MultiFrameScene::generate(&spec);
    let sequence = Sequence {
        name: String::new(),
        category: String::new(),
        motions: c.motions,
        frames: scene.frames.clone(),
        visible: None,
        labels: scene.labels.clone(),
    };
    let seen = switched(&tracked(&sequence, a.missing, c.seed), a.switched, c.seed);
    let labels: Vec<i64> = seen
        .labels
        .iter()
        .map(|&l| if l == OUTLIER { -1 } else { l as i64 })
        .collect();
    let request = MultiFrameRequest {
        frames: seen
            .tracks()
            .frames
            .iter()
            .map(|f| f.iter().map(|x| x.map(|p| [p.x, p.y])).collect())
            .collect(),
        motions: c.give_motions.then_some(c.motions),
        method: Some(a.method),
        options: Default::default(),
        image_size: Some(IMAGE_SIZE),
    };
    if let Some(path) = &a.truth {
        let truth = serde_json::json!({ "labels": labels, "depths": scene.depths });
        if let Err(e) = std::fs::write(path, truth.to_string()) {
            eprintln!("cannot write {path}: {e}");
            return ExitCode::FAILURE;
        }
    }
    super::print_json(&request)
}
