//! What the controller knows of the vehicle: a state estimate, never the plant itself.

use nalgebra::{UnitQuaternion, Vector3};

/// Heading (ZYX yaw) of a body FRD → NED attitude, rad: one atan2, not a full Euler decomposition.
pub fn heading_of(q: &UnitQuaternion<f64>) -> f64 {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// NED, m.
    pub position: Vector3<f64>,
    /// NED, m/s.
    pub velocity: Vector3<f64>,
    /// Body FRD → NED.
    pub attitude: UnitQuaternion<f64>,
    /// Body FRD, rad/s.
    pub rate: Vector3<f64>,
}

impl Estimate {
    /// Heading, rad, clockwise from north.
    pub fn heading(&self) -> f64 {
        heading_of(&self.attitude)
    }

    /// Angle between the body's z axis and the vertical, rad.
    pub fn tilt(&self) -> f64 {
        (self.attitude * Vector3::z()).z.clamp(-1.0, 1.0).acos()
    }
}
