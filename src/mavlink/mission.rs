//! The mission microservice (MAV_MISSION_TYPE_MISSION), sans-IO: upload and download with the
//! vehicle's timeouts and retries, clear, and the translation of MISSION_ITEM(_INT)s into the
//! autopilot's tasks. Fence and rally types are empty and refuse uploads.
//!
//! An upload is collected apart from the stored mission and replaces it only once every item
//! has arrived and passed its checks: an upload that fails or is abandoned leaves the stored
//! mission as it was.

// MISSION_ITEM / MISSION_REQUEST and the *_INT frames are deprecated in the XML, but the legacy
// protocol is still accepted and QGroundControl still sends the _INT frames.
#![allow(deprecated)]

use serde::{Deserialize, Serialize};

use crate::mavlink::dialect::*;
use crate::time::SimTime;
use crate::vehicle::mission::{Altitude, Place, Plan, Task};
use crate::vehicle::{GeoPoint, Severity};

/// Items a mission may hold (home included), like a flight controller's storage.
pub const MAX_ITEMS: usize = 700;
/// The vehicle asks again for an item it has waited this long for, µs.
const RETRY_US: u64 = 1_000_000;
/// ... and gives the upload up after this long without an item, µs (ArduPilot: 8 s).
const UPLOAD_TIMEOUT_US: u64 = 8_000_000;

/// One stored item as it travels on the wire (MISSION_ITEM_INT's fields), so that a download
/// returns exactly what was uploaded.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WireItem {
    pub command: u16,
    pub frame: u8,
    pub autocontinue: u8,
    pub params: [f32; 4],
    /// Latitude and longitude, degrees × 10⁷.
    pub x: i32,
    pub y: i32,
    pub z: f32,
}

/// The stored mission as persisted in the state directory (`mission.toml`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StoredMission {
    pub items: Vec<WireItem>,
}

/// What the mission service wants sent. Texts are for every GCS; messages go to the peer.
#[derive(Clone, Debug, PartialEq)]
pub enum Reply {
    Message(Box<MavMessage>),
    Text(crate::vehicle::Severity, String),
}

#[derive(Clone, Debug)]
struct Upload {
    peer: (u8, u8),
    count: u16,
    items: Vec<WireItem>,
    /// When the last item arrived (or the upload began).
    last_item: SimTime,
    /// When the next item was last asked for.
    last_request: SimTime,
    /// Ask with MISSION_REQUEST (legacy clients send MISSION_ITEM).
    legacy: bool,
}

/// Items refused: the MISSION_ACK result and a reason for the operator.
#[derive(Clone, Debug, PartialEq)]
pub struct ItemError {
    pub result: MavMissionResult,
    pub reason: String,
}

fn refuse(result: MavMissionResult, reason: impl Into<String>) -> ItemError {
    ItemError {
        result,
        reason: reason.into(),
    }
}

#[derive(Clone, Debug, Default)]
pub struct MissionService {
    stored: StoredMission,
    upload: Option<(u64, Upload)>,
    /// The stored mission changed since the last `take_changed`.
    changed: bool,
}

impl MissionService {
    pub fn stored(&self) -> &StoredMission {
        &self.stored
    }

    /// A persisted mission (at start-up). Returns the plan to fly, or why it is not usable.
    pub fn restore(&mut self, stored: StoredMission) -> Result<Plan, ItemError> {
        let plan = plan_of(&stored.items)?;
        self.stored = stored;
        Ok(plan)
    }

    /// Whether the stored mission changed (to persist it) since the last call.
    pub fn take_changed(&mut self) -> bool {
        std::mem::take(&mut self.changed)
    }

    /// MISSION_COUNT from `peer` on `link`.
    pub fn count(
        &mut self,
        link: u64,
        peer: (u8, u8),
        m: &MISSION_COUNT_DATA,
        now: SimTime,
    ) -> (Vec<Reply>, Option<Plan>) {
        if m.mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION {
            let result = if m.count == 0 {
                MavMissionResult::MAV_MISSION_ACCEPTED
            } else {
                MavMissionResult::MAV_MISSION_UNSUPPORTED
            };
            return (vec![ack(peer, result, m.mission_type)], None);
        }
        if let Some((l, u)) = &self.upload
            && (*l != link || u.peer != peer)
        {
            return (
                vec![
                    Reply::Text(
                        Severity::Warning,
                        "Mission upload busy with another GCS".into(),
                    ),
                    ack(peer, MavMissionResult::MAV_MISSION_DENIED, m.mission_type),
                ],
                None,
            );
        }
        if m.count as usize > MAX_ITEMS {
            self.upload = None;
            return (
                vec![
                    Reply::Text(
                        Severity::Warning,
                        format!("Only {MAX_ITEMS} items are supported"),
                    ),
                    ack(peer, MavMissionResult::MAV_MISSION_NO_SPACE, m.mission_type),
                ],
                None,
            );
        }
        if m.count == 0 {
            self.upload = None;
            self.stored.items.clear();
            self.changed = true;
            return (
                vec![ack(
                    peer,
                    MavMissionResult::MAV_MISSION_ACCEPTED,
                    m.mission_type,
                )],
                Some(Plan::default()),
            );
        }
        let upload = Upload {
            peer,
            count: m.count,
            items: Vec::with_capacity(m.count as usize),
            last_item: now,
            last_request: now,
            legacy: false,
        };
        let request = request(&upload, 0);
        self.upload = Some((link, upload));
        (vec![request], None)
    }

    /// MISSION_ITEM_INT or (legacy) MISSION_ITEM during an upload. Returns the new plan when
    /// the last item completes it.
    pub fn item(
        &mut self,
        link: u64,
        peer: (u8, u8),
        seq: u16,
        item: Result<WireItem, ItemError>,
        legacy: bool,
        now: SimTime,
    ) -> (Vec<Reply>, Option<Plan>) {
        let mission = MavMissionType::MAV_MISSION_TYPE_MISSION;
        let Some((_, upload)) = self
            .upload
            .as_mut()
            .filter(|(l, u)| *l == link && u.peer == peer)
        else {
            return (
                vec![
                    Reply::Text(
                        Severity::Warning,
                        "Mission item without an upload (send MISSION_COUNT first)".into(),
                    ),
                    ack(peer, MavMissionResult::MAV_MISSION_ERROR, mission),
                ],
                None,
            );
        };
        upload.legacy = legacy;
        let expected = upload.items.len() as u16;
        if seq != expected {
            // Out of sequence: say so and ask again for the one expected (the upload goes on).
            upload.last_request = now;
            let again = request(upload, expected);
            return (
                vec![
                    ack(
                        peer,
                        MavMissionResult::MAV_MISSION_INVALID_SEQUENCE,
                        mission,
                    ),
                    again,
                ],
                None,
            );
        }
        let item = match item.and_then(|i| {
            if seq == 0 {
                Ok(i) // home: ArduPilot keeps its own
            } else {
                task_of(&i, upload.count).map(|_| i)
            }
        }) {
            Ok(i) => i,
            Err(e) => {
                self.upload = None;
                return (
                    vec![
                        Reply::Text(
                            Severity::Warning,
                            format!("Mission item {seq}: {}", e.reason),
                        ),
                        ack(peer, e.result, mission),
                    ],
                    None,
                );
            }
        };
        upload.items.push(item);
        upload.last_item = now;
        upload.last_request = now;
        if upload.items.len() < upload.count as usize {
            let next = request(upload, upload.items.len() as u16);
            return (vec![next], None);
        }
        let (_, upload) = self.upload.take().expect("an upload is in progress");
        let plan = match plan_of(&upload.items) {
            Ok(p) => p,
            Err(e) => {
                return (
                    vec![
                        Reply::Text(Severity::Warning, e.reason),
                        ack(peer, e.result, mission),
                    ],
                    None,
                );
            }
        };
        self.stored.items = upload.items;
        self.changed = true;
        (
            vec![
                Reply::Text(Severity::Info, "Flight plan received".into()),
                ack(peer, MavMissionResult::MAV_MISSION_ACCEPTED, mission),
            ],
            Some(plan),
        )
    }

    /// A MISSION_ACK from the uploading GCS that is not ACCEPTED cancels its upload.
    pub fn client_ack(&mut self, link: u64, peer: (u8, u8), m: &MISSION_ACK_DATA) {
        if m.mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION
            && m.mavtype != MavMissionResult::MAV_MISSION_ACCEPTED
            && self
                .upload
                .as_ref()
                .is_some_and(|(l, u)| *l == link && u.peer == peer)
        {
            self.upload = None;
        }
    }

    /// MISSION_REQUEST_LIST: the count (home included).
    pub fn request_list(&self, peer: (u8, u8), mission_type: MavMissionType) -> Vec<Reply> {
        let count = if mission_type == MavMissionType::MAV_MISSION_TYPE_MISSION {
            self.stored.items.len().max(1) as u16
        } else {
            0
        };
        vec![Reply::Message(Box::new(MavMessage::MISSION_COUNT(
            MISSION_COUNT_DATA {
                count,
                target_system: peer.0,
                target_component: peer.1,
                mission_type,
                opaque_id: 0,
            },
        )))]
    }

    /// MISSION_REQUEST_INT / MISSION_REQUEST: one item (0 is home, where it is now).
    pub fn request_item(
        &self,
        peer: (u8, u8),
        seq: u16,
        mission_type: MavMissionType,
        legacy: bool,
        home: GeoPoint,
    ) -> Vec<Reply> {
        if mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION {
            return vec![ack(
                peer,
                MavMissionResult::MAV_MISSION_INVALID_SEQUENCE,
                mission_type,
            )];
        }
        let item = if seq == 0 {
            WireItem {
                command: MavCmd::MAV_CMD_NAV_WAYPOINT as u16,
                frame: MavFrame::MAV_FRAME_GLOBAL as u8,
                autocontinue: 1,
                params: [0.0; 4],
                x: e7(home.lat_deg),
                y: e7(home.lon_deg),
                z: home.alt_m as f32,
            }
        } else if let Some(i) = self.stored.items.get(seq as usize) {
            *i
        } else {
            return vec![
                Reply::Text(Severity::Warning, format!("Mission: no item {seq}")),
                ack(
                    peer,
                    MavMissionResult::MAV_MISSION_INVALID_SEQUENCE,
                    mission_type,
                ),
            ];
        };
        vec![Reply::Message(Box::new(item_message(
            peer, seq, &item, legacy,
        )))]
    }

    /// MISSION_CLEAR_ALL (the caller has checked that no mission is being flown).
    pub fn clear(&mut self, peer: (u8, u8), mission_type: MavMissionType) -> (Vec<Reply>, bool) {
        if mission_type != MavMissionType::MAV_MISSION_TYPE_MISSION {
            return (
                vec![ack(
                    peer,
                    MavMissionResult::MAV_MISSION_ACCEPTED,
                    mission_type,
                )],
                false,
            );
        }
        self.upload = None;
        self.stored.items.clear();
        self.changed = true;
        (
            vec![ack(
                peer,
                MavMissionResult::MAV_MISSION_ACCEPTED,
                mission_type,
            )],
            true,
        )
    }

    /// Retries and the timeout of an upload: the link to answer and what to send.
    pub fn poll(&mut self, now: SimTime) -> Option<(u64, Vec<Reply>)> {
        let (link, upload) = self.upload.as_mut()?;
        let link = *link;
        if now.micros_since(upload.last_item) >= UPLOAD_TIMEOUT_US {
            let peer = upload.peer;
            self.upload = None;
            return Some((
                link,
                vec![
                    Reply::Text(Severity::Warning, "Mission upload timeout".into()),
                    ack(
                        peer,
                        MavMissionResult::MAV_MISSION_OPERATION_CANCELLED,
                        MavMissionType::MAV_MISSION_TYPE_MISSION,
                    ),
                ],
            ));
        }
        if now.micros_since(upload.last_request) >= RETRY_US {
            upload.last_request = now;
            let seq = upload.items.len() as u16;
            return Some((link, vec![request(upload, seq)]));
        }
        None
    }

    pub fn uploading(&self) -> bool {
        self.upload.is_some()
    }
}

fn e7(deg: f64) -> i32 {
    (deg * 1e7).round() as i32
}

fn ack(peer: (u8, u8), result: MavMissionResult, mission_type: MavMissionType) -> Reply {
    Reply::Message(Box::new(MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        target_system: peer.0,
        target_component: peer.1,
        mavtype: result,
        mission_type,
        opaque_id: 0,
    })))
}

fn request(upload: &Upload, seq: u16) -> Reply {
    let (target_system, target_component) = upload.peer;
    let mission_type = MavMissionType::MAV_MISSION_TYPE_MISSION;
    Reply::Message(Box::new(if upload.legacy {
        MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
            seq,
            target_system,
            target_component,
            mission_type,
        })
    } else {
        MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
            seq,
            target_system,
            target_component,
            mission_type,
        })
    }))
}

fn item_message(peer: (u8, u8), seq: u16, i: &WireItem, legacy: bool) -> MavMessage {
    use num_traits::FromPrimitive;
    let command = MavCmd::from_u16(i.command).unwrap_or(MavCmd::MAV_CMD_NAV_WAYPOINT);
    let frame = MavFrame::from_u8(i.frame).unwrap_or(MavFrame::MAV_FRAME_GLOBAL);
    let [param1, param2, param3, param4] = i.params;
    if legacy {
        MavMessage::MISSION_ITEM(MISSION_ITEM_DATA {
            param1,
            param2,
            param3,
            param4,
            x: (i.x as f64 * 1e-7) as f32,
            y: (i.y as f64 * 1e-7) as f32,
            z: i.z,
            seq,
            command,
            target_system: peer.0,
            target_component: peer.1,
            frame,
            current: 0,
            autocontinue: i.autocontinue,
            mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
        })
    } else {
        MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
            param1,
            param2,
            param3,
            param4,
            x: i.x,
            y: i.y,
            z: i.z,
            seq,
            command,
            target_system: peer.0,
            target_component: peer.1,
            frame,
            current: 0,
            autocontinue: i.autocontinue,
            mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
        })
    }
}

/// MISSION_ITEM_INT as stored.
pub fn wire_of_int(m: &MISSION_ITEM_INT_DATA) -> WireItem {
    WireItem {
        command: m.command as u16,
        frame: m.frame as u8,
        autocontinue: m.autocontinue,
        params: [m.param1, m.param2, m.param3, m.param4],
        x: m.x,
        y: m.y,
        z: m.z,
    }
}

/// Legacy MISSION_ITEM (float degrees) as stored.
pub fn wire_of_float(m: &MISSION_ITEM_DATA) -> Result<WireItem, ItemError> {
    let global = is_global(m.frame as u8);
    let coordinate = |v: f32, limit: f64, result| {
        if !v.is_finite() || (global && (v as f64).abs() > limit) {
            Err(refuse(result, format!("coordinate {v} is not valid")))
        } else if global {
            Ok(e7(v as f64))
        } else {
            Ok(v as i32)
        }
    };
    Ok(WireItem {
        command: m.command as u16,
        frame: m.frame as u8,
        autocontinue: m.autocontinue,
        params: [m.param1, m.param2, m.param3, m.param4],
        x: coordinate(m.x, 90.0, MavMissionResult::MAV_MISSION_INVALID_PARAM5_X)?,
        y: coordinate(m.y, 180.0, MavMissionResult::MAV_MISSION_INVALID_PARAM6_Y)?,
        z: m.z,
    })
}

fn is_global(frame: u8) -> bool {
    [
        MavFrame::MAV_FRAME_GLOBAL,
        MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT,
        MavFrame::MAV_FRAME_GLOBAL_INT,
        MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    ]
    .iter()
    .any(|f| *f as u8 == frame)
}

/// The stored items as the autopilot's plan (item 0, home, is not flown).
pub fn plan_of(items: &[WireItem]) -> Result<Plan, ItemError> {
    let count = items.len() as u16;
    let mut tasks = Vec::with_capacity(items.len());
    for (seq, item) in items.iter().enumerate() {
        tasks.push(if seq == 0 {
            Task::Home
        } else {
            task_of(item, count).map_err(|e| ItemError {
                reason: format!("item {seq}: {}", e.reason),
                ..e
            })?
        });
    }
    Ok(Plan { tasks })
}

/// One item as a task, or why it cannot be flown. `count` is the mission's size (home
/// included), for DO_JUMP's target.
pub fn task_of(i: &WireItem, count: u16) -> Result<Task, ItemError> {
    use MavMissionResult as R;
    let [p1, p2, p3, p4] = i.params;
    let cmd = i.command;
    let finite = |v: f32, result: R, what: &str| {
        if v.is_finite() {
            Ok(v as f64)
        } else {
            Err(refuse(result, format!("{what} is not a number")))
        }
    };
    let place = || -> Result<Place, ItemError> {
        let altitude = finite(i.z, R::MAV_MISSION_INVALID_PARAM7, "altitude")?;
        let altitude = match i.frame {
            f if f == MavFrame::MAV_FRAME_GLOBAL as u8
                || f == MavFrame::MAV_FRAME_GLOBAL_INT as u8 =>
            {
                Altitude::Amsl(altitude)
            }
            f if f == MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT as u8
                || f == MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT as u8 =>
            {
                Altitude::AboveHome(altitude)
            }
            f => {
                return Err(refuse(
                    R::MAV_MISSION_UNSUPPORTED_FRAME,
                    format!("frame {f} not supported (0, 3, 5, 6)"),
                ));
            }
        };
        let (lat, lon) = (i.x as f64 * 1e-7, i.y as f64 * 1e-7);
        if lat.abs() > 90.0 {
            return Err(refuse(
                R::MAV_MISSION_INVALID_PARAM5_X,
                format!("latitude {lat}"),
            ));
        }
        if lon.abs() > 180.0 {
            return Err(refuse(
                R::MAV_MISSION_INVALID_PARAM6_Y,
                format!("longitude {lon}"),
            ));
        }
        Ok(Place {
            lat_lon: (i.x != 0 || i.y != 0).then_some((lat, lon)),
            altitude,
        })
    };
    let seconds = |v: f32, result: R| -> Result<f64, ItemError> {
        let s = finite(v, result, "time")?;
        if s < 0.0 {
            return Err(refuse(result, format!("time {s} s is negative")));
        }
        Ok(s)
    };
    Ok(match cmd {
        16 => Task::Waypoint {
            place: place()?,
            hold_s: seconds(p1, R::MAV_MISSION_INVALID_PARAM1)?,
            radius_m: (p2.is_finite() && p2 > 0.0).then_some(p2 as f64),
            heading: p4.is_finite().then(|| (p4 as f64).to_radians()),
        },
        17 => Task::LoiterUnlimited { place: place()? },
        19 => Task::LoiterTime {
            place: place()?,
            seconds: seconds(p1, R::MAV_MISSION_INVALID_PARAM1)?,
        },
        20 => Task::ReturnToLaunch,
        21 => Task::Land { place: place()? },
        22 => {
            let p = place()?;
            Task::Takeoff {
                altitude: p.altitude,
            }
        }
        112 => Task::Delay {
            seconds: seconds(p1, R::MAV_MISSION_INVALID_PARAM1)?,
        },
        115 => Task::Yaw {
            angle: finite(p1, R::MAV_MISSION_INVALID_PARAM1, "angle")?.to_radians(),
            direction: if p3 < 0.0 { -1.0 } else { 1.0 },
            relative: p4 != 0.0,
        },
        177 => {
            let to = finite(p1, R::MAV_MISSION_INVALID_PARAM1, "jump target")?;
            let repeat = finite(p2, R::MAV_MISSION_INVALID_PARAM2, "repeat count")?;
            if to < 1.0 || to >= count as f64 || to.fract() != 0.0 {
                return Err(refuse(
                    R::MAV_MISSION_INVALID_PARAM1,
                    format!("jump to {to}: no such item (1-{})", count.saturating_sub(1)),
                ));
            }
            if repeat < -1.0 || repeat.fract() != 0.0 {
                return Err(refuse(
                    R::MAV_MISSION_INVALID_PARAM2,
                    format!("repeat {repeat} (a count, or -1 for ever)"),
                ));
            }
            Task::Jump {
                to: to as u16,
                repeat: repeat as i32,
            }
        }
        178 => {
            let speed = finite(p2, R::MAV_MISSION_INVALID_PARAM2, "speed")?;
            if !(0.0..=50.0).contains(&speed) {
                return Err(refuse(
                    R::MAV_MISSION_INVALID_PARAM2,
                    format!("speed {speed} m/s"),
                ));
            }
            Task::ChangeSpeed { speed }
        }
        179 => {
            if p1 == 1.0 {
                Task::SetHome { at: None }
            } else {
                let p = place()?;
                let Some((lat_deg, lon_deg)) = p.lat_lon else {
                    return Err(refuse(R::MAV_MISSION_INVALID_PARAM5_X, "home at 0, 0"));
                };
                let Altitude::Amsl(alt_m) = p.altitude else {
                    return Err(refuse(
                        R::MAV_MISSION_UNSUPPORTED_FRAME,
                        "home needs an altitude above sea level (frame 0 or 5)",
                    ));
                };
                Task::SetHome {
                    at: Some(GeoPoint {
                        lat_deg,
                        lon_deg,
                        alt_m,
                    }),
                }
            }
        }
        183 => {
            let channel = finite(p1, R::MAV_MISSION_INVALID_PARAM1, "servo output")?;
            let pwm = finite(p2, R::MAV_MISSION_INVALID_PARAM2, "PWM")?;
            if !(1.0..=16.0).contains(&channel) || channel.fract() != 0.0 {
                return Err(refuse(
                    R::MAV_MISSION_INVALID_PARAM1,
                    format!("servo output {channel}"),
                ));
            }
            if !(0.0..=3000.0).contains(&pwm) {
                return Err(refuse(R::MAV_MISSION_INVALID_PARAM2, format!("PWM {pwm}")));
            }
            Task::SetServo {
                channel: channel as u16,
                pwm: pwm as u16,
            }
        }
        c if c == MavCmd::MAV_CMD_DO_ARM_LAUNCHER as u16 => {
            if p1 != 0.0 && p1 != 1.0 {
                return Err(refuse(
                    R::MAV_MISSION_INVALID_PARAM1,
                    format!("arm {p1} (1 or 0)"),
                ));
            }
            Task::ArmLauncher { on: p1 == 1.0 }
        }
        c if c == MavCmd::MAV_CMD_DO_FIRE_ROCKET as u16 => {
            if p1 != 0.0 {
                return Err(refuse(
                    R::MAV_MISSION_INVALID_PARAM1,
                    format!("tube {p1} (only 0, the next loaded)"),
                ));
            }
            Task::FireRocket
        }
        other => {
            return Err(refuse(
                R::MAV_MISSION_UNSUPPORTED,
                format!("command {other} not supported"),
            ));
        }
    })
}
