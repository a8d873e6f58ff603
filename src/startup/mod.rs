//! From the command line's words to what runs: the library half of `main.rs`, so that the
//! policy is tested without a process. `main` parses (clap), prints and picks exit codes; the
//! deciding is here.
//!
//! - `vehicle`: `run`'s options → a `VehiclePlan` (home, endpoints with their default ports
//!   per instance, the exposure policy, the signing key, the state folder, the recording), then
//!   `prepare` → the `SimVehicle`, `link::RunOptions` and the recording plan, checked in the
//!   order a start has always checked them.
//! - `exposure`: who can reach the vehicle, and whether it may start unsigned.
//! - `commands`: the other subcommands' work (a scenario flown into a folder, a sweep planned,
//!   a parameter set checked or tabulated).

pub mod commands;
pub mod exposure;
pub mod vehicle;

pub use commands::{
    ScenarioFlight, SweepArgs, checked_params, layered_params, params_table, plan_sweep,
};
pub use exposure::Exposure;
pub use vehicle::{
    DEFAULT_HOME, Home, Prepared, StateDir, VehicleArgs, VehiclePlan, plan, prepare, record_dir,
    session_dir,
};
