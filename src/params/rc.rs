//! The radio and the outputs as ArduCopter configures them: each RC channel's calibration
//! (RCn_MIN/TRIM/MAX/REVERSED/DZ), which channels the sticks are on (RCMAP_*), the flight-mode
//! switch (FLTMODE_CH, FLTMODE1-6) and the outputs' functions (SERVOn_FUNCTION).

use super::error::ParamError;
use super::registry::Key;
use super::set::{ParamSet, whole};

/// RC channels ArduPilot has (RC1_* … RC16_*), and outputs (SERVO1_* … SERVO16_*).
pub const RC_CHANNELS: usize = 16;

/// One RC channel's calibration, µs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RcChannelConfig {
    pub min: u16,
    pub trim: u16,
    pub max: u16,
    pub reversed: bool,
    /// Dead band around trim (around `min` on a throttle channel).
    pub dead_zone: u16,
}

/// The radio as the autopilot reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RcConfig {
    /// RC1 … RC16.
    pub channels: [RcChannelConfig; RC_CHANNELS],
    /// RCMAP_ROLL, _PITCH, _THROTTLE, _YAW: channel numbers, 1-based.
    pub roll: u8,
    pub pitch: u8,
    pub throttle: u8,
    pub yaw: u8,
    /// FLTMODE_CH: the flight-mode switch's channel, 1-based (0: none).
    pub mode_channel: u8,
    /// FLTMODE1-6: ArduCopter's mode numbers for the switch's six positions.
    pub flight_modes: [u8; 6],
}

impl RcConfig {
    /// Channel `number`'s calibration (1-based); None outside 1-16.
    pub fn channel(&self, number: u8) -> Option<&RcChannelConfig> {
        self.channels.get(usize::from(number).checked_sub(1)?)
    }
}

/// What each output carries: SERVOn_FUNCTION, ArduPilot's function numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OutputsConfig {
    pub functions: [i16; RC_CHANNELS],
}

impl OutputsConfig {
    /// Whether MAV_CMD_DO_SET_SERVO may drive output `number` (1-based): as ArduPilot's
    /// ServoRelayEvents allows it, on an output with no function (0), RC passthrough (1) or an
    /// RC input's passthrough (51-66, RCIN1-16).
    pub fn settable(&self, number: u16) -> bool {
        let Some(f) = usize::from(number)
            .checked_sub(1)
            .and_then(|i| self.functions.get(i))
        else {
            return false;
        };
        matches!(f, 0 | 1 | 51..=66)
    }
}

/// Each channel's keys: MIN, TRIM, MAX, REVERSED, DZ.
#[rustfmt::skip]
const CHANNEL_KEYS: [[Key; 5]; RC_CHANNELS] = [
    [Key::RC_CH1_MIN_US, Key::RC_CH1_TRIM_US, Key::RC_CH1_MAX_US, Key::RC_CH1_REVERSED, Key::RC_CH1_DZ_US],
    [Key::RC_CH2_MIN_US, Key::RC_CH2_TRIM_US, Key::RC_CH2_MAX_US, Key::RC_CH2_REVERSED, Key::RC_CH2_DZ_US],
    [Key::RC_CH3_MIN_US, Key::RC_CH3_TRIM_US, Key::RC_CH3_MAX_US, Key::RC_CH3_REVERSED, Key::RC_CH3_DZ_US],
    [Key::RC_CH4_MIN_US, Key::RC_CH4_TRIM_US, Key::RC_CH4_MAX_US, Key::RC_CH4_REVERSED, Key::RC_CH4_DZ_US],
    [Key::RC_CH5_MIN_US, Key::RC_CH5_TRIM_US, Key::RC_CH5_MAX_US, Key::RC_CH5_REVERSED, Key::RC_CH5_DZ_US],
    [Key::RC_CH6_MIN_US, Key::RC_CH6_TRIM_US, Key::RC_CH6_MAX_US, Key::RC_CH6_REVERSED, Key::RC_CH6_DZ_US],
    [Key::RC_CH7_MIN_US, Key::RC_CH7_TRIM_US, Key::RC_CH7_MAX_US, Key::RC_CH7_REVERSED, Key::RC_CH7_DZ_US],
    [Key::RC_CH8_MIN_US, Key::RC_CH8_TRIM_US, Key::RC_CH8_MAX_US, Key::RC_CH8_REVERSED, Key::RC_CH8_DZ_US],
    [Key::RC_CH9_MIN_US, Key::RC_CH9_TRIM_US, Key::RC_CH9_MAX_US, Key::RC_CH9_REVERSED, Key::RC_CH9_DZ_US],
    [Key::RC_CH10_MIN_US, Key::RC_CH10_TRIM_US, Key::RC_CH10_MAX_US, Key::RC_CH10_REVERSED, Key::RC_CH10_DZ_US],
    [Key::RC_CH11_MIN_US, Key::RC_CH11_TRIM_US, Key::RC_CH11_MAX_US, Key::RC_CH11_REVERSED, Key::RC_CH11_DZ_US],
    [Key::RC_CH12_MIN_US, Key::RC_CH12_TRIM_US, Key::RC_CH12_MAX_US, Key::RC_CH12_REVERSED, Key::RC_CH12_DZ_US],
    [Key::RC_CH13_MIN_US, Key::RC_CH13_TRIM_US, Key::RC_CH13_MAX_US, Key::RC_CH13_REVERSED, Key::RC_CH13_DZ_US],
    [Key::RC_CH14_MIN_US, Key::RC_CH14_TRIM_US, Key::RC_CH14_MAX_US, Key::RC_CH14_REVERSED, Key::RC_CH14_DZ_US],
    [Key::RC_CH15_MIN_US, Key::RC_CH15_TRIM_US, Key::RC_CH15_MAX_US, Key::RC_CH15_REVERSED, Key::RC_CH15_DZ_US],
    [Key::RC_CH16_MIN_US, Key::RC_CH16_TRIM_US, Key::RC_CH16_MAX_US, Key::RC_CH16_REVERSED, Key::RC_CH16_DZ_US],
];

const FLIGHT_MODE_KEYS: [Key; 6] = [
    Key::FLIGHT_MODES_MODE1,
    Key::FLIGHT_MODES_MODE2,
    Key::FLIGHT_MODES_MODE3,
    Key::FLIGHT_MODES_MODE4,
    Key::FLIGHT_MODES_MODE5,
    Key::FLIGHT_MODES_MODE6,
];

const FUNCTION_KEYS: [Key; RC_CHANNELS] = [
    Key::SERVO_OUT1_FUNCTION,
    Key::SERVO_OUT2_FUNCTION,
    Key::SERVO_OUT3_FUNCTION,
    Key::SERVO_OUT4_FUNCTION,
    Key::SERVO_OUT5_FUNCTION,
    Key::SERVO_OUT6_FUNCTION,
    Key::SERVO_OUT7_FUNCTION,
    Key::SERVO_OUT8_FUNCTION,
    Key::SERVO_OUT9_FUNCTION,
    Key::SERVO_OUT10_FUNCTION,
    Key::SERVO_OUT11_FUNCTION,
    Key::SERVO_OUT12_FUNCTION,
    Key::SERVO_OUT13_FUNCTION,
    Key::SERVO_OUT14_FUNCTION,
    Key::SERVO_OUT15_FUNCTION,
    Key::SERVO_OUT16_FUNCTION,
];

/// The radio's configuration: every value a whole number (the ranges are the registry's).
pub(super) fn rc_config(p: &ParamSet) -> Result<RcConfig, ParamError> {
    let mut channels = [RcChannelConfig {
        min: 0,
        trim: 0,
        max: 0,
        reversed: false,
        dead_zone: 0,
    }; RC_CHANNELS];
    for (c, [min, trim, max, reversed, dz]) in channels.iter_mut().zip(CHANNEL_KEYS) {
        *c = RcChannelConfig {
            min: whole(p, min)? as u16,
            trim: whole(p, trim)? as u16,
            max: whole(p, max)? as u16,
            reversed: whole(p, reversed)? != 0,
            dead_zone: whole(p, dz)? as u16,
        };
    }
    let mut flight_modes = [0u8; 6];
    for (m, key) in flight_modes.iter_mut().zip(FLIGHT_MODE_KEYS) {
        *m = whole(p, key)? as u8;
    }
    Ok(RcConfig {
        channels,
        roll: whole(p, Key::RC_MAP_ROLL)? as u8,
        pitch: whole(p, Key::RC_MAP_PITCH)? as u8,
        throttle: whole(p, Key::RC_MAP_THROTTLE)? as u8,
        yaw: whole(p, Key::RC_MAP_YAW)? as u8,
        mode_channel: whole(p, Key::FLIGHT_MODES_CHANNEL)? as u8,
        flight_modes,
    })
}

/// The outputs' functions (1-4 are the motors: the registry admits nothing else there).
pub(super) fn outputs_config(p: &ParamSet) -> Result<OutputsConfig, ParamError> {
    let mut functions = [0i16; RC_CHANNELS];
    for (f, key) in functions.iter_mut().zip(FUNCTION_KEYS) {
        *f = whole(p, key)? as i16;
    }
    Ok(OutputsConfig { functions })
}
