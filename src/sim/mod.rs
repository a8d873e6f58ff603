//! Simulation: the world step that ties physics and control, headless scenarios and
//! their flight log.

pub mod camera_view;
mod external_world;
mod fixed;
mod flight_log;
pub mod scenario;
mod sim_vehicle;
mod world;

/// Simulated time lives at the bottom of the house (`crate::time`); re-exported for callers.
pub use crate::time::SimTime;
pub use external_world::ExternalWorld;
/// Fixed-point number formatting, shared with the JSON physics reply.
pub use fixed::push_fixed;
pub use flight_log::{COLUMNS, FlightLog, LOG_INTERVAL_US, LogRow, LoggedTarget};
pub use sim_vehicle::{Battery, FireAttempt, FiredRound, SimVehicle};
pub use world::World;
