//! The ground station's pilot: its HEARTBEAT (the GCS failsafe's input), MANUAL_CONTROL and RC
//! override, each obeyed only from SYSID_MYGCS and turned into RC channels as ArduPilot's
//! GCS_MAVLINK does (the vehicle reads its sticks and flight-mode switch from them), and the
//! switch's moves turned into modes (FLTMODE1-6 hold ArduCopter's numbers).

use crate::mavlink::dialect::{
    HEARTBEAT_DATA, MANUAL_CONTROL_DATA, MavType, RC_CHANNELS_OVERRIDE_DATA,
};
use crate::mavlink::identity::mode_from_arducopter_number;
use crate::mavlink::outbox::{Outbox, Peer};
use crate::params::RcConfig;
use crate::sim::SimVehicle;
use crate::vehicle::{Override, Severity, manual_control_pwm};

#[derive(Clone, Debug, Default)]
pub struct SticksService;

impl SticksService {
    /// A GCS HEARTBEAT from SYSID_MYGCS keeps the GCS failsafe away.
    pub fn heartbeat(&mut self, peer: Peer, h: &HEARTBEAT_DATA, v: &mut SimVehicle) {
        if peer.system == v.config().pilot.gcs_sysid && h.mavtype == MavType::MAV_TYPE_GCS {
            let now = v.time();
            v.autopilot_mut().gcs_heard(now);
        }
    }

    /// MANUAL_CONTROL addressed to this system.
    pub fn manual_control(
        &mut self,
        peer: Peer,
        m: &MANUAL_CONTROL_DATA,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        if !from_pilot(peer, "Manual control", v, out) {
            return;
        }
        // ArduPilot ignores a negative thrust (documented as invalid), heartbeat and all.
        if m.z < 0 {
            return;
        }
        let now = v.time();
        v.autopilot_mut().gcs_heard(now);
        let overrides = from_manual_control(m, &v.config().rc);
        if let Err(r) = v.rc_override(&overrides, now) {
            out.text(Severity::Warning, r.0);
        }
    }

    /// RC_CHANNELS_OVERRIDE addressed to us.
    pub fn rc_override(
        &mut self,
        peer: Peer,
        r: &RC_CHANNELS_OVERRIDE_DATA,
        v: &mut SimVehicle,
        out: &mut Outbox,
    ) {
        if !from_pilot(peer, "RC override", v, out) {
            return;
        }
        let now = v.time();
        if let Err(r) = v.rc_override(&from_rc_override(r), now) {
            out.text(Severity::Warning, r.0);
        }
    }

    /// The flight-mode switch moved: FLTMODE1-6's mode for its position, as ArduCopter's
    /// mode_switch_changed sets it ("No such mode" for a number this vehicle lacks).
    pub fn poll(&mut self, v: &mut SimVehicle, out: &mut Outbox) {
        let Some((_, number)) = v.autopilot_mut().take_mode_switch() else {
            return;
        };
        let Some(mode) = mode_from_arducopter_number(u32::from(number)) else {
            out.text(Severity::Warning, format!("No such mode {number}"));
            return;
        };
        let (estimate, landed) = (v.estimate(), v.is_landed());
        if let Err(r) = v.autopilot_mut().set_mode(mode, &estimate, landed) {
            out.text(Severity::Warning, r.0);
        }
    }
}

/// Whether `peer` is the pilot's GCS (SYSID_MYGCS); if not, says that `what` was ignored.
fn from_pilot(peer: Peer, what: &str, v: &SimVehicle, out: &mut Outbox) -> bool {
    if peer.system == v.config().pilot.gcs_sysid {
        return true;
    }
    out.text(
        Severity::Warning,
        format!("{what} from system {} ignored (SYSID_MYGCS)", peer.system),
    );
    false
}

/// MANUAL_CONTROL as ArduCopter takes it (GCS_MAVLINK_Copter::handle_manual_control_axes):
/// y roll, x pitch (negated: forward is low PWM), r yaw, each ±1000, and z throttle 0..1000,
/// each as an override of its RCMAP channel scaled to the channel's MIN-MAX; INT16_MAX
/// releases the channel.
fn from_manual_control(m: &MANUAL_CONTROL_DATA, rc: &RcConfig) -> [Override; 18] {
    let mut out = [Override::Leave; 18];
    for (number, value, offset, scaler, negate) in [
        (rc.roll, m.y, 1000, 2000, false),
        (rc.pitch, m.x, 1000, 2000, true),
        (rc.throttle, m.z, 0, 1000, false),
        (rc.yaw, m.r, 1000, 2000, false),
    ] {
        if let (Some(slot), Some(c)) = (
            usize::from(number)
                .checked_sub(1)
                .and_then(|i| out.get_mut(i)),
            rc.channel(number),
        ) {
            *slot = manual_control_pwm(value, offset, scaler, negate, c);
        }
    }
    out
}

/// RC_CHANNELS_OVERRIDE as ArduPilot reads it: on channels 1-8 UINT16_MAX leaves a channel
/// and 0 releases it; on 9-18 0 and UINT16_MAX leave it and UINT16_MAX − 1 releases it.
fn from_rc_override(r: &RC_CHANNELS_OVERRIDE_DATA) -> [Override; 18] {
    let raw = [
        r.chan1_raw,
        r.chan2_raw,
        r.chan3_raw,
        r.chan4_raw,
        r.chan5_raw,
        r.chan6_raw,
        r.chan7_raw,
        r.chan8_raw,
        r.chan9_raw,
        r.chan10_raw,
        r.chan11_raw,
        r.chan12_raw,
        r.chan13_raw,
        r.chan14_raw,
        r.chan15_raw,
        r.chan16_raw,
        r.chan17_raw,
        r.chan18_raw,
    ];
    std::array::from_fn(|i| match (i < 8, raw[i]) {
        (_, u16::MAX) => Override::Leave,
        (true, 0) => Override::Release,
        (false, 0) => Override::Leave,
        (false, 0xFFFE) => Override::Release,
        (_, pwm) => Override::Set(pwm),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rc_override_fields_mean_what_ardupilot_reads() {
        let r = RC_CHANNELS_OVERRIDE_DATA {
            chan1_raw: 1600,
            chan2_raw: 0,
            chan3_raw: u16::MAX,
            chan9_raw: 0,
            chan10_raw: 0xFFFE,
            chan11_raw: 1900,
            chan12_raw: u16::MAX,
            ..Default::default()
        };
        let o = from_rc_override(&r);
        assert_eq!(o[0], Override::Set(1600));
        assert_eq!(o[1], Override::Release);
        assert_eq!(o[2], Override::Leave);
        assert_eq!(o[3], Override::Release); // 0 on channels 1-8
        assert_eq!(o[8], Override::Leave); // 0 on channels 9-18
        assert_eq!(o[9], Override::Release);
        assert_eq!(o[10], Override::Set(1900));
        assert_eq!(o[11], Override::Leave);
    }
}
