//! Operator training, sans-IO: the task a session is flown against (`task`) and the session
//! itself (`session`): it watches the vehicle, plays the instructor's scheduled events, notes
//! what happened and which rules were broken, as journal lines. `crate::record` writes them.

pub mod session;
pub mod task;

pub use session::{Session, fired_round, params_changed};
pub use task::{RuleKind, TaskError, TrainingTask, Trigger, site_of};
