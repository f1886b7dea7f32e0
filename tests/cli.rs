//! The `multibody` binary: synth -> two-view round trip against ground truth, and JSON errors with
//! exit status 2.

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn multibody(args: &[&str], stdin: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_multibody"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn multibody");
    child.stdin.take().expect("stdin").write_all(stdin).expect("write stdin");
    child.wait_with_output().expect("wait")
}

#[test]
fn synthetic_request_is_solved_to_its_ground_truth() {
    let dir = std::env::temp_dir().join(format!("multibody-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let truth_path = dir.join("truth.json");
    let synth = multibody(
        &["synth", "two-view", "--motions", "3", "--points", "300", "--seed", "5", "--truth", truth_path.to_str().unwrap()],
        b"",
    );
    assert!(synth.status.success(), "{}", String::from_utf8_lossy(&synth.stderr));
    let solved = multibody(&["two-view", "-"], &synth.stdout);
    assert!(solved.status.success(), "{}", String::from_utf8_lossy(&solved.stderr));
    let response: serde_json::Value = serde_json::from_slice(&solved.stdout).unwrap();
    let truth: serde_json::Value = serde_json::from_slice(&std::fs::read(&truth_path).unwrap()).unwrap();
    assert_eq!(response["motions"], 3);
    assert_eq!(response["labels"], truth["labels"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_prints_a_json_error_and_exits_2() {
    for (body, code) in [
        (&b"{not json"[..], "malformed_json"),
        (&br#"{"x1": [[0,0]], "x2": []}"#[..], "invalid_input"),
        (&br#"{"x1": [[0,0],[1,1],[2,5]], "x2": [[0,0],[1,1],[2,5]]}"#[..], "too_few_points"),
    ] {
        let out = multibody(&["two-view", "-"], body);
        assert_eq!(out.status.code(), Some(2));
        assert!(out.stdout.is_empty());
        let err: serde_json::Value = serde_json::from_slice(&out.stderr).expect("JSON on stderr");
        assert_eq!(err["error"]["code"], code);
    }
    let out = multibody(&["two-view", "/no/such/file.json"], b"");
    assert_eq!(out.status.code(), Some(2));
}
