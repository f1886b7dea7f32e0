//! Criterion benchmarks of the multi-frame solver: spectral clustering, each method on a synthetic
//! 3-motion perspective scene (180 points, 15 frames, 0.5 px noise), and the whitened projection
//! against the full SVD it replaced (`cargo bench --bench multi_frame -- project`).

use criterion::{criterion_group, criterion_main, Criterion};
use multibody::deadline::Deadline;
use multibody::multi_frame::{
    project, segment, spectral, Method, MultiFrameInput, MultiFrameOptions,
};
use multibody::synth::{MultiFrameScene, MultiFrameSpec};
use nalgebra::DMatrix;

fn methods(c: &mut Criterion) {
    let scene = MultiFrameScene::generate(&MultiFrameSpec {
        motions: 3,
        frames: 15,
        noise_px: 0.5,
        seed: 1,
        ..MultiFrameSpec::default()
    });
    let input = MultiFrameInput {
        frames: scene.frames.clone(),
    };
    for method in Method::ALL {
        let options = MultiFrameOptions {
            motions: Some(3),
            method,
            ..MultiFrameOptions::default()
        };
        c.bench_function(
            &format!(
                "multi_frame/{}/3x60pts_15frames",
                multibody::api::multi_frame::MethodDto::from(method).name()
            ),
            |b| b.iter(|| segment(&input, &options)),
        );
    }
}

fn clustering(c: &mut Criterion) {
    let p = 450;
    let affinity = DMatrix::from_fn(
        p,
        p,
        |i, j| if i % 3 == j % 3 { 0.9 } else { 0.1 } + 0.01 * ((i * j) % 7) as f64,
    );
    let affinity = (&affinity + affinity.transpose()) * 0.5;
    c.bench_function("spectral/cluster_450_into_3", |b| {
        b.iter(|| spectral::cluster(affinity.clone(), 3, 0, &Deadline::none()))
    });
}

/// The top 8 whitened rows of D x P matrices shaped like depth-scaled trajectories (D = 3F), by
/// `project::whitened` and by nalgebra's SVD.
fn projection(c: &mut Criterion) {
    for (d, p) in [(300, 750), (300, 300), (60, 300), (60, 5000)] {
        let data = DMatrix::from_fn(d, p, |i, j| {
            ((i * 7 + j * 13) as f64).sin() + 0.01 * ((i * j) as f64).cos()
        });
        c.bench_function(&format!("project/whitened_{d}x{p}"), |b| {
            b.iter(|| project::whitened(&data, 8))
        });
        c.bench_function(&format!("project/svd_{d}x{p}"), |b| {
            b.iter(|| {
                data.clone()
                    .svd(false, true)
                    .v_t
                    .map(|v| v.rows(0, 8).into_owned())
            })
        });
    }
}

criterion_group!(benches, methods, clustering, projection);
criterion_main!(benches);
