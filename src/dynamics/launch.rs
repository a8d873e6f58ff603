//! The rocket launch (paper section "Changes in specifications ..."): the separation, which
//! changes mass, centre of gravity and inertia at once, and the friction pulse while the rocket
//! is in the tube.
//!
//! Separation (eqs 19–20, erratum 4): removing m_r at r_r (from the loaded centre of gravity)
//! moves the centre of gravity by Δ = −m_r r_r / m_s, away from where the rocket was. The
//! remaining inertia about the new centre of gravity follows from the parallel-axis theorem with
//! the rocket as a uniform rod along x_b. Rates are unchanged; the new centre of gravity moves at
//! v + ω × Δ, and the rotor arms are re-measured from it. Momentum is conserved by construction.
//!
//! Pulse (eq 21–22, erratum 5): for τ after the separation a friction force F_ms pushes the
//! vehicle along −x_b and a pitch moment M_ms acts, as a torque (M_ms / I_yy in q̇).

use nalgebra::{Matrix3, Vector3};

use super::airframe::Airframe;
use super::state::{BodyState, ExternalWrench};
use crate::frames::frd_from_paper_body;

/// The loaded rocket, as the separation needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rocket {
    /// kg.
    pub mass: f64,
    /// Its centre of mass relative to the loaded vehicle's centre of gravity, body FRD, m.
    pub position_frd: Vector3<f64>,
    /// Length of the rocket, modelled as a uniform rod along x_b, m.
    pub length: f64,
}

/// What the rocket does to the vehicle while it is in the tube.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaunchPulse {
    /// F_ms, N: pushes the vehicle backwards (along −x_b).
    pub friction_force: f64,
    /// M_ms, N·m, in the paper's sense (positive raises the nose, paper frame).
    pub pitch_moment: f64,
    /// τ, µs.
    pub duration_us: u64,
}

impl LaunchPulse {
    /// The pulse as a body wrench (FRD).
    pub fn wrench(&self) -> ExternalWrench {
        ExternalWrench {
            force_frd: Vector3::new(-self.friction_force, 0.0, 0.0),
            torque_frd: frd_from_paper_body(Vector3::new(0.0, self.pitch_moment, 0.0)),
        }
    }
}

/// The outcome of a separation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Separation {
    /// The vehicle without the rocket: mass, inertia and arms about its new centre of gravity.
    pub airframe: Airframe,
    /// The state of the new centre of gravity.
    pub state: BodyState,
    /// Where the centre of gravity moved, body FRD, m.
    pub cg_shift_frd: Vector3<f64>,
    /// The rocket's centre of mass and velocity at the instant it separates (moving with the
    /// body; the muzzle velocity is added by whoever flies the rocket), NED.
    pub rocket_position_ned: Vector3<f64>,
    pub rocket_velocity_ned: Vector3<f64>,
}

/// Why a separation is impossible.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SeparationError {
    #[error("the rocket ({rocket} kg) is not lighter than the vehicle ({vehicle} kg)")]
    TooHeavy { rocket: f64, vehicle: f64 },
    #[error("the inertia left after removing the rocket is not positive definite")]
    InertiaNotPositive,
}

/// Inertia of a point mass `m` at `r` about the origin: m (|r|² E − r rᵀ).
fn point_inertia(m: f64, r: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m
}

/// Removes `rocket` from the loaded vehicle (`airframe`, `state`).
pub fn separate(
    airframe: &Airframe,
    state: &BodyState,
    rocket: &Rocket,
) -> Result<Separation, SeparationError> {
    let m = airframe.mass;
    let m_r = rocket.mass;
    if !(m_r > 0.0 && m_r < m) {
        return Err(SeparationError::TooHeavy {
            rocket: m_r,
            vehicle: m,
        });
    }
    let m_s = m - m_r;
    let r = rocket.position_frd;
    // Erratum 4: the centre of gravity moves away from where the rocket was.
    let shift = -r * (m_r / m_s);
    // The rocket's own inertia (a rod along x_b) plus its offset, about the loaded CG.
    let rod = m_r * rocket.length * rocket.length / 12.0;
    let rocket_inertia =
        Matrix3::from_diagonal(&Vector3::new(0.0, rod, rod)) + point_inertia(m_r, &r);
    // What is left, first about the loaded CG, then about the new one (parallel axis).
    let inertia = airframe.inertia - rocket_inertia - point_inertia(m_s, &shift);
    if inertia.cholesky().is_none() {
        return Err(SeparationError::InertiaNotPositive);
    }
    let mut after = *airframe;
    after.mass = m_s;
    after.inertia = inertia;
    for motor in &mut after.motors {
        motor.position_frd -= shift;
    }
    let rotate = |v: Vector3<f64>| state.attitude * v;
    let mut new_state = *state;
    new_state.position = state.position + rotate(shift);
    new_state.velocity = state.velocity + rotate(state.rate.cross(&shift));
    Ok(Separation {
        airframe: after,
        state: new_state,
        cg_shift_frd: shift,
        rocket_position_ned: state.position + rotate(r),
        rocket_velocity_ned: state.velocity + rotate(state.rate.cross(&r)),
    })
}
