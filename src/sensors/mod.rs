//! The vehicle's sensors: each turns the true state into a measurement at its own rate, with
//! its own noise, lag and faults, as ArduPilot SITL simulates them (its `SIM_*` names and
//! defaults). Seeded and deterministic: every sensor draws from its own `crate::rng` stream.
//!
//! Between `dynamics` (the truth) and `estimator` (what the controller flies on). Knows nothing
//! of MAVLink; faults come in as `SensorConfig` (the `SIM_*` parameters) and
//! `crate::faults::InjectedFaults` (MAV_CMD_INJECT_FAILURE), read together here.

mod baro;
mod gps;
mod imu;
mod mag;

pub use baro::{Baro, BaroConfig};
pub use gps::{Gps, GpsConfig, GpsFix};
pub use imu::{Imu, ImuConfig, ImuSample};
pub use mag::{Mag, MagConfig};

use nalgebra::{UnitQuaternion, Vector3};

use crate::faults::InjectedFaults;
use crate::time::SimTime;

/// The truth a sensor samples, from the physics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth {
    /// NED, m (relative to home).
    pub position: Vector3<f64>,
    /// NED, m/s.
    pub velocity: Vector3<f64>,
    /// Body FRD → NED.
    pub attitude: UnitQuaternion<f64>,
    /// Body FRD, rad/s.
    pub rate: Vector3<f64>,
    /// What an accelerometer reads: the non-gravitational acceleration, body FRD, m/s²
    /// (−g·z_body at rest on the ground, thrust and drag over mass in flight).
    pub specific_force: Vector3<f64>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorConfig {
    pub gps: GpsConfig,
    pub baro: BaroConfig,
    pub imu: ImuConfig,
    pub mag: MagConfig,
    /// SIM_SEED: every sensor's noise stream derives from it.
    pub seed: u64,
}

/// What the sensors produced in one physics step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Readings {
    /// Every step (None: the IMU has failed).
    pub imu: Option<ImuSample>,
    /// A new fix (at the GPS rate, lagged), if one arrived this step.
    pub gps: Option<GpsFix>,
    /// A new barometric altitude above home, m, if one arrived this step.
    pub baro: Option<f64>,
    /// A new magnetic field reading, body FRD, unit vector (scale is irrelevant), if any.
    pub mag: Option<Vector3<f64>>,
}

#[derive(Clone, Debug)]
pub struct Sensors {
    config: SensorConfig,
    gps: Gps,
    baro: Baro,
    imu: Imu,
    mag: Mag,
}

impl Sensors {
    pub fn new(config: SensorConfig) -> Self {
        Self {
            gps: Gps::new(config.gps, config.seed),
            baro: Baro::new(config.baro, config.seed),
            imu: Imu::new(config.imu, config.seed),
            mag: Mag::new(config.mag, config.seed),
            config,
        }
    }

    /// New `SIM_*` values, live: noise streams continue (re-seeded only if SIM_SEED changed).
    pub fn set_config(&mut self, config: SensorConfig) {
        if config.seed != self.config.seed {
            *self = Self::new(config);
            return;
        }
        self.gps.set_config(config.gps);
        self.baro.set_config(config.baro);
        self.imu.set_config(config.imu);
        self.mag.set_config(config.mag);
        self.config = config;
    }

    pub fn config(&self) -> &SensorConfig {
        &self.config
    }

    /// Samples every sensor that is due at `now`; `motors` is the fastest rotor's speed as a
    /// fraction of the largest (the IMU's vibration noise follows it).
    pub fn sample(
        &mut self,
        now: SimTime,
        truth: &Truth,
        motors: f64,
        faults: &InjectedFaults,
    ) -> Readings {
        Readings {
            imu: self.imu.sample(truth, motors, faults),
            gps: self.gps.sample(now, truth, faults.gps),
            baro: self.baro.sample(now, truth, faults.baro),
            mag: self.mag.sample(now, truth, faults.mag),
        }
    }

    /// The GPS as a ground station sees it (GPS_RAW_INT): the latest fix delivered, if any.
    pub fn last_fix(&self) -> Option<&GpsFix> {
        self.gps.last_fix()
    }

    /// The latest barometric altitude, m above home.
    pub fn last_baro(&self) -> Option<f64> {
        self.baro.last()
    }

    /// The IMU's sample of the last step (None while it is off).
    pub fn last_imu(&self) -> Option<&ImuSample> {
        self.imu.last()
    }

    /// The compass's last reading, body FRD, milligauss.
    pub fn last_mag(&self) -> Option<&Vector3<f64>> {
        self.mag.last()
    }

    /// Whether each sensor is delivering (for SYS_STATUS health).
    pub fn health(&self) -> SensorHealth {
        SensorHealth {
            gps: self.gps.has_fix(),
            baro: self.baro.is_healthy(),
            mag: self.mag.is_healthy(),
            accel: self.imu.accel_healthy(),
            gyro: self.imu.gyro_healthy(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SensorHealth {
    pub gps: bool,
    pub baro: bool,
    pub mag: bool,
    pub accel: bool,
    pub gyro: bool,
}
