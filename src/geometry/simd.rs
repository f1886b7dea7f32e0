//! The CPU's wider vectors for the hottest loops, with the same answers.
//!
//! The release build targets plain x86-64 (SSE2: two f64 lanes), so that one binary runs on any
//! x86-64 CPU. The loops that take most of a solve (the Sampson distances of the hypotheses the
//! search scores, the multibody refinement's cost and system) are also compiled for AVX2 (four lanes)
//! and chosen at run time when the CPU has it ([`avx2`]). The answers are the same bit for bit on
//! either path: the same IEEE operations in the same order, lanes only across independent values
//! (Rust never fuses a multiply and an add, nor reorders a sum, unless the code asks), and no FMA is
//! enabled. Tests compare both paths bit for bit.

/// Whether this CPU has AVX2 (x86-64; std caches the answer after the first call).
#[inline]
pub fn avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
