//! Runs the Python package's pytest suite (`clients/python/tests`: the in-process native module and the
//! HTTP client against the real `multibody` binary): makes a venv under the target directory
//! (`target/python-venv`, kept between runs), installs `clients/python[opencv]` and pytest into it with
//! pip (PyPI or pip's cache), which builds the native module with maturin and cargo in this target
//! directory (so the library's dependencies are built once for both), and runs pytest with the
//! binary's path in `MULTIBODY_BIN`. Without python3, or when the venv, the build or the install fails,
//! the test fails (.ci/run installs python3 and python3-venv).

use std::fs::File;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Safety net per command: the first install builds the native module in release mode (minutes on
/// two cores) and fetches numpy, OpenCV and maturin from PyPI; the suite itself takes under a minute.
const TIMEOUT: Duration = Duration::from_secs(45 * 60);

/// The OpenCV package the suite installs: test_images.py's bounds sit just above what its SIFT gives.
const OPENCV: &str = "opencv-python-headless==5.1.0.95";

/// Whether `program args` runs and exits 0 (output discarded).
fn succeeds(program: &Path, args: &[&str]) -> bool {
    Command::new(program)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// Run `command` with its output in `log`; panic with `what` and the output unless it exits 0 in time.
fn run(command: &mut Command, what: &str, log: &Path) {
    let out = File::create(log).expect("log file");
    let mut child = command
        .stdout(out.try_clone().expect("log file"))
        .stderr(out)
        .spawn()
        .unwrap_or_else(|e| panic!("{what}: cannot start: {e}"));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: no answer within {TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let output = std::fs::read_to_string(log).unwrap_or_default();
    assert!(status.success(), "{what} failed ({status}):\n{output}");
}

#[test]
fn python_client_pytest_suite() {
    let python3 = Path::new("python3");
    assert!(
        succeeds(python3, &["--version"]),
        "python3 is not on PATH: the Python suite needs it (.ci/run installs it)"
    );
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let binary = Path::new(env!("CARGO_BIN_EXE_multibody"));
    let target = binary
        .parent()
        .and_then(Path::parent)
        .expect("the binary is in <target>/<profile>/");
    let venv = target.join("python-venv");
    let python = venv.join("bin").join("python");
    let log = target.join("python-client.log");
    let start = Instant::now();
    if !succeeds(&python, &["-m", "pip", "--version"]) {
        run(
            Command::new(python3)
                .args(["-m", "venv", "--clear"])
                .arg(&venv),
            "python3 -m venv (on Debian it needs python3-venv; .ci/run installs it)",
            &log,
        );
    }
    run(
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
            ])
            .arg(format!("{}[opencv]", repo.join("clients/python").display()))
            // The OpenCV whose SIFT matches the image test's bounds were measured with.
            .arg(OPENCV)
            .arg("pytest")
            .env("CARGO_TARGET_DIR", target),
        "pip install clients/python[opencv] pytest (builds the native module with cargo)",
        &log,
    );
    let installed = start.elapsed();
    run(
        Command::new(&python)
            .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
            .arg(repo.join("clients/python/tests"))
            .env("MULTIBODY_BIN", binary)
            .env("PYTHONDONTWRITEBYTECODE", "1")
            .current_dir(repo),
        "pytest clients/python/tests",
        &log,
    );
    println!(
        "python client: venv and install {installed:.1?}, pytest {:.1?}",
        start.elapsed() - installed
    );
}
