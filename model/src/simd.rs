//! The simulator's and the NEES's AVX copies: one run-time check and one `unsafe` for all of
//! them.
//!
//! The build targets baseline x86-64 (SSE2), so the binary runs on any x86-64 CPU. A hot body
//! written once as a [`Kernel`] is compiled twice: as it is, and inside a function compiled
//! for AVX, which [`with_avx`] calls where the CPU has AVX (detected at run time). Without FMA
//! each operation is the baseline's, in its order, so both copies give the same bits (each
//! kernel's test compares them). What AVX buys is the VEX encoding's three-operand forms
//! (no register copies ahead of SSE2's two-operand ones) and 256-bit lanes where LLVM pairs
//! values. The kernel learns which copy it is compiled in (`AVX`), so that the AVX copy can
//! inline what the baseline copy keeps out of line where that measured better there.
//!
//! `nav::update::with_avx2` is the AVX2 counterpart for the filter's kernels.

/// A body [`with_avx`] compiles twice. `run` must be `#[inline(always)]` (so that it is
/// inlined into the AVX copy: a closure is not).
pub(crate) trait Kernel {
    /// What the kernel returns.
    type Out;
    /// The kernel's body; `AVX`: true in the copy compiled for AVX (where the kernel may
    /// inline more), false in the baseline copy.
    fn run<const AVX: bool>(self) -> Self::Out;
}

/// `k.run()` compiled for AVX (without FMA: the same roundings as the baseline build) where
/// the CPU has it, the baseline build otherwise.
#[inline(always)]
pub(crate) fn with_avx<K: Kernel>(k: K) -> K::Out {
    #[cfg(target_arch = "x86_64")]
    if available() {
        #[allow(
            unsafe_code,
            reason = "the AVX copy of a kernel, called after the run-time CPU check"
        )]
        // SAFETY: the CPU supports AVX (checked at run time just above).
        return unsafe { run_avx(k) };
    }
    k.run::<false>()
}

/// `k.run()` compiled for AVX and FMA where the CPU has both (the kernel's `mul_add`s then
/// one instruction each; elsewhere the library's `fma`: the same bits).
#[inline(always)]
pub(crate) fn with_avx_fma<K: Kernel>(k: K) -> K::Out {
    #[cfg(target_arch = "x86_64")]
    if available_fma() {
        #[allow(
            unsafe_code,
            reason = "the AVX and FMA copy of a kernel, called after the run-time CPU check"
        )]
        // SAFETY: the CPU supports AVX and FMA (checked at run time just above).
        return unsafe { run_avx_fma(k) };
    }
    k.run::<false>()
}

/// True when the CPU has AVX and FMA.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn available_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx") && std::arch::is_x86_feature_detected!("fma")
}

/// [`with_avx_fma`]'s AVX and FMA copy of `k`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx,fma")]
#[inline(never)]
fn run_avx_fma<K: Kernel>(k: K) -> K::Out {
    k.run::<true>()
}

/// True when the CPU has AVX (x86-64, detected once at run time and cached by std).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn available() -> bool {
    std::arch::is_x86_feature_detected!("avx")
}

/// [`with_avx`]'s AVX copy of `k`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline(never)]
fn run_avx<K: Kernel>(k: K) -> K::Out {
    k.run::<true>()
}

/// `k`'s AVX copy where the CPU has AVX, `None` otherwise: for the tests that compare the two
/// copies bit for bit (the baseline copy is `k.run::<false>()`).
#[cfg(test)]
pub(crate) fn avx_copy<K: Kernel>(k: K) -> Option<K::Out> {
    #[cfg(target_arch = "x86_64")]
    if available() {
        return Some(with_avx(k));
    }
    let _ = k;
    None
}

/// `a` and `b` are the same postcard bytes: the state two copies of a kernel left behind.
#[cfg(test)]
#[track_caller]
pub(crate) fn assert_same_bytes<T: serde::Serialize + ?Sized>(a: &T, b: &T) {
    assert_eq!(
        postcard::to_allocvec(a).unwrap(),
        postcard::to_allocvec(b).unwrap()
    );
}
