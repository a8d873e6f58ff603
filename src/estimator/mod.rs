//! The state estimator the controller flies on: a complementary filter that fuses the IMU,
//! GPS, barometer and compass into the controller's `Estimate`, and reports its health the way
//! ArduPilot's EKF3 does (EKF_STATUS_REPORT's flags and test ratios).
//!
//! Why a complementary filter and not an EKF: the vehicle needs the EKF's *behaviour* at its
//! interfaces (lagged GPS fused against the state it describes, innovations gated and turned
//! into test ratios, glitches rejected then reset to, dead reckoning after a GPS loss until the
//! position is declared lost), and a fixed-gain filter gives that deterministically, in a few
//! hundred lines, at a cost of tens of nanoseconds a step. See ARCHITECTURE.md.
//!
//! - Attitude: the gyro integrated every step, its tilt pulled towards what the accelerometer
//!   says gravity is (corrected by the acceleration the GPS velocity shows), its heading
//!   towards the compass.
//! - Horizontal position and velocity: the accelerometer (rotated to NED, gravity added)
//!   integrated every step; each GPS fix compared with the *stored* estimate of the moment the
//!   fix describes (it arrives SIM_GPS1_LAG_MS late), and the difference fed back.
//! - Height: the same prediction, corrected by the barometer (ArduCopter's default height
//!   source), not by GPS altitude.
//!
//! With AHRS_EKF_TYPE 10 (ArduPilot's "SITL" type) the estimate is the true state, exactly.

use std::collections::VecDeque;

use nalgebra::{Rotation3, UnitQuaternion, Vector3};

use crate::control::{Estimate, heading_of};
use crate::sensors::{GpsFix, Mag, Readings};
use crate::time::SimTime;

/// Gains, per second (a second-order filter with natural frequency ω and damping 1 has
/// k_pos = 2ω, k_vel = ω²).
const GPS_POS_GAIN: f64 = 3.0;
const GPS_VEL_FROM_POS_GAIN: f64 = 2.25;
const GPS_VEL_GAIN: f64 = 2.0;
const BARO_POS_GAIN: f64 = 2.0;
const BARO_VEL_GAIN: f64 = 1.0;
/// Tilt correction from the accelerometer and heading correction from the compass, rad/s per
/// unit of error.
const TILT_GAIN: f64 = 0.3;
const HEADING_GAIN: f64 = 0.5;
/// Innovation gates (five standard deviations, with floors): beyond them a measurement is
/// rejected, and the test ratio is the innovation over the gate.
const GATE_SIGMAS: f64 = 5.0;
const MIN_POS_SIGMA: f64 = 1.0;
const MIN_VEL_SIGMA: f64 = 0.5;
const MIN_HGT_SIGMA: f64 = 0.5;
/// Heading innovation gate, rad.
const HEADING_GATE: f64 = 0.5;
/// A GPS rejected for this long is accepted again, the estimate reset to it (EKF3's glitch
/// recovery), s.
const GLITCH_RESET_S: f64 = 5.0;
/// No fix for this long: the GPS is lost and the estimate dead-reckons on the IMU, s.
const GPS_TIMEOUT_S: f64 = 1.0;
/// Dead reckoning this long after the GPS is lost, the position is declared lost, s (the test
/// ratios grow over it and cross FS_EKF_THRESH 0.8 shortly before).
const DEAD_RECKONING_S: f64 = 5.0;
/// The stored past estimates, s (covers SIM_GPS1_LAG_MS up to 900 ms).
const HISTORY_S: f64 = 1.0;
/// Smoothing of the reported test ratios, s.
const RATIO_TC_S: f64 = 0.5;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorConfig {
    /// AHRS_EKF_TYPE 10: fly on the true state.
    pub use_truth: bool,
    pub gravity: f64,
}

/// The estimator's health, in EKF3's terms (EKF_STATUS_REPORT), without MAVLink numbers.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorStatus {
    pub attitude: bool,
    pub velocity_horiz: bool,
    pub velocity_vert: bool,
    pub pos_horiz_rel: bool,
    pub pos_horiz_abs: bool,
    pub pos_vert_abs: bool,
    pub const_pos_mode: bool,
    pub pred_pos_horiz_rel: bool,
    pub pred_pos_horiz_abs: bool,
    pub uninitialized: bool,
    pub gps_glitching: bool,
    /// Test ratios: innovation over its gate (< 0.5 good, ≥ 0.8 bad, FS_EKF_THRESH).
    pub velocity_ratio: f64,
    pub pos_horiz_ratio: f64,
    pub pos_vert_ratio: f64,
    pub compass_ratio: f64,
}

impl EstimatorStatus {
    /// A healthy EKF3 with GPS (and what AHRS_EKF_TYPE 10 reports).
    pub fn healthy() -> Self {
        Self {
            attitude: true,
            velocity_horiz: true,
            velocity_vert: true,
            pos_horiz_rel: true,
            pos_horiz_abs: true,
            pos_vert_abs: true,
            const_pos_mode: false,
            pred_pos_horiz_rel: true,
            pred_pos_horiz_abs: true,
            uninitialized: false,
            gps_glitching: false,
            velocity_ratio: 0.0,
            pos_horiz_ratio: 0.0,
            pos_vert_ratio: 0.0,
            compass_ratio: 0.0,
        }
    }

    /// Whether the horizontal position can be used (modes that need it: GUIDED, LOITER, AUTO…).
    pub fn has_position(&self) -> bool {
        self.pos_horiz_abs && !self.const_pos_mode
    }
}

#[derive(Clone, Copy, Debug)]
struct Past {
    at: SimTime,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
}

#[derive(Clone, Debug)]
pub struct Estimator {
    config: EstimatorConfig,
    attitude: UnitQuaternion<f64>,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    rate: Vector3<f64>,
    history: VecDeque<Past>,
    /// The acceleration the GPS velocity shows, NED, smoothed (for the tilt correction).
    gps_accel: Vector3<f64>,
    last_fix: Option<GpsFix>,
    /// When a fix was last fused (or seen, while rejected).
    last_fix_at: Option<SimTime>,
    rejecting_since: Option<SimTime>,
    had_gps: bool,
    last_imu_at: Option<SimTime>,
    status: EstimatorStatus,
    now: SimTime,
}

impl Estimator {
    /// Aligned to `truth`, with a position: the vehicle boots as an ArduCopter that has sat on
    /// the ground until its EKF is ready (scripts connect to a vehicle that can fly). Without
    /// GPS fixes the position is given up after the dead-reckoning time, as after any loss.
    pub fn new(config: EstimatorConfig, truth: &Estimate) -> Self {
        let status = EstimatorStatus::healthy();
        Self {
            config,
            attitude: truth.attitude,
            position: truth.position,
            velocity: truth.velocity,
            rate: truth.rate,
            history: VecDeque::new(),
            gps_accel: Vector3::zeros(),
            last_fix: None,
            last_fix_at: Some(SimTime::ZERO),
            rejecting_since: None,
            had_gps: true,
            last_imu_at: None,
            status,
            now: SimTime::ZERO,
        }
    }

    pub fn set_config(&mut self, config: EstimatorConfig) {
        self.config = config;
    }

    pub fn config(&self) -> &EstimatorConfig {
        &self.config
    }

    pub fn estimate(&self) -> Estimate {
        Estimate {
            position: self.position,
            velocity: self.velocity,
            attitude: self.attitude,
            rate: self.rate,
        }
    }

    pub fn status(&self) -> &EstimatorStatus {
        &self.status
    }

    /// The vehicle was moved by something the sensors did not see (a reset, a new state): the
    /// estimate is aligned to it again.
    pub fn reset_to(&mut self, truth: &Estimate) {
        self.attitude = truth.attitude;
        self.position = truth.position;
        self.velocity = truth.velocity;
        self.rate = truth.rate;
        self.history.clear();
    }

    /// One physics step of `dt` s ending at `now`: fuse this step's readings. `truth` is used
    /// only with AHRS_EKF_TYPE 10.
    pub fn update(&mut self, now: SimTime, dt: f64, readings: &Readings, truth: &Estimate) {
        self.now = now;
        if self.config.use_truth {
            self.reset_to(truth);
            self.status = EstimatorStatus::healthy();
            return;
        }
        if let Some(imu) = readings.imu {
            self.last_imu_at = Some(now);
            self.predict(dt, imu.gyro, imu.accel);
        }
        self.history.push_back(Past {
            at: now,
            position: self.position,
            velocity: self.velocity,
        });
        let keep_us = (HISTORY_S * 1e6) as u64;
        while self
            .history
            .front()
            .is_some_and(|p| now.micros_since(p.at) > keep_us)
        {
            self.history.pop_front();
        }
        if let Some(fix) = &readings.gps {
            self.fuse_gps(fix);
        }
        if let Some(alt) = readings.baro {
            self.fuse_baro(alt, 0.02);
        }
        if let Some(field) = readings.mag {
            self.fuse_mag(&field, 0.1);
        }
        self.update_status(now);
    }

    fn predict(&mut self, dt: f64, gyro: Vector3<f64>, accel: Vector3<f64>) {
        // Tilt: the accelerometer should read the GPS-seen acceleration minus gravity.
        let gravity = Vector3::new(0.0, 0.0, self.config.gravity);
        let expected_ned = self.gps_accel - gravity;
        let mut correction = Vector3::zeros();
        if let (Some(measured), Some(expected)) = (
            accel.try_normalize(1e-6),
            (self.attitude.inverse() * expected_ned).try_normalize(1e-6),
        ) {
            correction = measured.cross(&expected) * TILT_GAIN;
        }
        self.rate = gyro;
        let omega = gyro + correction;
        self.attitude *= UnitQuaternion::from_scaled_axis(omega * dt);
        self.attitude.renormalize();
        let accel_ned = self.attitude * accel + gravity;
        self.position += self.velocity * dt + accel_ned * (0.5 * dt * dt);
        self.velocity += accel_ned * dt;
    }

    /// The stored estimate closest to (not after) `at`.
    fn past(&self, at: SimTime) -> Option<Past> {
        let i = self.history.partition_point(|p| p.at <= at);
        self.history.get(i.checked_sub(1)?).copied()
    }

    fn shift(&mut self, dp: Vector3<f64>, dv: Vector3<f64>) {
        self.position += dp;
        self.velocity += dv;
        for p in &mut self.history {
            p.position += dp;
            p.velocity += dv;
        }
    }

    fn fuse_gps(&mut self, fix: &GpsFix) {
        let now = self.now;
        if let Some(prev) = self.last_fix {
            let dt = fix.measured_at.micros_since(prev.measured_at) as f64 * 1e-6;
            if dt > 0.0 {
                let a = (fix.velocity - prev.velocity) / dt;
                let k = (dt / 0.5).min(1.0);
                self.gps_accel += (a - self.gps_accel) * k;
            }
        }
        self.last_fix = Some(*fix);
        let Some(past) = self.past(fix.measured_at) else {
            return;
        };
        let pos_gate = GATE_SIGMAS * fix.h_acc.max(MIN_POS_SIGMA);
        let vel_gate = GATE_SIGMAS * MIN_VEL_SIGMA;
        let mut innov_p = fix.position - past.position;
        innov_p.z = 0.0;
        let innov_v = fix.velocity - past.velocity;
        let pos_ratio = innov_p.norm() / pos_gate;
        let vel_ratio = innov_v.norm() / vel_gate;
        self.smooth_ratios(Some(vel_ratio), Some(pos_ratio), None, None, 0.2);
        let lost = self
            .last_fix_at
            .is_some_and(|t| now.micros_since(t) as f64 * 1e-6 > DEAD_RECKONING_S);
        if !self.had_gps || lost {
            // First fix, or the first after the position was given up: start from it.
            self.status.gps_glitching = false;
            self.rejecting_since = None;
            self.shift(innov_p, innov_v);
            self.had_gps = true;
            self.last_fix_at = Some(now);
            return;
        }
        if pos_ratio > 1.0 {
            let since = *self.rejecting_since.get_or_insert(now);
            if now.micros_since(since) as f64 * 1e-6 < GLITCH_RESET_S {
                self.status.gps_glitching = true;
                self.last_fix_at = Some(now);
                return;
            }
            // Rejected for long enough: believe the GPS (EKF3's reset).
            self.shift(innov_p, innov_v);
        } else {
            let dt = 0.2;
            let mut dv =
                innov_v * (GPS_VEL_GAIN * dt).min(0.8) + innov_p * GPS_VEL_FROM_POS_GAIN * dt;
            dv.z = innov_v.z * (GPS_VEL_GAIN * dt * 0.5).min(0.5);
            self.shift(innov_p * (GPS_POS_GAIN * dt).min(0.8), dv);
        }
        self.rejecting_since = None;
        self.status.gps_glitching = false;
        self.last_fix_at = Some(now);
    }

    fn fuse_baro(&mut self, alt: f64, dt: f64) {
        let innov = -alt - self.position.z;
        let ratio = innov.abs() / (GATE_SIGMAS * MIN_HGT_SIGMA);
        self.smooth_ratios(None, None, Some(ratio), None, dt);
        let dp = Vector3::new(0.0, 0.0, innov * BARO_POS_GAIN * dt);
        let dv = Vector3::new(0.0, 0.0, innov * BARO_VEL_GAIN * dt);
        self.shift(dp, dv);
    }

    fn fuse_mag(&mut self, field_body: &Vector3<f64>, dt: f64) {
        let earth = Mag::earth_field();
        let seen = self.attitude * field_body;
        let (Some(e), Some(s)) = (
            earth.xy().try_normalize(1e-9),
            seen.xy().try_normalize(1e-9),
        ) else {
            return;
        };
        // How far the estimated heading is behind the true one.
        let error = crate::control::wrap_pi(e.y.atan2(e.x) - s.y.atan2(s.x));
        self.smooth_ratios(None, None, None, Some(error.abs() / HEADING_GATE), dt);
        let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), error * HEADING_GAIN * dt);
        self.attitude = UnitQuaternion::from_rotation_matrix(&turn) * self.attitude;
    }

    fn smooth_ratios(
        &mut self,
        vel: Option<f64>,
        pos: Option<f64>,
        hgt: Option<f64>,
        mag: Option<f64>,
        dt: f64,
    ) {
        let k = (dt / RATIO_TC_S).min(1.0);
        let s = &mut self.status;
        for (ratio, value) in [
            (&mut s.velocity_ratio, vel),
            (&mut s.pos_horiz_ratio, pos),
            (&mut s.pos_vert_ratio, hgt),
            (&mut s.compass_ratio, mag),
        ] {
            if let Some(v) = value {
                *ratio += (v.min(2.0) - *ratio) * k;
            }
        }
    }

    fn update_status(&mut self, now: SimTime) {
        let since_fix = self
            .last_fix_at
            .map_or(f64::INFINITY, |t| now.micros_since(t) as f64 * 1e-6);
        let gps_lost = since_fix > GPS_TIMEOUT_S;
        let imu_ok = self
            .last_imu_at
            .is_some_and(|t| now.micros_since(t) < 100_000);
        let s = &mut self.status;
        s.attitude = imu_ok;
        if gps_lost && self.had_gps {
            // Dead reckoning: the uncertainty grows until the position is given up.
            let growth =
                ((since_fix - GPS_TIMEOUT_S) / (DEAD_RECKONING_S - GPS_TIMEOUT_S)).min(2.0);
            s.velocity_ratio = s.velocity_ratio.max(growth);
            s.pos_horiz_ratio = s.pos_horiz_ratio.max(growth);
        }
        let position_lost = !self.had_gps || since_fix > DEAD_RECKONING_S;
        s.uninitialized = !self.had_gps && !imu_ok;
        s.velocity_horiz = imu_ok && !position_lost;
        s.velocity_vert = imu_ok;
        s.pos_horiz_rel = imu_ok && !position_lost;
        s.pos_horiz_abs = imu_ok && !position_lost;
        s.pred_pos_horiz_rel = s.pos_horiz_rel;
        s.pred_pos_horiz_abs = imu_ok && (!position_lost || !gps_lost);
        s.pos_vert_abs = imu_ok;
        s.const_pos_mode = position_lost;
        if !imu_ok {
            s.velocity_ratio = 2.0;
            s.pos_horiz_ratio = 2.0;
        }
    }

    /// Heading of the estimate, rad.
    pub fn heading(&self) -> f64 {
        heading_of(&self.attitude)
    }
}
