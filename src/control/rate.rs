//! Inner loop: body-rate error → angular acceleration → torque (with the ω × Iω feed-forward).

use nalgebra::{Matrix3, Vector3};

#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct RateLoop {
    integral: Vector3<f64>,
}

pub(crate) struct RateGains {
    pub p: Vector3<f64>,
    pub i: Vector3<f64>,
    /// Largest integrator contribution per axis, rad/s².
    pub i_max: Vector3<f64>,
}

impl RateLoop {
    pub fn reset(&mut self) {
        self.integral = Vector3::zeros();
    }

    /// Torque (FRD, N·m). `freeze` per axis stops integration (saturated or on the ground).
    pub fn update(
        &mut self,
        target: Vector3<f64>,
        rate: Vector3<f64>,
        inertia: &Matrix3<f64>,
        gains: &RateGains,
        freeze: [bool; 3],
        dt: f64,
    ) -> Vector3<f64> {
        let error = target - rate;
        for axis in 0..3 {
            if !freeze[axis] {
                self.integral[axis] = (self.integral[axis] + gains.i[axis] * error[axis] * dt)
                    .clamp(-gains.i_max[axis], gains.i_max[axis]);
            }
        }
        let accel = gains.p.component_mul(&error) + self.integral;
        inertia * accel + rate.cross(&(inertia * rate))
    }
}
