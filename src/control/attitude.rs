//! Thrust vector → attitude target, and attitude error → body-rate target.
//!
//! The error is split as PX4 does: the tilt (the shortest rotation that brings the body's z axis
//! onto the target's) is corrected at full gain; the heading separately, through a square-root
//! controller limited to the yaw acceleration the rotors can really give, so that a slow yaw
//! (the published c_q) never overshoots and never steals authority from roll and pitch.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

use super::shaping::{sqrt_controller, wrap_pi};

/// Attitude whose body z axis (down) is `body_down` (world, unit) and whose heading is `heading`.
pub fn attitude_from_body_down(body_down: Vector3<f64>, heading: f64) -> UnitQuaternion<f64> {
    let b3 = body_down;
    let course = Vector3::new(heading.cos(), heading.sin(), 0.0);
    let mut b2 = b3.cross(&course);
    if b2.norm() < 1e-6 {
        // Thrust horizontal along the course: any perpendicular will do.
        b2 = b3.cross(&Vector3::z());
    }
    let b2 = b2.normalize();
    let b1 = b2.cross(&b3);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[b1, b2, b3]));
    UnitQuaternion::from_rotation_matrix(&r)
}

/// How the heading loop is shaped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadingShaping {
    /// P gain, 1/s.
    pub p: f64,
    /// Heading acceleration to plan with, rad/s².
    pub accel: f64,
    /// Largest heading rate, rad/s.
    pub rate_max: f64,
}

/// Body-rate target (FRD, rad/s) that tilts `attitude` so that its z axis lines up with
/// `target`'s; the heading is left to [`heading_rate`].
pub fn tilt_rate_target(
    attitude: &UnitQuaternion<f64>,
    target: &UnitQuaternion<f64>,
    tilt_p: f64,
) -> Vector3<f64> {
    // The shortest rotation from the body's z axis to the target's, both seen from the body.
    // q = (1 + a·b, a × b) normalised is its half-angle form (no trigonometry needed).
    let z_target = attitude.inverse() * (target * Vector3::z());
    let (a, b) = (Vector3::z(), z_target);
    let w = 1.0 + a.dot(&b);
    if w > 1e-9 {
        let v = a.cross(&b);
        let n = (w * w + v.norm_squared()).sqrt();
        v * (2.0 * tilt_p / n)
    } else {
        // Upside down relative to the target: roll about the body's x axis.
        Vector3::new(2.0 * tilt_p, 0.0, 0.0)
    }
}

/// Heading rate (rad/s, clockwise, about the world's down axis) that turns `heading_now` to
/// `heading_target` without asking for more than `shaping.accel`; `feed_forward` is added.
pub fn heading_rate(
    heading_now: f64,
    heading_target: f64,
    feed_forward: f64,
    shaping: &HeadingShaping,
) -> f64 {
    let error = wrap_pi(heading_target - heading_now);
    (sqrt_controller(error, shaping.p, shaping.accel) + feed_forward)
        .clamp(-shaping.rate_max, shaping.rate_max)
}
