//! Which part of the frame each box of the scene can cover, so that a tile of pixels casts its
//! rays only against the boxes that may lie under it (and, under one box's face alone, not at
//! all: see `draw_scene`), and samples the smoke only where a sheet of the plume may be.
//! Conservative: culling changes no pixel (tested against frames drawn without it).

use super::projection::Pinhole;
use super::scene::Scene;
use super::surface::{SHEETS, plume_bounds, sheet_presence};
use super::vec3::V3;

/// The bounding rectangle, in pixels, of a box's projected corners, one pixel wider each way;
/// the whole plane when a corner is behind the lens. The projection of a box whose corners are
/// all in front is the convex hull of theirs, so nothing of it falls outside.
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

    fn of(cam: &Pinhole, scene: &Scene, lo: V3, hi: V3) -> Self {
        let corners: [_; 8] = std::array::from_fn(|i| {
            let pick = |bit: usize, a: f32, z: f32| if i & bit == 0 { a } else { z };
            scene.frame.ned_of(V3::new(
                pick(1, lo.x, hi.x),
                pick(2, lo.y, hi.y),
                pick(4, lo.z, hi.z),
            ))
        });
        // Wholly behind the lens's plane: no ray (all go forward) can reach it.
        if corners.iter().all(|c| cam.depth(c) <= 0.0) {
            return Self::NOWHERE;
        }
        let mut b = Self::NOWHERE;
        for corner in &corners {
            let Some(p) = cam.project(corner) else {
                return Self::EVERYWHERE;
            };
            let (x, y) = (p.x as f32, p.y as f32);
            b = ScreenBox {
                x0: b.x0.min(x - 1.0),
                x1: b.x1.max(x + 1.0),
                y0: b.y0.min(y - 1.0),
                y1: b.y1.max(y + 1.0),
            };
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

/// Below this height the ray caster starts its rays higher than the lens (see
/// `scene::Rays::new`), so projected corners would not match: nothing is culled, m.
const LOW_CAMERA_M: f32 = 0.05;

impl Culling {
    pub fn new(cam: &Pinhole, scene: &Scene) -> Self {
        let eye = scene.frame.point(&cam.position());
        if eye.z < LOW_CAMERA_M {
            return Self::none(scene);
        }
        Self {
            blocks: scene
                .blocks
                .iter()
                .map(|b| ScreenBox::of(cam, scene, b.lo, b.hi))
                .collect(),
            // A sheet seen from inside its plane shows nothing (`sheet_presence`).
            sheets: plume_bounds(scene)
                .into_iter()
                .map(|(sheet, lo, hi)| {
                    let shows = sheet_presence(sheet, eye) > 0.0;
                    let screen = if shows {
                        ScreenBox::of(cam, scene, lo, hi)
                    } else {
                        ScreenBox::NOWHERE
                    };
                    (sheet, screen)
                })
                .collect(),
        }
    }

    /// Nothing culled.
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
