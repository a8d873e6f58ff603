//! Telemetry scheduling per link: which messages, how often, when next. Rates follow
//! SET_MESSAGE_INTERVAL and ArduPilot's REQUEST_DATA_STREAM groups.

use crate::time::SimTime;

pub const HEARTBEAT: u32 = 0;
pub const SYS_STATUS: u32 = 1;
pub const SYSTEM_TIME: u32 = 2;
pub const GPS_RAW_INT: u32 = 24;
pub const ATTITUDE: u32 = 30;
pub const MISSION_CURRENT: u32 = 42;
pub const ATTITUDE_QUATERNION: u32 = 31;
pub const LOCAL_POSITION_NED: u32 = 32;
pub const GLOBAL_POSITION_INT: u32 = 33;
pub const SERVO_OUTPUT_RAW: u32 = 36;
pub const VFR_HUD: u32 = 74;
pub const POSITION_TARGET_LOCAL_NED: u32 = 85;
pub const BATTERY_STATUS: u32 = 147;
/// The launcher state for clients without the dialect (ROCKETS, LNCH_ARM).
pub const NAMED_VALUE_INT: u32 = 252;
/// The launcher state and last score for clients with the firedrone dialect.
pub const LAUNCHER_STATUS: u32 = 50100;
pub const AUTOPILOT_VERSION: u32 = 148;
pub const HOME_POSITION: u32 = 242;
pub const EXTENDED_SYS_STATE: u32 = 245;
pub const PROTOCOL_VERSION: u32 = 300;
// ardupilotmega.xml's and common's messages that ArduCopter streams beside the basics.
pub const NAV_CONTROLLER_OUTPUT: u32 = 62;
pub const POWER_STATUS: u32 = 125;
pub const AHRS: u32 = 163;
/// The true state (ArduPilot SITL sends it; the other messages carry the estimate).
pub const SIMSTATE: u32 = 164;
pub const WIND: u32 = 168;
pub const AHRS2: u32 = 178;
/// DroneKit's `is_armable` and `ekf_ok`, MAVProxy's EKF indicator.
pub const EKF_STATUS_REPORT: u32 = 193;
pub const VIBRATION: u32 = 241;

/// Streamed by default (µs between messages): scripts need not ask.
pub const DEFAULT_INTERVALS: &[(u32, u64)] = &[
    (HEARTBEAT, 1_000_000),
    (SYS_STATUS, 1_000_000),
    (SYSTEM_TIME, 1_000_000),
    (GPS_RAW_INT, 500_000),
    (ATTITUDE, 100_000),
    (ATTITUDE_QUATERNION, 100_000),
    (LOCAL_POSITION_NED, 100_000),
    (GLOBAL_POSITION_INT, 100_000),
    (SERVO_OUTPUT_RAW, 250_000),
    (VFR_HUD, 250_000),
    (POSITION_TARGET_LOCAL_NED, 250_000),
    (BATTERY_STATUS, 1_000_000),
    (HOME_POSITION, 2_000_000),
    (EXTENDED_SYS_STATE, 1_000_000),
    (NAMED_VALUE_INT, 1_000_000),
    (MISSION_CURRENT, 1_000_000),
    (LAUNCHER_STATUS, 1_000_000),
    (EKF_STATUS_REPORT, 500_000),
    (AHRS, 1_000_000),
    (AHRS2, 1_000_000),
    (SIMSTATE, 250_000),
    (VIBRATION, 1_000_000),
    (POWER_STATUS, 1_000_000),
    (NAV_CONTROLLER_OUTPUT, 500_000),
    (WIND, 1_000_000),
];

/// Messages in each of ArduPilot's stream groups (MAV_DATA_STREAM_*) that this vehicle sends,
/// grouped as ArduCopter groups them (GCS_Mavlink.cpp's stream entries).
pub fn stream_group(id: u8) -> &'static [u32] {
    match id {
        // EXTENDED_STATUS
        2 => &[
            SYS_STATUS,
            POWER_STATUS,
            MISSION_CURRENT,
            GPS_RAW_INT,
            NAV_CONTROLLER_OUTPUT,
            BATTERY_STATUS,
            EXTENDED_SYS_STATE,
            POSITION_TARGET_LOCAL_NED,
        ],
        // RC_CHANNELS (ArduCopter puts SERVO_OUTPUT_RAW here)
        3 => &[SERVO_OUTPUT_RAW],
        // POSITION
        6 => &[GLOBAL_POSITION_INT, LOCAL_POSITION_NED],
        // EXTRA1
        10 => &[ATTITUDE, ATTITUDE_QUATERNION, SIMSTATE, AHRS2],
        // EXTRA2
        11 => &[VFR_HUD],
        // EXTRA3
        12 => &[
            AHRS,
            SYSTEM_TIME,
            WIND,
            HOME_POSITION,
            EKF_STATUS_REPORT,
            VIBRATION,
        ],
        _ => &[],
    }
}

/// All stream groups' messages (MAV_DATA_STREAM_ALL).
pub const ALL_GROUPS: [u8; 6] = [2, 3, 6, 10, 11, 12];

/// Shortest interval a link may ask for, µs (1 kHz).
const MIN_INTERVAL_US: u64 = 1_000;

#[derive(Clone, Debug)]
pub struct Schedule {
    /// (message id, interval µs, next due).
    entries: Vec<(u32, u64, SimTime)>,
}

impl Default for Schedule {
    fn default() -> Self {
        Self {
            entries: DEFAULT_INTERVALS
                .iter()
                .map(|&(id, us)| (id, us, SimTime::ZERO))
                .collect(),
        }
    }
}

pub fn default_interval(id: u32) -> Option<u64> {
    DEFAULT_INTERVALS
        .iter()
        .find(|(m, _)| *m == id)
        .map(|(_, us)| *us)
}

impl Schedule {
    /// Sets a message's interval: Some(µs), or None to stop it.
    pub fn set_interval(&mut self, id: u32, interval: Option<u64>, now: SimTime) {
        self.entries.retain(|(m, _, _)| *m != id);
        if let Some(us) = interval {
            self.entries.push((id, us.max(MIN_INTERVAL_US), now));
        }
    }

    /// Current interval of `id`, µs (None: not streamed).
    pub fn interval(&self, id: u32) -> Option<u64> {
        self.entries
            .iter()
            .find(|(m, _, _)| *m == id)
            .map(|(_, us, _)| *us)
    }

    /// Messages due at `now`; each is rescheduled `scale` × its interval later (see
    /// `MavlinkVehicle::set_wall_speedup`).
    pub fn due(&mut self, now: SimTime, scale: u64) -> Vec<u32> {
        let mut out = Vec::new();
        for (id, us, next) in &mut self.entries {
            if now >= *next {
                out.push(*id);
                let us = us.saturating_mul(scale.max(1));
                // Catch up without a burst after a pause.
                let mut n = next.after_micros(us);
                if n <= now {
                    n = now.after_micros(us);
                }
                *next = n;
            }
        }
        out
    }

    /// REQUEST_DATA_STREAM: `rate_hz` 0 or `start` false stops the group.
    pub fn request_stream(&mut self, group: u8, rate_hz: u16, start: bool, now: SimTime) {
        let groups: &[u8] = if group == 0 {
            &ALL_GROUPS
        } else {
            std::slice::from_ref(&group)
        };
        for g in groups {
            for &id in stream_group(*g) {
                let interval = (start && rate_hz > 0).then(|| 1_000_000 / rate_hz as u64);
                self.set_interval(id, interval, now);
            }
        }
    }
}
