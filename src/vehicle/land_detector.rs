//! Decides whether the vehicle is on the ground, from what an autopilot knows: its estimate and
//! its own thrust demand (as ArduCopter's land detector does), never the plant's contact state.

use crate::control::Estimate;
use crate::time::SimTime;

/// The vehicle must look landed for this long before it is declared landed, µs.
const SETTLE_US: u64 = 1_000_000;
/// Thrust demand below this share of the weight counts as "the loops want to go down".
const LOW_THRUST_SHARE: f64 = 0.8;
/// Vertical speed below this counts as "not moving", m/s.
const STILL_SPEED: f64 = 0.3;
/// Tilted beyond this the vehicle is not landed but lying on its side (ArduCopter's land
/// detector needs the attitude corrections at their minimum, which a wreck never reaches), rad.
const MAX_LANDED_TILT: f64 = 30.0 * std::f64::consts::PI / 180.0;

#[derive(Clone, Copy, Debug)]
pub struct LandDetector {
    landed: bool,
    looks_landed_since: Option<SimTime>,
}

impl LandDetector {
    /// Starts on the ground.
    pub fn landed() -> Self {
        Self {
            landed: true,
            looks_landed_since: None,
        }
    }

    pub fn is_landed(&self) -> bool {
        self.landed
    }

    pub fn update(&mut self, now: SimTime, estimate: &Estimate, thrust_demand: f64, weight: f64) {
        if self.landed {
            if thrust_demand > weight {
                self.landed = false;
                self.looks_landed_since = None;
            }
            return;
        }
        let looks_landed = thrust_demand < LOW_THRUST_SHARE * weight
            && estimate.velocity.z.abs() < STILL_SPEED
            && estimate.tilt() < MAX_LANDED_TILT;
        if !looks_landed {
            self.looks_landed_since = None;
            return;
        }
        let since = *self.looks_landed_since.get_or_insert(now);
        if now.micros_since(since) >= SETTLE_US {
            self.landed = true;
        }
    }
}
