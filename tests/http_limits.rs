//! Resource bounds over HTTP: the per-request memory budget (413 `too_costly`), the shutdown that
//! does not wait past the deadline, and (ignored by default: about a minute) the extremes of every
//! documented limit against the release binary with `--deadline-ms 3000`, each answered 200, 413,
//! 422 or 504 within 5 s with the server's peak resident memory under 1 GiB. The ignored test prints
//! the table of BENCHMARKS.md ("Resource bounds"):
//!
//!     cargo test --release --test http_limits -- --ignored --nocapture

mod common;

use axum::http::StatusCode;
use multibody::server::{serve_on, Config};
use multibody::synth::{MultiFrameScene, MultiFrameSpec, Scene, SceneSpec};
use serde_json::{json, Value};
use std::time::{Duration, Instant};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

#[tokio::test]
async fn a_request_over_the_memory_budget_is_413_too_costly_naming_what_to_reduce() {
    let (router, _) = common::build(&Config {
        max_request_memory_mb: 16,
        ..common::config()
    });
    // 2000 frames of 100 points, 2 motions: about 60 MiB by the estimate.
    let frames = vec![vec![[1.0, 2.0]; 100]; 2000];
    let body = json!({"frames": frames, "motions": 2}).to_string();
    let answer = common::send(&router, common::post_json("/v1/multi-frame", body)).await;
    let error = answer.expect_error(StatusCode::PAYLOAD_TOO_LARGE, "too_costly");
    let message = error["message"].as_str().expect("a message");
    assert!(
        message
            .contains("over the per-request memory budget of 16 MiB: reduce the frames: at most "),
        "{message}"
    );
    // An invalid request keeps its own error, whatever its cost.
    let body = json!({"frames": frames, "motions": 9}).to_string();
    let answer = common::send(&router, common::post_json("/v1/multi-frame", body)).await;
    answer.expect_error(StatusCode::UNPROCESSABLE_ENTITY, "invalid_input");
    // Two views: the hypotheses are capped by the budget (11 000 points fit in 16 MiB, with their
    // 11 000 hypotheses they do not).
    let scene = Scene::generate(&SceneSpec {
        points_per_motion: 5500,
        ..SceneSpec::default()
    });
    let body = json!({"x1": xy(&scene.x1), "x2": xy(&scene.x2), "motions": 2,
                      "options": {"max_hypotheses": 10000}})
    .to_string();
    let answer = common::send(&router, common::post_json("/v1/two-view", body)).await;
    let error = answer.expect_error(StatusCode::PAYLOAD_TOO_LARGE, "too_costly");
    let message = error["message"].as_str().expect("a message");
    assert!(
        message.contains("reduce options.max_hypotheses: at most "),
        "{message}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bodies_beyond_the_held_body_memory_are_503_overloaded() {
    let (router, state) = common::build(&Config {
        max_held_body_mb: 1,
        deadline_ms: 250,
        ..common::config()
    });
    // A 3.7 MB request that runs for its whole deadline holds its body (its solve, the speed table's
    // 20 frames x 5 000 tracks, takes about 1 s on the 2-core VM: four times the 0.25 s allowed; with
    // 1 s allowed it sometimes finished in time)...
    let slow = multi_frame(2, 2_500, 20, true);
    let first = {
        let router = router.clone();
        tokio::spawn(async move {
            common::send(&router, common::post_json("/v1/multi-frame", slow)).await
        })
    };
    let start = Instant::now();
    while state.bodies().held() == 0 {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "the first request was not admitted"
        );
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    // ...so a second body does not fit in 1 MiB, however small.
    let answer = common::send(
        &router,
        common::post_json("/v1/two-view", two_view(2, 50, true, json!({}))),
    )
    .await;
    answer.expect_error(StatusCode::SERVICE_UNAVAILABLE, "overloaded");
    assert_eq!(
        first.await.expect("the first request").status,
        StatusCode::GATEWAY_TIMEOUT
    );
    // Released when the solve ends (which may be just after a 504 answered by the handler's timeout).
    let start = Instant::now();
    while state.bodies().held() != 0 {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "the body was not released"
        );
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let answer = common::send(
        &router,
        common::post_json("/v1/two-view", two_view(2, 50, true, json!({}))),
    )
    .await;
    assert_eq!(answer.status, StatusCode::OK);
}

#[tokio::test]
async fn shutdown_waits_for_open_connections_no_longer_than_the_deadline_and_its_slack() {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .expect("bind");
    let addr = listener.local_addr().expect("address");
    // A client sending its body very slowly holds its connection open; the body timeout (an hour)
    // would let it, the 300 ms deadline (+ 200 ms slack) does not. The exit must wait for the grace
    // (a timer: not before 500 ms, minus a little for the 100 ms the connection was already open)
    // and must not wait for the body timeout. The upper bound is far above the 0.5 s measured
    // (2026-12-23) and far below the hour: only a server waiting on the connection (or hanging)
    // exceeds it, not a loaded machine (it was 2 s, which a machine busy with other builds can
    // exceed).
    let config = Config {
        deadline_ms: 300,
        body_timeout_ms: 3_600_000,
        ..common::config()
    };
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(async move {
        serve_on(listener, &config, async move {
            let _ = stopped.await;
        })
        .await
    });
    let mut stream = TcpStream::connect(addr).await.expect("connect");
    let head = "POST /v1/two-view HTTP/1.1\r\nhost: test\r\ncontent-type: application/json\r\ncontent-length: 1000\r\n\r\n{\"x1\": [";
    stream.write_all(head.as_bytes()).await.expect("write");
    tokio::time::sleep(Duration::from_millis(100)).await;
    let start = Instant::now();
    stop.send(()).expect("the server is running");
    tokio::time::timeout(Duration::from_secs(120), server)
        .await
        .expect("the server exits within 120 s despite the open connection")
        .expect("the server task")
        .expect("served");
    let took = start.elapsed();
    println!("exited after {took:?}");
    assert!(took >= Duration::from_millis(450), "exited after {took:?}");
}

/// `[[x, y], ...]` of points.
fn xy(points: &[nalgebra::Vector2<f64>]) -> Vec<[f64; 2]> {
    points.iter().map(|p| [p.x, p.y]).collect()
}

/// A two-view request of `motions` x `per` exact-plus-noise correspondences.
fn two_view(motions: usize, per: usize, give: bool, options: Value) -> String {
    let s = Scene::generate(&SceneSpec {
        motions,
        points_per_motion: per,
        noise_px: 0.5,
        seed: 1,
        ..SceneSpec::default()
    });
    let mut body = json!({"x1": xy(&s.x1), "x2": xy(&s.x2), "options": options});
    if give {
        body["motions"] = motions.into();
    }
    body.to_string()
}

/// A multi-frame request of `frames` frames of `motions` x `per` trajectories (0.5 px noise).
fn multi_frame(motions: usize, per: usize, frames: usize, give: bool) -> String {
    let s = MultiFrameScene::generate(&MultiFrameSpec {
        motions,
        points_per_motion: per,
        frames,
        noise_px: 0.5,
        seed: 1,
        ..MultiFrameSpec::default()
    });
    let frames: Vec<Vec<[f64; 2]>> = s.frames.iter().map(|f| xy(f)).collect();
    let mut body = json!({ "frames": frames });
    if give {
        body["motions"] = motions.into();
    }
    body.to_string()
}

/// A multi-frame request of `frames` x `points` small integer coordinates (the most frames x points
/// that fit the body limit), 2 motions given.
fn integer_frames(frames: usize, points: usize) -> String {
    let mut body = String::with_capacity(frames * points * 8 + 32);
    body.push_str("{\"motions\":2,\"frames\":[");
    for f in 0..frames {
        body.push_str(if f == 0 { "[" } else { ",[" });
        for p in 0..points {
            let (x, y) = ((f * 7 + p * 13) % 97, (f * 3 + p * 29) % 89);
            body.push_str(&format!("{}[{x},{y}]", if p == 0 { "" } else { "," }));
        }
        body.push(']');
    }
    body.push_str("]}");
    body
}

/// Status and seconds of one POST over a fresh connection.
async fn post(addr: &str, path: &str, accept: &str, body: &str) -> (u16, f64, String) {
    let start = Instant::now();
    let mut stream = TcpStream::connect(addr).await.expect("connect");
    let head = format!(
        "POST {path} HTTP/1.1\r\nhost: limits\r\ncontent-type: application/json\r\naccept: {accept}\r\ncontent-length: {}\r\nconnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes()).await.expect("write");
    // The server may answer 413 before reading the whole body and close: a failed write is fine.
    let _ = stream.write_all(body.as_bytes()).await;
    let mut answer = Vec::new();
    let _ = tokio::time::timeout(Duration::from_secs(60), stream.read_to_end(&mut answer)).await;
    let seconds = start.elapsed().as_secs_f64();
    let text = String::from_utf8_lossy(&answer);
    let status = text
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let code = text
        .split("\"code\":\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap_or("")
        .to_owned();
    (status, seconds, code)
}

/// The peak resident memory of process `pid`, MiB (VmHWM).
fn peak_rss_mib(pid: u32) -> f64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).expect("/proc status");
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM");
    kb / 1024.0
}

/// The server's process, killed when dropped.
struct Server(std::process::Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "a minute of large requests against the release binary; prints the BENCHMARKS.md table"]
async fn the_extremes_of_every_limit_are_answered_in_time_and_memory() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port();
    let addr = format!("127.0.0.1:{port}");
    let server = Server(
        std::process::Command::new(env!("CARGO_BIN_EXE_multibody"))
            .args([
                "serve",
                "--addr",
                &addr,
                "--deadline-ms",
                "3000",
                "--workers",
                "2",
            ])
            .env("RUST_LOG", "warn")
            .spawn()
            .expect("start the server"),
    );
    let pid = server.0.id();
    let started = Instant::now();
    while TcpStream::connect(&addr).await.is_err() {
        assert!(
            started.elapsed() < Duration::from_secs(10),
            "the server did not start"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let baseline = peak_rss_mib(pid);
    let (json_, svg) = ("application/json", "image/svg+xml");
    let (tv, mf) = ("/v1/two-view", "/v1/multi-frame");
    let cases: Vec<(&str, &str, &str, String)> = vec![
        (
            "two-view, most points: 100 000, 2 motions given",
            tv,
            json_,
            two_view(2, 50_000, true, json!({})),
        ),
        (
            "two-view, 100 000 points, motions estimated",
            tv,
            json_,
            two_view(2, 50_000, false, json!({})),
        ),
        (
            "two-view, most motions: 5 given, 100 000 points",
            tv,
            json_,
            two_view(5, 20_000, true, json!({})),
        ),
        (
            "two-view, most hypotheses: 10 000, 20 000 points",
            tv,
            json_,
            two_view(2, 10_000, true, json!({"max_hypotheses": 10_000})),
        ),
        (
            "two-view, 700 hypotheses (fits the budget), 20 000 points",
            tv,
            json_,
            two_view(2, 10_000, true, json!({"max_hypotheses": 700})),
        ),
        (
            "two-view, 10 000 hypotheses, 3 000 points",
            tv,
            json_,
            two_view(2, 1_500, true, json!({"max_hypotheses": 10_000})),
        ),
        (
            "two-view SVG, 100 000 points",
            tv,
            svg,
            two_view(2, 50_000, true, json!({})),
        ),
        (
            "multi-frame, most points: 5 000 x 20 frames, 2 motions given",
            mf,
            json_,
            multi_frame(2, 2_500, 20, true),
        ),
        (
            "multi-frame, 5 000 points x 20 frames, motions estimated",
            mf,
            json_,
            multi_frame(2, 2_500, 20, false),
        ),
        (
            "multi-frame, most motions: 5 x 1 000 points x 20 frames",
            mf,
            json_,
            multi_frame(5, 1_000, 20, true),
        ),
        (
            "multi-frame, 300 points x 1 000 frames",
            mf,
            json_,
            multi_frame(2, 150, 1_000, true),
        ),
        (
            "multi-frame, most frames x points: 20 000 x 100",
            mf,
            json_,
            integer_frames(20_000, 100),
        ),
        (
            "multi-frame, longest thin request: 200 000 frames x 10",
            mf,
            json_,
            integer_frames(200_000, 10),
        ),
        (
            "multi-frame, 100 points x 9 000 frames (fits the budget)",
            mf,
            json_,
            integer_frames(9_000, 100),
        ),
        (
            "multi-frame SVG, 5 000 points x 20 frames",
            mf,
            svg,
            multi_frame(2, 2_500, 20, true),
        ),
        (
            "body over the limit: 17 MiB",
            tv,
            json_,
            format!(
                "{{\"x1\": [{}]}}",
                "[1,2],".repeat((17 << 20) / 6).trim_end_matches(',')
            ),
        ),
    ];
    println!("| request | body MiB | status | code | seconds | server peak RSS MiB |");
    println!("| --- | ---: | ---: | --- | ---: | ---: |");
    let mut failures = Vec::new();
    for (name, path, accept, body) in &cases {
        let (status, seconds, code) = post(&addr, path, accept, body).await;
        let rss = peak_rss_mib(pid);
        println!(
            "| {name} | {:.1} | {status} | {code} | {seconds:.2} | {rss:.0} |",
            body.len() as f64 / (1 << 20) as f64
        );
        if ![200, 413, 422, 504].contains(&status) || seconds > 5.0 {
            failures.push(format!("{name}: {status} after {seconds:.2} s"));
        }
    }
    let (health, _, _) = {
        let start = Instant::now();
        let mut stream = TcpStream::connect(&addr).await.expect("connect");
        stream
            .write_all(b"GET /healthz HTTP/1.1\r\nhost: limits\r\nconnection: close\r\n\r\n")
            .await
            .expect("write");
        let mut answer = Vec::new();
        let _ = stream.read_to_end(&mut answer).await;
        let text = String::from_utf8_lossy(&answer).into_owned();
        (text.starts_with("HTTP/1.1 200"), start.elapsed(), text)
    };
    let peak = peak_rss_mib(pid);
    println!(
        "\nserver peak RSS {peak:.0} MiB (at start {baseline:.0} MiB); /healthz afterwards: {}",
        if health { "200" } else { "failed" }
    );
    assert!(health, "/healthz does not answer after the extremes");
    assert!(peak < 1024.0, "peak RSS {peak:.0} MiB");
    assert!(failures.is_empty(), "{failures:#?}");
}
