//! The radio as ArduCopter reads it, sans-IO: sixteen channels set by a ground station's RC
//! override (or its joystick, which ArduPilot turns into overrides of the stick channels),
//! each forgotten RC_OVERRIDE_TIME after it was last set; the sticks read from the RCMAP
//! channels against their calibration (RCn_MIN/TRIM/MAX/REVERSED/DZ, RC_Channel's arithmetic);
//! and the six-position flight-mode switch on FLTMODE_CH, which counts a position once it has
//! been held for 200 ms (RC_Channel's debouncing).

use super::Sticks;
use crate::params::{RC_CHANNELS, RcChannelConfig, RcConfig};
use crate::time::SimTime;

/// How long a switch position must be held before it counts (SWITCH_DEBOUNCE_TIME_MS).
const SWITCH_DEBOUNCE_US: u64 = 200_000;
/// Pulses at or beyond these are not a switch position (RC_MIN_LIMIT_PWM, RC_MAX_LIMIT_PWM).
const SWITCH_PWM_LIMITS: (u16, u16) = (800, 2200);
/// Full stick on an angle channel, in ArduPilot's units (centidegrees of ROLL_PITCH_YAW_INPUT_MAX).
const ANGLE_FULL: f64 = 4500.0;
/// Full throttle on the range channel (control_in's high_in).
const RANGE_FULL: f64 = 1000.0;

/// What one message does to one channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Override {
    /// The message leaves the channel as it was.
    Leave,
    /// The channel goes back to the radio (there is none: it has no value).
    Release,
    /// The channel reads this PWM, µs.
    Set(u16),
}

/// The channels a ground station has set, and when.
#[derive(Clone, Copy, Debug, Default)]
pub struct RcInput {
    pwm: [u16; RC_CHANNELS],
    set_at: [Option<SimTime>; RC_CHANNELS],
}

impl RcInput {
    /// An override message's channels (the first sixteen; ArduPilot has no more).
    pub fn apply(&mut self, overrides: &[Override], now: SimTime) {
        for (i, o) in overrides.iter().take(RC_CHANNELS).enumerate() {
            match *o {
                Override::Leave => {}
                Override::Release => self.set_at[i] = None,
                Override::Set(pwm) => {
                    self.pwm[i] = pwm;
                    self.set_at[i] = Some(now);
                }
            }
        }
    }

    /// Channel `number`'s PWM (1-based), if an override set it within `timeout_s`.
    pub fn pwm(&self, number: u8, now: SimTime, timeout_s: f64) -> Option<u16> {
        let i = usize::from(number).checked_sub(1)?;
        let at = (*self.set_at.get(i)?)?;
        (now.micros_since(at) as f64 <= timeout_s * 1e6).then_some(self.pwm[i])
    }

    /// Every channel's PWM, 0 where none is heard (RC_CHANNELS, RCIN).
    pub fn all(&self, now: SimTime, timeout_s: f64) -> [u16; RC_CHANNELS] {
        std::array::from_fn(|i| self.pwm(i as u8 + 1, now, timeout_s).unwrap_or(0))
    }
}

/// An angle channel (roll, pitch, yaw) in [−1, 1]: RC_Channel::pwm_to_angle_dz_trim with the
/// channel's own dead band, the PWM held within [MIN, MAX].
pub fn angle(pwm: u16, c: &RcChannelConfig) -> f64 {
    let (min, max, trim, dz) = (
        f64::from(c.min),
        f64::from(c.max),
        f64::from(c.trim),
        f64::from(c.dead_zone),
    );
    let (high, low) = (trim + dz, trim - dz);
    let r = f64::from(pwm).clamp(min.min(max), max.max(min));
    let sign = if c.reversed { -1.0 } else { 1.0 };
    // Integer arithmetic in ArduPilot; the fraction is the same reading without its rounding.
    let centideg = if r > high && max != high {
        ANGLE_FULL * (r - high) / (max - high)
    } else if r < low && low != min {
        ANGLE_FULL * (r - low) / (low - min)
    } else {
        0.0
    };
    (sign * centideg / ANGLE_FULL).clamp(-1.0, 1.0)
}

/// The throttle channel in [0, 1]: RC_Channel::pwm_to_range_dz, the dead band above MIN.
pub fn range(pwm: u16, c: &RcChannelConfig) -> f64 {
    let (min, max) = (f64::from(c.min), f64::from(c.max));
    let mut r = f64::from(pwm).clamp(min.min(max), max.max(min));
    if c.reversed {
        r = max - (r - min);
    }
    let low = min + f64::from(c.dead_zone);
    if r > low && max != low {
        (RANGE_FULL * (r - low) / (max - low) / RANGE_FULL).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// The throttle stick in [0, 1] with mid-stick (halfway between MIN and MAX) at 0.5, as
/// ArduCopter scales it around get_throttle_mid (the dead band moves the middle of `range`).
pub fn throttle(pwm: u16, c: &RcChannelConfig) -> f64 {
    let x = range(pwm, c);
    let mid = range(((u32::from(c.min) + u32::from(c.max)) / 2) as u16, c);
    if mid <= 0.0 || mid >= 1.0 {
        return x;
    }
    if x < mid {
        0.5 * x / mid
    } else {
        0.5 + 0.5 * (x - mid) / (1.0 - mid)
    }
}

/// The sticks on the RCMAP channels, if any of them is heard (a channel not heard reads as
/// centred, the throttle as low).
pub fn sticks(input: &RcInput, rc: &RcConfig, now: SimTime, timeout_s: f64) -> Option<Sticks> {
    let read = |number: u8| Some((input.pwm(number, now, timeout_s)?, rc.channel(number)?));
    let (roll, pitch, throttle, yaw) = (
        read(rc.roll),
        read(rc.pitch),
        read(rc.throttle),
        read(rc.yaw),
    );
    if roll.is_none() && pitch.is_none() && throttle.is_none() && yaw.is_none() {
        return None;
    }
    let angle_of = |ch: Option<(u16, &RcChannelConfig)>| ch.map_or(0.0, |(p, c)| angle(p, c));
    Some(Sticks {
        // Low PWM on the pitch channel is the stick pushed forward (nose down).
        forward: -angle_of(pitch),
        right: angle_of(roll),
        throttle: throttle.map_or(0.0, |(p, c)| self::throttle(p, c)),
        yaw: angle_of(yaw),
    })
}

/// A MANUAL_CONTROL axis as the PWM ArduPilot overrides its channel with
/// (GCS_MAVLINK::manual_override): `value + offset` over `scaler` of the channel's MIN-MAX,
/// negated first on a reversed axis (pitch). INT16_MAX (no value) releases the channel.
pub fn manual_control_pwm(
    value: i16,
    offset: i32,
    scaler: i32,
    negate: bool,
    c: &RcChannelConfig,
) -> Override {
    if value == i16::MAX {
        return Override::Release;
    }
    let v = if negate {
        -i32::from(value)
    } else {
        i32::from(value)
    };
    let (min, max) = (i32::from(c.min), i32::from(c.max));
    let pwm = min + (max - min) * (v + offset) / scaler.max(1);
    Override::Set(pwm.clamp(0, i32::from(u16::MAX - 1)) as u16)
}

/// The flight-mode switch: six positions by PWM, each counted once held for 200 ms.
#[derive(Clone, Copy, Debug, Default)]
pub struct ModeSwitch {
    /// The position last counted.
    current: Option<u8>,
    /// The position being held, and since when.
    held: Option<(u8, SimTime)>,
}

impl ModeSwitch {
    /// The switch's position (0-5) for a pulse, as RC_Channel::read_6pos_switch bands it.
    pub fn position(pwm: u16) -> Option<u8> {
        let (low, high) = SWITCH_PWM_LIMITS;
        if pwm <= low || pwm >= high {
            return None;
        }
        Some(match pwm {
            ..1231 => 0,
            1231..1361 => 1,
            1361..1491 => 2,
            1491..1621 => 3,
            1621..1750 => 4,
            _ => 5,
        })
    }

    /// The channel read now (None: not heard). Returns a position when it has just been held
    /// long enough to count as a change (also the first position heard after none).
    pub fn update(&mut self, pwm: Option<u16>, now: SimTime) -> Option<u8> {
        let position = pwm.and_then(Self::position)?;
        if self.current == Some(position) {
            self.held = None;
            return None;
        }
        match self.held {
            Some((p, since)) if p == position => {
                if now.micros_since(since) >= SWITCH_DEBOUNCE_US {
                    self.current = Some(position);
                    self.held = None;
                    return Some(position);
                }
            }
            _ => self.held = Some((position, now)),
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel(min: u16, trim: u16, max: u16, dz: u16) -> RcChannelConfig {
        RcChannelConfig {
            min,
            trim,
            max,
            reversed: false,
            dead_zone: dz,
        }
    }

    #[test]
    fn sticks_are_read_as_rc_channel_reads_them() {
        let c = channel(1000, 1500, 2000, 20);
        assert_eq!(angle(1500, &c), 0.0);
        assert_eq!(angle(1520, &c), 0.0); // inside the dead band
        assert_eq!(angle(2000, &c), 1.0);
        assert_eq!(angle(2100, &c), 1.0); // held within MIN-MAX
        assert_eq!(angle(1000, &c), -1.0);
        assert!((angle(1760, &c) - 240.0 / 480.0).abs() < 1e-12);
        let reversed = RcChannelConfig {
            reversed: true,
            ..c
        };
        assert_eq!(angle(2000, &reversed), -1.0);
        let t = channel(1000, 1500, 2000, 30);
        assert_eq!(range(1000, &t), 0.0);
        assert_eq!(range(1030, &t), 0.0);
        assert!((range(1515, &t) - 485.0 / 970.0).abs() < 1e-12);
        assert_eq!(range(2000, &t), 1.0);
        // The throttle stick reads mid-PWM as half, whatever the dead band.
        assert_eq!(throttle(1500, &t), 0.5);
        assert_eq!((throttle(1000, &t), throttle(2000, &t)), (0.0, 1.0));
        assert!((throttle(1265, &t) - 0.5 * (235.0 / 970.0) / (470.0 / 970.0)).abs() < 1e-12);
        // A calibration with no room on one side reads zero there, never a division by zero.
        let flat = channel(1500, 1500, 1500, 0);
        assert_eq!(angle(1900, &flat), 0.0);
        assert_eq!(range(1900, &flat), 0.0);
    }

    #[test]
    fn manual_control_becomes_pwm_on_the_channels_range() {
        let c = channel(1000, 1500, 2000, 20);
        assert_eq!(
            manual_control_pwm(1000, 1000, 2000, false, &c),
            Override::Set(2000)
        );
        assert_eq!(
            manual_control_pwm(0, 1000, 2000, false, &c),
            Override::Set(1500)
        );
        assert_eq!(
            manual_control_pwm(1000, 1000, 2000, true, &c),
            Override::Set(1000)
        );
        assert_eq!(
            manual_control_pwm(500, 0, 1000, false, &c),
            Override::Set(1500)
        );
        assert_eq!(
            manual_control_pwm(i16::MAX, 0, 1000, false, &c),
            Override::Release
        );
        // Out of the axis's range still gives a pulse, never a panic.
        assert_eq!(
            manual_control_pwm(i16::MIN, 1000, 2000, false, &c),
            Override::Set(0)
        );
    }

    #[test]
    fn a_switch_position_counts_after_200_ms() {
        let t = |ms: u64| SimTime::from_micros(ms * 1000);
        let mut s = ModeSwitch::default();
        assert_eq!(s.update(Some(1100), t(0)), None);
        assert_eq!(s.update(Some(1100), t(199)), None);
        assert_eq!(s.update(Some(1100), t(200)), Some(0));
        assert_eq!(s.update(Some(1100), t(300)), None); // already counted
        // A flick through another position that is not held does not count.
        assert_eq!(s.update(Some(1800), t(400)), None);
        assert_eq!(s.update(Some(1100), t(450)), None);
        assert_eq!(s.update(Some(1800), t(500)), None);
        assert_eq!(s.update(Some(1800), t(699)), None);
        assert_eq!(s.update(Some(1800), t(700)), Some(5));
        // Nothing heard, or a pulse no switch gives, changes nothing.
        assert_eq!(s.update(None, t(1000)), None);
        assert_eq!(s.update(Some(2200), t(2000)), None);
        let bands = [
            (1230, 0),
            (1231, 1),
            (1360, 1),
            (1361, 2),
            (1490, 2),
            (1491, 3),
        ];
        for (pwm, pos) in bands
            .into_iter()
            .chain([(1620, 3), (1621, 4), (1749, 4), (1750, 5)])
        {
            assert_eq!(ModeSwitch::position(pwm), Some(pos), "{pwm}");
        }
        assert_eq!(ModeSwitch::position(800), None);
    }

    #[test]
    fn an_override_is_forgotten_after_the_timeout_or_on_release() {
        let mut input = RcInput::default();
        let t0 = SimTime::from_micros(0);
        let mut o = [Override::Leave; 18];
        o[4] = Override::Set(1800);
        input.apply(&o, t0);
        assert_eq!(
            input.pwm(5, SimTime::from_micros(3_000_000), 3.0),
            Some(1800)
        );
        assert_eq!(input.pwm(5, SimTime::from_micros(3_000_001), 3.0), None);
        assert_eq!(input.pwm(17, t0, 3.0), None);
        assert_eq!(input.pwm(0, t0, 3.0), None);
        o[4] = Override::Release;
        input.apply(&o, t0);
        assert_eq!(input.pwm(5, t0, 3.0), None);
        assert_eq!(input.all(t0, 3.0), [0; RC_CHANNELS]);
    }
}
