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
    blend(x, y, |i, j| hash(i, j, salt))
}

/// `noise` from the lattice's values `lattice(i, j)`.
#[inline(always)]
fn blend(x: f32, y: f32, lattice: impl Fn(i32, i32) -> f32) -> f32 {
    let (xf, yf) = (floor(x), floor(y));
    let (xi, yi) = (xf as i32, yf as i32);
    let (fx, fy) = (x - xf, y - yf);
    let (sx, sy) = (fx * fx * (3.0 - 2.0 * fx), fy * fy * (3.0 - 2.0 * fy));
    let a = lattice(xi, yi);
    let b = lattice(xi + 1, yi);
    let c = lattice(xi, yi + 1);
    let d = lattice(xi + 1, yi + 1);
    let top = a + (b - a) * sx;
    let bottom = c + (d - c) * sx;
    top + (bottom - top) * sy
}

/// `noise` with one salt whose lattice hashes over a rectangle are worked out once (a frame's
/// smoke samples a few hundred lattice points, a hundred thousand times): the very same
/// values, a lookup instead of four hashes a sample. Points outside the rectangle are hashed.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct NoiseTable {
    salt: u32,
    x0: i32,
    y0: i32,
    width: u32,
    height: u32,
    values: Vec<f32>,
}

impl NoiseTable {
    /// The table for samples with x in `xs` and y in `ys` (each `(low, high)`).
    pub fn new(salt: u32, xs: (f32, f32), ys: (f32, f32)) -> Self {
        let (x0, y0) = (floor(xs.0) as i32, floor(ys.0) as i32);
        let width = (floor(xs.1) as i32 - x0 + 2).max(0) as u32;
        let height = (floor(ys.1) as i32 - y0 + 2).max(0) as u32;
        let values = (0..height as i32)
            .flat_map(|j| (0..width as i32).map(move |i| hash(x0 + i, y0 + j, salt)))
            .collect();
        Self {
            salt,
            x0,
            y0,
            width,
            height,
            values,
        }
    }

    /// `noise(x, y, salt)`.
    #[inline]
    pub fn at(&self, x: f32, y: f32) -> f32 {
        blend(x, y, |i, j| {
            let (u, v) = (
                i.wrapping_sub(self.x0) as u32,
                j.wrapping_sub(self.y0) as u32,
            );
            if u < self.width && v < self.height {
                self.values[(v * self.width + u) as usize]
            } else {
                hash(i, j, self.salt)
            }
        })
    }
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
    fn the_table_gives_the_very_noise_inside_and_outside_its_rectangle() {
        let table = NoiseTable::new(99, (1.4, 4.6), (-7.3, 2.5));
        assert_eq!(table.values.len(), 5 * 12);
        for i in 0..400 {
            let (x, y) = (i as f32 * 0.037 - 2.0, i as f32 * 0.061 - 11.0);
            assert_eq!(table.at(x, y), noise(x, y, 99), "{x} {y}");
        }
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
