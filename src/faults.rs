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
}
