//! One frame from a link: our own traffic looped back is dropped, then the signing check (the
//! first thing, so that nothing unsigned reaches a service while keyed), then the frame goes to
//! the service it is for. Routing only: what a message does is its service's.

// SET_MODE, MISSION_ITEM and MISSION_REQUEST are deprecated in the XML but still what
// QGroundControl, MAVProxy and pymavlink send.
#![allow(deprecated)]

use super::MavlinkVehicle;
use crate::mavlink::codec::Frame;
use crate::mavlink::dialect::MavMessage;
use crate::mavlink::identity::AUTOPILOT_COMPONENT;
use crate::mavlink::outbox::{LinkId, Outbox, Peer};
use crate::mavlink::services::camera::CAMERA_COMPONENT;
use crate::mavlink::services::command::Command;
use crate::mavlink::services::mission::UnknownItem;
use crate::mavlink::services::{ftp, guided, params, timesync};
use crate::sim::SimVehicle;

impl MavlinkVehicle {
    /// One frame from `link`.
    pub fn handle(&mut self, link: LinkId, frame: &Frame, v: &mut SimVehicle) {
        let sysid = v.autopilot().sysid();
        let state = self.links.entry(link).or_default();
        state.last_heard = Some(v.time());
        let info = state.info;
        let own_camera = self.camera.is_some() && frame.component_id == CAMERA_COMPONENT;
        if frame.system_id == sysid && (frame.component_id == AUTOPILOT_COMPONENT || own_camera) {
            return; // our own traffic looped back
        }
        if !self.signing.allows(frame, info) {
            return; // unsigned, badly signed or replayed while keyed: dropped and counted
        }
        let peer = Peer {
            link,
            system: frame.system_id,
            component: frame.component_id,
        };
        let mut out = Outbox::new(sysid, AUTOPILOT_COMPONENT);
        match &frame.message {
            Some(msg) => self.route(peer, frame, msg, v, &mut out),
            None => self.route_undecodable(peer, frame, v, &mut out),
        }
        self.send(out);
    }

    /// A decoded message to its service.
    fn route(
        &mut self,
        peer: Peer,
        frame: &Frame,
        msg: &MavMessage,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        use MavMessage as M;
        let sysid = out.sysid();
        let link = peer.link;
        let now = v.time();
        let ours = |system: u8| system == 0 || system == sysid;
        let to_autopilot =
            |system, component| addressed(sysid, AUTOPILOT_COMPONENT, system, component);
        let to_camera = |system, component| ours(system) && component == CAMERA_COMPONENT;
        match msg {
            M::COMMAND_LONG(c) if to_camera(c.target_system, c.target_component) => {
                self.camera_command(peer, Command::from_long(c), v, out)
            }
            M::COMMAND_INT(c) if to_camera(c.target_system, c.target_component) => {
                self.camera_command(peer, Command::from_int(c), v, out)
            }
            M::COMMAND_LONG(c) if to_autopilot(c.target_system, c.target_component) => {
                let cmd = Command::from_long(c);
                self.commands.command(peer, cmd, v, &mut self.streams, out);
            }
            M::COMMAND_INT(c) if to_autopilot(c.target_system, c.target_component) => {
                let cmd = Command::from_int(c);
                self.commands.command(peer, cmd, v, &mut self.streams, out);
            }
            M::SET_MODE(m) if ours(m.target_system) => {
                self.commands.set_mode_message(peer, m, v, out)
            }
            M::PARAM_REQUEST_LIST(p) if to_autopilot(p.target_system, p.target_component) => {
                params::request_list(link, v, out)
            }
            M::PARAM_REQUEST_READ(p) if to_autopilot(p.target_system, p.target_component) => {
                params::request_read(link, p, v, out)
            }
            M::PARAM_SET(p) if to_autopilot(p.target_system, p.target_component) => {
                params::set(p, v, out)
            }
            M::SET_POSITION_TARGET_LOCAL_NED(t)
                if to_autopilot(t.target_system, t.target_component) =>
            {
                guided::set_local_target(t, v, out)
            }
            M::SET_POSITION_TARGET_GLOBAL_INT(t)
                if to_autopilot(t.target_system, t.target_component) =>
            {
                guided::set_global_target(t, v, out)
            }
            M::REQUEST_DATA_STREAM(r) if to_autopilot(r.target_system, r.target_component) => {
                self.streams.request_data_stream(link, r, now)
            }
            M::SETUP_SIGNING(s) if to_autopilot(s.target_system, s.target_component) => {
                let info = self.links.get(&link).map(|l| l.info).unwrap_or_default();
                let armed = v.autopilot().is_armed();
                self.signing.setup(frame, s, info, armed, out);
            }
            M::TIMESYNC(t) => timesync::answer(peer, t, now, out),
            M::FILE_TRANSFER_PROTOCOL(f) if to_autopilot(f.target_system, f.target_component) => {
                ftp::answer(peer, f, out)
            }
            M::HEARTBEAT(h) => self.sticks.heartbeat(peer, h, v),
            M::MANUAL_CONTROL(m) if m.target == sysid => {
                self.sticks.manual_control(peer, m, v, out)
            }
            M::RC_CHANNELS_OVERRIDE(r) if to_autopilot(r.target_system, r.target_component) => {
                self.sticks.rc_override(peer, r, v, out)
            }
            M::MISSION_REQUEST_LIST(m) if to_autopilot(m.target_system, m.target_component) => {
                self.missions.request_list(peer, m, out)
            }
            M::MISSION_REQUEST_INT(m) if to_autopilot(m.target_system, m.target_component) => {
                self.missions.request_int(peer, m, v, out)
            }
            M::MISSION_REQUEST(m) if to_autopilot(m.target_system, m.target_component) => {
                self.missions.request(peer, m, v, out)
            }
            M::MISSION_COUNT(m) if to_autopilot(m.target_system, m.target_component) => {
                self.missions.count(peer, m, v, out)
            }
            M::MISSION_ITEM_INT(m) if to_autopilot(m.target_system, m.target_component) => {
                self.missions.item_int(peer, m, v, out)
            }
            M::MISSION_ITEM(m) if to_autopilot(m.target_system, m.target_component) => {
                self.missions.item(peer, m, v, out)
            }
            M::MISSION_ACK(m) if to_autopilot(m.target_system, m.target_component) => {
                self.missions.client_ack(peer, m)
            }
            M::MISSION_CLEAR_ALL(m) if to_autopilot(m.target_system, m.target_component) => {
                self.missions.clear_all(peer, m, v, out)
            }
            M::MISSION_SET_CURRENT(m) if to_autopilot(m.target_system, m.target_component) => {
                self.missions.set_current(m, v, out)
            }
            M::LOG_REQUEST_LIST(m) if to_autopilot(m.target_system, m.target_component) => {
                self.logs.request_list(peer, m)
            }
            M::LOG_REQUEST_DATA(m) if to_autopilot(m.target_system, m.target_component) => {
                self.logs.request_data(peer, m)
            }
            M::LOG_ERASE(m) if to_autopilot(m.target_system, m.target_component) => {
                self.logs.erase(peer)
            }
            M::LOG_REQUEST_END(m) if to_autopilot(m.target_system, m.target_component) => {
                self.logs.request_end(peer)
            }
            _ => {}
        }
    }

    /// A frame the dialect could not decode: a command with an id it does not define (read by
    /// offset, so that it gets its COMMAND_ACK, UNSUPPORTED) or a mission item with an unknown
    /// command or frame (refused as an upload's item). Anything else is ignored.
    fn route_undecodable(
        &mut self,
        peer: Peer,
        frame: &Frame,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        let sysid = out.sysid();
        let to_autopilot =
            |(system, component)| addressed(sysid, AUTOPILOT_COMPONENT, system, component);
        if let Some((cmd, target)) = Command::from_raw(frame.message_id, &frame.payload) {
            if target.1 == CAMERA_COMPONENT && (target.0 == 0 || target.0 == sysid) {
                self.camera_command(peer, cmd, v, out);
            } else if to_autopilot(target) {
                self.commands.command(peer, cmd, v, &mut self.streams, out);
            }
        } else if let Some(item) = UnknownItem::read(frame)
            && to_autopilot(item.target)
        {
            self.missions.unknown_item(peer, item, v, out);
        }
    }
}

impl MavlinkVehicle {
    /// A command for the camera component (none without a camera: nothing answers), answered
    /// from the camera's id.
    fn camera_command(&mut self, peer: Peer, cmd: Command, v: &SimVehicle, out: &mut Outbox) {
        if let Some(camera) = self.camera.as_mut() {
            let mut from_camera = out.with_component(CAMERA_COMPONENT);
            camera.command(peer, cmd, v, &mut from_camera);
            out.append(from_camera);
        }
    }
}

/// Whether a message to (`system`, `component`) is for our component `ours` of system `sysid`
/// (0 is every system, every component).
fn addressed(sysid: u8, ours: u8, system: u8, component: u8) -> bool {
    (system == 0 || system == sysid) && (component == 0 || component == ours)
}
