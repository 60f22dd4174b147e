//! The square-root bound of the machine the benches run on, at the SIMD level the kernels
//! use: shared by the kernel bench and the sizes bench (`#[path]`-included by both).

use granchain::simd::Level;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// Rounds of the eight square-root chains per iteration of `bound/sqrt`.
pub const SQRT_ROUNDS: u64 = 1000;

/// Doubles per vector at `level`.
pub fn width(level: Level) -> u64 {
    match level {
        Level::Avx512 => 8,
        Level::Avx2 => 4,
        Level::Portable => 2,
    }
}

pub fn sqrts_per_iter(level: Level) -> u64 {
    SQRT_ROUNDS * 8 * width(level)
}

/// [`SQRT_ROUNDS`] rounds of eight independent `y = sqrt(y) + 1` chains (start `seed`,
/// converging to 2.618: positive normal numbers throughout); returns a sum to keep them.
pub fn sqrt_chains(level: Level, seed: f64) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: the level is never above what the CPU supports (`simd::level`).
        unsafe {
            match level {
                Level::Avx512 => sqrt_chains_512(seed),
                Level::Avx2 => sqrt_chains_256(seed),
                Level::Portable => sqrt_chains_128(seed),
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = level;
        let mut y = [0.0f64; 16];
        for (k, yk) in y.iter_mut().enumerate() {
            *yk = seed + k as f64;
        }
        for _ in 0..SQRT_ROUNDS {
            for yk in y.iter_mut() {
                *yk = yk.sqrt() + 1.0;
            }
        }
        y.iter().sum()
    }
}

macro_rules! chains {
    ($name:ident, $feat:literal, $t:ty, $set1:ident, $sqrt:ident, $add:ident, $store:ident, $w:literal) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $feat)]
        unsafe fn $name(seed: f64) -> f64 {
            let one = $set1(1.0);
            let mut y: [$t; 8] = [$set1(0.0); 8];
            for (k, yk) in y.iter_mut().enumerate() {
                *yk = $set1(seed + k as f64);
            }
            for _ in 0..SQRT_ROUNDS {
                for yk in y.iter_mut() {
                    *yk = $add($sqrt(*yk), one);
                }
            }
            let mut out = [0.0f64; $w];
            let mut s = 0.0;
            for yk in y {
                // SAFETY: `out` holds one vector.
                unsafe { $store(out.as_mut_ptr(), yk) };
                s += out.iter().sum::<f64>();
            }
            s
        }
    };
}
chains!(
    sqrt_chains_512,
    "avx512f",
    __m512d,
    _mm512_set1_pd,
    _mm512_sqrt_pd,
    _mm512_add_pd,
    _mm512_storeu_pd,
    8
);
chains!(
    sqrt_chains_256,
    "avx2",
    __m256d,
    _mm256_set1_pd,
    _mm256_sqrt_pd,
    _mm256_add_pd,
    _mm256_storeu_pd,
    4
);
chains!(
    sqrt_chains_128,
    "sse2",
    __m128d,
    _mm_set1_pd,
    _mm_sqrt_pd,
    _mm_add_pd,
    _mm_storeu_pd,
    2
);

/// `f_i = max(u_i - u_{i+1}, 0)^{3/2}` for `i < f.len()` (`u` one longer), compiled for
/// `level` (plain Rust: no FMA, so the vectoriser emits the same vector square roots).
pub fn force_loop(level: Level, u: &[f64], f: &mut [f64]) {
    granchain::dispatch!(level, {
        let m = f.len();
        let (l, r) = (&u[..m], &u[1..m + 1]);
        for i in 0..m {
            let d = (l[i] - r[i]).max(0.0);
            f[i] = d * d.sqrt();
        }
    })
}
