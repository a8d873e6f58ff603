//! Pure physics of the vehicle: no I/O, no MAVLink, no wall clock. Time enters as a step length.
//!
//! Frames inside: world NED, body FRD (see `crate::frames` for the paper's z-up frames).

mod airframe;
mod environment;
mod ground;
mod integrator;
mod launch;
mod plant;
mod rigid_body;
mod rocket_flight;
mod state;
mod turbulence;
mod wind;

pub use airframe::{Airframe, Motor, Spin};
pub use environment::{Environment, GROUND_DOWN_M};
pub use ground::{LandingGear, Touchdown, Wreck, WreckCause, tilt_of};
pub use launch::{LaunchPulse, Rocket, Separation, SeparationError, separate};
pub use plant::{Accelerations, Plant};
pub use rigid_body::rotor_wrench;
pub use rocket_flight::{Facade, Impact, InFlight, Outcome, Shot, fly, in_flight, sample_flight};
pub use state::{BodyState, ExternalWrench};
pub use turbulence::{DrydenScales, MIN_AIRSPEED};
pub use wind::{TURBULENCE_TICK_US, Wind, WindConfig, WindProfile};
