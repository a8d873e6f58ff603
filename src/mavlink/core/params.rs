//! The parameter microservice: PARAM_VALUE for reads and the full list, PARAM_SET checked and
//! applied live (a refusal re-sends the current value with a STATUSTEXT saying why).

use super::*;

impl MavlinkVehicle {
    pub(super) fn send_param(&mut self, link: LinkId, index: usize, v: &SimVehicle) {
        let msg = param_value(index, v);
        let sysid = v.autopilot().sysid();
        self.send(link, sysid, &msg);
    }

    pub(super) fn param_set(&mut self, p: &PARAM_SET_DATA, v: &mut SimVehicle) {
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
        // The value now in force first (the current one, on a refusal), then the reason.
        let msg = param_value(index, v);
        self.broadcast(sysid, &msg);
        match result {
            Err(reason) => self.status_text(
                sysid,
                Severity::Warning,
                &format!("{name} {}: {reason}", p.param_value),
            ),
            Ok(()) => {
                // A renamed parameter's other name changed with it.
                if let Some((other, _)) = crate::params::linked(index, 0.0) {
                    let msg = param_value(other, v);
                    self.broadcast(sysid, &msg);
                }
            }
        }
    }
}

pub(super) fn param_value(index: usize, v: &SimVehicle) -> MavMessage {
    let def = &PARAMS[index];
    MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
        param_value: (v.params().value(index) * def.mav_scale) as f32,
        param_count: PARAMS.len() as u16,
        param_index: index as u16,
        param_id: def.mav_name.into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    })
}

pub(super) fn char_array_str(bytes: &[u8]) -> String {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    String::from_utf8_lossy(&bytes[..end]).into_owned()
}
