//! The MAVLink vehicle, sans-IO: the only module that knows MAVLink types. It turns frames
//! from links into calls on `sim::SimVehicle` and the vehicle's state into telemetry, and hands
//! back bytes addressed to links. Sockets live in `crate::link`.
//!
//! `endpoint` (the `MavlinkVehicle`: links, routing, the wire) hands each frame to one of the
//! `services` (a room per microservice, each owning its state); they answer through an
//! `outbox::Outbox`. `codec` frames bytes, `telemetry` builds messages from the vehicle's
//! state, `identity` is the one table of ArduCopter's numbers, `failure` reads
//! INJECT_FAILURE, `tlog` reads recorded sessions back.

pub mod codec;
pub mod dialect;
mod endpoint;
pub mod failure;
pub mod identity;
mod outbox;
mod services;
pub mod telemetry;
pub mod tlog;

pub use endpoint::{MavlinkVehicle, Outgoing};
pub use outbox::LinkId;
/// The camera component's plain data: its streams, what it asks of the edge, what comes back.
pub use services::camera::{
    CAMERA_COMPONENT, CameraRequest, CameraSetup, PhotoRequest, PhotoResult, Storage, VideoStream,
};
/// The log protocol's view of the vehicle's logs, which the edge implements over its files.
pub use services::logs::{LOG_DATA_LEN, LogInfo, LogStore, Read as LogRead};
/// A mission item as the wire carried it (what DataFlash CMD rows log), and the autopilot's
/// plan made from such items.
pub use services::mission::{WireItem, plan_of as mission_plan_of};
pub use services::signing::{self, LinkInfo};
