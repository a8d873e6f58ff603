//! A ground station in virtual time: drives the sans-IO MAVLink core and the simulated vehicle
//! with real MAVLink frames (encoded and decoded by the mavlink crate), no sockets.
#![allow(dead_code, deprecated)]

use std::path::PathBuf;

use firedrone_sitl::mavlink::codec::{encode, split_datagram};
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::mavlink::{LinkId, MavlinkVehicle};
use firedrone_sitl::sim::SimVehicle;
use firedrone_sitl::vehicle::GeoPoint;

pub const HOME: GeoPoint = GeoPoint {
    lat_deg: -35.363261,
    lon_deg: 149.16523,
    alt_m: 584.0,
};

pub struct Gcs {
    pub vehicle: SimVehicle,
    pub core: MavlinkVehicle,
    pub link: LinkId,
    seq: u8,
    /// Everything the vehicle sent to this link since the last `take`.
    pub inbox: Vec<MavMessage>,
    pub state_dir: tempfile::TempDir,
    /// A session recorder, fed as the real loop feeds it: every frame and every step.
    pub recorder: Option<firedrone_sitl::record::Recorder>,
}

pub fn params_file() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("params/firedrone.toml")
}

/// The paper's world: no drag, the controller on the true state. The protocol and autopilot
/// tests fly in it so that their numbers are exact; `Gcs::real_world` has sensors and wind.
pub fn paper_exact_file() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("params/paper-exact.toml")
}

impl Gcs {
    pub fn new() -> Self {
        Self::with_files(vec![params_file(), paper_exact_file()])
    }

    /// The default world: body drag, sensors with ArduPilot's noise, the estimator.
    pub fn real_world() -> Self {
        Self::with_files(vec![params_file()])
    }

    pub fn with_files(files: Vec<PathBuf>) -> Self {
        let state_dir = tempfile::tempdir().unwrap();
        let vehicle =
            SimVehicle::new(files, Some(state_dir.path().join("params.toml")), HOME, 0.0).unwrap();
        Self::with(vehicle, state_dir)
    }

    pub fn with(vehicle: SimVehicle, state_dir: tempfile::TempDir) -> Self {
        let mut core = MavlinkVehicle::new(1_700_000_000_000_000);
        let link = LinkId(1);
        core.add_link(link);
        Self {
            vehicle,
            core,
            link,
            seq: 0,
            inbox: Vec::new(),
            state_dir,
            recorder: None,
        }
    }

    /// Raw bytes from this GCS's link.
    pub fn send_bytes(&mut self, bytes: &[u8]) {
        for frame in split_datagram(bytes) {
            if let Some(r) = self.recorder.as_mut() {
                r.frame(&frame.raw, self.vehicle.time());
            }
            self.core.handle(self.link, &frame, &mut self.vehicle);
        }
        self.collect();
    }

    pub fn send(&mut self, msg: MavMessage) {
        self.seq = self.seq.wrapping_add(1);
        let bytes = encode(255, 190, self.seq, &msg);
        self.send_bytes(&bytes);
    }

    fn collect(&mut self) {
        for out in self.core.take_outgoing() {
            if let Some(r) = self.recorder.as_mut() {
                r.frame(&out.bytes, self.vehicle.time());
            }
            if out.link == self.link {
                for f in split_datagram(&out.bytes) {
                    if let Some(m) = f.message {
                        self.inbox.push(m);
                    }
                }
            }
        }
    }

    /// Simulated seconds, polling telemetry every 10 ms as the real loop does more often.
    pub fn run(&mut self, seconds: f64) {
        let steps = (seconds * 1e6) as u64 / self.vehicle.config().sim.step_us;
        for i in 0..steps {
            self.vehicle.step();
            if let Some(r) = self.recorder.as_mut() {
                r.after_step(&mut self.vehicle);
            }
            if i % 10 == 0 {
                self.core.poll(&mut self.vehicle);
                self.collect();
            }
        }
        self.core.poll(&mut self.vehicle);
        self.collect();
    }

    /// Runs until `pred` holds (checked every 100 ms) or `timeout` s; returns the time taken.
    pub fn run_until(
        &mut self,
        timeout: f64,
        mut pred: impl FnMut(&SimVehicle) -> bool,
    ) -> Option<f64> {
        let mut t = 0.0;
        while t < timeout {
            if pred(&self.vehicle) {
                return Some(t);
            }
            self.run(0.1);
            t += 0.1;
        }
        pred(&self.vehicle).then_some(t)
    }

    pub fn take(&mut self) -> Vec<MavMessage> {
        std::mem::take(&mut self.inbox)
    }

    /// MISSION_COUNT: starts an upload of `count` items of `mission_type`.
    pub fn mission_count(&mut self, count: u16, mission_type: MavMissionType) {
        self.send(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
            count,
            target_system: 1,
            target_component: 1,
            mission_type,
            opaque_id: 0,
        }));
    }

    /// PARAM_SET by name; returns whether the vehicle echoed the new value.
    pub fn set_param(&mut self, name: &str, value: f32) -> bool {
        self.send(MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: value,
            target_system: 1,
            target_component: 1,
            param_id: name.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        }));
        self.inbox
            .iter()
            .any(|m| matches!(m, MavMessage::PARAM_VALUE(p) if p.param_value == value))
    }

    /// Takes the COMMAND_ACKs out of the inbox, leaving everything else in it.
    pub fn acks(&mut self) -> Vec<COMMAND_ACK_DATA> {
        let (acks, rest): (Vec<_>, Vec<_>) = self
            .take()
            .into_iter()
            .partition(|m| matches!(m, MavMessage::COMMAND_ACK(_)));
        self.inbox = rest;
        acks.into_iter()
            .filter_map(|m| {
                if let MavMessage::COMMAND_ACK(a) = m {
                    Some(a)
                } else {
                    None
                }
            })
            .collect()
    }

    /// The STATUSTEXTs, with chunked ones (a shared non-zero id) joined as a GCS joins them.
    pub fn status_texts(msgs: &[MavMessage]) -> Vec<String> {
        let mut out: Vec<(u16, String)> = Vec::new();
        for m in msgs {
            let MavMessage::STATUSTEXT(s) = m else {
                continue;
            };
            let text = s
                .text
                .to_str()
                .unwrap_or("")
                .trim_end_matches('\0')
                .to_string();
            match out.last_mut() {
                Some((id, joined)) if s.id != 0 && *id == s.id && s.chunk_seq > 0 => {
                    joined.push_str(&text)
                }
                _ => out.push((s.id, text)),
            }
        }
        out.into_iter().map(|(_, t)| t).collect()
    }

    pub fn command_long(&mut self, command: MavCmd, p: [f32; 7]) -> COMMAND_LONG_DATA {
        command_long(command, p)
    }

    /// DO_REPOSITION (COMMAND_INT, frame GLOBAL) to `goal` with `flags`; the one ACK's result.
    pub fn reposition(&mut self, goal: &GeoPoint, flags: f32) -> MavResult {
        self.send(MavMessage::COMMAND_INT(COMMAND_INT_DATA {
            param1: -1.0,
            param2: flags,
            param3: 0.0,
            param4: f32::NAN,
            x: (goal.lat_deg * 1e7).round() as i32,
            y: (goal.lon_deg * 1e7).round() as i32,
            z: goal.alt_m as f32,
            command: MavCmd::MAV_CMD_DO_REPOSITION,
            target_system: 1,
            target_component: 1,
            frame: MavFrame::MAV_FRAME_GLOBAL,
            current: 0,
            autocontinue: 0,
        }));
        let acks = self.acks();
        assert_eq!(acks.len(), 1);
        acks[0].result
    }

    /// Sends a COMMAND_LONG and returns the one ACK it got (asserting there is exactly one).
    pub fn command(&mut self, command: MavCmd, p: [f32; 7]) -> MavResult {
        let c = self.command_long(command, p);
        self.send(MavMessage::COMMAND_LONG(c));
        let acks = self.acks();
        assert_eq!(acks.len(), 1, "{command:?}: {} acks", acks.len());
        assert_eq!(acks[0].command, command);
        acks[0].result
    }

    /// A COMMAND_LONG with a numeric id (also ids the dialect does not define) and the result
    /// of its one ACK, read from the raw frame. Other messages go to the inbox as usual.
    pub fn command_id(&mut self, id: u16, p: [f32; 7], confirmation: u8) -> u8 {
        let bytes = command_frame_with_id(id, p, confirmation);
        for f in split_datagram(&bytes) {
            self.core.handle(self.link, &f, &mut self.vehicle);
        }
        let mut results = Vec::new();
        for out in self.core.take_outgoing() {
            if out.link != self.link {
                continue;
            }
            if out.bytes[7..10] == [77, 0, 0]
                && u16::from_le_bytes([out.bytes[10], out.bytes[11]]) == id
            {
                results.push(out.bytes[12]);
            } else {
                for f in split_datagram(&out.bytes) {
                    if let Some(m) = f.message {
                        self.inbox.push(m);
                    }
                }
            }
        }
        assert_eq!(results.len(), 1, "command {id}: {} acks", results.len());
        results[0]
    }

    pub fn set_mode(&mut self, custom_mode: u32) -> MavResult {
        self.command(
            MavCmd::MAV_CMD_DO_SET_MODE,
            [1.0, custom_mode as f32, 0.0, 0.0, 0.0, 0.0, 0.0],
        )
    }

    pub fn arm(&mut self) -> MavResult {
        self.command(
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        )
    }

    pub fn position(&self) -> nalgebra::Vector3<f64> {
        self.vehicle.estimate().position
    }

    /// GUIDED, armed, climbed to `alt` m and settled.
    pub fn airborne(alt: f32) -> Self {
        let mut g = Self::new();
        g.run(0.5);
        assert_eq!(g.set_mode(4), MavResult::MAV_RESULT_ACCEPTED);
        assert_eq!(g.arm(), MavResult::MAV_RESULT_ACCEPTED);
        assert_eq!(
            g.command(
                MavCmd::MAV_CMD_NAV_TAKEOFF,
                [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, alt]
            ),
            MavResult::MAV_RESULT_ACCEPTED
        );
        let t = g.run_until(60.0, |v| {
            (v.estimate().position.z + alt as f64).abs() < 0.1 && v.estimate().velocity.norm() < 0.1
        });
        assert!(t.is_some(), "did not reach {alt} m: at {}", -g.position().z);
        g.run(3.0); // settle
        g.take();
        g
    }

    pub fn local_target(
        &mut self,
        frame: MavFrame,
        mask: u16,
        p: [f32; 3],
        vel: [f32; 3],
        yaw: f32,
    ) {
        self.send(MavMessage::SET_POSITION_TARGET_LOCAL_NED(
            SET_POSITION_TARGET_LOCAL_NED_DATA {
                time_boot_ms: 0,
                x: p[0],
                y: p[1],
                z: p[2],
                vx: vel[0],
                vy: vel[1],
                vz: vel[2],
                afx: 0.0,
                afy: 0.0,
                afz: 0.0,
                yaw,
                yaw_rate: 0.0,
                type_mask: PositionTargetTypemask::from_bits_truncate(mask),
                target_system: 1,
                target_component: 1,
                coordinate_frame: frame,
            },
        ));
    }
}

/// A COMMAND_LONG frame carrying any numeric command id, also ids the dialect does not define
/// (encoded with a stand-in id, then the real one written in and the CRC recomputed).
pub fn command_frame_with_id(id: u16, p: [f32; 7], confirmation: u8) -> Vec<u8> {
    let mut c = command_long(MavCmd::MAV_CMD_NAV_WAYPOINT, p);
    c.confirmation = confirmation;
    let mut bytes = encode(255, 190, 0, &MavMessage::COMMAND_LONG(c));
    bytes[10 + 28..10 + 30].copy_from_slice(&id.to_le_bytes());
    recrc(
        &mut bytes,
        <COMMAND_LONG_DATA as mavlink::MessageData>::EXTRA_CRC,
    );
    bytes
}

/// Recomputes the CRC of a MAVLink 2 frame (unsigned) after its payload was edited.
pub fn recrc(bytes: &mut [u8], extra_crc: u8) {
    let len = bytes[1] as usize;
    let crc = mavlink::calculate_crc(&bytes[1..10 + len], extra_crc);
    bytes[10 + len..12 + len].copy_from_slice(&crc.to_le_bytes());
}

/// A COMMAND_LONG to system 1, component 1.
pub fn command_long(command: MavCmd, p: [f32; 7]) -> COMMAND_LONG_DATA {
    COMMAND_LONG_DATA {
        param1: p[0],
        param2: p[1],
        param3: p[2],
        param4: p[3],
        param5: p[4],
        param6: p[5],
        param7: p[6],
        command,
        target_system: 1,
        target_component: 1,
        confirmation: 0,
    }
}

/// The payloads of the messages of one kind: `only!(msgs, PARAM_VALUE)`.
#[macro_export]
macro_rules! only {
    ($msgs:expr, $kind:ident) => {
        $msgs
            .into_iter()
            .filter_map(|m| match m {
                firedrone_sitl::mavlink::dialect::MavMessage::$kind(x) => Some(x),
                _ => None,
            })
            .collect::<Vec<_>>()
    };
}

/// Whether a vehicle frame carries a valid signature with `key`, checked independently of the
/// crate's code.
pub fn signed_with(bytes: &[u8], key: &[u8; 32]) -> bool {
    use sha2::Digest;
    if bytes[0] != 0xFD || bytes[2] & 1 == 0 {
        return false;
    }
    let end = 12 + bytes[1] as usize;
    let block = &bytes[end..end + 13];
    let mut h = sha2::Sha256::new();
    h.update(key);
    h.update(&bytes[..end]);
    h.update(&block[..7]);
    h.finalize()[..6] == block[7..13]
}
