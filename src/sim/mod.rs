//! Simulation: the clock, the world step that ties physics and control, headless scenarios and
//! their flight log.

mod clock;
mod fixed;
mod flight_log;
pub mod scenario;
mod sim_vehicle;
mod world;

pub use clock::SimTime;
pub use flight_log::{COLUMNS, FlightLog, LOG_INTERVAL_US, LoggedTarget};
pub use sim_vehicle::{Battery, SimVehicle};
pub use world::World;
