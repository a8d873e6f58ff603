//! Failsafes, with ArduCopter's parameters and meanings: GCS heartbeat lost (FS_GCS_*),
//! battery low and critical (BATT_*), and the cylinder geofence (FENCE_*). Each fires once per
//! event, tells the operator why, and changes mode; a regained link does not change it back.

use nalgebra::Vector3;

use super::{Autopilot, Severity};
use crate::control::Estimate;
use crate::params::FailsafeAction;
use crate::time::SimTime;
use crate::vehicle::FlightMode;
use crate::vehicle::refusal::Refusal;

/// Which failsafes are active (each is cleared when its cause goes away, except the battery's).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct FailsafeState {
    /// When the GCS (SYSID_MYGCS) was last heard; None: never (the GCS failsafe is then off).
    gcs_heard: Option<SimTime>,
    gcs: bool,
    /// Since when the voltage has been below BATT_LOW_VOLT.
    batt_low_since: Option<SimTime>,
    batt_low: bool,
    batt_critical: bool,
    fence: bool,
}

/// Which failsafes are active now, for observers (the training recorder).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ActiveFailsafes {
    pub gcs: bool,
    pub battery: bool,
    pub fence: bool,
    pub ekf: bool,
}

/// Battery readings for the failsafe.
#[derive(Clone, Copy, Debug)]
pub struct BatteryReading {
    pub voltage: f64,
    pub consumed_mah: f64,
    pub capacity_mah: f64,
}

impl Autopilot {
    /// A heartbeat (or stick input) from the operator's GCS.
    pub fn gcs_heard(&mut self, now: SimTime) {
        self.failsafe_state.gcs_heard = Some(now);
        if std::mem::take(&mut self.failsafe_state.gcs) {
            self.say(Severity::Warning, "GCS Failsafe Cleared");
        }
    }

    /// Whether a failsafe is active (the heartbeat then reports MAV_STATE_CRITICAL).
    pub fn failsafe_active(&self) -> bool {
        let f = &self.failsafe_state;
        f.gcs || f.batt_low || f.batt_critical || f.fence
    }

    /// Each failsafe's state (the EKF's too).
    pub fn active_failsafes(&self) -> ActiveFailsafes {
        let f = &self.failsafe_state;
        ActiveFailsafes {
            gcs: f.gcs,
            battery: f.batt_low || f.batt_critical,
            fence: f.fence,
            ekf: self.ekf_failsafe(),
        }
    }

    /// Checks the battery against BATT_LOW_* and BATT_CRT_* (called every step).
    pub fn battery_reading(
        &mut self,
        now: SimTime,
        b: BatteryReading,
        estimate: &Estimate,
        landed: bool,
    ) {
        let c = self.failsafe;
        let remaining = b.capacity_mah - b.consumed_mah;
        let critical = (c.batt_crt_volt > 0.0 && b.voltage < c.batt_crt_volt)
            || (c.batt_crt_mah > 0.0 && remaining < c.batt_crt_mah);
        let low_volt = c.batt_low_volt > 0.0 && b.voltage < c.batt_low_volt;
        let since = if low_volt {
            Some(*self.failsafe_state.batt_low_since.get_or_insert(now))
        } else {
            self.failsafe_state.batt_low_since = None;
            None
        };
        let low = since.is_some_and(|s| now.micros_since(s) as f64 >= c.batt_low_timer * 1e6)
            || (c.batt_low_mah > 0.0 && remaining < c.batt_low_mah);
        if critical && !self.failsafe_state.batt_critical {
            self.failsafe_state.batt_critical = true;
            self.failsafe_state.batt_low = true;
            self.say(
                Severity::Critical,
                format!(
                    "Battery 1 is critical {:.2}V used {:.0} mAh",
                    b.voltage, b.consumed_mah
                ),
            );
            self.failsafe_action(c.batt_crt_action, "Battery Failsafe", estimate, landed);
        } else if low && !self.failsafe_state.batt_low {
            self.failsafe_state.batt_low = true;
            self.say(
                Severity::Warning,
                format!(
                    "Battery 1 is low {:.2}V used {:.0} mAh",
                    b.voltage, b.consumed_mah
                ),
            );
            self.failsafe_action(c.batt_low_action, "Battery Failsafe", estimate, landed);
        }
    }

    /// The GCS and fence checks (every autopilot update).
    pub(super) fn failsafe_checks(&mut self, now: SimTime, estimate: &Estimate, landed: bool) {
        let c = self.failsafe;
        if c.gcs != FailsafeAction::None
            && !self.failsafe_state.gcs
            && let Some(heard) = self.failsafe_state.gcs_heard
            && now.micros_since(heard) as f64 > c.gcs_timeout * 1e6
            && self.armed
        {
            self.failsafe_state.gcs = true;
            let pilot_mode = matches!(
                self.mode,
                FlightMode::Stabilize | FlightMode::AltHold | FlightMode::Loiter
            );
            let landing = self.mode == FlightMode::Land
                || self.mode == FlightMode::Rtl && self.rtl == super::RtlPhase::Land;
            if landed {
                self.failsafe_action(c.gcs, "GCS Failsafe", estimate, landed);
            } else if c.gcs_continue_pilot && pilot_mode {
                self.say(Severity::Warning, "GCS Failsafe - Continuing Pilot Control");
            } else if c.gcs_continue_auto && self.mode == FlightMode::Auto {
                self.say(Severity::Warning, "GCS Failsafe - Continuing Auto Mode");
            } else if c.continue_landing && landing {
                self.say(Severity::Warning, "GCS Failsafe - Continuing Landing");
            } else {
                self.failsafe_action(c.gcs, "GCS Failsafe", estimate, landed);
            }
        }

        let f = self.fence;
        if f.enabled && self.armed && !landed {
            let breach = self.fence_breach(estimate.position);
            if let Some(what) = breach
                && !self.failsafe_state.fence
            {
                self.failsafe_state.fence = true;
                self.say(Severity::Notice, format!("{what} breached"));
                self.failsafe_action(f.action, "Fence breach", estimate, landed);
            } else if breach.is_none() && self.failsafe_state.fence {
                self.failsafe_state.fence = false;
            }
        } else {
            self.failsafe_state.fence = false;
        }
    }

    /// Which fences `position` (local NED) is outside of, if any.
    fn fence_breach(&self, position: Vector3<f64>) -> Option<&'static str> {
        let f = self.fence;
        let height = self.home.z - position.z;
        let distance = (position - self.home).xy().norm();
        let alt = f.altitude && height > f.alt_max;
        let circle = f.circle && distance > f.radius;
        match (alt, circle) {
            (true, true) => Some("Max Alt and Circle fences"),
            (true, false) => Some("Max Alt fence"),
            (false, true) => Some("Circle fence"),
            (false, false) => None,
        }
    }

    /// A guided target must lie inside the fence by FENCE_MARGIN.
    pub(super) fn check_fence(&self, what: &str, target: &Vector3<f64>) -> Result<(), Refusal> {
        let f = self.fence;
        if !f.enabled {
            return Ok(());
        }
        let height = self.home.z - target.z;
        let distance = (target - self.home).xy().norm();
        if f.altitude && height > f.alt_max - f.margin {
            return Err(Refusal::new(format!(
                "{what}: {height:.0} m is above the fence ({:.0} m)",
                f.alt_max - f.margin
            )));
        }
        if f.circle && distance > f.radius - f.margin {
            return Err(Refusal::new(format!(
                "{what}: {distance:.0} m out is outside the fence"
            )));
        }
        Ok(())
    }

    fn failsafe_action(
        &mut self,
        action: FailsafeAction,
        name: &str,
        estimate: &Estimate,
        landed: bool,
    ) {
        if action == FailsafeAction::None {
            self.say(Severity::Warning, name.to_string());
            return;
        }
        if landed {
            if self.armed {
                self.armed = false;
                self.takeoff_pending = false;
                self.say(Severity::Warning, format!("{name} - Disarming"));
            }
            return;
        }
        self.say(Severity::Warning, name.to_string());
        let mode = match action {
            FailsafeAction::Rtl => FlightMode::Rtl,
            FailsafeAction::Land => FlightMode::Land,
            FailsafeAction::Brake => FlightMode::Brake,
            FailsafeAction::None => return,
        };
        if self.set_mode(mode, estimate, landed).is_err() {
            let _ = self.set_mode(FlightMode::Land, estimate, landed);
        }
    }
}
