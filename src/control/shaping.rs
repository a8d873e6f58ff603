//! Command shaping shared by the loops: the square-root controller and slew limits.

use nalgebra::Vector3;

/// ArduPilot's square-root controller: proportional (gain `p`) near zero error and, further
/// out, the speed from which a constant deceleration `accel` stops exactly at the target, so the
/// loop never asks for more deceleration than `accel` and does not overshoot.
pub fn sqrt_controller(error: f64, p: f64, accel: f64) -> f64 {
    if accel <= 0.0 {
        return error * p;
    }
    if p <= 0.0 {
        return error.signum() * (2.0 * accel * error.abs()).sqrt();
    }
    let linear = accel / (p * p);
    if error.abs() > linear {
        error.signum() * (2.0 * accel * (error.abs() - 0.5 * linear)).sqrt()
    } else {
        error * p
    }
}

/// `sqrt_controller` applied along the direction of a horizontal (x, y) error vector.
pub fn sqrt_controller_xy(error: Vector3<f64>, p: f64, accel: f64) -> Vector3<f64> {
    let e = Vector3::new(error.x, error.y, 0.0);
    let n = e.norm();
    if n < 1e-12 {
        return Vector3::zeros();
    }
    e * (sqrt_controller(n, p, accel) / n)
}

/// Scales the horizontal part of `v` down to at most `limit` in norm; z is untouched.
pub fn limit_xy(v: Vector3<f64>, limit: f64) -> Vector3<f64> {
    let n = (v.x * v.x + v.y * v.y).sqrt();
    if n > limit && n > 0.0 {
        Vector3::new(v.x * limit / n, v.y * limit / n, v.z)
    } else {
        v
    }
}

/// Wraps an angle to (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut x = a.rem_euclid(two_pi);
    if x > std::f64::consts::PI {
        x -= two_pi;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sqrt_controller_is_continuous_and_stops_within_accel() {
        let (p, a) = (2.0, 1.0);
        let edge = a / (p * p);
        let inside = sqrt_controller(edge - 1e-9, p, a);
        let outside = sqrt_controller(edge + 1e-9, p, a);
        assert!((inside - outside).abs() < 1e-6);
        // Far out, v²/(2a) is the stopping distance minus half the linear band.
        let v = sqrt_controller(10.0, p, a);
        assert!((v * v / (2.0 * a) - (10.0 - 0.5 * edge)).abs() < 1e-9);
        assert_eq!(sqrt_controller(-10.0, p, a), -v);
    }

    #[test]
    fn wrap_pi_range() {
        assert!((wrap_pi(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_pi(-0.5) + 0.5).abs() < 1e-15);
        assert!((wrap_pi(7.0) - (7.0 - std::f64::consts::TAU)).abs() < 1e-12);
    }
}
