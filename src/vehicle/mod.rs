//! Vehicle logic above the controller (sans-IO). For now the land detector; flight modes,
//! arming and missions come with the MAVLink vehicle.

mod land_detector;

pub use land_detector::LandDetector;
