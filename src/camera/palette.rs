//! Colours: the materials in the visible palette and in the thermal one, the haze, the smoke,
//! and the fire-colour test a person and a test can both apply.
//!
//! The visible palette keeps one promise: only the fire is "fire-coloured" (sRGB R ≥ 200,
//! G 80–220, B ≤ 90). Every other colour has R − B ≤ `MAX_RED_OVER_BLUE` < 110, and the
//! renderer only scales colours down (light, scorch), mixes them (smoke, haze) and adds grey
//! (flashes, exhaust) — none of which can raise R − B past that bound — so no other pixel can
//! reach R ≥ 200 with B ≤ 90. The fire itself is kept well inside its range, since H.264
//! shifts colours a little.

use super::material::{GroundKind, Part, Smoke};

/// The fire-colour range (issue 17): what a person and a test call "fire" in the picture.
pub fn is_fire_colour(rgb: [u8; 3]) -> bool {
    rgb[0] >= 200 && (80..=220).contains(&rgb[1]) && rgb[2] <= 90
}

/// The most any colour but the fire's has of red over blue (see the module's note).
#[cfg(test)]
const MAX_RED_OVER_BLUE: f32 = 100.0;

/// A colour's red, green and blue, 0..255, and a fourth lane that is always 0: four lanes fill
/// one SIMD register, so a colour stays in one register from its surface to its bytes (three
/// lanes went through memory between the branches of a surface, and stalled on it).
pub(crate) type Rgb = [f32; 4];

const fn rgb(r: f32, g: f32, b: f32) -> Rgb {
    [r, g, b, 0.0]
}

/// Colours one kind of building is made of.
struct Building {
    wall: Rgb,
    band: Rgb,
    frame: Rgb,
    glass_dark: Rgb,
    glass_lit: Rgb,
    roof: Rgb,
}

/// By `Skin::kind`: the concrete building with the fire, a brick one, an office tower, a
/// plastered one across the street.
const BUILDINGS: [Building; 4] = [
    Building {
        wall: rgb(198.0, 188.0, 172.0),
        band: rgb(150.0, 143.0, 134.0),
        frame: rgb(226.0, 226.0, 222.0),
        glass_dark: rgb(48.0, 64.0, 88.0),
        glass_lit: rgb(104.0, 122.0, 146.0),
        roof: rgb(108.0, 105.0, 102.0),
    },
    Building {
        wall: rgb(164.0, 96.0, 80.0),
        band: rgb(120.0, 82.0, 72.0),
        frame: rgb(210.0, 205.0, 195.0),
        glass_dark: rgb(40.0, 52.0, 70.0),
        glass_lit: rgb(90.0, 104.0, 124.0),
        roof: rgb(90.0, 86.0, 84.0),
    },
    Building {
        wall: rgb(128.0, 138.0, 150.0),
        band: rgb(100.0, 108.0, 118.0),
        frame: rgb(170.0, 178.0, 188.0),
        glass_dark: rgb(44.0, 70.0, 100.0),
        glass_lit: rgb(96.0, 130.0, 168.0),
        roof: rgb(96.0, 98.0, 102.0),
    },
    Building {
        wall: rgb(206.0, 196.0, 176.0),
        band: rgb(170.0, 160.0, 146.0),
        frame: rgb(236.0, 236.0, 232.0),
        glass_dark: rgb(50.0, 62.0, 80.0),
        glass_lit: rgb(108.0, 120.0, 140.0),
        roof: rgb(120.0, 110.0, 100.0),
    },
];

const GRASS: Rgb = rgb(92.0, 108.0, 80.0);
const GRASS_LINE: Rgb = rgb(146.0, 150.0, 132.0);
const PAVEMENT: Rgb = rgb(150.0, 148.0, 144.0);
const PAVEMENT_LINE: Rgb = rgb(112.0, 110.0, 108.0);
const ROAD: Rgb = rgb(74.0, 76.0, 80.0);
const ROAD_LINE: Rgb = rgb(222.0, 222.0, 214.0);
const SKY_ZENITH: Rgb = rgb(72.0, 122.0, 204.0);
const SKY_HORIZON: Rgb = rgb(188.0, 206.0, 226.0);
const SUN: Rgb = rgb(255.0, 250.0, 238.0);
const SMOKE_LOW: Rgb = rgb(56.0, 56.0, 60.0);
const SMOKE_HIGH: Rgb = rgb(138.0, 138.0, 144.0);
/// The fire's glow on the wall around the window, at full warmth.
const GLOW: Rgb = rgb(34.0, 14.0, 0.0);
/// The rocket's body in the visible picture.
pub(crate) const ROCKET_BODY: [f32; 3] = [200.0, 202.0, 208.0];

/// Haze: half the contrast is lost at this depth, m.
pub(crate) const HAZE_M: f32 = 700.0;

#[inline]
fn mix(a: Rgb, b: Rgb, f: f32) -> Rgb {
    [
        a[0] + (b[0] - a[0]) * f,
        a[1] + (b[1] - a[1]) * f,
        a[2] + (b[2] - a[2]) * f,
        a[3] + (b[3] - a[3]) * f,
    ]
}

#[inline]
fn scale(a: Rgb, k: f32) -> Rgb {
    [a[0] * k, a[1] * k, a[2] * k, a[3] * k]
}

#[inline]
fn add(a: Rgb, b: Rgb) -> Rgb {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]
}

/// A palette: what each kind of surface, the smoke and the haze look like in it, and how its
/// values blend.
pub(crate) trait Palette {
    type Value: Copy;
    /// `elevation`: the sine of the ray's angle above the horizon; `sun`: the cosine of its
    /// angle to the sun.
    fn sky(&self, elevation: f32, sun: f32) -> Self::Value;
    /// `tone` 0..1 varies the ground's tiles; `line` 0..1: how much of the pixel is a painted
    /// or paving line; `scorch` 0..1 where a rocket struck.
    fn ground(
        &self,
        kind: GroundKind,
        tone: f32,
        line: f32,
        light: f32,
        scorch: f32,
    ) -> Self::Value;
    /// A wall of building `kind`; `warmth` 0..1 near the fire, `scorch` 0..1 where a rocket hit.
    fn facade(&self, kind: usize, part: Part, light: f32, warmth: f32, scorch: f32) -> Self::Value;
    fn roof(&self, kind: usize, light: f32) -> Self::Value;
    /// The fire in the open window: `heat` 1 at its base to 0 at the flame tips.
    fn flame(&self, heat: f32, flicker: f32) -> Self::Value;
    /// The smoke-filled top of the burning room; `glow` 1 just above the flames.
    fn embers(&self, glow: f32) -> Self::Value;
    fn smoke(&self, s: &Smoke) -> Self::Value;
    fn haze(&self) -> Self::Value;
    fn blend(&self, a: Self::Value, b: Self::Value, f: f32) -> Self::Value;
    fn rgb(&self, v: Self::Value) -> [u8; 3];
}

/// A value 0..255 rounded (ties to even) to a byte, clamped: added to 2²³, an f32 keeps its
/// whole part in its low mantissa bits. Fewer instructions than `as u8`'s saturating
/// conversion, three times a pixel.
#[inline]
fn to_byte(c: f32) -> u8 {
    let c = if c > 0.0 { c } else { 0.0 };
    let c = if c < 255.0 { c } else { 255.0 };
    (c + 8_388_608.0).to_bits() as u8
}

/// The visible picture, in sRGB values 0..255.
pub(crate) struct Visible;

impl Palette for Visible {
    type Value = Rgb;

    #[inline]
    fn sky(&self, elevation: f32, sun: f32) -> Rgb {
        let e = elevation.clamp(0.0, 1.0);
        let up = 1.0 - (1.0 - e) * (1.0 - e) * (1.0 - e);
        let sky = mix(SKY_HORIZON, SKY_ZENITH, up);
        if sun > 0.99965 {
            SUN
        } else if sun > 0.985 {
            let halo = 60.0 * ((sun - 0.985) / 0.015).powi(2);
            add(sky, rgb(halo, halo, halo))
        } else {
            sky
        }
    }

    #[inline]
    fn ground(&self, kind: GroundKind, tone: f32, line: f32, light: f32, scorch: f32) -> Rgb {
        let (base, paint) = match kind {
            GroundKind::Grass => (scale(GRASS, 0.9 + 0.2 * tone), GRASS_LINE),
            GroundKind::Pavement => (scale(PAVEMENT, 0.95 + 0.1 * tone), PAVEMENT_LINE),
            GroundKind::Road => (ROAD, ROAD_LINE),
        };
        scale(mix(base, paint, line), light * (1.0 - 0.8 * scorch))
    }

    #[inline]
    fn facade(&self, kind: usize, part: Part, light: f32, warmth: f32, scorch: f32) -> Rgb {
        let b = &BUILDINGS[kind];
        let base = match part {
            Part::Wall => b.wall,
            Part::Band => b.band,
            Part::Frame => b.frame,
            Part::Glass { tint } => mix(b.glass_dark, b.glass_lit, tint),
        };
        let lit = scale(base, light);
        scale(add(lit, scale(GLOW, warmth)), 1.0 - 0.82 * scorch)
    }

    #[inline]
    fn roof(&self, kind: usize, light: f32) -> Rgb {
        scale(BUILDINGS[kind].roof, light)
    }

    #[inline]
    fn flame(&self, heat: f32, flicker: f32) -> Rgb {
        rgb(
            236.0 + 12.0 * heat,
            112.0 + 72.0 * heat + 22.0 * (flicker - 0.5),
            22.0 + 30.0 * heat * heat,
        )
    }

    #[inline]
    fn embers(&self, glow: f32) -> Rgb {
        rgb(66.0 + 58.0 * glow, 44.0 + 24.0 * glow, 38.0 + 4.0 * glow)
    }

    #[inline]
    fn smoke(&self, s: &Smoke) -> Rgb {
        mix(SMOKE_LOW, SMOKE_HIGH, s.rise)
    }

    fn haze(&self) -> Rgb {
        SKY_HORIZON
    }

    #[inline]
    fn blend(&self, a: Rgb, b: Rgb, f: f32) -> Rgb {
        mix(a, b, f)
    }

    #[inline]
    fn rgb(&self, v: Rgb) -> [u8; 3] {
        // All four lanes alike, so that they are converted as one vector.
        let [r, g, b, _] = v.map(to_byte);
        [r, g, b]
    }
}

/// The thermal picture: a temperature-like value 0 (cold sky) .. 1 (the fire), shown white-hot.
/// The palette's red never exceeds its blue, so nothing in it is fire-coloured either.
pub(crate) struct Thermal {
    table: [[u8; 3]; 256],
}

impl Thermal {
    pub fn new() -> Self {
        let mut table = [[0u8; 3]; 256];
        for (i, entry) in table.iter_mut().enumerate() {
            let v = i as f64 / 255.0;
            *entry = [
                (250.0 * v.powf(1.15)).round() as u8,
                (252.0 * v).round() as u8,
                (255.0 * v.powf(0.85)).round() as u8,
            ];
        }
        Self { table }
    }

    /// The palette's colour of value `v` (0..1).
    pub fn colour(&self, v: f32) -> [u8; 3] {
        // `as u8` saturates: values outside 0..1 take the table's ends.
        self.table[usize::from((v * 255.0 + 0.5) as u8)]
    }
}

/// Thermal values of the rocket's body and of anything burning (flash, exhaust).
pub(crate) const ROCKET_BODY_HEAT: f32 = 0.55;

impl Palette for Thermal {
    type Value = f32;

    #[inline]
    fn sky(&self, elevation: f32, _sun: f32) -> f32 {
        0.04 + 0.1 * (1.0 - elevation.clamp(0.0, 1.0))
    }

    #[inline]
    fn ground(&self, kind: GroundKind, tone: f32, _line: f32, _light: f32, scorch: f32) -> f32 {
        let base = match kind {
            GroundKind::Grass => 0.28 + 0.06 * tone,
            GroundKind::Pavement => 0.33,
            GroundKind::Road => 0.37,
        };
        base + 0.1 * scorch
    }

    #[inline]
    fn facade(&self, _kind: usize, part: Part, light: f32, warmth: f32, scorch: f32) -> f32 {
        let base = match part {
            // Glass reflects the cold sky.
            Part::Glass { tint } => 0.18 + 0.04 * tint,
            Part::Frame => 0.28,
            Part::Wall | Part::Band => 0.30,
        };
        base + 0.06 * light + 0.40 * warmth + 0.05 * scorch
    }

    #[inline]
    fn roof(&self, _kind: usize, light: f32) -> f32 {
        0.3 + 0.08 * light
    }

    #[inline]
    fn flame(&self, _heat: f32, flicker: f32) -> f32 {
        0.93 + 0.07 * flicker
    }

    #[inline]
    fn embers(&self, glow: f32) -> f32 {
        0.78 + 0.08 * glow
    }

    #[inline]
    fn smoke(&self, s: &Smoke) -> f32 {
        0.62 - 0.2 * s.rise
    }

    fn haze(&self) -> f32 {
        0.12
    }

    #[inline]
    fn blend(&self, a: f32, b: f32, f: f32) -> f32 {
        a + (b - a) * f
    }

    #[inline]
    fn rgb(&self, v: f32) -> [u8; 3] {
        self.colour(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_flame_has_the_fire_colour_and_every_other_colour_keeps_the_bound() {
        let red_over_blue = |c: Rgb| c[0] - c[2];
        let mut others: Vec<Rgb> = vec![
            GRASS,
            GRASS_LINE,
            PAVEMENT,
            PAVEMENT_LINE,
            ROAD,
            ROAD_LINE,
            SKY_ZENITH,
            SKY_HORIZON,
            SUN,
            SMOKE_LOW,
            SMOKE_HIGH,
            rgb(ROCKET_BODY[0], ROCKET_BODY[1], ROCKET_BODY[2]),
        ];
        for b in &BUILDINGS {
            others.extend([b.wall, b.band, b.frame, b.glass_dark, b.glass_lit, b.roof]);
        }
        // The glow adds to the wall of the burning building only.
        let hottest_wall = rgb(
            BUILDINGS[0].wall[0] + GLOW[0],
            0.0,
            BUILDINGS[0].wall[2] + GLOW[2],
        );
        others.push(hottest_wall);
        others.push(Visible.embers(1.0));
        for c in others {
            assert!(red_over_blue(c) <= MAX_RED_OVER_BLUE, "{c:?}");
        }
        // The flame at every heat and flicker: well inside the range (H.264 margin ≥ 20).
        for i in 0..=20 {
            for j in 0..=20 {
                let c = Visible.flame(i as f32 / 20.0, j as f32 / 20.0 * 0.999);
                assert!(
                    c[0] >= 220.0 && c[1] >= 100.0 && c[1] <= 200.0 && c[2] <= 70.0,
                    "{c:?}"
                );
                assert!(is_fire_colour(Visible.rgb(c)));
            }
        }
    }

    #[test]
    fn bytes_are_rounded_and_clamped() {
        for (c, want) in [(0.0, 0), (0.49, 0), (0.51, 1), (127.6, 128), (254.7, 255)] {
            assert_eq!(to_byte(c), want, "{c}");
        }
        for (c, want) in [(-3.0, 0), (255.0, 255), (300.0, 255), (1e9, 255), (-1e9, 0)] {
            assert_eq!(to_byte(c), want, "{c}");
        }
    }

    #[test]
    fn the_fire_colour_test_has_its_edges() {
        assert!(is_fire_colour([200, 80, 90]));
        assert!(is_fire_colour([255, 220, 0]));
        assert!(!is_fire_colour([199, 150, 40]));
        assert!(!is_fire_colour([240, 79, 40]));
        assert!(!is_fire_colour([240, 221, 40]));
        assert!(!is_fire_colour([240, 150, 91]));
    }

    #[test]
    fn the_thermal_palette_is_white_hot_and_never_fire_coloured() {
        let t = Thermal::new();
        assert_eq!(t.colour(0.0), [0, 0, 0]);
        assert_eq!(t.colour(1.0), [250, 252, 255]);
        let mut previous = 0u32;
        for i in 0..=255 {
            let c = t.colour(i as f32 / 255.0);
            assert!(c[0] <= c[2] && !is_fire_colour(c), "{c:?}");
            let sum: u32 = c.iter().map(|&x| u32::from(x)).sum();
            assert!(sum >= previous, "brighter as it is hotter");
            previous = sum;
        }
        // The fire is the hottest thing in the scene.
        let coolest_fire = t.flame(0.0, 0.0);
        let warmest_wall = t.facade(0, Part::Wall, 1.0, 1.0, 1.0);
        let embers = t.embers(1.0);
        assert!(
            coolest_fire > embers && embers > warmest_wall,
            "{coolest_fire} {embers} {warmest_wall}"
        );
        assert!(t.sky(0.0, 0.0) < 0.2);
    }
}
