//! Two-view solve times on synthetic scenes (focal 500 px), n given. Run: `cargo bench --bench two_view`.
//! - closed form (init algebraic, no refinement), noise-free: n = 2 / 300 points, 3 / 300, 4 / 400;
//! - n = 2, 300 points, 0.5 px noise: algebraic + refinement, and the default auto + refinement.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use multibody::synth::{Scene, SceneSpec};
use multibody::two_view::{solve, Init, TwoViewInput, TwoViewOptions};
use std::hint::black_box;

fn input(n: usize, points: usize, noise_px: f64) -> TwoViewInput {
    let scene = Scene::generate(&SceneSpec {
        motions: n,
        points_per_motion: points / n,
        noise_px,
        seed: 1,
        ..SceneSpec::default()
    });
    TwoViewInput {
        x1: scene.x1,
        x2: scene.x2,
    }
}

fn closed_form(c: &mut Criterion) {
    let mut group = c.benchmark_group("two_view_closed_form");
    for (n, points) in [(2usize, 300usize), (3, 300), (4, 400)] {
        let input = input(n, points, 0.0);
        let options = TwoViewOptions {
            motions: Some(n),
            init: Init::Algebraic,
            refine: false,
            ..TwoViewOptions::default()
        };
        group.bench_with_input(
            BenchmarkId::new(format!("n{n}"), points),
            &input,
            |b, input| b.iter(|| solve(black_box(input), &options).expect("solve")),
        );
    }
    group.finish();
}

fn refined(c: &mut Criterion) {
    let mut group = c.benchmark_group("two_view_refined_n2_300pts_0.5px");
    let input = input(2, 300, 0.5);
    for (name, init) in [("algebraic", Init::Algebraic), ("auto", Init::Auto)] {
        let options = TwoViewOptions {
            motions: Some(2),
            init,
            ..TwoViewOptions::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| solve(black_box(&input), &options).expect("solve"))
        });
    }
    group.finish();
}

criterion_group!(benches, closed_form, refined);
criterion_main!(benches);
