//! Timeouts over a real socket (`serve_on` on a loopback port): slow headers close the connection,
//! a slow body gets 408, and a solve past its compute deadline gets 504 `deadline_exceeded`.
//! Nothing here depends on the machine's speed: the stalled clients never finish, and the solve is far
//! beyond its budget; the long limits below only stop a broken server from hanging the test.

mod common;

use multibody::server::{serve_on, Config};
use multibody::synth::{MultiFrameScene, MultiFrameSpec, Scene, SceneSpec};
use serde_json::{json, Value};
use std::net::SocketAddr;
use std::time::{Duration, Instant};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// Longest a broken server may keep a test waiting.
const SAFETY: Duration = Duration::from_secs(60);

/// A server for `config` on a free loopback port, stopped when the returned sender is dropped.
async fn start(config: Config) -> (SocketAddr, tokio::sync::oneshot::Sender<()>) {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .expect("bind");
    let addr = listener.local_addr().expect("address");
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    tokio::spawn(async move {
        let _ = serve_on(listener, &config, async move {
            let _ = stopped.await;
        })
        .await;
    });
    (addr, stop)
}

/// Everything the server sends until it closes the connection.
async fn read_to_close(stream: &mut TcpStream) -> String {
    let mut answer = Vec::new();
    tokio::time::timeout(SAFETY, stream.read_to_end(&mut answer))
        .await
        .expect("the server closed the connection")
        .expect("read");
    String::from_utf8_lossy(&answer).into_owned()
}

#[tokio::test]
async fn headers_that_never_finish_close_the_connection() {
    let (addr, _stop) = start(Config {
        header_timeout_ms: 100,
        ..common::config()
    })
    .await;
    let mut stream = TcpStream::connect(addr).await.expect("connect");
    stream
        .write_all(b"POST /v1/two-view HTTP/1.1\r\nhost: test\r\ncontent-type: appl")
        .await
        .expect("write");
    let answer = read_to_close(&mut stream).await;
    assert!(
        answer.is_empty() || answer.starts_with("HTTP/1.1 408"),
        "{answer}"
    );
}

#[tokio::test]
async fn a_body_that_never_finishes_is_408_and_the_connection_closes() {
    let (addr, _stop) = start(Config {
        body_timeout_ms: 100,
        ..common::config()
    })
    .await;
    let mut stream = TcpStream::connect(addr).await.expect("connect");
    let head = "POST /v1/two-view HTTP/1.1\r\nhost: test\r\ncontent-type: application/json\r\ncontent-length: 1000\r\n\r\n";
    stream.write_all(head.as_bytes()).await.expect("write");
    stream.write_all(b"{\"x1\": [[1, 2]").await.expect("write");
    let answer = read_to_close(&mut stream).await;
    assert!(answer.starts_with("HTTP/1.1 408"), "{answer}");
    let body: Value =
        serde_json::from_str(answer.split("\r\n\r\n").nth(1).unwrap_or("")).expect("a JSON body");
    assert_eq!(body["error"]["code"], "request_timeout", "{answer}");
}

#[tokio::test]
async fn slow_but_steady_clients_are_served() {
    // Headers and body in many small writes, well within the (default) timeouts.
    let (addr, _stop) = start(common::config()).await;
    let mut stream = TcpStream::connect(addr).await.expect("connect");
    let body = String::from_utf8(common::repo_file("examples/two_view.json")).expect("UTF-8");
    let request = format!(
        "POST /v1/two-view HTTP/1.1\r\nhost: test\r\nconnection: close\r\ncontent-type: application/json\r\ncontent-length: {}\r\n\r\n{body}",
        body.len()
    );
    for chunk in request.as_bytes().chunks(4096) {
        stream.write_all(chunk).await.expect("write");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let answer = read_to_close(&mut stream).await;
    assert!(
        answer.starts_with("HTTP/1.1 200"),
        "{}",
        &answer[..answer.len().min(300)]
    );
}

/// Points of the deadline tests (MULTIBODY_DEADLINE_TEST_POINTS overrides, e.g. 100000 to measure).
fn deadline_test_points(default: usize) -> usize {
    std::env::var("MULTIBODY_DEADLINE_TEST_POINTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// n = 5 on 10 000 points takes seconds, far beyond a 200 ms deadline (which parsing the body alone
/// does not use up): the solver must notice the deadline and answer 504 (how long it took is printed:
/// how often the solver checks its deadline).
#[tokio::test]
async fn a_two_view_solve_past_its_deadline_is_504() {
    let points = deadline_test_points(10_000);
    let scene = Scene::generate(&SceneSpec {
        motions: 5,
        points_per_motion: points / 5,
        noise_px: 0.5,
        seed: 3,
        ..SceneSpec::default()
    });
    let xy = |v: &[nalgebra::Vector2<f64>]| v.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>();
    let body = json!({"x1": xy(&scene.x1), "x2": xy(&scene.x2), "motions": 5}).to_string();
    let (app, _) = common::build(&Config {
        deadline_ms: 200,
        ..common::config()
    });
    let start = Instant::now();
    let answer = common::send(&app, common::post_json("/v1/two-view", body)).await;
    answer.expect_error(axum::http::StatusCode::GATEWAY_TIMEOUT, "deadline_exceeded");
    println!(
        "two-view, {points} points, n = 5, deadline 200 ms: 504 after {:?}",
        start.elapsed()
    );
}

/// The same for the multi-frame solver: 40 frames of 2 x (points / 2) trajectories, n estimated.
#[tokio::test]
async fn a_multi_frame_solve_past_its_deadline_is_504() {
    let points = deadline_test_points(2_000).min(multibody::multi_frame::MAX_POINTS);
    let spec = MultiFrameSpec {
        motions: 2,
        points_per_motion: points / 2,
        frames: 40,
        noise_px: 0.5,
        seed: 3,
        ..MultiFrameSpec::default()
    };
    let scene = MultiFrameScene::generate(&spec);
    let frames: Vec<Vec<[f64; 2]>> = scene
        .frames
        .iter()
        .map(|f| f.iter().map(|p| [p.x, p.y]).collect())
        .collect();
    let body = json!({"frames": frames}).to_string();
    let (app, _) = common::build(&Config {
        deadline_ms: 50,
        max_body_bytes: 64 << 20,
        ..common::config()
    });
    let start = Instant::now();
    let answer = common::send(&app, common::post_json("/v1/multi-frame", body)).await;
    answer.expect_error(axum::http::StatusCode::GATEWAY_TIMEOUT, "deadline_exceeded");
    println!(
        "multi-frame, {points} points x 40 frames, deadline 50 ms: 504 after {:?}",
        start.elapsed()
    );
}
