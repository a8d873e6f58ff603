//! Seeded value noise for the fire's flicker, the smoke and the textures: a pure function of
//! the coordinates and a salt drawn from the seed (`super::salts`), so a frame depends only on
//! its inputs and the fire moves smoothly from one frame to the next.

/// Adding 1.5 × 2²³ to an f32 below 2²² in magnitude leaves no bits for its fraction.
const ROUNDER: f32 = 12_582_912.0;

/// The nearest whole number (ties to even), for |x| < 2²²: two additions, where `f32::round`
/// is a libm call on x86-64's baseline (no rounding instruction) and a conversion to an integer
/// costs its saturation checks. This runs a few times a pixel. Larger values come back as
/// themselves give or take a unit, which only ever feeds a texture's hash.
#[inline]
pub(crate) fn round(x: f32) -> f32 {
    (x + ROUNDER) - ROUNDER
}

/// ⌊x⌋, for |x| < 2²² (see `round`).
#[inline]
pub(crate) fn floor(x: f32) -> f32 {
    let r = round(x);
    if r > x { r - 1.0 } else { r }
}

/// A hash of a lattice point to [0, 1).
#[inline]
pub(crate) fn hash(x: i32, y: i32, salt: u32) -> f32 {
    let mut h = (x as u32).wrapping_mul(0x9E37_79B1) ^ (y as u32).wrapping_mul(0x85EB_CA77) ^ salt;
    h ^= h >> 15;
    h = h.wrapping_mul(0x2C1B_3C6D);
    h ^= h >> 12;
    h = h.wrapping_mul(0x297A_2D39);
    h ^= h >> 15;
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// Smooth noise in [0, 1): the lattice hashes blended with a smoothstep.
#[inline]
pub(crate) fn noise(x: f32, y: f32, salt: u32) -> f32 {
    let (xf, yf) = (floor(x), floor(y));
    let (xi, yi) = (xf as i32, yf as i32);
    let (fx, fy) = (x - xf, y - yf);
    let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let a = hash(xi, yi, salt);
    let b = hash(xi + 1, yi, salt);
    let c = hash(xi, yi + 1, salt);
    let d = hash(xi + 1, yi + 1, salt);
    let top = a + (b - a) * sx;
    let bottom = c + (d - c) * sx;
    top + (bottom - top) * sy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_bounded_continuous_and_salted() {
        let mut previous = noise(0.0, 0.3, 7);
        let mut sum = 0.0;
        for i in 1..2000 {
            let x = i as f32 * 0.01;
            let n = noise(x, 0.3, 7);
            assert!((0.0..1.0).contains(&n), "{n}");
            assert!(
                (n - previous).abs() < 0.05,
                "a jump at {x}: {previous} → {n}"
            );
            previous = n;
            sum += n;
        }
        let mean = sum / 1999.0;
        assert!((0.3..0.7).contains(&mean), "{mean}");
        assert_ne!(noise(3.7, 1.2, 7), noise(3.7, 1.2, 8));
        assert_eq!(noise(3.7, 1.2, 7), noise(3.7, 1.2, 7));
    }

    #[test]
    fn floor_and_round_agree_with_the_library() {
        for i in -40_000..40_000 {
            let x = i as f32 * 0.37 + 0.001;
            assert_eq!(floor(x), x.floor(), "{x}");
            assert_eq!(round(x), x.round(), "{x}");
        }
        for x in [-2.0, 3.0, 0.0, -0.25, 4_000_000.3, -4_000_000.7] {
            assert_eq!(floor(x), x.floor(), "{x}");
        }
        assert_eq!((round(2.5), round(-0.5)), (2.0, 0.0), "ties to even");
    }
}
