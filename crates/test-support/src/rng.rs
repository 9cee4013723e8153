//! The seeded generator of the randomised tests.

/// The multiplier and increment of the 64-bit linear congruential generator (Knuth's MMIX).
const A: u64 = 6364136223846793005;
const C: u64 = 1442695040888963407;

/// Uniform numbers in [-1, 1) from the 64-bit linear congruential generator, seeded with `seed`
/// (its state starts at `A·seed + C`). Each number is the state's top 53 bits, so every value is
/// exact in `f64`. For tests: fast, reproducible, and statistically plain.
pub fn lcg(seed: u64) -> impl FnMut() -> f64 {
    lcg_from_state(seed.wrapping_mul(A).wrapping_add(C))
}

/// The stream of [`lcg`] from a given starting state (the tests that mixed their seed into the
/// state their own way keep their draws).
pub fn lcg_from_state(state: u64) -> impl FnMut() -> f64 {
    let mut s = state;
    move || {
        s = s.wrapping_mul(A).wrapping_add(C);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}
