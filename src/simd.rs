//! Run-time choice of the instruction set for the hot loops.
//!
//! The kernels are written once, in plain Rust, and compiled three times: for the x86-64
//! baseline (SSE2, the portable path), with AVX2 and with AVX-512F enabled (function
//! multiversioning with `#[target_feature]`). The widest level the CPU supports is chosen at
//! run time, so no build flag such as `target-cpu=native` is needed. Rust never contracts
//! `a * b + c` into a fused multiply-add and `sqrt` is correctly rounded, so every level gives
//! bit-identical results (tests/bitwise_simd.rs checks it). For the Hertz law the widest levels also
//! have hand-written kernels ([`crate::kernels`]) with the same operations in the same order.
//!
//! `GRANCHAIN_SIMD=scalar|avx2|avx512` caps the level (for tests and benchmarks).

use std::sync::OnceLock;

/// An instruction-set level for the kernels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    /// Baseline code for the target (on x86-64: SSE2).
    Portable,
    /// AVX2 (256-bit vectors).
    Avx2,
    /// AVX-512F (512-bit vectors).
    Avx512,
}

impl Level {
    /// The level's name in reports (`portable`, `avx2`, `avx512`).
    pub fn name(self) -> &'static str {
        match self {
            Level::Portable => "portable",
            Level::Avx2 => "avx2",
            Level::Avx512 => "avx512",
        }
    }

    /// Every level this CPU can run.
    pub fn supported() -> Vec<Level> {
        [Level::Portable, Level::Avx2, Level::Avx512]
            .into_iter()
            .filter(|l| *l <= hardware())
            .collect()
    }
}

fn hardware() -> Level {
    #[cfg(target_arch = "x86_64")]
    {
        if is_x86_feature_detected!("avx512f") {
            return Level::Avx512;
        }
        if is_x86_feature_detected!("avx2") {
            return Level::Avx2;
        }
    }
    Level::Portable
}

/// The level the kernels use: the hardware's, capped by `GRANCHAIN_SIMD`.
pub fn level() -> Level {
    static LEVEL: OnceLock<Level> = OnceLock::new();
    *LEVEL.get_or_init(|| {
        let hw = hardware();
        let cap = match std::env::var("GRANCHAIN_SIMD").as_deref() {
            Ok("scalar") | Ok("portable") => Level::Portable,
            Ok("avx2") => Level::Avx2,
            _ => Level::Avx512,
        };
        hw.min(cap)
    })
}

/// Call `$body` (an expression using only `#[inline(always)]` code) compiled for `$level`.
#[macro_export]
#[doc(hidden)]
macro_rules! dispatch {
    ($level:expr, $body:expr) => {{
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx512f")]
            unsafe fn avx512<R>(f: impl FnOnce() -> R) -> R {
                f()
            }
            #[target_feature(enable = "avx2")]
            unsafe fn avx2<R>(f: impl FnOnce() -> R) -> R {
                f()
            }
            match $level {
                // SAFETY: the level is never above what `simd::hardware` detected.
                $crate::simd::Level::Avx512 => unsafe { avx512(|| $body) },
                $crate::simd::Level::Avx2 => unsafe { avx2(|| $body) },
                $crate::simd::Level::Portable => $body,
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = $level;
            $body
        }
    }};
}
