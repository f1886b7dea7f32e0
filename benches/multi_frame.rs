//! Criterion benchmarks of the multi-frame solver: spectral clustering, and each method on a synthetic
//! 3-motion perspective scene (180 points, 15 frames, 0.5 px noise).

use criterion::{criterion_group, criterion_main, Criterion};
use multibody::deadline::Deadline;
use multibody::multi_frame::{segment, spectral, Method, MultiFrameInput, MultiFrameOptions};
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

criterion_group!(benches, methods, clustering);
criterion_main!(benches);
