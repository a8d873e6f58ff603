//! Outer loops: position → velocity → acceleration, with speed and acceleration limits.

use nalgebra::Vector3;

use super::config::{Gains, Limits};
use super::shaping::{limit_xy, sqrt_controller, sqrt_controller_xy};

/// Which parts of the translational state a setpoint controls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Translation {
    /// Horizontal velocity target (NED x, y; z ignored), m/s.
    HorizontalVelocity(Vector3<f64>),
    /// Horizontal acceleration comes from an attitude command instead.
    HorizontalFree,
}

#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct VelocityLoop {
    /// The shaped (acceleration-limited) velocity target, NED, m/s; None until first used.
    shaped: Option<Vector3<f64>>,
    integral: Vector3<f64>,
}

/// The limit on the loop's output, so the integrator knows when not to integrate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct OutputClamp {
    pub horizontal: bool,
    pub vertical_up: bool,
    pub vertical_down: bool,
}

/// Velocity target for a position error, within the speed limits (NED).
pub(crate) fn velocity_for_position(
    error: Vector3<f64>,
    feed_forward: Vector3<f64>,
    gains: &Gains,
    limits: &Limits,
) -> Vector3<f64> {
    let xy = sqrt_controller_xy(error, gains.position_xy_p, limits.accel_xy) + feed_forward;
    let z = sqrt_controller(error.z, gains.position_z_p, limits.accel_z) + feed_forward.z;
    limit_vertical(
        limit_xy(Vector3::new(xy.x, xy.y, z), limits.speed_xy),
        limits,
    )
}

/// Clamps the down component to the climb and descent limits.
pub(crate) fn limit_vertical(mut v: Vector3<f64>, limits: &Limits) -> Vector3<f64> {
    v.z = v.z.clamp(-limits.speed_up, limits.speed_down);
    v
}

impl VelocityLoop {
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Acceleration command (NED, m/s²) to track `target` velocity. The target is first
    /// slewed at the acceleration limits and the slew is fed forward.
    pub fn update(
        &mut self,
        target: Vector3<f64>,
        horizontal: Translation,
        velocity: Vector3<f64>,
        previous_clamp: OutputClamp,
        (gains, limits): (&Gains, &Limits),
        dt: f64,
    ) -> Vector3<f64> {
        let mut target = target;
        if let Translation::HorizontalVelocity(v) = horizontal {
            target.x = v.x;
            target.y = v.y;
        } else {
            target.x = velocity.x;
            target.y = velocity.y;
        }
        let shaped_prev = self.shaped.unwrap_or(velocity);
        let step = target - shaped_prev;
        let step_xy = limit_xy(step, limits.accel_xy * dt);
        let step_z = step.z.clamp(-limits.accel_z * dt, limits.accel_z * dt);
        let shaped = shaped_prev + Vector3::new(step_xy.x, step_xy.y, step_z);
        self.shaped = Some(shaped);
        let feed_forward = (shaped - shaped_prev) / dt;

        let error = shaped - velocity;
        // Conditional integration: an axis whose output was clamped last time does not integrate
        // further in the clamped direction.
        let i_xy = Vector3::new(error.x, error.y, 0.0) * gains.velocity_xy_i * dt;
        if !matches!(horizontal, Translation::HorizontalVelocity(_)) {
            self.integral.x = 0.0;
            self.integral.y = 0.0;
        } else if !previous_clamp.horizontal {
            self.integral.x += i_xy.x;
            self.integral.y += i_xy.y;
        }
        let dz = error.z * gains.velocity_z_i * dt;
        if !(previous_clamp.vertical_up && dz < 0.0 || previous_clamp.vertical_down && dz > 0.0) {
            self.integral.z += dz;
        }
        self.integral = limit_xy(self.integral, limits.accel_xy);
        self.integral.z = self.integral.z.clamp(-0.5 * 9.81, 0.5 * 9.81);

        let mut accel = feed_forward + self.integral;
        if matches!(horizontal, Translation::HorizontalVelocity(_)) {
            accel.x += gains.velocity_xy_p * error.x;
            accel.y += gains.velocity_xy_p * error.y;
        } else {
            accel.x = 0.0;
            accel.y = 0.0;
        }
        accel.z += gains.velocity_z_p * error.z;
        accel
    }

    /// The shaped velocity target in use, NED, m/s.
    pub fn shaped_target(&self) -> Option<Vector3<f64>> {
        self.shaped
    }
}
