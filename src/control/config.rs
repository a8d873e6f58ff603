//! Controller tuning and limits, and the airframe model it allocates for.

use crate::dynamics::Airframe;

/// Loop gains. Units: position P 1/s; velocity P 1/s, I 1/s²; attitude P 1/s;
/// rate P 1/s, I 1/s² (angular acceleration per rate error).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    pub position_xy_p: f64,
    pub position_z_p: f64,
    pub velocity_xy_p: f64,
    pub velocity_xy_i: f64,
    pub velocity_z_p: f64,
    pub velocity_z_i: f64,
    pub attitude_roll_pitch_p: f64,
    pub attitude_yaw_p: f64,
    pub rate_roll_pitch_p: f64,
    pub rate_roll_pitch_i: f64,
    pub rate_yaw_p: f64,
    pub rate_yaw_i: f64,
}

/// Flight envelope. m/s, m/s², rad, rad/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub speed_xy: f64,
    pub speed_up: f64,
    pub speed_down: f64,
    pub accel_xy: f64,
    pub accel_z: f64,
    pub tilt_max: f64,
    pub yaw_rate_max: f64,
    /// Share of the yaw acceleration the rotors can give at hover that heading changes may use.
    pub yaw_accel_share: f64,
    /// Lowest rotor speed in flight (keeps every motor spinning and controllable), rad/s.
    pub omega_min: f64,
    /// Rotor speed when armed and on the ground, rad/s.
    pub omega_spin_armed: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    pub gains: Gains,
    pub limits: Limits,
    /// What the autopilot believes the airframe to be (its parameters, not the plant's truth).
    pub airframe: Airframe,
    pub gravity: f64,
    /// Time between runs of the outer loops (position, velocity, thrust vector, heading), s.
    pub outer_period: f64,
}
