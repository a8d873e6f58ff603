//! From the command line's words to what runs: the library half of `main.rs`, so that the
//! policy is tested without a process. `main` parses (clap), prints and picks exit codes; the
//! deciding is here.
//!
//! - `vehicle`: `run`'s options → a `VehiclePlan` (home, endpoints with their default ports
//!   per instance, the exposure policy, the signing key, the state folder, the recording), then
//!   `prepare` → the `SimVehicle`, `link::RunOptions` and the recording plan, checked in the
//!   order a start has always checked them.
//! - `banner`: the start-up banner's lines, from what `prepare` decided and what
//!   `link::start` found and bound.
//! - `exposure`: who can reach the vehicle, and whether it may start unsigned.
//! - `physics`: `physics`'s options → a `PhysicsPlan` (the UDP port ArduPilot sends to, the
//!   shots file), then `prepare_physics` → the world at the scenario's start and the
//!   recording's plan.
//! - `camera`: the video streams the camera component announces, from the camera parameters
//!   (stand-in until the `--video` plan decides them).
//! - `commands`: the other subcommands' work (a scenario flown into a folder, a sweep planned,
//!   a parameter set checked or tabulated).

pub mod banner;
pub mod camera;
pub mod commands;
pub mod exposure;
pub mod frames;
pub mod physics;
pub mod vehicle;

pub use banner::{StartFacts, banner};
pub use commands::{
    Flown, FramesArgs, ScenarioFlight, SweepArgs, checked_params, layered_params, params_table,
    plan_sweep,
};
pub use exposure::Exposure;
pub use frames::{DEFAULT_FRAMES_FPS, FrameFolder};
pub use physics::{
    JSON_PHYSICS_PORT, PhysicsArgs, PhysicsPlan, PreparedPhysics, plan_physics, prepare_physics,
};
pub use vehicle::{
    DEFAULT_HOME, Home, INSTANCE_RULE, MAX_INSTANCE, Prepared, StateDir, VehicleArgs, VehiclePlan,
    parse_instance, plan, prepare, record_dir, session_dir,
};
