//! `sweep … --run I --out DIR`: one run of a sweep flown again alone, to look at it closely.
//! Run I's draws and seed come from (seed, I) alone, so it flies as it did in the sweep:
//! DIR/run.csv (the sweep's header and row I, the same bytes as that line of its runs.csv)
//! DIR/flight.csv (its flight log, as `scenario` writes one), and its figures and index.html
//! (as `scenario` draws them).

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use super::flight::Prepared;
use super::output::write_atomic;
use super::row::{Row, write_csv};
use crate::sim::FlightLog;

/// Flies run `run` of the sweep `prepared` into `dir`; returns its row.
pub fn replay(prepared: &Prepared, run: u64, dir: &Path) -> Result<Row, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
    let csv = dir.join("flight.csv");
    let cannot = |e: std::io::Error| format!("{}: cannot write: {e}", csv.display());
    let file = File::create(&csv).map_err(cannot)?;
    let mut log = FlightLog::new(BufWriter::new(file)).map_err(cannot)?;
    let row = prepared.fly_logged(run, Some(&mut log));
    log.finish().map_err(cannot)?;
    let run_csv = write_csv(&prepared.names(), std::slice::from_ref(&row));
    write_atomic(&dir.join("run.csv"), &run_csv)?;
    let page = crate::figures::Page {
        title: format!("Sweep run {run}"),
        description: "One run of a sweep, flown again alone (run.csv is its row).".into(),
        summary: run_csv,
    };
    crate::figures::write_dir(dir, &page)?;
    Ok(row)
}
