//! The plant's state: the rigid body and its rotors.

use nalgebra::{UnitQuaternion, Vector3, Vector4};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// Centre of gravity, NED, m.
    pub position: Vector3<f64>,
    /// Centre-of-gravity velocity, NED, m/s.
    pub velocity: Vector3<f64>,
    /// Body FRD → NED.
    pub attitude: UnitQuaternion<f64>,
    /// Body rates p, q, r about FRD, rad/s.
    pub rate: Vector3<f64>,
    /// Rotor speeds in paper numbering, rad/s.
    pub rotor_speed: Vector4<f64>,
}

impl BodyState {
    /// At rest at `position` with heading `heading` (rad, clockwise from north), rotors stopped.
    pub fn at_rest(position: Vector3<f64>, heading: f64) -> Self {
        Self {
            position,
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::from_euler_angles(0.0, 0.0, heading),
            rate: Vector3::zeros(),
            rotor_speed: Vector4::zeros(),
        }
    }
}

/// A force and torque applied to the body from outside the rotors (e.g. the launch pulse).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExternalWrench {
    /// Body FRD, N, through the centre of gravity.
    pub force_frd: Vector3<f64>,
    /// Body FRD, N·m.
    pub torque_frd: Vector3<f64>,
}
