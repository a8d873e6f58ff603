//! ArduCopter's reactions to its sensors and estimator, with its parameters and texts:
//! the EKF failsafe (ekf_check.cpp: FS_EKF_ACTION, FS_EKF_THRESH), the GPS glitch notice,
//! the crash check (crash_check.cpp: FS_CRASH_CHECK), the thrust-loss check, and the
//! pre-arm checks that need a 3-D fix and a good estimate.

use super::{Autopilot, Severity};
use crate::control::Estimate;
use crate::estimator::EstimatorStatus;
use crate::params::EkfFailsafeAction;
use crate::time::SimTime;
use crate::vehicle::FlightMode;
use crate::vehicle::refusal::Refusal;

/// The EKF check runs at 10 Hz and trips after 10 failures in a row (1 s).
const EKF_CHECK_PERIOD_US: u64 = 100_000;
const EKF_CHECK_ITERATIONS: u32 = 10;
/// Crash: attitude error above 30° with less than 3 m/s² of acceleration, for 2 s.
const CRASH_ANGLE: f64 = 30.0 * std::f64::consts::PI / 180.0;
const CRASH_ACCEL: f64 = 3.0;
const CRASH_SECONDS: f64 = 2.0;
/// Thrust loss: a level attitude asked for (< 15°) and held (< 30° error), a motor at its
/// limit, descending, for 1 s.
const THRUST_LOSS_TILT: f64 = 15.0 * std::f64::consts::PI / 180.0;
const THRUST_LOSS_ERROR: f64 = 30.0 * std::f64::consts::PI / 180.0;
const THRUST_LOSS_SECONDS: f64 = 1.0;

/// What the autopilot is told of its sensors and estimator every step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Health {
    pub ekf: EstimatorStatus,
    /// The GPS has a 3-D fix.
    pub gps_3d_fix: bool,
    pub satellites: u8,
}

impl Default for Health {
    fn default() -> Self {
        Self {
            ekf: EstimatorStatus::healthy(),
            gps_3d_fix: true,
            satellites: 10,
        }
    }
}

/// What the crash and thrust-loss checks read from the controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightSample {
    /// Angle between the thrust direction the controller asks for and the estimate's, rad.
    pub attitude_error: f64,
    /// Tilt of the attitude asked for, rad.
    pub target_tilt: f64,
    /// The estimate's acceleration, gravity removed, NED m/s² (ArduCopter's accel_ef).
    pub acceleration: nalgebra::Vector3<f64>,
    /// The rotor the allocation drives hardest, when it is at its limit (paper order).
    pub saturated_rotor: Option<usize>,
    /// Vertical speed, NED m/s (positive down).
    pub climb_down: f64,
}

#[derive(Clone, Copy, Debug, Default)]
pub(super) struct HealthState {
    pub(super) health: Option<Health>,
    next_ekf_check: SimTime,
    ekf_fail_count: u32,
    ekf_failsafe: bool,
    /// EKF3 says its variances are bad (sent once per episode: "EKF variance").
    variance_reported: bool,
    gps_glitching: bool,
    /// 1 Hz low-pass of the acceleration (crash check), m/s².
    accel_filtered: nalgebra::Vector3<f64>,
    crash_since: Option<SimTime>,
    /// How often the crash check has disarmed the vehicle.
    crashes: u32,
    thrust_loss_since: Option<SimTime>,
    thrust_loss_reported: bool,
}

impl Autopilot {
    /// The sensors' and estimator's state this step (called before `update`).
    pub fn set_health(&mut self, health: Health) {
        self.health_state.health = Some(health);
    }

    /// The health last reported.
    pub fn health(&self) -> Health {
        self.health_state.health.unwrap_or_default()
    }

    /// Whether the estimate has a horizontal position (modes that need one may be entered).
    pub fn has_position(&self) -> bool {
        self.health().ekf.has_position()
    }

    /// Whether the EKF failsafe is active.
    pub fn ekf_failsafe(&self) -> bool {
        self.health_state.ekf_failsafe
    }

    /// How often the crash check (FS_CRASH_CHECK) has disarmed the vehicle.
    pub fn crash_disarms(&self) -> u32 {
        self.health_state.crashes
    }

    /// Whether the pre-arm checks on the sensors and estimate pass now (SYS_STATUS's
    /// PREARM_CHECK bit, QGroundControl's "Ready to fly").
    pub fn prearm_ok(&self) -> bool {
        self.prearm_sensor_checks().is_ok()
    }

    /// ArduCopter's pre-arm checks on the GPS and the estimate.
    pub(super) fn prearm_sensor_checks(&self) -> Result<(), Refusal> {
        let h = self.health();
        if !h.ekf.attitude {
            return Err(Refusal::new("PreArm: EKF attitude is bad"));
        }
        if self.mode.requires_position() {
            if !h.gps_3d_fix {
                return Err(Refusal::new("PreArm: Need 3D Fix"));
            }
            if !h.ekf.has_position() {
                return Err(Refusal::new("PreArm: Need Position Estimate"));
            }
        }
        let thresh = self.failsafe.ekf_thresh;
        if h.ekf.velocity_ratio >= thresh
            || h.ekf.pos_horiz_ratio >= thresh
            || h.ekf.pos_vert_ratio >= thresh
        {
            return Err(Refusal::new("PreArm: EKF variance"));
        }
        Ok(())
    }

    /// The 10 Hz EKF check and the GPS glitch notice (called every step from `update`).
    pub(super) fn health_checks(&mut self, now: SimTime, estimate: &Estimate, landed: bool) {
        let Some(h) = self.health_state.health else {
            return;
        };
        if h.ekf.gps_glitching != self.health_state.gps_glitching {
            self.health_state.gps_glitching = h.ekf.gps_glitching;
            if h.ekf.gps_glitching {
                self.say(Severity::Critical, "GPS Glitch or Compass error");
            } else {
                self.say(Severity::Critical, "Glitch cleared");
            }
        }
        if now < self.health_state.next_ekf_check {
            return;
        }
        self.health_state.next_ekf_check = now.after_micros(EKF_CHECK_PERIOD_US);
        let t = self.failsafe.ekf_thresh;
        let e = &h.ekf;
        let over = [e.compass_ratio, e.velocity_ratio, e.pos_horiz_ratio]
            .iter()
            .filter(|r| **r >= t)
            .count();
        let bad = over >= 2 || e.velocity_ratio >= 2.0 * t || !e.has_position() && self.armed;
        if !bad || !self.armed || landed {
            self.health_state.ekf_fail_count = 0;
            if self.health_state.ekf_failsafe && !bad {
                self.health_state.ekf_failsafe = false;
                self.health_state.variance_reported = false;
                self.say(Severity::Critical, "EKF Failsafe Cleared");
            }
            return;
        }
        if self.health_state.ekf_fail_count < EKF_CHECK_ITERATIONS {
            self.health_state.ekf_fail_count += 1;
            if self.health_state.ekf_fail_count == EKF_CHECK_ITERATIONS {
                if !self.health_state.variance_reported {
                    self.health_state.variance_reported = true;
                    self.say(Severity::Critical, "EKF variance");
                }
                self.health_state.ekf_failsafe = true;
                self.ekf_failsafe_action(estimate, landed);
            }
        }
    }

    fn ekf_failsafe_action(&mut self, estimate: &Estimate, landed: bool) {
        let needs_position = matches!(
            self.mode,
            FlightMode::Guided
                | FlightMode::Loiter
                | FlightMode::Auto
                | FlightMode::Rtl
                | FlightMode::Brake
        );
        let action = self.failsafe.ekf_action;
        if !needs_position && action != EkfFailsafeAction::LandAlways {
            return;
        }
        let (mode, name) = match action {
            EkfFailsafeAction::AltHold => (FlightMode::AltHold, "ALT_HOLD"),
            _ => (FlightMode::Land, "LAND"),
        };
        if self.mode != mode && self.force_mode(mode, estimate, landed) {
            self.say(
                Severity::Critical,
                format!("EKF Failsafe: changed to {name} Mode"),
            );
        }
    }

    /// The crash and thrust-loss checks (called every step with the controller's output).
    pub fn flight_checks(&mut self, now: SimTime, sample: &FlightSample, landed: bool, dt: f64) {
        let k = (dt / 1.0).min(1.0);
        let s = &mut self.health_state;
        s.accel_filtered += (sample.acceleration - s.accel_filtered) * k;
        if !self.armed || landed {
            s.crash_since = None;
            s.thrust_loss_since = None;
            return;
        }
        // Crash check.
        let crashing = self.failsafe.crash_check
            && s.accel_filtered.norm() < CRASH_ACCEL
            && sample.attitude_error > CRASH_ANGLE;
        if crashing {
            let since = *s.crash_since.get_or_insert(now);
            if now.micros_since(since) as f64 * 1e-6 >= CRASH_SECONDS {
                s.crash_since = None;
                s.crashes += 1;
                self.armed = false;
                self.takeoff_pending = false;
                self.say(Severity::Emergency, "Crash: Disarming");
                return;
            }
        } else {
            s.crash_since = None;
        }
        // Thrust loss.
        let losing = sample.target_tilt < THRUST_LOSS_TILT
            && sample.attitude_error < THRUST_LOSS_ERROR
            && sample.saturated_rotor.is_some()
            && sample.climb_down > 0.0;
        match (losing, sample.saturated_rotor) {
            (true, Some(rotor)) => {
                let since = *s.thrust_loss_since.get_or_insert(now);
                if now.micros_since(since) as f64 * 1e-6 >= THRUST_LOSS_SECONDS
                    && !s.thrust_loss_reported
                {
                    s.thrust_loss_reported = true;
                    let output = crate::frames::arducopter_output_of_rotor(rotor);
                    self.say(
                        Severity::Emergency,
                        format!("Potential Thrust Loss ({output})"),
                    );
                }
            }
            _ => s.thrust_loss_since = None,
        }
    }
}
