//! The ground station's pilot: its HEARTBEAT (the GCS failsafe's input), MANUAL_CONTROL and RC
//! override, each obeyed only from SYSID_MYGCS, and the sticks as they arrive on the wire, in
//! ArduCopter's reading, turned into the vehicle's `Sticks`.

use crate::mavlink::dialect::{
    HEARTBEAT_DATA, MANUAL_CONTROL_DATA, MavType, RC_CHANNELS_OVERRIDE_DATA,
};
use crate::mavlink::outbox::{Outbox, Peer};
use crate::sim::SimVehicle;
use crate::vehicle::{Severity, Sticks};

#[derive(Clone, Debug, Default)]
pub struct SticksService {
    /// RC_CHANNELS_OVERRIDE's channels so far.
    rc_override: RcOverride,
}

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
        if let Some(sticks) = from_manual_control(m) {
            let now = v.time();
            v.autopilot_mut().gcs_heard(now);
            if let Err(r) = v.set_sticks(sticks, now) {
                out.text(Severity::Warning, r.0);
            }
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
        if let Some(sticks) = self.rc_override.apply(r)
            && let Err(r) = v.set_sticks(sticks, now)
        {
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

/// MANUAL_CONTROL: x pitch (+ forward), y roll (+ right), z throttle 0..1000, r yaw
/// (+ clockwise), each ±1000; INT16_MAX leaves an axis centred. None: ignored (z < 0, as
/// ArduCopter ignores it).
fn from_manual_control(m: &MANUAL_CONTROL_DATA) -> Option<Sticks> {
    if m.z < 0 {
        return None;
    }
    let axis = |a: i16| {
        if a == i16::MAX {
            0.0
        } else {
            f64::from(a) / 1000.0
        }
    };
    Some(Sticks {
        forward: axis(m.x),
        right: axis(m.y),
        throttle: if m.z == i16::MAX {
            0.5
        } else {
            f64::from(m.z) / 1000.0
        },
        yaw: axis(m.r),
    })
}

/// RC_CHANNELS_OVERRIDE's channels 1-4 (roll, pitch, throttle, yaw: RCMAP's defaults), µs;
/// 0 is a released channel.
#[derive(Clone, Copy, Debug, Default)]
struct RcOverride([u16; 4]);

impl RcOverride {
    /// Applies an override (0 releases a channel, UINT16_MAX leaves it as it was). None when
    /// every channel is released.
    fn apply(&mut self, r: &RC_CHANNELS_OVERRIDE_DATA) -> Option<Sticks> {
        let given = [r.chan1_raw, r.chan2_raw, r.chan3_raw, r.chan4_raw];
        for (slot, value) in self.0.iter_mut().zip(given) {
            if value != u16::MAX {
                *slot = value;
            }
        }
        if self.0.iter().all(|&c| c == 0) {
            return None;
        }
        let pwm = |v: u16, released: f64| {
            if v == 0 {
                released
            } else {
                (f64::from(v.clamp(1000, 2000)) - 1500.0) / 500.0
            }
        };
        let [roll, pitch, throttle, yaw] = self.0;
        Some(Sticks {
            forward: -pwm(pitch, 0.0), // low PWM on the pitch channel is stick forward
            right: pwm(roll, 0.0),
            throttle: (pwm(throttle, -1.0) + 1.0) / 2.0,
            yaw: pwm(yaw, 0.0),
        })
    }
}
