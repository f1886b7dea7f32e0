//! Replays the fuzzers' saved inputs (crashes they found, and a small minimised selection of their
//! corpora) through the same code the fuzz targets run (fuzz/src/cases.rs), so CI keeps them fixed
//! without running a fuzzer. The inputs live in tests/fixtures/fuzz/<target>/, one raw file each.

#[path = "../fuzz/src/cases.rs"]
mod cases;
#[path = "../fuzz/src/invariants.rs"]
mod invariants;

use std::path::Path;

/// Every file of `tests/fixtures/fuzz/<target>/`, sorted (at least one must exist).
fn inputs(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/fuzz")
        .join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.expect("directory entry").path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no inputs in {}", dir.display());
    files
        .iter()
        .map(|p| {
            (
                p.display().to_string(),
                std::fs::read(p).expect("readable input"),
            )
        })
        .collect()
}

/// Run `target` on each input, naming (and describing) the input that fails.
fn replay(target: &str, run: fn(&[u8]), describe: fn(&[u8]) -> String) {
    for (name, data) in inputs(target) {
        if let Err(panic) = std::panic::catch_unwind(|| run(&data)) {
            eprintln!("fuzz regression failed: {name}\n{}", describe(&data));
            std::panic::resume_unwind(panic);
        }
    }
}

#[test]
fn body_inputs_keep_the_invariants() {
    replay("body", cases::body, |data| {
        String::from_utf8_lossy(&data[..data.len().min(500)]).into_owned()
    });
}

#[test]
fn solve_inputs_keep_the_invariants() {
    // `cases::solve` returns at once on data that does not decode to a case: a saved input must
    // decode, or it would replay as a silent no-op.
    for (name, data) in inputs("solve") {
        assert!(cases::decodes(&data), "{name} no longer decodes to a case");
    }
    replay("solve", cases::solve, cases::describe);
}
