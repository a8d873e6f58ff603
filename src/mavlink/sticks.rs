//! The pilot's sticks as they arrive on the wire, in ArduCopter's reading, turned into the
//! vehicle's `Sticks`.

use crate::mavlink::dialect::{MANUAL_CONTROL_DATA, RC_CHANNELS_OVERRIDE_DATA};
use crate::vehicle::Sticks;

/// MANUAL_CONTROL: x pitch (+ forward), y roll (+ right), z throttle 0..1000, r yaw
/// (+ clockwise), each ±1000; INT16_MAX leaves an axis centred. None: ignored (z < 0, as
/// ArduCopter ignores it).
pub fn from_manual_control(m: &MANUAL_CONTROL_DATA) -> Option<Sticks> {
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
pub struct RcOverride([u16; 4]);

impl RcOverride {
    /// Applies an override (0 releases a channel, UINT16_MAX leaves it as it was). None when
    /// every channel is released.
    pub fn apply(&mut self, r: &RC_CHANNELS_OVERRIDE_DATA) -> Option<Sticks> {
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
