//! flight.csv written on a thread of its own.

use std::path::Path;

use super::{CSV, create};
use crate::sim::{FlightLog, LogRow};

/// What the flight.csv writer thread is sent.
pub(super) enum CsvMessage {
    /// The rows of a loop turn, then a flush.
    Rows(Vec<LogRow>),
}

/// flight.csv, formatted and written on a thread of its own: at `--speedup max` the vehicle
/// simulates about 1,700 s a second, 170,000 rows a second to format, which the link loop must
/// not pay for. Rows go over in a batch per loop turn (one wake-up of the thread, not one a
/// row). The channel is bounded: a writer that falls behind slows the loop, never loses rows.
pub(super) struct CsvWriter {
    tx: Option<std::sync::mpsc::SyncSender<CsvMessage>>,
    thread: Option<std::thread::JoinHandle<Result<(), String>>>,
}

impl CsvWriter {
    pub(super) fn start(dir: &Path) -> Result<Self, String> {
        let path = dir.join(CSV);
        let mut log =
            FlightLog::new(create(dir, CSV)?).map_err(|e| format!("{}: {e}", path.display()))?;
        let (tx, rx) = std::sync::mpsc::sync_channel::<CsvMessage>(64);
        let thread = std::thread::Builder::new()
            .name("flight.csv".into())
            .spawn(move || {
                for CsvMessage::Rows(rows) in rx {
                    rows.iter()
                        .try_for_each(|row| log.write(row))
                        .and_then(|()| log.flush())
                        .map_err(|e| format!("{}: {e}", path.display()))?;
                }
                log.flush().map_err(|e| format!("{}: {e}", path.display()))
            })
            .map_err(|e| format!("cannot start the flight.csv writer: {e}"))?;
        Ok(CsvWriter {
            tx: Some(tx),
            thread: Some(thread),
        })
    }

    /// False once the writer has stopped (on a write error; `finish` says which).
    pub(super) fn send(&self, message: CsvMessage) -> bool {
        self.tx.as_ref().is_some_and(|tx| tx.send(message).is_ok())
    }

    /// Every row written and flushed; the writer's error, if it had one.
    pub(super) fn finish(&mut self) -> Result<(), String> {
        self.tx = None;
        match self.thread.take().map(|t| t.join()) {
            Some(Ok(result)) => result,
            Some(Err(_)) => Err("the flight.csv writer panicked".into()),
            None => Ok(()),
        }
    }
}

impl Drop for CsvWriter {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}
