//! The reading pass: one state machine over the records, from the vehicle's frames (state,
//! position, texts, shots) and the operator's (SIM_* changes, failures injected) to journal
//! lines and samples. Its parts: `texts.rs` (STATUSTEXTs and fire refusals), `shots.rs`
//! (shots from texts and LAUNCHER_STATUS), `operator.rs` (the instructor's live changes).

use std::collections::BTreeMap;

use super::TlogRecord;
use super::clock::Clock;
use super::text::{char_array_text, tilt_of};
use super::vehicle::{autopilot_name, is_copter};
use crate::debrief::{
    EventEntry, JournalLine, JournalStart, Sample, Shot, TimelineEntry, VehicleInfo,
};
use crate::faults::InjectedFaults;
use crate::frames::paper_from_ned;
use crate::mavlink::codec::Frame;
use crate::mavlink::dialect::{
    AUTOPILOT_VERSION_DATA, GLOBAL_POSITION_INT_DATA, HEARTBEAT_DATA, MavAutopilot, MavLandedState,
    MavMessage, MavModeFlag, MavType,
};
use crate::mavlink::identity::mode_from_arducopter_number;
use crate::vehicle::{GeoPoint, LocalFrame};
use crate::vocab::{EventKind, Failsafe, TimelineKind};

mod operator;
mod shots;
mod texts;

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

/// The state of the reading pass.
pub(super) struct Reader {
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
    failsafe_at: BTreeMap<Failsafe, f64>,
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
    pub(super) fn new(vehicle: Option<(u8, u8)>) -> Self {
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

    pub(super) fn record(&mut self, raw_us: u64, f: &Frame) {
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

    fn timeline(&mut self, t_s: f64, kind: TimelineKind, text: impl Into<String>) {
        self.lines.push(JournalLine::Timeline(TimelineEntry {
            t_s,
            kind,
            text: text.into(),
        }));
    }

    fn event(&mut self, t_s: f64, kind: EventKind, text: String, set: BTreeMap<String, f64>) {
        self.lines.push(JournalLine::Event(EventEntry {
            t_s,
            kind,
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
            self.timeline(self.t_s, TimelineKind::Mode, name);
        }
        let armed = hb
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED);
        let on = (TimelineKind::Armed, "Armed");
        let off = (TimelineKind::Disarmed, "Disarmed");
        if self.changed(self.t_s, self.armed, armed, on, off) && self.home.at_arming.is_none() {
            self.home.at_arming = self.home.latest;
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
        let on = (TimelineKind::Airborne, "Took off");
        let off = (TimelineKind::Landed, "Landed");
        if self.changed(self.t_s, self.airborne, airborne, on, off)
            && self.home.at_takeoff.is_none()
        {
            self.home.at_takeoff = self.home.latest;
        }
        self.airborne = Some(airborne);
    }

    /// The launcher's state from any of its reports (text, LAUNCHER_STATUS, NAMED_VALUE_INT):
    /// the first to tell of a change makes the entry.
    fn set_launcher(&mut self, t_s: f64, armed: bool) {
        let on = (TimelineKind::LauncherArmed, "Launcher armed");
        let off = (TimelineKind::LauncherSafe, "Launcher safe");
        self.changed(t_s, self.launcher_armed, armed, on, off);
        self.launcher_armed = Some(armed);
    }

    /// A state that is on or off (armed, airborne, the launcher) reported `now`, after `was`:
    /// the `on` or `off` entry when it changed (the state at the start of the log is no
    /// change, unless it is on). Whether it has just come on.
    fn changed(
        &mut self,
        t_s: f64,
        was: Option<bool>,
        now: bool,
        on: (TimelineKind, &str),
        off: (TimelineKind, &str),
    ) -> bool {
        if was.unwrap_or(false) == now {
            return false;
        }
        let (kind, text) = if now { on } else { off };
        self.timeline(t_s, kind, text);
        now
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

    pub(super) fn finish(mut self, skipped_bytes: u64) -> TlogRecord {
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

pub(super) fn line_time(line: &JournalLine) -> f64 {
    match line {
        JournalLine::Start(_) => f64::NEG_INFINITY,
        JournalLine::Timeline(e) => e.t_s,
        JournalLine::Event(e) => e.t_s,
        JournalLine::Shot(s) => s.t_s,
        JournalLine::Violation(v) => v.t_s,
        JournalLine::End { t_s, .. } => *t_s,
    }
}
