//! Which instruction set the steppers' hot loop is compiled for.
//!
//! The release profile targets baseline x86-64 (two f64 per SSE2 register);
//! the steps' r-long loops and four-lane sums ([`crate::solver::dense`]) fill
//! AVX2's four lanes exactly, so each stepper compiles its step body twice
//! and picks the AVX2 copy at run time when the CPU has it. Both copies give
//! bit-identical results: AVX2 only widens the lanes, no operation is
//! reordered, and fused multiply–add (a different rounding) is not enabled.

/// Whether the CPU runs AVX2 (detected once, cached by std).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}
