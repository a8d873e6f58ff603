//! Sweeps: one scenario flown many times with parameters drawn at random, to measure how often
//! the shot goes through the window and what moves it.
//!
//! Pure, like the scenario runner: a sweep is a function from (scenario, parameters, spec, run
//! index) to a result [`Row`]. Run i's draws and its `SIM_SEED` come from (seed, i) alone, so
//! the rows never depend on threads, shards or order; [`fly_runs`] spreads runs over threads
//! (plain `std::thread::scope`), and the command line adds the progress bar. The files a sweep
//! writes (runs.csv, summary.json, sweep.json, the plots) are functions of the sorted rows and
//! the spec, which is why merged shards give the same bytes as one machine.
//!
//! - `--vary NAME=DIST` and the `[sweep]` table are `sim::scenario`'s (`SweepSpec`): the
//!   scenario file owns the table, and its words are checked when it loads.
//! - `draw.rs`: per-run seeds and draws (counter-based, from `crate::rng`).
//! - `flight.rs`: one run → one row; `exec.rs`: many runs on threads.
//! - `inert.rs`: a varied parameter that cannot act in the scenario's world (wind without
//!   drag), refused before anything flies.
//! - `row.rs`: the row and runs.csv; `summary.rs`: counts, Wilson interval, percentiles,
//!   summary.json; `meta.rs`: sweep.json; `plot.rs`: the SVG figures;
//!   `output.rs`: a sweep folder, written and merged; `plan.rs`: a sweep from the command
//!   line's words; `replay.rs`: one run flown again alone with its flight log (`--run I`).

mod draw;
mod exec;
mod flight;
mod inert;
mod meta;
mod output;
mod plan;
mod plot;
mod replay;
mod row;
mod summary;

/// The scenario file's `[sweep]` table and its words, parsed and checked where the scenario is.
pub use crate::sim::scenario::SweepTable;
pub use crate::sim::scenario::{Dist, SweepSpec, Vary};
pub use draw::{draws, run_seed};
pub use exec::fly_runs;
pub use flight::Prepared;
pub use meta::{Shard, SweepMeta};
pub use output::{merge, write_dir};
pub use plan::{Plan, render};
pub use replay::replay;
pub use row::{Row, RunResult, parse_csv, write_csv};
pub use summary::{Stats, SweepSummary, wilson};
