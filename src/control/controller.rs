//! The cascade: position → velocity → acceleration/thrust vector → attitude → body rates →
//! torques → allocation (inverse of eq 7) → rotor speeds.

use nalgebra::{UnitQuaternion, Vector2, Vector3, Vector4};

use super::allocation::{Allocation, Allocator};
use super::attitude::{HeadingShaping, attitude_from_body_down, heading_rate, tilt_rate_target};
use super::config::ControllerConfig;
use super::estimate::Estimate;
use super::position::{
    OutputClamp, Translation, VelocityLoop, limit_vertical, velocity_for_position,
};
use super::rate::{RateGains, RateLoop};
use super::setpoint::{Setpoint, YawTarget};
use super::shaping::{limit_xy, wrap_pi};
use crate::dynamics::Airframe;

/// How far a rate-driven heading target may run ahead of the vehicle, rad.
const HEADING_LEAD_MAX: f64 = 0.5;
/// Least upward specific force the position loops may ask for, as a share of g (never free-fall).
const MIN_LIFT_SHARE: f64 = 0.1;

/// What the outer loops hand the inner ones, held between outer updates.
#[derive(Clone, Copy, Debug, PartialEq)]
struct OuterOutput {
    attitude_target: UnitQuaternion<f64>,
    heading_target: f64,
    /// World down-axis rate, rad/s.
    heading_rate: f64,
    /// N.
    thrust: f64,
    velocity_target: Option<Vector3<f64>>,
    acceleration_target: Option<Vector3<f64>>,
}

/// One update's result: the rotor commands and the targets each loop worked to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput {
    pub rotor_speed: Vector4<f64>,
    /// Collective thrust the loops asked for, N.
    pub thrust_demand: f64,
    pub attitude_target: UnitQuaternion<f64>,
    /// FRD, rad/s.
    pub rate_target: Vector3<f64>,
    /// NED, m/s (the shaped target), where a velocity loop ran.
    pub velocity_target: Option<Vector3<f64>>,
    /// NED, m/s², where a velocity loop ran.
    pub acceleration_target: Option<Vector3<f64>>,
    /// Heading the heading loop worked to, rad.
    pub heading_target: f64,
    pub allocation: Allocation,
}

#[derive(Clone, Debug)]
pub struct FlightController {
    config: ControllerConfig,
    allocator: Allocator,
    velocity_loop: VelocityLoop,
    rate_loop: RateLoop,
    /// Heading target of a rate command, integrated.
    heading_hold: Option<f64>,
    /// Heading acceleration the heading loop may use, rad/s² (derived from the airframe).
    yaw_accel: f64,
    tan_tilt_max: f64,
    clamp: OutputClamp,
    last_allocation: Option<Allocation>,
    /// The outer loops' latest result and the time since they ran, s.
    outer: Option<OuterOutput>,
    outer_elapsed: f64,
}

impl FlightController {
    pub fn new(config: ControllerConfig) -> Self {
        let allocator = Allocator::new(&config.airframe, config.limits.omega_min);
        let mut c = Self {
            config,
            allocator,
            velocity_loop: VelocityLoop::default(),
            rate_loop: RateLoop::default(),
            heading_hold: None,
            yaw_accel: 0.0,
            tan_tilt_max: 0.0,
            clamp: OutputClamp::default(),
            last_allocation: None,
            outer: None,
            outer_elapsed: 0.0,
        };
        c.derive_limits();
        c
    }

    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// Heading acceleration the heading loop plans with, rad/s².
    pub fn yaw_accel_limit(&self) -> f64 {
        self.yaw_accel
    }

    /// Tells the controller the airframe has changed (e.g. a rocket has left: new mass,
    /// inertia and arms), as a real autopilot would be told.
    pub fn set_airframe(&mut self, airframe: Airframe) {
        self.config.airframe = airframe;
        self.allocator = Allocator::new(&airframe, self.config.limits.omega_min);
        self.derive_limits();
    }

    /// New tuning, limits or airframe (a parameter change); loop state is kept.
    pub fn set_config(&mut self, config: ControllerConfig) {
        self.config = config;
        self.allocator = Allocator::new(&config.airframe, config.limits.omega_min);
        self.derive_limits();
    }

    /// Forgets all loop state (integrators, shaped targets).
    pub fn reset(&mut self) {
        self.velocity_loop.reset();
        self.rate_loop.reset();
        self.heading_hold = None;
        self.clamp = OutputClamp::default();
        self.last_allocation = None;
        self.outer = None;
        self.outer_elapsed = 0.0;
    }

    fn derive_limits(&mut self) {
        let af = &self.config.airframe;
        let weight = af.mass * self.config.gravity;
        let yaw_torque = self.allocator.yaw_torque_available(weight);
        self.yaw_accel = self.config.limits.yaw_accel_share * yaw_torque / af.inertia[(2, 2)];
        self.tan_tilt_max = self.config.limits.tilt_max.tan();
    }

    fn thrust_max(&self) -> f64 {
        let af = &self.config.airframe;
        4.0 * af.thrust_coefficient * af.omega_max * af.omega_max
    }

    /// Runs the loops once: the inner ones (attitude, rate, allocation) every call, the outer
    /// ones (position, velocity, thrust vector, heading) at `outer_rate_hz`, as autopilots do.
    /// `landed` (from the land detector) stops all integration, and while the loops ask for no
    /// more than the weight the rotors idle at the armed spin.
    pub fn update(
        &mut self,
        estimate: &Estimate,
        setpoint: &Setpoint,
        landed: bool,
        dt: f64,
    ) -> ControlOutput {
        self.outer_elapsed += dt;
        let outer = match self.outer {
            Some(o) if !landed && self.outer_elapsed < self.config.outer_period - 1e-9 => o,
            _ => {
                let o = self.outer(estimate, setpoint, landed, self.outer_elapsed);
                self.outer_elapsed = 0.0;
                self.outer = Some(o);
                o
            }
        };
        self.inner(estimate, &outer, landed, dt)
    }

    /// Position → velocity → acceleration → thrust vector and attitude target; heading rate.
    fn outer(
        &mut self,
        estimate: &Estimate,
        setpoint: &Setpoint,
        landed: bool,
        dt: f64,
    ) -> OuterOutput {
        let (gains, limits) = (self.config.gains, self.config.limits);
        let (gains, limits) = (&gains, &limits);
        let mass = self.config.airframe.mass;
        let g = self.config.gravity;
        let heading_now = estimate.heading();

        let (heading_target, yaw_ff) = match setpoint.yaw() {
            YawTarget::Heading(h) => {
                self.heading_hold = Some(h);
                (h, 0.0)
            }
            YawTarget::Rate(r) => {
                let r = r.clamp(-limits.yaw_rate_max, limits.yaw_rate_max);
                let held = self.heading_hold.unwrap_or(heading_now) + r * dt;
                let lead = wrap_pi(held - heading_now).clamp(-HEADING_LEAD_MAX, HEADING_LEAD_MAX);
                let h = wrap_pi(heading_now + lead);
                self.heading_hold = Some(h);
                (h, r)
            }
        };

        if landed {
            self.velocity_loop.reset();
            self.rate_loop.reset();
        }

        // Translation: which velocity to fly, and the acceleration for it.
        let velocity_target = match *setpoint {
            Setpoint::Position {
                position, velocity, ..
            } => Some((
                velocity_for_position(position - estimate.position, velocity, gains, limits),
                true,
            )),
            Setpoint::Velocity { velocity, .. } => Some((
                limit_vertical(limit_xy(velocity, limits.speed_xy), limits),
                true,
            )),
            Setpoint::HorizontalClimb {
                north_east,
                climb_rate,
                ..
            } => {
                let error = Vector2::new(north_east.x, north_east.y) - estimate.position.xy();
                let mut v = velocity_for_position(
                    Vector3::new(error.x, error.y, 0.0),
                    Vector3::zeros(),
                    gains,
                    limits,
                );
                v.z = -climb_rate;
                Some((limit_vertical(v, limits), true))
            }
            Setpoint::AttitudeClimb { climb_rate, .. } => Some((
                limit_vertical(Vector3::new(0.0, 0.0, -climb_rate), limits),
                false,
            )),
            Setpoint::AttitudeThrust { .. } => None,
        };
        let accel = velocity_target.map(|(v, horizontal)| {
            let mode = if horizontal {
                Translation::HorizontalVelocity(v)
            } else {
                Translation::HorizontalFree
            };
            self.velocity_loop
                .update(v, mode, estimate.velocity, self.clamp, (gains, limits), dt)
        });
        if velocity_target.is_none() {
            self.velocity_loop.reset();
        }

        // Thrust vector → attitude target and collective thrust.
        let body_down_now = estimate.attitude * Vector3::z();
        let mut clamp = OutputClamp::default();
        let (attitude_target, thrust) = match *setpoint {
            Setpoint::AttitudeClimb { roll, pitch, .. }
            | Setpoint::AttitudeThrust { roll, pitch, .. } => {
                let (roll, pitch) = limit_tilt(roll, pitch, limits.tilt_max);
                let q = UnitQuaternion::from_euler_angles(roll, pitch, heading_target);
                let thrust = match *setpoint {
                    Setpoint::AttitudeThrust {
                        thrust_fraction, ..
                    } => thrust_fraction.clamp(0.0, 1.0) * self.thrust_max(),
                    _ => {
                        let lift = (g - accel.map_or(0.0, |a| a.z)).max(MIN_LIFT_SHARE * g);
                        mass * lift / body_down_now.z.max(0.5)
                    }
                };
                (q, thrust)
            }
            _ => {
                let a = accel.unwrap_or_else(Vector3::zeros);
                let mut f = a - Vector3::new(0.0, 0.0, g);
                f.z = f.z.min(-MIN_LIFT_SHARE * g);
                let horizontal_max = -f.z * self.tan_tilt_max;
                if f.x * f.x + f.y * f.y > horizontal_max * horizontal_max {
                    clamp.horizontal = true;
                    f = limit_xy(f, horizontal_max);
                }
                let body_down = -f.normalize();
                let q = attitude_from_body_down(body_down, heading_target);
                (q, (mass * -f.dot(&body_down_now)).max(0.0))
            }
        };
        let thrust_max = self.thrust_max();
        clamp.vertical_up = thrust >= thrust_max;
        clamp.vertical_down = thrust <= 0.0;
        self.clamp = clamp;

        let heading_rate = heading_rate(
            heading_now,
            heading_target,
            yaw_ff,
            &HeadingShaping {
                p: gains.attitude_yaw_p,
                accel: self.yaw_accel,
                rate_max: limits.yaw_rate_max,
            },
        );
        OuterOutput {
            attitude_target,
            heading_target,
            heading_rate,
            thrust,
            velocity_target: velocity_target.and(self.velocity_loop.shaped_target()),
            acceleration_target: accel,
        }
    }

    /// Attitude → body rates → torques → allocation, every call.
    fn inner(
        &mut self,
        estimate: &Estimate,
        outer: &OuterOutput,
        landed: bool,
        dt: f64,
    ) -> ControlOutput {
        let (gains, limits) = (&self.config.gains, &self.config.limits);
        let thrust = outer.thrust;
        let thrust_max = self.thrust_max();
        // A heading rate turns about the world's down axis; express it in the body.
        let rate_target = tilt_rate_target(
            &estimate.attitude,
            &outer.attitude_target,
            gains.attitude_roll_pitch_p,
        ) + estimate.attitude.inverse()
            * Vector3::new(0.0, 0.0, outer.heading_rate);

        let saturated = self.last_allocation.map_or((false, false), |a| {
            (a.roll_pitch_saturated(), a.yaw_saturated())
        });
        let rate_gains = RateGains {
            p: Vector3::new(
                gains.rate_roll_pitch_p,
                gains.rate_roll_pitch_p,
                gains.rate_yaw_p,
            ),
            i: Vector3::new(
                gains.rate_roll_pitch_i,
                gains.rate_roll_pitch_i,
                gains.rate_yaw_i,
            ),
            i_max: Vector3::new(2.0, 2.0, self.yaw_accel.max(1e-6)),
        };
        let torque = self.rate_loop.update(
            rate_target,
            estimate.rate,
            &self.config.airframe.inertia,
            &rate_gains,
            [
                landed || saturated.0,
                landed || saturated.0,
                landed || saturated.1,
            ],
            dt,
        );

        let weight = self.config.airframe.mass * self.config.gravity;
        let allocation = if landed && thrust <= weight {
            // On the ground and not asking to climb: ground idle, no torques.
            self.rate_loop.reset();
            let w = limits.omega_spin_armed;
            Allocation {
                rotor_speed: Vector4::repeat(w),
                roll_pitch_share: 1.0,
                yaw_share: 1.0,
                thrust: 4.0 * self.config.airframe.thrust_coefficient * w * w,
            }
        } else {
            self.allocator.allocate(thrust.min(thrust_max), torque)
        };
        self.last_allocation = Some(allocation);

        ControlOutput {
            rotor_speed: allocation.rotor_speed,
            thrust_demand: thrust,
            attitude_target: outer.attitude_target,
            rate_target,
            velocity_target: outer.velocity_target,
            acceleration_target: outer.acceleration_target,
            heading_target: outer.heading_target,
            allocation,
        }
    }
}

/// Limits the tilt of a roll/pitch pair to `max`, keeping its direction.
fn limit_tilt(roll: f64, pitch: f64, max: f64) -> (f64, f64) {
    let tilt = (roll * roll + pitch * pitch).sqrt();
    if tilt > max {
        (roll * max / tilt, pitch * max / tilt)
    } else {
        (roll, pitch)
    }
}
