//! Closed-form two-view solve times (n given, noise-free synthetic scenes, focal 500 px).
//! Run: `cargo bench --bench two_view`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use multibody::synth::{Scene, SceneSpec};
use multibody::two_view::{solve, TwoViewInput, TwoViewOptions};
use std::hint::black_box;

fn closed_form(c: &mut Criterion) {
    let mut group = c.benchmark_group("two_view_closed_form");
    for (n, points) in [(2usize, 300usize), (3, 300), (4, 400)] {
        let scene = Scene::generate(&SceneSpec { motions: n, points_per_motion: points / n, seed: 1, ..SceneSpec::default() });
        let input = TwoViewInput { x1: scene.x1, x2: scene.x2 };
        let options = TwoViewOptions { motions: Some(n), ..TwoViewOptions::default() };
        group.bench_with_input(BenchmarkId::new(format!("n{n}"), points), &input, |b, input| {
            b.iter(|| solve(black_box(input), &options).expect("solve"))
        });
    }
    group.finish();
}

criterion_group!(benches, closed_form);
criterion_main!(benches);
