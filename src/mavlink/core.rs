//! The MAVLink vehicle core: per-link state, outgoing frames and telemetry scheduling, and the
//! dispatcher that hands each incoming message to its microservice (`command`, `params`,
//! `guided` below; `super::mission`, `super::sticks`). Time comes in as an argument; bytes go
//! out through `take_outgoing`. Every command addressed to us gets exactly one COMMAND_ACK.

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

mod command;
mod guided;
mod params;
mod signing_service;

pub use signing_service::LinkInfo;

use crate::control::YawTarget;
use crate::params::PARAMS;
use crate::sim::{SimTime, SimVehicle};
use crate::vehicle::{FlightMode, GeoPoint, MissionState, Refusal, Severity, TestThrottle};
use command::{Command, Executed};
use params::char_array_str;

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
    info: LinkInfo,
}

/// At most this many outgoing frames queued between polls (beyond it, telemetry is dropped).
const MAX_OUTBOX: usize = 4096;
/// The launcher's commands (mavlink/firedrone.xml; no shipped dialect uses these ids).
pub const MAV_CMD_DO_FIRE_ROCKET: u16 = MavCmd::MAV_CMD_DO_FIRE_ROCKET as u16;
pub const MAV_CMD_DO_ARM_LAUNCHER: u16 = MavCmd::MAV_CMD_DO_ARM_LAUNCHER as u16;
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

pub struct MavlinkVehicle {
    links: BTreeMap<LinkId, Link>,
    recent: VecDeque<Executed>,
    outbox: Vec<Outgoing>,
    reboot_requested: bool,
    shutdown_requested: bool,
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
    signing: crate::mavlink::signing::Signing,
    /// What the last signing report said, and when (wall clock, µs).
    drops_reported: crate::mavlink::signing::DropCounts,
    drops_reported_at: u64,
}

impl MavlinkVehicle {
    pub fn new(unix_epoch_us: u64) -> Self {
        Self {
            links: BTreeMap::new(),
            recent: VecDeque::new(),
            outbox: Vec::new(),
            reboot_requested: false,
            shutdown_requested: false,
            announced: None,
            launcher_announced: None,
            stream_scale: 1,
            unix_epoch_us,
            missions: MissionService::default(),
            statustext_id: 0,
            rc_override: Default::default(),
            mission_announced: None,
            deferred: None,
            signing: Default::default(),
            drops_reported: Default::default(),
            drops_reported_at: 0,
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

    /// Whether PREFLIGHT_REBOOT_SHUTDOWN asked for a shutdown since the last call.
    pub fn take_shutdown_request(&mut self) -> bool {
        std::mem::take(&mut self.shutdown_requested)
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
        let mut bytes = frame(seq);
        self.sign_outgoing(link, &mut bytes);
        self.outbox.push(Outgoing { link, bytes });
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
            Severity::Emergency => MavSeverity::MAV_SEVERITY_EMERGENCY,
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
        for index in v.take_param_announcements() {
            let msg = params::param_value(index, v);
            self.broadcast(sysid, &msg);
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
        if !self.signing_allows(link, frame) {
            return; // unsigned, badly signed or replayed while keyed: dropped and counted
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
                self.command(link, sender, Command::from_long(c), v);
            }
            MavMessage::COMMAND_INT(c) if for_us(c.target_system, c.target_component) => {
                self.command(link, sender, Command::from_int(c), v);
            }
            MavMessage::SET_MODE(m) if m.target_system == sysid || m.target_system == 0 => {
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
            MavMessage::SETUP_SIGNING(s) if for_us(s.target_system, s.target_component) => {
                self.setup_signing(link, frame, s, v);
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
                    if let Err(r) = v.set_sticks(sticks, now) {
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
                    && let Err(r) = v.set_sticks(sticks, now)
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
        if let Some(cmd) = Command::from_raw(frame.message_id, p) {
            if for_us(p[30], p[31]) {
                self.command(link, (frame.system_id, frame.component_id), cmd, v);
            }
            return;
        }
        let item = matches!(
            frame.message_id,
            MISSION_ITEM_INT_DATA::ID | MISSION_ITEM_DATA::ID
        );
        // A mission item whose command or frame the dialect does not know.
        if item && p.len() >= 35 && for_us(p[32], p[33]) {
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
}
