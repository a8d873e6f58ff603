//! Guided targets from the wire: SET_POSITION_TARGET_LOCAL_NED / GLOBAL_INT with ArduCopter's
//! type-mask rules, the guided go-to of a MISSION_ITEM with current = 2, and global positions to
//! local NED (also for DO_REPOSITION). Stateless: the target is the autopilot's.

// The *_INT and BODY_NED frames are deprecated in the XML but still what QGroundControl and
// MAVProxy send.
#![allow(deprecated)]

use nalgebra::{Rotation3, Vector3};

use crate::control::YawTarget;
use crate::mavlink::dialect::*;
use crate::mavlink::outbox::Outbox;
use crate::sim::SimVehicle;
use crate::vehicle::{FlightMode, GeoPoint, Refusal, Severity};

type Mask = PositionTargetTypemask;

/// The three position bits of a type mask (all set: no position).
fn position_bits() -> Mask {
    Mask::POSITION_TARGET_TYPEMASK_X_IGNORE
        | Mask::POSITION_TARGET_TYPEMASK_Y_IGNORE
        | Mask::POSITION_TARGET_TYPEMASK_Z_IGNORE
}

/// The three velocity bits of a type mask (all set: no velocity).
fn velocity_bits() -> Mask {
    Mask::POSITION_TARGET_TYPEMASK_VX_IGNORE
        | Mask::POSITION_TARGET_TYPEMASK_VY_IGNORE
        | Mask::POSITION_TARGET_TYPEMASK_VZ_IGNORE
}

/// SET_POSITION_TARGET_LOCAL_NED; a refusal is said in a STATUSTEXT.
pub fn set_local_target(
    t: &SET_POSITION_TARGET_LOCAL_NED_DATA,
    v: &mut SimVehicle,
    out: &mut Outbox,
) {
    if let Err(r) = local_target(t, v) {
        out.text(Severity::Warning, r.0);
    }
}

/// SET_POSITION_TARGET_GLOBAL_INT; a refusal is said in a STATUSTEXT.
pub fn set_global_target(
    t: &SET_POSITION_TARGET_GLOBAL_INT_DATA,
    v: &mut SimVehicle,
    out: &mut Outbox,
) {
    if let Err(r) = global_target(t, v) {
        out.text(Severity::Warning, r.0);
    }
}

/// NED target for a global position in `frame` (lat/lon in degrees, altitude in m).
pub fn global_to_ned(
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
        MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT | MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT => {
            home_alt + alt
        }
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

/// A MISSION_ITEM with current = 2: go there, in GUIDED only.
pub fn go_to(
    frame: MavFrame,
    lat: f64,
    lon: f64,
    alt: f64,
    v: &mut SimVehicle,
) -> Result<(), Refusal> {
    if v.autopilot().mode() != FlightMode::Guided {
        return Err(Refusal("Guided go-to: not in GUIDED".into()));
    }
    let target = global_to_ned(frame, lat, lon, alt, v)?;
    let landed = v.is_landed();
    v.autopilot_mut().goto(target, None, landed)
}

fn local_target(t: &SET_POSITION_TARGET_LOCAL_NED_DATA, v: &mut SimVehicle) -> Result<(), Refusal> {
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
    apply_target(t.type_mask, pos, vel, t.yaw, t.yaw_rate, v)
}

fn global_target(
    t: &SET_POSITION_TARGET_GLOBAL_INT_DATA,
    v: &mut SimVehicle,
) -> Result<(), Refusal> {
    let pos = if t.type_mask.intersection(position_bits()).is_empty() {
        global_to_ned(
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
    apply_target(t.type_mask, pos, vel, t.yaw, t.yaw_rate, v)
}

/// Whether a type mask uses all three of `bits` (Some(true)), none (Some(false)), or only some
/// (None: refused, as ArduCopter refuses it).
fn uses_all(mask: Mask, bits: Mask) -> Option<bool> {
    let ignored = mask.intersection(bits);
    if ignored.is_empty() {
        Some(true)
    } else if ignored == bits {
        Some(false)
    } else {
        None
    }
}

/// Applies a position/velocity target with ArduCopter's type-mask rules.
fn apply_target(
    mask: Mask,
    pos: Vector3<f64>,
    vel: Vector3<f64>,
    yaw: f32,
    yaw_rate: f32,
    v: &mut SimVehicle,
) -> Result<(), Refusal> {
    let bits = mask.bits();
    let Some(use_pos) = uses_all(mask, position_bits()) else {
        return Err(Refusal(format!(
            "Position target: type mask {bits:#06x} ignores only part of the position"
        )));
    };
    let Some(use_vel) = uses_all(mask, velocity_bits()) else {
        return Err(Refusal(format!(
            "Position target: type mask {bits:#06x} ignores only part of the velocity"
        )));
    };
    if !use_pos && !use_vel {
        return Err(Refusal(format!(
            "Position target: type mask {bits:#06x} sets neither position nor velocity"
        )));
    }
    let heading = (!mask.contains(Mask::POSITION_TARGET_TYPEMASK_YAW_IGNORE)).then_some(yaw as f64);
    let rate =
        (!mask.contains(Mask::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE)).then_some(yaw_rate as f64);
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
