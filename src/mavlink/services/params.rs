//! The parameter microservice: PARAM_VALUE for reads and the full list, PARAM_SET checked and
//! applied live (a refusal re-sends the current value with a STATUSTEXT saying why), and the
//! values that changed by other means announced. The parameters themselves are the vehicle's.

use crate::mavlink::dialect::*;
use crate::mavlink::outbox::{LinkId, Outbox};
use crate::params::PARAMS;
use crate::sim::SimVehicle;
use crate::vehicle::Severity;

/// PARAM_REQUEST_LIST: every parameter to `link`.
pub fn request_list(link: LinkId, v: &SimVehicle, out: &mut Outbox) {
    for i in 0..PARAMS.len() {
        out.send(link, param_value(i, v));
    }
}

/// PARAM_REQUEST_READ: by index, or by name when the index is negative.
pub fn request_read(link: LinkId, p: &PARAM_REQUEST_READ_DATA, v: &SimVehicle, out: &mut Outbox) {
    let name = char_array_str(p.param_id.as_slice());
    let index = if p.param_index >= 0 {
        Some(p.param_index as usize).filter(|i| *i < PARAMS.len())
    } else {
        crate::params::index_of_mav_name(&name)
    };
    match index {
        Some(i) => out.send(link, param_value(i, v)),
        None => out.text(
            Severity::Warning,
            format!("Param {name} (#{}) not found", p.param_index),
        ),
    }
}

/// PARAM_SET: the value now in force to every link (the current one, on a refusal), then the
/// reason for a refusal.
pub fn set(p: &PARAM_SET_DATA, v: &mut SimVehicle, out: &mut Outbox) {
    let name = char_array_str(p.param_id.as_slice());
    let Some(index) = crate::params::index_of_mav_name(&name) else {
        out.text(Severity::Warning, format!("Param set: {name} not found"));
        return;
    };
    let def = &PARAMS[index];
    let value = p.param_value as f64 / def.mav_scale;
    // A float32 round trip must not count as a change: keep the stored value if it matches.
    let current = v.params().value(index);
    let unchanged = (current * def.mav_scale) as f32 == p.param_value;
    // Set even when unchanged: setting LNCH_ROUNDS to what it was still reloads.
    let result = v.set_param(index, if unchanged { current } else { value });
    out.broadcast(param_value(index, v));
    match result {
        Err(reason) => out.text(
            Severity::Warning,
            format!("{name} {}: {reason}", p.param_value),
        ),
        Ok(()) => {
            // A renamed parameter's other name changed with it.
            if let Some((other, _)) = crate::params::linked(index, 0.0) {
                out.broadcast(param_value(other, v));
            }
        }
    }
}

/// Parameters changed other than by PARAM_SET (a training task's events), to every link.
pub fn announce_changes(v: &mut SimVehicle, out: &mut Outbox) {
    for index in v.take_param_announcements() {
        out.broadcast(param_value(index, v));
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
