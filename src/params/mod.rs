//! Parameters: the registry of every tunable value, loading and validating the TOML files in
//! `params/`, and the typed configuration built from them. No I/O beyond reading the files.

mod error;
mod registry;
mod set;
mod vehicle;

pub use error::ParamError;
pub use registry::{Key, LINKED, PARAMS, ParamDef, index_of, index_of_mav_name, linked, resolve};
pub use set::{ParamSet, format_number, markdown_table};
pub use vehicle::{
    AutopilotConfig, BatteryConfig, EkfFailsafeAction, FailsafeAction, FailsafeConfig, FenceConfig,
    LandingConfig, LauncherConfig, LogConfig, PilotConfig, RocketConfig, SimConfig, SimFaults,
    VehicleConfig,
};
