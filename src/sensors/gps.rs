//! GPS: fixes at SIM_GPS1_HZ (5 Hz), each SIM_GPS1_LAG_MS (100 ms) old when it arrives, with
//! white position noise (SIM_GPS1_NOISE), glitch offsets (SIM_GPS1_GLTCH_X/Y in degrees of
//! latitude/longitude, Z in metres) and loss (SIM_GPS1_ENABLE 0, or SIM_GPS_DISABLE 1).

use std::collections::VecDeque;

use nalgebra::Vector3;

use super::Truth;
use crate::faults::SensorFault;
use crate::rng::{SimRng, stream};
use crate::time::SimTime;

/// Metres per degree of latitude (and of longitude at the equator), WGS-84 mean.
const METRES_PER_DEGREE: f64 = 111_319.49;
/// Reported accuracy of a healthy fix (SIM_GPS1_ACC's default), m.
const HORIZONTAL_ACCURACY: f64 = 0.3;
/// What an injected WRONG fault adds to the position, NED m: far enough to be rejected.
const WRONG_OFFSET: Vector3<f64> = Vector3::new(40.0, 40.0, 0.0);
/// Fixes waiting out their lag (bounded: lag / period + 1 at most).
const MAX_PENDING: usize = 64;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpsConfig {
    pub enabled: bool,
    pub rate_hz: f64,
    pub lag_s: f64,
    /// Standard deviation of the position noise, m (each axis).
    pub noise_m: f64,
    pub satellites: u8,
    /// Glitch: latitude and longitude offsets, degrees; altitude offset, m.
    pub glitch_lat_deg: f64,
    pub glitch_lon_deg: f64,
    pub glitch_alt_m: f64,
    /// Cosine of home's latitude (metres per degree of longitude shrink with it).
    pub cos_lat: f64,
}

impl Default for GpsConfig {
    fn default() -> Self {
        Self {
            enabled: true,
            rate_hz: 5.0,
            lag_s: 0.1,
            noise_m: 0.0,
            satellites: 10,
            glitch_lat_deg: 0.0,
            glitch_lon_deg: 0.0,
            glitch_alt_m: 0.0,
            cos_lat: 1.0,
        }
    }
}

impl GpsConfig {
    /// The glitch offset, NED m.
    pub fn glitch_ned(&self) -> Vector3<f64> {
        Vector3::new(
            self.glitch_lat_deg * METRES_PER_DEGREE,
            self.glitch_lon_deg * METRES_PER_DEGREE * self.cos_lat,
            -self.glitch_alt_m,
        )
    }
}

/// One fix as the receiver reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpsFix {
    /// When the position was true (the fix arrives `lag` later).
    pub measured_at: SimTime,
    /// NED relative to home, m.
    pub position: Vector3<f64>,
    /// NED, m/s.
    pub velocity: Vector3<f64>,
    pub satellites: u8,
    /// Horizontal and vertical accuracy, m.
    pub h_acc: f64,
    pub v_acc: f64,
}

#[derive(Clone, Debug)]
pub struct Gps {
    config: GpsConfig,
    rng: SimRng,
    next_sample: SimTime,
    /// Fixes taken, waiting for their lag to pass.
    pending: VecDeque<(SimTime, GpsFix)>,
    last: Option<GpsFix>,
    /// When the last fix was delivered.
    last_delivered: Option<SimTime>,
}

impl Gps {
    pub fn new(config: GpsConfig, seed: u64) -> Self {
        Self {
            config,
            rng: SimRng::new(seed, stream::GPS),
            next_sample: SimTime::ZERO,
            pending: VecDeque::new(),
            last: None,
            last_delivered: None,
        }
    }

    pub fn set_config(&mut self, config: GpsConfig) {
        self.config = config;
    }

    pub fn last_fix(&self) -> Option<&GpsFix> {
        self.last.as_ref()
    }

    /// A fix arrived within the last second.
    pub fn has_fix(&self) -> bool {
        self.last.is_some() && self.config.enabled && self.last_delivered.is_some()
    }

    /// The fix that arrives at `now`, if one does.
    pub fn sample(&mut self, now: SimTime, truth: &Truth, fault: SensorFault) -> Option<GpsFix> {
        let c = self.config;
        let off = !c.enabled || fault == SensorFault::Off;
        if now >= self.next_sample {
            let period_us = (1e6 / c.rate_hz.max(0.1)) as u64;
            self.next_sample = now.after_micros(period_us);
            if !off {
                let noise = Vector3::new(self.rng.normal(), self.rng.normal(), self.rng.normal());
                let mut position = truth.position + c.glitch_ned() + noise * c.noise_m;
                if fault == SensorFault::Wrong {
                    position += WRONG_OFFSET;
                }
                let mut fix = GpsFix {
                    measured_at: now,
                    position,
                    velocity: truth.velocity,
                    satellites: c.satellites,
                    h_acc: HORIZONTAL_ACCURACY + c.noise_m,
                    v_acc: 2.0 * HORIZONTAL_ACCURACY + c.noise_m,
                };
                if fault == SensorFault::Stuck
                    && let Some(last) = self.last
                {
                    fix = GpsFix {
                        measured_at: now,
                        ..last
                    };
                }
                if self.pending.len() < MAX_PENDING {
                    let arrives = now.after_micros((c.lag_s.max(0.0) * 1e6) as u64);
                    self.pending.push_back((arrives, fix));
                }
            }
        }
        if off {
            self.pending.clear();
            self.last = None;
            self.last_delivered = None;
            return None;
        }
        let mut delivered = None;
        if self.last.is_none() {
            // A receiver that has been on: its first fix is there at once.
            delivered = self.pending.front().map(|(_, f)| *f);
        }
        while self.pending.front().is_some_and(|(t, _)| *t <= now) {
            delivered = self.pending.pop_front().map(|(_, f)| f);
        }
        if let Some(f) = delivered {
            self.last = Some(f);
            self.last_delivered = Some(now);
        }
        delivered
    }
}
