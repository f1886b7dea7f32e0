//! The flags every `multibody synth` scene takes (two-view and multi-frame).

/// The flags of every synthetic scene.
#[derive(Debug, clap::Args)]
pub struct SceneArgs {
    /// Number of motions.
    #[arg(long, default_value_t = 2)]
    pub motions: usize,
    /// Gaussian pixel noise (standard deviation).
    #[arg(long, default_value_t = 0.0)]
    pub noise: f64,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Focal length in pixels.
    #[arg(long, default_value_t = 500.0)]
    pub focal: f64,
    /// Include `motions` in the request (otherwise the solver estimates it).
    #[arg(long)]
    pub give_motions: bool,
}

impl SceneArgs {
    /// Why the flags describe no scene, if they do not.
    pub fn check(&self) -> Result<(), String> {
        if self.motions == 0 || !self.noise.is_finite() || self.noise < 0.0 || !(self.focal > 0.0) {
            return Err("need motions >= 1, noise >= 0 and focal > 0".into());
        }
        Ok(())
    }
}
