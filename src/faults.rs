//! Faults injected from the ground station (MAV_CMD_INJECT_FAILURE) as plain data. The
//! `SIM_*` parameters are the other front door; the sensors and motors read both, so the two
//! always agree on what is broken.

/// What MAV_CMD_INJECT_FAILURE asks of a sensor (FAILURE_TYPE OK, OFF, STUCK, WRONG).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SensorFault {
    #[default]
    Ok,
    /// No readings at all.
    Off,
    /// The last reading, repeated.
    Stuck,
    /// Readings with a large constant error.
    Wrong,
}

/// Every injected fault (all `Ok` by default).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct InjectedFaults {
    pub gps: SensorFault,
    pub baro: SensorFault,
    pub mag: SensorFault,
    pub accel: SensorFault,
    pub gyro: SensorFault,
    /// OFF: no battery monitor readings; WRONG: a reading far below the truth.
    pub battery: SensorFault,
    /// Motors switched off, by ArduCopter output (bit 0 = output 1).
    pub motors_off: u8,
}

impl InjectedFaults {
    /// Whether anything is injected.
    pub fn any(&self) -> bool {
        *self != Self::default()
    }

    /// In words, for logs: "gps off, motors off 0b0001", or "none".
    pub fn describe(&self) -> String {
        let mut parts: Vec<String> = [
            ("gps", self.gps),
            ("baro", self.baro),
            ("mag", self.mag),
            ("accel", self.accel),
            ("gyro", self.gyro),
            ("battery", self.battery),
        ]
        .iter()
        .filter(|(_, f)| *f != SensorFault::Ok)
        .map(|(name, f)| format!("{name} {}", format!("{f:?}").to_lowercase()))
        .collect();
        if self.motors_off != 0 {
            parts.push(format!("motors off {:#06b}", self.motors_off));
        }
        if parts.is_empty() {
            "none".into()
        } else {
            parts.join(", ")
        }
    }
}
