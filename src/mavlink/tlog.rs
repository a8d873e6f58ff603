//! Reading a telemetry log (tlog) into a session's journal and samples.
//!
//! A tlog (MAVProxy's format, and what a recorded session writes) is a sequence of records: an
//! 8-byte big-endian timestamp, µs since the Unix epoch, then one raw MAVLink 1 or 2 frame, in
//! both directions. This is the translation layer from that to the debrief's plain types: the
//! vehicle's HEARTBEATs, STATUSTEXTs, positions and launcher status become timeline entries,
//! events, shots and samples, and the operator's SIM_* PARAM_SETs and injected failures become
//! the instructor's live events. A log from elsewhere gives what it can.
//!
//! Robust by construction: any input is read without panicking, in one bounded pass per
//! question (which system is the vehicle; what it did), and every byte that is not part of a
//! CRC-valid record is counted as skipped.

use std::collections::BTreeMap;

use crate::debrief::{
    EventEntry, JournalLine, JournalStart, Sample, Shot, TimelineEntry, VehicleInfo, event_kind,
    timeline_kind,
};
use crate::faults::InjectedFaults;
use crate::frames::paper_from_ned;
use crate::mavlink::codec::{Frame, decode_at};
use crate::mavlink::dialect::{
    AUTOPILOT_VERSION_DATA, COMMAND_ACK_DATA, GLOBAL_POSITION_INT_DATA, HEARTBEAT_DATA,
    LAUNCHER_STATUS_DATA, MavAutopilot, MavCmd, MavLandedState, MavMessage, MavModeFlag, MavResult,
    MavType, PARAM_SET_DATA,
};
use crate::mavlink::identity::{AUTOPILOT_COMPONENT, mode_from_arducopter_number};
use crate::vehicle::{GeoPoint, LocalFrame};

/// What a tlog says, as the debrief's types.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TlogRecord {
    /// Journal lines derived from the log: a Start (vehicle from its first vehicle HEARTBEAT:
    /// sysid, autopilot name; start = first timestamp, RFC 3339 UTC), Timeline, Event, Shot
    /// lines, in time order. Empty when no record was read.
    pub lines: Vec<JournalLine>,
    pub samples: Vec<Sample>,
    /// Records read (CRC-valid frames with their timestamps), in both directions.
    pub frames: u64,
    /// Bytes that were not part of a record: garbage, a corrupted record, a truncated tail.
    pub skipped_bytes: u64,
    /// Last − first timestamp, s.
    pub duration_s: f64,
}

/// Reads a whole tlog. Never panics; memory is bounded by a constant times the input's size.
pub fn read(bytes: &[u8]) -> TlogRecord {
    let vehicle = identify_vehicle(bytes);
    let mut reader = Reader::new(vehicle);
    let mut records = Records::new(bytes);
    for (raw_us, frame) in &mut records {
        reader.record(raw_us, &frame);
    }
    reader.finish(records.skipped)
}

// ---------------------------------------------------------------------------------------------
// Records

/// Length of a record's timestamp.
const STAMP_LEN: usize = 8;
/// Shortest frame (MAVLink 1, empty payload).
const MIN_FRAME: usize = 8;
/// 2100-01-01 in Unix µs: a later timestamp is corrupt. It is also the bar a timestamp must
/// pass to resynchronise after garbage (with a CRC-valid frame behind it).
const MAX_PLAUSIBLE_US: u64 = 4_102_444_800_000_000;

/// The records of a tlog, in order, skipping what does not parse.
struct Records<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// Whether `pos` follows a good record (or is the start): then any timestamp is taken (the
    /// clock judges it); after garbage a record must also have a plausible one.
    in_sync: bool,
    skipped: u64,
}

impl<'a> Records<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        Records {
            bytes,
            pos: 0,
            in_sync: true,
            skipped: 0,
        }
    }
}

impl Iterator for Records<'_> {
    /// The raw timestamp (µs since the epoch, as written) and the frame.
    type Item = (u64, Frame);

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let rest = self.bytes.get(self.pos..).unwrap_or_default();
            if rest.len() < STAMP_LEN + MIN_FRAME {
                self.skipped += rest.len() as u64;
                self.pos = self.bytes.len();
                return None;
            }
            if let Some((raw_us, frame, len)) = record_at(rest, !self.in_sync) {
                self.pos += len;
                self.in_sync = true;
                return Some((raw_us, frame));
            }
            // Resynchronise: the next start marker at least one byte on, behind a timestamp.
            self.in_sync = false;
            let step = rest[STAMP_LEN + 1..]
                .iter()
                .position(|&b| b == 0xFE || b == 0xFD)
                .map_or(rest.len(), |i| i + 1);
            self.skipped += step as u64;
            self.pos += step;
        }
    }
}

/// The record at the start of `rest`: timestamp, frame and the record's length.
fn record_at(rest: &[u8], need_plausible: bool) -> Option<(u64, Frame, usize)> {
    let raw_us = u64::from_be_bytes(rest.get(..STAMP_LEN)?.try_into().ok()?);
    if need_plausible && raw_us > MAX_PLAUSIBLE_US {
        return None;
    }
    let (frame, len) = decode_at(&rest[STAMP_LEN..])?;
    Some((raw_us, frame, STAMP_LEN + len))
}

// ---------------------------------------------------------------------------------------------
// Which system is the vehicle

/// The vehicle's (sysid, compid): the first system whose autopilot component sends a HEARTBEAT
/// that is not a GCS's; failing that, any component's such HEARTBEAT; failing that, the first
/// autopilot component (not sysid 255) sending a position or attitude. It takes a pass of its
/// own because telemetry may come before the first HEARTBEAT; the pass stops at the answer.
fn identify_vehicle(bytes: &[u8]) -> Option<(u8, u8)> {
    let mut other_component = None;
    let mut telemetry_only = None;
    for (_, f) in Records::new(bytes) {
        match &f.message {
            Some(MavMessage::HEARTBEAT(hb)) if is_vehicle_heartbeat(f.system_id, hb) => {
                if f.component_id == AUTOPILOT_COMPONENT {
                    return Some((f.system_id, f.component_id));
                }
                other_component.get_or_insert((f.system_id, f.component_id));
            }
            Some(MavMessage::GLOBAL_POSITION_INT(_) | MavMessage::ATTITUDE(_))
                if f.component_id == AUTOPILOT_COMPONENT && f.system_id != GCS_SYSID =>
            {
                telemetry_only.get_or_insert((f.system_id, f.component_id));
            }
            _ => {}
        }
    }
    other_component.or(telemetry_only)
}

/// The system id GCSes use by convention (MAVProxy, QGroundControl, Mission Planner).
const GCS_SYSID: u8 = 255;

/// A HEARTBEAT from a flying vehicle's autopilot: not a GCS, not a peripheral (they say
/// MAV_AUTOPILOT_INVALID), not an antenna tracker.
fn is_vehicle_heartbeat(sysid: u8, hb: &HEARTBEAT_DATA) -> bool {
    sysid != GCS_SYSID
        && hb.mavtype != MavType::MAV_TYPE_GCS
        && hb.mavtype != MavType::MAV_TYPE_ANTENNA_TRACKER
        && hb.autopilot != MavAutopilot::MAV_AUTOPILOT_INVALID
}

// ---------------------------------------------------------------------------------------------
// Time

/// A forward step longer than this is believed only when the next record agrees, µs (1 h).
const MAX_JUMP_US: u64 = 3_600_000_000;
/// A step back this small is clamped (records from two links interleave), µs.
const MAX_JITTER_US: u64 = 1_000_000;

/// The log's timestamps as µs since the first, never decreasing. A jump (forward by more than
/// `MAX_JUMP_US`, back by more than `MAX_JITTER_US`) counts only when the next record
/// confirms it, so that one corrupt timestamp neither stretches nor freezes the rest; a
/// confirmed step back (the clock was set back) continues from where time was.
#[derive(Debug, Default)]
struct Clock {
    /// The first timestamp (time zero).
    base: Option<u64>,
    last_raw: u64,
    now_us: u64,
    /// An unconfirmed jump's timestamp.
    pending: Option<u64>,
}

impl Clock {
    fn stamp(&mut self, raw: u64) -> u64 {
        if raw > MAX_PLAUSIBLE_US {
            return self.now_us;
        }
        if self.base.is_none() {
            self.base = Some(raw);
            self.last_raw = raw;
            return 0;
        }
        if raw >= self.last_raw && raw - self.last_raw <= MAX_JUMP_US {
            return self.advance(raw - self.last_raw, raw);
        }
        if raw < self.last_raw && self.last_raw - raw <= MAX_JITTER_US {
            return self.now_us;
        }
        match self.pending.take() {
            Some(p) if raw >= p && raw - p <= MAX_JUMP_US => {
                // Confirmed: the time from the last good record to the jump (none if it went
                // back), then from the jump to this record.
                let step = p.saturating_sub(self.last_raw) + (raw - p);
                self.advance(step, raw)
            }
            _ => {
                self.pending = Some(raw);
                self.now_us
            }
        }
    }

    fn advance(&mut self, step: u64, raw: u64) -> u64 {
        self.now_us = self.now_us.saturating_add(step);
        self.last_raw = raw;
        self.pending = None;
        self.now_us
    }
}

// ---------------------------------------------------------------------------------------------
// What the frames mean

/// A second report of the same thing within this long is the same thing (links retransmit,
/// two links carry one broadcast), s.
const SAME_EVENT_S: f64 = 2.0;
/// How long after a refused fire's COMMAND_ACK its STATUSTEXT reason may come, s.
const REASON_WAIT_S: f64 = 1.0;
/// A failsafe reported again within this long (ArduCopter says several things) is one, s.
const FAILSAFE_EPISODE_S: f64 = 5.0;
/// Chunks a STATUSTEXT is reassembled from at most (MAVLink 2 `id`/`chunk_seq`).
const MAX_TEXT_CHUNKS: usize = 8;

/// One GLOBAL_POSITION_INT, kept raw until home is known (HOME_POSITION may come later).
#[derive(Clone, Copy, Debug)]
struct Fix {
    t_s: f64,
    geo: GeoPoint,
    relative_alt_m: f64,
    speed_mps: f64,
    tilt_deg: f64,
}

/// Home for the samples' origin: the last HOME_POSITION before the first takeoff (home is set
/// at arming, and may move while the vehicle waits on the ground), else before the first
/// arming, else the first one received.
#[derive(Debug, Default)]
struct HomeChoice {
    first: Option<GeoPoint>,
    latest: Option<GeoPoint>,
    at_arming: Option<GeoPoint>,
    at_takeoff: Option<GeoPoint>,
}

impl HomeChoice {
    fn chosen(&self) -> Option<GeoPoint> {
        self.at_takeoff.or(self.at_arming).or(self.first)
    }
}

/// A STATUSTEXT being put together from chunks.
#[derive(Debug)]
struct TextChunks {
    id: u16,
    next_seq: u8,
    chunks: usize,
    t_s: f64,
    text: String,
}

/// The failsafes ArduCopter (and this vehicle) announce, by the STATUSTEXT's start, with the
/// words the session recorder uses for each.
const FAILSAFES: [(&str, &str); 9] = [
    ("GCS Failsafe", "GCS failsafe"),
    ("Radio Failsafe", "Radio failsafe"),
    ("Battery Failsafe", "Battery failsafe"),
    ("Battery 1 is low", "Battery failsafe"),
    ("Battery 1 is critical", "Battery failsafe"),
    ("EKF Failsafe", "EKF failsafe"),
    ("EKF variance", "EKF failsafe"),
    ("Fence breach", "Fence breached"),
    ("Fence Breach", "Fence breached"),
];

/// The failsafe a STATUSTEXT announces (None for others, and for "... Cleared").
fn failsafe_of(text: &str) -> Option<&'static str> {
    if text.contains("Cleared") || text.contains("cleared") {
        return None;
    }
    if let Some((_, word)) = FAILSAFES.iter().find(|(start, _)| text.starts_with(start)) {
        return Some(word);
    }
    // "Max Alt fence breached", "Circle fence breached".
    (text.contains("fence breached") || text.contains("Fence breached")).then_some("Fence breached")
}

/// What a shot's STATUSTEXT says.
#[derive(Clone, Copy, Debug, PartialEq)]
enum ShotText {
    /// "Rocket {round} fired, {loaded} left".
    Fired { round: u32, loaded: Option<u32> },
    /// "Rocket {round}: ..." with the scorer's word and the distance from the window centre.
    Result {
        round: u32,
        result: &'static str,
        miss_m: Option<f64>,
    },
    /// "No target facade defined: impact not scored".
    NotScored,
}

/// Parses the vehicle's shot texts (`sim::SimVehicle::fire_rocket`).
fn shot_text(text: &str) -> Option<ShotText> {
    if text.starts_with("No target facade defined") {
        return Some(ShotText::NotScored);
    }
    let rest = text.strip_prefix("Rocket ")?;
    let digits = rest.bytes().take_while(u8::is_ascii_digit).count();
    let round: u32 = rest[..digits].parse().ok()?;
    let rest = &rest[digits..];
    if let Some(fired) = rest.strip_prefix(" fired") {
        let loaded = fired
            .trim_start_matches(',')
            .split_whitespace()
            .next()
            .and_then(|n| n.parse().ok());
        return Some(ShotText::Fired { round, loaded });
    }
    let rest = rest.strip_prefix(": ")?;
    let metres = |s: &str| {
        s.split_whitespace()
            .next()
            .and_then(|m| m.parse::<f64>().ok())
            .filter(|m| m.is_finite())
    };
    let (result, miss_m) = if let Some(r) = rest.strip_prefix("through the window, ") {
        ("through_window", metres(r))
    } else if let Some(r) = rest.strip_prefix("hit the wall ") {
        ("hit_wall", metres(r))
    } else if rest.starts_with("fell short") {
        ("short", None)
    } else if rest.starts_with("missed") {
        ("missed", None)
    } else {
        return None;
    };
    Some(ShotText::Result {
        round,
        result,
        miss_m,
    })
}

/// The launcher's result as LAUNCHER_STATUS reports it (when no STATUSTEXT said it).
fn status_result(s: &LAUNCHER_STATUS_DATA) -> (&'static str, Option<f64>) {
    let miss = Some(f64::from(s.miss_distance)).filter(|m| m.is_finite());
    if s.through_window != 0 {
        ("through_window", miss)
    } else if miss.is_some() {
        ("hit_wall", miss)
    } else if !s.impact_z.is_finite() {
        ("not_scored", None)
    } else if s.impact_z >= -0.01 {
        // A rocket that falls short ends its flight on the ground plane (NED z = 0).
        ("short", None)
    } else {
        ("missed", None)
    }
}

/// A MAVLink char array (NUL-terminated or full) as text.
fn char_array_text(bytes: &[u8]) -> String {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}

/// A float32 parameter value as the decimal it was typed as (6.1f32 is 6.1, not 6.0999999).
fn f32_decimal(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(f64::from(x))
}

/// tilt = acos(cos roll · cos pitch), degrees.
fn tilt_of(roll: f32, pitch: f32) -> Option<f64> {
    let c = (f64::from(roll).cos() * f64::from(pitch).cos()).clamp(-1.0, 1.0);
    Some(c.acos().to_degrees()).filter(|t| t.is_finite())
}

/// The vehicle's name from its HEARTBEAT: ArduPilot's firmware by frame type, PX4, or the
/// autopilot's MAVLink name.
fn autopilot_name(autopilot: MavAutopilot, mavtype: MavType) -> String {
    match autopilot {
        MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA => {
            let t = format!("{mavtype:?}");
            if is_copter(mavtype) {
                "ArduCopter"
            } else if t.contains("FIXED_WING") || t.contains("VTOL") {
                "ArduPlane"
            } else if t.contains("ROVER") || t.contains("BOAT") {
                "ArduRover"
            } else if t.contains("SUBMARINE") {
                "ArduSub"
            } else {
                "ArduPilot"
            }
            .into()
        }
        MavAutopilot::MAV_AUTOPILOT_PX4 => "PX4".into(),
        other => format!("{other:?}")
            .trim_start_matches("MAV_AUTOPILOT_")
            .to_string(),
    }
}

fn is_copter(mavtype: MavType) -> bool {
    format!("{mavtype:?}").ends_with("ROTOR")
        || matches!(
            mavtype,
            MavType::MAV_TYPE_TRICOPTER | MavType::MAV_TYPE_COAXIAL | MavType::MAV_TYPE_HELICOPTER
        )
}

/// The state of the reading pass.
struct Reader {
    vehicle: Option<(u8, u8)>,
    clock: Clock,
    frames: u64,
    t_s: f64,
    lines: Vec<JournalLine>,

    // Who the vehicle says it is.
    heartbeat: Option<(MavAutopilot, MavType)>,
    version: Option<AUTOPILOT_VERSION_DATA>,
    /// ArduPilot's "ArduCopter V4.5.1 (…)" banner.
    banner: Option<String>,

    // Its state, None until first reported.
    mode: Option<u32>,
    armed: Option<bool>,
    airborne: Option<bool>,
    launcher_armed: Option<bool>,

    // Where it was.
    fixes: Vec<Fix>,
    /// LOCAL_POSITION_NED samples, kept only while no GLOBAL_POSITION_INT has come.
    local: Vec<Sample>,
    home: HomeChoice,
    speed_mps: f64,
    tilt_deg: f64,
    /// Log time of the vehicle's boot (t − time_boot_ms), s: dates LAUNCHER_STATUS's launch.
    boot_at_s: Option<f64>,

    // Texts.
    chunks: Option<TextChunks>,
    failsafe_at: BTreeMap<&'static str, f64>,
    /// A refused fire's COMMAND_ACK waiting for its reason: when, and what it said.
    ack_refusal: Option<(f64, String)>,
    last_text_refusal: Option<(f64, String)>,

    // Shots.
    pending_shot: Option<Shot>,
    /// The last shot written: round and when its text came.
    last_shot: Option<(u32, f64)>,
    highest_round: u32,
    /// A fire STATUSTEXT came since the last LAUNCHER_STATUS (which then reports that fire).
    text_fire_since_status: bool,
    last_launch_usec: Option<u64>,
    last_status_t_s: f64,

    // The operator.
    params_set: BTreeMap<String, (f64, f64)>,
    faults: InjectedFaults,
}

impl Reader {
    fn new(vehicle: Option<(u8, u8)>) -> Self {
        Reader {
            vehicle,
            clock: Clock::default(),
            frames: 0,
            t_s: 0.0,
            lines: Vec::new(),
            heartbeat: None,
            version: None,
            banner: None,
            mode: None,
            armed: None,
            airborne: None,
            launcher_armed: None,
            fixes: Vec::new(),
            local: Vec::new(),
            home: HomeChoice::default(),
            speed_mps: 0.0,
            tilt_deg: 0.0,
            boot_at_s: None,
            chunks: None,
            failsafe_at: BTreeMap::new(),
            ack_refusal: None,
            last_text_refusal: None,
            pending_shot: None,
            last_shot: None,
            highest_round: 0,
            text_fire_since_status: false,
            last_launch_usec: None,
            last_status_t_s: 0.0,
            params_set: BTreeMap::new(),
            faults: InjectedFaults::default(),
        }
    }

    fn record(&mut self, raw_us: u64, f: &Frame) {
        self.frames += 1;
        self.t_s = self.clock.stamp(raw_us) as f64 * 1e-6;
        self.expire_ack_refusal();
        match self.vehicle {
            Some((sysid, compid)) if f.system_id == sysid => {
                // Other components of the vehicle (a gimbal, a companion) are not its autopilot.
                if f.component_id == compid {
                    self.vehicle_frame(f);
                }
            }
            _ => self.operator_frame(f),
        }
    }

    fn timeline(&mut self, t_s: f64, kind: &str, text: impl Into<String>) {
        self.lines.push(JournalLine::Timeline(TimelineEntry {
            t_s,
            kind: kind.into(),
            text: text.into(),
        }));
    }

    fn event(&mut self, t_s: f64, kind: &str, text: String, set: BTreeMap<String, f64>) {
        self.lines.push(JournalLine::Event(EventEntry {
            t_s,
            kind: kind.into(),
            text,
            set,
        }));
    }

    // --- The vehicle ---

    fn vehicle_frame(&mut self, f: &Frame) {
        let Some(message) = &f.message else { return };
        match message {
            MavMessage::HEARTBEAT(hb) => self.heartbeat(hb),
            MavMessage::EXTENDED_SYS_STATE(s) => {
                let airborne = match s.landed_state {
                    MavLandedState::MAV_LANDED_STATE_ON_GROUND => false,
                    MavLandedState::MAV_LANDED_STATE_IN_AIR
                    | MavLandedState::MAV_LANDED_STATE_TAKEOFF
                    | MavLandedState::MAV_LANDED_STATE_LANDING => true,
                    _ => return,
                };
                self.set_airborne(airborne);
            }
            MavMessage::GLOBAL_POSITION_INT(p) => self.global_position(p),
            MavMessage::LOCAL_POSITION_NED(p) => {
                self.boot_time(p.time_boot_ms);
                let speed = f64::from(p.vx.hypot(p.vy).hypot(p.vz));
                let paper = paper_from_ned(nalgebra::Vector3::new(p.x, p.y, p.z).cast::<f64>());
                let finite = paper.iter().all(|c| c.is_finite()) && speed.is_finite();
                if self.fixes.is_empty() && finite {
                    self.speed_mps = speed;
                    self.local.push(Sample {
                        t_s: self.t_s,
                        x_m: paper.x,
                        y_m: paper.y,
                        z_m: paper.z,
                        speed_mps: speed,
                        tilt_deg: self.tilt_deg,
                    });
                }
            }
            MavMessage::ATTITUDE(a) => {
                self.boot_time(a.time_boot_ms);
                if let Some(tilt) = tilt_of(a.roll, a.pitch) {
                    self.tilt_deg = tilt;
                }
            }
            MavMessage::HOME_POSITION(h) => {
                let home = GeoPoint {
                    lat_deg: f64::from(h.latitude) * 1e-7,
                    lon_deg: f64::from(h.longitude) * 1e-7,
                    alt_m: f64::from(h.altitude) * 1e-3,
                };
                if is_fix(&home) {
                    self.home.first.get_or_insert(home);
                    self.home.latest = Some(home);
                }
            }
            MavMessage::STATUSTEXT(s) => {
                let raw = s.text.as_slice();
                let complete = raw.contains(&0);
                self.text_chunk(s.id, s.chunk_seq, char_array_text(raw), complete);
            }
            MavMessage::COMMAND_ACK(ack) => self.command_ack(ack),
            MavMessage::LAUNCHER_STATUS(s) => self.launcher_status(s),
            // What a GCS without the dialect reads the launcher from.
            MavMessage::NAMED_VALUE_INT(v) if char_array_text(v.name.as_slice()) == "LNCH_ARM" => {
                self.set_launcher(self.t_s, v.value != 0);
            }
            MavMessage::AUTOPILOT_VERSION(v) => {
                self.version.get_or_insert_with(|| v.clone());
            }
            _ => {}
        }
    }

    fn heartbeat(&mut self, hb: &HEARTBEAT_DATA) {
        self.heartbeat.get_or_insert((hb.autopilot, hb.mavtype));
        if hb
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
            && self.mode != Some(hb.custom_mode)
        {
            self.mode = Some(hb.custom_mode);
            let name = self.mode_name(hb.custom_mode);
            self.timeline(self.t_s, timeline_kind::MODE, name);
        }
        let armed = hb
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED);
        // The state at the start of the log is no event, unless it is already armed.
        if self.armed.unwrap_or(false) != armed {
            if armed {
                self.timeline(self.t_s, timeline_kind::ARMED, "Armed");
                if self.home.at_arming.is_none() {
                    self.home.at_arming = self.home.latest;
                }
            } else {
                self.timeline(self.t_s, timeline_kind::DISARMED, "Disarmed");
            }
        }
        self.armed = Some(armed);
    }

    /// ArduCopter's name for a mode number (`identity`); others by number.
    fn mode_name(&self, custom_mode: u32) -> String {
        let copter = self.heartbeat.is_some_and(|(autopilot, mavtype)| {
            autopilot == MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA && is_copter(mavtype)
        });
        match mode_from_arducopter_number(custom_mode).filter(|_| copter) {
            Some(mode) => mode.name().into(),
            None => format!("custom_mode {custom_mode}"),
        }
    }

    fn set_airborne(&mut self, airborne: bool) {
        if self.airborne.unwrap_or(false) != airborne {
            if airborne {
                self.timeline(self.t_s, timeline_kind::AIRBORNE, "Took off");
                if self.home.at_takeoff.is_none() {
                    self.home.at_takeoff = self.home.latest;
                }
            } else {
                self.timeline(self.t_s, timeline_kind::LANDED, "Landed");
            }
        }
        self.airborne = Some(airborne);
    }

    /// The launcher's state from any of its reports (text, LAUNCHER_STATUS, NAMED_VALUE_INT):
    /// the first to tell of a change makes the entry.
    fn set_launcher(&mut self, t_s: f64, armed: bool) {
        if self.launcher_armed.unwrap_or(false) != armed {
            if armed {
                self.timeline(t_s, timeline_kind::LAUNCHER_ARMED, "Launcher armed");
            } else {
                self.timeline(t_s, timeline_kind::LAUNCHER_SAFE, "Launcher safe");
            }
        }
        self.launcher_armed = Some(armed);
    }

    fn boot_time(&mut self, time_boot_ms: u32) {
        self.boot_at_s = Some(self.t_s - f64::from(time_boot_ms) * 1e-3);
    }

    fn global_position(&mut self, p: &GLOBAL_POSITION_INT_DATA) {
        self.boot_time(p.time_boot_ms);
        let (vx, vy, vz) = (f64::from(p.vx), f64::from(p.vy), f64::from(p.vz));
        let speed = (vx * vx + vy * vy + vz * vz).sqrt() * 0.01;
        self.speed_mps = speed;
        let geo = GeoPoint {
            lat_deg: f64::from(p.lat) * 1e-7,
            lon_deg: f64::from(p.lon) * 1e-7,
            alt_m: f64::from(p.alt) * 1e-3,
        };
        if !is_fix(&geo) {
            return; // no position yet (ArduPilot sends 0, 0)
        }
        self.local.clear();
        self.fixes.push(Fix {
            t_s: self.t_s,
            geo,
            relative_alt_m: f64::from(p.relative_alt) * 1e-3,
            speed_mps: speed,
            tilt_deg: self.tilt_deg,
        });
    }

    fn command_ack(&mut self, ack: &COMMAND_ACK_DATA) {
        if ack.command != MavCmd::MAV_CMD_DO_FIRE_ROCKET
            || matches!(
                ack.result,
                MavResult::MAV_RESULT_ACCEPTED | MavResult::MAV_RESULT_IN_PROGRESS
            )
        {
            return;
        }
        let reason_came = self
            .last_text_refusal
            .as_ref()
            .is_some_and(|(t, _)| self.t_s - t <= SAME_EVENT_S);
        if !reason_came && self.ack_refusal.is_none() {
            let result = format!("{:?}", ack.result);
            let text = format!("Fire refused: {}", result.trim_start_matches("MAV_RESULT_"));
            self.ack_refusal = Some((self.t_s, text));
        }
    }

    /// A refused fire's COMMAND_ACK whose STATUSTEXT reason did not come in time stands alone.
    fn expire_ack_refusal(&mut self) {
        if let Some((t, _)) = &self.ack_refusal
            && self.t_s - t > REASON_WAIT_S
        {
            self.flush_ack_refusal();
        }
    }

    fn flush_ack_refusal(&mut self) {
        if let Some((t, text)) = self.ack_refusal.take() {
            self.timeline(t, timeline_kind::FIRE_REFUSED, text);
        }
    }

    /// Puts STATUSTEXT chunks together (a text of at most 50 characters is one chunk, id 0).
    fn text_chunk(&mut self, id: u16, seq: u8, text: String, complete: bool) {
        let continues = self
            .chunks
            .as_ref()
            .is_some_and(|c| id != 0 && c.id == id && c.next_seq == seq);
        if !continues && let Some(c) = self.chunks.take() {
            self.status_text(c.t_s, &c.text);
        }
        if id == 0 {
            self.status_text(self.t_s, &text);
            return;
        }
        let t_s = self.t_s;
        let c = self.chunks.get_or_insert_with(|| TextChunks {
            id,
            next_seq: seq,
            chunks: 0,
            t_s,
            text: String::new(),
        });
        c.text.push_str(&text);
        c.next_seq = seq.wrapping_add(1);
        c.chunks += 1;
        if (complete || c.chunks >= MAX_TEXT_CHUNKS)
            && let Some(c) = self.chunks.take()
        {
            self.status_text(c.t_s, &c.text);
        }
    }

    /// What a whole STATUSTEXT from the vehicle means.
    fn status_text(&mut self, t_s: f64, text: &str) {
        if self.banner.is_none()
            && (text.starts_with("Ardu") || text.starts_with("PX4"))
            && text.contains(" V")
        {
            self.banner = Some(text.to_string());
        }
        if let Some(shot) = shot_text(text) {
            self.shot_text(t_s, shot);
        } else if text.starts_with("Fire: ") {
            self.text_refusal(t_s, text);
        } else if text.starts_with("Crash") {
            self.timeline(t_s, timeline_kind::CRASH, "Crashed");
        } else if text == "Launcher armed" {
            self.set_launcher(t_s, true);
        } else if text.starts_with("Launcher safe") {
            self.set_launcher(t_s, false);
        } else if let Some(word) = failsafe_of(text) {
            let repeat = self
                .failsafe_at
                .get(word)
                .is_some_and(|t| t_s - t <= FAILSAFE_EPISODE_S);
            self.failsafe_at.insert(word, t_s);
            if !repeat {
                self.event(t_s, event_kind::FAILSAFE, word.into(), BTreeMap::new());
            }
        } else if text.contains("Failsafe Cleared") {
            // The next failsafe of that kind is a new episode, however soon.
            if let Some(word) = failsafe_of(&text.replace(" Cleared", "")) {
                self.failsafe_at.remove(word);
            }
        }
    }

    fn text_refusal(&mut self, t_s: f64, text: &str) {
        let repeat = self
            .last_text_refusal
            .as_ref()
            .is_some_and(|(t, said)| said == text && t_s - t <= 0.1);
        self.ack_refusal = None; // its reason came
        self.last_text_refusal = Some((t_s, text.to_string()));
        if !repeat {
            self.timeline(t_s, timeline_kind::FIRE_REFUSED, text);
        }
    }

    fn shot_text(&mut self, t_s: f64, shot: ShotText) {
        let last_shot = self.last_shot;
        let written = |round| last_shot.is_some_and(|(r, t)| r == round && t_s - t <= SAME_EVENT_S);
        match shot {
            ShotText::Fired { round, loaded } => {
                if written(round) || self.pending_shot.as_ref().is_some_and(|s| s.round == round) {
                    return;
                }
                self.write_pending_shot();
                self.pending_shot = Some(self.new_shot(round, t_s, self.speed_mps, self.tilt_deg));
                self.text_fire_since_status = true;
                if loaded == Some(0) {
                    // The launcher goes safe after its last round.
                    self.set_launcher(t_s, false);
                }
            }
            ShotText::Result {
                round,
                result,
                miss_m,
            } => {
                let mut shot = match self.pending_shot.take() {
                    Some(s) if s.round == round => s,
                    other => {
                        self.pending_shot = other;
                        if written(round) {
                            return;
                        }
                        // Its "fired" text was lost: the launch was about now.
                        self.write_pending_shot();
                        self.text_fire_since_status = true;
                        self.new_shot(round, t_s, self.speed_mps, self.tilt_deg)
                    }
                };
                shot.result = result.into();
                shot.miss_m = miss_m;
                self.write_shot(shot, t_s);
            }
            ShotText::NotScored => self.write_pending_shot(),
        }
    }

    fn new_shot(&mut self, round: u32, t_s: f64, speed_mps: f64, tilt_deg: f64) -> Shot {
        self.highest_round = self.highest_round.max(round);
        Shot {
            round,
            t_s,
            result: "not_scored".into(),
            miss_m: None,
            impact_right_m: None,
            impact_up_m: None,
            speed_mps,
            tilt_deg,
            from_launch_point_m: None,
        }
    }

    /// A fired rocket whose result never came is written as not scored.
    fn write_pending_shot(&mut self) {
        if let Some(shot) = self.pending_shot.take() {
            let t = shot.t_s;
            self.write_shot(shot, t);
        }
    }

    /// The fire entry (with its result, as the session recorder writes it) and the shot.
    fn write_shot(&mut self, shot: Shot, said_at: f64) {
        self.last_shot = Some((shot.round, said_at));
        let text = format!("Rocket {} fired: {}", shot.round, shot.result);
        self.timeline(shot.t_s, timeline_kind::FIRE, text);
        self.lines.push(JournalLine::Shot(shot));
    }

    /// LAUNCHER_STATUS: the launcher's state, and a launch no STATUSTEXT told of.
    fn launcher_status(&mut self, s: &LAUNCHER_STATUS_DATA) {
        let previous = self.last_launch_usec.replace(s.last_launch_usec);
        let launched = previous.is_some_and(|p| p != s.last_launch_usec) && s.last_launch_usec != 0;
        if launched && !self.text_fire_since_status {
            // Dated by the vehicle's boot clock, within the time since the last status.
            let at = self
                .boot_at_s
                .map_or(self.t_s, |boot| boot + s.last_launch_usec as f64 * 1e-6);
            let at = if at.is_finite() {
                at.clamp(self.last_status_t_s, self.t_s)
            } else {
                self.t_s
            };
            let (speed, tilt) = self.state_at(at);
            let round = self.highest_round.saturating_add(1);
            self.write_pending_shot();
            let mut shot = self.new_shot(round, at, speed, tilt);
            let (result, miss_m) = status_result(s);
            shot.result = result.into();
            shot.miss_m = miss_m;
            self.write_shot(shot, self.t_s);
        }
        self.text_fire_since_status = false;
        self.last_status_t_s = self.t_s;
        self.set_launcher(self.t_s, s.armed != 0);
    }

    /// Speed and tilt in the last sample at or before `t_s` (the latest known without one).
    fn state_at(&self, t_s: f64) -> (f64, f64) {
        let i = self.fixes.partition_point(|f| f.t_s <= t_s);
        if let Some(f) = i.checked_sub(1).map(|i| &self.fixes[i]) {
            return (f.speed_mps, f.tilt_deg);
        }
        let i = self.local.partition_point(|s| s.t_s <= t_s);
        match i.checked_sub(1).map(|i| &self.local[i]) {
            Some(s) => (s.speed_mps, s.tilt_deg),
            None => (self.speed_mps, self.tilt_deg),
        }
    }

    // --- The operator ---

    fn operator_frame(&mut self, f: &Frame) {
        let vehicle = self.vehicle;
        let to_vehicle = |target: u8| match vehicle {
            Some((sysid, _)) => target == sysid || target == 0,
            None => true,
        };
        match &f.message {
            Some(MavMessage::PARAM_SET(p)) if to_vehicle(p.target_system) => self.param_set(p),
            Some(MavMessage::COMMAND_LONG(c))
                if c.command == MavCmd::MAV_CMD_INJECT_FAILURE && to_vehicle(c.target_system) =>
            {
                self.inject_failure(c.param1, c.param2, c.param3);
            }
            Some(MavMessage::COMMAND_INT(c))
                if c.command == MavCmd::MAV_CMD_INJECT_FAILURE && to_vehicle(c.target_system) =>
            {
                self.inject_failure(c.param1, c.param2, c.param3);
            }
            _ => {}
        }
    }

    /// A SIM_* PARAM_SET: the instructor changing the simulation live (as the recorder writes
    /// it). A GCS resends one until it hears the PARAM_VALUE: that is not a second change.
    fn param_set(&mut self, p: &PARAM_SET_DATA) {
        let name = char_array_text(p.param_id.as_slice());
        let value = f32_decimal(p.param_value);
        if !name.starts_with("SIM_") || !value.is_finite() {
            return;
        }
        let t = self.t_s;
        let resent = self
            .params_set
            .get(&name)
            .is_some_and(|&(v, at)| v == value && t - at <= SAME_EVENT_S);
        self.params_set.insert(name.clone(), (value, t));
        if !resent {
            let text = format!("{name} = {}", crate::params::format_number(value));
            let set = BTreeMap::from([(name, value)]);
            self.event(t, event_kind::INSTRUCTOR_LIVE, text, set);
        }
    }

    /// MAV_CMD_INJECT_FAILURE, applied as the vehicle applies it (`failure`): an event when the
    /// injected faults change, in the recorder's words. Retransmissions change nothing.
    fn inject_failure(&mut self, unit: f32, kind: f32, instance: f32) {
        if let Ok((faults, _)) = crate::mavlink::failure::apply(unit, kind, instance, self.faults)
            && faults != self.faults
        {
            self.faults = faults;
            let text = format!("failures injected: {}", faults.describe());
            self.event(self.t_s, event_kind::INSTRUCTOR_LIVE, text, BTreeMap::new());
        }
    }

    // --- The end ---

    fn finish(mut self, skipped_bytes: u64) -> TlogRecord {
        if let Some(c) = self.chunks.take() {
            self.status_text(c.t_s, &c.text);
        }
        self.flush_ack_refusal();
        self.write_pending_shot();
        let samples = self.samples();
        let duration_s = self.clock.now_us as f64 * 1e-6;
        let mut lines = std::mem::take(&mut self.lines);
        // Shots are written when their result comes, dated at the launch.
        lines.sort_by(|a, b| line_time(a).total_cmp(&line_time(b)));
        if self.frames > 0 {
            let start_unix_us = self.clock.base.unwrap_or(0);
            lines.insert(
                0,
                JournalLine::Start(JournalStart {
                    start_utc: crate::time::rfc3339_utc(start_unix_us),
                    start_unix_us,
                    vehicle: self.vehicle_info(),
                    task: None,
                    site: None,
                    params_changed: Vec::new(),
                }),
            );
        }
        TlogRecord {
            lines,
            samples,
            frames: self.frames,
            skipped_bytes,
            duration_s,
        }
    }

    /// Positions relative to home in the paper's frame; without a HOME_POSITION, horizontally
    /// from the first fix and vertically the vehicle's own height above home.
    fn samples(&mut self) -> Vec<Sample> {
        let Some(first) = self.fixes.first() else {
            return std::mem::take(&mut self.local);
        };
        let (origin, relative_alt) = match self.home.chosen() {
            Some(home) => (home, false),
            None => (first.geo, true),
        };
        let frame = LocalFrame { origin };
        self.fixes
            .iter()
            .map(|f| {
                let p = paper_from_ned(frame.to_ned(&f.geo));
                Sample {
                    t_s: f.t_s,
                    x_m: p.x,
                    y_m: p.y,
                    z_m: if relative_alt { f.relative_alt_m } else { p.z },
                    speed_mps: f.speed_mps,
                    tilt_deg: f.tilt_deg,
                }
            })
            .collect()
    }

    fn vehicle_info(&self) -> VehicleInfo {
        let (autopilot, heartbeat_says) = match self.heartbeat {
            Some((autopilot, mavtype)) => {
                let name = autopilot_name(autopilot, mavtype);
                let t = format!("{mavtype:?}");
                let kind = t.trim_start_matches("MAV_TYPE_").to_lowercase();
                let says = format!("{name} ({kind})");
                (name, says)
            }
            None => ("unknown".to_string(), "unknown".to_string()),
        };
        let version = self.version.as_ref().map(|v| {
            let n = v.flight_sw_version;
            let number = format!("{}.{}.{}", n >> 24, (n >> 16) & 0xff, (n >> 8) & 0xff);
            // Our own vehicle's AUTOPILOT_VERSION says so (`telemetry::autopilot_version`).
            (number, v.flight_custom_version == *b"fdsitl01")
        });
        let software = match (version, &self.banner) {
            (Some((number, true)), _) => format!("firedrone-sitl ({autopilot} {number})"),
            (_, Some(banner)) => banner.clone(),
            (Some((number, false)), None) => format!("{autopilot} {number}"),
            (None, None) => heartbeat_says,
        };
        VehicleInfo {
            sysid: self.vehicle.map_or(0, |(sysid, _)| sysid),
            software,
            autopilot,
        }
    }
}

/// A position that is one: on the globe and not 0, 0 (what a vehicle without a fix sends).
fn is_fix(p: &GeoPoint) -> bool {
    p.is_valid() && (p.lat_deg != 0.0 || p.lon_deg != 0.0)
}

fn line_time(line: &JournalLine) -> f64 {
    match line {
        JournalLine::Start(_) => f64::NEG_INFINITY,
        JournalLine::Timeline(e) => e.t_s,
        JournalLine::Event(e) => e.t_s,
        JournalLine::Shot(s) => s.t_s,
        JournalLine::Violation(v) => v.t_s,
        JournalLine::End { t_s, .. } => *t_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mavlink::codec::encode;
    use crate::mavlink::dialect::*;
    use crate::mavlink::identity::arducopter_mode_number;
    use crate::vehicle::FlightMode;
    use ::rand::{Rng, SeedableRng};
    use nalgebra::Vector3;
    use rand_chacha::ChaCha8Rng;

    /// 2026-12-15T14:47:35.250Z.
    const T0: u64 = 1_797_346_055_250_000;
    const HOME: GeoPoint = GeoPoint {
        lat_deg: -35.363261,
        lon_deg: 149.16523,
        alt_m: 584.0,
    };

    /// A tlog being written: records at seconds after `T0`.
    #[derive(Default)]
    struct Log {
        bytes: Vec<u8>,
        seq: u8,
    }

    impl Log {
        fn at(&mut self, t_s: f64, sysid: u8, compid: u8, msg: MavMessage) -> &mut Self {
            let frame = encode(sysid, compid, self.seq, &msg);
            self.seq = self.seq.wrapping_add(1);
            self.raw(T0 + (t_s * 1e6).round() as u64, &frame)
        }
        fn vehicle(&mut self, t_s: f64, msg: MavMessage) -> &mut Self {
            self.at(t_s, 1, 1, msg)
        }
        fn gcs(&mut self, t_s: f64, msg: MavMessage) -> &mut Self {
            self.at(t_s, 255, 190, msg)
        }
        fn raw(&mut self, stamp: u64, frame: &[u8]) -> &mut Self {
            self.bytes.extend_from_slice(&stamp.to_be_bytes());
            self.bytes.extend_from_slice(frame);
            self
        }
    }

    fn heartbeat(mode: FlightMode, armed: bool) -> MavMessage {
        let mut base_mode = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
            | MavModeFlag::MAV_MODE_FLAG_STABILIZE_ENABLED;
        if armed {
            base_mode |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
        }
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: arducopter_mode_number(mode),
            mavtype: MavType::MAV_TYPE_QUADROTOR,
            autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
            base_mode,
            system_status: MavState::MAV_STATE_ACTIVE,
            mavlink_version: 3,
        })
    }

    fn gcs_heartbeat() -> MavMessage {
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: 0,
            mavtype: MavType::MAV_TYPE_GCS,
            autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
            base_mode: MavModeFlag::empty(),
            system_status: MavState::MAV_STATE_ACTIVE,
            mavlink_version: 3,
        })
    }

    fn e7(deg: f64) -> i32 {
        (deg * 1e7).round() as i32
    }

    /// GLOBAL_POSITION_INT `north`, `east` m from home and `up` m above it, moving at `v` (NED,
    /// m/s), as the vehicle's telemetry writes it.
    fn position(north: f64, east: f64, up: f64, v: [f64; 3]) -> MavMessage {
        let g = LocalFrame { origin: HOME }.to_geo(&Vector3::new(north, east, -up));
        let cm = |x: f64| (x * 100.0).round() as i16;
        MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
            time_boot_ms: 0,
            lat: e7(g.lat_deg),
            lon: e7(g.lon_deg),
            alt: (g.alt_m * 1000.0).round() as i32,
            relative_alt: (up * 1000.0).round() as i32,
            vx: cm(v[0]),
            vy: cm(v[1]),
            vz: cm(v[2]),
            hdg: 0,
        })
    }

    fn home_position() -> MavMessage {
        MavMessage::HOME_POSITION(HOME_POSITION_DATA {
            latitude: e7(HOME.lat_deg),
            longitude: e7(HOME.lon_deg),
            altitude: (HOME.alt_m * 1000.0) as i32,
            q: [1.0, 0.0, 0.0, 0.0],
            ..Default::default()
        })
    }

    fn attitude(roll_deg: f32, pitch_deg: f32) -> MavMessage {
        MavMessage::ATTITUDE(ATTITUDE_DATA {
            roll: roll_deg.to_radians(),
            pitch: pitch_deg.to_radians(),
            ..Default::default()
        })
    }

    fn text(s: &str) -> MavMessage {
        chunk(s, 0, 0)
    }

    fn chunk(s: &str, id: u16, chunk_seq: u8) -> MavMessage {
        MavMessage::STATUSTEXT(STATUSTEXT_DATA {
            severity: MavSeverity::MAV_SEVERITY_NOTICE,
            text: s.into(),
            id,
            chunk_seq,
        })
    }

    fn landed(on_ground: bool) -> MavMessage {
        MavMessage::EXTENDED_SYS_STATE(EXTENDED_SYS_STATE_DATA {
            vtol_state: MavVtolState::MAV_VTOL_STATE_UNDEFINED,
            landed_state: if on_ground {
                MavLandedState::MAV_LANDED_STATE_ON_GROUND
            } else {
                MavLandedState::MAV_LANDED_STATE_IN_AIR
            },
        })
    }

    fn param_set(name: &str, value: f32) -> MavMessage {
        MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: value,
            target_system: 1,
            target_component: 1,
            param_id: name.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        })
    }

    fn fire_ack(result: MavResult) -> MavMessage {
        MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
            command: MavCmd::MAV_CMD_DO_FIRE_ROCKET,
            result,
            progress: 0,
            result_param2: 0,
            target_system: 255,
            target_component: 190,
        })
    }

    fn timeline(r: &TlogRecord) -> Vec<(f64, String, String)> {
        r.lines
            .iter()
            .filter_map(|l| match l {
                JournalLine::Timeline(e) => Some((e.t_s, e.kind.clone(), e.text.clone())),
                _ => None,
            })
            .collect()
    }

    fn events(r: &TlogRecord) -> Vec<EventEntry> {
        r.lines
            .iter()
            .filter_map(|l| match l {
                JournalLine::Event(e) => Some(e.clone()),
                _ => None,
            })
            .collect()
    }

    fn shots(r: &TlogRecord) -> Vec<Shot> {
        r.lines
            .iter()
            .filter_map(|l| match l {
                JournalLine::Shot(s) => Some(s.clone()),
                _ => None,
            })
            .collect()
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    /// A short flight: arm, take off, an instructor's wind, a refused fire, a shot at the wall,
    /// a GCS failsafe, RTL, landing.
    fn flight() -> Log {
        let mut log = Log::default();
        log.gcs(0.0, gcs_heartbeat())
            .vehicle(0.1, heartbeat(FlightMode::Stabilize, false))
            .vehicle(0.2, home_position())
            .vehicle(0.3, landed(true))
            .vehicle(0.5, position(0.0, 0.0, 0.0, [0.0; 3]))
            .vehicle(1.0, heartbeat(FlightMode::Guided, true))
            .vehicle(2.0, landed(false))
            .vehicle(3.0, attitude(3.0, 4.0))
            .vehicle(3.0, position(10.0, 5.0, 20.0, [0.3, 0.4, 0.0]))
            .gcs(4.0, param_set("SIM_WIND_SPD", 6.0))
            .gcs(4.2, param_set("SIM_WIND_SPD", 6.0)) // retransmitted
            .gcs(4.5, param_set("WPNAV_SPEED", 500.0)) // not the simulation
            .vehicle(5.0, text("Launcher armed"))
            .vehicle(6.0, fire_ack(MavResult::MAV_RESULT_DENIED))
            .vehicle(6.0, text("Fire: moving at 1.20 m/s (LNCH_MAX_SPD 0.50)"))
            .vehicle(7.0, text("Rocket 1 fired, 3 left"))
            .vehicle(
                7.0,
                text("Rocket 1: hit the wall 0.84 m from window centre"),
            )
            .vehicle(8.0, text("GCS Failsafe"))
            .vehicle(8.0, heartbeat(FlightMode::Rtl, true))
            .vehicle(9.0, landed(true))
            .vehicle(9.5, text("Launcher safe (landed)"))
            .vehicle(10.0, heartbeat(FlightMode::Rtl, false));
        log
    }

    #[test]
    fn a_flight_becomes_timeline_events_shots_and_samples() {
        let r = read(&flight().bytes);
        assert_eq!(r.frames, 22);
        assert_eq!(r.skipped_bytes, 0);
        assert!(close(r.duration_s, 10.0, 1e-9));

        let JournalLine::Start(start) = &r.lines[0] else {
            panic!("no start line: {:?}", r.lines.first())
        };
        assert_eq!(start.start_unix_us, T0);
        assert_eq!(start.start_utc, "2026-12-15T14:47:35.250Z");
        assert_eq!(start.vehicle.sysid, 1);
        assert_eq!(start.vehicle.autopilot, "ArduCopter");
        assert_eq!(start.vehicle.software, "ArduCopter (quadrotor)");

        let got: Vec<(f64, String, String)> = timeline(&r)
            .into_iter()
            .map(|(t, k, x)| ((t * 1e3).round() / 1e3, k, x))
            .collect();
        use timeline_kind::*;
        let want: Vec<(f64, String, String)> = [
            (0.1, MODE, "STABILIZE"),
            (1.0, MODE, "GUIDED"),
            (1.0, ARMED, "Armed"),
            (2.0, AIRBORNE, "Took off"),
            (5.0, LAUNCHER_ARMED, "Launcher armed"),
            (
                6.0,
                FIRE_REFUSED,
                "Fire: moving at 1.20 m/s (LNCH_MAX_SPD 0.50)",
            ),
            (7.0, FIRE, "Rocket 1 fired: hit_wall"),
            (8.0, MODE, "RTL"),
            (9.0, LANDED, "Landed"),
            (9.5, LAUNCHER_SAFE, "Launcher safe"),
            (10.0, DISARMED, "Disarmed"),
        ]
        .into_iter()
        .map(|(t, k, x)| (t, k.to_string(), x.to_string()))
        .collect();
        assert_eq!(got, want);

        let ev = events(&r);
        assert_eq!(ev.len(), 2, "{ev:?}");
        assert_eq!(ev[0].kind, event_kind::INSTRUCTOR_LIVE);
        assert!(close(ev[0].t_s, 4.0, 1e-9));
        assert_eq!(ev[0].text, "SIM_WIND_SPD = 6");
        assert_eq!(
            ev[0].set,
            BTreeMap::from([("SIM_WIND_SPD".to_string(), 6.0)])
        );
        assert_eq!(ev[1].kind, event_kind::FAILSAFE);
        assert_eq!(ev[1].text, "GCS failsafe");
        assert!(close(ev[1].t_s, 8.0, 1e-9));
        assert!(ev[1].set.is_empty());

        let s = shots(&r);
        assert_eq!(s.len(), 1);
        let s = &s[0];
        assert_eq!((s.round, s.result.as_str()), (1, "hit_wall"));
        assert!(close(s.t_s, 7.0, 1e-9));
        assert_eq!(s.miss_m, Some(0.84));
        assert!(close(s.speed_mps, 0.5, 1e-9), "{}", s.speed_mps);
        let tilt = (3f64.to_radians().cos() * 4f64.to_radians().cos())
            .acos()
            .to_degrees();
        assert!(close(s.tilt_deg, tilt, 1e-4), "{} vs {tilt}", s.tilt_deg);
        assert_eq!((s.impact_right_m, s.impact_up_m), (None, None));
        assert_eq!(s.from_launch_point_m, None);

        assert_eq!(r.samples.len(), 2);
        let (a, b) = (r.samples[0], r.samples[1]);
        assert!(close(a.t_s, 0.5, 1e-9) && close(b.t_s, 3.0, 1e-9));
        for (got, want) in [(a.x_m, 0.0), (a.y_m, 0.0), (a.z_m, 0.0)] {
            assert!(close(got, want, 0.01), "{a:?}");
        }
        // 10 m north, 5 m east, 20 m up: the paper's frame is x north, y west, z up.
        for (got, want) in [(b.x_m, 10.0), (b.y_m, -5.0), (b.z_m, 20.0)] {
            assert!(close(got, want, 0.01), "{b:?}");
        }
        assert!(close(b.speed_mps, 0.5, 1e-9));
        assert!(close(b.tilt_deg, tilt, 1e-4));
    }

    #[test]
    fn garbage_a_bad_crc_and_a_truncated_tail_are_skipped_and_counted() {
        let mut records = Vec::new();
        for (i, msg) in [
            heartbeat(FlightMode::Loiter, false),
            position(1.0, 0.0, 0.0, [0.0; 3]),
            position(2.0, 0.0, 0.0, [0.0; 3]),
            position(3.0, 0.0, 0.0, [0.0; 3]),
            position(4.0, 0.0, 0.0, [0.0; 3]),
            position(5.0, 0.0, 0.0, [0.0; 3]),
        ]
        .into_iter()
        .enumerate()
        {
            let mut log = Log::default();
            log.vehicle(i as f64, msg);
            records.push(log.bytes);
        }
        // Garbage with start markers and a plausible timestamp in it.
        let mut garbage = vec![0xFD, 0x09, 0x00, 0x00, 0x01, 0xFE, 0x05, 0x00];
        garbage.extend_from_slice(&T0.to_be_bytes());
        garbage.extend_from_slice(&[0xFD, 0x1C, 0x00, 0x00, 0x07, 0x01, 0x01, 0x21, 0x00]);
        garbage.extend_from_slice(&[0x42; 20]);
        let mut bad_crc = records[3].clone();
        let n = bad_crc.len();
        bad_crc[n - 5] ^= 0x10; // a payload byte
        let tail = &records[5][..15];

        let mut bytes = Vec::new();
        bytes.extend_from_slice(&records[0]);
        bytes.extend_from_slice(&records[1]);
        bytes.extend_from_slice(&garbage);
        bytes.extend_from_slice(&records[2]);
        bytes.extend_from_slice(&bad_crc);
        bytes.extend_from_slice(&records[4]);
        bytes.extend_from_slice(tail);

        let r = read(&bytes);
        assert_eq!(r.frames, 4);
        assert_eq!(
            r.skipped_bytes,
            (garbage.len() + bad_crc.len() + tail.len()) as u64
        );
        let xs: Vec<f64> = r
            .samples
            .iter()
            .map(|s| (s.x_m * 10.0).round() / 10.0)
            .collect();
        // No HOME_POSITION: horizontally from the first fix (1 m north).
        assert_eq!(xs, [0.0, 1.0, 3.0]);
        assert!(close(r.duration_s, 4.0, 1e-9));

        // Garbage before the first record too.
        let mut lead = vec![0x55; 13];
        lead.extend_from_slice(&records[0]);
        let r = read(&lead);
        assert_eq!((r.frames, r.skipped_bytes), (1, 13));
        assert!(read(&[]).lines.is_empty());
    }

    #[test]
    fn timestamps_going_back_are_clamped_and_absurd_ones_ignored() {
        let s = 1_000_000u64;
        let stamps = [
            (T0, 0.0),
            (T0 + s, 1.0),
            (T0 + s / 2, 1.0), // half a second back: clamped
            (T0 + 2 * s, 2.0),
            (T0 + 3 * s, 3.0),
            (T0 - 100 * s, 3.0), // one corrupt stamp far back
            (T0 + 4 * s, 4.0),
            (u64::MAX, 4.0), // absurd
            (T0 + 5 * s, 5.0),
            (T0 + s, 5.0),             // the clock set back 4 s ...
            (T0 + s + s / 2, 5.5),     // ... and it stays back: time goes on from 5 s
            (T0 + 7200 * s, 5.5),      // one corrupt stamp 2 h ahead
            (T0 + s + 3 * s / 2, 6.5), // the next is where it should be
        ];
        let mut log = Log::default();
        let frame = encode(1, 1, 0, &position(0.0, 0.0, 0.0, [0.0; 3]));
        for (stamp, _) in stamps {
            log.raw(stamp, &frame);
        }
        let r = read(&log.bytes);
        assert_eq!(r.frames, stamps.len() as u64);
        let got: Vec<f64> = r.samples.iter().map(|x| x.t_s).collect();
        let want: Vec<f64> = stamps.iter().map(|(_, t)| *t).collect();
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(&want) {
            assert!(close(*g, *w, 1e-9), "{got:?} vs {want:?}");
        }
        assert!(close(r.duration_s, 6.5, 1e-9));
    }

    #[test]
    fn mavlink1_and_signed_mavlink2_frames_are_read() {
        use mavlink::MessageData;
        let mut signing = crate::mavlink::signing::Signing::default();
        signing.set_key([7; 32], 1);
        let mut signed = encode(1, 1, 0, &heartbeat(FlightMode::Loiter, true));
        signing.sign(&mut signed, 0, HEARTBEAT_DATA::EXTRA_CRC);
        assert_eq!(signed[2] & 1, 1);
        let mut v1 = mavlink::MAVLinkV1MessageRaw::new();
        v1.serialize_message(
            mavlink::MavHeader {
                system_id: 1,
                component_id: 1,
                sequence: 1,
            },
            &position(0.0, 0.0, 0.0, [1.0, 0.0, 0.0]),
        );
        assert_eq!(v1.raw_bytes()[0], 0xFE);
        let mut log = Log::default();
        log.raw(T0, &signed).raw(T0 + 500_000, v1.raw_bytes());
        let r = read(&log.bytes);
        assert_eq!((r.frames, r.skipped_bytes), (2, 0));
        let t = timeline(&r);
        assert_eq!(t[0].1, timeline_kind::MODE);
        assert_eq!(t[0].2, "LOITER");
        assert_eq!(t[1].1, timeline_kind::ARMED);
        assert_eq!(r.samples.len(), 1);
        assert!(close(r.samples[0].speed_mps, 1.0, 1e-9));
    }

    #[test]
    fn without_home_the_first_fix_is_the_origin_and_local_positions_fill_in() {
        let mut log = Log::default();
        log.vehicle(0.0, heartbeat(FlightMode::Loiter, false))
            .vehicle(1.0, position(2.0, 0.0, 1.5, [0.0; 3]))
            .vehicle(2.0, position(12.0, 5.0, 21.5, [0.0; 3]));
        let r = read(&log.bytes);
        let b = r.samples[1];
        for (got, want) in [(b.x_m, 10.0), (b.y_m, -5.0), (b.z_m, 21.5)] {
            assert!(close(got, want, 0.01), "{b:?}");
        }

        let mut log = Log::default();
        log.vehicle(0.0, heartbeat(FlightMode::Loiter, false))
            .vehicle(
                1.0,
                MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
                    x: 3.0,
                    y: 4.0,
                    z: -10.0,
                    vx: 3.0,
                    vy: 4.0,
                    ..Default::default()
                }),
            );
        let r = read(&log.bytes);
        let s = r.samples[0];
        assert_eq!((s.x_m, s.y_m, s.z_m, s.speed_mps), (3.0, -4.0, 10.0, 5.0));
    }

    #[test]
    fn launcher_status_tells_of_a_launch_no_text_told() {
        let status = |last_launch_usec: u64, armed: u8, through_window: u8, miss: f32| {
            MavMessage::LAUNCHER_STATUS(LAUNCHER_STATUS_DATA {
                last_launch_usec,
                impact_x: 20.0,
                impact_y: 0.0,
                impact_z: -30.0,
                miss_distance: miss,
                rounds_loaded: 2,
                armed,
                through_window,
            })
        };
        let mut at_boot_2s = position(0.0, 0.0, 10.0, [0.2, 0.0, 0.0]);
        if let MavMessage::GLOBAL_POSITION_INT(p) = &mut at_boot_2s {
            p.time_boot_ms = 2000; // booted at log time 0
        }
        let mut log = Log::default();
        log.vehicle(0.0, heartbeat(FlightMode::Loiter, true))
            .vehicle(1.0, status(0, 1, 0, f32::NAN))
            .vehicle(2.0, at_boot_2s)
            .vehicle(3.0, status(2_500_000, 1, 1, 0.3))
            .vehicle(4.0, status(2_500_000, 0, 1, 0.3))
            // A launch the texts tell of: LAUNCHER_STATUS then adds nothing.
            .vehicle(5.0, text("Rocket 2 fired, 1 left"))
            .vehicle(5.0, text("Rocket 2: fell short (ground)"))
            .vehicle(5.0, text("Rocket 2: fell short (ground)")) // from a second link
            .vehicle(6.0, status(5_000_000, 0, 0, f32::NAN));
        let r = read(&log.bytes);
        let t: Vec<(f64, String)> = timeline(&r)
            .into_iter()
            .skip(2) // mode, armed
            .map(|(t, k, _)| (t, k))
            .collect();
        let want = [
            (1.0, timeline_kind::LAUNCHER_ARMED),
            (2.5, timeline_kind::FIRE),
            (4.0, timeline_kind::LAUNCHER_SAFE),
            (5.0, timeline_kind::FIRE),
        ];
        assert_eq!(t.len(), want.len(), "{t:?}");
        for ((t, k), (wt, wk)) in t.iter().zip(want) {
            assert!(close(*t, wt, 1e-9) && k == wk, "{t} {k} vs {wt} {wk}");
        }
        let s = shots(&r);
        assert_eq!(s.len(), 2);
        assert_eq!((s[0].round, s[0].result.as_str()), (1, "through_window"));
        assert_eq!(s[0].miss_m, Some(0.3f32 as f64));
        assert!(close(s[0].speed_mps, 0.2, 1e-9));
        assert_eq!((s[1].round, s[1].result.as_str()), (2, "short"));
        assert_eq!(s[1].miss_m, None);
    }

    #[test]
    fn injected_failures_chunked_texts_and_refusals_with_no_reason() {
        let inject = |confirmation: u8| {
            MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
                param1: 4.0, // GPS
                param2: 1.0, // OFF
                command: MavCmd::MAV_CMD_INJECT_FAILURE,
                target_system: 1,
                target_component: 1,
                confirmation,
                ..Default::default()
            })
        };
        let long = "Fire: target 123.4 m, beyond LNCH_RNG_MAX 100.0 (and some more words)";
        let mut log = Log::default();
        log.vehicle(0.0, heartbeat(FlightMode::Loiter, true))
            .gcs(1.0, inject(0))
            .gcs(1.5, inject(1)) // retransmitted
            .vehicle(2.0, fire_ack(MavResult::MAV_RESULT_DENIED)) // no reason follows
            .vehicle(3.5, chunk(&long[..50], 9, 0))
            .vehicle(3.5, chunk(&long[50..], 9, 1))
            .vehicle(4.0, text("Battery 1 is low 10.50V used 1200 mAh"))
            .vehicle(4.0, text("Battery Failsafe"))
            .vehicle(5.0, text("EKF variance"));
        let r = read(&log.bytes);
        let ev = events(&r);
        let got: Vec<(&str, &str)> = ev
            .iter()
            .map(|e| (e.kind.as_str(), e.text.as_str()))
            .collect();
        assert_eq!(
            got,
            [
                (event_kind::INSTRUCTOR_LIVE, "failures injected: gps off"),
                (event_kind::FAILSAFE, "Battery failsafe"),
                (event_kind::FAILSAFE, "EKF failsafe"),
            ]
        );
        let refusals: Vec<(f64, String)> = timeline(&r)
            .into_iter()
            .filter(|(_, k, _)| k == timeline_kind::FIRE_REFUSED)
            .map(|(t, _, x)| (t, x))
            .collect();
        assert_eq!(
            refusals,
            [
                (2.0, "Fire refused: DENIED".to_string()),
                (3.5, long.to_string())
            ]
        );
    }

    /// Checks what must hold for any input.
    fn sane(bytes: &[u8], r: &TlogRecord) {
        assert!(r.skipped_bytes <= bytes.len() as u64);
        assert!(r.frames * (STAMP_LEN + MIN_FRAME) as u64 <= bytes.len() as u64);
        assert!(r.lines.len() as u64 <= 4 * r.frames + 1);
        assert!(r.samples.len() as u64 <= r.frames);
        assert!(r.duration_s.is_finite() && r.duration_s >= 0.0);
        let mut last = 0.0;
        for l in r.lines.iter().skip(1) {
            let t = line_time(l);
            assert!(t.is_finite() && t >= last && t <= r.duration_s, "{l:?}");
            last = t;
        }
        let mut last = 0.0;
        for s in &r.samples {
            for x in [s.t_s, s.x_m, s.y_m, s.z_m, s.speed_mps, s.tilt_deg] {
                assert!(x.is_finite(), "{s:?}");
            }
            assert!(s.t_s >= last);
            last = s.t_s;
        }
    }

    #[test]
    fn random_and_mangled_bytes_never_panic() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x7106);
        let mut buf = vec![0u8; 600];
        for _ in 0..100_000 {
            let n = rng.random_range(0..buf.len());
            rng.fill(&mut buf[..n]);
            // Now and then a start marker behind a plausible timestamp, to get past the first gate.
            if n > 20 && rng.random_bool(0.3) {
                let at = rng.random_range(0..n - 9);
                buf[at..at + 8].copy_from_slice(&T0.to_be_bytes());
                buf[at + 8] = if rng.random_bool(0.5) { 0xFD } else { 0xFE };
            }
            sane(&buf[..n], &read(&buf[..n]));
        }
        // A real log, mangled: bytes changed, cut short, pieces repeated.
        let good = flight().bytes;
        let (mut frames, mut lines) = (0, 0);
        for _ in 0..5_000 {
            let mut b = good.clone();
            for _ in 0..rng.random_range(1..8) {
                let i = rng.random_range(0..b.len());
                b[i] = rng.random();
            }
            if rng.random_bool(0.3) {
                let (i, j) = (rng.random_range(0..b.len()), rng.random_range(0..b.len()));
                let piece = b[i.min(j)..i.max(j)].to_vec();
                let at = rng.random_range(0..b.len());
                b.splice(at..at, piece);
            }
            b.truncate(rng.random_range(0..=b.len()));
            let r = read(&b);
            sane(&b, &r);
            frames += r.frames;
            lines += r.lines.len();
        }
        // The mangled logs were still mostly read.
        assert!(
            frames > 5_000 * 5 && lines > 5_000 * 3,
            "{frames} frames, {lines} lines"
        );
    }
}
