//! GUIDED: the target a ground station sets (a point, a velocity, or both), the take-off, and
//! the velocity timeout. Each request is refused outside GUIDED, on the ground (but for the
//! take-off) and for numbers that are not finite.

use nalgebra::Vector3;

use super::{Autopilot, Severity, hold};
use crate::control::{Estimate, Setpoint, YawTarget};
use crate::time::SimTime;
use crate::vehicle::FlightMode;
use crate::vehicle::refusal::Refusal;

/// What GUIDED is flying to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GuidedTarget {
    /// Hold or go to a point; heading None keeps the current heading target.
    Position {
        position: Vector3<f64>,
        heading: f64,
    },
    /// Fly a velocity (refreshed by the GCS), with a position feed-forward target if given.
    Velocity {
        velocity: Vector3<f64>,
        yaw: YawTarget,
        received: SimTime,
    },
    /// Position with a velocity feed-forward.
    PositionVelocity {
        position: Vector3<f64>,
        velocity: Vector3<f64>,
        heading: f64,
    },
}

impl Autopilot {
    /// GUIDED take-off to `altitude` m above home.
    pub fn takeoff(
        &mut self,
        altitude: f64,
        estimate: &Estimate,
        landed: bool,
    ) -> Result<(), Refusal> {
        if self.mode != FlightMode::Guided {
            return Err(Refusal::new(format!(
                "Takeoff: not in GUIDED (mode {})",
                self.mode.name()
            )));
        }
        if !self.armed {
            return Err(Refusal::new("Takeoff: motors not armed"));
        }
        if !landed {
            return Err(Refusal::new("Takeoff: already flying"));
        }
        let altitude = if altitude > 0.0 {
            altitude
        } else {
            self.config.takeoff_alt
        };
        if !(altitude.is_finite() && altitude > 0.0 && altitude <= 1000.0) {
            return Err(Refusal::new(format!(
                "Takeoff: altitude {altitude} m out of range (0, 1000]"
            )));
        }
        let mut target = estimate.position;
        target.z = self.home.z - altitude;
        self.guided = GuidedTarget::Position {
            position: target,
            heading: estimate.heading(),
        };
        self.takeoff_pending = true;
        self.say(Severity::Info, format!("Takeoff to {altitude:.1} m"));
        Ok(())
    }

    fn require_guided(&self, what: &str) -> Result<(), Refusal> {
        if self.mode == FlightMode::Guided {
            Ok(())
        } else {
            Err(Refusal::new(format!(
                "{what}: not in GUIDED (mode {})",
                self.mode.name()
            )))
        }
    }

    /// A guided target needs GUIDED, a vehicle in the air (or taking off) and finite numbers.
    fn check_guided_target(
        &self,
        what: &str,
        landed: bool,
        vectors: &[&Vector3<f64>],
    ) -> Result<(), Refusal> {
        self.require_guided(what)?;
        if landed && !self.takeoff_pending {
            return Err(Refusal::new(format!(
                "{what}: vehicle is on the ground (take off first)"
            )));
        }
        if vectors.iter().all(|v| v.iter().all(|x| x.is_finite())) {
            Ok(())
        } else {
            Err(Refusal::new(format!("{what}: not a finite number")))
        }
    }

    /// GUIDED: go to a local NED point; `heading` None keeps the current heading target.
    pub fn goto(
        &mut self,
        position: Vector3<f64>,
        heading: Option<f64>,
        landed: bool,
    ) -> Result<(), Refusal> {
        self.check_guided_target("Guided target", landed, &[&position])?;
        self.check_fence("Guided target", &position)?;
        let heading = heading.unwrap_or(self.current_heading_target());
        self.guided = GuidedTarget::Position { position, heading };
        Ok(())
    }

    /// GUIDED: fly a velocity until it is not refreshed for the velocity timeout.
    pub fn fly_velocity(
        &mut self,
        velocity: Vector3<f64>,
        yaw: Option<YawTarget>,
        now: SimTime,
        landed: bool,
    ) -> Result<(), Refusal> {
        self.check_guided_target("Guided velocity", landed, &[&velocity])?;
        let yaw = yaw.unwrap_or(YawTarget::Heading(self.current_heading_target()));
        self.guided = GuidedTarget::Velocity {
            velocity,
            yaw,
            received: now,
        };
        Ok(())
    }

    /// GUIDED: position with a velocity feed-forward.
    pub fn fly_position_velocity(
        &mut self,
        position: Vector3<f64>,
        velocity: Vector3<f64>,
        heading: Option<f64>,
        landed: bool,
    ) -> Result<(), Refusal> {
        self.check_guided_target("Guided target", landed, &[&position, &velocity])?;
        self.check_fence("Guided target", &position)?;
        let heading = heading.unwrap_or(self.current_heading_target());
        self.guided = GuidedTarget::PositionVelocity {
            position,
            velocity,
            heading,
        };
        Ok(())
    }

    /// CONDITION_YAW: turn to `heading` (rad) in GUIDED, keeping the position target.
    pub fn set_heading(&mut self, heading: f64) -> Result<(), Refusal> {
        self.require_guided("Yaw")?;
        if !heading.is_finite() {
            return Err(Refusal::new("Yaw: heading is not a number"));
        }
        match &mut self.guided {
            GuidedTarget::Position { heading: h, .. }
            | GuidedTarget::PositionVelocity { heading: h, .. } => *h = heading,
            GuidedTarget::Velocity { yaw, .. } => *yaw = YawTarget::Heading(heading),
        }
        Ok(())
    }

    fn current_heading_target(&self) -> f64 {
        match self.guided {
            GuidedTarget::Position { heading, .. }
            | GuidedTarget::PositionVelocity { heading, .. } => heading,
            GuidedTarget::Velocity {
                yaw: YawTarget::Heading(h),
                ..
            } => h,
            GuidedTarget::Velocity { .. } => self.heading,
        }
    }

    pub(super) fn guided_setpoint(&mut self, now: SimTime, estimate: &Estimate) -> Setpoint {
        match self.guided {
            GuidedTarget::Position { position, heading } => hold(position, heading),
            GuidedTarget::PositionVelocity {
                position,
                velocity,
                heading,
            } => Setpoint::Position {
                position,
                velocity,
                yaw: YawTarget::Heading(heading),
            },
            GuidedTarget::Velocity {
                velocity,
                yaw,
                received,
            } => {
                if now.micros_since(received) as f64 > self.config.velocity_timeout * 1e6 {
                    // Stale velocity: stop and hold where we are (ArduCopter's guided timeout).
                    let heading = estimate.heading();
                    self.guided = GuidedTarget::Position {
                        position: estimate.position,
                        heading,
                    };
                    self.say(Severity::Warning, "Guided velocity timed out: holding");
                    hold(estimate.position, heading)
                } else {
                    Setpoint::Velocity { velocity, yaw }
                }
            }
        }
    }
}
