//! The vehicle as data: mass properties, rotor constants and the motor table.
//!
//! Both the plant and the controller's allocation read this description (a real autopilot is
//! configured with its frame too); only the plant integrates it.

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

use super::ground::LandingGear;

/// Direction a rotor turns, seen from above.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spin {
    CounterClockwise,
    Clockwise,
}

impl Spin {
    /// +1 for a rotor whose angular momentum points up (counter-clockwise seen from above).
    pub fn up_sign(self) -> f64 {
        match self {
            Spin::CounterClockwise => 1.0,
            Spin::Clockwise => -1.0,
        }
    }
}

/// One rotor: where it sits relative to the centre of gravity, and how it turns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motor {
    /// Hub position relative to the centre of gravity, body FRD, m.
    pub position_frd: Vector3<f64>,
    pub spin: Spin,
}

/// Everything the physics needs to know about the airframe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Airframe {
    /// kg, including what it carries.
    pub mass: f64,
    /// About the centre of gravity, body FRD, kg·m².
    pub inertia: Matrix3<f64>,
    /// Thrust per rotor c_t ω² (eq 2), N·s².
    pub thrust_coefficient: f64,
    /// Reaction torque per rotor c_q ω² (eq 7, U4), N·m·s².
    pub torque_coefficient: f64,
    /// Rotor plus motor bell inertia about its shaft (erratum 7), kg·m².
    pub rotor_inertia: f64,
    /// Highest rotor speed a motor reaches, rad/s.
    pub omega_max: f64,
    /// First-order motor lag, s.
    pub motor_time_constant: f64,
    /// Quadratic body drag F = −k |v_air| v_air, N·s²/m² (0 = off, as in the paper).
    pub drag_coefficient: f64,
    /// Paper numbering: 1 front-right, 2 front-left, 3 rear-left, 4 rear-right (model notes).
    pub motors: [Motor; 4],
    /// What a touchdown may be without wrecking the vehicle.
    pub gear: LandingGear,
}

impl Airframe {
    /// The X-frame motor table of eq 7 for a motor-to-motor diagonal of `2 · arm` metres.
    /// Rotors 1 and 3 turn counter-clockwise, 2 and 4 clockwise (erratum 6, from eq 7's yaw signs).
    pub fn x_frame_motors(arm: f64) -> [Motor; 4] {
        let a = arm * std::f64::consts::FRAC_1_SQRT_2;
        let motor = |forward: f64, right: f64, spin| Motor {
            position_frd: Vector3::new(forward * a, right * a, 0.0),
            spin,
        };
        [
            motor(1.0, 1.0, Spin::CounterClockwise),   // 1 front-right
            motor(1.0, -1.0, Spin::Clockwise),         // 2 front-left
            motor(-1.0, -1.0, Spin::CounterClockwise), // 3 rear-left
            motor(-1.0, 1.0, Spin::Clockwise),         // 4 rear-right
        ]
    }

    /// Rotor speed at which the four rotors together carry the weight, rad/s.
    pub fn hover_omega(&self, gravity: f64) -> f64 {
        (self.mass * gravity / (4.0 * self.thrust_coefficient)).sqrt()
    }

    /// The effectiveness matrix B of eq 7 in FRD: [T, τx, τy, τz] = B · [ω1², ω2², ω3², ω4²],
    /// with T the total thrust (along −z_FRD) and τ the torques about the centre of gravity.
    pub fn effectiveness(&self) -> Matrix4<f64> {
        let mut b = Matrix4::zeros();
        for (i, m) in self.motors.iter().enumerate() {
            let thrust = Vector3::new(0.0, 0.0, -self.thrust_coefficient);
            let torque = m.position_frd.cross(&thrust)
                + Vector3::new(0.0, 0.0, m.spin.up_sign() * self.torque_coefficient);
            b[(0, i)] = self.thrust_coefficient;
            b[(1, i)] = torque.x;
            b[(2, i)] = torque.y;
            b[(3, i)] = torque.z;
        }
        b
    }

    /// Signed sum of rotor speeds, counter-clockwise positive (ω_r of eq 15), rad/s.
    pub fn net_rotor_speed(&self, omega: &Vector4<f64>) -> f64 {
        self.motors
            .iter()
            .zip(omega.iter())
            .map(|(m, w)| m.spin.up_sign() * w)
            .sum()
    }
}
