//! What moves over the scene: the rocket in flight, its exhaust, and the flash where it
//! ended. Drawn through the one projection (`Pinhole::project`), hidden when the scene's
//! ray caster finds a wall nearer than they are.

use nalgebra::Vector3;

use super::image::Image;
use super::projection::{ImagePoint, Pinhole};
use super::scene::{LocalFrame, Rays};
use crate::dynamics::InFlight;

/// The rocket's radius, m (a 0.1 m round).
const ROCKET_RADIUS_M: f64 = 0.05;
/// The exhaust's glow radius, m.
const EXHAUST_RADIUS_M: f64 = 0.1;
/// Parts of the rocket nearer the lens than this are cut off, m.
const CLIP_M: f64 = 0.05;
/// A flash lasts this long, s, and grows to this radius, m.
pub(crate) const FLASH_S: f64 = 0.6;
const FLASH_RADIUS_M: f64 = 2.5;

/// The camera's view of the scene, for the sprites.
pub(crate) struct Sprites<'a> {
    pub cam: &'a Pinhole,
    pub rays: &'a Rays<'a>,
    pub frame: &'a LocalFrame,
}

impl Sprites<'_> {
    /// Nothing of the scene stands between the lens and `p` but the last `slack` m.
    fn in_sight(&self, p: &Vector3<f64>, slack: f64) -> bool {
        let to = p - self.cam.position();
        let distance = to.norm();
        // The ray parameter is 1 at `p`.
        let hit = self.rays.trace(self.frame.direction(&to));
        f64::from(hit.t) * distance >= distance - slack
    }

    /// The rocket `at` a moment of its flight, `length_m` long, in colour `body`.
    pub fn rocket(&self, image: &mut Image, at: &InFlight, length_m: f64, body: [f32; 3]) {
        let Some(axis) = at.velocity.try_normalize(1e-9) else {
            return;
        };
        let half = axis * (length_m / 2.0);
        let (mut nose, mut tail) = (at.position + half, at.position - half);
        let (dn, dt) = (self.cam.depth(&nose), self.cam.depth(&tail));
        if (dn < CLIP_M && dt < CLIP_M) || !self.in_sight(&at.position, 0.2) {
            return;
        }
        if dn < CLIP_M {
            nose = tail + (nose - tail) * ((dt - CLIP_M) / (dt - dn));
        } else if dt < CLIP_M {
            tail = nose + (tail - nose) * ((dn - CLIP_M) / (dn - dt));
        }
        let (Some(a), Some(b)) = (self.cam.project(&nose), self.cam.project(&tail)) else {
            return;
        };
        let depth = (self.cam.depth(&nose) + self.cam.depth(&tail)) / 2.0;
        let radius = (self.cam.focal_px() * ROCKET_RADIUS_M / depth).max(0.8);
        for (x, y, c) in self.covered(a, b, radius) {
            let d = segment_distance(c, a, b) / radius;
            if d <= 1.0 {
                // Rounder towards its edges.
                let shade = (1.0 - 0.35 * d * d) as f32;
                image.set(x, y, body.map(|v| (v * shade + 0.5) as u8));
            }
        }
        self.glow(image, &(tail - axis * 0.03), EXHAUST_RADIUS_M, 230.0);
    }

    /// The flash of an impact at `point`, `age` s after it.
    pub fn flash(&self, image: &mut Image, point: &Vector3<f64>, age: f64) {
        if !(0.0..FLASH_S).contains(&age) || !self.in_sight(point, 0.5) {
            return;
        }
        let life = age / FLASH_S;
        let radius = 0.4 + (FLASH_RADIUS_M - 0.4) * life;
        self.glow(
            image,
            point,
            radius,
            255.0 * (1.0 - life) * (1.0 - life) * 1.3,
        );
    }

    /// A white glow of `radius_m` around `p`, `peak` at its centre.
    fn glow(&self, image: &mut Image, p: &Vector3<f64>, radius_m: f64, peak: f64) {
        let Some(c) = self.cam.project(p) else {
            return;
        };
        let radius = (self.cam.focal_px() * radius_m / self.cam.depth(p)).max(0.8);
        for (x, y, at) in self.covered(c, c, radius) {
            let d = ((at.x - c.x).powi(2) + (at.y - c.y).powi(2)).sqrt() / radius;
            if d < 1.0 {
                image.brighten(x, y, (peak * (1.0 - d) * (1.0 - d)) as f32);
            }
        }
    }

    /// The pixels (column, row, centre) within `radius` of the segment `a`–`b`'s bounding box.
    fn covered(
        &self,
        a: ImagePoint,
        b: ImagePoint,
        radius: f64,
    ) -> impl Iterator<Item = (u32, u32, ImagePoint)> + use<> {
        let (w, h) = self.cam.size();
        let span = |lo: f64, hi: f64, size: u32| {
            let from = (lo - radius - 1.0).floor().clamp(0.0, f64::from(size)) as u32;
            let to = (hi + radius + 1.0).ceil().clamp(0.0, f64::from(size)) as u32;
            from..to
        };
        let xs = span(a.x.min(b.x), a.x.max(b.x), w);
        let ys = span(a.y.min(b.y), a.y.max(b.y), h);
        ys.flat_map(move |y| {
            xs.clone().map(move |x| {
                let centre = ImagePoint {
                    x: f64::from(x) + 0.5,
                    y: f64::from(y) + 0.5,
                };
                (x, y, centre)
            })
        })
    }
}

/// The distance from `p` to the segment `a`–`b`, px.
fn segment_distance(p: ImagePoint, a: ImagePoint, b: ImagePoint) -> f64 {
    let (ux, uy) = (b.x - a.x, b.y - a.y);
    let len2 = ux * ux + uy * uy;
    let f = if len2 > 0.0 {
        (((p.x - a.x) * ux + (p.y - a.y) * uy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p.x - a.x - f * ux).powi(2) + (p.y - a.y - f * uy).powi(2)).sqrt()
}
