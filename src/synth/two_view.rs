//! Two perspective views of n rigid bodies moving independently in front of a static camera, each body
//! filling its own region of the image or all of them spanning the whole image (interleaved), with
//! optional wrong matches.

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
    /// Points on each body (total = motions x points_per_motion), unless `body_points` is given.
    pub points_per_motion: usize,
    /// Points on body i, when the bodies differ in size (as many entries as `motions`; a missing
    /// entry is `points_per_motion`). Empty: every body has `points_per_motion`.
    pub body_points: Vec<usize>,
    /// Bodies 0 and 1 move alike when positive: body 1 moves as body 0 does, then by a further
    /// rotation of this many degrees about its own centre and a shift of the same number of
    /// hundredths of a scene unit (about 1 = two cars a few metres apart at nearly the same
    /// velocity). 0: every motion independent.
    pub alike_deg: f64,
    /// Standard deviation of the Gaussian pixel noise added to both views.
    pub noise_px: f64,
    /// Focal length in pixels (500: wide camera, strong perspective; 900: narrow).
    pub focal_px: f64,
    /// Seed of every random choice.
    pub seed: u64,
    /// Where each body's points lie in the image.
    pub layout: Layout,
    /// Every body only translates (no rotation): F_i = [e_i]x, with one epipole per motion, the same
    /// in both views (the closed form of [`crate::two_view::closed_form::translation`]).
    pub translating: bool,
}

/// Where the bodies' points lie in the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// Each body in its own cell of a grid over the image, as occlusion makes real bodies do.
    #[default]
    Regions,
    /// Every body spans the whole image: points of different motions interleaved everywhere.
    Interleaved,
}

/// How wrong matches are made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutlierKind {
    /// Both points drawn uniformly and independently in the two images.
    Uniform,
    /// A wrong match joins two real image points: the view-1 point of one scene point with the view-2
    /// point of another (as when a feature matcher pairs the wrong keypoints), each image point in one
    /// match only.
    #[default]
    Repaired,
}

impl Default for SceneSpec {
    fn default() -> Self {
        Self {
            motions: 2,
            points_per_motion: 100,
            noise_px: 0.0,
            focal_px: 500.0,
            seed: 0,
            layout: Layout::Regions,
            body_points: Vec::new(),
            alike_deg: 0.0,
            translating: false,
        }
    }
}

impl SceneSpec {
    /// Points on body `i`.
    pub fn points_of(&self, i: usize) -> usize {
        self.body_points
            .get(i)
            .copied()
            .unwrap_or(self.points_per_motion)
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
    /// Noise-free positions of the points in view 1 (x1 before the noise).
    pub clean1: Vec<Vector2<f64>>,
    /// Noise-free positions in view 2.
    pub clean2: Vec<Vector2<f64>>,
    /// True motion of every point, 0..n-1 by first appearance.
    pub labels: Vec<usize>,
    /// True F_i (x2^T F_i x1 = 0), unit norm, largest entry positive.
    pub fundamentals: Vec<Matrix3<f64>>,
    /// The camera's intrinsics K (both views).
    pub intrinsics: Matrix3<f64>,
}

impl Scene {
    /// True essential matrices K^T F_i K (canonical form, label order).
    pub fn essentials(&self) -> Vec<Matrix3<f64>> {
        self.fundamentals
            .iter()
            .map(|f| canonical_matrix(&(self.intrinsics.transpose() * f * self.intrinsics)))
            .collect()
    }

    /// Geometric error (px) of an estimate of motion `i`'s F: the RMS Sampson distance of that motion's
    /// noise-free correspondences under it (0 for the true F; meaningful where Frobenius distances of
    /// pixel matrices are dominated by a few large entries).
    pub fn f_error_px(&self, i: usize, f: &Matrix3<f64>) -> f64 {
        use crate::geometry::fundamental::{homogeneous, sampson_distance};
        let d: Vec<f64> = (0..self.labels.len())
            .filter(|&j| self.labels[j] == i)
            .map(|j| {
                sampson_distance(
                    f,
                    &homogeneous(&self.clean1[j]),
                    &homogeneous(&self.clean2[j]),
                )
                .powi(2)
            })
            .collect();
        (d.iter().sum::<f64>() / d.len().max(1) as f64).sqrt()
    }

    /// Generate the scene a spec describes.
    pub fn generate(spec: &SceneSpec) -> Scene {
        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
        let k = super::intrinsics(spec.focal_px);
        let k_inv = Matrix3::new(
            1.0 / spec.focal_px,
            0.0,
            -320.0 / spec.focal_px,
            0.0,
            1.0 / spec.focal_px,
            -240.0 / spec.focal_px,
            0.0,
            0.0,
            1.0,
        );
        let sd = if spec.noise_px.is_finite() {
            spec.noise_px.max(0.0)
        } else {
            0.0
        };
        let noise = Normal::new(0.0, sd).ok();
        let mut points = Vec::new();
        let mut fundamentals = Vec::new();
        let mut motions: Vec<(Matrix3<f64>, Vector3<f64>)> = Vec::new();
        for motion in 0..spec.motions {
            let cell = match spec.layout {
                Layout::Regions => image_cell(motion, spec.motions),
                Layout::Interleaved => image_cell(0, 1),
            };
            let depth = rng.gen_range(4.0..8.0);
            let center =
                k_inv * Vector3::new(0.5 * (cell.0 + cell.1), 0.5 * (cell.2 + cell.3), 1.0) * depth;
            let (mut rotation, mut translation) = if spec.translating {
                (
                    Matrix3::identity(),
                    random_direction(&mut rng) * rng.gen_range(0.3..1.0),
                )
            } else {
                random_motion(&mut rng, &center)
            };
            if motion == 1 && spec.alike_deg > 0.0 {
                (rotation, translation) = alike(&mut rng, &motions[0], &center, spec.alike_deg);
            }
            motions.push((rotation, translation));
            fundamentals.push(k_inv.transpose() * cross_matrix(&translation) * rotation * k_inv);
            for _ in 0..spec.points_of(motion) {
                let pixel = Vector3::new(
                    rng.gen_range(cell.0..cell.1),
                    rng.gen_range(cell.2..cell.3),
                    1.0,
                );
                let x = k_inv * pixel * (depth + rng.gen_range(-DEPTH_SPREAD..DEPTH_SPREAD));
                let y = rotation * x + translation;
                let (c1, c2) = (project(&k, &x), project(&k, &y));
                let (mut p1, mut p2) = (c1, c2);
                if let Some(noise) = noise.filter(|_| sd > 0.0) {
                    p1 += Vector2::new(noise.sample(&mut rng), noise.sample(&mut rng));
                    p2 += Vector2::new(noise.sample(&mut rng), noise.sample(&mut rng));
                }
                points.push((p1, p2, motion, c1, c2));
            }
        }
        points.shuffle(&mut rng);
        // Canonical labels: motions numbered by first appearance.
        let mut remap = vec![usize::MAX; spec.motions];
        let mut next = 0;
        for (_, _, m, _, _) in &points {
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
            clean1: points.iter().map(|p| p.3).collect(),
            clean2: points.iter().map(|p| p.4).collect(),
            labels: points.iter().map(|p| remap[p.2]).collect(),
            fundamentals: ordered,
            intrinsics: k,
        }
    }
}

/// Depth range (+-, scene units) of a body's points about its centre depth 4..8: strong perspective.
const DEPTH_SPREAD: f64 = 1.5;

/// Image region (u0, u1, v0, v1) of body `i` of `n`: the 640 x 480 image split into a grid of
/// ceil(sqrt n) columns, with a 20 px margin, so bodies occupy separate regions as occlusion makes them
/// do in real images.
fn image_cell(i: usize, n: usize) -> (f64, f64, f64, f64) {
    let cols = (1..=n).find(|c| c * c >= n).unwrap_or(1);
    let rows = n.div_ceil(cols);
    let (w, h) = (640.0 / cols as f64, 480.0 / rows as f64);
    let (c, r) = ((i % cols) as f64, (i / cols) as f64);
    (
        c * w + 20.0,
        (c + 1.0) * w - 20.0,
        r * h + 20.0,
        (r + 1.0) * h - 20.0,
    )
}

/// A rigid motion X -> R X + t of a body centred at `center`: a rotation of 6..17 degrees about the
/// centre plus a translation of 0.3..1 units.
fn random_motion(rng: &mut ChaCha8Rng, center: &Vector3<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let axis = Unit::new_normalize(random_direction(rng));
    let rotation = Rotation3::from_axis_angle(&axis, rng.gen_range(0.1..0.3)).into_inner();
    let shift = random_direction(rng) * rng.gen_range(0.3..1.0);
    (rotation, center + shift - rotation * center)
}

/// The motion of a body centred at `center` that moves as `first` does, then rotates by `deg` degrees
/// about a random axis through its centre and shifts by `deg` / 100 scene units in a random direction.
fn alike(
    rng: &mut ChaCha8Rng,
    first: &(Matrix3<f64>, Vector3<f64>),
    center: &Vector3<f64>,
    deg: f64,
) -> (Matrix3<f64>, Vector3<f64>) {
    let axis = Unit::new_normalize(random_direction(rng));
    let turn = Rotation3::from_axis_angle(&axis, deg.to_radians()).into_inner();
    let shift = random_direction(rng) * (deg / 100.0);
    // X -> turn (R X + t - c') + c' + shift, with c' where the centre lands under the first motion.
    let (r, t) = first;
    let moved = r * center + t;
    (turn * r, turn * (t - moved) + moved + shift)
}

fn random_direction(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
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

/// A scene with wrong matches appended (see [`OutlierKind`]).
#[derive(Debug, Clone)]
pub struct Contaminated {
    /// The clean scene (its points come first).
    pub scene: Scene,
    /// All points, view 1: the scene's, then the outliers.
    pub x1: Vec<Vector2<f64>>,
    /// All points, view 2.
    pub x2: Vec<Vector2<f64>>,
    /// True for the appended outliers.
    pub outlier: Vec<bool>,
}

impl Contaminated {
    /// The true label of every point: the scene's motion, -1 for a wrong match.
    pub fn truth(&self) -> Vec<i64> {
        (0..self.x1.len())
            .map(|j| {
                if self.outlier[j] {
                    -1
                } else {
                    self.scene.labels[j] as i64
                }
            })
            .collect()
    }

    /// Wrong matches of the given kind, `fraction` (0..0.95) of all points, with about
    /// [`SceneSpec::points_of`] correct ones on each body. Uniform: appended after the scene's points.
    /// Re-paired: the scene is generated with 1 / (1 - fraction) times the points, and a random
    /// `fraction` of them have their view-2 points re-paired among themselves (a cyclic shift over a
    /// random order, so none keeps its own and no image point is used twice); `scene` is then the
    /// whole scene, the re-paired points keeping their true motion and noise-free positions there.
    pub fn generate(spec: &SceneSpec, fraction: f64, kind: OutlierKind) -> Contaminated {
        let fraction = if fraction.is_finite() {
            fraction.clamp(0.0, 0.95)
        } else {
            0.0
        };
        match kind {
            OutlierKind::Uniform => Self::appended(spec, fraction),
            OutlierKind::Repaired => Self::repaired(spec, fraction),
        }
    }

    fn appended(spec: &SceneSpec, fraction: f64) -> Contaminated {
        let scene = Scene::generate(spec);
        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed ^ 0x0u64.wrapping_sub(1));
        let clean = scene.x1.len();
        let extra = (clean as f64 * fraction / (1.0 - fraction)).round() as usize;
        let (mut x1, mut x2) = (scene.x1.clone(), scene.x2.clone());
        let mut uniform = || Vector2::new(rng.gen_range(0.0..640.0), rng.gen_range(0.0..480.0));
        for _ in 0..extra {
            x1.push(uniform());
            x2.push(uniform());
        }
        let outlier = (0..clean + extra).map(|j| j >= clean).collect();
        Contaminated {
            scene,
            x1,
            x2,
            outlier,
        }
    }

    fn repaired(spec: &SceneSpec, fraction: f64) -> Contaminated {
        let scaled = |p: usize| (p as f64 / (1.0 - fraction)).round() as usize;
        let scene = Scene::generate(&SceneSpec {
            points_per_motion: scaled(spec.points_per_motion),
            body_points: spec.body_points.iter().map(|&p| scaled(p)).collect(),
            ..spec.clone()
        });
        let mut rng = ChaCha8Rng::seed_from_u64(spec.seed ^ 0x0u64.wrapping_sub(1));
        let total = scene.x1.len();
        let mut order: Vec<usize> = (0..total).collect();
        order.shuffle(&mut rng);
        let chosen = &order[..((total as f64 * fraction).round() as usize).min(total)];
        let (x1, mut x2) = (scene.x1.clone(), scene.x2.clone());
        let mut outlier = vec![false; total];
        if chosen.len() >= 2 {
            for (k, &j) in chosen.iter().enumerate() {
                x2[j] = scene.x2[chosen[(k + 1) % chosen.len()]];
                outlier[j] = true;
            }
        }
        Contaminated {
            scene,
            x1,
            x2,
            outlier,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::fundamental::{homogeneous, sampson_distance};

    fn spec(seed: u64) -> SceneSpec {
        SceneSpec {
            motions: 3,
            seed,
            ..SceneSpec::default()
        }
    }

    /// Median Sampson distance (px) of body `body`'s noise-free points under motion `motion`'s F.
    fn median_distance(s: &Scene, body: usize, motion: usize) -> f64 {
        let mut d: Vec<f64> = (0..s.labels.len())
            .filter(|&j| s.labels[j] == body)
            .map(|j| {
                sampson_distance(
                    &s.fundamentals[motion],
                    &homogeneous(&s.clean1[j]),
                    &homogeneous(&s.clean2[j]),
                )
            })
            .collect();
        crate::stats::upper_median(&mut d).unwrap()
    }

    /// The body (canonical label) of generated body `i`: bodies are numbered by first appearance.
    fn label_of(s: &Scene, spec: &SceneSpec, i: usize) -> usize {
        let sizes: Vec<usize> = (0..spec.motions)
            .map(|k| s.labels.iter().filter(|&&l| l == k).count())
            .collect();
        (0..spec.motions)
            .find(|&k| sizes[k] == spec.points_of(i))
            .unwrap()
    }

    #[test]
    fn equal_body_sizes_given_one_by_one_make_the_same_scene() {
        for seed in 0..3 {
            let a = Scene::generate(&spec(seed));
            let b = Scene::generate(&SceneSpec {
                body_points: vec![100; 3],
                ..spec(seed)
            });
            assert_eq!(a.x1, b.x1);
            assert_eq!(a.x2, b.x2);
            assert_eq!(a.fundamentals, b.fundamentals);
        }
    }

    #[test]
    fn bodies_have_the_sizes_asked_and_their_own_exact_motions() {
        let spec = SceneSpec {
            body_points: vec![150, 90, 30],
            ..spec(4)
        };
        let s = Scene::generate(&spec);
        let mut sizes: Vec<usize> = (0..3)
            .map(|k| s.labels.iter().filter(|&&l| l == k).count())
            .collect();
        sizes.sort_unstable();
        assert_eq!(sizes, [30, 90, 150]);
        for k in 0..3 {
            assert!(median_distance(&s, k, k) < 1e-9, "body {k}");
        }
        // Re-paired wrong matches on top keep each body's share: about 150 : 90 : 30 correct ones.
        let c = Contaminated::generate(&spec, 0.5, OutlierKind::Repaired);
        let truth = c.truth();
        let small = (0..3)
            .map(|k| truth.iter().filter(|&&l| l == k as i64).count())
            .min()
            .unwrap();
        assert!((20..=40).contains(&small), "smallest body {small}");
    }

    /// Bodies that move alike: body 1's points lie off body 0's F by a distance that grows with the
    /// extra turn, from a fraction of a pixel at 1 degree to pixels at 6; independent motions lie
    /// tens of pixels off.
    #[test]
    fn bodies_that_move_alike_are_close_but_distinct() {
        let mut last = 0.0;
        for deg in [1.0, 3.0, 6.0] {
            let spec = SceneSpec {
                alike_deg: deg,
                body_points: vec![100, 90, 80],
                ..spec(2)
            };
            let s = Scene::generate(&spec);
            let (b0, b1) = (label_of(&s, &spec, 0), label_of(&s, &spec, 1));
            let apart = median_distance(&s, b1, b0);
            assert!(median_distance(&s, b1, b1) < 1e-9);
            eprintln!("{deg} deg: {apart:.3} px");
            assert!(
                apart > 1.5 * last && apart > 0.1 && apart < 10.0,
                "{deg} deg: {apart} px"
            );
            last = apart;
        }
        let spec = SceneSpec {
            body_points: vec![100, 90, 80],
            ..spec(2)
        };
        let s = Scene::generate(&spec);
        let (b0, b1) = (label_of(&s, &spec, 0), label_of(&s, &spec, 1));
        assert!(median_distance(&s, b1, b0) > 10.0);
    }
}
