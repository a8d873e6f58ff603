//! One link's telemetry schedule: which messages, how often, when next. Rates follow
//! SET_MESSAGE_INTERVAL and ArduPilot's REQUEST_DATA_STREAM groups. Messages are named by
//! their dialect ids (`HEARTBEAT_DATA::ID` …).

// MAV_DATA_STREAM is deprecated in the XML but still how QGroundControl and MAVProxy ask for
// ArduPilot's stream groups.
#![allow(deprecated)]

use mavlink::MessageData;

use crate::mavlink::dialect::*;
use crate::time::SimTime;

/// Streamed by default (µs between messages): scripts need not ask.
pub const DEFAULT_INTERVALS: &[(u32, u64)] = &[
    (HEARTBEAT_DATA::ID, 1_000_000),
    (SYS_STATUS_DATA::ID, 1_000_000),
    (SYSTEM_TIME_DATA::ID, 1_000_000),
    (GPS_RAW_INT_DATA::ID, 500_000),
    (ATTITUDE_DATA::ID, 100_000),
    (ATTITUDE_QUATERNION_DATA::ID, 100_000),
    (LOCAL_POSITION_NED_DATA::ID, 100_000),
    (GLOBAL_POSITION_INT_DATA::ID, 100_000),
    (SERVO_OUTPUT_RAW_DATA::ID, 250_000),
    (VFR_HUD_DATA::ID, 250_000),
    (POSITION_TARGET_LOCAL_NED_DATA::ID, 250_000),
    (BATTERY_STATUS_DATA::ID, 1_000_000),
    (HOME_POSITION_DATA::ID, 2_000_000),
    (EXTENDED_SYS_STATE_DATA::ID, 1_000_000),
    (NAMED_VALUE_INT_DATA::ID, 1_000_000),
    (MISSION_CURRENT_DATA::ID, 1_000_000),
    (LAUNCHER_STATUS_DATA::ID, 1_000_000),
    (EKF_STATUS_REPORT_DATA::ID, 500_000),
    (AHRS_DATA::ID, 1_000_000),
    (AHRS2_DATA::ID, 1_000_000),
    (SIMSTATE_DATA::ID, 250_000),
    (VIBRATION_DATA::ID, 1_000_000),
    (POWER_STATUS_DATA::ID, 1_000_000),
    (NAV_CONTROLLER_OUTPUT_DATA::ID, 500_000),
    (WIND_DATA::ID, 1_000_000),
];

/// Messages in each of ArduPilot's stream groups that this vehicle sends, grouped as ArduCopter
/// groups them (GCS_Mavlink.cpp's stream entries).
pub fn stream_group(group: MavDataStream) -> &'static [u32] {
    match group {
        MavDataStream::MAV_DATA_STREAM_EXTENDED_STATUS => &[
            SYS_STATUS_DATA::ID,
            POWER_STATUS_DATA::ID,
            MISSION_CURRENT_DATA::ID,
            GPS_RAW_INT_DATA::ID,
            NAV_CONTROLLER_OUTPUT_DATA::ID,
            BATTERY_STATUS_DATA::ID,
            EXTENDED_SYS_STATE_DATA::ID,
            POSITION_TARGET_LOCAL_NED_DATA::ID,
        ],
        // ArduCopter puts SERVO_OUTPUT_RAW here.
        MavDataStream::MAV_DATA_STREAM_RC_CHANNELS => &[SERVO_OUTPUT_RAW_DATA::ID],
        MavDataStream::MAV_DATA_STREAM_POSITION => {
            &[GLOBAL_POSITION_INT_DATA::ID, LOCAL_POSITION_NED_DATA::ID]
        }
        MavDataStream::MAV_DATA_STREAM_EXTRA1 => &[
            ATTITUDE_DATA::ID,
            ATTITUDE_QUATERNION_DATA::ID,
            SIMSTATE_DATA::ID,
            AHRS2_DATA::ID,
        ],
        MavDataStream::MAV_DATA_STREAM_EXTRA2 => &[VFR_HUD_DATA::ID],
        MavDataStream::MAV_DATA_STREAM_EXTRA3 => &[
            AHRS_DATA::ID,
            SYSTEM_TIME_DATA::ID,
            WIND_DATA::ID,
            HOME_POSITION_DATA::ID,
            EKF_STATUS_REPORT_DATA::ID,
            VIBRATION_DATA::ID,
        ],
        _ => &[],
    }
}

/// The groups MAV_DATA_STREAM_ALL stands for.
const ALL_GROUPS: [MavDataStream; 6] = [
    MavDataStream::MAV_DATA_STREAM_EXTENDED_STATUS,
    MavDataStream::MAV_DATA_STREAM_RC_CHANNELS,
    MavDataStream::MAV_DATA_STREAM_POSITION,
    MavDataStream::MAV_DATA_STREAM_EXTRA1,
    MavDataStream::MAV_DATA_STREAM_EXTRA2,
    MavDataStream::MAV_DATA_STREAM_EXTRA3,
];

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
    /// `StreamService::set_wall_speedup`).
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
    pub fn request_stream(
        &mut self,
        group: MavDataStream,
        rate_hz: u16,
        start: bool,
        now: SimTime,
    ) {
        let groups: &[MavDataStream] = if group == MavDataStream::MAV_DATA_STREAM_ALL {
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
