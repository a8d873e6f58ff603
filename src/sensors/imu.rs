//! IMU: gyro and accelerometer every physics step, with white noise (SIM_GYR1_RND in deg/s,
//! SIM_ACC1_RND in m/s²) applied, as in ArduPilot, only while the motors turn (above
//! SIM_INS_THR_MIN of their speed: it stands for motor vibration), and constant biases
//! (SIM_GYR1_BIAS_X/Y/Z in rad/s, SIM_ACC1_BIAS_X/Y/Z in m/s²).

use nalgebra::Vector3;

use super::Truth;
use crate::faults::{InjectedFaults, SensorFault};
use crate::rng::{SimRng, stream};

/// What an injected WRONG fault adds: a gyro bias (rad/s) and an accelerometer bias (m/s²).
const WRONG_GYRO: Vector3<f64> = Vector3::new(0.0, 0.0, 0.5);
const WRONG_ACCEL: Vector3<f64> = Vector3::new(3.0, 0.0, 0.0);

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuConfig {
    /// Gyro noise, rad/s (one standard deviation per axis).
    pub gyro_noise: f64,
    /// Accelerometer noise, m/s².
    pub accel_noise: f64,
    pub gyro_bias: Vector3<f64>,
    pub accel_bias: Vector3<f64>,
    /// SIM_ACCEL1_FAIL: the accelerometer reads nothing.
    pub accel_failed: bool,
    /// SIM_INS_THR_MIN: the noise acts while the fastest rotor turns above this fraction of
    /// its largest speed (it stands for motor vibration).
    pub thr_min: f64,
}

impl Default for ImuConfig {
    fn default() -> Self {
        Self {
            gyro_noise: 0.0,
            accel_noise: 0.0,
            gyro_bias: Vector3::zeros(),
            accel_bias: Vector3::zeros(),
            accel_failed: false,
            thr_min: 0.1,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuSample {
    /// Body FRD, rad/s.
    pub gyro: Vector3<f64>,
    /// Body FRD, m/s² (specific force).
    pub accel: Vector3<f64>,
}

#[derive(Clone, Debug)]
pub struct Imu {
    config: ImuConfig,
    gyro_rng: SimRng,
    accel_rng: SimRng,
    last: Option<ImuSample>,
    healthy: (bool, bool),
}

impl Imu {
    pub fn new(config: ImuConfig, seed: u64) -> Self {
        Self {
            config,
            gyro_rng: SimRng::new(seed, stream::GYRO),
            accel_rng: SimRng::new(seed, stream::ACCEL),
            last: None,
            healthy: (true, true),
        }
    }

    pub fn set_config(&mut self, config: ImuConfig) {
        self.config = config;
    }

    pub fn accel_healthy(&self) -> bool {
        self.healthy.1
    }

    pub fn gyro_healthy(&self) -> bool {
        self.healthy.0
    }

    /// The last sample delivered (None while the IMU is off).
    pub fn last(&self) -> Option<&ImuSample> {
        self.last.as_ref()
    }

    /// This step's sample; None when the gyro or accelerometer is off (no inertial data).
    /// `motors` is the fastest rotor's speed as a fraction of the largest.
    pub fn sample(
        &mut self,
        truth: &Truth,
        motors: f64,
        faults: &InjectedFaults,
    ) -> Option<ImuSample> {
        let c = self.config;
        let vibrating = motors > c.thr_min;
        let noise = |rng: &mut SimRng, sigma: f64| {
            if vibrating && sigma > 0.0 {
                Vector3::new(rng.normal(), rng.normal(), rng.normal()) * sigma
            } else {
                Vector3::zeros()
            }
        };
        let gyro_noise = noise(&mut self.gyro_rng, c.gyro_noise);
        let accel_noise = noise(&mut self.accel_rng, c.accel_noise);
        let accel_off = c.accel_failed || faults.accel == SensorFault::Off;
        let gyro_off = faults.gyro == SensorFault::Off;
        self.healthy = (!gyro_off, !accel_off);
        if accel_off || gyro_off {
            self.last = None;
            return None;
        }
        let mut sample = ImuSample {
            gyro: truth.rate + c.gyro_bias + gyro_noise,
            accel: truth.specific_force + c.accel_bias + accel_noise,
        };
        if let Some(last) = self.last {
            if faults.gyro == SensorFault::Stuck {
                sample.gyro = last.gyro;
            }
            if faults.accel == SensorFault::Stuck {
                sample.accel = last.accel;
            }
        }
        if faults.gyro == SensorFault::Wrong {
            sample.gyro += WRONG_GYRO;
        }
        if faults.accel == SensorFault::Wrong {
            sample.accel += WRONG_ACCEL;
        }
        self.last = Some(sample);
        Some(sample)
    }
}
