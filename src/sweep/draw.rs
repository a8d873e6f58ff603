//! Per-run seeds and draws, from (sweep seed, run index) alone: never from threads, shards,
//! order or the other runs.
//!
//! - Run i's `SIM_SEED` is a bijective 24-bit mix of `(i + offset(S)) mod 2^24`, with the
//!   offset a SplitMix64 hash of S: different for every run of a sweep (up to 2^24 runs), and
//!   unrelated between sweeps of different seeds.
//! - Run i's draw of a parameter comes from its own `crate::rng` stream: the generator is
//!   seeded with SplitMix64 of (S, i) and the stream is the parameter's registry index, so
//!   adding, removing or reordering `--vary` entries never changes another parameter's draws.

use crate::rng::SimRng;

use crate::sim::scenario::{Dist, SweepSpec};

const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;
const MASK24: u32 = 0x00FF_FFFF;
/// Keeps the draws' generator seeds apart from anything else derived from S.
const DRAW_DOMAIN: u64 = 0x5357_4545_5044_5257; // "SWEEPDRW"

/// SplitMix64's finaliser.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(GOLDEN);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A bijection of 24-bit numbers (xor-shifts and odd multiplications modulo 2^24).
fn mix24(mut x: u32) -> u32 {
    x &= MASK24;
    x ^= x >> 12;
    x = x.wrapping_mul(0x0045_D9F3) & MASK24;
    x ^= x >> 11;
    x = x.wrapping_mul(0x00A3_B195) & MASK24;
    x ^= x >> 12;
    x
}

/// `SIM_SEED` of run `run` of a sweep with seed `seed` (0..=16777215).
pub fn run_seed(seed: u64, run: u64) -> u32 {
    let offset = splitmix64(seed) as u32;
    mix24(offset.wrapping_add(run as u32) & MASK24)
}

/// Rounds to 6 significant digits (what runs.csv prints exactly).
pub(crate) fn round6(x: f64) -> f64 {
    format!("{x:.5e}").parse().unwrap_or(x)
}

/// Run `run`'s values of the varied parameters, in the spec's order and the names' units.
pub fn draws(spec: &SweepSpec, run: u64) -> Vec<f64> {
    let generator_seed = splitmix64(splitmix64(spec.seed ^ DRAW_DOMAIN) ^ run.wrapping_mul(GOLDEN));
    // values: lists form a mixed-radix counter over the run index, the first fastest.
    let mut stride: u64 = 1;
    spec.vary
        .iter()
        .map(|vary| {
            let mut rng = SimRng::new(generator_seed, vary.index as u64);
            match &vary.dist {
                Dist::Uniform { low, high } => round6(low + (high - low) * rng.uniform()),
                Dist::Normal { mean, sd } => {
                    let def = &crate::params::PARAMS[vary.index];
                    // Truncated to the range: draw again until inside (at least 1 % of the
                    // normal is, as the spec checked, so 10,000 tries never run out in practice).
                    let mut x = *mean;
                    for _ in 0..10_000 {
                        let v = round6(mean + sd * rng.normal());
                        if def.check(v * vary.to_file).is_ok() {
                            x = v;
                            break;
                        }
                    }
                    x
                }
                Dist::Values(values) => {
                    let len = values.len() as u64;
                    let k = (run / stride) % len;
                    stride = stride.saturating_mul(len);
                    values[k as usize]
                }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_are_distinct_and_24_bit() {
        let mut seen = std::collections::HashSet::new();
        for i in 0..100_000 {
            let s = run_seed(42, i);
            assert!(s <= MASK24);
            assert!(seen.insert(s), "run {i} repeats a seed");
        }
        assert_ne!(run_seed(1, 0), run_seed(2, 0));
    }

    #[test]
    fn mix24_is_a_bijection() {
        let mut seen = vec![false; 1 << 24];
        for x in 0..(1u32 << 24) {
            let y = mix24(x) as usize;
            assert!(!seen[y]);
            seen[y] = true;
        }
    }

    #[test]
    fn rounding_keeps_six_digits() {
        assert_eq!(round6(7.123_456_789), 7.123_46);
        assert_eq!(round6(1.234_567_8e-7), 1.234_57e-7);
        assert_eq!(format!("{}", round6(0.1 + 0.2)), "0.3");
    }
}
