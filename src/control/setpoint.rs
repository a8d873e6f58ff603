//! What the controller can be asked to do. All in NED, SI units; headings clockwise from north.

use nalgebra::{Vector2, Vector3};

/// Heading command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum YawTarget {
    /// Hold or turn to this heading, rad.
    Heading(f64),
    /// Turn at this rate, rad/s (positive clockwise seen from above).
    Rate(f64),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Setpoint {
    /// Go to and hold a position; `velocity` is a feed-forward (zero for a plain go-to).
    Position {
        position: Vector3<f64>,
        velocity: Vector3<f64>,
        yaw: YawTarget,
    },
    /// Fly a velocity.
    Velocity {
        velocity: Vector3<f64>,
        yaw: YawTarget,
    },
    /// Hold a horizontal position while climbing (negative: descending) at a rate, m/s.
    /// Take-off and landing use this.
    HorizontalClimb {
        north_east: Vector2<f64>,
        climb_rate: f64,
        yaw: YawTarget,
    },
    /// Stick flying with altitude hold: roll and pitch angles (rad, NED Euler) and a climb rate.
    AttitudeClimb {
        roll: f64,
        pitch: f64,
        climb_rate: f64,
        yaw: YawTarget,
    },
    /// Stick flying without altitude hold: roll, pitch and collective thrust as a fraction of
    /// the rotors' maximum (0 to 1).
    AttitudeThrust {
        roll: f64,
        pitch: f64,
        thrust_fraction: f64,
        yaw: YawTarget,
    },
}

impl Setpoint {
    pub fn yaw(&self) -> YawTarget {
        match *self {
            Setpoint::Position { yaw, .. }
            | Setpoint::Velocity { yaw, .. }
            | Setpoint::HorizontalClimb { yaw, .. }
            | Setpoint::AttitudeClimb { yaw, .. }
            | Setpoint::AttitudeThrust { yaw, .. } => yaw,
        }
    }
}
