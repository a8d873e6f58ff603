//! The onboard flight controller: pure, no I/O. It sees a state estimate and a setpoint and
//! returns rotor commands; it never reads the plant. Frames: NED world, FRD body.

mod allocation;
mod attitude;
mod config;
mod controller;
mod estimate;
mod position;
mod rate;
mod setpoint;
mod shaping;

pub use allocation::{Allocation, Allocator};
pub use attitude::attitude_from_body_down;
pub use config::{ControllerConfig, Gains, Limits};
pub use controller::{ControlOutput, FlightController};
pub use estimate::{Estimate, heading_of};
pub use setpoint::{Setpoint, YawTarget};
pub use shaping::{sqrt_controller, wrap_pi};
