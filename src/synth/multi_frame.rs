//! F perspective frames of n rigid bodies moving independently (constant angular and linear velocity)
//! in front of a static camera, close enough for strong perspective.

use nalgebra::{Matrix3, Rotation3, Unit, Vector2, Vector3};
use rand::{seq::SliceRandom, Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// What to generate. Image 640 x 480, principal point at its centre.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiFrameSpec {
    /// Number of independently moving bodies.
    pub motions: usize,
    /// Points on each body.
    pub points_per_motion: usize,
    /// Number of frames (>= 2).
    pub frames: usize,
    /// Standard deviation of the Gaussian pixel noise added to every coordinate.
    pub noise_px: f64,
    /// Focal length in pixels (500: wide camera, strong perspective).
    pub focal_px: f64,
    /// Seed of every random choice.
    pub seed: u64,
}

impl Default for MultiFrameSpec {
    fn default() -> Self {
        Self {
            motions: 2,
            points_per_motion: 60,
            frames: 8,
            noise_px: 0.0,
            focal_px: 500.0,
            seed: 0,
        }
    }
}

/// A generated sequence: trajectories with their true labels (numbered by first appearance) and true
/// depths (camera-frame Z, so Z_fp (x, y, 1)^T = K X_fp).
#[derive(Debug, Clone, PartialEq)]
pub struct MultiFrameScene {
    /// `frames[f][p]`, pixels.
    pub frames: Vec<Vec<Vector2<f64>>>,
    /// True motion of every point, 0..n-1 by first appearance.
    pub labels: Vec<usize>,
    /// True depth of every point in every frame (frames x points).
    pub depths: Vec<Vec<f64>>,
}

/// One body: centre, angular velocity (axis-angle per frame) and velocity (per frame).
struct Body {
    centre: Vector3<f64>,
    spin: Vector3<f64>,
    velocity: Vector3<f64>,
}

impl MultiFrameScene {
    /// Generate the sequence a spec describes. Bodies are 2 x 2 x 2 cubes of points at depth 4..6
    /// turning 2..5 degrees and moving 0.05..0.15 units per frame.
    pub fn generate(spec: &MultiFrameSpec) -> MultiFrameScene {
        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
        let k = super::intrinsics(spec.focal_px);
        let k_inv = k.try_inverse().unwrap_or_else(Matrix3::identity);
        let noise = Normal::new(0.0, spec.noise_px.max(0.0)).ok();
        let mut tracks = Vec::new();
        for motion in 0..spec.motions {
            let body = random_body(&mut rng, &k_inv);
            for _ in 0..spec.points_per_motion {
                let offset = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0));
                let track: Vec<(Vector2<f64>, f64)> = (0..spec.frames)
                    .map(|f| {
                        let x = position(&body, &offset, f as f64);
                        let p = k * x;
                        let mut pixel = Vector2::new(p.x / p.z, p.y / p.z);
                        if let Some(n) = noise.filter(|_| spec.noise_px > 0.0) {
                            pixel += Vector2::new(n.sample(&mut rng), n.sample(&mut rng));
                        }
                        (pixel, x.z)
                    })
                    .collect();
                tracks.push((track, motion));
            }
        }
        tracks.shuffle(&mut rng);
        let raw: Vec<usize> = tracks.iter().map(|t| t.1).collect();
        MultiFrameScene {
            frames: (0..spec.frames)
                .map(|f| tracks.iter().map(|t| t.0[f].0).collect())
                .collect(),
            labels: crate::labels::canonical(&raw),
            depths: (0..spec.frames)
                .map(|f| tracks.iter().map(|t| t.0[f].1).collect())
                .collect(),
        }
    }
}

fn position(body: &Body, offset: &Vector3<f64>, t: f64) -> Vector3<f64> {
    let rotation = Rotation3::new(body.spin * t);
    body.centre + body.velocity * t + rotation * offset
}

fn random_body(rng: &mut ChaCha8Rng, k_inv: &Matrix3<f64>) -> Body {
    let pixel = Vector3::new(
        rng.gen_range(160.0..480.0),
        rng.gen_range(120.0..360.0),
        1.0,
    );
    let centre = k_inv * pixel * rng.gen_range(4.0..6.0);
    let axis = Unit::new_normalize(random_direction(rng));
    let spin = axis.into_inner() * rng.gen_range(2.0f64..5.0).to_radians();
    let velocity = random_direction(rng) * rng.gen_range(0.05..0.15);
    Body {
        centre,
        spin,
        velocity,
    }
}

fn random_direction(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::from_fn(|_, _| rng.gen_range(-1.0..1.0));
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}
