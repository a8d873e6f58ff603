//! Coming down: LAND's descent, RTL's climb, return and landing, and the disarm once landed
//! (at once after a landing, after LAND_DISARM_DELAY otherwise).

use nalgebra::{Vector2, Vector3};

use super::{Autopilot, Severity, hold};
use crate::control::{Estimate, Setpoint, YawTarget};
use crate::time::SimTime;
use crate::vehicle::FlightMode;

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum RtlPhase {
    Climb { altitude_down: f64 },
    Return { altitude_down: f64 },
    Land,
}

/// Horizontal distance at which RTL's return leg counts as arrived, m.
const RTL_ARRIVAL_M: f64 = 1.0;

impl Autopilot {
    /// RTL's first leg: up to RTL_ALT above home, or on at the height the vehicle is at if it
    /// is higher already.
    pub(super) fn rtl_climb(&self, here: &Vector3<f64>) -> RtlPhase {
        RtlPhase::Climb {
            altitude_down: (self.home.z - self.config.rtl_alt).min(here.z),
        }
    }

    pub(super) fn landing_checks(&mut self, now: SimTime, landed: bool) {
        if !landed {
            self.landed_since = None;
            if self.was_landed && self.armed {
                self.takeoff_pending = false;
            }
            self.was_landed = false;
            return;
        }
        self.was_landed = true;
        if self.launcher.is_armed() {
            self.launcher.on_landed();
            self.say(Severity::Notice, "Launcher safe (landed)");
        }
        if !self.armed {
            return;
        }
        let since = *self.landed_since.get_or_insert(now);
        let auto_landing = self.mode == FlightMode::Auto && self.auto_landing();
        if matches!(self.mode, FlightMode::Land)
            || matches!(self.mode, FlightMode::Rtl) && self.rtl == RtlPhase::Land
            || auto_landing
        {
            if self.takeoff_pending {
                return;
            }
            self.armed = false;
            self.say(Severity::Info, "Landed: disarming motors");
            if auto_landing {
                let here = self.hold;
                self.auto_landed(here);
            }
            return;
        }
        if self.takeoff_pending {
            return;
        }
        if self.config.disarm_delay > 0.0
            && now.micros_since(since) as f64 >= self.config.disarm_delay * 1e6
        {
            self.armed = false;
            self.say(Severity::Info, "Auto disarmed (landed)");
        }
    }

    pub(super) fn land_setpoint(&self, estimate: &Estimate, north_east: Vector2<f64>) -> Setpoint {
        let height = self.home.z - estimate.position.z;
        let rate = if height > self.landing.alt_low {
            self.speed_down
        } else {
            self.landing.speed
        };
        Setpoint::HorizontalClimb {
            north_east,
            climb_rate: -rate,
            yaw: YawTarget::Heading(self.heading),
        }
    }

    pub(super) fn rtl_setpoint(&mut self, estimate: &Estimate) -> Setpoint {
        let here = estimate.position;
        match self.rtl {
            RtlPhase::Climb { altitude_down } => {
                if here.z <= altitude_down + 0.5 {
                    self.rtl = RtlPhase::Return { altitude_down };
                }
                hold(
                    Vector3::new(self.hold.x, self.hold.y, altitude_down),
                    self.heading,
                )
            }
            RtlPhase::Return { altitude_down } => {
                let target = Vector3::new(self.home.x, self.home.y, altitude_down);
                if (here.xy() - target.xy()).norm() < RTL_ARRIVAL_M
                    && estimate.velocity.norm() < 0.5
                {
                    self.rtl = RtlPhase::Land;
                    self.hold = target;
                }
                hold(target, self.heading)
            }
            RtlPhase::Land => self.land_setpoint(estimate, self.home.xy()),
        }
    }
}
