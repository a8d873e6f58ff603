//! The launch procedure over MAVLink: MAV_CMD_DO_ARM_LAUNCHER (50001) and
//! MAV_CMD_DO_FIRE_ROCKET (50000) as plain numeric ids, every interlock refused with its reason,
//! a retransmitted fire fired once, the magazine, NAMED_VALUE_INT, and the launch itself.
#![allow(deprecated)]

#[macro_use]
mod common;

use common::gcs::Gcs;
use firedrone_sitl::dynamics::Outcome;
use firedrone_sitl::mavlink::dialect::*;
use nalgebra::Vector3;

const FIRE: u16 = 50000;
const ARM_LAUNCHER: u16 = 50001;
const ACCEPTED: u8 = 0;
const DENIED: u8 = 2;

fn arm_launcher(g: &mut Gcs, on: bool) -> u8 {
    g.command_id(
        ARM_LAUNCHER,
        [on as u8 as f32, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        0,
    )
}

/// The latest NAMED_VALUE_INT ROCKETS and LNCH_ARM in the inbox (which is emptied).
fn launcher_values(g: &mut Gcs) -> (i32, i32) {
    let values = only!(g.take(), NAMED_VALUE_INT);
    let value = |n: &str| {
        values
            .iter()
            .rev()
            .find(|v| v.name.to_str().unwrap().trim_end_matches('\0') == n)
            .unwrap()
            .value
    };
    (value("ROCKETS"), value("LNCH_ARM"))
}

fn fire(g: &mut Gcs, confirmation: u8) -> u8 {
    g.command_id(FIRE, [0.0; 7], confirmation)
}

/// Every STATUSTEXT so far, joined (events go out with the next telemetry poll).
fn last_text(g: &mut Gcs) -> String {
    g.run(0.02);
    Gcs::status_texts(&g.take()).join(" | ")
}

#[test]
fn interlocks_refuse_with_their_reasons() {
    let mut g = Gcs::new();
    // On the ground and disarmed.
    assert_eq!(arm_launcher(&mut g, true), DENIED);
    assert!(last_text(&mut g).contains("not armed"));
    g.run(1.0); // the GPS's first fix (the pre-arm checks need a 3-D fix)
    assert_eq!(g.set_mode(4), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(g.arm(), MavResult::MAV_RESULT_ACCEPTED);
    g.take();
    assert_eq!(arm_launcher(&mut g, true), DENIED);
    assert!(last_text(&mut g).contains("not airborne"));
    // Airborne, launcher safe: fire refused.
    let mut g = Gcs::airborne(10.0);
    assert_eq!(fire(&mut g, 0), DENIED);
    assert!(last_text(&mut g).contains("launcher not armed"));
    // Armed launcher but moving: refused with the speed.
    assert_eq!(arm_launcher(&mut g, true), ACCEPTED);
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DC7,
        [0.0; 3],
        [2.0, 0.0, 0.0],
        0.0,
    );
    g.run(2.0);
    g.take();
    assert_eq!(fire(&mut g, 0), DENIED);
    let t = last_text(&mut g);
    assert!(t.contains("moving") && t.contains("LNCH_MAX_SPD"), "{t}");
    assert_eq!(
        g.vehicle.autopilot().launcher().loaded(),
        1,
        "a refused fire uses no round"
    );
    // An unknown tube is refused too.
    assert_eq!(
        g.command_id(FIRE, [3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], 0),
        DENIED
    );
}

#[test]
fn fire_once_even_if_retransmitted_then_the_magazine_is_empty() {
    let mut g = Gcs::airborne(32.0);
    g.vehicle.set_facade(Some(common::window_north(3.0, 32.1)));
    assert_eq!(arm_launcher(&mut g, true), ACCEPTED);
    g.run(1.0);
    let (rockets, armed) = launcher_values(&mut g);
    assert_eq!((rockets, armed), (1, 1));
    let mass_before = g.vehicle.world().plant().airframe().mass;
    assert_eq!(fire(&mut g, 0), ACCEPTED);
    assert_eq!(
        fire(&mut g, 1),
        ACCEPTED,
        "the retransmission is answered again"
    );
    let mass_after = g.vehicle.world().plant().airframe().mass;
    assert!(
        (mass_before - mass_after - 1.4).abs() < 1e-12,
        "fired once: {mass_before} → {mass_after}"
    );
    assert_eq!(
        g.vehicle.world().controller().config().airframe.mass,
        mass_after,
        "the controller is told"
    );
    g.run(0.05); // events go out with the next telemetry poll
    let frames = g.take();
    let texts = Gcs::status_texts(&frames);
    // The dialect's LAUNCHER_STATUS goes out at once with the new state and the score.
    let status = only!(frames, LAUNCHER_STATUS)
        .pop()
        .expect("LAUNCHER_STATUS after the launch");
    assert_eq!(
        (status.rounds_loaded, status.armed, status.through_window),
        (0, 0, 1)
    );
    assert!(status.last_launch_usec > 0);
    assert!(
        texts.iter().any(|t| t.contains("Rocket 1 fired")),
        "{texts:?}"
    );
    assert!(
        texts.iter().any(|t| t.contains("through the window")),
        "{texts:?}"
    );
    let impact = g.vehicle.last_impact().expect("scored");
    assert_eq!(impact.outcome, Outcome::ThroughWindow);
    assert!((f64::from(status.miss_distance) - impact.miss_distance.unwrap()).abs() < 1e-5);
    assert!(
        (f64::from(status.impact_x) - impact.point.x).abs() < 1e-4,
        "{status:?}"
    );
    println!(
        "impact {:.3} m from the window centre after {:.3} s",
        impact.miss_distance.unwrap(),
        impact.time
    );
    // The launcher went safe after the last round; a new fire is refused.
    assert!(!g.vehicle.autopilot().launcher().is_armed());
    g.run(1.2);
    let (rockets, armed) = launcher_values(&mut g);
    assert_eq!((rockets, armed), (0, 0));
    assert_eq!(fire(&mut g, 0), DENIED);
    assert_eq!(arm_launcher(&mut g, true), DENIED);
    assert!(last_text(&mut g).contains("no round loaded"));
    // The vehicle recovers: back at the hold point within 0.1 m.
    g.run(3.0);
    assert!(
        (g.position() - Vector3::new(0.0, 0.0, -32.0)).norm() < 0.1,
        "{}",
        g.position()
    );
    // A parameter change does not bring the rocket back.
    assert!(g.set_param("WPNAV_SPEED", 600.0));
    assert!((g.vehicle.world().plant().airframe().mass - mass_after).abs() < 1e-12);
}

#[test]
fn the_launcher_goes_safe_on_landing() {
    let mut g = Gcs::airborne(5.0);
    assert_eq!(arm_launcher(&mut g, true), ACCEPTED);
    g.set_mode(9);
    g.run_until(30.0, |v| v.is_landed()).expect("landed");
    assert!(!g.vehicle.autopilot().launcher().is_armed());
}

#[test]
fn the_range_check_refuses_too_near_too_far_and_no_target() {
    let mut g = Gcs::airborne(32.0);
    assert_eq!(arm_launcher(&mut g, true), ACCEPTED);
    // A range limit with no target to measure against.
    g.set_param("LNCH_RNG_MAX", 10.0);
    g.take();
    assert_eq!(fire(&mut g, 0), DENIED);
    let text = last_text(&mut g);
    assert!(text.contains("range check on but no target"), "{text}");
    g.vehicle.set_facade(Some(common::window_north(3.0, 32.0)));
    // The window is 3 m away: too near for a 4 m minimum, too far for a 2 m maximum.
    g.set_param("LNCH_RNG_MIN", 4.0);
    g.take();
    assert_eq!(fire(&mut g, 0), DENIED);
    let text = last_text(&mut g);
    assert!(
        text.contains("target 3.0 m, nearer than LNCH_RNG_MIN 4.0"),
        "{text}"
    );
    g.set_param("LNCH_RNG_MIN", 1.0);
    g.set_param("LNCH_RNG_MAX", 2.0);
    g.take();
    assert_eq!(fire(&mut g, 0), DENIED);
    let text = last_text(&mut g);
    assert!(text.contains("beyond LNCH_RNG_MAX 2.0"), "{text}");
    assert_eq!(g.vehicle.autopilot().launcher().loaded(), 1);
    // Inside [1, 5] m it fires.
    g.set_param("LNCH_RNG_MAX", 5.0);
    assert_eq!(fire(&mut g, 0), ACCEPTED);
    assert_eq!(g.vehicle.autopilot().launcher().loaded(), 0);
}

#[test]
fn do_set_servo_on_the_trigger_output_fires() {
    let mut g = Gcs::airborne(32.0);
    g.vehicle.set_facade(Some(common::window_north(3.0, 32.0)));
    let servo = |g: &mut Gcs, ch: f32, pwm: f32| {
        g.command(
            MavCmd::MAV_CMD_DO_SET_SERVO,
            [ch, pwm, 0.0, 0.0, 0.0, 0.0, 0.0],
        )
    };
    // Motors are not servos; the trigger below its threshold does nothing.
    assert_eq!(servo(&mut g, 3.0, 1900.0), MavResult::MAV_RESULT_DENIED);
    assert_eq!(servo(&mut g, 9.0, 1500.0), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(g.vehicle.autopilot().launcher().fired(), 0);
    // At the threshold it is a fire, with the same interlocks: not armed yet.
    g.take();
    assert_eq!(servo(&mut g, 9.0, 1900.0), MavResult::MAV_RESULT_DENIED);
    assert!(last_text(&mut g).contains("launcher not armed"));
    assert_eq!(arm_launcher(&mut g, true), ACCEPTED);
    // Another output at a high PWM is accepted and does not fire.
    assert_eq!(servo(&mut g, 10.0, 2000.0), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(g.vehicle.autopilot().launcher().fired(), 0);
    assert_eq!(servo(&mut g, 9.0, 1900.0), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(g.vehicle.autopilot().launcher().fired(), 1);
    assert_eq!(
        g.vehicle.last_impact().map(|i| i.outcome),
        Some(Outcome::ThroughWindow)
    );
}
