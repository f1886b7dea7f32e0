//! In-process baseline for the HTTP load benchmark: the same work a `/v1/two-view` request does
//! (parse, validate, solve, serialise) on `THREADS` threads for `SECONDS`, as solves per second.
//! Run: `cargo bench --bench http_baseline` (env THREADS, default 2; SECONDS, default 10; BODY,
//! default examples/two_view.json).

use multibody::api::{two_view, Limits};
use multibody::deadline::Deadline;
use std::time::{Duration, Instant};

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let threads: usize = env_or("THREADS", 2);
    let seconds: u64 = env_or("SECONDS", 10);
    let path: String = env_or(
        "BODY",
        concat!(env!("CARGO_MANIFEST_DIR"), "/examples/two_view.json").to_owned(),
    );
    let body = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let budget = Duration::from_secs(seconds);
    let start = Instant::now();
    let counts: Vec<usize> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut n = 0;
                    while start.elapsed() < budget {
                        let response = two_view::run(&body, &Limits::default(), Deadline::none())
                            .expect("solves");
                        std::hint::black_box(serde_json::to_vec(&response).expect("serialises"));
                        n += 1;
                    }
                    n
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().expect("worker"))
            .collect()
    });
    let total: usize = counts.iter().sum();
    let secs = start.elapsed().as_secs_f64();
    println!(
        "in-process: {threads} threads, {secs:.1} s, {total} solves, {:.0} solves/s",
        total as f64 / secs
    );
}
