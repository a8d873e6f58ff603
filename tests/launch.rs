//! The rocket launch: separation (mass, centre of gravity, inertia), momentum, the friction
//! pulse's independence of the step length, and the controller's recovery on the published
//! vehicle. Figures are printed (cargo test --test launch -- --nocapture).

mod common;

use common::published;
use firedrone_sitl::control::{Setpoint, YawTarget};
use firedrone_sitl::dynamics::{BodyState, LaunchPulse, Rocket, separate};
use firedrone_sitl::frames::{frd_from_paper_body, paper_euler_from_attitude};
use firedrone_sitl::sim::World;
use nalgebra::{UnitQuaternion, Vector3};

/// A 1.4 kg rocket (the paper cites 1.3–1.5 kg balls), 0.6 m long, its centre 0.15 m below the
/// loaded centre of gravity (paper frame z_rocket = −0.15 m).
fn rocket() -> Rocket {
    Rocket {
        mass: 1.4,
        position_frd: frd_from_paper_body(Vector3::new(0.0, 0.0, -0.15)),
        length: 0.6,
    }
}

fn pulse(duration_us: u64) -> LaunchPulse {
    LaunchPulse {
        friction_force: 40.0,
        pitch_moment: 2.0,
        duration_us,
    }
}

#[test]
fn separation_changes_mass_centre_of_gravity_and_inertia() {
    let c = published();
    let state = BodyState::at_rest(Vector3::new(0.0, 0.0, -32.0), 0.0);
    let s = separate(&c.airframe, &state, &rocket()).unwrap();
    assert!((s.airframe.mass - 5.94).abs() < 1e-12);
    // Erratum 4: the centre of gravity moves up (away from the rocket below it) by m_r z / m_s.
    let up = 1.4 * 0.15 / 5.94;
    assert!(
        (s.cg_shift_frd - Vector3::new(0.0, 0.0, -up)).norm() < 1e-12,
        "{}",
        s.cg_shift_frd
    );
    assert!((s.state.position.z - (-32.0 - up)).abs() < 1e-12);
    // Inertia by hand: rod m L²/12 = 0.042 about y and z, offset m_r z² = 0.0315 about x and y,
    // then the parallel-axis move to the new centre of gravity, m_s Δ² about x and y.
    let rod = 1.4 * 0.36 / 12.0;
    let offset = 1.4 * 0.15 * 0.15;
    let back = 5.94 * up * up;
    let want = Vector3::new(
        0.161 - offset - back,
        0.308 - rod - offset - back,
        0.332 - rod,
    );
    let got = Vector3::new(
        s.airframe.inertia[(0, 0)],
        s.airframe.inertia[(1, 1)],
        s.airframe.inertia[(2, 2)],
    );
    assert!((got - want).norm() < 1e-12, "{got} vs {want}");
    assert!(
        (got - Vector3::new(0.122075, 0.227075, 0.290)).norm() < 1e-5,
        "{got}"
    );
    assert!(s.airframe.inertia.off_diagonal_norm() < 1e-15);
    // The rotor arms are measured from the new centre of gravity: 3.5 cm longer vertically.
    for (before, after) in c.airframe.motors.iter().zip(s.airframe.motors.iter()) {
        assert!(
            (after.position_frd - before.position_frd - Vector3::new(0.0, 0.0, up)).norm() < 1e-12
        );
    }
}

trait OffDiagonal {
    fn off_diagonal_norm(&self) -> f64;
}
impl OffDiagonal for nalgebra::Matrix3<f64> {
    fn off_diagonal_norm(&self) -> f64 {
        let mut m = *self;
        m.fill_diagonal(0.0);
        m.norm()
    }
}

#[test]
fn momentum_of_vehicle_and_rocket_is_conserved_across_the_separation() {
    let c = published();
    let state = BodyState {
        position: Vector3::new(3.0, -2.0, -30.0),
        velocity: Vector3::new(1.2, -0.4, 0.3),
        attitude: UnitQuaternion::from_euler_angles(0.1, -0.2, 1.3),
        rate: Vector3::new(0.5, -0.8, 0.3),
        rotor_speed: nalgebra::Vector4::repeat(125.0),
    };
    let s = separate(&c.airframe, &state, &rocket()).unwrap();
    let before = state.velocity * c.airframe.mass;
    let after = s.state.velocity * s.airframe.mass + s.rocket_velocity_ned * 1.4;
    assert!((before - after).norm() < 1e-12, "{before} vs {after}");
    // And the centre of mass of the two stays where the vehicle's was.
    let com = (s.state.position * s.airframe.mass + s.rocket_position_ned * 1.4) / c.airframe.mass;
    assert!((com - state.position).norm() < 1e-12);
    assert_eq!(s.state.rate, state.rate, "rates are unchanged");
}

fn hovering_at(rate_hz: f64) -> World {
    let mut c = published();
    c.sim.step_us = (1e6 / rate_hz) as u64;
    let mut w = World::new(c, BodyState::at_rest(Vector3::zeros(), 0.0));
    w.arm();
    w.set_setpoint(Setpoint::Position {
        position: Vector3::new(0.0, 0.0, -32.0),
        velocity: Vector3::zeros(),
        yaw: YawTarget::Heading(0.0),
    });
    w.run_for(40_000_000);
    w
}

#[test]
fn the_pulse_does_not_depend_on_the_step_length() {
    // 3.3 ms does not fit a whole number of 1 ms steps: the step is split at its end.
    let run = |rate: f64| {
        let mut w = hovering_at(rate);
        let before = *w.plant().state();
        w.launch(&rocket(), &pulse(3_300)).unwrap();
        w.run_for(1_000_000);
        (before, *w.plant().state())
    };
    let (b1, s1) = run(1000.0);
    let (b4, s4) = run(4000.0);
    let response = |b: &BodyState, s: &BodyState| {
        [
            s.position - b.position,
            s.velocity - b.velocity,
            s.rate - b.rate,
        ]
    };
    let (r1, r4) = (response(&b1, &s1), response(&b4, &s4));
    for (i, name) in ["position", "velocity", "rate"].iter().enumerate() {
        let diff = (r1[i] - r4[i]).norm();
        let scale = r1[i].norm().max(1e-9);
        println!(
            "{name} change after 1 s: {:.3e} at 1 kHz, {:.3e} at 4 kHz, difference {:.2} %",
            r1[i].norm(),
            r4[i].norm(),
            100.0 * diff / scale
        );
        assert!(
            diff / scale < 0.01,
            "{name}: {:.3} % apart",
            100.0 * diff / scale
        );
    }
    let att = s1.attitude.angle_to(&s4.attitude);
    assert!(att < 1e-4, "attitudes {att} rad apart");
}

#[test]
fn the_published_vehicle_recovers_from_the_launch() {
    let mut w = hovering_at(1000.0);
    let hold = Vector3::new(0.0, 0.0, -32.0);
    assert!((w.plant().state().position - hold).norm() < 0.01);
    let rotors_before = w.plant().state().rotor_speed.mean();
    w.launch(&rocket(), &pulse(5_000)).unwrap();
    let (mut alt_excursion, mut pitch_max, mut last_outside, mut t) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for _ in 0..5000 {
        w.step();
        t += 1e-3;
        let s = w.plant().state();
        alt_excursion = alt_excursion.max((s.position.z - hold.z).abs());
        pitch_max = pitch_max.max(
            paper_euler_from_attitude(&s.attitude)
                .pitch
                .to_degrees()
                .abs(),
        );
        if (s.position - hold).norm() > 0.1 {
            last_outside = t;
        }
    }
    let rotors_after = w.plant().state().rotor_speed.mean();
    println!(
        "launch recovery: altitude excursion {alt_excursion:.3} m, pitch transient {pitch_max:.2}°, back within 0.1 m after {last_outside:.2} s, hover rotor speed {rotors_before:.1} → {rotors_after:.1} rad/s"
    );
    assert!(alt_excursion <= 0.3, "altitude excursion {alt_excursion} m");
    assert!(pitch_max <= 5.0, "pitch {pitch_max}°");
    assert!(
        last_outside <= 3.0,
        "back within 0.1 m only after {last_outside} s"
    );
    // The step in hover rotor speed: sqrt(5.94 / 7.34) of what it was.
    let want = (5.94f64 / 7.34).sqrt() * rotors_before;
    assert!(
        (rotors_after - want).abs() < 0.5,
        "{rotors_after} vs {want}"
    );
}
