//! The fuzz targets' bodies. `tests/fuzz_regressions.rs` includes `cases.rs` and `invariants.rs` by
//! path, so a saved input replays exactly what the fuzzer ran; each target panics when an invariant
//! of `invariants.rs` breaks or a solve overruns its deadline.

mod cases;
mod invariants;

pub use cases::{body, decodes, describe, solve};
