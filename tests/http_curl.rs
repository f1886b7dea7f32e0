//! Runs the shell scripts of tests/curl/ (curl + jq) against the real `multibody` binary, each on its
//! own free loopback port. Needs curl and jq on PATH (.ci/run installs them).

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Safety net only: the scripts finish in seconds.
const TIMEOUT: Duration = Duration::from_secs(300);

fn run_script(name: &str) {
    for tool in ["curl", "jq"] {
        let found = Command::new(tool)
            .arg("--version")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
        assert!(
            found.is_ok_and(|s| s.success()),
            "{tool} is needed by tests/curl (.ci/run installs it)"
        );
    }
    let repo = env!("CARGO_MANIFEST_DIR");
    let script = Path::new(repo).join("tests/curl").join(name);
    let mut child = Command::new("bash")
        .arg(&script)
        .env("MULTIBODY_BIN", env!("CARGO_BIN_EXE_multibody"))
        .env("REPO", repo)
        .env_remove("MULTIBODY_API_TOKEN")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("bash runs");
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > TIMEOUT {
            let _ = Command::new("kill")
                .arg("-TERM")
                .arg(child.id().to_string())
                .status();
            std::thread::sleep(Duration::from_secs(2));
            let _ = child.kill();
            panic!("{name} did not finish within {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let output = child.wait_with_output().expect("output");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr),
    );
    assert!(
        output.status.success(),
        "{name} failed ({}):\n{stdout}\n{stderr}",
        output.status
    );
    assert!(
        stdout.contains(": ok"),
        "{name} did not report success:\n{stdout}"
    );
}

#[test]
fn curl_happy_paths() {
    run_script("happy.sh");
}

#[test]
fn curl_every_error_code() {
    run_script("errors.sh");
}

#[test]
fn curl_auth_on_and_off() {
    run_script("auth.sh");
}

#[test]
fn curl_overload_is_503() {
    run_script("overload.sh");
}

#[test]
fn curl_graceful_shutdown_finishes_in_flight_solves() {
    run_script("shutdown.sh");
}

#[test]
fn curl_metrics_reflect_requests() {
    run_script("metrics.sh");
}
