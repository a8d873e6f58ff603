//! The MAVLink vehicle core: per-link state, the command, parameter, guided and mission
//! microservices, and telemetry scheduling. Time comes in as an argument; bytes go out through
//! `take_outgoing`. Every command addressed to us gets exactly one COMMAND_ACK.

// SET_MODE, REQUEST_DATA_STREAM and the *_INT / BODY_NED frames are deprecated in the XML but
// still what QGroundControl, MAVProxy and pymavlink send.
#![allow(deprecated)]

use std::collections::{BTreeMap, VecDeque};

use crate::mavlink::dialect::*;
use mavlink::MessageData;
use nalgebra::{Rotation3, Vector3};

use super::codec::{Frame, encode, encode_command_ack};
use super::identity::{AUTOPILOT_COMPONENT, mode_from_arducopter_number};
use super::mission::{MissionService, Reply, StoredMission, wire_of_float, wire_of_int};
use super::streams::{Schedule, default_interval};
use super::telemetry;
use crate::control::YawTarget;
use crate::params::PARAMS;
use crate::sim::{SimTime, SimVehicle};
use crate::vehicle::{FlightMode, GeoPoint, MissionState, Refusal, Severity, TestThrottle};

/// A peer: one UDP address or TCP connection, named by the I/O layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct LinkId(pub u64);

/// Bytes for one link.
#[derive(Clone, Debug)]
pub struct Outgoing {
    pub link: LinkId,
    pub bytes: Vec<u8>,
}

#[derive(Debug, Default)]
struct Link {
    schedule: Schedule,
    sequence: u8,
    last_heard: Option<SimTime>,
}

/// A command already executed, remembered to answer retransmissions without re-executing.
#[derive(Clone, Copy, Debug)]
struct Executed {
    sender: (u8, u8),
    command: u16,
    result: MavResult,
    at: SimTime,
}

const RECENT_COMMANDS: usize = 32;
/// A retransmission older than this is executed again, µs.
const RETRANSMIT_WINDOW_US: u64 = 5_000_000;
/// At most this many outgoing frames queued between polls (beyond it, telemetry is dropped).
const MAX_OUTBOX: usize = 4096;
/// The launcher's commands (mavlink/firedrone.xml; no shipped dialect uses these ids).
pub const MAV_CMD_DO_FIRE_ROCKET: u16 = MavCmd::MAV_CMD_DO_FIRE_ROCKET as u16;
pub const MAV_CMD_DO_ARM_LAUNCHER: u16 = MavCmd::MAV_CMD_DO_ARM_LAUNCHER as u16;
/// Largest horizontal speed a command may ask for (WPNAV_SPEED's range), m/s.
const MAX_COMMANDED_SPEED: f64 = 50.0;
/// MAVLink FTP: the NAK opcode and the "file not found" error code.
const FTP_NAK: u8 = 129;
const FTP_ERR_FILE_NOT_FOUND: u8 = 10;
/// A long STATUSTEXT is cut into at most this many 50-character chunks.
const MAX_STATUSTEXT_CHUNKS: usize = 4;
/// Up to this speedup telemetry keeps its rates in simulated time.
const MAX_STREAM_SPEEDUP: f64 = 10.0;

/// A mission item as both MISSION_ITEM_INT and the legacy MISSION_ITEM carry it.
struct IncomingItem {
    seq: u16,
    current: u8,
    mission_type: MavMissionType,
    /// Frame, latitude and longitude (degrees), altitude: for a guided go-to (current = 2).
    guided: (MavFrame, f64, f64, f64),
    wire: Result<super::mission::WireItem, super::mission::ItemError>,
    legacy: bool,
}

/// A command as both COMMAND_LONG and COMMAND_INT carry it.
#[derive(Clone, Copy, Debug)]
struct Command {
    id: u16,
    p: [f32; 4],
    /// COMMAND_LONG params 5–7 as given; for COMMAND_INT, x and y scaled to degrees (e7).
    x: f64,
    y: f64,
    z: f32,
    /// COMMAND_INT's frame (None for COMMAND_LONG).
    frame: Option<MavFrame>,
    confirmation: u8,
}

pub struct MavlinkVehicle {
    links: BTreeMap<LinkId, Link>,
    recent: VecDeque<Executed>,
    outbox: Vec<Outgoing>,
    reboot_requested: bool,
    /// Mode and armed state in the last heartbeat: a change is announced at once.
    announced: Option<(FlightMode, bool)>,
    /// Rounds loaded, launcher armed and launches so far, as last sent: a change is sent at once.
    launcher_announced: Option<(u32, bool, u32)>,
    /// Stream intervals are stretched by this factor (1 up to 10× real time; see
    /// `set_wall_speedup`).
    stream_scale: u64,
    /// Wall-clock Unix time at simulated time zero, µs (SYSTEM_TIME).
    unix_epoch_us: u64,
    missions: MissionService,
    /// The id of the last STATUSTEXT sent in chunks.
    statustext_id: u16,
    /// RC_CHANNELS_OVERRIDE's channels so far.
    rc_override: super::sticks::RcOverride,
    /// Mission sequence number and state in the last MISSION_CURRENT: a change is sent at once.
    mission_announced: Option<(usize, MissionState)>,
    /// While a command executes, what it sends waits here (link, or None for every link), so
    /// that its COMMAND_ACK goes out first, as ArduPilot and the command protocol have it.
    deferred: Option<Vec<(Option<LinkId>, u8, MavMessage)>>,
}

impl MavlinkVehicle {
    pub fn new(unix_epoch_us: u64) -> Self {
        Self {
            links: BTreeMap::new(),
            recent: VecDeque::new(),
            outbox: Vec::new(),
            reboot_requested: false,
            announced: None,
            launcher_announced: None,
            stream_scale: 1,
            unix_epoch_us,
            missions: MissionService::default(),
            statustext_id: 0,
            rc_override: Default::default(),
            mission_announced: None,
            deferred: None,
        }
    }

    /// The mission persisted in the state directory (TOML, as `take_mission_to_persist` wrote
    /// it): stored and handed to the autopilot. Returns why it was not usable.
    pub fn restore_mission(&mut self, text: &str, v: &mut SimVehicle) -> Result<usize, String> {
        let stored: StoredMission = toml::from_str(text).map_err(|e| e.to_string())?;
        let plan = self
            .missions
            .restore(stored)
            .map_err(|e| e.reason.clone())?;
        let n = plan.len();
        v.autopilot_mut().set_mission(plan);
        Ok(n)
    }

    /// Hands the stored mission to a new vehicle (after a reboot).
    pub fn install_mission(&self, v: &mut SimVehicle) {
        if let Ok(plan) = super::mission::plan_of(&self.missions.stored().items) {
            v.autopilot_mut().set_mission(plan);
        }
    }

    /// The stored mission as TOML, if it changed since the last call.
    pub fn take_mission_to_persist(&mut self) -> Option<String> {
        if !self.missions.take_changed() {
            return None;
        }
        toml::to_string(self.missions.stored()).ok()
    }

    /// A microservice's replies: its messages (the MISSION_ACK among them) first, then the
    /// STATUSTEXTs that explain them, as ArduPilot orders them.
    fn deliver(&mut self, link: LinkId, sysid: u8, replies: Vec<Reply>) {
        let (messages, texts): (Vec<Reply>, Vec<Reply>) = replies
            .into_iter()
            .partition(|r| matches!(r, Reply::Message(_)));
        for r in messages.into_iter().chain(texts) {
            match r {
                Reply::Message(m) => self.send(link, sysid, &m),
                Reply::Text(severity, text) => self.status_text(sysid, severity, &text),
            }
        }
    }

    /// Runs `execute` (a command) and sends its COMMAND_ACK before anything `execute` sent: the
    /// requested message, a STATUSTEXT giving the reason for a refusal.
    fn acknowledged(
        &mut self,
        link: LinkId,
        sender: (u8, u8),
        command: u16,
        sysid: u8,
        execute: impl FnOnce(&mut Self) -> MavResult,
    ) -> MavResult {
        self.deferred = Some(Vec::new());
        let result = execute(self);
        let later = self.deferred.take().unwrap_or_default();
        self.ack(link, sender, command, result, sysid);
        for (to, sysid, msg) in later {
            match to {
                Some(link) => self.send(link, sysid, &msg),
                None => self.broadcast(sysid, &msg),
            }
        }
        result
    }

    /// MISSION_ITEM(_INT): with current = 2 a guided go-to (ArduPilot's convention), otherwise
    /// an item of a mission upload; fence and rally items are refused.
    fn mission_item(
        &mut self,
        link: LinkId,
        frame: &Frame,
        item: IncomingItem,
        v: &mut SimVehicle,
    ) {
        let sysid = v.autopilot().sysid();
        if item.current == 2 {
            let (f, lat, lon, alt) = item.guided;
            let refusal = self.guided_mission_item(f, lat, lon, alt, v).err();
            let code = match refusal {
                None => MavMissionResult::MAV_MISSION_ACCEPTED,
                Some(_) => MavMissionResult::MAV_MISSION_ERROR,
            };
            self.mission_ack(link, frame, code, item.mission_type, sysid);
            if let Some(r) = refusal {
                self.status_text(sysid, Severity::Warning, &r.0);
            }
        } else if item.mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION {
            let sender = (frame.system_id, frame.component_id);
            self.upload_item(link, sender, item.seq, item.wire, item.legacy, v);
        } else {
            let code = MavMissionResult::MAV_MISSION_UNSUPPORTED;
            self.mission_ack(link, frame, code, item.mission_type, sysid);
        }
    }

    /// A mission item of an upload: stored, or refused with its MAV_MISSION_RESULT.
    fn upload_item(
        &mut self,
        link: LinkId,
        sender: (u8, u8),
        seq: u16,
        item: Result<super::mission::WireItem, super::mission::ItemError>,
        legacy: bool,
        v: &mut SimVehicle,
    ) {
        let sysid = v.autopilot().sysid();
        let (replies, plan) = self
            .missions
            .item(link.0, sender, seq, item, legacy, v.time());
        if let Some(plan) = plan {
            v.autopilot_mut().set_mission(plan);
        }
        self.deliver(link, sysid, replies);
    }

    /// Tells the core how fast simulated time runs against the wall clock. Streams keep their
    /// rates in simulated time up to 10× real time; beyond that they are stretched so that no
    /// message goes out more than 10 times as often (in wall time) as its nominal rate: a client
    /// cannot parse 100,000 messages a second, and a GCS does not need them.
    pub fn set_wall_speedup(&mut self, speedup: f64) {
        self.stream_scale = if speedup.is_finite() && speedup > MAX_STREAM_SPEEDUP {
            (speedup / MAX_STREAM_SPEEDUP).round() as u64
        } else {
            1
        };
    }

    /// A new peer (a TCP client, a UDP peer heard from, or a configured --out target).
    pub fn add_link(&mut self, link: LinkId) {
        self.links.entry(link).or_default();
    }

    pub fn remove_link(&mut self, link: LinkId) {
        self.links.remove(&link);
    }

    pub fn links(&self) -> impl Iterator<Item = LinkId> + '_ {
        self.links.keys().copied()
    }

    /// When `link` was last heard from.
    pub fn last_heard(&self, link: LinkId) -> Option<SimTime> {
        self.links.get(&link).and_then(|l| l.last_heard)
    }

    pub fn take_outgoing(&mut self) -> Vec<Outgoing> {
        std::mem::take(&mut self.outbox)
    }

    /// Whether a client asked for a reboot (the caller replaces the vehicle).
    pub fn take_reboot_request(&mut self) -> bool {
        std::mem::take(&mut self.reboot_requested)
    }

    /// Queues a frame for `link`, built with that link's next sequence number.
    fn push(&mut self, link: LinkId, frame: impl FnOnce(u8) -> Vec<u8>) {
        if self.outbox.len() >= MAX_OUTBOX {
            return;
        }
        let Some(l) = self.links.get_mut(&link) else {
            return;
        };
        let seq = l.sequence;
        l.sequence = l.sequence.wrapping_add(1);
        self.outbox.push(Outgoing {
            link,
            bytes: frame(seq),
        });
    }

    fn send(&mut self, link: LinkId, sysid: u8, msg: &MavMessage) {
        if let Some(later) = &mut self.deferred {
            later.push((Some(link), sysid, msg.clone()));
            return;
        }
        self.push(link, |seq| encode(sysid, AUTOPILOT_COMPONENT, seq, msg));
    }

    fn broadcast(&mut self, sysid: u8, msg: &MavMessage) {
        if let Some(later) = &mut self.deferred {
            later.push((None, sysid, msg.clone()));
            return;
        }
        let links: Vec<LinkId> = self.links.keys().copied().collect();
        for link in links {
            self.send(link, sysid, msg);
        }
    }

    fn status_text(&mut self, sysid: u8, severity: Severity, text: &str) {
        let severity = match severity {
            Severity::Critical => MavSeverity::MAV_SEVERITY_CRITICAL,
            Severity::Error => MavSeverity::MAV_SEVERITY_ERROR,
            Severity::Warning => MavSeverity::MAV_SEVERITY_WARNING,
            Severity::Notice => MavSeverity::MAV_SEVERITY_NOTICE,
            Severity::Info => MavSeverity::MAV_SEVERITY_INFO,
        };
        let t: String = text.chars().filter(|c| c.is_ascii()).collect();
        if t.len() <= 50 {
            let msg = MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                severity,
                text: t.as_str().into(),
                id: 0,
                chunk_seq: 0,
            });
            self.broadcast(sysid, &msg);
            return;
        }
        // Longer texts go in 50-character chunks sharing an id (MAVLink 2's STATUSTEXT.id);
        // a GCS that does not reassemble them still shows each part.
        self.statustext_id = self.statustext_id.wrapping_add(1).max(1);
        let id = self.statustext_id;
        for (i, chunk) in t
            .as_bytes()
            .chunks(50)
            .take(MAX_STATUSTEXT_CHUNKS)
            .enumerate()
        {
            let chunk = std::str::from_utf8(chunk).unwrap_or("");
            let msg = MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                severity,
                text: chunk.into(),
                id,
                chunk_seq: i as u8,
            });
            self.broadcast(sysid, &msg);
        }
    }

    /// Telemetry that is due and the autopilot's events, to every link.
    pub fn poll(&mut self, v: &mut SimVehicle) {
        let now = v.time();
        let sysid = v.autopilot().sysid();
        for e in v.autopilot_mut().take_events() {
            self.status_text(sysid, e.severity, &e.text);
        }
        let state = (v.autopilot().mode(), v.autopilot().is_armed());
        if self.announced.is_some_and(|a| a != state) {
            self.broadcast(sysid, &telemetry::heartbeat(v));
        }
        self.announced = Some(state);
        let l = v.autopilot().launcher();
        let launcher = (l.loaded(), l.is_armed(), l.fired());
        if self.launcher_announced.is_some_and(|a| a != launcher) {
            self.broadcast(sysid, &telemetry::launcher_status(v));
            for msg in telemetry::launcher_values(v) {
                self.broadcast(sysid, &msg);
            }
        }
        self.launcher_announced = Some(launcher);
        if let Some((link, replies)) = self.missions.poll(now) {
            self.deliver(LinkId(link), sysid, replies);
        }
        for seq in v.autopilot_mut().take_reached() {
            let msg = MavMessage::MISSION_ITEM_REACHED(MISSION_ITEM_REACHED_DATA { seq });
            self.broadcast(sysid, &msg);
        }
        let mission = (v.autopilot().mission_seq(), v.autopilot().mission_state());
        if self.mission_announced.is_some_and(|a| a != mission) {
            self.broadcast(sysid, &telemetry::mission_current(v));
        }
        self.mission_announced = Some(mission);
        let links: Vec<LinkId> = self.links.keys().copied().collect();
        let scale = self.stream_scale;
        for link in links {
            let due = self
                .links
                .get_mut(&link)
                .map(|l| l.schedule.due(now, scale))
                .unwrap_or_default();
            for id in due {
                if id == super::streams::NAMED_VALUE_INT {
                    for msg in telemetry::launcher_values(v) {
                        self.send(link, sysid, &msg);
                    }
                } else if let Some(msg) = telemetry::build(id, v, self.unix_epoch_us) {
                    self.send(link, sysid, &msg);
                }
            }
        }
    }

    /// One frame from `link`.
    pub fn handle(&mut self, link: LinkId, frame: &Frame, v: &mut SimVehicle) {
        let now = v.time();
        let sysid = v.autopilot().sysid();
        self.add_link(link);
        if let Some(l) = self.links.get_mut(&link) {
            l.last_heard = Some(now);
        }
        if frame.system_id == sysid && frame.component_id == AUTOPILOT_COMPONENT {
            return; // our own traffic looped back
        }
        let sender = (frame.system_id, frame.component_id);
        let for_us = |system: u8, component: u8| {
            (system == 0 || system == sysid) && (component == 0 || component == AUTOPILOT_COMPONENT)
        };
        let Some(msg) = &frame.message else {
            self.handle_undecodable(link, frame, v, &for_us);
            return;
        };
        match msg {
            MavMessage::COMMAND_LONG(c) if for_us(c.target_system, c.target_component) => {
                let cmd = Command {
                    id: c.command as u16,
                    p: [c.param1, c.param2, c.param3, c.param4],
                    x: c.param5 as f64,
                    y: c.param6 as f64,
                    z: c.param7,
                    frame: None,
                    confirmation: c.confirmation,
                };
                self.command(link, sender, cmd, v);
            }
            MavMessage::COMMAND_INT(c) if for_us(c.target_system, c.target_component) => {
                let cmd = Command {
                    id: c.command as u16,
                    p: [c.param1, c.param2, c.param3, c.param4],
                    x: c.x as f64 * 1e-7,
                    y: c.y as f64 * 1e-7,
                    z: c.z,
                    frame: Some(c.frame),
                    confirmation: 0,
                };
                self.command(link, sender, cmd, v);
            }
            MavMessage::SET_MODE(m) if m.target_system == sysid => {
                let command = MavCmd::MAV_CMD_DO_SET_MODE as u16;
                self.acknowledged(link, sender, command, sysid, |core| {
                    core.set_mode_numbers(m.base_mode.bits() as u32, m.custom_mode, v)
                });
            }
            MavMessage::PARAM_REQUEST_LIST(p) if for_us(p.target_system, p.target_component) => {
                for i in 0..PARAMS.len() {
                    self.send_param(link, i, v);
                }
            }
            MavMessage::PARAM_REQUEST_READ(p) if for_us(p.target_system, p.target_component) => {
                let name = char_array_str(p.param_id.as_slice());
                let index = if p.param_index >= 0 {
                    Some(p.param_index as usize).filter(|i| *i < PARAMS.len())
                } else {
                    crate::params::index_of_mav_name(&name)
                };
                match index {
                    Some(i) => self.send_param(link, i, v),
                    None => self.status_text(
                        sysid,
                        Severity::Warning,
                        &format!("Param {name} (#{}) not found", p.param_index),
                    ),
                }
            }
            MavMessage::PARAM_SET(p) if for_us(p.target_system, p.target_component) => {
                self.param_set(p, v)
            }
            MavMessage::SET_POSITION_TARGET_LOCAL_NED(t)
                if for_us(t.target_system, t.target_component) =>
            {
                if let Err(r) = self.local_target(t, v) {
                    self.status_text(sysid, Severity::Warning, &r.0);
                }
            }
            MavMessage::SET_POSITION_TARGET_GLOBAL_INT(t)
                if for_us(t.target_system, t.target_component) =>
            {
                if let Err(r) = self.global_target(t, v) {
                    self.status_text(sysid, Severity::Warning, &r.0);
                }
            }
            MavMessage::REQUEST_DATA_STREAM(r) if for_us(r.target_system, r.target_component) => {
                if let Some(l) = self.links.get_mut(&link) {
                    l.schedule.request_stream(
                        r.req_stream_id as u8,
                        r.req_message_rate,
                        r.start_stop != 0,
                        now,
                    );
                }
            }
            MavMessage::TIMESYNC(t) if t.tc1 == 0 => {
                let reply = MavMessage::TIMESYNC(TIMESYNC_DATA {
                    tc1: (now.as_micros() * 1000) as i64,
                    ts1: t.ts1,
                    target_system: frame.system_id,
                    target_component: frame.component_id,
                });
                self.send(link, sysid, &reply);
            }
            MavMessage::FILE_TRANSFER_PROTOCOL(f)
                if for_us(f.target_system, f.target_component) =>
            {
                // No file system: answer every request with a NAK (file not found) at once, so
                // that clients that try FTP first (MAVProxy's parameter download) fall back
                // without waiting for their timeout.
                let mut payload = [0u8; 251];
                let seq = u16::from_le_bytes([f.payload[0], f.payload[1]]).wrapping_add(1);
                payload[..2].copy_from_slice(&seq.to_le_bytes()); // reply = request + 1
                payload[2] = f.payload[2]; // session
                payload[3] = FTP_NAK;
                payload[4] = 1; // size: one error byte
                payload[5] = f.payload[3]; // the request's opcode
                payload[12] = FTP_ERR_FILE_NOT_FOUND;
                let reply = MavMessage::FILE_TRANSFER_PROTOCOL(FILE_TRANSFER_PROTOCOL_DATA {
                    target_network: 0,
                    target_system: frame.system_id,
                    target_component: frame.component_id,
                    payload,
                });
                self.send(link, sysid, &reply);
            }
            MavMessage::HEARTBEAT(h)
                if frame.system_id == v.config().pilot.gcs_sysid
                    && h.mavtype == MavType::MAV_TYPE_GCS =>
            {
                v.autopilot_mut().gcs_heard(now);
            }
            MavMessage::MANUAL_CONTROL(m) if m.target == sysid => {
                if frame.system_id != v.config().pilot.gcs_sysid {
                    self.status_text(
                        sysid,
                        Severity::Warning,
                        &format!(
                            "Manual control from system {} ignored (SYSID_MYGCS)",
                            frame.system_id
                        ),
                    );
                } else if let Some(sticks) = super::sticks::from_manual_control(m) {
                    v.autopilot_mut().gcs_heard(now);
                    if let Err(r) = v.autopilot_mut().set_sticks(sticks, now) {
                        self.status_text(sysid, Severity::Warning, &r.0);
                    }
                }
            }
            MavMessage::RC_CHANNELS_OVERRIDE(r) if for_us(r.target_system, r.target_component) => {
                if frame.system_id != v.config().pilot.gcs_sysid {
                    self.status_text(
                        sysid,
                        Severity::Warning,
                        &format!(
                            "RC override from system {} ignored (SYSID_MYGCS)",
                            frame.system_id
                        ),
                    );
                } else if let Some(sticks) = self.rc_override.apply(r)
                    && let Err(r) = v.autopilot_mut().set_sticks(sticks, now)
                {
                    self.status_text(sysid, Severity::Warning, &r.0);
                }
            }
            MavMessage::MISSION_REQUEST_LIST(m) if for_us(m.target_system, m.target_component) => {
                let replies = self.missions.request_list(sender, m.mission_type);
                self.deliver(link, sysid, replies);
            }
            MavMessage::MISSION_REQUEST_INT(m) if for_us(m.target_system, m.target_component) => {
                let home = v.autopilot().home_geo();
                let replies =
                    self.missions
                        .request_item(sender, m.seq, m.mission_type, false, home);
                self.deliver(link, sysid, replies);
            }
            MavMessage::MISSION_REQUEST(m) if for_us(m.target_system, m.target_component) => {
                let home = v.autopilot().home_geo();
                let replies = self
                    .missions
                    .request_item(sender, m.seq, m.mission_type, true, home);
                self.deliver(link, sysid, replies);
            }
            MavMessage::MISSION_COUNT(m) if for_us(m.target_system, m.target_component) => {
                let (replies, plan) = self.missions.count(link.0, sender, m, now);
                if let Some(plan) = plan {
                    v.autopilot_mut().set_mission(plan);
                }
                self.deliver(link, sysid, replies);
            }
            MavMessage::MISSION_ITEM_INT(m) if for_us(m.target_system, m.target_component) => {
                let item = IncomingItem {
                    seq: m.seq,
                    current: m.current,
                    mission_type: m.mission_type,
                    guided: (m.frame, m.x as f64 * 1e-7, m.y as f64 * 1e-7, m.z as f64),
                    wire: Ok(wire_of_int(m)),
                    legacy: false,
                };
                self.mission_item(link, frame, item, v);
            }
            MavMessage::MISSION_ITEM(m) if for_us(m.target_system, m.target_component) => {
                let item = IncomingItem {
                    seq: m.seq,
                    current: m.current,
                    mission_type: m.mission_type,
                    guided: (m.frame, m.x as f64, m.y as f64, m.z as f64),
                    wire: wire_of_float(m),
                    legacy: true,
                };
                self.mission_item(link, frame, item, v);
            }
            MavMessage::MISSION_ACK(m) if for_us(m.target_system, m.target_component) => {
                self.missions.client_ack(link.0, sender, m);
            }
            MavMessage::MISSION_CLEAR_ALL(m) if for_us(m.target_system, m.target_component) => {
                let flying = v.autopilot().mode() == FlightMode::Auto && v.autopilot().is_armed();
                if flying && m.mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION {
                    let code = MavMissionResult::MAV_MISSION_DENIED;
                    self.mission_ack(link, frame, code, m.mission_type, sysid);
                    self.status_text(
                        sysid,
                        Severity::Warning,
                        "Mission: cannot clear while flying it",
                    );
                } else {
                    let (replies, cleared) = self.missions.clear(sender, m.mission_type);
                    if cleared {
                        v.autopilot_mut().set_mission(Default::default());
                    }
                    self.deliver(link, sysid, replies);
                }
            }
            MavMessage::MISSION_SET_CURRENT(m) if for_us(m.target_system, m.target_component) => {
                match v.autopilot_mut().set_mission_seq(m.seq as usize) {
                    Ok(()) => {
                        let msg = telemetry::mission_current(v);
                        self.broadcast(sysid, &msg);
                    }
                    Err(r) => self.status_text(sysid, Severity::Warning, &r.0),
                }
            }
            _ => {}
        }
    }

    /// A command frame the dialect could not decode (an id it does not define): its fields are
    /// read by offset from the zero-filled payload and it is handled like any other command, so
    /// it gets its COMMAND_ACK (UNSUPPORTED). Anything else undecodable is ignored.
    fn handle_undecodable(
        &mut self,
        link: LinkId,
        frame: &Frame,
        v: &mut SimVehicle,
        for_us: &dyn Fn(u8, u8) -> bool,
    ) {
        let p = &frame.payload;
        let f32_at = |i: usize| f32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
        let i32_at = |i: usize| i32::from_le_bytes([p[i], p[i + 1], p[i + 2], p[i + 3]]);
        let cmd = match frame.message_id {
            COMMAND_LONG_DATA::ID if p.len() >= COMMAND_LONG_DATA::ENCODED_LEN => Command {
                id: u16::from_le_bytes([p[28], p[29]]),
                p: [f32_at(0), f32_at(4), f32_at(8), f32_at(12)],
                x: f32_at(16) as f64,
                y: f32_at(20) as f64,
                z: f32_at(24),
                frame: None,
                confirmation: p[32],
            },
            COMMAND_INT_DATA::ID if p.len() >= COMMAND_INT_DATA::ENCODED_LEN => Command {
                id: u16::from_le_bytes([p[28], p[29]]),
                p: [f32_at(0), f32_at(4), f32_at(8), f32_at(12)],
                x: i32_at(16) as f64 * 1e-7,
                y: i32_at(20) as f64 * 1e-7,
                z: f32_at(24),
                frame: None,
                confirmation: 0,
            },
            MISSION_ITEM_INT_DATA::ID | MISSION_ITEM_DATA::ID if p.len() >= 35 => {
                // An item whose command or frame the dialect does not know.
                if for_us(p[32], p[33]) {
                    let command = u16::from_le_bytes([p[30], p[31]]);
                    let known = <MavCmd as num_traits::FromPrimitive>::from_u16(command).is_some();
                    let (result, reason) = if known {
                        (
                            MavMissionResult::MAV_MISSION_UNSUPPORTED_FRAME,
                            format!("frame {}", p[34]),
                        )
                    } else {
                        (
                            MavMissionResult::MAV_MISSION_UNSUPPORTED,
                            format!("command {command}"),
                        )
                    };
                    let seq = u16::from_le_bytes([p[28], p[29]]);
                    let error = super::mission::ItemError {
                        result,
                        reason: format!("{reason} not supported"),
                    };
                    let legacy = frame.message_id == MISSION_ITEM_DATA::ID;
                    let sender = (frame.system_id, frame.component_id);
                    self.upload_item(link, sender, seq, Err(error), legacy, v);
                }
                return;
            }
            _ => return,
        };
        if for_us(p[30], p[31]) {
            self.command(link, (frame.system_id, frame.component_id), cmd, v);
        }
    }

    fn mission_ack(
        &mut self,
        link: LinkId,
        frame: &Frame,
        result: MavMissionResult,
        mission_type: MavMissionType,
        sysid: u8,
    ) {
        let ack = MavMessage::MISSION_ACK(MISSION_ACK_DATA {
            target_system: frame.system_id,
            target_component: frame.component_id,
            mavtype: result,
            mission_type,
            opaque_id: 0,
        });
        self.send(link, sysid, &ack);
    }

    fn ack(&mut self, link: LinkId, sender: (u8, u8), command: u16, result: MavResult, sysid: u8) {
        let ack = COMMAND_ACK_DATA {
            command: MavCmd::MAV_CMD_NAV_WAYPOINT,
            result,
            progress: 0,
            result_param2: 0,
            target_system: sender.0,
            target_component: sender.1,
        };
        self.push(link, |seq| {
            encode_command_ack(sysid, AUTOPILOT_COMPONENT, seq, command, &ack)
        });
    }

    fn command(&mut self, link: LinkId, sender: (u8, u8), cmd: Command, v: &mut SimVehicle) {
        let now = v.time();
        let sysid = v.autopilot().sysid();
        if cmd.confirmation > 0
            && let Some(done) = self
                .recent
                .iter()
                .rev()
                .find(|e| e.sender == sender && e.command == cmd.id)
            && now.micros_since(done.at) < RETRANSMIT_WINDOW_US
        {
            let result = done.result;
            self.ack(link, sender, cmd.id, result, sysid);
            return;
        }
        let result = self.acknowledged(link, sender, cmd.id, sysid, |core| {
            match core.execute(link, &cmd, v) {
                Ok(r) => r,
                Err(refusal) => {
                    core.status_text(sysid, Severity::Warning, &refusal.0);
                    MavResult::MAV_RESULT_DENIED
                }
            }
        });
        if self.recent.len() >= RECENT_COMMANDS {
            self.recent.pop_front();
        }
        self.recent.push_back(Executed {
            sender,
            command: cmd.id,
            result,
            at: now,
        });
    }

    fn execute(
        &mut self,
        link: LinkId,
        c: &Command,
        v: &mut SimVehicle,
    ) -> Result<MavResult, Refusal> {
        const ACCEPTED: MavResult = MavResult::MAV_RESULT_ACCEPTED;
        let landed = v.is_landed();
        let estimate = v.estimate();
        let now = v.time();
        let sysid = v.autopilot().sysid();
        let p = c.p;
        let finite = |x: f32, what: &str| {
            if x.is_finite() {
                Ok(x as f64)
            } else {
                Err(Refusal(format!("{what} is not a number")))
            }
        };
        match c.id {
            400 => {
                // COMPONENT_ARM_DISARM
                let ap = v.autopilot_mut();
                if p[0] == 1.0 {
                    ap.arm(p[1] == 2989.0, landed)?;
                } else if p[0] == 0.0 {
                    ap.disarm(p[1] == 21196.0, landed)?;
                } else {
                    return Err(Refusal(format!("Arm: param1 {} must be 0 or 1", p[0])));
                }
                Ok(ACCEPTED)
            }
            176 => {
                let (base, custom) = (finite(p[0], "Base mode")?, finite(p[1], "Custom mode")?);
                Ok(self.set_mode_numbers(base as u32, custom as u32, v))
            }
            22 => {
                // NAV_TAKEOFF: param7 altitude above home
                let alt = finite(c.z, "Takeoff altitude")?;
                v.autopilot_mut().takeoff(alt, &estimate, landed)?;
                Ok(ACCEPTED)
            }
            21 => {
                v.autopilot_mut()
                    .set_mode(FlightMode::Land, &estimate, landed)?;
                Ok(ACCEPTED)
            }
            20 => {
                v.autopilot_mut()
                    .set_mode(FlightMode::Rtl, &estimate, landed)?;
                Ok(ACCEPTED)
            }
            192 => {
                // DO_REPOSITION: p1 speed, p2 flags (1 = switch to GUIDED), p4 yaw deg, lat/lon/alt
                if v.autopilot().mode() != FlightMode::Guided {
                    if p[1] as u32 & 1 == 0 {
                        return Err(Refusal(
                            "Reposition: not in GUIDED (set the CHANGE_MODE flag)".into(),
                        ));
                    }
                    v.autopilot_mut()
                        .set_mode(FlightMode::Guided, &estimate, landed)?;
                }
                let frame = c.frame.unwrap_or(MavFrame::MAV_FRAME_GLOBAL);
                let target = self.global_to_ned(frame, c.x, c.y, c.z as f64, v)?;
                let heading = p[3].is_finite().then(|| (p[3] as f64).to_radians());
                if p[0] > 0.0 && p[0].is_finite() {
                    v.set_speed_xy((p[0] as f64).min(MAX_COMMANDED_SPEED));
                }
                v.autopilot_mut().goto(target, heading, landed)?;
                Ok(ACCEPTED)
            }
            178 => {
                // DO_CHANGE_SPEED: p1 type (0/1 horizontal), p2 speed m/s
                if p[0] as i32 > 1 {
                    return Err(Refusal(format!(
                        "Change speed: speed type {} not supported (0, 1)",
                        p[0]
                    )));
                }
                let speed = finite(p[1], "Speed")?;
                if speed > 0.0 {
                    v.set_speed_xy(speed.min(MAX_COMMANDED_SPEED));
                }
                Ok(ACCEPTED)
            }
            115 => {
                // CONDITION_YAW: p1 angle deg, p3 direction, p4 1 = relative
                let angle = finite(p[0], "Yaw angle")?.to_radians();
                let heading = if p[3] != 0.0 {
                    let dir = if p[2] < 0.0 { -1.0 } else { 1.0 };
                    estimate.heading() + dir * angle
                } else {
                    angle
                };
                v.autopilot_mut().set_heading(heading)?;
                Ok(ACCEPTED)
            }
            179 => {
                // DO_SET_HOME: p1 1 = here, else lat/lon/alt
                let home = if p[0] == 1.0 {
                    v.autopilot().frame().to_geo(&estimate.position)
                } else {
                    GeoPoint {
                        lat_deg: c.x,
                        lon_deg: c.y,
                        alt_m: c.z as f64,
                    }
                };
                v.autopilot_mut().set_home(home)?;
                Ok(ACCEPTED)
            }
            512 => {
                // REQUEST_MESSAGE
                let id = finite(p[0], "Message id")? as u32;
                match telemetry::build(id, v, self.unix_epoch_us) {
                    Some(msg) => {
                        self.send(link, sysid, &msg);
                        Ok(ACCEPTED)
                    }
                    None => Err(Refusal(format!("Request message: id {id} not available"))),
                }
            }
            520 => {
                let msg = telemetry::autopilot_version(v);
                self.send(link, sysid, &msg);
                Ok(ACCEPTED)
            }
            519 => {
                self.send(link, sysid, &telemetry::protocol_version());
                Ok(ACCEPTED)
            }
            511 => {
                // SET_MESSAGE_INTERVAL: p1 id, p2 µs (−1 stop, 0 default)
                let id = finite(p[0], "Message id")? as u32;
                let us = finite(p[1], "Interval")?;
                if telemetry::build(id, v, self.unix_epoch_us).is_none() {
                    return Err(Refusal(format!("Message interval: id {id} not available")));
                }
                let interval = if us < 0.0 {
                    None
                } else if us == 0.0 {
                    default_interval(id).or(Some(1_000_000))
                } else {
                    Some(us as u64)
                };
                if let Some(l) = self.links.get_mut(&link) {
                    l.schedule.set_interval(id, interval, now);
                }
                Ok(ACCEPTED)
            }
            510 => {
                let id = finite(p[0], "Message id")? as u32;
                let interval_us = if telemetry::build(id, v, self.unix_epoch_us).is_none() {
                    -1
                } else {
                    self.links
                        .get(&link)
                        .and_then(|l| l.schedule.interval(id))
                        .map_or(0, |us| us as i32)
                };
                let msg = MavMessage::MESSAGE_INTERVAL(MESSAGE_INTERVAL_DATA {
                    interval_us,
                    message_id: id as u16,
                });
                self.send(link, sysid, &msg);
                Ok(ACCEPTED)
            }
            246 => {
                // PREFLIGHT_REBOOT_SHUTDOWN: p1 1 = reboot the autopilot
                match p[0] as i32 {
                    0 => Ok(ACCEPTED),
                    1 => {
                        if v.autopilot().is_armed() {
                            return Err(Refusal("Reboot: disarm first".into()));
                        }
                        self.reboot_requested = true;
                        Ok(ACCEPTED)
                    }
                    _ => Ok(MavResult::MAV_RESULT_UNSUPPORTED),
                }
            }
            300 => {
                // MISSION_START: p1 first item, p2 last (0, 0: the whole mission)
                if p[0] != 0.0 || p[1] != 0.0 {
                    if !(p[0] >= 1.0 && p[0].fract() == 0.0) {
                        return Err(Refusal(format!("Mission start: first item {}", p[0])));
                    }
                    v.autopilot_mut().set_mission_seq(p[0] as usize)?;
                }
                v.autopilot_mut()
                    .set_mode(FlightMode::Auto, &estimate, landed)?;
                Ok(ACCEPTED)
            }
            193 => {
                // DO_PAUSE_CONTINUE: p1 0 pause, 1 continue
                let pause = match p[0] {
                    0.0 => true,
                    1.0 => false,
                    x => return Err(Refusal(format!("Pause/continue: param1 {x} (0 or 1)"))),
                };
                v.autopilot_mut().pause_mission(pause)?;
                Ok(ACCEPTED)
            }
            183 => {
                // DO_SET_SERVO: p1 output, p2 PWM µs (the launcher's trigger output fires)
                let channel = finite(p[0], "Servo output")?;
                let pwm = finite(p[1], "PWM")?;
                if !(0.0..=u16::MAX as f64).contains(&pwm) || channel.fract() != 0.0 {
                    return Err(Refusal(format!(
                        "Set servo: output {channel} PWM {pwm} invalid"
                    )));
                }
                v.set_servo(channel as u16, pwm as u16)?;
                Ok(ACCEPTED)
            }
            209 => {
                // DO_MOTOR_TEST: p1 motor (ArduCopter test sequence, 1-based), p2 throttle type
                // (0 percent, 1 PWM), p3 throttle, p4 seconds, p5 motor count
                let throttle = match p[1] as i32 {
                    0 => TestThrottle::Percent(finite(p[2], "Throttle")?),
                    1 => TestThrottle::Pwm(finite(p[2], "Throttle")?),
                    t => {
                        return Err(Refusal(format!(
                            "Motor Test: throttle type {t} not supported (0 percent, 1 PWM)"
                        )));
                    }
                };
                let seconds = finite(p[3], "Timeout")?;
                v.motor_test(p[0] as f64, throttle, seconds, c.x)?;
                Ok(ACCEPTED)
            }
            MAV_CMD_DO_ARM_LAUNCHER => {
                let on = if p[0] == 1.0 {
                    true
                } else if p[0] == 0.0 {
                    false
                } else {
                    return Err(Refusal(format!(
                        "Launcher: param1 {} must be 1 (arm) or 0 (safe)",
                        p[0]
                    )));
                };
                v.autopilot_mut().arm_launcher(on, landed)?;
                Ok(ACCEPTED)
            }
            MAV_CMD_DO_FIRE_ROCKET => {
                if p[0] != 0.0 {
                    return Err(Refusal(format!(
                        "Fire: tube {} (only 0, the next loaded, is supported)",
                        p[0]
                    )));
                }
                v.fire_rocket()?;
                Ok(ACCEPTED)
            }
            _ => Ok(MavResult::MAV_RESULT_UNSUPPORTED),
        }
    }

    fn set_mode_numbers(
        &mut self,
        base_mode: u32,
        custom_mode: u32,
        v: &mut SimVehicle,
    ) -> MavResult {
        let sysid = v.autopilot().sysid();
        if base_mode & MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits() as u32 == 0 {
            self.status_text(
                sysid,
                Severity::Warning,
                "Mode change: only custom modes are supported",
            );
            return MavResult::MAV_RESULT_DENIED;
        }
        let Some(mode) = mode_from_arducopter_number(custom_mode) else {
            self.status_text(
                sysid,
                Severity::Warning,
                &format!("Mode change: unknown mode {custom_mode}"),
            );
            return MavResult::MAV_RESULT_DENIED;
        };
        let (estimate, landed) = (v.estimate(), v.is_landed());
        match v.autopilot_mut().set_mode(mode, &estimate, landed) {
            Ok(()) => MavResult::MAV_RESULT_ACCEPTED,
            Err(r) => {
                self.status_text(sysid, Severity::Warning, &r.0);
                MavResult::MAV_RESULT_DENIED
            }
        }
    }

    fn send_param(&mut self, link: LinkId, index: usize, v: &SimVehicle) {
        let msg = param_value(index, v);
        let sysid = v.autopilot().sysid();
        self.send(link, sysid, &msg);
    }

    fn param_set(&mut self, p: &PARAM_SET_DATA, v: &mut SimVehicle) {
        let sysid = v.autopilot().sysid();
        let name = char_array_str(p.param_id.as_slice());
        let Some(index) = crate::params::index_of_mav_name(&name) else {
            self.status_text(
                sysid,
                Severity::Warning,
                &format!("Param set: {name} not found"),
            );
            return;
        };
        let def = &PARAMS[index];
        let value = p.param_value as f64 / def.mav_scale;
        // A float32 round trip must not count as a change: keep the stored value if it matches.
        let current = v.params().value(index);
        let unchanged = (current * def.mav_scale) as f32 == p.param_value;
        // Set even when unchanged: setting LNCH_ROUNDS to what it was still reloads.
        let result = v.set_param(index, if unchanged { current } else { value });
        if let Err(reason) = result {
            self.status_text(
                sysid,
                Severity::Warning,
                &format!("{name} {}: {reason}", p.param_value),
            );
        }
        let msg = param_value(index, v);
        self.broadcast(sysid, &msg);
    }

    /// NED target for a global position in `frame` (lat/lon in degrees, altitude in m).
    fn global_to_ned(
        &self,
        frame: MavFrame,
        lat: f64,
        lon: f64,
        alt: f64,
        v: &SimVehicle,
    ) -> Result<Vector3<f64>, Refusal> {
        let ap = v.autopilot();
        let home_alt = ap.home_geo().alt_m;
        let amsl = match frame {
            MavFrame::MAV_FRAME_GLOBAL | MavFrame::MAV_FRAME_GLOBAL_INT => alt,
            MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT
            | MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT => home_alt + alt,
            other => {
                return Err(Refusal(format!(
                    "Global target: frame {other:?} not supported"
                )));
            }
        };
        let g = GeoPoint {
            lat_deg: lat,
            lon_deg: lon,
            alt_m: amsl,
        };
        if !g.is_valid() {
            return Err(Refusal("Global target: invalid location".into()));
        }
        // lat = lon = 0 means "keep the current horizontal position" (ArduPilot's convention).
        let mut ned = ap.frame().to_ned(&g);
        if lat == 0.0 && lon == 0.0 {
            let here = v.estimate().position;
            ned.x = here.x;
            ned.y = here.y;
        }
        Ok(ned)
    }

    fn guided_mission_item(
        &self,
        frame: MavFrame,
        lat: f64,
        lon: f64,
        alt: f64,
        v: &mut SimVehicle,
    ) -> Result<(), Refusal> {
        if v.autopilot().mode() != FlightMode::Guided {
            return Err(Refusal("Guided go-to: not in GUIDED".into()));
        }
        let target = self.global_to_ned(frame, lat, lon, alt, v)?;
        let landed = v.is_landed();
        v.autopilot_mut().goto(target, None, landed)
    }

    fn local_target(
        &self,
        t: &SET_POSITION_TARGET_LOCAL_NED_DATA,
        v: &mut SimVehicle,
    ) -> Result<(), Refusal> {
        let estimate = v.estimate();
        let heading_now = estimate.heading();
        let pos = Vector3::new(t.x as f64, t.y as f64, t.z as f64);
        let vel = Vector3::new(t.vx as f64, t.vy as f64, t.vz as f64);
        let (pos, vel) = match t.coordinate_frame {
            MavFrame::MAV_FRAME_LOCAL_NED => (pos, vel),
            MavFrame::MAV_FRAME_LOCAL_OFFSET_NED => (estimate.position + pos, vel),
            MavFrame::MAV_FRAME_BODY_NED | MavFrame::MAV_FRAME_BODY_OFFSET_NED => {
                let r = Rotation3::from_axis_angle(&Vector3::z_axis(), heading_now);
                (estimate.position + r * pos, r * vel)
            }
            other => {
                return Err(Refusal(format!(
                    "Position target: frame {other:?} not supported"
                )));
            }
        };
        self.apply_target(t.type_mask.bits(), pos, vel, t.yaw, t.yaw_rate, v)
    }

    fn global_target(
        &self,
        t: &SET_POSITION_TARGET_GLOBAL_INT_DATA,
        v: &mut SimVehicle,
    ) -> Result<(), Refusal> {
        let mask = t.type_mask.bits();
        let pos = if mask & 0x7 == 0 {
            self.global_to_ned(
                t.coordinate_frame,
                t.lat_int as f64 * 1e-7,
                t.lon_int as f64 * 1e-7,
                t.alt as f64,
                v,
            )?
        } else {
            Vector3::zeros()
        };
        let vel = Vector3::new(t.vx as f64, t.vy as f64, t.vz as f64);
        self.apply_target(mask, pos, vel, t.yaw, t.yaw_rate, v)
    }

    /// Applies a position/velocity target with ArduCopter's type-mask rules.
    fn apply_target(
        &self,
        mask: u16,
        pos: Vector3<f64>,
        vel: Vector3<f64>,
        yaw: f32,
        yaw_rate: f32,
        v: &mut SimVehicle,
    ) -> Result<(), Refusal> {
        let use_pos = match mask & 0x7 {
            0 => true,
            0x7 => false,
            _ => {
                return Err(Refusal(format!(
                    "Position target: type mask {mask:#06x} ignores only part of the position"
                )));
            }
        };
        let use_vel = match mask & 0x38 {
            0 => true,
            0x38 => false,
            _ => {
                return Err(Refusal(format!(
                    "Position target: type mask {mask:#06x} ignores only part of the velocity"
                )));
            }
        };
        if !use_pos && !use_vel {
            return Err(Refusal(format!(
                "Position target: type mask {mask:#06x} sets neither position nor velocity"
            )));
        }
        let heading = (mask & 0x400 == 0).then_some(yaw as f64);
        let rate = (mask & 0x800 == 0).then_some(yaw_rate as f64);
        for x in [heading, rate].into_iter().flatten() {
            if !x.is_finite() {
                return Err(Refusal("Position target: yaw is not a number".into()));
            }
        }
        let (now, landed) = (v.time(), v.is_landed());
        let ap = v.autopilot_mut();
        match (use_pos, use_vel) {
            (true, false) => ap.goto(pos, heading, landed),
            (false, true) => {
                let yaw = heading
                    .map(YawTarget::Heading)
                    .or(rate.map(YawTarget::Rate));
                ap.fly_velocity(vel, yaw, now, landed)
            }
            _ => ap.fly_position_velocity(pos, vel, heading, landed),
        }
    }
}

fn param_value(index: usize, v: &SimVehicle) -> MavMessage {
    let def = &PARAMS[index];
    MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
        param_value: (v.params().value(index) * def.mav_scale) as f32,
        param_count: PARAMS.len() as u16,
        param_index: index as u16,
        param_id: def.mav_name.into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    })
}

fn char_array_str(bytes: &[u8]) -> String {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}
