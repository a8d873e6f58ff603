//! The controller flying the published vehicle (Table 1 + assumptions), closed loop through the
//! plant. Figures are printed (cargo test -- --nocapture) for the README.

mod common;

use common::{published, typical_cq};
use firedrone_sitl::control::{Setpoint, YawTarget, wrap_pi};
use firedrone_sitl::dynamics::BodyState;
use firedrone_sitl::params::VehicleConfig;
use firedrone_sitl::sim::World;
use nalgebra::Vector3;

const STEP_US: u64 = 1_000;

fn goto(p: Vector3<f64>, heading: f64) -> Setpoint {
    Setpoint::Position {
        position: p,
        velocity: Vector3::zeros(),
        yaw: YawTarget::Heading(heading),
    }
}

/// Armed, hovering settled at `p` (NED).
fn hovering(config: VehicleConfig, p: Vector3<f64>) -> World {
    let mut world = World::new(config, BodyState::at_rest(Vector3::new(p.x, p.y, 0.0), 0.0));
    world.arm();
    world.set_setpoint(goto(p, 0.0));
    world.run_for(40_000_000);
    let err = (world.plant().state().position - p).norm();
    assert!(err < 0.01, "did not settle at {p}: {err} m off");
    world
}

/// Steps `seconds` calling `f(t_s, world)` after each step.
fn fly(world: &mut World, seconds: f64, mut f: impl FnMut(f64, &World)) {
    let t0 = world.time();
    let n = (seconds * 1e6) as u64 / STEP_US;
    for _ in 0..n {
        world.step();
        f(world.time().micros_since(t0) as f64 * 1e-6, world);
    }
}

#[test]
fn climbs_to_32_m_at_the_climb_rate_limit_and_settles() {
    let c = published();
    let limit = c.control.limits.speed_up;
    let mut world = World::new(c, BodyState::at_rest(Vector3::zeros(), 0.0));
    world.arm();
    world.set_setpoint(goto(Vector3::new(0.0, 0.0, -32.0), 0.0));
    let (mut peak_climb, mut peak_alt, mut last_outside): (f64, f64, f64) = (0.0, 0.0, 0.0);
    fly(&mut world, 40.0, |t, w| {
        let s = w.plant().state();
        peak_climb = peak_climb.max(-s.velocity.z);
        peak_alt = peak_alt.max(-s.position.z);
        if (-s.position.z - 32.0).abs() > 0.3 {
            last_outside = t;
        }
    });
    println!(
        "climb: peak rate {peak_climb:.3} m/s (limit {limit}), overshoot {:.3} m, settled within 0.3 m at {last_outside:.2} s",
        peak_alt - 32.0
    );
    assert!(
        (peak_climb - limit).abs() < 0.05 * limit,
        "peak climb {peak_climb}"
    );
    assert!(peak_alt - 32.0 <= 0.5, "overshoot {}", peak_alt - 32.0);
    assert!(
        last_outside < 30.0,
        "not settled within 0.3 m (last outside at {last_outside} s)"
    );
}

#[test]
fn horizontal_step_of_10_m() {
    let p0 = Vector3::new(0.0, 0.0, -32.0);
    let mut world = hovering(published(), p0);
    let target = p0 + Vector3::new(10.0, 0.0, 0.0);
    world.set_setpoint(goto(target, 0.0));
    let (mut overshoot, mut max_tilt, mut last_outside, mut max_alt_err): (f64, f64, f64, f64) =
        (0.0, 0.0, 0.0, 0.0);
    fly(&mut world, 15.0, |t, w| {
        let s = w.plant().state();
        overshoot = overshoot.max(s.position.x - target.x);
        max_tilt = max_tilt.max(w.estimate().tilt().to_degrees());
        max_alt_err = max_alt_err.max((s.position.z - target.z).abs());
        if (s.position - target).norm() > 0.3 {
            last_outside = t;
        }
    });
    println!(
        "10 m step: settled within 0.3 m in {last_outside:.2} s, overshoot {overshoot:.3} m, max tilt {max_tilt:.1}°, altitude error ≤ {max_alt_err:.3} m"
    );
    assert!(last_outside <= 8.0, "settling took {last_outside} s");
    assert!(overshoot <= 0.5, "overshoot {overshoot} m");
    assert!(max_tilt <= 30.0, "tilt {max_tilt}°");
}

#[test]
fn hover_holds_position_within_2_cm() {
    let p = Vector3::new(3.0, -2.0, -32.0);
    let mut world = hovering(published(), p);
    let mut worst: f64 = 0.0;
    fly(&mut world, 30.0, |_, w| {
        worst = worst.max((w.plant().state().position - p).norm())
    });
    println!("hover: worst position error over 30 s {worst:.2e} m");
    assert!(worst < 0.02, "hover error {worst} m");
}

#[test]
fn attitude_step_of_10_degrees() {
    let mut world = hovering(published(), Vector3::new(0.0, 0.0, -32.0));
    let step = 10f64.to_radians();
    world.set_setpoint(Setpoint::AttitudeClimb {
        roll: step,
        pitch: 0.0,
        climb_rate: 0.0,
        yaw: YawTarget::Heading(0.0),
    });
    let (mut t10, mut t90, mut peak) = (None, None, 0.0f64);
    fly(&mut world, 2.0, |t, w| {
        let roll = w.plant().state().attitude.euler_angles().0;
        if t10.is_none() && roll >= 0.1 * step {
            t10 = Some(t);
        }
        if t90.is_none() && roll >= 0.9 * step {
            t90 = Some(t);
        }
        peak = peak.max(roll);
    });
    let rise = t90.expect("reached 90 %") - t10.expect("reached 10 %");
    let overshoot = (peak - step) / step * 100.0;
    println!("10° attitude step: rise (10–90 %) {rise:.3} s, overshoot {overshoot:.1} %");
    assert!(rise <= 0.4, "rise {rise} s");
    assert!(overshoot <= 15.0, "overshoot {overshoot} %");
}

fn yaw_turn(config: VehicleConfig, name: &str) -> f64 {
    let p = Vector3::new(0.0, 0.0, -32.0);
    let mut world = hovering(config, p);
    let target = std::f64::consts::FRAC_PI_2;
    world.set_setpoint(goto(p, target));
    let (mut done, mut max_alt_err, mut max_pos_err, mut max_tilt, mut overshoot) =
        (None, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    fly(&mut world, 60.0, |t, w| {
        let e = w.estimate();
        max_alt_err = max_alt_err.max((e.position.z - p.z).abs());
        max_pos_err = max_pos_err.max((e.position - p).norm());
        max_tilt = max_tilt.max(e.tilt().to_degrees());
        overshoot = overshoot.max(wrap_pi(e.heading() - target).to_degrees());
        let within = wrap_pi(target - e.heading()).abs() < 1f64.to_radians();
        if within && done.is_none() {
            done = Some(t);
        }
        if !within && overshoot < 1.0 {
            done = None;
        }
    });
    let t = done.expect("the turn completes");
    println!(
        "{name}: 90° yaw turn within 1° in {t:.2} s, overshoot {overshoot:.2}°, altitude error ≤ {max_alt_err:.4} m, position error ≤ {max_pos_err:.4} m, tilt ≤ {max_tilt:.3}°"
    );
    assert!(max_alt_err <= 0.2, "altitude error {max_alt_err} m");
    assert!(max_tilt < 2.0, "tilt {max_tilt}° during a yaw turn");
    assert!(overshoot < 2.0, "heading overshoot {overshoot}°");
    t
}

#[test]
fn yaw_turn_of_90_degrees_keeps_altitude_on_both_parameter_sets() {
    let published_s = yaw_turn(published(), "published c_q");
    let typical_s = yaw_turn(typical_cq(), "typical c_q");
    // The published c_q is ~170 times weaker: the turn is much slower, but it completes.
    assert!(
        published_s > 10.0 && published_s < 40.0,
        "published {published_s} s"
    );
    assert!(typical_s < 5.0, "typical {typical_s} s");
}

#[test]
fn no_windup_while_landed() {
    let c = published();
    let idle = c.control.limits.omega_spin_armed;
    let mut world = World::new(c, BodyState::at_rest(Vector3::zeros(), 0.0));
    world.arm();
    // A target beside the vehicle at ground level: the loops must not wind up on the ground.
    world.set_setpoint(goto(Vector3::new(5.0, 3.0, 0.0), 1.0));
    fly(&mut world, 20.0, |_, w| {
        let s = w.plant().state();
        assert_eq!(s.position, Vector3::zeros());
        let out = w.control_output().expect("armed");
        assert!(
            out.rotor_speed.iter().all(|&r| (r - idle).abs() < 1e-12),
            "{}",
            out.rotor_speed
        );
        assert!(w.is_landed());
    });
    // Now take off straight up: no kick sideways from stored integrators.
    world.set_setpoint(goto(Vector3::new(0.0, 0.0, -10.0), 0.0));
    let mut max_tilt: f64 = 0.0;
    let mut max_drift: f64 = 0.0;
    fly(&mut world, 20.0, |_, w| {
        max_tilt = max_tilt.max(w.estimate().tilt().to_degrees());
        max_drift = max_drift.max(w.plant().state().position.xy().norm());
    });
    assert!(!world.is_landed());
    assert!(
        max_tilt < 1.0 && max_drift < 0.01,
        "tilt {max_tilt}°, drift {max_drift} m"
    );
}
