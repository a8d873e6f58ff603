//! Headless scenarios: a TOML file of steps (arm, go to, hold, face the target, land) flown by
//! the onboard controller as fast as the machine allows, logged and summarised.
//!
//! Scenario files speak the paper's frame (z up, yaw counter-clockwise from x, degrees);
//! conversion to NED happens here through `crate::frames`, nowhere else.
//!
//! The rooms: `file.rs` (the file's schema and loading, the building it describes),
//! `check.rs` (every value and step checked at load), `run.rs` (the step runner), `summary.rs`
//! (what a run measured and its report).

mod check;
mod file;
mod run;
mod summary;

pub use file::{
    Point, Scenario, ScenarioError, ScheduledEvent, Start, Step, SweepTable, Window, facade_of,
    parameter_changes,
};
pub use run::run;
pub use summary::{LaunchReport, StepReport, Summary};
