//! Deterministic numbers for the engine's unit tests (a 64-bit linear congruential generator).

/// Numbers in [-1, 1) from `seed`.
pub fn numbers(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}
