//! The aiming camera: a picture of the site from the drone, as a pure function of the
//! simulated state. No I/O, no wall clock; randomness only from the seed.
//!
//! - `Site` → `Scene` (`scene`): the building through the target, its neighbours, the ground.
//! - `CameraConfig` (`config`), checked; `Pinhole` (`projection`): the one projection from a
//!   world point to a pixel, and its inverse, the ray through a pixel.
//! - `Renderer::render(&Snapshot)` casts one ray a pixel (`scene::Rays`), gives what it meets
//!   a material (`surface`: window grids, the fire, the ground, the smoke), colours it in the
//!   visible or thermal palette (`palette`), adds the rocket and the flashes (`effects`) and the
//!   HUD (`hud`), and returns an RGB8 `Image`, which encodes itself as PNG.
//!
//! Frames inside: NED for the world, FRD for the body and the camera (x along the optical
//! axis). The camera looks along the launcher tube's axis, body x, pitched up by its tilt.

mod config;
mod cull;
mod effects;
mod hud;
mod image;
mod material;
mod noise;
mod palette;
mod projection;
mod scene;
mod snapshot;
mod surface;
mod vec3;

pub use config::{CameraConfig, ConfigError, MAX_FPS, MAX_MOUNT_M, MAX_SIZE_PX, View};
pub use image::Image;
pub use palette::is_fire_colour;
pub use projection::{ImagePoint, NEAR_M, Pinhole};
pub use scene::Scene;
pub use snapshot::{HudData, ImpactMark, Launch, Site, Snapshot};

use nalgebra::Vector3;

use crate::dynamics::{Outcome, in_flight};
use crate::rng::SimRng;
use cull::{Culling, Tile};
use effects::Sprites;
use palette::{Palette, Thermal, Visible};
use scene::{Hit, LocalFrame, Rays, Surface};
use surface::{Moment, PHASE_PERIOD_S, smoke};
use vec3::V3;

/// The camera's stream of `crate::rng` (the fire's and the textures' salts). Reserved here;
/// `rng::stream` should list it when the camera is wired in.
pub const RNG_STREAM: u64 = 100;

/// Where the launcher's axis points when it meets nothing, m.
const FAR_M: f64 = 2000.0;
/// A rocket is drawn for this long after launch at most, s (farther, it is below a pixel).
const ROCKET_VISIBLE_S: f64 = 5.0;

/// A camera or a site that cannot make a picture.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("camera site: {0}")]
    Site(String),
}

/// The launcher's laser: where its axis meets the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Boresight {
    /// The range along the tube's axis, m; None if it meets only sky.
    pub range_m: Option<f64>,
    /// Where it meets the scene (or a point `FAR_M` out along it), NED.
    pub point: Vector3<f64>,
}

/// A camera on a site: built once, then asked for frames.
#[derive(Clone, Debug, PartialEq)]
pub struct Renderer {
    config: CameraConfig,
    scene: Scene,
}

impl Renderer {
    pub fn new(site: &Site, config: CameraConfig) -> Result<Self, CameraError> {
        config.validate()?;
        let scene = Scene::new(site).map_err(CameraError::Site)?;
        Ok(Self { config, scene })
    }

    pub fn config(&self) -> &CameraConfig {
        &self.config
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The camera of the vehicle in `snapshot`.
    pub fn pinhole(&self, snapshot: &Snapshot) -> Pinhole {
        Pinhole::new(&self.config, &snapshot.position, &snapshot.attitude)
    }

    /// The launcher's laser rangefinder: its axis (body x through `tube_frd`) against the scene.
    pub fn boresight(&self, snapshot: &Snapshot) -> Boresight {
        let origin = snapshot.position + snapshot.attitude * snapshot.tube_frd;
        let axis = snapshot.attitude * Vector3::x();
        let range_m = self.scene.range(&origin, &axis);
        Boresight {
            range_m,
            point: origin + axis * range_m.unwrap_or(FAR_M),
        }
    }

    /// Where the reticle is drawn: the boresight's point, projected.
    pub fn reticle(&self, snapshot: &Snapshot) -> Option<ImagePoint> {
        self.pinhole(snapshot)
            .project(&self.boresight(snapshot).point)
    }

    /// The frame `snapshot` shows.
    pub fn render(&self, snapshot: &Snapshot) -> Image {
        let mut image = Image::new(self.config.width_px, self.config.height_px);
        self.render_into(snapshot, &mut image);
        image
    }

    /// The frame `snapshot` shows, into `image` (resized if need be; its buffer is reused).
    pub fn render_into(&self, snapshot: &Snapshot, image: &mut Image) {
        let cam = self.pinhole(snapshot);
        self.draw(snapshot, &Culling::new(&cam, &self.scene), image);
    }

    /// The frame, culled by `culling`.
    fn draw(&self, snapshot: &Snapshot, culling: &Culling, image: &mut Image) {
        image.resize(self.config.width_px, self.config.height_px);
        let cam = self.pinhole(snapshot);
        let frame = &self.scene.frame;
        let rays = Rays::new(&self.scene, frame.point(&cam.position()));
        let moment = self.moment(snapshot, &cam);
        let sprites = Sprites {
            cam: &cam,
            rays: &rays,
            frame,
        };
        match self.config.view {
            View::Visible => {
                draw_scene(&rays, &cam, culling, &moment, &Visible, image);
                self.draw_sprites(snapshot, &sprites, palette::ROCKET_BODY, image);
            }
            View::Thermal => {
                let thermal = Thermal::new();
                draw_scene(&rays, &cam, culling, &moment, &thermal, image);
                let body = thermal.colour(palette::ROCKET_BODY_HEAT).map(f32::from);
                self.draw_sprites(snapshot, &sprites, body, image);
            }
        }
        if self.config.hud {
            let boresight = self.boresight(snapshot);
            let marks = hud::Marks {
                reticle: cam.project(&boresight.point),
                predicted: snapshot.hud.predicted_impact.and_then(|p| cam.project(&p)),
                range_m: boresight.range_m,
                thermal: self.config.view == View::Thermal,
                time_s: snapshot.time.as_secs_f64(),
            };
            hud::draw(image, &snapshot.hud, &marks);
        }
    }

    /// This frame's time, salts and scorch marks.
    fn moment(&self, snapshot: &Snapshot, cam: &Pinhole) -> Moment {
        let mut rng = SimRng::new(snapshot.seed, RNG_STREAM);
        let mut salt = || (rng.uniform() * 4_294_967_296.0) as u32;
        let frame = &self.scene.frame;
        let mut wall_scorches = Vec::new();
        let mut ground_scorches = Vec::new();
        for i in snapshot.impacts.iter().filter(|i| snapshot.time >= i.time) {
            let p = frame.point(&i.point);
            match i.outcome {
                Outcome::HitWall => wall_scorches.push((p.x, p.z)),
                Outcome::HitGround => ground_scorches.push((p.x, p.y)),
                Outcome::ThroughWindow | Outcome::Missed => {}
            }
        }
        Moment::new(
            (snapshot.time.as_secs_f64() % PHASE_PERIOD_S) as f32,
            [salt(), salt(), salt()],
            wall_scorches,
            ground_scorches,
            (1.0 / cam.focal_px()) as f32,
        )
    }

    fn draw_sprites(
        &self,
        snapshot: &Snapshot,
        sprites: &Sprites,
        body: [f32; 3],
        image: &mut Image,
    ) {
        let facade = &self.scene.site.facade;
        for launch in &snapshot.launches {
            let age = snapshot.seconds_since(launch.time);
            if (0.0..=ROCKET_VISIBLE_S).contains(&age)
                && let Some(at) = in_flight(&launch.shot, facade, age)
            {
                sprites.rocket(image, &at, launch.length_m, body);
            }
        }
        for impact in &snapshot.impacts {
            sprites.flash(image, &impact.point, snapshot.seconds_since(impact.time));
        }
    }
}

/// Pixels are drawn in square tiles of this side.
const TILE: u32 = 8;

/// The scene, one ray through each pixel's centre. The rays are `Pinhole::ray` in the local
/// frame: the forward axis plus per-row and per-column steps. A tile's rays are cast only
/// against the blocks `culling` leaves over it; when its four corners see the same face, the
/// ground or the sky and no other block can cover it, every pixel of it sees that surface
/// (each is a convex region of the image), so none is searched for.
fn draw_scene<P: Palette>(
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
    let ray = |x: u32, y: u32| rows[y as usize] + column_step * x as f32;
    for ty in (0..h).step_by(TILE as usize) {
        let y_end = (ty + TILE).min(h);
        for tx in (0..w).step_by(TILE as usize) {
            let x_end = (tx + TILE).min(w);
            let tile = Tile {
                x0: tx as f32 + 0.5,
                x1: (x_end - 1) as f32 + 0.5,
                y0: ty as f32 + 0.5,
                y1: (y_end - 1) as f32 + 0.5,
            };
            let blocks = culling.blocks_over(&tile);
            let sheets = culling.sheets_over(&tile);
            let candidate = |k: usize| blocks & (1 << k) != 0;
            let corner_hits = [
                (tx, ty),
                (x_end - 1, ty),
                (tx, y_end - 1),
                (x_end - 1, y_end - 1),
            ]
            .map(|(x, y)| {
                let d = ray(x, y);
                (d, rays.trace_among(d, candidate))
            });
            let corners = corner_hits.map(|(_, hit)| hit.surface);
            let alone = match corners[0] {
                Surface::Sky | Surface::Ground => blocks == 0,
                Surface::Face { block, .. } => blocks == 1 << block,
            };
            let whole = (alone && corners.iter().all(|&c| c == corners[0])).then_some(corners[0]);
            // A tile of plain wall has one colour: worked out once.
            let plain = match whole {
                Some(Surface::Face { block, face }) => {
                    let points = corner_hits.map(|(d, hit)| rays.origin + d * hit.t);
                    surface::plain_wall(rays, moment, palette, block, face, &points)
                }
                _ => None,
            };
            for y in ty..y_end {
                let row = &mut image.row_mut(y)[tx as usize * 3..x_end as usize * 3];
                for (i, out) in row.chunks_exact_mut(3).enumerate() {
                    let d = ray(tx + i as u32, y);
                    let hit = match whole {
                        Some(surface) => rays.hit_on(surface, d),
                        None => rays.trace_among(d, candidate),
                    };
                    let value = shade(rays, moment, palette, d, hit, plain, hazing(hit.t), sheets);
                    out.copy_from_slice(&palette.rgb(value));
                }
            }
        }
    }
}

/// The value of one pixel: its surface in `palette` (`plain` when the tile's is known),
/// hazed by its distance (`haze_share`, `hazing(hit.t)`), behind the smoke of the `sheets`
/// that may be over it.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn shade<P: Palette>(
    rays: &Rays,
    moment: &Moment,
    palette: &P,
    d: V3,
    hit: Hit,
    plain: Option<P::Value>,
    haze_share: f32,
    sheets: [bool; surface::SHEETS],
) -> P::Value {
    let haze = palette.haze();
    let mut value = match plain {
        Some(v) => v,
        None => surface::surface(rays, moment, palette, d, hit),
    };
    if hit.t.is_finite() {
        value = palette.blend(value, haze, haze_share);
    }
    if sheets.iter().any(|&s| s)
        && let Some(s) = smoke(rays, moment, d, hit.t, sheets)
    {
        let plume = palette.blend(palette.smoke(&s), haze, hazing(s.t));
        value = palette.blend(value, plume, s.alpha);
    }
    value
}

/// How much of the haze's colour a surface `depth` m ahead takes.
#[inline]
fn hazing(depth: f32) -> f32 {
    depth / (depth + palette::HAZE_M)
}

#[cfg(test)]
mod tests;
