//! The aiming camera: a picture of the site from the drone, as a pure function of the
//! simulated state. No I/O, no wall clock; randomness only from the seed.
//!
//! - `Site` → `Scene` (`scene`): the building through the target, its neighbours, the ground.
//! - `CameraConfig` (`config`), checked; `Pinhole` (`projection`): the one projection from a
//!   world point to a pixel, and its inverse, the ray through a pixel.
//! - `Renderer::render(&Snapshot)` casts one ray a pixel (`scene::Rays`), tile by tile (`tile`:
//!   the least work each tile's pixels need), gives what it meets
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
mod tile;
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
use cull::Culling;
use effects::Sprites;
use palette::{Thermal, Visible};
use scene::Rays;
use surface::{Moment, PHASE_PERIOD_S};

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
                tile::draw_scene(&rays, &cam, culling, &moment, &Visible, image);
                self.draw_sprites(snapshot, &sprites, palette::ROCKET_BODY, image);
            }
            View::Thermal => {
                let thermal = Thermal::new();
                tile::draw_scene(&rays, &cam, culling, &moment, &thermal, image);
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

#[cfg(test)]
mod tests;
