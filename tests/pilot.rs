//! Flying by hand over MAVLink (MANUAL_CONTROL, RC_CHANNELS_OVERRIDE) with ArduCopter's
//! meanings in LOITER, ALT_HOLD and STABILIZE; the throttle-low arming rule; stick loss.
#![allow(deprecated)]

#[macro_use]
mod common;

use common::gcs::Gcs;
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::vehicle::FlightMode;
use nalgebra::Vector3;

const LOITER: u32 = 5;
const ALT_HOLD: u32 = 2;
const STABILIZE: u32 = 0;

fn sticks(g: &mut Gcs, x: i16, y: i16, z: i16, r: i16) {
    g.send(MavMessage::MANUAL_CONTROL(MANUAL_CONTROL_DATA {
        x,
        y,
        z,
        r,
        buttons: 0,
        target: 1,
        ..Default::default()
    }));
}

/// Flies `seconds` with the sticks sent every 100 ms (as QGroundControl's joystick does);
/// `each` sees the vehicle after every 100 ms.
fn fly(g: &mut Gcs, seconds: f64, s: [i16; 4], mut each: impl FnMut(&Gcs)) {
    let n = (seconds * 10.0).round() as usize;
    for _ in 0..n {
        sticks(g, s[0], s[1], s[2], s[3]);
        g.run(0.1);
        each(g);
    }
}

fn in_loiter_at_10m() -> Gcs {
    let mut g = Gcs::airborne(10.0);
    assert_eq!(g.set_mode(LOITER), MavResult::MAV_RESULT_ACCEPTED);
    g
}

#[test]
fn centred_sticks_hold_position_in_loiter() {
    let mut g = in_loiter_at_10m();
    let start = g.position();
    let mut worst: f64 = 0.0;
    fly(&mut g, 20.0, [0, 0, 500, 0], |g| {
        worst = worst.max((g.position() - start).norm())
    });
    println!("LOITER hold error over 20 s: {worst:.4} m");
    assert!(worst < 0.1, "drifted {worst:.3} m");
}

#[test]
fn full_forward_stick_reaches_loit_speed_and_releasing_it_brakes_to_a_stop() {
    let mut g = in_loiter_at_10m();
    let z0 = g.position().z;
    let mut top: f64 = 0.0;
    fly(&mut g, 8.0, [1000, 0, 500, 0], |g| {
        top = top.max(g.vehicle.estimate().velocity.xy().norm())
    });
    let v = g.vehicle.estimate().velocity;
    println!(
        "full stick: {:.2} m/s (top {top:.2}), LOIT_SPEED 12.5",
        v.xy().norm()
    );
    // Heading north: forward is north.
    assert!((v.x - 12.5).abs() < 0.4, "{v}");
    assert!(v.y.abs() < 0.2 && top < 13.0, "{v} top {top}");
    assert!((g.position().z - z0).abs() < 0.5, "altitude kept");
    // Release: brake at LOIT_BRK_ACCEL (2.5 m/s²) to a stop, about 5 s, then hold.
    let mut stopped_after = None;
    let mut t = 0.0;
    fly(&mut g, 12.0, [0, 0, 500, 0], |g| {
        t += 0.1;
        if stopped_after.is_none() && g.vehicle.estimate().velocity.norm() < 0.1 {
            stopped_after = Some(t);
        }
    });
    let stopped_after = stopped_after.expect("stopped");
    println!("stopped {stopped_after:.1} s after release");
    assert!((4.0..=9.0).contains(&stopped_after), "{stopped_after}");
    let held = g.position();
    fly(&mut g, 5.0, [0, 0, 500, 0], |_| {});
    assert!((g.position() - held).norm() < 0.1, "holds where it stopped");
}

#[test]
fn rc_override_flies_loiter_too() {
    let mut g = in_loiter_at_10m();
    let start = g.position();
    for _ in 0..40 {
        // Channel 2 low is pitch forward; channel 3 mid holds the altitude.
        g.send(MavMessage::RC_CHANNELS_OVERRIDE(
            RC_CHANNELS_OVERRIDE_DATA {
                chan1_raw: 1500,
                chan2_raw: 1000,
                chan3_raw: 1500,
                chan4_raw: 1500,
                target_system: 1,
                target_component: 1,
                ..Default::default()
            },
        ));
        g.run(0.1);
    }
    let moved = g.position() - start;
    assert!(moved.x > 10.0 && moved.y.abs() < 1.0, "{moved}");
}

#[test]
fn alt_hold_sticks_command_tilt_and_climb_rate() {
    let mut g = Gcs::airborne(10.0);
    assert_eq!(g.set_mode(ALT_HOLD), MavResult::MAV_RESULT_ACCEPTED);
    let z0 = g.position().z;
    let mut worst: f64 = 0.0;
    fly(&mut g, 10.0, [0, 0, 500, 0], |g| {
        worst = worst.max((g.position().z - z0).abs())
    });
    assert!(worst < 0.2, "altitude held to {worst:.3} m");
    // Full throttle: climb at PILOT_SPEED_UP (2.5 m/s).
    fly(&mut g, 4.0, [0, 0, 1000, 0], |_| {});
    let climb = -g.vehicle.estimate().velocity.z;
    assert!((climb - 2.5).abs() < 0.15, "climb {climb:.2}");
    // Half right roll: a bank of half ANGLE_MAX (30°), with the altitude held.
    fly(&mut g, 4.0, [0, 500, 500, 0], |_| {});
    let (roll, _, _) = g.vehicle.estimate().attitude.euler_angles();
    assert!(
        (roll.to_degrees() - 15.0).abs() < 1.0,
        "roll {:.2}°",
        roll.to_degrees()
    );
    let vz = g.vehicle.estimate().velocity.z;
    assert!(vz.abs() < 0.3, "vertical speed {vz:.2} while banked");
}

#[test]
fn stabilize_mid_throttle_is_about_hover() {
    let mut g = Gcs::airborne(20.0);
    assert_eq!(g.set_mode(STABILIZE), MavResult::MAV_RESULT_ACCEPTED);
    fly(&mut g, 3.0, [0, 0, 500, 0], |_| {});
    let vz = g.vehicle.estimate().velocity.z;
    assert!(vz.abs() < 0.5, "vertical speed {vz:.2} at mid throttle");
    // Low throttle: it sinks.
    fly(&mut g, 1.5, [0, 0, 200, 0], |_| {});
    assert!(g.vehicle.estimate().velocity.z > 1.0);
}

#[test]
fn arming_needs_the_throttle_low_in_the_stick_modes() {
    let mut g = Gcs::new();
    g.run(0.5);
    assert_eq!(g.set_mode(LOITER), MavResult::MAV_RESULT_ACCEPTED);
    sticks(&mut g, 0, 0, 800, 0);
    g.take();
    assert_eq!(g.arm(), MavResult::MAV_RESULT_DENIED);
    g.run(0.05);
    let texts = Gcs::status_texts(&g.take());
    assert!(
        texts.iter().any(|t| t.contains("Throttle too high")),
        "{texts:?}"
    );
    sticks(&mut g, 0, 0, 0, 0);
    assert_eq!(g.arm(), MavResult::MAV_RESULT_ACCEPTED);
    // Throttle up in LOITER takes off.
    fly(&mut g, 4.0, [0, 0, 1000, 0], |_| {});
    assert!(g.position().z < -3.0, "climbed to {:.1} m", -g.position().z);
}

#[test]
fn lost_sticks_make_the_vehicle_hold_in_loiter() {
    let mut g = Gcs::airborne(10.0);
    assert_eq!(g.set_mode(ALT_HOLD), MavResult::MAV_RESULT_ACCEPTED);
    fly(&mut g, 2.0, [300, 0, 500, 0], |_| {});
    g.take();
    // No more sticks: after RC_OVERRIDE_TIME (3 s) it holds position in LOITER.
    g.run(3.5);
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Loiter);
    let texts = Gcs::status_texts(&g.take());
    assert!(
        texts.iter().any(|t| t.contains("Manual control lost")),
        "{texts:?}"
    );
    g.run(8.0);
    let held = g.position();
    g.run(5.0);
    assert!((g.position() - held).norm() < 0.1);
    assert!(g.vehicle.estimate().velocity.norm() < 0.05);
    let _ = Vector3::<f64>::zeros();
}

#[test]
fn without_sticks_stabilize_keeps_the_throttle_low_and_loiter_holds() {
    let mut g = Gcs::new();
    g.run(0.5);
    assert_eq!(g.set_mode(STABILIZE), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(g.arm(), MavResult::MAV_RESULT_ACCEPTED);
    g.run(3.0);
    assert!(
        g.vehicle.is_landed() && g.position().z.abs() < 0.01,
        "{}",
        g.position()
    );
    // LOITER with no sticks ever sent holds where it is (here: on the ground).
    assert_eq!(g.set_mode(LOITER), MavResult::MAV_RESULT_ACCEPTED);
    g.run(3.0);
    assert!(g.vehicle.is_landed());
}
