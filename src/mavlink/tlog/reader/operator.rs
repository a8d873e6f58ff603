//! The operator's frames: the instructor's live SIM_* changes and failures injected.

use std::collections::BTreeMap;

use super::{Reader, SAME_EVENT_S};
use crate::mavlink::codec::Frame;
use crate::mavlink::dialect::{MavCmd, MavMessage, PARAM_SET_DATA};
use crate::mavlink::tlog::text::{char_array_text, f32_decimal};
use crate::vocab::EventKind;

impl Reader {
    pub(super) fn operator_frame(&mut self, f: &Frame) {
        let vehicle = self.vehicle;
        let to_vehicle = |target: u8| match vehicle {
            Some((sysid, _)) => target == sysid || target == 0,
            None => true,
        };
        match &f.message {
            Some(MavMessage::PARAM_SET(p)) if to_vehicle(p.target_system) => self.param_set(p),
            Some(MavMessage::COMMAND_LONG(c))
                if c.command == MavCmd::MAV_CMD_INJECT_FAILURE && to_vehicle(c.target_system) =>
            {
                self.inject_failure(c.param1, c.param2, c.param3);
            }
            Some(MavMessage::COMMAND_INT(c))
                if c.command == MavCmd::MAV_CMD_INJECT_FAILURE && to_vehicle(c.target_system) =>
            {
                self.inject_failure(c.param1, c.param2, c.param3);
            }
            _ => {}
        }
    }

    /// A SIM_* PARAM_SET: the instructor changing the simulation live (as the recorder writes
    /// it). A GCS resends one until it hears the PARAM_VALUE: that is not a second change.
    pub(super) fn param_set(&mut self, p: &PARAM_SET_DATA) {
        let name = char_array_text(p.param_id.as_slice());
        let value = f32_decimal(p.param_value);
        if !name.starts_with("SIM_") || !value.is_finite() {
            return;
        }
        let t = self.t_s;
        let resent = self
            .params_set
            .get(&name)
            .is_some_and(|&(v, at)| v == value && t - at <= SAME_EVENT_S);
        self.params_set.insert(name.clone(), (value, t));
        if !resent {
            let text = format!("{name} = {}", crate::params::format_number(value));
            let set = BTreeMap::from([(name, value)]);
            self.event(t, EventKind::InstructorLive, text, set);
        }
    }

    /// MAV_CMD_INJECT_FAILURE, applied as the vehicle applies it (`failure`): an event when the
    /// injected faults change, in the recorder's words. Retransmissions change nothing.
    pub(super) fn inject_failure(&mut self, unit: f32, kind: f32, instance: f32) {
        if let Ok((faults, _)) = crate::mavlink::failure::apply(unit, kind, instance, self.faults)
            && faults != self.faults
        {
            self.faults = faults;
            let text = format!("failures injected: {}", faults.describe());
            self.event(self.t_s, EventKind::InstructorLive, text, BTreeMap::new());
        }
    }
}
