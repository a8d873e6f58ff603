//! The plant meeting the ground: a landing the gear takes, and the wrecks it does not
//! (too hard, or tipped over), with the published airframe's limits (3 m/s, 45°).

mod common;

use common::published;
use firedrone_sitl::dynamics::{BodyState, ExternalWrench, Plant, WreckCause, tilt_of};
use nalgebra::{UnitQuaternion, Vector3, Vector4};

const H: f64 = 1e-3;

/// The plant 1 cm above the ground, coming down at `descent` m/s, rolled `roll` rad, heading
/// 0.7 rad, rotors at hover.
fn coming_down(descent: f64, roll: f64) -> Plant {
    let c = published();
    let w_h = c.airframe.hover_omega(c.environment.gravity);
    let state = BodyState {
        position: Vector3::new(3.0, -2.0, -0.01),
        velocity: Vector3::new(0.5, 0.0, descent),
        attitude: UnitQuaternion::from_euler_angles(roll, 0.0, 0.7),
        rate: Vector3::zeros(),
        rotor_speed: Vector4::repeat(w_h),
    };
    Plant::new(c.airframe, c.environment, state)
}

/// Steps for `seconds` with every rotor commanded to `command`.
fn run(plant: &mut Plant, seconds: f64, command: f64) {
    for _ in 0..(seconds / H).round() as usize {
        plant.step(H, &Vector4::repeat(command), &ExternalWrench::default());
    }
}

fn finite(s: &BodyState) -> bool {
    s.position
        .iter()
        .chain(s.velocity.iter())
        .chain(s.rate.iter())
        .chain(s.rotor_speed.iter())
        .chain(s.attitude.coords.iter())
        .all(|x| x.is_finite())
}

#[test]
fn a_landing_within_the_gear_stands_level_and_is_one_touchdown() {
    let mut plant = coming_down(2.0, 0.2);
    // Idle rotors on the ground for 2 s: pressed into it 2000 times, touched down once.
    run(&mut plant, 2.0, 10.0);
    assert!(!plant.crashed(), "{:?}", plant.wreck());
    assert_eq!(plant.touchdowns(), 1);
    let td = plant.last_touchdown().expect("touched down");
    assert!((td.descent_speed - 2.0).abs() < 0.05, "{td:?}");
    assert!((td.tilt - 0.2).abs() < 1e-3, "{td:?}");
    let s = plant.state();
    assert_eq!(s.position.z, 0.0);
    assert_eq!(s.velocity, Vector3::zeros());
    assert!(tilt_of(&s.attitude) < 1e-9, "levelled");
    assert!(
        (s.attitude.euler_angles().2 - 0.7).abs() < 1e-9,
        "heading kept"
    );
    // It takes off again: the rotors still push.
    let c = published();
    run(
        &mut plant,
        1.0,
        1.2 * c.airframe.hover_omega(c.environment.gravity),
    );
    assert!(
        plant.state().position.z < -0.1,
        "{}",
        plant.state().position.z
    );
}

#[test]
fn a_hard_impact_wrecks_it_onto_its_side_where_full_throttle_moves_nothing() {
    let mut plant = coming_down(10.0, 0.1);
    run(&mut plant, 0.01, 177.0);
    let wreck = *plant.wreck().expect("wrecked");
    assert_eq!(wreck.cause, WreckCause::HitTooHard);
    assert!((wreck.touchdown.unwrap().descent_speed - 10.0).abs() < 0.05);
    let where_it_hit = plant.state().position;
    // It falls over onto its side (0.3 s) and lies there, the motors at full for 5 s.
    run(&mut plant, 5.0, 177.0);
    let s = *plant.state();
    assert!(finite(&s));
    assert!(
        (tilt_of(&s.attitude).to_degrees() - 90.0).abs() < 1e-6,
        "{}",
        tilt_of(&s.attitude).to_degrees()
    );
    assert_eq!(s.position, where_it_hit, "did not move");
    assert_eq!(s.position.z, 0.0);
    assert_eq!((s.velocity, s.rate), (Vector3::zeros(), Vector3::zeros()));
    assert!(
        s.rotor_speed.min() > 176.0,
        "the motors spin: {:?}",
        s.rotor_speed
    );
    assert_eq!(plant.touchdowns(), 1);
    // A reset mends it.
    plant.set_state(BodyState::at_rest(Vector3::zeros(), 0.0));
    assert!(!plant.crashed());
}

#[test]
fn a_gentle_touchdown_tilted_past_45_degrees_tips_it_over() {
    let mut plant = coming_down(0.5, 50f64.to_radians());
    run(&mut plant, 1.0, 0.0);
    assert_eq!(plant.wreck().map(|w| w.cause), Some(WreckCause::TippedOver));
    let (roll, _, _) = plant.state().attitude.euler_angles();
    assert!(
        (roll.to_degrees() - 90.0).abs() < 1e-6,
        "on its right side: {roll}"
    );
    // 44° at the same speed is a (rough) landing.
    let mut plant = coming_down(0.5, 44f64.to_radians());
    run(&mut plant, 1.0, 0.0);
    assert!(!plant.crashed());
}
