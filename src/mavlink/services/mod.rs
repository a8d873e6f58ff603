//! The vehicle's MAVLink microservices, one room each. A service owns its state (or has none:
//! the state is the vehicle's) behind a few handlers; a handler takes the message, who sent it
//! (`Peer`), the vehicle and an `Outbox` for what it answers, and never sees another service's
//! state, a socket or an encoded frame. `endpoint` routes frames to them and sends their
//! outboxes.
//!
//! A new microservice (a camera component, say) is a module here with its state and handlers,
//! a field of `endpoint::MavlinkVehicle`, its arms in `endpoint::routing` and, if it sends
//! unasked, a line in `MavlinkVehicle::poll`. A component of its own sends from an outbox made
//! with `Outbox::with_component` and answers its commands through its own `CommandLedger`.

use crate::vehicle::Refusal;

pub mod announcements;
pub mod camera;
pub mod command;
pub mod ftp;
pub mod guided;
pub mod logs;
pub mod mission;
pub mod params;
pub mod signing;
pub mod sticks;
pub mod streams;
pub mod timesync;

/// A parameter from the wire as a number, or a refusal naming `what`.
fn finite(x: f32, what: &str) -> Result<f64, Refusal> {
    if x.is_finite() {
        Ok(x as f64)
    } else {
        Err(Refusal(format!("{what} is not a number")))
    }
}
