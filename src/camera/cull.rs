//! Which part of the frame each box of the scene can cover, so that a tile of pixels casts its
//! rays only against the boxes that may lie under it (and, under one box's face alone, not at
//! all: see `draw_scene`), and samples the smoke only where a sheet of the plume may be.
//! Conservative: culling changes no pixel (tested against frames drawn without it).

use nalgebra::Vector3;

use super::projection::{NEAR_M, Pinhole};
use super::scene::{Scene, ray_origin};
use super::surface::{SHEETS, plume_bounds, sheet_presence};
use super::vec3::V3;

/// The bounding rectangle, in pixels, of what a box can show: the projection of its part at
/// least `near` in front of the lens (no ray can meet it nearer, see `ScreenBox::of`), one
/// pixel wider each way. That part is convex, so its projection is the convex hull of its
/// vertices': the box's corners that far ahead and where its edges cross the depth `near`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ScreenBox {
    x0: f32,
    x1: f32,
    y0: f32,
    y1: f32,
}

/// A tile of the frame: its pixel centres span `x0..=x1`, `y0..=y1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Tile {
    pub x0: f32,
    pub x1: f32,
    pub y0: f32,
    pub y1: f32,
}

impl ScreenBox {
    const EVERYWHERE: ScreenBox = ScreenBox {
        x0: f32::NEG_INFINITY,
        x1: f32::INFINITY,
        y0: f32::NEG_INFINITY,
        y1: f32::INFINITY,
    };

    const NOWHERE: ScreenBox = ScreenBox {
        x0: f32::INFINITY,
        x1: f32::NEG_INFINITY,
        y0: f32::INFINITY,
        y1: f32::NEG_INFINITY,
    };

    /// The screen box of the box `lo..hi` (local frame). A point a pixel's ray meets at depth
    /// `z` is at most `z · reach` from the lens (`Culling::new`). So no ray meets the box
    /// nearer than its distance from the lens over `reach`, and the part of it nearer than
    /// that (behind the lens, or beside it when the camera hugs a wall) is left out. A box
    /// within about `NEAR_M · reach` of the lens (or around it) is everywhere.
    fn of(cam: &Pinhole, scene: &Scene, reach: f64, lo: V3, hi: V3) -> Self {
        let corners: [_; 8] = std::array::from_fn(|i| {
            let pick = |bit: usize, a: f32, z: f32| if i & bit == 0 { a } else { z };
            scene.frame.ned_of(V3::new(
                pick(1, lo.x, hi.x),
                pick(2, lo.y, hi.y),
                pick(4, lo.z, hi.z),
            ))
        });
        let depths = corners.map(|c| cam.depth(&c));
        // Wholly behind the lens's plane: no ray (all go forward) can reach it.
        if depths.iter().all(|&d| d <= 0.0) {
            return Self::NOWHERE;
        }
        let eye = scene.frame.point(&cam.position());
        let nearest = V3::new(
            eye.x.clamp(lo.x, hi.x),
            eye.y.clamp(lo.y, hi.y),
            eye.z.clamp(lo.z, hi.z),
        );
        // 1 % less: the local frame's f32 rounding must not cut off a pixel.
        let near = 0.99 * f64::from((eye - nearest).length()) / reach;
        if near < NEAR_M {
            return Self::EVERYWHERE;
        }
        let mut b = Self::NOWHERE;
        let mut cover = |p: &Vector3<f64>| {
            let Some(p) = cam.project(p) else {
                return false;
            };
            let (x, y) = (p.x as f32, p.y as f32);
            b = ScreenBox {
                x0: b.x0.min(x - 1.0),
                x1: b.x1.max(x + 1.0),
                y0: b.y0.min(y - 1.0),
                y1: b.y1.max(y + 1.0),
            };
            true
        };
        for i in 0..8 {
            if depths[i] >= near && !cover(&corners[i]) {
                return Self::EVERYWHERE;
            }
            // The edges from corner i up each axis, where they cross the depth `near`.
            for bit in [1, 2, 4] {
                let j = i | bit;
                if j == i || (depths[i] < near) == (depths[j] < near) {
                    continue;
                }
                let f = (near - depths[i]) / (depths[j] - depths[i]);
                let crossing = corners[i] + (corners[j] - corners[i]) * f;
                // (Rounded nearer than `NEAR_M`, it does not project: everywhere, then.)
                if !cover(&crossing) {
                    return Self::EVERYWHERE;
                }
            }
        }
        b
    }

    fn overlaps(&self, t: &Tile) -> bool {
        self.x0 <= t.x1 && self.x1 >= t.x0 && self.y0 <= t.y1 && self.y1 >= t.y0
    }
}

/// Where each block (by index) and the plume can appear in one frame.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Culling {
    blocks: Vec<ScreenBox>,
    /// Boxes bounding the plume's sheets, with each one's sheet.
    sheets: Vec<(usize, ScreenBox)>,
}

impl Culling {
    pub fn new(cam: &Pinhole, scene: &Scene) -> Self {
        // The boxes are seen from where the rays start (a lens on the ground casts them from
        // a little higher, `scene::ray_origin`).
        let eye = ray_origin(scene.frame.point(&cam.position()));
        let cam = &cam.moved_to(scene.frame.ned_of(eye));
        // How far from the lens a ray through a corner of the frame is per metre of depth
        // (1 / the cosine of its angle to the optical axis); every pixel's ray is within it.
        let (w, h) = cam.size();
        let f = cam.focal_px();
        let reach =
            (1.0 + (f64::from(w) / (2.0 * f)).powi(2) + (f64::from(h) / (2.0 * f)).powi(2)).sqrt();
        Self {
            blocks: scene
                .blocks
                .iter()
                .map(|b| ScreenBox::of(cam, scene, reach, b.lo, b.hi))
                .collect(),
            // A sheet seen from inside its plane shows nothing (`sheet_presence`).
            sheets: plume_bounds(scene)
                .into_iter()
                .map(|(sheet, lo, hi)| {
                    let shows = sheet_presence(sheet, eye) > 0.0;
                    let screen = if shows {
                        ScreenBox::of(cam, scene, reach, lo, hi)
                    } else {
                        ScreenBox::NOWHERE
                    };
                    (sheet, screen)
                })
                .collect(),
        }
    }

    /// Nothing culled (what the tests compare with).
    #[cfg(test)]
    pub fn none(scene: &Scene) -> Self {
        Self {
            blocks: vec![ScreenBox::EVERYWHERE; scene.blocks.len()],
            sheets: (0..SHEETS).map(|s| (s, ScreenBox::EVERYWHERE)).collect(),
        }
    }

    /// The blocks that may show in `tile`, as bits by index.
    pub fn blocks_over(&self, tile: &Tile) -> u32 {
        self.blocks
            .iter()
            .enumerate()
            .filter(|(_, b)| b.overlaps(tile))
            .fold(0, |mask, (k, _)| mask | 1 << k)
    }

    /// The plume's sheets that may show in `tile`.
    pub fn sheets_over(&self, tile: &Tile) -> [bool; SHEETS] {
        let mut over = [false; SHEETS];
        for (sheet, b) in &self.sheets {
            over[*sheet] |= b.overlaps(tile);
        }
        over
    }
}
