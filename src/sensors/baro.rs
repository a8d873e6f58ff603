//! Barometer: altitude above home at 50 Hz with white noise (SIM_BARO_RND, 0.2 m as in
//! ArduPilot), a drift that grows with time (SIM_BARO_DRIFT, m/s), a glitch offset
//! (SIM_BARO_GLITCH, m) and loss (SIM_BARO_DISABLE).

use super::Truth;
use crate::faults::SensorFault;
use crate::rng::{SimRng, stream};
use crate::time::SimTime;

const PERIOD_US: u64 = 20_000;
/// What an injected WRONG fault adds, m.
const WRONG_OFFSET_M: f64 = 30.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaroConfig {
    pub enabled: bool,
    /// Standard deviation of the altitude noise, m.
    pub noise_m: f64,
    /// Drift rate, m/s.
    pub drift_mps: f64,
    /// Offset, m.
    pub glitch_m: f64,
}

impl Default for BaroConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            noise_m: 0.2,
            drift_mps: 0.0,
            glitch_m: 0.0,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Baro {
    config: BaroConfig,
    rng: SimRng,
    next_sample: SimTime,
    last: Option<f64>,
}

impl Baro {
    pub fn new(config: BaroConfig, seed: u64) -> Self {
        Self {
            config,
            rng: SimRng::new(seed, stream::BARO),
            next_sample: SimTime::ZERO,
            last: None,
        }
    }

    pub fn set_config(&mut self, config: BaroConfig) {
        self.config = config;
    }

    pub fn last(&self) -> Option<f64> {
        self.last
    }

    pub fn is_healthy(&self) -> bool {
        self.config.enabled && self.last.is_some()
    }

    pub fn sample(&mut self, now: SimTime, truth: &Truth, fault: SensorFault) -> Option<f64> {
        if now < self.next_sample {
            return None;
        }
        self.next_sample = now.after_micros(PERIOD_US);
        let c = self.config;
        if !c.enabled || fault == SensorFault::Off {
            self.last = None;
            return None;
        }
        if fault == SensorFault::Stuck && self.last.is_some() {
            return self.last;
        }
        let mut alt = -truth.position.z
            + c.noise_m * self.rng.normal()
            + c.drift_mps * now.as_secs_f64()
            + c.glitch_m;
        if fault == SensorFault::Wrong {
            alt += WRONG_OFFSET_M;
        }
        self.last = Some(alt);
        self.last
    }
}
