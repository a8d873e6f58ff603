//! Compass: the Earth's field in the body frame at 10 Hz, with white noise (SIM_MAG_RND,
//! milligauss) and loss (SIM_MAG1_FAIL). The field is a fixed 500 mGauss vector, inclined
//! like Canberra's (ArduPilot SITL's home): declination 0 here, so magnetic north is true north.

use nalgebra::Vector3;

use super::Truth;
use crate::faults::SensorFault;
use crate::rng::{SimRng, stream};
use crate::time::SimTime;

const PERIOD_US: u64 = 100_000;
/// The Earth's field, NED, milligauss (about −66° inclination, southern hemisphere).
const EARTH_FIELD: Vector3<f64> = Vector3::new(232.0, 0.0, -525.0);
/// What an injected WRONG fault turns the field by about the vertical, rad.
const WRONG_ROTATION: f64 = 1.0;

#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct MagConfig {
    /// Noise, milligauss.
    pub noise_mgauss: f64,
    pub failed: bool,
}

#[derive(Clone, Debug)]
pub struct Mag {
    config: MagConfig,
    rng: SimRng,
    next_sample: SimTime,
    last: Option<Vector3<f64>>,
}

impl Mag {
    pub fn new(config: MagConfig, seed: u64) -> Self {
        Self {
            config,
            rng: SimRng::new(seed, stream::MAG),
            next_sample: SimTime::ZERO,
            last: None,
        }
    }

    pub fn set_config(&mut self, config: MagConfig) {
        self.config = config;
    }

    pub fn is_healthy(&self) -> bool {
        !self.config.failed && self.last.is_some()
    }

    /// The last reading delivered, body FRD, milligauss (None while the compass is off).
    pub fn last(&self) -> Option<&Vector3<f64>> {
        self.last.as_ref()
    }

    /// The Earth's field in NED (what the estimator compares a reading with), milligauss.
    pub fn earth_field() -> Vector3<f64> {
        EARTH_FIELD
    }

    pub fn sample(
        &mut self,
        now: SimTime,
        truth: &Truth,
        fault: SensorFault,
    ) -> Option<Vector3<f64>> {
        if now < self.next_sample {
            return None;
        }
        self.next_sample = now.after_micros(PERIOD_US);
        if self.config.failed || fault == SensorFault::Off {
            self.last = None;
            return None;
        }
        if fault == SensorFault::Stuck && self.last.is_some() {
            return self.last;
        }
        let field = if fault == SensorFault::Wrong {
            nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), WRONG_ROTATION) * EARTH_FIELD
        } else {
            EARTH_FIELD
        };
        let noise = Vector3::new(self.rng.normal(), self.rng.normal(), self.rng.normal());
        let body = truth.attitude.inverse() * field + noise * self.config.noise_mgauss;
        self.last = Some(body);
        self.last
    }
}
