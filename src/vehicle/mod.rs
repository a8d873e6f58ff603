//! Vehicle logic above the controller (sans-IO): the land detector, flight modes, the
//! autopilot that turns modes, guided commands and missions into setpoints, and geodetic frames.

mod autopilot;
mod geo;
mod interlock;
mod land_detector;
mod launcher;
pub mod mission;
mod mode;
mod motor_test;
mod rc;
mod refusal;

pub use autopilot::{
    Action, ActiveFailsafes, Autopilot, BatteryReading, Event, FlightSample, GuidedTarget, Health,
    Severity, Sticks,
};
pub use geo::{GeoPoint, LocalFrame};
pub use interlock::{FireConditions, Interlock};
pub use land_detector::LandDetector;
pub use launcher::Launcher;
pub use mission::{MissionState, Plan, Task};
pub use mode::FlightMode;
pub use motor_test::{MotorTest, TestThrottle};
pub use rc::{ModeSwitch, Override, RcInput, manual_control_pwm};
pub use refusal::Refusal;
