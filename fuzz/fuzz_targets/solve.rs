//! Structured requests (finite, non-finite, tiny, huge, duplicated, collinear) straight to validation
//! and the solvers.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| multibody_fuzz::solve(data));
