//! Mission items between the wire and the autopilot: MISSION_ITEM(_INT) as stored
//! (`WireItem`, so that a download returns exactly what was uploaded), back to the wire, and as
//! the autopilot's `Task`s, each refusal with the MAV_MISSION_RESULT that names what is wrong.

// MISSION_ITEM and the *_INT frames are deprecated in the XML, but the legacy protocol is
// still accepted and QGroundControl still sends the _INT frames.
#![allow(deprecated)]

use mavlink::MessageData;
use num_traits::FromPrimitive;
use serde::{Deserialize, Serialize};

use crate::mavlink::codec::Frame;
use crate::mavlink::dialect::*;
use crate::vehicle::GeoPoint;
use crate::vehicle::mission::{Altitude, Place, Plan, Task};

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

/// Items refused: the MISSION_ACK result and a reason for the operator.
#[derive(Clone, Debug, PartialEq)]
pub struct ItemError {
    pub result: MavMissionResult,
    pub reason: String,
}

pub fn refuse(result: MavMissionResult, reason: impl Into<String>) -> ItemError {
    ItemError {
        result,
        reason: reason.into(),
    }
}

pub fn e7(deg: f64) -> i32 {
    (deg * 1e7).round() as i32
}

pub fn item_message(peer: (u8, u8), seq: u16, i: &WireItem, legacy: bool) -> MavMessage {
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

/// A mission item whose command or frame the dialect does not know, read by offset from the
/// raw frame: refused with the result that says which.
#[derive(Clone, Debug, PartialEq)]
pub struct UnknownItem {
    /// (target system, target component).
    pub target: (u8, u8),
    pub seq: u16,
    pub error: ItemError,
    /// A MISSION_ITEM (float) rather than a MISSION_ITEM_INT.
    pub legacy: bool,
}

impl UnknownItem {
    /// None for any other frame, or one too short to carry an item's ids.
    pub fn read(frame: &Frame) -> Option<Self> {
        let p = &frame.payload;
        let item = matches!(
            frame.message_id,
            MISSION_ITEM_INT_DATA::ID | MISSION_ITEM_DATA::ID
        );
        if !item || p.len() < 35 {
            return None;
        }
        let command = u16::from_le_bytes([p[30], p[31]]);
        let (result, reason) = if MavCmd::from_u16(command).is_some() {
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
        Some(Self {
            target: (p[32], p[33]),
            seq: u16::from_le_bytes([p[28], p[29]]),
            error: refuse(result, format!("{reason} not supported")),
            legacy: frame.message_id == MISSION_ITEM_DATA::ID,
        })
    }
}

/// One item as a task, or why it cannot be flown. `count` is the mission's size (home
/// included), for DO_JUMP's target.
pub fn task_of(i: &WireItem, count: u16) -> Result<Task, ItemError> {
    use MavCmd as C;
    let [p1, _, _, _] = i.params;
    let unsupported = || {
        refuse(
            R::MAV_MISSION_UNSUPPORTED,
            format!("command {} not supported", i.command),
        )
    };
    match MavCmd::from_u16(i.command).ok_or_else(unsupported)? {
        C::MAV_CMD_NAV_WAYPOINT => waypoint(i),
        C::MAV_CMD_NAV_LOITER_UNLIM => Ok(Task::LoiterUnlimited { place: place(i)? }),
        C::MAV_CMD_NAV_LOITER_TIME => loiter_time(i),
        C::MAV_CMD_NAV_RETURN_TO_LAUNCH => Ok(Task::ReturnToLaunch),
        C::MAV_CMD_NAV_LAND => Ok(Task::Land { place: place(i)? }),
        C::MAV_CMD_NAV_TAKEOFF => Ok(Task::Takeoff {
            altitude: place(i)?.altitude,
        }),
        C::MAV_CMD_CONDITION_DELAY => Ok(Task::Delay {
            seconds: seconds(p1, R::MAV_MISSION_INVALID_PARAM1)?,
        }),
        C::MAV_CMD_CONDITION_YAW => yaw(i),
        C::MAV_CMD_DO_JUMP => jump(i, count),
        C::MAV_CMD_DO_CHANGE_SPEED => change_speed(i),
        C::MAV_CMD_DO_SET_HOME => set_home(i),
        C::MAV_CMD_DO_SET_SERVO => set_servo(i),
        C::MAV_CMD_DO_ARM_LAUNCHER => arm_launcher(i),
        C::MAV_CMD_DO_FIRE_ROCKET => fire_rocket(i),
        _ => Err(unsupported()),
    }
}

use MavMissionResult as R;

fn finite(v: f32, result: R, what: &str) -> Result<f64, ItemError> {
    if v.is_finite() {
        Ok(v as f64)
    } else {
        Err(refuse(result, format!("{what} is not a number")))
    }
}

/// A duration in s (not negative).
fn seconds(v: f32, result: R) -> Result<f64, ItemError> {
    let s = finite(v, result, "time")?;
    if s < 0.0 {
        return Err(refuse(result, format!("time {s} s is negative")));
    }
    Ok(s)
}

/// Where an item is: latitude and longitude (None for 0, 0: where the vehicle is) and the
/// altitude in its frame.
fn place(i: &WireItem) -> Result<Place, ItemError> {
    let altitude = finite(i.z, R::MAV_MISSION_INVALID_PARAM7, "altitude")?;
    let altitude = match MavFrame::from_u8(i.frame) {
        Some(MavFrame::MAV_FRAME_GLOBAL | MavFrame::MAV_FRAME_GLOBAL_INT) => {
            Altitude::Amsl(altitude)
        }
        Some(
            MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT | MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        ) => Altitude::AboveHome(altitude),
        _ => {
            return Err(refuse(
                R::MAV_MISSION_UNSUPPORTED_FRAME,
                format!("frame {} not supported (0, 3, 5, 6)", i.frame),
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
}

/// NAV_WAYPOINT: p1 hold s, p2 acceptance radius m, p4 heading deg.
fn waypoint(i: &WireItem) -> Result<Task, ItemError> {
    let [p1, p2, _, p4] = i.params;
    Ok(Task::Waypoint {
        place: place(i)?,
        hold_s: seconds(p1, R::MAV_MISSION_INVALID_PARAM1)?,
        radius_m: (p2.is_finite() && p2 > 0.0).then_some(p2 as f64),
        heading: p4.is_finite().then(|| (p4 as f64).to_radians()),
    })
}

/// NAV_LOITER_TIME: p1 s.
fn loiter_time(i: &WireItem) -> Result<Task, ItemError> {
    Ok(Task::LoiterTime {
        place: place(i)?,
        seconds: seconds(i.params[0], R::MAV_MISSION_INVALID_PARAM1)?,
    })
}

/// CONDITION_YAW: p1 angle deg, p3 direction, p4 1 = relative.
fn yaw(i: &WireItem) -> Result<Task, ItemError> {
    let [p1, _, p3, p4] = i.params;
    Ok(Task::Yaw {
        angle: finite(p1, R::MAV_MISSION_INVALID_PARAM1, "angle")?.to_radians(),
        direction: if p3 < 0.0 { -1.0 } else { 1.0 },
        relative: p4 != 0.0,
    })
}

/// DO_JUMP: p1 the item to jump to, p2 how often (−1 for ever).
fn jump(i: &WireItem, count: u16) -> Result<Task, ItemError> {
    let [p1, p2, _, _] = i.params;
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
    Ok(Task::Jump {
        to: to as u16,
        repeat: repeat as i32,
    })
}

/// DO_CHANGE_SPEED: p2 m/s (WPNAV_SPEED's range).
fn change_speed(i: &WireItem) -> Result<Task, ItemError> {
    let speed = finite(i.params[1], R::MAV_MISSION_INVALID_PARAM2, "speed")?;
    if !(0.0..=50.0).contains(&speed) {
        return Err(refuse(
            R::MAV_MISSION_INVALID_PARAM2,
            format!("speed {speed} m/s"),
        ));
    }
    Ok(Task::ChangeSpeed { speed })
}

/// DO_SET_HOME: p1 1 = here, else the item's place (above sea level).
fn set_home(i: &WireItem) -> Result<Task, ItemError> {
    if i.params[0] == 1.0 {
        return Ok(Task::SetHome { at: None });
    }
    let p = place(i)?;
    let Some((lat_deg, lon_deg)) = p.lat_lon else {
        return Err(refuse(R::MAV_MISSION_INVALID_PARAM5_X, "home at 0, 0"));
    };
    let Altitude::Amsl(alt_m) = p.altitude else {
        return Err(refuse(
            R::MAV_MISSION_UNSUPPORTED_FRAME,
            "home needs an altitude above sea level (frame 0 or 5)",
        ));
    };
    Ok(Task::SetHome {
        at: Some(GeoPoint {
            lat_deg,
            lon_deg,
            alt_m,
        }),
    })
}

/// DO_SET_SERVO: p1 output 1–16, p2 PWM µs.
fn set_servo(i: &WireItem) -> Result<Task, ItemError> {
    let [p1, p2, _, _] = i.params;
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
    Ok(Task::SetServo {
        channel: channel as u16,
        pwm: pwm as u16,
    })
}

/// DO_ARM_LAUNCHER: p1 1 arm, 0 safe.
fn arm_launcher(i: &WireItem) -> Result<Task, ItemError> {
    let p1 = i.params[0];
    if p1 != 0.0 && p1 != 1.0 {
        return Err(refuse(
            R::MAV_MISSION_INVALID_PARAM1,
            format!("arm {p1} (1 or 0)"),
        ));
    }
    Ok(Task::ArmLauncher { on: p1 == 1.0 })
}

/// DO_FIRE_ROCKET: p1 0, the next loaded tube.
fn fire_rocket(i: &WireItem) -> Result<Task, ItemError> {
    let p1 = i.params[0];
    if p1 != 0.0 {
        return Err(refuse(
            R::MAV_MISSION_INVALID_PARAM1,
            format!("tube {p1} (only 0, the next loaded)"),
        ));
    }
    Ok(Task::FireRocket)
}
