//! firedrone-sitl: a software-in-the-loop autopilot for the high-rise firefighting quadrotor of
//! "The dynamic model of a high-rise firefighting drone". See ARCHITECTURE.md for the map.

pub mod ardupilot_json;
pub mod builtin;
pub mod camera;
pub mod control;
pub mod dataflash;
pub mod debrief;
pub mod dynamics;
pub mod estimator;
pub mod faults;
pub mod figures;
pub mod files;
pub mod frames;
pub mod link;
pub mod log_files;
pub mod mavlink;
pub mod params;
pub mod record;
pub mod rng;
pub mod sensors;
pub mod sim;
pub mod startup;
pub mod svg_style;
pub mod sweep;
pub mod time;
pub mod training;
pub mod vehicle;
pub mod video;
pub mod vocab;
pub mod wall_clock;
