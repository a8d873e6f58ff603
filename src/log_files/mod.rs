//! The running vehicle's DataFlash logs as files: the I/O edge of `crate::dataflash` (whose
//! logger is pure). Rooms: `numbering` (ArduPilot's names and numbers, pure), `folder` (one
//! folder of numbered logs with LASTLOG.TXT, which the log protocol lists, reads and erases),
//! and this file, `VehicleLogs`: one logger, its bytes into the state folder's `logs/` and,
//! when a session is recorded, into the session folder's `logs/` as well.
//!
//! A log lasts from its start (arming, or at once under LOG_DISARMED) to the vehicle's reboot
//! or the end of the run, as ArduPilot's does; a download or an erase closes it, and the next
//! one starts as a new log (its own FMT and PARM rows) once no transfer is under way.

pub mod folder;
pub mod numbering;

use std::time::{Duration, Instant};

use crate::dataflash::{DataflashLogger, LogOptions};
use crate::mavlink::{LogInfo, LogRead, LogStore, WireItem};
use crate::sim::SimVehicle;
use folder::LogFolder;

/// The log folder's name in the state folder and in a session folder.
pub const LOGS_DIR: &str = "logs";
/// Written bytes reach the files at least this often (wall time).
const FLUSH_EVERY: Duration = Duration::from_millis(100);

/// A vehicle's logger and the folders its logs go to.
pub struct VehicleLogs {
    /// None between a log closed by the log protocol and the end of its transfer.
    logger: Option<DataflashLogger>,
    /// The state folder's (which the log protocol serves) first, then the session's.
    folders: Vec<LogFolder>,
    /// A folder that failed to write is left alone until the next log.
    failed: Vec<bool>,
    mission: Vec<WireItem>,
    bytes: Vec<u8>,
    last_flush: Instant,
    no_logs: NoLogs,
}

impl VehicleLogs {
    /// Logs into each of `dirs` (the first is the one the log protocol serves).
    pub fn new(dirs: Vec<std::path::PathBuf>, v: &SimVehicle) -> Self {
        let folders: Vec<LogFolder> = dirs.into_iter().map(LogFolder::new).collect();
        Self {
            logger: Some(new_logger(v)),
            failed: vec![false; folders.len()],
            folders,
            mission: Vec::new(),
            bytes: Vec::new(),
            last_flush: Instant::now(),
            no_logs: NoLogs,
        }
    }

    /// After every physics step: what the logger wrote, into every folder.
    pub fn after_step(&mut self, v: &SimVehicle) {
        let Some(logger) = self.logger.as_mut() else {
            return;
        };
        self.bytes.clear();
        // Writing into a Vec cannot fail.
        let _ = logger.after_step(v, &mut self.bytes);
        self.write_bytes(true);
    }

    /// The logger's new bytes into every folder; `start`: a folder without an open log starts
    /// one (else it is left out: its log was closed for a download).
    fn write_bytes(&mut self, start: bool) {
        if self.bytes.is_empty() {
            return;
        }
        for (folder, failed) in self.folders.iter_mut().zip(self.failed.iter_mut()) {
            if *failed || !(start || folder.is_writing()) {
                continue;
            }
            let result = if folder.is_writing() {
                Ok(())
            } else {
                folder.start().map(|path| {
                    tracing::info!("logging to {}", path.display());
                })
            };
            if let Err(e) = result.and_then(|()| folder.append(&self.bytes)) {
                tracing::warn!("{}: logging stopped: {e}", folder.dir().display());
                folder.stop();
                *failed = true;
            }
        }
    }

    /// After every loop turn: the mission the CMD rows name; a log closed by a download ends
    /// here and the next one waits until no transfer is under way (`transfer_busy`); the
    /// files are flushed now and then.
    pub fn after_turn(&mut self, v: &SimVehicle, mission: &[WireItem], transfer_busy: bool) {
        if self
            .folders
            .first_mut()
            .is_some_and(LogFolder::take_stopped)
        {
            self.close(v);
            self.logger = None;
        }
        if self.logger.is_none() && !transfer_busy {
            self.logger = Some(new_logger(v));
            self.mission.clear();
        }
        if let Some(logger) = self.logger.as_mut()
            && self.mission != mission
        {
            self.mission = mission.to_vec();
            logger.set_mission(mission);
        }
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            self.last_flush = Instant::now();
            for folder in &mut self.folders {
                if let Err(e) = folder.flush() {
                    tracing::warn!("{}: cannot write the log: {e}", folder.dir().display());
                }
            }
        }
    }

    /// The vehicle rebooted: the old one's log ends, the new one's starts afresh.
    pub fn restart(&mut self, old: &SimVehicle, new: &SimVehicle) {
        self.close(old);
        self.logger = Some(new_logger(new));
        self.mission.clear();
    }

    /// The end of the run: the log is finished and closed.
    pub fn finish(&mut self, v: &SimVehicle) {
        self.close(v);
        self.logger = None;
    }

    /// The logger's last rows, then every folder's log closed (a LOG_DISARMED 3 log in which
    /// the vehicle never armed is deleted, as ArduPilot deletes it at the next boot).
    fn close(&mut self, v: &SimVehicle) {
        if let Some(logger) = self.logger.as_mut() {
            self.bytes.clear();
            let _ = logger.finish(&mut self.bytes);
            let discard = v.config().log.discard_unarmed && !logger.logged_armed();
            self.write_bytes(false);
            for folder in &mut self.folders {
                match folder.writing_number() {
                    Some(number) if discard => folder.discard(number),
                    _ => folder.stop(),
                }
            }
        }
        for folder in &mut self.folders {
            folder.stop();
        }
        self.failed.fill(false);
    }

    /// The logs the log protocol serves: the state folder's (none without one).
    pub fn store(&mut self) -> &mut dyn LogStore {
        match self.folders.first_mut() {
            Some(folder) => folder,
            None => &mut self.no_logs,
        }
    }
}

/// A vehicle without a state folder: it has no logs to list.
struct NoLogs;

impl LogStore for NoLogs {
    fn count(&mut self) -> u16 {
        0
    }
    fn info(&mut self, _id: u16) -> LogInfo {
        LogInfo::default()
    }
    fn read(&mut self, _id: u16, _offset: u32, _buf: &mut [u8]) -> LogRead {
        LogRead::Failed
    }
    fn erase(&mut self) {}
    fn end_transfer(&mut self) {}
}

/// A logger whose GPS rows carry the wall clock's date (simulated time 0 is now minus the
/// vehicle's time).
fn new_logger(v: &SimVehicle) -> DataflashLogger {
    let now = crate::wall_clock::unix_micros();
    DataflashLogger::new(LogOptions {
        unix_epoch_us: Some(now.saturating_sub(v.time().as_micros())),
    })
}
