//! Two perspective views of n rigid bodies moving independently in front of a static camera.

use crate::geometry::{canonical_matrix, fundamental::cross_matrix};
use nalgebra::{Matrix3, Rotation3, Unit, Vector2, Vector3};
use rand::{seq::SliceRandom, Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// What to generate. Image 640 x 480, principal point at its centre.
#[derive(Debug, Clone)]
pub struct SceneSpec {
    /// Number of independently moving bodies.
    pub motions: usize,
    /// Points on each body (total = motions x points_per_motion).
    pub points_per_motion: usize,
    /// Standard deviation of the Gaussian pixel noise added to both views.
    pub noise_px: f64,
    /// Focal length in pixels (500: wide camera, strong perspective; 900: narrow).
    pub focal_px: f64,
    /// Seed of every random choice.
    pub seed: u64,
}

impl Default for SceneSpec {
    fn default() -> Self {
        Self { motions: 2, points_per_motion: 100, noise_px: 0.0, focal_px: 500.0, seed: 0 }
    }
}

/// A generated scene: correspondences with their true labels (canonical: numbered by first
/// appearance) and the true pixel fundamental matrix of each motion (canonical form, in label order).
#[derive(Debug, Clone)]
pub struct Scene {
    /// Points in view 1, pixels.
    pub x1: Vec<Vector2<f64>>,
    /// Points in view 2, pixels.
    pub x2: Vec<Vector2<f64>>,
    /// True motion of every point, 0..n-1 by first appearance.
    pub labels: Vec<usize>,
    /// True F_i (x2^T F_i x1 = 0), unit norm, largest entry positive.
    pub fundamentals: Vec<Matrix3<f64>>,
}

impl Scene {
    /// Generate the scene a spec describes.
    pub fn generate(spec: &SceneSpec) -> Scene {
        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
        let k = Matrix3::new(spec.focal_px, 0.0, 320.0, 0.0, spec.focal_px, 240.0, 0.0, 0.0, 1.0);
        let k_inv = Matrix3::new(1.0 / spec.focal_px, 0.0, -320.0 / spec.focal_px, 0.0, 1.0 / spec.focal_px, -240.0 / spec.focal_px, 0.0, 0.0, 1.0);
        let noise = Normal::new(0.0, spec.noise_px.max(0.0)).unwrap_or_else(|_| Normal::new(0.0, 0.0).expect("zero sd"));
        let mut points = Vec::new();
        let mut fundamentals = Vec::new();
        for motion in 0..spec.motions {
            let (rotation, translation, center) = random_motion(&mut rng, &k_inv);
            fundamentals.push(k_inv.transpose() * cross_matrix(&translation) * rotation * k_inv);
            for _ in 0..spec.points_per_motion {
                let offset = Vector3::new(rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5), rng.gen_range(-1.5..1.5));
                let x = center + offset;
                let y = rotation * x + translation;
                let mut p1 = project(&k, &x);
                let mut p2 = project(&k, &y);
                if spec.noise_px > 0.0 {
                    p1 += Vector2::new(noise.sample(&mut rng), noise.sample(&mut rng));
                    p2 += Vector2::new(noise.sample(&mut rng), noise.sample(&mut rng));
                }
                points.push((p1, p2, motion));
            }
        }
        points.shuffle(&mut rng);
        // Canonical labels: motions numbered by first appearance.
        let mut remap = vec![usize::MAX; spec.motions];
        let mut next = 0;
        for (_, _, m) in &points {
            if remap[*m] == usize::MAX {
                remap[*m] = next;
                next += 1;
            }
        }
        let mut ordered = vec![Matrix3::zeros(); next];
        for (m, f) in fundamentals.iter().enumerate() {
            if remap[m] != usize::MAX {
                ordered[remap[m]] = canonical_matrix(f);
            }
        }
        Scene {
            x1: points.iter().map(|p| p.0).collect(),
            x2: points.iter().map(|p| p.1).collect(),
            labels: points.iter().map(|p| remap[p.2]).collect(),
            fundamentals: ordered,
        }
    }
}

/// A body (points in a cube of half-side 1.5 about its centre) centred in view at depth 4..8, and its
/// rigid motion X -> R X + t: a rotation of 6..17 degrees about its centre plus a translation of
/// 0.3..1 units.
fn random_motion(rng: &mut ChaCha8Rng, k_inv: &Matrix3<f64>) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    let pixel = Vector3::new(rng.gen_range(120.0..520.0), rng.gen_range(90.0..390.0), 1.0);
    let depth = rng.gen_range(4.0..8.0);
    let center = k_inv * pixel * depth;
    let axis = Unit::new_normalize(random_direction(rng));
    let rotation = Rotation3::from_axis_angle(&axis, rng.gen_range(0.1..0.3)).into_inner();
    let shift = random_direction(rng) * rng.gen_range(0.3..1.0);
    let translation = center + shift - rotation * center;
    (rotation, translation, center)
}

fn random_direction(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
        let n = v.norm();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

fn project(k: &Matrix3<f64>, x: &Vector3<f64>) -> Vector2<f64> {
    let p = k * x;
    Vector2::new(p.x / p.z, p.y / p.z)
}
