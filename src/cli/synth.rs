//! `multibody synth ...`: synthetic requests with ground truth.

use super::scene_args::SceneArgs;
use multibody::api::two_view::{rows3, Intrinsics, TwoViewRequest};
use multibody::synth::{Contaminated, Layout, OutlierKind, SceneSpec, IMAGE_SIZE};
use std::process::ExitCode;

/// Which kind of scene.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Two views of n rigid bodies in front of a static camera (640 x 480 image).
    TwoView(TwoViewArgs),
    /// F frames of n rigid bodies in front of a static camera (640 x 480 image, strong perspective).
    MultiFrame(super::synth_multi_frame::Args),
}

/// Arguments of `synth two-view`.
#[derive(Debug, clap::Args)]
pub struct TwoViewArgs {
    /// Motions, noise, seed, focal length.
    #[command(flatten)]
    scene: SceneArgs,
    /// Total number of points (split evenly over the motions; `--sizes` sets each body's instead).
    #[arg(long, default_value_t = 300)]
    points: usize,
    /// Include the camera intrinsics in the request (calibrated mode).
    #[arg(long)]
    intrinsics: bool,
    /// Write the ground truth (labels, -1 for wrong matches; pixel fundamental and essential
    /// matrices) to this file.
    #[arg(long)]
    truth: Option<String>,
    /// Where the bodies lie: each in its own image region, or all spanning the whole image.
    #[arg(long, value_enum, default_value_t = LayoutArg::Regions)]
    layout: LayoutArg,
    /// Fraction (0..0.95) of all correspondences that are wrong matches, each joining the view-1 point
    /// of one scene point with the view-2 point of another (the scene then has about
    /// points / (1 - outliers) points, a random fraction of them re-paired among themselves).
    #[arg(long, default_value_t = 0.0)]
    outliers: f64,
    /// Points on each body, comma separated (e.g. `150,150,20`: bodies of different sizes); overrides
    /// `--points` and must have one entry per motion.
    #[arg(long, value_delimiter = ',')]
    sizes: Vec<usize>,
    /// Bodies 0 and 1 move alike: body 1 moves as body 0 does, then turns by this many degrees about
    /// its centre and shifts by as many hundredths of a scene unit (0: independent motions).
    #[arg(long, default_value_t = 0.0)]
    alike: f64,
    /// Every body only translates (no rotation; F_i = [e_i]x).
    #[arg(long)]
    translating: bool,
}

/// `--layout` of the synthetic scenes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LayoutArg {
    /// Each body in its own cell of a grid over the image.
    Regions,
    /// Every body spans the whole image (points of different motions interleaved).
    Interleaved,
}

impl From<LayoutArg> for Layout {
    fn from(a: LayoutArg) -> Self {
        match a {
            LayoutArg::Regions => Layout::Regions,
            LayoutArg::Interleaved => Layout::Interleaved,
        }
    }
}

/// Print the request; optionally write the truth.
pub fn run(cmd: Command) -> ExitCode {
    match cmd {
        Command::TwoView(a) => two_view(a),
        Command::MultiFrame(a) => super::synth_multi_frame::run(a),
    }
}

fn two_view(a: TwoViewArgs) -> ExitCode {
    if let Err(e) = a.scene.check() {
        eprintln!("{e}");
        return ExitCode::from(2);
    }
    let c = &a.scene;
    let spec = SceneSpec {
        motions: c.motions,
        points_per_motion: a.points / c.motions,
        noise_px: c.noise,
        focal_px: c.focal,
        seed: c.seed,
        layout: a.layout.into(),
        body_points: a.sizes.clone(),
        alike_deg: a.alike,
        translating: a.translating,
    };
    if !(0.0..=0.95).contains(&a.outliers) {
        eprintln!("need 0 <= outliers <= 0.95");
        return ExitCode::from(2);
    }
    if !a.sizes.is_empty() && a.sizes.len() != c.motions {
        eprintln!("need one --sizes entry per motion ({} motions)", c.motions);
        return ExitCode::from(2);
    }
    if !(a.alike.is_finite() && (0.0..=90.0).contains(&a.alike)) || (a.alike > 0.0 && c.motions < 2)
    {
        eprintln!("need 0 <= alike <= 90 degrees, and at least 2 motions when it is positive");
        return ExitCode::from(2);
    }
    let data = Contaminated::generate(&spec, a.outliers, OutlierKind::Repaired);
    let scene = &data.scene;
    let request = TwoViewRequest {
        x1: data.x1.iter().map(|p| [p.x, p.y]).collect(),
        x2: data.x2.iter().map(|p| [p.x, p.y]).collect(),
        motions: c.give_motions.then_some(c.motions),
        options: Default::default(),
        intrinsics: a.intrinsics.then(|| Intrinsics {
            k1: rows3(&scene.intrinsics),
            k2: rows3(&scene.intrinsics),
        }),
        image_sizes: Some([IMAGE_SIZE; 2]),
    };
    if let Some(path) = &a.truth {
        let truth = serde_json::json!({
            "labels": data.truth(),
            "fundamental_matrices": scene.fundamentals.iter().map(rows3).collect::<Vec<_>>(),
            "essential_matrices": scene.essentials().iter().map(rows3).collect::<Vec<_>>(),
        });
        if let Err(e) = std::fs::write(path, truth.to_string()) {
            eprintln!("cannot write {path}: {e}");
            return ExitCode::FAILURE;
        }
    }
    super::print_json(&request)
}
