//! The pinhole camera: the one projection from a world point to a pixel (`Pinhole::project`)
//! and its exact inverse, the ray through a pixel (`Pinhole::ray`), which the renderer casts.
//! The HUD's marks, the sprites and every test go through `project`.

use nalgebra::{UnitQuaternion, Vector3};

use super::config::CameraConfig;

/// A point of the image plane in pixels: x to the right, y down, (0, 0) the top-left corner of
/// the frame; pixel (i, j) covers [i, i + 1) × [j, j + 1), its centre is (i + ½, j + ½).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImagePoint {
    pub x: f64,
    pub y: f64,
}

impl ImagePoint {
    /// The pixel this point falls in, if it is inside a `width` × `height` frame.
    pub fn pixel(&self, width: u32, height: u32) -> Option<(u32, u32)> {
        let inside = self.x >= 0.0
            && self.y >= 0.0
            && self.x < f64::from(width)
            && self.y < f64::from(height);
        inside.then_some((self.x as u32, self.y as u32))
    }
}

/// Points nearer than this in front of the lens do not project, m.
pub const NEAR_M: f64 = 0.01;

/// A camera at one moment: where it is, how it is turned, its focal length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pinhole {
    position: Vector3<f64>,
    /// Camera axes (x the optical axis, y right, z down: FRD) → NED.
    attitude: UnitQuaternion<f64>,
    focal_px: f64,
    width: u32,
    height: u32,
}

impl Pinhole {
    /// The camera of `config` on a vehicle whose centre of gravity is at `position` (NED) with
    /// attitude `attitude` (body FRD → NED). The camera looks along the body's x axis (the
    /// launcher tube's), pitched up by the configured tilt.
    pub fn new(
        config: &CameraConfig,
        position: &Vector3<f64>,
        attitude: &UnitQuaternion<f64>,
    ) -> Self {
        let tilt = UnitQuaternion::from_euler_angles(0.0, config.tilt_deg.to_radians(), 0.0);
        let half_width = f64::from(config.width_px) / 2.0;
        Self {
            position: position + attitude * config.mount_frd,
            attitude: attitude * tilt,
            focal_px: half_width / (config.hfov_deg.to_radians() / 2.0).tan(),
            width: config.width_px,
            height: config.height_px,
        }
    }

    /// The same camera with its optical centre at `position` (NED).
    pub(crate) fn moved_to(self, position: Vector3<f64>) -> Self {
        Self { position, ..self }
    }

    /// The optical centre, NED, m.
    pub fn position(&self) -> Vector3<f64> {
        self.position
    }

    /// Camera FRD (x the optical axis) → NED.
    pub fn attitude(&self) -> UnitQuaternion<f64> {
        self.attitude
    }

    /// The focal length in pixels.
    pub fn focal_px(&self) -> f64 {
        self.focal_px
    }

    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The principal point: the image centre, where the optical axis meets the image.
    pub fn centre(&self) -> ImagePoint {
        ImagePoint {
            x: f64::from(self.width) / 2.0,
            y: f64::from(self.height) / 2.0,
        }
    }

    /// How far `p` (NED) lies in front of the lens along the optical axis, m.
    pub fn depth(&self, p: &Vector3<f64>) -> f64 {
        (self.attitude.inverse() * (p - self.position)).x
    }

    /// Where the world point `p` (NED) appears in the image; None when it is behind the camera
    /// or nearer than `NEAR_M`. The point may fall outside the frame (see `ImagePoint::pixel`).
    pub fn project(&self, p: &Vector3<f64>) -> Option<ImagePoint> {
        let q = self.attitude.inverse() * (p - self.position);
        (q.x >= NEAR_M).then(|| {
            let c = self.centre();
            ImagePoint {
                x: c.x + self.focal_px * q.y / q.x,
                y: c.y + self.focal_px * q.z / q.x,
            }
        })
    }

    /// The ray through `at`, NED, scaled to unit depth: the points `position() + ray · d`
    /// project to `at` for every depth d ≥ `NEAR_M`.
    pub fn ray(&self, at: ImagePoint) -> Vector3<f64> {
        let c = self.centre();
        self.attitude
            * Vector3::new(
                1.0,
                (at.x - c.x) / self.focal_px,
                (at.y - c.y) / self.focal_px,
            )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(tilt_deg: f64) -> Pinhole {
        let config = CameraConfig {
            tilt_deg,
            ..CameraConfig::default()
        };
        // Heading 90° (east), rolled 10°, pitched 5° up.
        let attitude = UnitQuaternion::from_euler_angles(
            10f64.to_radians(),
            5f64.to_radians(),
            90f64.to_radians(),
        );
        Pinhole::new(&config, &Vector3::new(1.0, 2.0, -30.0), &attitude)
    }

    #[test]
    fn the_boresight_maps_to_the_centre_and_behind_maps_to_none() {
        let cam = camera(0.0);
        let ahead = cam.position() + cam.attitude() * Vector3::new(25.0, 0.0, 0.0);
        let p = cam.project(&ahead).expect("in front");
        assert!(
            (p.x - 320.0).abs() < 1e-9 && (p.y - 180.0).abs() < 1e-9,
            "{p:?}"
        );
        assert_eq!(p.pixel(640, 360), Some((320, 180)));
        let behind = cam.position() - cam.attitude() * Vector3::new(5.0, 0.3, 0.2);
        assert_eq!(cam.project(&behind), None);
        let beside = cam.position() + cam.attitude() * Vector3::new(0.0, 1.0, 0.0);
        assert_eq!(cam.project(&beside), None);
    }

    #[test]
    fn the_field_of_view_spans_the_width() {
        let cam = camera(0.0);
        // A point 35° right of the axis (half the 70° field) lands on the right edge.
        let edge = cam.position()
            + cam.attitude() * Vector3::new(1.0, 35f64.to_radians().tan(), 0.0) * 10.0;
        let p = cam.project(&edge).unwrap();
        assert!((p.x - 640.0).abs() < 1e-9, "{p:?}");
        assert_eq!(p.pixel(640, 360), None);
    }

    #[test]
    fn rays_and_projection_round_trip() {
        for tilt in [0.0, 12.0, -30.0] {
            let cam = camera(tilt);
            for (x, y) in [(0.5, 0.5), (320.0, 180.0), (639.5, 12.25), (100.0, 359.5)] {
                let at = ImagePoint { x, y };
                for depth in [0.5, 3.0, 400.0] {
                    let p = cam.position() + cam.ray(at) * depth;
                    let back = cam.project(&p).unwrap();
                    assert!(
                        (back.x - x).abs() < 1e-9 && (back.y - y).abs() < 1e-9,
                        "tilt {tilt}: {at:?} → {back:?}"
                    );
                    assert!((cam.depth(&p) - depth).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn tilt_raises_the_axis_and_the_mount_moves_the_lens() {
        let level = UnitQuaternion::identity();
        let config = CameraConfig {
            tilt_deg: 20.0,
            ..CameraConfig::default()
        };
        let cam = Pinhole::new(&config, &Vector3::zeros(), &level);
        let axis = cam.attitude() * Vector3::x();
        // Up is −z in NED.
        assert!((axis.z + 20f64.to_radians().sin()).abs() < 1e-12, "{axis}");
        assert!((cam.position() - config.mount_frd).norm() < 1e-12);
    }
}
