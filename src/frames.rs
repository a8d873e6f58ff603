//! The one place that converts between the paper's frames and the frames used inside.
//!
//! The paper (eq 1, Fig. 2) uses an inertial frame with z up and a body frame with x forward,
//! y left, z up. Everything inside this crate uses NED (north, east, down) for the world and
//! FRD (forward, right, down) for the body, as MAVLink does. Both conversions are the same
//! half-turn about x, S = diag(1, −1, −1), which is its own inverse, so:
//! - vectors: v_ned = S v_paper, v_frd = S v_body_paper (positions, velocities, forces, rates);
//! - attitude: R_ned = S R_paper S, so roll is unchanged and pitch and yaw change sign;
//! - quaternions (w, x, y, z): conjugation by S flips the y and z parts.
//!
//! Nothing outside this module may flip a sign to change frames.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Paper world (z up) → NED, or NED → paper world: the same half-turn.
pub fn ned_from_paper(v: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.x, -v.y, -v.z)
}

/// NED → paper world (z up).
pub fn paper_from_ned(v: Vector3<f64>) -> Vector3<f64> {
    ned_from_paper(v)
}

/// Paper body (x fwd, y left, z up) → FRD.
pub fn frd_from_paper_body(v: Vector3<f64>) -> Vector3<f64> {
    ned_from_paper(v)
}

/// FRD → paper body (x fwd, y left, z up).
pub fn paper_body_from_frd(v: Vector3<f64>) -> Vector3<f64> {
    ned_from_paper(v)
}

/// ZYX Euler angles in the paper's convention (eq 1: R = Rz(ψ) Ry(θ) Rx(φ), z up), radians.
/// Positive θ tilts the thrust toward +x (eq 14); positive ψ turns counter-clockwise seen from above.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperEuler {
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
}

/// The body-FRD → NED attitude for the paper's Euler angles.
pub fn attitude_from_paper_euler(e: PaperEuler) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(e.roll, -e.pitch, -e.yaw)
}

/// The paper's Euler angles of a body-FRD → NED attitude.
pub fn paper_euler_from_attitude(q: &UnitQuaternion<f64>) -> PaperEuler {
    let (roll, pitch, yaw) = q.euler_angles();
    PaperEuler {
        roll,
        pitch: -pitch,
        yaw: -yaw,
    }
}

/// The paper's body → world quaternion (z up frames) of a body-FRD → NED attitude.
pub fn paper_quaternion_from_attitude(q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let q = q.quaternion();
    UnitQuaternion::new_unchecked(Quaternion::new(q.w, q.i, -q.j, -q.k))
}

/// Yaw (heading) in the paper's convention from a NED heading, and back: the sign flips.
pub fn paper_yaw_from_ned_heading(heading: f64) -> f64 {
    -heading
}

/// NED heading (clockwise from north) for a paper yaw (counter-clockwise from x).
pub fn ned_heading_from_paper_yaw(yaw: f64) -> f64 {
    -yaw
}

/// Motor numbering. Inside, rotors are indexed in the paper's order (0-based: front-right,
/// front-left, rear-left, rear-right; `dynamics::Airframe::x_frame_motors`). On the wire and in
/// every ArduPilot parameter (SERVO_OUTPUT_RAW, MAV_CMD_DO_MOTOR_TEST, SIM_ENGINE_FAIL) motors
/// are ArduCopter's QUAD/X outputs: 1 front-right, 2 rear-left, 3 front-left, 4 rear-right.
/// The spin directions agree (1 and 2 counter-clockwise), so the map only swaps the middle two.
const ARDUCOPTER_OUTPUT_OF_ROTOR: [u8; 4] = [1, 3, 2, 4];

/// The ArduCopter output number (1–4) of rotor `rotor` (paper order, 0-based).
pub fn arducopter_output_of_rotor(rotor: usize) -> u8 {
    ARDUCOPTER_OUTPUT_OF_ROTOR[rotor]
}

/// The rotor (paper order, 0-based) on ArduCopter output `output` (1–4), if it is a motor.
pub fn rotor_of_arducopter_output(output: u8) -> Option<usize> {
    ARDUCOPTER_OUTPUT_OF_ROTOR.iter().position(|&o| o == output)
}

/// ArduCopter's motor-test sequence for QUAD/X (MOTOR_TEST_ORDER_SEQUENCE: clockwise from the
/// front-right, the letters A–D of its frame diagram) as output numbers.
pub const ARDUCOPTER_TEST_SEQUENCE: [u8; 4] = [1, 4, 2, 3];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_round_trip_and_rotation_agree() {
        let e = PaperEuler {
            roll: 0.3,
            pitch: -0.2,
            yaw: 1.1,
        };
        let q = attitude_from_paper_euler(e);
        let back = paper_euler_from_attitude(&q);
        assert!((back.roll - e.roll).abs() < 1e-12);
        assert!((back.pitch - e.pitch).abs() < 1e-12);
        assert!((back.yaw - e.yaw).abs() < 1e-12);
        // The paper's rotation matrix (eq 1) applied to a paper body vector must equal the NED
        // rotation applied to the same vector in FRD, converted back.
        let (c, s) = (f64::cos, f64::sin);
        let (ph, th, ps) = (e.roll, e.pitch, e.yaw);
        let g = nalgebra::Matrix3::new(
            c(th) * c(ps),
            s(ph) * s(th) * c(ps) - c(ph) * s(ps),
            c(ph) * s(th) * c(ps) + s(ph) * s(ps),
            c(th) * s(ps),
            s(ph) * s(th) * s(ps) + c(ps) * c(ph),
            c(ph) * s(th) * s(ps) - s(ph) * c(ps),
            -s(th),
            s(ph) * c(th),
            c(ph) * c(th),
        );
        let v_body = Vector3::new(0.4, -1.3, 2.2);
        let want = g * v_body;
        let got = paper_from_ned(q * frd_from_paper_body(v_body));
        assert!((want - got).norm() < 1e-12, "{want} vs {got}");
        let qp = paper_quaternion_from_attitude(&q);
        assert!((qp * v_body - want).norm() < 1e-12);
    }

    #[test]
    fn positive_paper_pitch_tilts_thrust_forward() {
        // Thrust is along paper body +z; with θ > 0 it must point toward +x (eq 14).
        let q = attitude_from_paper_euler(PaperEuler {
            roll: 0.0,
            pitch: 0.2,
            yaw: 0.0,
        });
        let thrust_ned = q * Vector3::new(0.0, 0.0, -1.0);
        assert!(paper_from_ned(thrust_ned).x > 0.19);
    }
}
