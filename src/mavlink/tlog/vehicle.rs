//! Which system in a tlog is the vehicle, and what its HEARTBEAT says it is.

use super::records::Records;
use crate::mavlink::dialect::{HEARTBEAT_DATA, MavAutopilot, MavMessage, MavType};
use crate::mavlink::identity::AUTOPILOT_COMPONENT;

/// The vehicle's (sysid, compid): the first system whose autopilot component sends a HEARTBEAT
/// that is not a GCS's; failing that, any component's such HEARTBEAT; failing that, the first
/// autopilot component (not sysid 255) sending a position or attitude. It takes a pass of its
/// own because telemetry may come before the first HEARTBEAT; the pass stops at the answer.
pub(super) fn identify_vehicle(bytes: &[u8]) -> Option<(u8, u8)> {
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

/// The vehicle's name from its HEARTBEAT: ArduPilot's firmware by frame type, PX4, or the
/// autopilot's MAVLink name.
pub(super) fn autopilot_name(autopilot: MavAutopilot, mavtype: MavType) -> String {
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

pub(super) fn is_copter(mavtype: MavType) -> bool {
    format!("{mavtype:?}").ends_with("ROTOR")
        || matches!(
            mavtype,
            MavType::MAV_TYPE_TRICOPTER | MavType::MAV_TYPE_COAXIAL | MavType::MAV_TYPE_HELICOPTER
        )
}
