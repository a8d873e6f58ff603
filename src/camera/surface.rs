//! What a ray's hit looks like, in either palette (visible or thermal: `Palette` colours each
//! kind of surface): the walls' window grids and floor lines, the open target window with its
//! seeded flickering fire, the ground's textures, the sky; and the smoke rising out of the
//! window.

use super::material::{GroundKind, Part, Smoke};
use super::noise::{NoiseTable, floor, hash, noise, round};
use super::palette::Palette;
use super::scene::{Hit, ROOF_FACE, ROOF_MARGIN_M, Rays, SILL_MIN_M, Surface, TARGET_FACE};
use super::vec3::V3;

/// What changes from frame to frame: the time, the seed's salts, the marks rockets left.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Moment {
    /// Simulated seconds, wrapped to keep f32 precise (the fire's pattern repeats after this).
    pub phase: f32,
    pub fire_salt: u32,
    pub smoke_salt: u32,
    pub texture_salt: u32,
    /// Where rockets struck the target wall (x, z) and the ground (x, y), local frame.
    pub wall_scorches: Vec<(f32, f32)>,
    pub ground_scorches: Vec<(f32, f32)>,
    /// One pixel's angle, rad (1 / focal length): how much ground a pixel covers.
    pub pixel_angle: f32,
    /// This frame's flame tops across the window and the plume's sway up its rise, sampled
    /// (they vary along one coordinate only, so a table spares two noises a pixel).
    flame_tops: Table,
    sway: Table,
    /// The smoke's swirl (`density`), its lattice hashed once.
    swirl: NoiseTable,
}

/// A function of one coordinate sampled at `SAMPLES + 1` points over `from..to`, read with
/// linear interpolation (clamped at the ends).
#[derive(Clone, Debug, PartialEq)]
struct Table {
    from: f32,
    per_step: f32,
    values: [f32; SAMPLES + 1],
}

const SAMPLES: usize = 128;

impl Table {
    fn new(from: f32, to: f32, f: impl Fn(f32) -> f32) -> Self {
        let step = (to - from) / SAMPLES as f32;
        Self {
            from,
            per_step: 1.0 / step,
            values: std::array::from_fn(|i| f(from + i as f32 * step)),
        }
    }

    #[inline]
    fn at(&self, x: f32) -> f32 {
        let u = ((x - self.from) * self.per_step).clamp(0.0, SAMPLES as f32 - 1e-3);
        let i = u as usize;
        let f = u - i as f32;
        self.values[i] + (self.values[i + 1] - self.values[i]) * f
    }
}

impl Moment {
    /// The moment at `phase` s with `salts` (fire, smoke, textures), the scorch marks (local
    /// frame) and one pixel's angle.
    pub fn new(
        phase: f32,
        [fire_salt, smoke_salt, texture_salt]: [u32; 3],
        wall_scorches: Vec<(f32, f32)>,
        ground_scorches: Vec<(f32, f32)>,
        pixel_angle: f32,
    ) -> Self {
        // The flames' tops rise and fall along the opening (broad swells and quick tongues),
        // lower at its sides; `s` runs across the opening, −1..1.
        let flame_tops = Table::new(-1.0, 1.0, |s| {
            let swell = noise(s * 2.2 + 10.0, phase * 2.1, fire_salt);
            let tongues = noise(s * 6.5 + 20.0, phase * 4.3, fire_salt);
            0.80 + 0.10 * (2.0 * swell - 1.0) + 0.06 * (2.0 * tongues - 1.0) - 0.12 * s * s
        });
        let sway = Table::new(0.0, PLUME_M, |rise| {
            (2.0 * noise(rise * 0.25 - phase * 0.3, 5.0, smoke_salt) - 1.0) * rise * ALONG_SWAY
        });
        Self {
            phase,
            fire_salt,
            smoke_salt,
            texture_salt,
            wall_scorches,
            ground_scorches,
            pixel_angle,
            flame_tops,
            sway,
            swirl: NoiseTable::new(
                smoke_salt,
                (swirl_x(-1.0, 0.0), swirl_x(1.0, SHEET_SHIFT)),
                (swirl_y(0.0, phase), swirl_y(PLUME_M, phase)),
            ),
        }
    }
}

/// The fire's pattern repeats after this many seconds (f32 keeps its precision below it).
pub(crate) const PHASE_PERIOD_S: f64 = 4096.0;

/// The width of a window's frame, m.
const FRAME_M: f32 = 0.06;
/// Half the height of a floor line, m.
const BAND_HALF_M: f32 = 0.09;
/// How far the fire warms the wall around the window, m.
const WARM_REACH_M: f32 = 3.0;
/// A scorch mark's radius on the wall and on the ground, m.
const WALL_SCORCH_M: f32 = 0.35;
const GROUND_SCORCH_M: f32 = 0.6;

/// The colour (or heat) in `palette` of `hit`, on the ray `d` from `rays.origin`.
#[inline(always)]
pub(crate) fn surface<P: Palette>(
    rays: &Rays,
    m: &Moment,
    palette: &P,
    d: V3,
    hit: Hit,
) -> P::Value {
    match hit.surface {
        Surface::Sky => sky(rays, palette, d, 1.0 / d.length()),
        Surface::Ground => {
            let p = rays.origin + d * hit.t;
            ground(rays, m, palette, p, pixels_per_m(m, d, hit.t))
        }
        Surface::Face { block, face } => {
            let p = rays.origin + d * hit.t;
            let b = &rays.scene.blocks[usize::from(block)];
            if face == ROOF_FACE {
                palette.roof(b.skin.kind, b.light[usize::from(face)])
            } else {
                facade(rays, m, palette, usize::from(block), face, p)
            }
        }
    }
}

/// The sky along `d`, whose length is `1 / inv_len`.
#[inline(always)]
pub(crate) fn sky<P: Palette>(rays: &Rays, palette: &P, d: V3, inv_len: f32) -> P::Value {
    palette.sky(d.z * inv_len, d.dot(rays.scene.sun) * inv_len)
}

#[inline(always)]
fn facade<P: Palette>(rays: &Rays, m: &Moment, palette: &P, k: usize, face: u8, p: V3) -> P::Value {
    let b = &rays.scene.blocks[k];
    let (s, g) = (&b.skin, &b.grids[usize::from(face.min(3))]);
    let along = if face < 2 { p.y } else { p.x };
    let column = round((along - g.centre) * s.per_column);
    let da = along - g.centre - column * s.column;
    let row = round((p.z - s.row_centre) * s.per_storey);
    let dz = p.z - s.row_centre - row * s.storey;
    let row_z = s.row_centre + row * s.storey;
    let (hw, hh) = s.half_window;
    // `&`, not `&&`: no branches to mispredict at every window's edge.
    let in_window = (column.abs() <= g.columns)
        & (row_z - hh >= SILL_MIN_M)
        & (row_z + hh <= b.hi.z - ROOF_MARGIN_M)
        & (da.abs() < hw)
        & (dz.abs() < hh);
    let target_wall = k == 0 && face == TARGET_FACE;
    if target_wall && in_window && column == 0.0 && row == 0.0 {
        return opening(m, palette, da / hw, dz / hh);
    }
    let (warmth, scorch) = if target_wall {
        (
            warmth(rays, p),
            scorch_at(&m.wall_scorches, p.x, p.z, WALL_SCORCH_M),
        )
    } else {
        (0.0, 0.0)
    };
    let part = if in_window {
        if hw - da.abs() < FRAME_M || hh - dz.abs() < FRAME_M {
            Part::Frame
        } else {
            let cell = hash(
                column as i32,
                row as i32,
                m.texture_salt ^ (k as u32 * 8 + u32::from(face)),
            );
            Part::Glass { tint: cell }
        }
    } else if (dz.abs() - s.storey / 2.0).abs() < BAND_HALF_M {
        Part::Band
    } else {
        Part::Wall
    };
    palette.facade(s.kind, part, b.light[usize::from(face)], warmth, scorch)
}

/// A tile that lies in one cell's plain wall (see `plain_wall`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum WallTile<V> {
    /// Clear of the fire's warmth too: every pixel has this value.
    Plain(V),
    /// On the target wall within the fire's reach: each pixel is `warm_wall` at its point.
    Warm,
}

/// What a tile of face `face` of block `k` whose corners (`corners`, local frame) all lie in
/// one cell's plain wall (clear of its window and floor lines and of every scorch mark) looks
/// like, such that every pixel of it gets the very value `facade` would give it. None when the
/// tile may hold anything else. (The tile's points lie in the convex hull of its corners' on
/// the face; a centimetre's margin covers rounding.)
pub(crate) fn plain_wall<P: Palette>(
    rays: &Rays,
    m: &Moment,
    palette: &P,
    k: u8,
    face: u8,
    corners: &[V3; 4],
) -> Option<WallTile<P::Value>> {
    const MARGIN_M: f32 = 0.01;
    if face >= 4 {
        return None;
    }
    let (k, face_index) = (usize::from(k), usize::from(face));
    let b = &rays.scene.blocks[k];
    let (s, g) = (&b.skin, &b.grids[face_index]);
    let (mut a0, mut a1, mut z0, mut z1) = (
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
    );
    for p in corners {
        let along = if face < 2 { p.y } else { p.x };
        (a0, a1) = (a0.min(along - MARGIN_M), a1.max(along + MARGIN_M));
        (z0, z1) = (z0.min(p.z - MARGIN_M), z1.max(p.z + MARGIN_M));
    }
    let column = round((a0 - g.centre) * s.per_column);
    let row = round((z0 - s.row_centre) * s.per_storey);
    if round((a1 - g.centre) * s.per_column) != column
        || round((z1 - s.row_centre) * s.per_storey) != row
    {
        return None;
    }
    let (ca, cz) = (g.centre + column * s.column, s.row_centre + row * s.storey);
    let (hw, hh) = s.half_window;
    let clear_of_window = a1 < ca - hw || a0 > ca + hw || z1 < cz - hh || z0 > cz + hh;
    let clear_of_bands =
        z0 > cz - s.storey / 2.0 + BAND_HALF_M && z1 < cz + s.storey / 2.0 - BAND_HALF_M;
    if !(clear_of_window && clear_of_bands) {
        return None;
    }
    if k == 0 && face == TARGET_FACE {
        // Outside this box `warmth` is exactly 0.
        let o = &rays.scene.opening;
        let warm = a1 >= -o.half_width - WARM_REACH_M
            && a0 <= o.half_width + WARM_REACH_M
            && z1 >= o.centre_z - o.half_height - WARM_REACH_M / 1.5
            && z0 <= o.centre_z + o.half_height + WARM_REACH_M / 0.6;
        let scorched = m.wall_scorches.iter().any(|&(x, z)| {
            let dx = (a0 - x).max(x - a1).max(0.0);
            let dz = (z0 - z).max(z - z1).max(0.0);
            dx * dx + dz * dz < WALL_SCORCH_M * WALL_SCORCH_M
        });
        if scorched {
            return None;
        }
        if warm {
            return Some(WallTile::Warm);
        }
    }
    Some(WallTile::Plain(palette.facade(
        s.kind,
        Part::Wall,
        b.light[face_index],
        0.0,
        0.0,
    )))
}

/// `facade`'s value at `p` on face `face` of block `k` where it is plain wall, warmed by the
/// fire and not scorched (a `WallTile::Warm` tile).
#[inline(always)]
pub(crate) fn warm_wall<P: Palette>(rays: &Rays, palette: &P, k: u8, face: u8, p: V3) -> P::Value {
    let b = &rays.scene.blocks[usize::from(k)];
    let light = b.light[usize::from(face)];
    palette.facade(b.skin.kind, Part::Wall, light, warmth(rays, p), 0.0)
}

/// The fire seen in the open window; `s` across (−1..1), `v` up (−1..1) the opening.
fn opening<P: Palette>(m: &Moment, palette: &P, s: f32, v: f32) -> P::Value {
    let r = (v + 1.0) / 2.0;
    let top = m.flame_tops.at(s);
    if r < top {
        // Bright streaks carried up the flames.
        let flicker = noise(s * 5.0 + 40.0, r * 2.5 - m.phase * 4.0, m.fire_salt);
        palette.flame(1.0 - r / top, flicker)
    } else {
        palette.embers(1.0 - (r - top) / (1.0 - top))
    }
}

/// How much the fire warms the wall at `p`: most just above the window, where the smoke
/// pours out, falling off smoothly to nothing `WARM_REACH_M` from it.
fn warmth(rays: &Rays, p: V3) -> f32 {
    let o = &rays.scene.opening;
    if p.x.abs() > o.half_width + WARM_REACH_M {
        return 0.0;
    }
    let ex = (p.x.abs() - o.half_width).max(0.0);
    let ez = p.z - o.centre_z;
    let ez = if ez > o.half_height {
        (ez - o.half_height) * 0.6
    } else if ez < -o.half_height {
        (-ez - o.half_height) * 1.5
    } else {
        0.0
    };
    let q = 1.0 - (ex * ex + ez * ez) * (1.0 / (WARM_REACH_M * WARM_REACH_M));
    if q > 0.0 { q * q } else { 0.0 }
}

/// 1 at the centre of the nearest scorch mark, 0 outside every one.
#[inline]
fn scorch_at(marks: &[(f32, f32)], a: f32, b: f32, radius: f32) -> f32 {
    if marks.is_empty() {
        return 0.0;
    }
    marks
        .iter()
        .map(|&(x, y)| 1.0 - ((a - x).powi(2) + (b - y).powi(2)) / (radius * radius))
        .fold(0.0, f32::max)
}

/// How many pixels span a metre of ground where the ray `d` meets it at `t`, fewer at grazing
/// angles: the reciprocal of a pixel's footprint, so that one division serves every line.
#[inline(always)]
pub(crate) fn pixels_per_m(m: &Moment, d: V3, t: f32) -> f32 {
    let len2 = d.dot(d);
    (-d.z).max(0.02 * len2.sqrt()) / (t * len2 * m.pixel_angle)
}

/// The ground at `p`, seen `per_m` pixels to a metre (`pixels_per_m`).
#[inline(always)]
pub(crate) fn ground<P: Palette>(
    rays: &Rays,
    m: &Moment,
    palette: &P,
    p: V3,
    per_m: f32,
) -> P::Value {
    let street = rays.scene.street;
    let (kind, line) = if p.y > 0.0 && p.y < street.0 || p.y > street.1 && p.y < street.1 + 4.0 {
        let line = line_cover::<1>(p.x, 0.03, per_m).max(line_cover::<1>(p.y, 0.03, per_m));
        (GroundKind::Pavement, line)
    } else if p.y >= street.0 && p.y <= street.1 {
        // A dashed centre line: 3 m of paint every 6 m.
        let dash = p.x * (1.0 / 6.0) - floor(p.x * (1.0 / 6.0)) < 0.5;
        let centre = (street.0 + street.1) / 2.0;
        let line = if dash {
            line_cover::<1000>(p.y - centre, 0.15, per_m)
        } else {
            0.0
        };
        (GroundKind::Road, line)
    } else {
        let fine = line_cover::<5>(p.x, 0.12, per_m).max(line_cover::<5>(p.y, 0.12, per_m));
        let coarse = line_cover::<25>(p.x, 0.35, per_m).max(line_cover::<25>(p.y, 0.35, per_m));
        (GroundKind::Grass, fine.max(coarse))
    };
    let tone = hash(floor_i32(p.x * 0.2), floor_i32(p.y * 0.2), m.texture_salt);
    let scorch = scorch_at(&m.ground_scorches, p.x, p.y, GROUND_SCORCH_M);
    palette.ground(kind, tone, line, rays.scene.ground_light, scorch)
}

/// ⌊x⌋ as an integer, without a branch (the ground's tone cells fall either way at random).
#[inline]
fn floor_i32(x: f32) -> i32 {
    let i = x as i32;
    // Saturating: at i32::MIN (x beyond it, saturated) one less would overflow.
    i.saturating_sub(i32::from(i as f32 > x))
}

/// How much of a pixel (`per_m` of them to a metre) is painted by lines `width` m wide every
/// `SPACING` m, at `coord` along their normal: 1 on a line wider than the pixel, the line's
/// share of the pixel when it is narrower, their average when many lines share a pixel (so
/// far lines fade instead of flickering). Multiplications only: the spacing is a constant.
#[inline]
fn line_cover<const SPACING: u32>(coord: f32, width: f32, per_m: f32) -> f32 {
    let spacing = SPACING as f32;
    if per_m * (spacing * 0.5) <= 1.0 {
        return width * (1.0 / spacing);
    }
    let u = coord * (1.0 / spacing);
    let twice_off = 2.0 * (u - round(u)).abs() * spacing;
    // Within half of the wider of the line and the pixel.
    if twice_off < width || twice_off * per_m < 1.0 {
        (width * per_m).min(1.0)
    } else {
        0.0
    }
}

/// The plume's height above the window, m.
const PLUME_M: f32 = 14.0;
/// The plume's sheet along the wall stands this far in front of it, m.
const PLUME_OUT_M: f32 = 0.35;
/// How the sheet along the wall leans (to +x), sways at most (each way) and widens, per metre
/// of rise; it starts at 0.95 of the window's half width.
const ALONG_LEAN: f32 = 0.08;
const ALONG_SWAY: f32 = 0.06;
const ALONG_SPREAD: f32 = 0.3;
/// How the sheet out from the wall drifts out and widens per metre of rise, from a half width
/// of `OUT_HALF_M`.
const OUT_DRIFT: f32 = 0.18;
const OUT_HALF_M: f32 = 0.5;
const OUT_SPREAD: f32 = 0.25;

/// The sheets of the plume: along the wall, and out from it through the window's centre.
pub(crate) const SHEETS: usize = 2;

/// Each sheet is bounded, for culling, by this many flat boxes stacked up its rise (one box
/// would be as wide at the window as at the plume's top).
const SLABS: usize = 7;

/// Boxes (local frame, flat) that together hold each sheet, with the sheet's index.
pub(crate) fn plume_bounds(scene: &super::scene::Scene) -> Vec<(usize, V3, V3)> {
    let base = scene.opening.centre_z + scene.opening.half_height;
    let slab = PLUME_M / SLABS as f32;
    let mut boxes = Vec::with_capacity(SHEETS * SLABS);
    for i in 0..SLABS {
        let (from, to) = (i as f32 * slab, (i + 1) as f32 * slab);
        let half = scene.opening.half_width * 0.95 + (ALONG_LEAN + ALONG_SWAY + ALONG_SPREAD) * to;
        let out = PLUME_OUT_M + (OUT_DRIFT + OUT_SPREAD) * to + OUT_HALF_M;
        let (z0, z1) = (base + from, base + to);
        boxes.push((
            0,
            V3::new(-half, PLUME_OUT_M, z0),
            V3::new(half, PLUME_OUT_M, z1),
        ));
        boxes.push((1, V3::new(0.0, 0.0, z0), V3::new(0.0, out, z1)));
    }
    boxes
}

/// The smoke between the origin and the hit at `t_hit`, from the sheets `seen` says may be
/// under the pixel: two crossed sheets rising from the window's top (so the plume shows from
/// any side), their density seeded noise carried up at the smoke's speed.
#[inline(always)]
pub(crate) fn smoke(
    rays: &Rays,
    m: &Moment,
    d: V3,
    t_hit: f32,
    seen: [bool; SHEETS],
) -> Option<Smoke> {
    let o = rays.origin;
    let base = rays.scene.opening.centre_z + rays.scene.opening.half_height;
    let half_width = rays.scene.opening.half_width * 0.95;
    let mut layers = [(f32::INFINITY, 0.0f32, 0.0f32); SHEETS];
    if seen[0] && o.y > PLUME_OUT_M && d.y < 0.0 {
        let t = (PLUME_OUT_M - o.y) / d.y;
        let q = o + d * t;
        let rise = q.z - base;
        let width = half_width + ALONG_SPREAD * rise;
        let off = q.x - ALONG_LEAN * rise;
        if t < t_hit && rise > 0.0 && rise < PLUME_M && off.abs() < width + ALONG_SWAY * rise {
            let sway = m.sway.at(rise);
            let (edge, presence) = (edge_share(-d.y, d), sheet_presence(0, o));
            let alpha = density(m, (off - sway) / width, rise, edge, presence, 0.0);
            layers[0] = (t, alpha, rise);
        }
    }
    if seen[1] && d.x != 0.0 {
        let t = -o.x / d.x;
        let q = o + d * t;
        let rise = q.z - base;
        if t > 0.0 && t < t_hit && q.y > 0.0 && rise > 0.0 && rise < PLUME_M {
            let across = (q.y - PLUME_OUT_M - OUT_DRIFT * rise) / (OUT_HALF_M + OUT_SPREAD * rise);
            let (edge, presence) = (edge_share(d.x.abs(), d), sheet_presence(1, o));
            let alpha = density(m, across, rise, edge, presence, SHEET_SHIFT);
            layers[1] = (t, alpha, rise);
        }
    }
    if layers[1].0 < layers[0].0 {
        layers.swap(0, 1);
    }
    let [(t, a0, r0), (_, a1, r1)] = layers;
    let alpha = a0 + a1 * (1.0 - a0);
    (alpha > 0.0).then(|| Smoke {
        alpha,
        rise: (r0 * a0 + r1 * a1 * (1.0 - a0)) / alpha / PLUME_M,
        t,
    })
}

/// A sheet whose plane passes within `SHEET_CUT_M` of the lens shows nothing, and fades in
/// over `SHEET_FADE_M` beyond: seen from (nearly) inside its own plane, a sheet would smear
/// over the picture. The other sheet faces the camera then.
const SHEET_CUT_M: f32 = 0.05;
const SHEET_FADE_M: f32 = 0.5;
/// A sheet seen more edge-on than this (the cosine of the ray to its normal) fades out too:
/// the two sheets stand in for a volume.
const EDGE_ON: f32 = 0.3;

/// How much of sheet `sheet` shows to an eye at `eye` (local frame): 0 from inside its plane.
#[inline]
pub(crate) fn sheet_presence(sheet: usize, eye: V3) -> f32 {
    let off_plane = if sheet == 0 {
        (eye.y - PLUME_OUT_M).abs()
    } else {
        eye.x.abs()
    };
    ((off_plane - SHEET_CUT_M) / SHEET_FADE_M).clamp(0.0, 1.0)
}

/// How much of a sheet shows along the ray `d` whose component along the sheet's normal is
/// `normal` (≥ 0): all of it but edge-on (`EDGE_ON`). The square root and the divisions only
/// where the ray is that close to edge-on.
#[inline]
fn edge_share(normal: f32, d: V3) -> f32 {
    if normal * normal >= EDGE_ON * EDGE_ON * d.dot(d) {
        1.0
    } else {
        (normal / d.length() / EDGE_ON).min(1.0)
    }
}

/// The second sheet's swirl is the first's noise this far along, so the two differ.
const SHEET_SHIFT: f32 = 17.0;

/// Where the swirl's noise is sampled `across` a sheet (shifted by `sheet`) and at `rise`.
#[inline]
fn swirl_x(across: f32, sheet: f32) -> f32 {
    across * 1.6 + 3.0 + sheet
}

#[inline]
fn swirl_y(rise: f32, phase: f32) -> f32 {
    (rise - phase * 1.4) * 0.7
}

/// The plume's opacity `across` its width (−1..1) at `rise` m, seen along a ray that shows
/// `edge` of it (`edge_share`) by an eye where the sheet shows `presence`; `sheet` shifts the
/// noise so the two differ.
#[inline(always)]
fn density(m: &Moment, across: f32, rise: f32, edge: f32, presence: f32, sheet: f32) -> f32 {
    if across.abs() >= 1.0 || presence <= 0.0 {
        return 0.0;
    }
    let swirl = m.swirl.at(swirl_x(across, sheet), swirl_y(rise, m.phase));
    0.92 * (1.0 - across * across)
        * (rise / 0.25).min(1.0)
        * (1.0 - rise / PLUME_M)
        * (0.35 + 0.65 * swirl)
        * presence
        * edge
}

#[cfg(test)]
mod tests {
    use super::floor_i32;

    #[test]
    fn floor_i32_floors_and_saturates() {
        for (x, floor) in [(2.5, 2), (-2.5, -3), (-3.0, -3), (0.0, 0), (-0.25, -1)] {
            assert_eq!(floor_i32(x), floor, "{x}");
        }
        assert_eq!(floor_i32(-1e12), i32::MIN);
        assert_eq!(floor_i32(f32::NEG_INFINITY), i32::MIN);
        assert_eq!(floor_i32(1e12), i32::MAX);
        assert_eq!(floor_i32(f32::NAN), 0);
    }
}
