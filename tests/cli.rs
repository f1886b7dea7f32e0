//! The `multibody` binary: synth -> two-view round trip against ground truth, `plot` and `eval --plot`,
//! and JSON errors with exit status 2.

mod svg;

use std::io::Write;
use std::path::Path;
use std::process::{Command, Output, Stdio};

fn multibody(args: &[&str], stdin: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_multibody"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn multibody");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(stdin)
        .expect("write stdin");
    child.wait_with_output().expect("wait")
}

/// `multibody eval` on the Hopkins155 fixtures' `cars` sequences with `extra` arguments, its
/// per-sequence results written to `json` and read back; the run must succeed without printing
/// to stderr (no progress bar when stderr is not a terminal).
fn eval_cars(extra: &[&str], json: &Path) -> Vec<serde_json::Value> {
    let fixtures = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/hopkins155");
    let mut args = vec!["eval", fixtures, "--method", "lsa", "--only", "cars"];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--json", json.to_str().unwrap()]);
    let out = multibody(&args, b"");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.stderr.is_empty(),
        "no progress bar when stderr is not a terminal: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&std::fs::read(json).unwrap()).unwrap()
}

#[test]
fn synthetic_request_is_solved_to_its_ground_truth() {
    let dir = std::env::temp_dir().join(format!("multibody-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let truth_path = dir.join("truth.json");
    let synth = multibody(
        &[
            "synth",
            "two-view",
            "--motions",
            "3",
            "--points",
            "300",
            "--seed",
            "5",
            "--truth",
            truth_path.to_str().unwrap(),
        ],
        b"",
    );
    assert!(
        synth.status.success(),
        "{}",
        String::from_utf8_lossy(&synth.stderr)
    );
    let solved = multibody(&["two-view", "-"], &synth.stdout);
    assert!(
        solved.status.success(),
        "{}",
        String::from_utf8_lossy(&solved.stderr)
    );
    let response: serde_json::Value = serde_json::from_slice(&solved.stdout).unwrap();
    let truth: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&truth_path).unwrap()).unwrap();
    assert_eq!(response["motions"], 3);
    assert_eq!(response["labels"], truth["labels"]);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_prints_a_json_error_and_exits_2() {
    for (body, code) in [
        (&b"{not json"[..], "malformed_json"),
        (&br#"{"x1": [[0,0]], "x2": []}"#[..], "invalid_input"),
        (
            &br#"{"x1": [[0,0],[1,1],[2,5]], "x2": [[0,0],[1,1],[2,5]]}"#[..],
            "too_few_points",
        ),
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

#[test]
fn plot_draws_a_request_and_its_response() {
    let dir = std::env::temp_dir().join(format!("multibody-cli-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    let out_path = dir.join("two_view.svg");
    let two_view = multibody(
        &[
            "plot",
            &format!("{root}/examples/two_view.json"),
            &format!("{root}/examples/two_view.response.json"),
            "-o",
            out_path.to_str().unwrap(),
        ],
        b"",
    );
    assert!(
        two_view.status.success(),
        "{}",
        String::from_utf8_lossy(&two_view.stderr)
    );
    let written = std::fs::read_to_string(&out_path).unwrap();
    let truth: serde_json::Value = serde_json::from_slice(
        &std::fs::read(format!("{root}/examples/two_view.truth.json")).unwrap(),
    )
    .unwrap();
    let labels: Vec<i64> = serde_json::from_value(truth["labels"].clone()).unwrap();
    svg::assert_points_coloured(&svg::point_groups(&written), 2, &labels);
    // Multi-frame is detected from the request; without -o the SVG goes to stdout, the request may be stdin.
    let request = std::fs::read(format!("{root}/examples/multi_frame.json")).unwrap();
    let multi_frame = multibody(
        &[
            "plot",
            "-",
            &format!("{root}/examples/multi_frame.response.json"),
        ],
        &request,
    );
    assert!(
        multi_frame.status.success(),
        "{}",
        String::from_utf8_lossy(&multi_frame.stderr)
    );
    assert_eq!(
        svg::point_groups(&String::from_utf8(multi_frame.stdout).unwrap()).len(),
        1
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plot_errors_are_json_with_exit_status_2() {
    let root = env!("CARGO_MANIFEST_DIR");
    let file = |name: &str| format!("{root}/examples/{name}");
    for (request, response, code) in [
        (
            file("two_view.json"),
            file("multi_frame.response.json"),
            "invalid_input",
        ),
        (
            file("multi_frame.json"),
            file("two_view.response.json"),
            "invalid_input",
        ),
        (
            file("two_view.json"),
            file("hopkins155_cars1_two_view.response.json"),
            "invalid_input",
        ),
        (
            file("two_view.truth.json"),
            file("two_view.response.json"),
            "invalid_input",
        ),
        (
            file("two_view.json"),
            "/no/such/file.json".to_string(),
            "invalid_input",
        ),
    ] {
        let out = multibody(&["plot", &request, &response], b"");
        assert_eq!(out.status.code(), Some(2), "{request} {response}");
        assert!(out.stdout.is_empty());
        let err: serde_json::Value = serde_json::from_slice(&out.stderr).expect("JSON on stderr");
        assert_eq!(err["error"]["code"], code, "{request} {response}: {err}");
    }
}

#[test]
fn eval_writes_its_histogram() {
    let dir = std::env::temp_dir().join(format!("multibody-cli-eval-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plot = dir.join("eval.svg");
    let results = eval_cars(&["--plot", plot.to_str().unwrap()], &dir.join("eval.json"));
    let mean = 100.0
        * results
            .iter()
            .map(|r| r["error"].as_f64().unwrap())
            .sum::<f64>()
        / results.len() as f64;
    let svg = std::fs::read_to_string(&plot).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("XML");
    assert!(
        svg.contains(&format!(
            "lsa: {} sequences, mean {mean:.2} %",
            results.len()
        )),
        "{svg}"
    );
    assert_eq!(
        doc.descendants()
            .filter(|n| n.has_tag_name("g") && n.attribute("class") == Some("histogram"))
            .count(),
        1
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn eval_draws_another_corruption_with_another_seed() {
    let dir = std::env::temp_dir().join(format!("multibody-cli-corrupt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let errors = |seed: &str, name: &str| -> Vec<f64> {
        let extra = ["--switched", "0.2", "--corruption-seed", seed];
        eval_cars(&extra, &dir.join(name))
            .iter()
            .map(|r| r["error"].as_f64().unwrap())
            .collect()
    };
    let first = errors("0", "a.json");
    assert!(!first.is_empty());
    assert_eq!(
        errors("0", "b.json"),
        first,
        "the same seed, the same tracks made wrong"
    );
    assert_ne!(errors("1", "c.json"), first, "another seed, other tracks");
    std::fs::remove_dir_all(&dir).ok();
}
