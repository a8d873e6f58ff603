//! Control allocation: the inverse of eq 7, with priorities when the rotors saturate.
//!
//! Priority order: roll and pitch first (the vehicle must stay upright), then total thrust,
//! then yaw, which gives way. With the published c_q the yaw column is tiny, so yaw is the
//! axis that saturates; the vehicle still turns, slowly, without losing altitude or attitude.

use nalgebra::{Matrix4, Vector3, Vector4};

use crate::dynamics::Airframe;

#[derive(Clone, Copy, Debug)]
pub struct Allocator {
    inverse: Matrix4<f64>,
    /// 1 / (ω² per newton of thrust), per rotor.
    per_thrust_reciprocal: Vector4<f64>,
    /// Bounds on ω² per rotor, rad²/s².
    u_min: f64,
    u_max: f64,
}

/// What the allocator could deliver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocation {
    /// Rotor speed commands, rad/s.
    pub rotor_speed: Vector4<f64>,
    /// Fraction of the demanded roll/pitch torque delivered (1 = all).
    pub roll_pitch_share: f64,
    /// Fraction of the demanded yaw torque delivered (1 = all).
    pub yaw_share: f64,
    /// Thrust delivered, N (differs from the demand when the rotors cannot give it).
    pub thrust: f64,
}

impl Allocation {
    pub fn roll_pitch_saturated(&self) -> bool {
        self.roll_pitch_share < 1.0
    }
    pub fn yaw_saturated(&self) -> bool {
        self.yaw_share < 1.0
    }
}

impl Allocator {
    /// # Panics
    /// If the motor table is degenerate (validated when parameters load).
    pub fn new(airframe: &Airframe, omega_min: f64) -> Self {
        let inverse = airframe
            .effectiveness()
            .try_inverse()
            .expect("motor table gives an invertible mixer");
        let per_thrust_reciprocal = Vector4::from(inverse.column(0)).map(|k| 1.0 / k);
        Self {
            inverse,
            per_thrust_reciprocal,
            u_min: omega_min * omega_min,
            u_max: airframe.omega_max * airframe.omega_max,
        }
    }

    /// Rotor speeds for total thrust `thrust` (N) and body torque `torque` (FRD, N·m).
    pub fn allocate(&self, thrust: f64, torque: Vector3<f64>) -> Allocation {
        // The exact inverse of eq 7 when the rotors can deliver it.
        let exact = self.inverse * nalgebra::Vector4::new(thrust, torque.x, torque.y, torque.z);
        if exact
            .iter()
            .all(|&u| (self.u_min..=self.u_max).contains(&u))
        {
            return Allocation {
                rotor_speed: exact.map(f64::sqrt),
                roll_pitch_share: 1.0,
                yaw_share: 1.0,
                thrust,
            };
        }
        let col = |i: usize| -> Vector4<f64> { self.inverse.column(i).into() };
        let per_thrust = col(0);
        let roll_pitch = col(1) * torque.x + col(2) * torque.y;
        let yaw = col(3) * torque.z;
        let span = self.u_max - self.u_min;

        // 1. Roll/pitch: scale down until its spread fits between the rotor bounds.
        let spread = roll_pitch.max() - roll_pitch.min();
        let rp_share = if spread > span { span / spread } else { 1.0 };
        let rp = roll_pitch * rp_share;

        // 2. Thrust: the nearest value to the demand that keeps every rotor within bounds.
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for i in 0..4 {
            let k = self.per_thrust_reciprocal[i];
            lo = lo.max((self.u_min - rp[i]) * k);
            hi = hi.min((self.u_max - rp[i]) * k);
        }
        let t = if lo <= hi {
            thrust.clamp(lo, hi)
        } else {
            0.5 * (lo + hi)
        };
        let base = per_thrust * t + rp;

        // 3. Yaw: the largest share that still fits.
        let mut yaw_share: f64 = 1.0;
        for i in 0..4 {
            let d = yaw[i];
            if d > 0.0 {
                yaw_share = yaw_share.min((self.u_max - base[i]) / d);
            } else if d < 0.0 {
                yaw_share = yaw_share.min((self.u_min - base[i]) / d);
            }
        }
        let yaw_share = yaw_share.max(0.0);
        let u = base + yaw * yaw_share;
        Allocation {
            rotor_speed: u.map(|x| x.clamp(self.u_min.min(self.u_max), self.u_max).sqrt()),
            roll_pitch_share: rp_share,
            yaw_share,
            thrust: t,
        }
    }

    /// Largest yaw torque available while hovering with `thrust` N and no roll/pitch demand, N·m.
    pub fn yaw_torque_available(&self, thrust: f64) -> f64 {
        let a = self.allocate(thrust, Vector3::new(0.0, 0.0, 1.0e3));
        a.yaw_share * 1.0e3
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    fn airframe() -> Airframe {
        Airframe {
            mass: 7.34,
            inertia: Matrix3::from_diagonal(&Vector3::new(0.161, 0.308, 0.332)),
            thrust_coefficient: 1.15e-3,
            torque_coefficient: 1.06e-7,
            rotor_inertia: 1e-4,
            omega_max: 177.0,
            motor_time_constant: 0.03,
            drag_coefficient: 0.0,
            motors: Airframe::x_frame_motors(0.35),
            gear: crate::dynamics::LandingGear {
                max_descent_speed: 3.0,
                tip_over_angle: 0.785,
            },
        }
    }

    #[test]
    fn yaw_gives_way_before_thrust_and_roll() {
        let af = airframe();
        let alloc = Allocator::new(&af, 30.0);
        let weight = af.mass * 9.80665;
        let a = alloc.allocate(weight, Vector3::new(0.5, -0.3, 1.0));
        assert!(a.yaw_share < 1.0);
        assert_eq!(a.roll_pitch_share, 1.0);
        let u = a.rotor_speed.map(|w| w * w);
        let wrench = af.effectiveness() * u;
        assert!((wrench[0] - weight).abs() < 1e-9 * weight);
        assert!((wrench[1] - 0.5).abs() < 1e-9);
        assert!((wrench[2] + 0.3).abs() < 1e-9);
        assert!(wrench[3] > 0.0 && wrench[3] < 1.0);
        assert!(
            a.rotor_speed
                .iter()
                .all(|&w| (30.0 - 1e-9..=177.0 + 1e-9).contains(&w))
        );
    }
}
