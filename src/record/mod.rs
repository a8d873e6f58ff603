//! `--record DIR`: the session's files, written as it happens so that a killed process leaves
//! them readable, whole records only, up to the last flush (at most 10 ms of wall time ago):
//!
//! - `flight.tlog`: every MAVLink frame in and out, each after an 8-byte big-endian µs
//!   timestamp (MAVProxy's format);
//! - `flight.csv`: the headless flight log's columns at 100 Hz of simulated time;
//! - `session.jsonl`: the training session's journal (`crate::training::Session`), one JSON
//!   line per happening;
//! - `launch-N.png`: the camera's view, HUD included, at the physics step round N left the
//!   tube (when the vehicle has a building to film);
//! - `flight.mp4`: the aiming camera's live video, H.264 at its wall-clock frame times (when
//!   the run streams video: written by `crate::video`, finished before the debrief);
//! - on a clean end, `debrief.json` and `debrief.html`, rebuilt from those files exactly as
//!   `firedrone-sitl debrief DIR` rebuilds them.
//!
//! The I/O edge of training: the session and the debrief are pure; this owns the files. Its
//! rooms: this file (the recorder), `csv_writer.rs` (flight.csv on a thread of its own),
//! `rebuild.rs` (the folder → debrief.json and debrief.html), `launch_frames.rs` (the
//! launch frames), `physics.rs` (`physics`'s shots
//! file and session folder, for a real ArduCopter flying the JSON physics).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::control::{Setpoint, YawTarget};
use crate::debrief::JournalLine;
use crate::frames::{paper_from_ned, paper_yaw_from_ned_heading};
use crate::params::ParamSet;
use crate::sim::{LOG_INTERVAL_US, LogRow, LoggedTarget, SimTime, SimVehicle};
use crate::training::{Session, TrainingTask};
use csv_writer::{CsvMessage, CsvWriter};
use launch_frames::LaunchFrames;

mod csv_writer;
mod launch_frames;
mod physics;
mod rebuild;

/// Why a recorded session ended: a word of the house's vocabulary (the journal's end line and
/// debrief.json say it), re-exported for the loop that ends a session.
pub use crate::vocab::EndReason;
pub use physics::{PhysicsRecordPlan, PhysicsRecorder, SHOTS};
pub use rebuild::rebuild;

pub const TLOG: &str = "flight.tlog";
pub const CSV: &str = "flight.csv";
pub const JOURNAL: &str = "session.jsonl";
pub const DEBRIEF_JSON: &str = "debrief.json";
pub const DEBRIEF_HTML: &str = "debrief.html";
/// The aiming camera's video of the session, when the run streams video (`crate::video`).
pub const VIDEO: &str = crate::debrief::FLIGHT_VIDEO;

/// The files are flushed at most this often (wall time).
const FLUSH_EVERY: std::time::Duration = std::time::Duration::from_millis(10);

/// Which clock stamps the tlog's frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TlogClock {
    /// Wall-clock µs since the Unix epoch (at `--speedup 1`, as MAVProxy stamps).
    Wall,
    /// The session's wall-clock start plus the simulated time since then: a replay runs at
    /// simulated pace, and the stamps agree with flight.csv and the debrief at any speedup.
    Simulated,
}

pub(super) fn create(dir: &Path, name: &str) -> Result<BufWriter<File>, String> {
    let path = dir.join(name);
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&path)
        .map_err(|e| format!("{}: cannot create: {e}", path.display()))?;
    Ok(BufWriter::with_capacity(64 * 1024, file))
}

/// A recording to start once the vehicle's links are up (a start that fails leaves no folder).
pub struct Plan {
    pub dir: PathBuf,
    pub task: Option<TrainingTask>,
    pub clock: TlogClock,
}

/// Refuses a folder that exists and is not empty: a session is never written over another.
pub fn check_folder(dir: &Path) -> Result<(), String> {
    if !dir.exists() {
        return Ok(());
    }
    let mut entries = std::fs::read_dir(dir)
        .map_err(|e| format!("--record {}: cannot read: {e}", dir.display()))?;
    if entries.next().is_some() {
        return Err(format!(
            "--record {}: the folder exists and is not empty; a recorded session is never \
             overwritten: choose a new folder",
            dir.display()
        ));
    }
    Ok(())
}

/// A session being recorded.
pub struct Recorder {
    dir: PathBuf,
    tlog: BufWriter<File>,
    csv: CsvWriter,
    /// flight.csv rows of this loop turn, not yet sent to the writer.
    rows: Vec<LogRow>,
    journal: BufWriter<File>,
    /// None without a building to film.
    launch_frames: Option<LaunchFrames>,
    session: Session,
    clock: TlogClock,
    start_unix_us: u64,
    start_sim: SimTime,
    last_stamp: u64,
    next_sample: SimTime,
    last_flush: std::time::Instant,
    /// The first write error (recording then stops; the vehicle flies on).
    failed: Option<String>,
}

impl Recorder {
    /// Starts recording into `dir`, which must not exist or must be empty: a session is never
    /// written over another.
    pub fn create(
        dir: &Path,
        task: Option<TrainingTask>,
        vehicle: &mut SimVehicle,
        clock: TlogClock,
    ) -> Result<Self, String> {
        check_folder(dir)?;
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("--record {}: cannot create: {e}", dir.display()))?;
        let defaults =
            ParamSet::load(&[crate::builtin::DEFAULT_PARAMS]).map_err(|e| e.to_string())?;
        let start_unix_us = crate::wall_clock::unix_micros();
        let (session, start) = Session::start(task, vehicle, &defaults, start_unix_us);
        let launch_frames = LaunchFrames::new(vehicle, dir)?;
        let csv = CsvWriter::start(dir)?;
        let mut recorder = Recorder {
            dir: dir.into(),
            tlog: create(dir, TLOG)?,
            csv,
            rows: Vec::new(),
            journal: create(dir, JOURNAL)?,
            launch_frames,
            session,
            clock,
            start_unix_us,
            start_sim: vehicle.time(),
            last_stamp: 0,
            next_sample: vehicle.time(),
            last_flush: std::time::Instant::now(),
            failed: None,
        };
        recorder.write_lines(&[start]);
        recorder.flush_now();
        if let Some(e) = recorder.failed.take() {
            return Err(e);
        }
        Ok(recorder)
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn fail(&mut self, what: &str, e: std::io::Error) {
        if self.failed.is_none() {
            let message = format!("{}: {what}: {e}; recording stopped", self.dir.display());
            tracing::error!("{message}");
            self.failed = Some(message);
        }
    }

    /// The tlog's stamp for a frame now: never earlier than the last one.
    fn stamp(&mut self, now: SimTime) -> u64 {
        let t = match self.clock {
            TlogClock::Wall => crate::wall_clock::unix_micros(),
            TlogClock::Simulated => self.start_unix_us + now.micros_since(self.start_sim),
        };
        self.last_stamp = self.last_stamp.max(t);
        self.last_stamp
    }

    /// One MAVLink frame, either direction, into the tlog.
    pub fn frame(&mut self, bytes: &[u8], now: SimTime) {
        if self.failed.is_some() {
            return;
        }
        // One write per record: the buffer never goes out between a stamp and its frame.
        let mut record = [0u8; 8 + crate::mavlink::codec::MAX_FRAME];
        let n = 8 + bytes.len().min(crate::mavlink::codec::MAX_FRAME);
        record[..8].copy_from_slice(&self.stamp(now).to_be_bytes());
        record[8..n].copy_from_slice(&bytes[..n - 8]);
        if let Err(e) = self.tlog.write_all(&record[..n]) {
            self.fail(TLOG, e);
        }
    }

    /// After every physics step: the frame of a round launched in it; every 10 ms of simulated
    /// time, a flight.csv row and a look by the training session (which may set parameters:
    /// its scheduled events).
    pub fn after_step(&mut self, vehicle: &mut SimVehicle) {
        if self.failed.is_none()
            && let Some(frames) = &mut self.launch_frames
            && let Err((name, e)) = frames.after_step(vehicle)
        {
            self.fail(&name, e);
        }
        if vehicle.time() < self.next_sample {
            return;
        }
        // 100 rows per simulated second on any physics rate (each row due 10 ms after the last).
        self.next_sample = self.next_sample.after_micros(LOG_INTERVAL_US);
        if self.next_sample <= vehicle.time() {
            self.next_sample = vehicle.time().after_micros(LOG_INTERVAL_US);
        }
        if self.failed.is_none() {
            self.rows
                .push(LogRow::of(vehicle.world(), &logged_target(vehicle)));
        }
        let mut out = Vec::new();
        self.session.observe(vehicle, &mut out);
        self.write_lines(&out);
    }

    fn write_lines(&mut self, lines: &[JournalLine]) {
        if self.failed.is_some() {
            return;
        }
        for line in lines {
            let text = serde_json::to_string(line).expect("journal lines serialise");
            if let Err(e) = writeln!(self.journal, "{text}") {
                self.fail(JOURNAL, e);
                return;
            }
        }
    }

    /// End of a loop turn: what was written reaches the files, at most every `FLUSH_EVERY` of
    /// wall time (at full speed a turn lasts microseconds; a write each would cost more than
    /// the recording). A killed process loses at most that much, and leaves whole records.
    pub fn flush(&mut self) {
        if self.last_flush.elapsed() < FLUSH_EVERY {
            return;
        }
        self.flush_now();
    }

    fn flush_now(&mut self) {
        self.last_flush = std::time::Instant::now();
        if self.failed.is_some() {
            return;
        }
        if let Err(e) = self.tlog.flush() {
            self.fail(TLOG, e);
        }
        if let Err(e) = self.journal.flush() {
            self.fail(JOURNAL, e);
        }
        if !self.rows.is_empty()
            && !self
                .csv
                .send(CsvMessage::Rows(std::mem::take(&mut self.rows)))
        {
            self.csv_failed();
        }
    }

    fn csv_failed(&mut self) {
        let e = self
            .csv
            .finish()
            .err()
            .unwrap_or_else(|| "the writer stopped".into());
        self.fail(CSV, std::io::Error::other(e));
    }

    /// Whether the training session is over (then the vehicle stops).
    pub fn is_over(&self) -> bool {
        self.session.is_over()
    }

    /// Closes the session: the end line, every file flushed, then the debrief built from the
    /// files. Returns the debrief's path.
    pub fn finish(mut self, vehicle: &SimVehicle, reason: EndReason) -> Result<PathBuf, String> {
        let end = self.session.end(vehicle, reason);
        self.write_lines(&[end]);
        self.flush_now();
        if let Err(e) = self.csv.finish() {
            self.fail(CSV, std::io::Error::other(e));
        }
        if let Some(frames) = &mut self.launch_frames
            && let Err((name, e)) = frames.finish()
        {
            self.fail(&name, e);
        }
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        let dir = self.dir.clone();
        drop(self);
        rebuild(&dir)?;
        Ok(dir.join(DEBRIEF_HTML))
    }
}

/// What flight.csv shows as the target: a position setpoint, or where the vehicle is.
fn logged_target(vehicle: &SimVehicle) -> LoggedTarget {
    let s = vehicle.world().plant().state();
    let setpoint = vehicle.world().setpoint();
    let position = match setpoint {
        Setpoint::Position { position, .. } => *position,
        _ => s.position,
    };
    let heading = match setpoint.yaw() {
        YawTarget::Heading(h) => h,
        YawTarget::Rate(_) => crate::control::heading_of(&s.attitude),
    };
    LoggedTarget {
        position_paper: paper_from_ned(position),
        yaw_paper_deg: paper_yaw_from_ned_heading(heading).to_degrees(),
    }
}
