//! What the camera is and where it sits on the airframe, checked before anything is drawn.

use nalgebra::Vector3;

/// Which picture the camera gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// The visible scene.
    Visible,
    /// The same scene in a white-hot thermal palette (firefighting drones carry both).
    Thermal,
}

/// The camera's configuration. Sizes are even because the next stage encodes H.264 (4:2:0
/// chroma covers 2 × 2 pixels).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraConfig {
    /// Horizontal field of view, degrees, in (0, 180).
    pub hfov_deg: f64,
    /// Image width and height, pixels: even, 2..=4096.
    pub width_px: u32,
    pub height_px: u32,
    /// Frames per simulated (headless) or wall-clock (live) second, > 0.
    pub fps: f64,
    /// The camera's optical centre relative to the centre of gravity, body FRD, m.
    pub mount_frd: Vector3<f64>,
    /// Camera pitched up from the launcher tube's axis, degrees (0: boresighted with the tube).
    pub tilt_deg: f64,
    /// The head-up display drawn over the picture.
    pub hud: bool,
    pub view: View,
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            hfov_deg: 70.0,
            width_px: 640,
            height_px: 360,
            fps: 30.0,
            // Above and ahead of the launcher (params/firedrone.toml: the rocket sits 15 cm
            // below the centre of gravity), so the tube and the rocket leaving it stay out of
            // the picture's way.
            mount_frd: Vector3::new(0.25, 0.0, 0.05),
            tilt_deg: 0.0,
            hud: true,
            view: View::Visible,
        }
    }
}

/// A refused camera parameter: its name, its value and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{name} = {value}: {reason}")]
pub struct ConfigError {
    pub name: &'static str,
    pub value: String,
    pub reason: &'static str,
}

/// The largest width or height, px.
pub const MAX_SIZE_PX: u32 = 4096;
/// The fastest frame rate accepted, frames per second.
pub const MAX_FPS: f64 = 1000.0;
/// How far the camera may sit from the centre of gravity, m (the rocket's own limit).
pub const MAX_MOUNT_M: f64 = 5.0;

impl CameraConfig {
    /// Refuses what cannot make a picture, naming the parameter and its value.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let refuse = |name, value: String, reason| {
            Err(ConfigError {
                name,
                value,
                reason,
            })
        };
        let h = self.hfov_deg;
        if !(h > 0.0 && h < 180.0) {
            return refuse(
                "camera.hfov_deg",
                h.to_string(),
                "the field of view must be above 0 and below 180 degrees",
            );
        }
        for (name, size) in [
            ("camera.width_px", self.width_px),
            ("camera.height_px", self.height_px),
        ] {
            if size == 0 {
                return refuse(name, size.to_string(), "an image needs at least 2 pixels");
            }
            if size > MAX_SIZE_PX {
                return refuse(name, size.to_string(), "at most 4096 pixels");
            }
            if size % 2 != 0 {
                return refuse(
                    name,
                    size.to_string(),
                    "must be even (H.264 4:2:0 chroma covers 2 × 2 pixels)",
                );
            }
        }
        if !(self.fps > 0.0 && self.fps <= MAX_FPS) {
            return refuse(
                "camera.fps",
                self.fps.to_string(),
                "the frame rate must be above 0 and at most 1000 per second",
            );
        }
        let m = self.mount_frd;
        if !(m.iter().all(|c| c.is_finite()) && m.norm() <= MAX_MOUNT_M) {
            return refuse(
                "camera.mount_frd_m",
                format!("({}, {}, {})", m.x, m.y, m.z),
                "the camera must sit within 5 m of the centre of gravity",
            );
        }
        if self.tilt_deg.is_nan() || self.tilt_deg.abs() > 90.0 {
            return refuse(
                "camera.tilt_deg",
                self.tilt_deg.to_string(),
                "the tilt must be between -90 and 90 degrees",
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_as_specified() {
        let c = CameraConfig::default();
        assert_eq!(c.validate(), Ok(()));
        assert_eq!(
            (c.hfov_deg, c.width_px, c.height_px, c.fps),
            (70.0, 640, 360, 30.0)
        );
        assert!(c.hud);
        assert_eq!(c.view, View::Visible);
    }

    /// A change to the default configuration.
    type Change = fn(&mut CameraConfig);

    #[test]
    fn bad_values_are_refused_with_name_and_value() {
        let with = |f: Change| {
            let mut c = CameraConfig::default();
            f(&mut c);
            c.validate().expect_err("must be refused").to_string()
        };
        let cases: [(Change, &str); 12] = [
            (|c| c.hfov_deg = 0.0, "camera.hfov_deg = 0:"),
            (|c| c.hfov_deg = 180.0, "camera.hfov_deg = 180:"),
            (|c| c.hfov_deg = -10.0, "camera.hfov_deg = -10:"),
            (|c| c.hfov_deg = f64::NAN, "camera.hfov_deg = NaN:"),
            (|c| c.width_px = 0, "camera.width_px = 0:"),
            (|c| c.width_px = 641, "camera.width_px = 641:"),
            (|c| c.height_px = 4098, "camera.height_px = 4098:"),
            (|c| c.height_px = 361, "camera.height_px = 361:"),
            (|c| c.fps = 0.0, "camera.fps = 0:"),
            (|c| c.fps = f64::INFINITY, "camera.fps = inf:"),
            (|c| c.tilt_deg = 95.0, "camera.tilt_deg = 95:"),
            (
                |c| c.mount_frd.x = 6.0,
                "camera.mount_frd_m = (6, 0, 0.05):",
            ),
        ];
        for (change, want) in cases {
            let got = with(change);
            assert!(got.starts_with(want), "{got:?} should start with {want:?}");
        }
        let mut edge = CameraConfig {
            hfov_deg: 179.9,
            width_px: 4096,
            height_px: 2,
            ..CameraConfig::default()
        };
        assert_eq!(edge.validate(), Ok(()));
        edge.hfov_deg = 0.1;
        assert_eq!(edge.validate(), Ok(()));
    }
}
