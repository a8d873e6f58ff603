//! Flying by hand, with ArduCopter's meanings: in LOITER the sticks command horizontal velocity,
//! climb rate and yaw rate, and centred sticks hold position; in ALT_HOLD they command tilt,
//! climb rate and yaw rate; in STABILIZE tilt, throttle and yaw rate. Dead bands and expo
//! shape the sticks; sticks that stop coming for RC_OVERRIDE_TIME are lost, and a vehicle
//! flying on them then holds position (LOITER).

use nalgebra::{Rotation3, Vector2, Vector3};

use super::{Action, Autopilot, Refusal, Severity, hold};
use crate::control::{Estimate, Setpoint, YawTarget};
use crate::params::{PilotConfig, RC_CHANNELS};
use crate::time::SimTime;
use crate::vehicle::FlightMode;
use crate::vehicle::rc::{self, ModeSwitch, Override, RcInput};

/// The pilot's sticks, already in the vehicle's terms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sticks {
    /// Pitch stick: +1 full forward (nose down), −1 full back.
    pub forward: f64,
    /// Roll stick: +1 full right.
    pub right: f64,
    /// Throttle: 0 low, 1 high (0.5 is mid-stick).
    pub throttle: f64,
    /// Yaw stick: +1 full right (clockwise).
    pub yaw: f64,
}

impl Sticks {
    pub const CENTRED: Sticks = Sticks {
        forward: 0.0,
        right: 0.0,
        throttle: 0.5,
        yaw: 0.0,
    };

    fn is_finite(&self) -> bool {
        [self.forward, self.right, self.throttle, self.yaw]
            .iter()
            .all(|x| x.is_finite())
    }
}

/// Horizontal speed below which a released LOITER stick holds position, m/s.
const LOITER_STOPPED: f64 = 0.05;

/// The pilot's input as the autopilot keeps it.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct PilotInput {
    sticks: Option<Sticks>,
    received: Option<SimTime>,
    /// LOITER's shaped horizontal velocity command, NED, m/s.
    loiter_velocity: Vector2<f64>,
    /// Whether the horizontal sticks were in use (the hold point follows the vehicle).
    loiter_moving: bool,
    /// Whether the yaw stick was in use (the heading hold follows the vehicle).
    yawing: bool,
    last_update: Option<SimTime>,
    /// The loss has been handled (LOITER entered, operator told).
    lost_handled: bool,
    /// The RC channels a ground station overrides.
    rc: RcInput,
    /// FLTMODE_CH's switch, and the position it last moved to (not yet taken).
    mode_switch: ModeSwitch,
    switched_to: Option<u8>,
}

/// Expo: a stick in [−1, 1] → a command in [−1, 1]. (The dead band is the RC channel's, RCn_DZ,
/// already applied when the channel was read.)
fn shape(x: f64, expo: f64) -> f64 {
    let y = x.clamp(-1.0, 1.0);
    (1.0 - expo) * y + expo * y * y * y
}

/// Throttle → climb rate (m/s, up positive): zero within the dead band around mid-stick.
fn climb_rate(throttle: f64, c: &PilotConfig) -> f64 {
    let t = throttle.clamp(0.0, 1.0);
    let (low, high) = (0.5 - c.throttle_deadzone, 0.5 + c.throttle_deadzone);
    if t > high {
        (t - high) / (1.0 - high).max(1e-6) * c.climb_rate
    } else if t < low {
        -(low - t) / low.max(1e-6) * c.descent_rate
    } else {
        0.0
    }
}

impl Autopilot {
    /// MANUAL_CONTROL or RC override: the pilot's sticks at `now`.
    pub fn set_sticks(&mut self, sticks: Sticks, now: SimTime) -> Result<(), Refusal> {
        if !sticks.is_finite() {
            return Err(Refusal::new("Sticks: not a number"));
        }
        if self.pilot_input.lost_handled {
            self.say(Severity::Info, "Manual control regained");
        }
        self.pilot_input.sticks = Some(sticks);
        self.pilot_input.received = Some(now);
        self.pilot_input.lost_handled = false;
        Ok(())
    }

    /// RC override (or MANUAL_CONTROL, which arrives as overrides of the stick channels): the
    /// channels at `now`; the sticks are the RCMAP channels read against their calibration.
    pub fn rc_override(&mut self, overrides: &[Override], now: SimTime) -> Result<(), Refusal> {
        self.pilot_input.rc.apply(overrides, now);
        match rc::sticks(
            &self.pilot_input.rc,
            &self.rc,
            now,
            self.pilot.override_timeout,
        ) {
            Some(sticks) => self.set_sticks(sticks, now),
            None => Ok(()),
        }
    }

    /// Every RC channel's PWM now (0: not heard).
    pub fn rc_channels(&self) -> [u16; RC_CHANNELS] {
        self.pilot_input
            .rc
            .all(self.now, self.pilot.override_timeout)
    }

    /// Where the flight-mode switch moved since the last call: its position (0-5) and the
    /// mode FLTMODE1-6 give it (ArduCopter's number; the caller knows the numbers).
    pub fn take_mode_switch(&mut self) -> Option<(u8, u8)> {
        let position = self.pilot_input.switched_to.take()?;
        Some((position, self.rc.flight_modes[usize::from(position)]))
    }

    /// Reads FLTMODE_CH (every update, as ArduCopter's rc_loop does).
    pub(super) fn read_mode_switch(&mut self, now: SimTime) {
        let pwm = self
            .pilot_input
            .rc
            .pwm(self.rc.mode_channel, now, self.pilot.override_timeout);
        if let Some(position) = self.pilot_input.mode_switch.update(pwm, now) {
            self.pilot_input.switched_to = Some(position);
        }
    }

    /// The pilot's sticks now, if any are being received.
    pub fn current_sticks(&self) -> Option<Sticks> {
        self.sticks(self.now)
    }

    pub(super) fn sticks(&self, now: SimTime) -> Option<Sticks> {
        let received = self.pilot_input.received?;
        (now.micros_since(received) as f64 <= self.pilot.override_timeout * 1e6)
            .then_some(self.pilot_input.sticks?)
    }

    /// ArduCopter's throttle check: in the stick modes the throttle must be low to arm.
    pub(super) fn throttle_check(&self, now: SimTime) -> Result<(), Refusal> {
        let Some(s) = self.sticks(now) else {
            return Ok(());
        };
        let too_high = match self.mode {
            FlightMode::Stabilize => s.throttle > 0.05,
            FlightMode::AltHold | FlightMode::Loiter => {
                s.throttle > 0.5 + self.pilot.throttle_deadzone
            }
            _ => false,
        };
        if too_high {
            return Err(Refusal::new("Arm: Throttle too high"));
        }
        Ok(())
    }

    /// Entering a stick mode starts from where the vehicle is, standing still.
    pub(super) fn enter_stick_mode(&mut self, mode: FlightMode) {
        self.pilot_input.loiter_velocity = Vector2::zeros();
        self.pilot_input.loiter_moving = false;
        self.pilot_input.yawing = false;
        self.pilot_input.last_update = None;
        let speed = if mode == FlightMode::Loiter {
            self.pilot.loiter_speed
        } else {
            self.speed_xy
        };
        self.push_action(Action::SetSpeed(speed));
    }

    /// Sticks lost while flying a stick mode: hold position.
    fn sticks_lost(&mut self, estimate: &Estimate, landed: bool) {
        if self.pilot_input.lost_handled || self.pilot_input.received.is_none() {
            return;
        }
        self.pilot_input.lost_handled = true;
        if self.armed && !landed {
            self.say(Severity::Warning, "Manual control lost: holding (LOITER)");
            if self.mode != FlightMode::Loiter {
                let _ = self.set_mode(FlightMode::Loiter, estimate, landed);
            }
        }
    }

    /// The setpoint of the stick modes.
    pub(super) fn stick_setpoint(
        &mut self,
        now: SimTime,
        estimate: &Estimate,
        landed: bool,
    ) -> Setpoint {
        let dt = self
            .pilot_input
            .last_update
            .map_or(0.0, |t| now.micros_since(t) as f64 * 1e-6);
        self.pilot_input.last_update = Some(now);
        let sticks = match self.sticks(now) {
            Some(s) => s,
            None => {
                self.sticks_lost(estimate, landed);
                // No pilot: centred sticks, and in STABILIZE (no altitude hold) the throttle
                // low, as ArduCopter without a radio.
                Sticks {
                    throttle: if self.mode == FlightMode::Stabilize {
                        0.0
                    } else {
                        0.5
                    },
                    ..Sticks::CENTRED
                }
            }
        };
        let c = self.pilot;
        let forward = shape(sticks.forward, c.rp_expo);
        let right = shape(sticks.right, c.rp_expo);
        let yaw_stick = shape(sticks.yaw, c.yaw_expo);
        let yaw = if yaw_stick != 0.0 {
            self.pilot_input.yawing = true;
            YawTarget::Rate(yaw_stick * c.yaw_rate)
        } else {
            if std::mem::take(&mut self.pilot_input.yawing) {
                self.heading = estimate.heading();
            }
            YawTarget::Heading(self.heading)
        };
        match self.mode {
            FlightMode::Loiter => {
                self.loiter(forward, right, sticks.throttle, yaw, dt, estimate, landed)
            }
            FlightMode::AltHold => Setpoint::AttitudeClimb {
                roll: right * c.angle_max,
                pitch: -forward * c.angle_max,
                climb_rate: if landed && sticks.throttle <= 0.5 {
                    0.0
                } else {
                    climb_rate(sticks.throttle, &c)
                },
                yaw,
            },
            _ => Setpoint::AttitudeThrust {
                roll: right * c.angle_max,
                pitch: -forward * c.angle_max,
                thrust_fraction: self.throttle_curve(sticks.throttle),
                yaw,
            },
        }
    }

    /// STABILIZE's throttle: mid-stick is hover thrust, linear on either side.
    fn throttle_curve(&self, throttle: f64) -> f64 {
        let t = throttle.clamp(0.0, 1.0);
        let hover = self.hover_thrust.clamp(0.05, 0.95);
        if t <= 0.5 {
            t / 0.5 * hover
        } else {
            hover + (t - 0.5) / 0.5 * (1.0 - hover)
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn loiter(
        &mut self,
        forward: f64,
        right: f64,
        throttle: f64,
        yaw: YawTarget,
        dt: f64,
        estimate: &Estimate,
        landed: bool,
    ) -> Setpoint {
        let c = self.pilot;
        // The stick's velocity, in the horizontal frame of the vehicle's heading.
        let turn = Rotation3::from_axis_angle(&Vector3::z_axis(), estimate.heading());
        let wanted = (turn * Vector3::new(forward, right, 0.0)).xy() * c.loiter_speed;
        let current = self.pilot_input.loiter_velocity;
        let accel = if wanted.norm() > 1e-9 {
            c.loiter_accel
        } else {
            c.loiter_brake_accel
        };
        let step = wanted - current;
        let max_step = accel * dt;
        let next = if step.norm() > max_step {
            current + step * (max_step / step.norm())
        } else {
            wanted
        };
        self.pilot_input.loiter_velocity = next;
        let climb = if landed && throttle <= 0.5 {
            0.0
        } else {
            climb_rate(throttle, &c)
        };
        let moving = next.norm() > LOITER_STOPPED || wanted.norm() > 1e-9;
        if moving || climb != 0.0 {
            // Flying on the sticks: the hold point follows the vehicle.
            self.pilot_input.loiter_moving = moving;
            self.hold = estimate.position;
            return Setpoint::Velocity {
                velocity: Vector3::new(next.x, next.y, -climb),
                yaw,
            };
        }
        if std::mem::take(&mut self.pilot_input.loiter_moving) {
            self.hold = estimate.position;
        }
        if landed {
            return hold(estimate.position, self.heading);
        }
        Setpoint::Position {
            position: self.hold,
            velocity: Vector3::zeros(),
            yaw,
        }
    }
}
