//! Headless scenarios: a TOML file of steps (arm, go to, hold, face the target, land) flown by
//! the onboard controller as fast as the machine allows, logged and summarised.
//!
//! Scenario files speak the paper's frame (z up, yaw counter-clockwise from x, degrees);
//! conversion to NED happens here through `crate::frames`, nowhere else.
//!
//! The rooms: `file.rs` (the file's schema and loading, the building it describes),
//! `check.rs` (every value and step checked at load), `run.rs` (the step runner), `film.rs`
//! (which camera frames a run hands out when), `summary.rs`
//! (what a run measured and its report), `sweep_spec.rs` (the `[sweep]` table's and `--vary`'s
//! words, checked against the registry).

mod check;
mod file;
mod film;
mod run;
mod summary;
mod sweep_spec;

pub use file::{
    Point, Scenario, ScenarioError, ScheduledEvent, Start, Step, SweepTable, Window, facade_of,
    parameter_changes,
};
pub use film::{Filming, FrameKind};
pub use run::{run, run_filmed};
pub use summary::{LaunchReport, StepReport, Summary};
pub use sweep_spec::{Dist, SweepSpec, Vary};
