//! `physics`'s files: every shot ArduCopter fires, one JSON line each as it happens
//! (`shots.jsonl`); with `--record DIR` the session folder besides: `flight.csv` (the flight
//! log's columns at 100 Hz of simulated time, as `run --record` writes it), `session.jsonl`
//! (the start with the site, each fire, refusal and restart, the end) and, at a clean end,
//! `debrief.json` and `debrief.html` rebuilt from them by `record::rebuild`.
//!
//! The times are the session's (`PhysicsCore::session_time`): ArduPilot's restarts start the
//! world's clock again, the log's goes on.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use serde::Serialize;

use super::csv_writer::{CsvMessage, CsvWriter};
use super::{DEBRIEF_HTML, FLUSH_EVERY, JOURNAL, check_folder, create, rebuild};
use crate::ardupilot_json::{Event, PhysicsCore};
use crate::control::heading_of;
use crate::debrief::{
    JournalLine, JournalStart, ParamChange, Shot, Site, TimelineEntry, VehicleInfo,
};
use crate::dynamics::Facade;
use crate::frames::{paper_from_ned, paper_yaw_from_ned_heading};
use crate::sim::{LOG_INTERVAL_US, LogRow, LoggedTarget, SimTime};
use crate::vocab::{EndReason, ShotResult, TimelineKind};

/// The shots file's name (in the session folder, or the current one without `--record`).
pub const SHOTS: &str = "shots.jsonl";

/// What to record, decided at the start (`startup::prepare_physics`).
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicsRecordPlan {
    /// The session folder (`--record`); None: the shots file alone.
    pub dir: Option<PathBuf>,
    pub shots: PathBuf,
    /// The site as the journal's start line gives it (None: shots are not scored).
    pub site: Option<Site>,
    pub facade: Option<Facade>,
    /// NED, m: shots are measured from it.
    pub launch_point: Option<Vector3<f64>>,
    pub params_changed: Vec<ParamChange>,
}

/// A shot as `shots.jsonl` has it: the debrief's shot, and when it was in ArduPilot's terms.
#[derive(Serialize)]
struct ShotLine<'a> {
    /// The process's start (RFC 3339 UTC): without `--record` the file gathers many runs.
    session_start_utc: &'a str,
    /// ArduPilot's frame count of the packet that fired.
    frame: u32,
    /// The world's clock (ArduPilot's timestamp), s; `t_s` is the session's.
    world_t_s: f64,
    #[serde(flatten)]
    shot: &'a Shot,
    /// The vehicle at the launch, NED from home, m.
    position_ned_m: [f64; 3],
}

/// A trigger pulled with nothing left to fire.
#[derive(Serialize)]
struct RefusedLine<'a> {
    session_start_utc: &'a str,
    frame: u32,
    world_t_s: f64,
    t_s: f64,
    result: ShotResult,
    reason: &'a str,
}

/// The session folder's files.
struct SessionFiles {
    dir: PathBuf,
    csv: CsvWriter,
    /// Rows not yet sent to the writer thread.
    rows: Vec<LogRow>,
    journal: BufWriter<File>,
    next_sample: SimTime,
}

/// The shots file and, with `--record`, the session's files.
pub struct PhysicsRecorder {
    plan: PhysicsRecordPlan,
    start_utc: String,
    shots: BufWriter<File>,
    session: Option<SessionFiles>,
    last_flush: std::time::Instant,
    /// The first write error (recording then stops; the physics goes on).
    failed: Option<String>,
}

/// Opens the shots file for appending (creating it): earlier runs' lines stay.
fn open_shots(path: &Path) -> Result<BufWriter<File>, String> {
    std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .map(BufWriter::new)
        .map_err(|e| format!("{}: cannot open: {e}", path.display()))
}

impl PhysicsRecorder {
    /// Starts: the session folder (which must not exist or be empty) with its journal's start
    /// line, and the shots file.
    pub fn create(plan: PhysicsRecordPlan) -> Result<Self, String> {
        let start_unix_us = crate::wall_clock::unix_micros();
        let start_utc = crate::time::rfc3339_utc(start_unix_us);
        let session = match &plan.dir {
            Some(dir) => {
                check_folder(dir)?;
                std::fs::create_dir_all(dir)
                    .map_err(|e| format!("--record {}: cannot create: {e}", dir.display()))?;
                Some(SessionFiles {
                    dir: dir.clone(),
                    csv: CsvWriter::start(dir)?,
                    rows: Vec::new(),
                    journal: create(dir, JOURNAL)?,
                    next_sample: SimTime::ZERO,
                })
            }
            None => None,
        };
        let mut recorder = PhysicsRecorder {
            shots: open_shots(&plan.shots)?,
            start_utc,
            session,
            last_flush: std::time::Instant::now(),
            failed: None,
            plan,
        };
        let start = JournalLine::Start(JournalStart {
            start_utc: recorder.start_utc.clone(),
            start_unix_us,
            vehicle: VehicleInfo {
                // ArduCopter's SYSID_THISMAV is its own: the physics never hears it.
                sysid: 0,
                software: format!("firedrone-sitl {} physics", env!("CARGO_PKG_VERSION")),
                autopilot: "ArduCopter over ArduPilot's JSON physics interface".into(),
            },
            task: None,
            site: recorder.plan.site,
            params_changed: recorder.plan.params_changed.clone(),
        });
        recorder.journal(&[start]);
        recorder.flush_now();
        match recorder.failed.take() {
            Some(e) => Err(e),
            None => Ok(recorder),
        }
    }

    /// The session folder, if recording one.
    pub fn dir(&self) -> Option<&Path> {
        self.session.as_ref().map(|s| s.dir.as_path())
    }

    pub fn shots_path(&self) -> &Path {
        &self.plan.shots
    }

    fn fail(&mut self, what: &Path, e: impl std::fmt::Display) {
        if self.failed.is_none() {
            let message = format!("{}: {e}; recording stopped", what.display());
            tracing::error!("{message}");
            self.failed = Some(message);
        }
    }

    fn journal(&mut self, lines: &[JournalLine]) {
        let Some(s) = self.session.as_mut() else {
            return;
        };
        if self.failed.is_some() {
            return;
        }
        for line in lines {
            let text = serde_json::to_string(line).expect("journal lines serialise");
            if let Err(e) = writeln!(s.journal, "{text}") {
                let path = s.dir.join(JOURNAL);
                self.fail(&path, e);
                return;
            }
        }
    }

    fn shot_line(&mut self, line: &impl Serialize) {
        if self.failed.is_some() {
            return;
        }
        let text = serde_json::to_string(line).expect("shot lines serialise");
        // Shots are rare and precious: each reaches the file at once.
        if let Err(e) = writeln!(self.shots, "{text}").and_then(|()| self.shots.flush()) {
            let path = self.plan.shots.clone();
            self.fail(&path, e);
        }
    }

    /// An event of the core, written down. A fired round comes back scored, for the caller to
    /// say.
    pub fn event(&mut self, event: &Event) -> Option<Shot> {
        match event {
            Event::Fire {
                frame_count,
                session_time,
                attempt,
            } => {
                let t_s = session_time.as_secs_f64();
                let world_t_s = attempt.time.as_secs_f64();
                match &attempt.result {
                    Ok(round) => {
                        let p = &self.plan;
                        let (fired, shot) = crate::training::fired_round(
                            t_s,
                            round,
                            p.facade.as_ref(),
                            p.launch_point,
                        );
                        self.journal(&[fired, JournalLine::Shot(shot.clone())]);
                        let utc = self.start_utc.clone();
                        let line = ShotLine {
                            session_start_utc: &utc,
                            frame: *frame_count,
                            world_t_s,
                            shot: &shot,
                            position_ned_m: round.position.into(),
                        };
                        self.shot_line(&line);
                        Some(shot)
                    }
                    Err(reason) => {
                        self.journal(&[timeline(t_s, TimelineKind::FireRefused, reason.clone())]);
                        let utc = self.start_utc.clone();
                        let line = RefusedLine {
                            session_start_utc: &utc,
                            frame: *frame_count,
                            world_t_s,
                            t_s,
                            result: ShotResult::NotFired,
                            reason,
                        };
                        self.shot_line(&line);
                        None
                    }
                }
            }
            Event::Restart {
                last_frame,
                frame_count,
                session_time,
            } => {
                let text = format!(
                    "ArduPilot restarted (frame {last_frame} → {frame_count}): the world \
                     started again"
                );
                let t_s = session_time.as_secs_f64();
                self.journal(&[timeline(t_s, TimelineKind::Restart, text)]);
                None
            }
        }
    }

    /// After each frame: a flight.csv row every 10 ms of the session's time (at the frame's
    /// end, where the world is), then the files flushed at most every `FLUSH_EVERY`.
    pub fn after_frame(&mut self, core: &PhysicsCore) {
        let now = core.session_time();
        if let Some(s) = self.session.as_mut()
            && now >= s.next_sample
        {
            s.next_sample = s.next_sample.after_micros(LOG_INTERVAL_US);
            if s.next_sample <= now {
                s.next_sample = now.after_micros(LOG_INTERVAL_US);
            }
            s.rows.push(log_row(core));
        }
        self.flush();
    }

    /// What was written reaches the files, at most every `FLUSH_EVERY` of wall time (also
    /// while ArduPilot is silent, so the journal's last lines are never held back long).
    pub fn flush(&mut self) {
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            self.flush_now();
        }
    }

    fn flush_now(&mut self) {
        self.last_flush = std::time::Instant::now();
        if self.failed.is_some() {
            return;
        }
        let Some(s) = self.session.as_mut() else {
            return;
        };
        if let Err(e) = s.journal.flush() {
            let path = s.dir.join(JOURNAL);
            self.fail(&path, e);
            return;
        }
        if !s.rows.is_empty() && !s.csv.send(CsvMessage::Rows(std::mem::take(&mut s.rows))) {
            let e = s
                .csv
                .finish()
                .err()
                .unwrap_or_else(|| "the writer stopped".into());
            let path = s.dir.join(super::CSV);
            self.fail(&path, e);
        }
    }

    /// The end (Ctrl-C, SIGTERM): the journal's end line, every file flushed, the debrief
    /// rebuilt from the folder. Returns debrief.html's path when recording a session.
    pub fn finish(mut self, core: &PhysicsCore) -> Result<Option<PathBuf>, String> {
        let t_s = core.session_time().as_secs_f64();
        self.journal(&[JournalLine::End {
            t_s,
            reason: EndReason::Signal,
        }]);
        self.flush_now();
        if let Some(s) = self.session.as_mut()
            && let Err(e) = s.csv.finish()
        {
            let path = s.dir.join(super::CSV);
            self.fail(&path, e);
        }
        if let Some(e) = self.failed.take() {
            return Err(e);
        }
        let Some(dir) = self.dir().map(Path::to_path_buf) else {
            return Ok(None);
        };
        drop(self);
        rebuild(&dir)?;
        Ok(Some(dir.join(DEBRIEF_HTML)))
    }
}

fn timeline(t_s: f64, kind: TimelineKind, text: String) -> JournalLine {
    JournalLine::Timeline(TimelineEntry { t_s, kind, text })
}

/// The world as a flight.csv row at the session's time. ArduCopter's targets are its own, so
/// the target columns show where the vehicle is.
fn log_row(core: &PhysicsCore) -> LogRow {
    let s = core.world().state();
    let target = LoggedTarget {
        position_paper: paper_from_ned(s.position),
        yaw_paper_deg: paper_yaw_from_ned_heading(heading_of(&s.attitude)).to_degrees(),
    };
    let mut row = LogRow::of(core.world().world(), &target);
    // The first column is the time: the session's, which goes on over restarts.
    row.0[0].0 = core.session_time().as_secs_f64();
    row
}
