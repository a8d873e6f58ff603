//! The debrief as data: what `debrief.json` holds (its schema is documented in the README) and
//! the journal lines a recorded session is written as (`session.jsonl`), from which the debrief
//! is rebuilt. Pure data, no I/O: the recorder writes it, `debrief` and the HTML page read it.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::vocab::{EndReason, EventKind, ShotResult, TimelineKind};

/// The `schema` value of every debrief.json this version writes.
pub const SCHEMA: &str = "firedrone-sitl/debrief/1";

/// A point in the paper's frame with its origin at home (x north, y west, z up), m.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SitePoint {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
}

/// The building the launcher aims at: the wall is the vertical plane through `target` facing
/// `launch_point`, with a `width_m` × `height_m` window centred on the target.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Site {
    pub target: SitePoint,
    pub launch_point: SitePoint,
    pub width_m: f64,
    pub height_m: f64,
}

/// The training task a session was flown against (from the `--training` file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskInfo {
    pub name: String,
    pub description: String,
    pub file: String,
    pub time_limit_s: f64,
    /// The rules with their penalties, so a debrief can be rebuilt from the journal alone.
    pub rules: Vec<RuleInfo>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RuleInfo {
    /// The rule's name in the training file (`missed_shot`, `fence_breach`, …).
    pub rule: String,
    /// Points deducted each time it is broken.
    pub penalty: f64,
    /// What the rule asks of the operator, in words.
    pub text: String,
}

/// A parameter whose value differs from the built-in default (MAVLink name and units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParamChange {
    pub name: String,
    pub value: f64,
    pub default: f64,
}

/// The vehicle that flew.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VehicleInfo {
    pub sysid: u8,
    /// "firedrone-sitl 0.1.0" for our own sessions; what the HEARTBEAT said for a foreign tlog.
    pub software: String,
    pub autopilot: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SessionInfo {
    /// Wall-clock start, RFC 3339 UTC, and the same as µs since the Unix epoch.
    pub start_utc: String,
    pub start_unix_us: u64,
    /// Simulated seconds from the start to the end of the record.
    pub duration_s: f64,
    pub vehicle: VehicleInfo,
    pub task: Option<TaskInfo>,
    pub site: Option<Site>,
    /// Parameters differing from the built-in defaults when the session started.
    pub params_changed: Vec<ParamChange>,
    /// Why the record ends: `signal`, `session_over`, `shutdown`, `reboot`, or `incomplete`
    /// (the process was killed; the debrief was rebuilt from what was on disk).
    pub end: EndReason,
    /// What the debrief was built from (`session.jsonl`, `flight.csv`, `flight.tlog`).
    pub sources: Vec<String>,
}

/// One deduction: a rule, how often it was broken, and the points it cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Deduction {
    pub rule: String,
    pub count: u32,
    pub penalty_each: f64,
    pub points: f64,
    pub reason: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Score {
    /// 0–100: 100 less every deduction, never below 0.
    pub points: f64,
    pub max: f64,
    pub deductions: Vec<Deduction>,
}

/// One rocket fired.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shot {
    pub round: u32,
    /// Simulated seconds from the start.
    pub t_s: f64,
    /// The scorer's word: through_window, hit_wall, short, missed; `not_scored` without a site.
    pub result: ShotResult,
    /// Distance from the window's centre in the wall's plane, m (None when it never reached it).
    pub miss_m: Option<f64>,
    /// Where it met the wall, from the window's centre as seen from the launch point:
    /// right and up, m (None when it never reached the wall).
    pub impact_right_m: Option<f64>,
    pub impact_up_m: Option<f64>,
    /// The vehicle at the launch (truth): speed, m/s; tilt, degrees; distance from the
    /// launch point, m (None without a site).
    pub speed_mps: f64,
    pub tilt_deg: f64,
    pub from_launch_point_m: Option<f64>,
    /// The camera's frame at the launch, a file in the session's folder (`launch-N.png`), when
    /// the recording kept one; the journal never names it (the rebuild finds the file).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub launch_frame: Option<String>,
}

/// An instructor event or a failsafe.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventEntry {
    pub t_s: f64,
    pub kind: EventKind,
    pub text: String,
    /// Parameters set by the event (MAVLink names and units); empty for failsafes.
    #[serde(default)]
    pub set: BTreeMap<String, f64>,
}

/// A rule broken.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    pub t_s: f64,
    pub rule: String,
    pub text: String,
    pub penalty: f64,
}

/// Mode changes, arming, launcher arming, fire commands.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimelineEntry {
    pub t_s: f64,
    pub kind: TimelineKind,
    pub text: String,
}

/// `debrief.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Debrief {
    pub schema: String,
    pub session: SessionInfo,
    /// None when there was no training task (no rules to score against).
    pub score: Option<Score>,
    pub shots: Vec<Shot>,
    pub events: Vec<EventEntry>,
    pub violations: Vec<Violation>,
    pub timeline: Vec<TimelineEntry>,
}

/// The vehicle at one moment, for the plots (from flight.csv, or a tlog's telemetry).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t_s: f64,
    /// Paper frame, origin at home: x north, y west, z up, m.
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub speed_mps: f64,
    pub tilt_deg: f64,
}

/// The first line of `session.jsonl`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JournalStart {
    pub start_utc: String,
    pub start_unix_us: u64,
    pub vehicle: VehicleInfo,
    pub task: Option<TaskInfo>,
    pub site: Option<Site>,
    pub params_changed: Vec<ParamChange>,
}

/// One line of `session.jsonl`, written (and flushed) as it happens.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "line", rename_all = "snake_case")]
pub enum JournalLine {
    Start(JournalStart),
    Timeline(TimelineEntry),
    Event(EventEntry),
    Shot(Shot),
    Violation(Violation),
    /// The clean end: simulated seconds and why.
    End {
        t_s: f64,
        reason: EndReason,
    },
}
