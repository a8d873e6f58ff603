//! Newton–Euler equations of the vehicle (eqs 8, 13–15 in vector form), evaluated in NED/FRD.
//!
//! Translation: m ξ̈ = m g ẑ + R F_B + F_drag (erratum 2: R F_B, not Rᵀ F).
//! Rotation: I ω̇ = M_B − ω × I ω − ω × h, h = J_r ω_r ẑ_up the rotors' angular momentum
//! (eq 15; the vector form avoids erratum 3's p·r slip and fixes erratum 6's sign).

use nalgebra::{Matrix3, Matrix4, Quaternion, UnitQuaternion, Vector3, Vector4};

use super::airframe::Airframe;
use super::environment::{Environment, GROUND_DOWN_M};
use super::state::{BodyState, ExternalWrench};

/// A point in state space as the integrator sees it: the quaternion is not kept unit
/// between stages (normalising only where it is used keeps RK4 fourth-order).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Stage {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub attitude: Quaternion<f64>,
    pub rate: Vector3<f64>,
    pub rotor_speed: Vector4<f64>,
}

impl Stage {
    pub fn from_state(s: &BodyState) -> Self {
        Self {
            position: s.position,
            velocity: s.velocity,
            attitude: *s.attitude.quaternion(),
            rate: s.rate,
            rotor_speed: s.rotor_speed,
        }
    }

    /// `self + h · d`, where `d` holds time derivatives.
    pub fn advanced(&self, d: &Stage, h: f64) -> Self {
        Self {
            position: self.position + d.position * h,
            velocity: self.velocity + d.velocity * h,
            attitude: self.attitude + d.attitude * h,
            rate: self.rate + d.rate * h,
            rotor_speed: self.rotor_speed + d.rotor_speed * h,
        }
    }

    /// Weighted RK4 combination of four derivatives: (k1 + 2 k2 + 2 k3 + k4) / 6.
    pub fn rk4_combine(k1: &Stage, k2: &Stage, k3: &Stage, k4: &Stage) -> Stage {
        const SIXTH: f64 = 1.0 / 6.0;
        Stage {
            position: (k1.position + (k2.position + k3.position) * 2.0 + k4.position) * SIXTH,
            velocity: (k1.velocity + (k2.velocity + k3.velocity) * 2.0 + k4.velocity) * SIXTH,
            attitude: (k1.attitude + (k2.attitude + k3.attitude) * 2.0 + k4.attitude) * SIXTH,
            rate: (k1.rate + (k2.rate + k3.rate) * 2.0 + k4.rate) * SIXTH,
            rotor_speed: (k1.rotor_speed
                + (k2.rotor_speed + k3.rotor_speed) * 2.0
                + k4.rotor_speed)
                * SIXTH,
        }
    }

    pub fn into_state(self) -> BodyState {
        BodyState {
            position: self.position,
            velocity: self.velocity,
            attitude: UnitQuaternion::new_normalize(self.attitude),
            rate: self.rate,
            rotor_speed: self.rotor_speed,
        }
    }
}

/// 1/x of the airframe values the model divides by.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Reciprocals {
    pub mass: f64,
    pub motor_time_constant: f64,
}

impl Reciprocals {
    pub fn of(af: &Airframe) -> Self {
        Self {
            mass: 1.0 / af.mass,
            motor_time_constant: 1.0 / af.motor_time_constant,
        }
    }
}

/// What the model needs beyond the state, fixed over one step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Inputs<'a> {
    pub airframe: &'a Airframe,
    pub inertia_inverse: &'a Matrix3<f64>,
    /// The airframe's eq-7 matrix, computed once: [T, τ] = B · ω².
    pub effectiveness: &'a Matrix4<f64>,
    /// +1 per counter-clockwise rotor, −1 per clockwise one.
    pub spin_up: &'a Vector4<f64>,
    pub reciprocals: Reciprocals,
    pub environment: &'a Environment,
    /// Commanded rotor speeds, held over the step (zero-order hold), rad/s.
    pub rotor_command: &'a Vector4<f64>,
    pub external: &'a ExternalWrench,
    /// A wreck's propellers are broken: the motors still turn but push nothing.
    pub props_broken: bool,
}

/// Total force (FRD, N) and torque (FRD, N·m) of the rotors at speeds `omega`, summed rotor by
/// rotor from the motor table (the plant uses the equivalent matrix, `Airframe::effectiveness`).
pub fn rotor_wrench(airframe: &Airframe, omega: &Vector4<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let mut force = Vector3::zeros();
    let mut torque = Vector3::zeros();
    for (m, w) in airframe.motors.iter().zip(omega.iter()) {
        let w2 = w * w;
        let thrust = Vector3::new(0.0, 0.0, -airframe.thrust_coefficient * w2);
        force += thrust;
        // Lever arm of the thrust, plus the drag reaction that turns the body against the rotor.
        torque += m.position_frd.cross(&thrust);
        torque.z += m.spin.up_sign() * airframe.torque_coefficient * w2;
    }
    (force, torque)
}

/// Time derivative of the state (the right-hand side the integrator advances).
pub(crate) fn derivative(y: &Stage, u: &Inputs<'_>) -> Stage {
    let af = u.airframe;
    // Multiplications by stored reciprocals: divisions dominate this function's latency.
    let rotor_accel = (u.rotor_command.map(|c| c.clamp(0.0, af.omega_max)) - y.rotor_speed)
        * u.reciprocals.motor_time_constant;

    let wrench = if u.props_broken {
        Vector4::zeros()
    } else {
        u.effectiveness * y.rotor_speed.component_mul(&y.rotor_speed)
    };
    let rotor_torque = Vector3::new(wrench[1], wrench[2], wrench[3]);
    let force_frd = Vector3::new(0.0, 0.0, -wrench[0]) + u.external.force_frd;
    let mut force_ned = rotate(&y.attitude, &force_frd);
    if af.drag_coefficient > 0.0 {
        let air = y.velocity - u.environment.wind_ned;
        force_ned -= af.drag_coefficient * air.norm() * air;
    }
    let acceleration =
        Vector3::new(0.0, 0.0, u.environment.gravity) + force_ned * u.reciprocals.mass;

    // Resting on the ground: the ground pushes back whatever presses the vehicle into it and
    // friction holds it, so nothing moves until the rotors lift it (no sinking, no jitter).
    let on_ground = y.position.z >= GROUND_DOWN_M && y.velocity.z >= 0.0;
    if on_ground && acceleration.z >= 0.0 {
        return Stage {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            attitude: Quaternion::new(0.0, 0.0, 0.0, 0.0),
            rate: Vector3::zeros(),
            rotor_speed: rotor_accel,
        };
    }

    let w = y.rate;
    // Rotor angular momentum: counter-clockwise seen from above is +up, i.e. −z in FRD (erratum 6).
    let h = Vector3::new(0.0, 0.0, -af.rotor_inertia * u.spin_up.dot(&y.rotor_speed));
    let torque = rotor_torque + u.external.torque_frd - w.cross(&(af.inertia * w + h));
    let angular_accel = u.inertia_inverse * torque;

    // q̇ = ½ q ⊗ (0, ω) for a body-to-world quaternion and body rates.
    let attitude_rate = y.attitude * Quaternion::new(0.0, w.x, w.y, w.z) * 0.5;

    Stage {
        position: y.velocity,
        velocity: acceleration,
        attitude: attitude_rate,
        rate: angular_accel,
        rotor_speed: rotor_accel,
    }
}

/// `v` rotated by the (not necessarily unit) quaternion `q`, as by `q / |q|`.
fn rotate(q: &Quaternion<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    let u = Vector3::new(q.i, q.j, q.k);
    let t = 2.0 * u.cross(v);
    v + (q.w * t + u.cross(&t)) * (1.0 / q.norm_squared())
}
