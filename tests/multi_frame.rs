//! The multi-frame solver on synthetic perspective scenes with known ground truth.

use multibody::api::multi_frame::MethodDto;
use multibody::eval::misclassification;
use multibody::geometry::{fundamental::sampson_distance, normalize};
use multibody::multi_frame::{self, sturm_triggs, Method, MultiFrameInput, MultiFrameOptions};
use multibody::synth::{MultiFrameScene, MultiFrameSpec};
use nalgebra::{Vector2, Vector3};

const PERSPECTIVE: [Method; 5] = [
    Method::DepthinitGpca,
    Method::DepthinitLsa,
    Method::SeginitGpca,
    Method::SeginitLsa,
    Method::SiminitLsa,
];

fn scene(motions: usize, noise_px: f64, seed: u64) -> MultiFrameScene {
    scene_with_frames(motions, noise_px, seed, 8)
}

fn scene_with_frames(motions: usize, noise_px: f64, seed: u64, frames: usize) -> MultiFrameScene {
    MultiFrameScene::generate(&MultiFrameSpec {
        motions,
        points_per_motion: 60,
        frames,
        noise_px,
        seed,
        ..MultiFrameSpec::default()
    })
}

fn solve(
    s: &MultiFrameScene,
    method: Method,
    motions: Option<usize>,
) -> multi_frame::MultiFrameSolution {
    let options = MultiFrameOptions {
        motions,
        method,
        return_depths: true,
        ..MultiFrameOptions::default()
    };
    multi_frame::solve(
        &MultiFrameInput {
            frames: s.frames.clone(),
        },
        &options,
    )
    .expect("solve")
}

fn homogeneous(p: &Vector2<f64>) -> Vector3<f64> {
    Vector3::new(p.x, p.y, 1.0)
}

#[test]
fn sturm_triggs_is_exact_on_noise_free_perspective_data() {
    for seed in 0..3 {
        let s = scene(1, 0.0, seed);
        let transforms: Vec<_> = s
            .frames
            .iter()
            .map(|f| normalize::hartley(f).unwrap())
            .collect();
        let points: Vec<Vec<Vector3<f64>>> = s
            .frames
            .iter()
            .zip(&transforms)
            .map(|(f, t)| normalize::apply_all(t, f))
            .collect();
        let fact =
            sturm_triggs::factorize(&points, &multibody::deadline::Deadline::none()).unwrap();
        assert!(
            fact.residual < 1e-9,
            "seed {seed}: residual {}",
            fact.residual
        );
        // Reprojection in pixels.
        for (f, frame) in s.frames.iter().enumerate() {
            let camera = normalize::inverse(&transforms[f]) * fact.cameras[f];
            for (p, x) in frame.iter().enumerate() {
                let y = camera * fact.structure.fixed_view::<4, 1>(0, p);
                let err = (Vector2::new(y.x / y.z, y.y / y.z) - x).norm();
                assert!(err < 1e-6, "seed {seed} frame {f} point {p}: {err} px");
            }
        }
        // Depths equal the true ones up to per-frame and per-point scale: the ratio matrix has rank 1.
        let ratio = |f: usize, p: usize| fact.depths[(f, p)] / s.depths[f][p];
        for f in 0..s.frames.len() {
            for p in 0..s.labels.len() {
                let cross = ratio(f, p) * ratio(0, 0) / (ratio(f, 0) * ratio(0, p));
                assert!(
                    (cross - 1.0).abs() < 1e-8,
                    "seed {seed} ({f}, {p}): {cross}"
                );
            }
        }
    }
}

#[test]
fn every_perspective_variant_labels_noise_free_scenes_exactly() {
    for motions in [2, 3] {
        for seed in 0..2 {
            let s = scene(motions, 0.0, 10 + seed);
            for method in PERSPECTIVE {
                let solution = solve(&s, method, Some(motions));
                assert_eq!(
                    solution.segmentation.labels,
                    s.labels,
                    "{} motions, seed {seed}, {}",
                    motions,
                    MethodDto::from(method).name()
                );
                // The GPCA variants may end on the best round plus K-subspaces polishing instead.
                if matches!(
                    method,
                    Method::DepthinitLsa | Method::SeginitLsa | Method::SiminitLsa
                ) {
                    assert!(
                        solution.segmentation.converged,
                        "{}",
                        MethodDto::from(method).name()
                    );
                }
                for d in &solution.details {
                    let residual = d.rank4_residual.expect("a factorisation");
                    assert!(
                        residual < 1e-9,
                        "{}: residual {residual}",
                        MethodDto::from(method).name()
                    );
                }
            }
        }
    }
}

#[test]
fn fundamental_matrices_from_the_cameras_fit_every_frame() {
    let s = scene(2, 0.0, 21);
    let solution = solve(&s, Method::SeginitLsa, Some(2));
    for (label, detail) in solution.details.iter().enumerate() {
        assert_eq!(detail.fundamentals.len(), s.frames.len() - 1);
        for (f, fm) in detail.fundamentals.iter().enumerate() {
            assert!((fm.norm() - 1.0).abs() < 1e-12);
            for p in (0..s.labels.len()).filter(|&p| s.labels[p] == label) {
                let d = sampson_distance(
                    fm,
                    &homogeneous(&s.frames[0][p]),
                    &homogeneous(&s.frames[f + 1][p]),
                );
                assert!(d < 1e-6, "motion {label} frame {} point {p}: {d} px", f + 1);
            }
        }
    }
    let depths = solution.depths.expect("depths were asked for");
    assert_eq!(depths.shape(), (s.frames.len(), s.labels.len()));
}

#[test]
fn noisy_scenes_are_segmented_within_tolerance() {
    // 1 px noise on a 640 x 480 image, 15 frames: at most 2% of the points mislabelled per scene.
    for motions in [2, 3] {
        for seed in 0..3 {
            let s = scene_with_frames(motions, 1.0, 30 + seed, 15);
            for method in [Method::SeginitLsa, Method::DepthinitLsa, Method::SiminitLsa] {
                let labels: Vec<i64> = solve(&s, method, Some(motions))
                    .segmentation
                    .labels
                    .iter()
                    .map(|&l| l as i64)
                    .collect();
                let err = misclassification(&labels, &s.labels);
                assert!(
                    err <= 0.02,
                    "{motions} motions seed {seed} {}: {err}",
                    MethodDto::from(method).name()
                );
            }
        }
    }
}

#[test]
fn the_number_of_motions_is_estimated_on_noise_free_scenes() {
    for (motions, method) in [1, 2, 3]
        .into_iter()
        .flat_map(|n| [(n, Method::SeginitLsa), (n, Method::FusedLsa)])
    {
        let s = scene(motions, 0.0, 40);
        let solution = solve(&s, method, None);
        assert!(solution.segmentation.evidence.estimated());
        assert_eq!(
            solution.segmentation.motions, motions,
            "evidence {:?}",
            solution.segmentation.evidence
        );
        assert_eq!(solution.segmentation.labels, s.labels);
    }
}

#[test]
fn the_number_of_motions_is_estimated_at_a_bounded_cost_on_noisy_scenes() {
    // fused-lsa without `motions`, 1 px noise, 15 frames, seeds 60..65. Measured: n right on 5, 5, 4
    // and 4 of 5 for n = 1..4, mean error 0, 0, 7.1 and 5.8 % (each miss one motion too few, 34 and
    // 27 %). Before a candidate with more motions could win on its residual drop (the eigengap
    // alone), n = 4 was right on 2 of 5 at 25.6 %.
    for (motions, bound) in [(1, 0.01), (2, 0.01), (3, 0.08), (4, 0.07)] {
        let (mut right, mut errors) = (0, Vec::new());
        for seed in 60..65 {
            let s = scene_with_frames(motions, 1.0, seed, 15);
            let solution = solve(&s, Method::FusedLsa, None);
            right += usize::from(solution.segmentation.motions == motions);
            errors.push(misclassification(
                &solution.segmentation.signed_labels(),
                &s.labels,
            ));
        }
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        assert!(right >= 4, "n={motions}: right on {right} of 5");
        assert!(mean <= bound, "n={motions}: mean error {mean} ({errors:?})");
    }
}

#[test]
fn solving_is_deterministic() {
    let s = scene(3, 0.5, 50);
    for method in [Method::SeginitLsa, Method::SiminitLsa] {
        assert_eq!(solve(&s, method, Some(3)), solve(&s, method, Some(3)));
    }
}

#[test]
fn the_default_on_too_few_tracks_for_two_view_fits_is_seginit_lsa() {
    // 2 x 7 tracks: no frame pair has the 16 that two-view fits of 2 motions need, so fused-lsa
    // answers with the segmentation of its seginit-lsa step (without the fallback it clustered an
    // all-zero affinity).
    let s = MultiFrameScene::generate(&MultiFrameSpec {
        motions: 2,
        points_per_motion: 7,
        frames: 8,
        seed: 2,
        ..MultiFrameSpec::default()
    });
    let fused = solve(&s, Method::default(), Some(2));
    let seginit = solve(&s, Method::SeginitLsa, Some(2));
    assert_eq!(fused.method, Method::FusedLsa);
    assert_eq!(
        fused.segmentation.labels, seginit.segmentation.labels,
        "fused-lsa falls back to its seginit-lsa step"
    );
}
