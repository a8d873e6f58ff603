//! Parameters: the registry of every tunable value, loading and validating the TOML files in
//! `params/` (or ArduPilot's `.parm` files), and the typed configuration built from them. No
//! I/O beyond reading the files.

mod error;
mod names;
pub mod parm;
mod rc;
mod registry;
mod set;
mod vehicle;

pub use error::ParamError;
pub use names::{any_name_hint, file_key_hint, mav_name_hint};
pub use rc::{OutputsConfig, RC_CHANNELS, RcChannelConfig, RcConfig};
pub use registry::{
    Effect, Key, LINKED, PARAMS, ParamDef, format_number, index_of, index_of_mav_name, linked,
    resolve,
};
pub use set::{ParamSet, markdown_table};
pub use vehicle::{
    AutopilotConfig, BatteryConfig, EkfFailsafeAction, FailsafeAction, FailsafeConfig, FenceConfig,
    LandingConfig, LauncherConfig, LogConfig, PilotConfig, RocketConfig, SimConfig, SimFaults,
    VehicleConfig,
};
