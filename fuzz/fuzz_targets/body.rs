//! Arbitrary bytes as the body of both endpoints.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| multibody_fuzz::body(data));
