//! The MAVLink vehicle, sans-IO: the only module that knows MAVLink types. It turns frames
//! from links into calls on `sim::SimVehicle` and the vehicle's state into telemetry, and hands
//! back bytes addressed to links. Sockets live in `crate::link`.

pub mod codec;
pub mod core;
pub mod dialect;
pub mod failure;
pub mod identity;
pub mod mission;
pub mod signing;
pub mod sticks;
pub mod streams;
pub mod telemetry;
pub mod tlog;
