//! The world around the vehicle: gravity, wind and the ground.

use nalgebra::Vector3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Environment {
    /// m/s², acting along +z (down) in NED.
    pub gravity: f64,
    /// Air velocity relative to the ground, NED, m/s. Drag acts on the vehicle's air-relative velocity.
    pub wind_ned: Vector3<f64>,
}

impl Default for Environment {
    fn default() -> Self {
        Self {
            gravity: 9.80665,
            wind_ned: Vector3::zeros(),
        }
    }
}

/// The ground is the plane z_ned = 0: flat, level, rigid, with enough friction to stop sliding.
pub const GROUND_DOWN_M: f64 = 0.0;
