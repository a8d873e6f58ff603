//! The mission microservice on the wire: MISSION_* messages to the protocol (`protocol`), the
//! plans it completes handed to the autopilot, its replies in ArduPilot's order (the messages,
//! the MISSION_ACK among them, before the STATUSTEXTs that explain them), a MISSION_ITEM with
//! current = 2 as a guided go-to, the refusal to clear a mission while it is flown, and the
//! mission's progress (MISSION_ITEM_REACHED, MISSION_CURRENT on a change). Items translate in
//! `items`.

// MISSION_ITEM / MISSION_REQUEST are deprecated in the XML, but the legacy protocol is still
// accepted.
#![allow(deprecated)]

use crate::mavlink::dialect::*;
use crate::mavlink::outbox::{LinkId, Outbox, Peer};
use crate::mavlink::services::guided;
use crate::mavlink::telemetry;
use crate::sim::SimVehicle;
use crate::vehicle::mission::Plan;
use crate::vehicle::{FlightMode, MissionState, Severity};

mod items;
mod protocol;

use items::{ItemError, StoredMission, wire_of_float, wire_of_int};
pub use items::{UnknownItem, WireItem, plan_of};
use protocol::{MissionProtocol, Reply, mission_ack};

#[derive(Clone, Debug, Default)]
pub struct MissionService {
    protocol: MissionProtocol,
    /// Mission sequence number and state in the last MISSION_CURRENT: a change is sent at once.
    announced: Option<(usize, MissionState)>,
}

/// A mission item as both MISSION_ITEM_INT and the legacy MISSION_ITEM carry it.
struct IncomingItem {
    seq: u16,
    current: u8,
    mission_type: MavMissionType,
    /// Frame, latitude and longitude (degrees), altitude: for a guided go-to (current = 2).
    guided: (MavFrame, f64, f64, f64),
    wire: Result<WireItem, ItemError>,
    legacy: bool,
}

impl MissionService {
    /// The mission persisted in the state directory (TOML, as `take_to_persist` wrote it):
    /// stored and handed to the autopilot. Returns its size, or why it was not usable.
    pub fn restore(&mut self, text: &str, v: &mut SimVehicle) -> Result<usize, String> {
        let stored: StoredMission = toml::from_str(text).map_err(|e| e.to_string())?;
        let plan = self
            .protocol
            .restore(stored)
            .map_err(|e| e.reason.clone())?;
        let n = plan.len();
        v.autopilot_mut().set_mission(plan);
        Ok(n)
    }

    /// Hands the stored mission to a new vehicle (after a reboot).
    pub fn install(&self, v: &mut SimVehicle) {
        if let Ok(plan) = plan_of(&self.protocol.stored().items) {
            v.autopilot_mut().set_mission(plan);
        }
    }

    /// The stored mission's items (home first).
    pub fn items(&self) -> &[WireItem] {
        &self.protocol.stored().items
    }

    /// The stored mission as TOML, if it changed since the last call.
    pub fn take_to_persist(&mut self) -> Option<String> {
        if !self.protocol.take_changed() {
            return None;
        }
        toml::to_string(self.protocol.stored()).ok()
    }

    pub fn count(
        &mut self,
        peer: Peer,
        m: &MISSION_COUNT_DATA,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        let (replies, plan) = self.protocol.count(peer.link, peer.ids(), m, v.time());
        fly(plan, v);
        deliver(peer.link, replies, out);
    }

    pub fn item_int(
        &mut self,
        peer: Peer,
        m: &MISSION_ITEM_INT_DATA,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        let item = IncomingItem {
            seq: m.seq,
            current: m.current,
            mission_type: m.mission_type,
            guided: (m.frame, m.x as f64 * 1e-7, m.y as f64 * 1e-7, m.z as f64),
            wire: Ok(wire_of_int(m)),
            legacy: false,
        };
        self.incoming(peer, item, v, out);
    }

    /// The legacy MISSION_ITEM (float degrees).
    pub fn item(
        &mut self,
        peer: Peer,
        m: &MISSION_ITEM_DATA,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        let item = IncomingItem {
            seq: m.seq,
            current: m.current,
            mission_type: m.mission_type,
            guided: (m.frame, m.x as f64, m.y as f64, m.z as f64),
            wire: wire_of_float(m),
            legacy: true,
        };
        self.incoming(peer, item, v, out);
    }

    /// An item whose command or frame the dialect does not know: refused as an upload's item.
    pub fn unknown_item(
        &mut self,
        peer: Peer,
        item: UnknownItem,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        self.upload_item(peer, item.seq, Err(item.error), item.legacy, v, out);
    }

    pub fn request_list(&self, peer: Peer, m: &MISSION_REQUEST_LIST_DATA, out: &mut Outbox) {
        let replies = self.protocol.request_list(peer.ids(), m.mission_type);
        deliver(peer.link, replies, out);
    }

    pub fn request_int(
        &self,
        peer: Peer,
        m: &MISSION_REQUEST_INT_DATA,
        v: &SimVehicle,
        out: &mut Outbox,
    ) {
        self.request_item(peer, m.seq, m.mission_type, false, v, out);
    }

    /// The legacy MISSION_REQUEST: the item as a MISSION_ITEM.
    pub fn request(&self, peer: Peer, m: &MISSION_REQUEST_DATA, v: &SimVehicle, out: &mut Outbox) {
        self.request_item(peer, m.seq, m.mission_type, true, v, out);
    }

    /// A MISSION_ACK from a GCS (one that is not ACCEPTED cancels its upload).
    pub fn client_ack(&mut self, peer: Peer, m: &MISSION_ACK_DATA) {
        self.protocol.client_ack(peer.link, peer.ids(), m);
    }

    /// MISSION_CLEAR_ALL, refused while the mission is being flown.
    pub fn clear_all(
        &mut self,
        peer: Peer,
        m: &MISSION_CLEAR_ALL_DATA,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        let flying = v.autopilot().mode() == FlightMode::Auto && v.autopilot().is_armed();
        if flying && m.mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION {
            let code = MavMissionResult::MAV_MISSION_DENIED;
            out.send(peer.link, mission_ack(peer.ids(), code, m.mission_type));
            out.text(Severity::Warning, "Mission: cannot clear while flying it");
            return;
        }
        let (replies, cleared) = self.protocol.clear(peer.ids(), m.mission_type);
        if cleared {
            v.autopilot_mut().set_mission(Default::default());
        }
        deliver(peer.link, replies, out);
    }

    pub fn set_current(
        &mut self,
        m: &MISSION_SET_CURRENT_DATA,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        match v.autopilot_mut().set_mission_seq(m.seq as usize) {
            Ok(()) => out.broadcast(telemetry::mission_current(v)),
            Err(r) => out.text(Severity::Warning, r.0),
        }
    }

    /// An upload's retries and timeout; items reached; MISSION_CURRENT when the current item or
    /// the mission's state changed.
    pub fn poll(&mut self, v: &mut SimVehicle, out: &mut Outbox) {
        if let Some((link, replies)) = self.protocol.poll(v.time()) {
            deliver(link, replies, out);
        }
        for seq in v.autopilot_mut().take_reached() {
            out.broadcast(MavMessage::MISSION_ITEM_REACHED(
                MISSION_ITEM_REACHED_DATA { seq },
            ));
        }
        let mission = (v.autopilot().mission_seq(), v.autopilot().mission_state());
        if self.announced.is_some_and(|a| a != mission) {
            out.broadcast(telemetry::mission_current(v));
        }
        self.announced = Some(mission);
    }

    /// MISSION_ITEM(_INT): with current = 2 a guided go-to (ArduPilot's convention), otherwise
    /// an item of a mission upload; fence and rally items are refused.
    fn incoming(&mut self, peer: Peer, item: IncomingItem, v: &mut SimVehicle, out: &mut Outbox) {
        if item.current == 2 {
            let (frame, lat, lon, alt) = item.guided;
            let refusal = guided::go_to(frame, lat, lon, alt, v).err();
            let code = match refusal {
                None => MavMissionResult::MAV_MISSION_ACCEPTED,
                Some(_) => MavMissionResult::MAV_MISSION_ERROR,
            };
            out.send(peer.link, mission_ack(peer.ids(), code, item.mission_type));
            if let Some(r) = refusal {
                out.text(Severity::Warning, r.0);
            }
        } else if item.mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION {
            self.upload_item(peer, item.seq, item.wire, item.legacy, v, out);
        } else {
            let code = MavMissionResult::MAV_MISSION_UNSUPPORTED;
            out.send(peer.link, mission_ack(peer.ids(), code, item.mission_type));
        }
    }

    /// A mission item of an upload: stored, or refused with its MAV_MISSION_RESULT.
    fn upload_item(
        &mut self,
        peer: Peer,
        seq: u16,
        item: Result<WireItem, ItemError>,
        legacy: bool,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        let (replies, plan) =
            self.protocol
                .item(peer.link, peer.ids(), seq, item, legacy, v.time());
        fly(plan, v);
        deliver(peer.link, replies, out);
    }

    fn request_item(
        &self,
        peer: Peer,
        seq: u16,
        mission_type: MavMissionType,
        legacy: bool,
        v: &SimVehicle,
        out: &mut Outbox,
    ) {
        let home = v.autopilot().home_geo();
        let replies = self
            .protocol
            .request_item(peer.ids(), seq, mission_type, legacy, home);
        deliver(peer.link, replies, out);
    }
}

/// A plan the protocol completed, handed to the autopilot.
fn fly(plan: Option<Plan>, v: &mut SimVehicle) {
    if let Some(plan) = plan {
        v.autopilot_mut().set_mission(plan);
    }
}

/// The protocol's replies: its messages (the MISSION_ACK among them) to `link` first, then the
/// STATUSTEXTs that explain them, as ArduPilot orders them.
fn deliver(link: LinkId, replies: Vec<Reply>, out: &mut Outbox) {
    let (messages, texts): (Vec<Reply>, Vec<Reply>) = replies
        .into_iter()
        .partition(|r| matches!(r, Reply::Message(_)));
    for r in messages.into_iter().chain(texts) {
        match r {
            Reply::Message(m) => out.send(link, *m),
            Reply::Text(severity, text) => out.text(severity, text),
        }
    }
}
