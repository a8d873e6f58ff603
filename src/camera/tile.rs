//! The scene drawn tile by tile: one ray through each pixel's centre, and for each tile the
//! least work that gives its pixels their exact values. A tile under one surface alone is not
//! searched; under one cell's plain wall it is one colour (or, near the fire, the wall's
//! colour warmed pixel by pixel); smoke is sampled only in tiles a sheet of the plume may
//! cover. Each kind of tile has its own loop (`paint`), so the per-pixel work of the common
//! kinds is a few operations and no test that is the same for the whole tile.

use nalgebra::Vector3;

use super::cull::{Culling, Tile};
use super::image::Image;
use super::palette::{self, Palette};
use super::projection::Pinhole;
use super::scene::{Hit, LocalFrame, Rays, Surface};
use super::surface::{self, Moment, SHEETS, WallTile, smoke};
use super::vec3::V3;

/// Pixels are drawn in square tiles of this side.
const TILE: u32 = 8;

/// How the pixels of one tile are found.
#[derive(Clone, Copy)]
enum Fill<V> {
    /// One face's plain wall: one colour.
    Plain(Surface, V),
    /// One cell's plain wall on the target face (block, face), warmed by the fire: its colour
    /// at each point.
    Warm(Surface, u8, u8),
    /// One surface, known, shaded at each point.
    Whole(Surface),
    /// Each ray searched among the blocks that may show.
    Search(u32),
}

/// The scene, one ray through each pixel's centre. The rays are `Pinhole::ray` in the local
/// frame: the forward axis plus per-row and per-column steps. A tile's rays are cast only
/// against the blocks `culling` leaves over it; when its four corners see the same face, the
/// ground or the sky and no other block can cover it, every pixel of it sees that surface
/// (each is a convex region of the image), so none is searched for.
pub(super) fn draw_scene<P: Palette>(
    rays: &Rays,
    cam: &Pinhole,
    culling: &Culling,
    moment: &Moment,
    palette: &P,
    image: &mut Image,
) {
    let (w, h) = cam.size();
    let frame: &LocalFrame = &rays.scene.frame;
    let axes = cam.attitude();
    let forward = frame.direction(&(axes * Vector3::x()));
    let right = frame.direction(&(axes * Vector3::y()));
    let down = frame.direction(&(axes * Vector3::z()));
    let (centre, f) = (cam.centre(), cam.focal_px());
    let column_step = right * (1.0 / f) as f32;
    let left = right * ((0.5 - centre.x) / f) as f32;
    let rows: Vec<V3> = (0..h)
        .map(|y| forward + down * ((f64::from(y) + 0.5 - centre.y) / f) as f32 + left)
        .collect();
    let grid = Grid {
        rows: &rows,
        column_step,
    };
    for ty in (0..h).step_by(TILE as usize) {
        let y_end = (ty + TILE).min(h);
        for tx in (0..w).step_by(TILE as usize) {
            let x_end = (tx + TILE).min(w);
            let span = Span {
                x0: tx,
                x1: x_end,
                y0: ty,
                y1: y_end,
            };
            let tile = Tile {
                x0: tx as f32 + 0.5,
                x1: (x_end - 1) as f32 + 0.5,
                y0: ty as f32 + 0.5,
                y1: (y_end - 1) as f32 + 0.5,
            };
            let fill = fill_of(
                rays,
                moment,
                palette,
                &grid,
                &span,
                culling.blocks_over(&tile),
            );
            let sheets = culling.sheets_over(&tile);
            let pen = Pen {
                rays,
                moment,
                palette,
                sheets,
            };
            if sheets.iter().any(|&s| s) {
                paint::<P, true>(&pen, &grid, &span, fill, image);
            } else {
                paint::<P, false>(&pen, &grid, &span, fill, image);
            }
        }
    }
}

/// The rays of the frame: row `y`'s first ray plus `x` column steps.
struct Grid<'a> {
    rows: &'a [V3],
    column_step: V3,
}

impl Grid<'_> {
    #[inline(always)]
    fn ray(&self, x: u32, y: u32) -> V3 {
        self.rows[y as usize] + self.column_step * x as f32
    }
}

/// A tile's pixels: columns `x0..x1`, rows `y0..y1`.
struct Span {
    x0: u32,
    x1: u32,
    y0: u32,
    y1: u32,
}

/// How the tile `span` is filled, from what its corners see among the blocks `blocks` (bits by
/// index) that may show in it.
fn fill_of<P: Palette>(
    rays: &Rays,
    moment: &Moment,
    palette: &P,
    grid: &Grid,
    span: &Span,
    blocks: u32,
) -> Fill<P::Value> {
    let corner_hits = [
        (span.x0, span.y0),
        (span.x1 - 1, span.y0),
        (span.x0, span.y1 - 1),
        (span.x1 - 1, span.y1 - 1),
    ]
    .map(|(x, y)| {
        let d = grid.ray(x, y);
        (d, rays.trace_among(d, |k| blocks & (1 << k) != 0))
    });
    let corners = corner_hits.map(|(_, hit)| hit.surface);
    let alone = match corners[0] {
        Surface::Sky | Surface::Ground => blocks == 0,
        Surface::Face { block, .. } => blocks == 1 << block,
    };
    if !(alone && corners.iter().all(|&c| c == corners[0])) {
        return Fill::Search(blocks);
    }
    let whole = corners[0];
    let Surface::Face { block, face } = whole else {
        return Fill::Whole(whole);
    };
    let points = corner_hits.map(|(d, hit)| rays.origin + d * hit.t);
    match surface::plain_wall(rays, moment, palette, block, face, &points) {
        Some(WallTile::Plain(value)) => Fill::Plain(whole, value),
        Some(WallTile::Warm) => Fill::Warm(whole, block, face),
        None => Fill::Whole(whole),
    }
}

/// What every pixel of a tile is shaded with.
struct Pen<'a, P> {
    rays: &'a Rays<'a>,
    moment: &'a Moment,
    palette: &'a P,
    /// The plume's sheets that may show in the tile.
    sheets: [bool; SHEETS],
}

/// Draws the tile `span` filled as `fill`; `SMOKE`: some sheet of the plume may cover it.
#[inline(always)]
fn paint<P: Palette, const SMOKE: bool>(
    pen: &Pen<P>,
    grid: &Grid,
    span: &Span,
    fill: Fill<P::Value>,
    image: &mut Image,
) {
    let (rays, moment, palette) = (pen.rays, pen.moment, pen.palette);
    match fill {
        Fill::Plain(whole, value) => {
            paint_with::<P, SMOKE>(pen, grid, span, image, |d| (rays.hit_on(whole, d), value))
        }
        Fill::Warm(whole, block, face) => paint_with::<P, SMOKE>(pen, grid, span, image, |d| {
            let hit = rays.hit_on(whole, d);
            let p = rays.origin + d * hit.t;
            (hit, surface::warm_wall(rays, palette, block, face, p))
        }),
        Fill::Whole(Surface::Ground) => paint_ground::<P, SMOKE>(pen, grid, span, image),
        Fill::Whole(Surface::Sky) => paint_sky::<P, SMOKE>(pen, grid, span, image),
        Fill::Whole(whole) => paint_with::<P, SMOKE>(pen, grid, span, image, |d| {
            let hit = rays.hit_on(whole, d);
            (hit, surface::surface(rays, moment, palette, d, hit))
        }),
        Fill::Search(blocks) => paint_with::<P, SMOKE>(pen, grid, span, image, |d| {
            let hit = rays.trace_among(d, |k| blocks & (1 << k) != 0);
            (hit, surface::surface(rays, moment, palette, d, hit))
        }),
    }
}

/// Draws each pixel of `span`: its surface's hit and value from `pixel` (given the ray),
/// hazed by its distance, behind the smoke of the pen's sheets when `SMOKE`.
#[inline(always)]
fn paint_with<P: Palette, const SMOKE: bool>(
    pen: &Pen<P>,
    grid: &Grid,
    span: &Span,
    image: &mut Image,
    pixel: impl Fn(V3) -> (Hit, P::Value),
) {
    let palette = pen.palette;
    let haze = palette.haze();
    for y in span.y0..span.y1 {
        let row = &mut image.row_mut(y)[span.x0 as usize * 3..span.x1 as usize * 3];
        for (i, out) in row.chunks_exact_mut(3).enumerate() {
            let d = grid.ray(span.x0 + i as u32, y);
            let (hit, mut value) = pixel(d);
            if hit.t.is_finite() {
                value = palette.blend(value, haze, hazing(hit.t));
            }
            out.copy_from_slice(&behind_smoke::<P, SMOKE>(pen, d, hit.t, value));
        }
    }
}

/// Draws the tile `span` wholly on the ground. A ground pixel's shading waits on three long
/// divisions and a square root (where its ray meets the ground, how much ground it covers,
/// its haze); done a row at a time in lanes of their own, they overlap (and vectorise)
/// instead of chaining pixel after pixel.
#[inline(always)]
fn paint_ground<P: Palette, const SMOKE: bool>(
    pen: &Pen<P>,
    grid: &Grid,
    span: &Span,
    image: &mut Image,
) {
    const LANES: usize = TILE as usize;
    let (rays, moment, palette) = (pen.rays, pen.moment, pen.palette);
    let haze = palette.haze();
    let o = rays.origin;
    let (mut t, mut per_m, mut fog) = ([0.0f32; LANES], [0.0f32; LANES], [0.0f32; LANES]);
    for y in span.y0..span.y1 {
        // Every lane, past the tile's edge too: the same work for the compiler to vectorise.
        for i in 0..LANES {
            let d = grid.ray(span.x0 + i as u32, y);
            t[i] = -o.z * (1.0 / d.z);
            per_m[i] = surface::pixels_per_m(moment, d, t[i]);
            fog[i] = hazing(t[i]);
        }
        let row = &mut image.row_mut(y)[span.x0 as usize * 3..span.x1 as usize * 3];
        for (i, out) in row.chunks_exact_mut(3).enumerate() {
            let d = grid.ray(span.x0 + i as u32, y);
            let value = surface::ground(rays, moment, palette, o + d * t[i], per_m[i]);
            let value = palette.blend(value, haze, fog[i]);
            out.copy_from_slice(&behind_smoke::<P, SMOKE>(pen, d, t[i], value));
        }
    }
}

/// Draws the tile `span` wholly in the sky, each ray's length (a square root and a division)
/// found a row at a time in lanes, as `paint_ground` does.
#[inline(always)]
fn paint_sky<P: Palette, const SMOKE: bool>(
    pen: &Pen<P>,
    grid: &Grid,
    span: &Span,
    image: &mut Image,
) {
    const LANES: usize = TILE as usize;
    let (rays, palette) = (pen.rays, pen.palette);
    let mut inv_len = [0.0f32; LANES];
    for y in span.y0..span.y1 {
        for (i, inv) in inv_len.iter_mut().enumerate() {
            *inv = 1.0 / grid.ray(span.x0 + i as u32, y).length();
        }
        let row = &mut image.row_mut(y)[span.x0 as usize * 3..span.x1 as usize * 3];
        for (i, out) in row.chunks_exact_mut(3).enumerate() {
            let d = grid.ray(span.x0 + i as u32, y);
            let value = surface::sky(rays, palette, d, inv_len[i]);
            out.copy_from_slice(&behind_smoke::<P, SMOKE>(pen, d, f32::INFINITY, value));
        }
    }
}

/// The pixel's colour: `value`, of the surface `t` m along the ray `d`, behind the smoke of
/// the pen's sheets when `SMOKE`.
#[inline(always)]
fn behind_smoke<P: Palette, const SMOKE: bool>(
    pen: &Pen<P>,
    d: V3,
    t: f32,
    mut value: P::Value,
) -> [u8; 3] {
    let palette = pen.palette;
    if SMOKE && let Some(s) = smoke(pen.rays, pen.moment, d, t, pen.sheets) {
        let plume = palette.blend(palette.smoke(&s), palette.haze(), hazing(s.t));
        value = palette.blend(value, plume, s.alpha);
    }
    palette.rgb(value)
}

/// How much of the haze's colour a surface `depth` m ahead takes.
#[inline]
fn hazing(depth: f32) -> f32 {
    depth / (depth + palette::HAZE_M)
}
