//! Vehicle logic above the controller (sans-IO): the land detector, flight modes, the
//! autopilot that turns modes and guided commands into setpoints, and geodetic frames.

mod autopilot;
mod geo;
mod land_detector;
mod launcher;
mod mode;

pub use autopilot::{Autopilot, Event, GuidedTarget, Refusal, Severity};
pub use geo::{GeoPoint, LocalFrame};
pub use land_detector::LandDetector;
pub use launcher::Launcher;
pub use mode::FlightMode;
