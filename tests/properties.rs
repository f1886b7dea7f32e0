//! Property tests of both solvers on synthetic scenes (proptest, fixed seed, no failure files):
//! relabelling under permutation, view swap, similarity invariance, and the invariants every answer
//! keeps (fuzz/src/invariants.rs: finite numbers, one label per point, unit-norm rank-2 F).

#[path = "../fuzz/src/invariants.rs"]
mod invariants;

use multibody::api::multi_frame::MultiFrameResponse;
use multibody::api::two_view::TwoViewResponse;
use multibody::multi_frame::{self, Method, MultiFrameInput, MultiFrameOptions};
use multibody::synth::{MultiFrameScene, MultiFrameSpec, Scene, SceneSpec};
use multibody::two_view::{self, Init, TwoViewInput, TwoViewOptions};
use nalgebra::{Matrix3, Vector2};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};

/// Few cases (CI time), always the same ones, nothing written to disk.
fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(20_240_601),
        ..Config::default()
    }
}

/// A two-view scene: 1 or 2 motions, 40..60 points each, up to `noise` px noise.
fn two_view_scene(noise: f64) -> impl Strategy<Value = Scene> {
    (1usize..=2, 40usize..=60, 0.0..=noise, any::<u64>()).prop_map(
        |(motions, points_per_motion, noise_px, seed)| {
            Scene::generate(&SceneSpec {
                motions,
                points_per_motion,
                noise_px,
                seed,
                ..SceneSpec::default()
            })
        },
    )
}

/// A multi-frame sequence: 1 or 2 motions, 20..30 points each, 5..8 frames, up to `noise` px noise.
fn multi_frame_scene(noise: f64) -> impl Strategy<Value = MultiFrameScene> {
    (
        1usize..=2,
        20usize..=30,
        5usize..=8,
        0.0..=noise,
        any::<u64>(),
    )
        .prop_map(|(motions, points_per_motion, frames, noise_px, seed)| {
            MultiFrameScene::generate(&MultiFrameSpec {
                motions,
                points_per_motion,
                frames,
                noise_px,
                seed,
                ..MultiFrameSpec::default()
            })
        })
}

/// Solve with n given (the properties are about the segmentation, not model selection) and outlier
/// rejection off (these noisy scenes have no outliers, and a point at an inlier threshold may fall
/// either side of it under a change of coordinates that moves the threshold at rounding level);
/// check the invariants of the answer.
fn solve_two_view(x1: &[Vector2<f64>], x2: &[Vector2<f64>], motions: usize) -> TwoViewResponse {
    solve_two_view_with(x1, x2, motions, Init::Auto)
}

/// [`solve_two_view`] from the given start. The sampling start compares the consensus of many
/// hypotheses, so under a change of coordinates a near tie (at rounding level) may pick another
/// hypothesis and end in another local optimum: the properties that assert agreement to 1e-6 under
/// such changes are stated for the closed-form start, whose path is one computation.
fn solve_two_view_with(
    x1: &[Vector2<f64>],
    x2: &[Vector2<f64>],
    motions: usize,
    init: Init,
) -> TwoViewResponse {
    let options = TwoViewOptions {
        motions: Some(motions),
        reject_outliers: false,
        init,
        ..TwoViewOptions::default()
    };
    let input = TwoViewInput {
        x1: x1.to_vec(),
        x2: x2.to_vec(),
    };
    let solution = two_view::solve(&input, &options).expect("a synthetic scene solves");
    let response = TwoViewResponse::from_solution(&solution, 0.0);
    invariants::check_two_view(&response, x1.len());
    response
}

fn solve_multi_frame(
    frames: &[Vec<Vector2<f64>>],
    motions: usize,
    method: Method,
) -> MultiFrameResponse {
    let options = MultiFrameOptions {
        motions: Some(motions),
        method,
        ..MultiFrameOptions::default()
    };
    let solution = multi_frame::solve(
        &MultiFrameInput {
            frames: frames.to_vec(),
        },
        &options,
    )
    .expect("a synthetic scene solves");
    let response = MultiFrameResponse::from_solution(&solution, 0.0);
    invariants::check_multi_frame(&response, frames[0].len());
    response
}

/// Labels renumbered by first appearance (-1, an outlier, stays -1): equal partitions, equal vectors.
fn canonical(labels: &[i64]) -> Vec<i64> {
    let mut seen = Vec::new();
    labels
        .iter()
        .map(|&l| {
            if l < 0 {
                return l;
            }
            let k = seen.iter().position(|&s| s == l).unwrap_or_else(|| {
                seen.push(l);
                seen.len() - 1
            });
            k as i64
        })
        .collect()
}

/// A permutation of 0..n from a seed (Fisher-Yates on a 64-bit LCG; deterministic).
fn permutation(n: usize, mut seed: u64) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        p.swap(i, (seed >> 33) as usize % (i + 1));
    }
    p
}

/// x -> s R(theta) x + t.
fn similarity(s: f64, theta: f64, t: [f64; 2]) -> impl Fn(&Vector2<f64>) -> Vector2<f64> {
    let (sin, cos) = theta.sin_cos();
    move |p| {
        Vector2::new(
            s * (cos * p.x - sin * p.y) + t[0],
            s * (sin * p.x + cos * p.y) + t[1],
        )
    }
}

fn matrix(rows: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| rows[r][c])
}

proptest! {
    #![proptest_config(config(32))]

    /// Permuting the correspondences permutes the labels (up to renumbering). The random choices are
    /// drawn in input order, so a point that two motions explain almost equally well (a tie) may go
    /// either way: asserted exactly at noise <= 0.2 px, where these scenes have no such ties (at 0.4 px
    /// one point in one of 30 scenes flipped).
    #[test]
    fn two_view_labels_follow_a_permutation(scene in two_view_scene(0.2), seed in any::<u64>()) {
        let n = scene.fundamentals.len();
        let base = solve_two_view(&scene.x1, &scene.x2, n);
        let p = permutation(scene.x1.len(), seed);
        let x1: Vec<_> = p.iter().map(|&i| scene.x1[i]).collect();
        let x2: Vec<_> = p.iter().map(|&i| scene.x2[i]).collect();
        let permuted = solve_two_view(&x1, &x2, n);
        let expected: Vec<i64> = p.iter().map(|&i| base.labels[i]).collect();
        prop_assert_eq!(canonical(&permuted.labels), canonical(&expected));
    }

    /// Swapping the views keeps the labels and transposes every F (x1^T F^T x2 = 0): the sampling
    /// start's path is symmetric in the views up to floating point, so the entries agree to 1e-6.
    /// Asserted for that start alone: the closed form labels by the view-2 epipoles, which is not
    /// symmetric in the views, so with `auto` the two starts can end in different optima of
    /// near-equal energy and the choice between them go either way (seen once in 32 scenes).
    #[test]
    fn two_view_swapping_views_transposes_the_fundamentals(scene in two_view_scene(0.5)) {
        let n = scene.fundamentals.len();
        {
            let init = Init::Sampling;
            let solve = |x1: &[Vector2<f64>], x2: &[Vector2<f64>]| {
                let options = TwoViewOptions {
                    motions: Some(n),
                    reject_outliers: false,
                    init,
                    ..TwoViewOptions::default()
                };
                let input = TwoViewInput { x1: x1.to_vec(), x2: x2.to_vec() };
                TwoViewResponse::from_solution(&two_view::solve(&input, &options).expect("solves"), 0.0)
            };
            let forward = solve(&scene.x1, &scene.x2);
            let backward = solve(&scene.x2, &scene.x1);
            prop_assert_eq!(&backward.labels, &forward.labels);
            for (f, b) in forward.fundamental_matrices.iter().zip(&backward.fundamental_matrices) {
                let (f, b) = (matrix(f), matrix(b));
                let error = (b - f.transpose()).norm().min((b + f.transpose()).norm());
                prop_assert!(error < 1e-6, "{init:?}: |F' - F^T| = {error:e}");
            }
        }
    }

    /// A similarity of each view's image coordinates (scale 0.25..4, any rotation, shifts up to 1000
    /// px) leaves the labels unchanged: Hartley normalisation removes shift and scale, and the
    /// estimation is equivariant under the remaining rotation, so only floating point differs.
    #[test]
    fn two_view_labels_are_similarity_invariant(
        scene in two_view_scene(0.5),
        s in (0.25..4.0f64, 0.25..4.0f64),
        theta in (-3.2..3.2f64, -3.2..3.2f64),
        t in prop::array::uniform4(-1000.0..1000.0f64),
    ) {
        let n = scene.fundamentals.len();
        let base = solve_two_view_with(&scene.x1, &scene.x2, n, Init::Algebraic);
        let x1: Vec<_> = scene.x1.iter().map(similarity(s.0, theta.0, [t[0], t[1]])).collect();
        let x2: Vec<_> = scene.x2.iter().map(similarity(s.1, theta.1, [t[2], t[3]])).collect();
        prop_assert_eq!(solve_two_view_with(&x1, &x2, n, Init::Algebraic).labels, base.labels);
    }

    /// Estimating n as well: the invariants still hold (solve_two_view checks them).
    #[test]
    fn two_view_estimated_n_keeps_the_invariants(scene in two_view_scene(1.0)) {
        let input = TwoViewInput { x1: scene.x1.clone(), x2: scene.x2.clone() };
        let solution = two_view::solve(&input, &TwoViewOptions::default()).expect("a synthetic scene solves");
        invariants::check_two_view(&TwoViewResponse::from_solution(&solution, 0.0), scene.x1.len());
    }
}

proptest! {
    #![proptest_config(config(32))]

    /// Permuting the trajectories permutes the labels (up to renumbering), for a baseline and for the
    /// default perspective method. Asserted on noise-free sequences: with noise, the few trajectories
    /// near both motions' subspaces are ties that the order-dependent k-means++ restarts decide
    /// differently (observed at 0.1 px: same number of errors, not always the same points).
    #[test]
    fn multi_frame_labels_follow_a_permutation(scene in multi_frame_scene(0.0), seed in any::<u64>(), lsa in any::<bool>()) {
        let method = if lsa { Method::Lsa } else { Method::SeginitLsa };
        let n = 1 + scene.labels.iter().copied().max().unwrap_or(0);
        let base = solve_multi_frame(&scene.frames, n, method);
        let p = permutation(scene.labels.len(), seed);
        let frames: Vec<Vec<_>> = scene.frames.iter().map(|f| p.iter().map(|&i| f[i]).collect()).collect();
        let permuted = solve_multi_frame(&frames, n, method);
        let expected: Vec<i64> = p.iter().map(|&i| base.labels[i]).collect();
        prop_assert_eq!(canonical(&permuted.labels), canonical(&expected));
    }

    /// One similarity applied to every frame leaves the labels unchanged (noise-free, as above).
    #[test]
    fn multi_frame_labels_are_similarity_invariant(
        scene in multi_frame_scene(0.0),
        s in 0.25..4.0f64,
        theta in -3.2..3.2f64,
        t in prop::array::uniform2(-1000.0..1000.0f64),
    ) {
        let n = 1 + scene.labels.iter().copied().max().unwrap_or(0);
        let base = solve_multi_frame(&scene.frames, n, Method::SeginitLsa);
        let frames: Vec<Vec<_>> = scene.frames.iter().map(|f| f.iter().map(similarity(s, theta, t)).collect()).collect();
        prop_assert_eq!(solve_multi_frame(&frames, n, Method::SeginitLsa).labels, base.labels);
    }
}
