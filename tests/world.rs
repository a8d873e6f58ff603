//! The real world, in virtual time with real MAVLink frames: wind and drag, noisy sensors and
//! the estimator, faults set with `SIM_*` parameters and MAV_CMD_INJECT_FAILURE, and
//! ArduCopter's reactions, each asserted with its STATUSTEXT, mode, landing and disarm.
#![allow(deprecated)]

#[macro_use]
mod common;

use common::gcs::Gcs;
use firedrone_sitl::mavlink::dialect::*;

const ACCEPTED: MavResult = MavResult::MAV_RESULT_ACCEPTED;

/// GUIDED, armed and holding at `alt` m in the default world (sensors, estimator, drag).
fn airborne(alt: f32) -> Gcs {
    let mut g = Gcs::real_world();
    g.run(2.0);
    assert_eq!(g.set_mode(4), ACCEPTED);
    assert_eq!(g.arm(), ACCEPTED, "{:?}", Gcs::status_texts(&g.take()));
    let r = g.command(
        MavCmd::MAV_CMD_NAV_TAKEOFF,
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, alt],
    );
    assert_eq!(r, ACCEPTED);
    let t = g.run_until(60.0, |v| {
        (v.world().truth().position.z + alt as f64).abs() < 0.3
    });
    assert!(t.is_some(), "did not climb to {alt} m");
    g.run(5.0);
    g.take();
    g
}

fn set(g: &mut Gcs, name: &str, value: f32) {
    assert!(g.set_param(name, value), "{name} = {value} refused");
}

fn texts(g: &mut Gcs) -> Vec<String> {
    Gcs::status_texts(&g.take())
}

/// Runs until `pred` (checked every 0.1 s), collecting the STATUSTEXTs; the time taken.
fn run_collecting(
    g: &mut Gcs,
    timeout: f64,
    seen: &mut Vec<String>,
    mut pred: impl FnMut(&firedrone_sitl::sim::SimVehicle) -> bool,
) -> Option<f64> {
    let mut t = 0.0;
    while t < timeout {
        if pred(&g.vehicle) {
            return Some(t);
        }
        g.run(0.1);
        seen.extend(texts(g));
        t += 0.1;
    }
    None
}

fn hold_error(g: &mut Gcs, seconds: f64) -> (f64, f64) {
    let target = g.vehicle.world().truth().position;
    let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0);
    for _ in 0..(seconds * 10.0) as usize {
        g.run(0.1);
        let e = (g.vehicle.world().truth().position - target).norm();
        sum += e * e;
        max = max.max(e);
        n += 1;
    }
    g.take();
    ((sum / n as f64).sqrt(), max)
}

fn lean_deg(g: &Gcs) -> f64 {
    let q = g.vehicle.world().truth().attitude;
    (q * nalgebra::Vector3::z())
        .z
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

#[test]
fn the_default_world_holds_well_but_not_exactly() {
    let mut g = airborne(10.0);
    let (rms, max) = hold_error(&mut g, 20.0);
    println!("default world hold at 10 m: rms {rms:.4} m, max {max:.4} m");
    assert!(max < 0.5, "max {max}");
    assert!(
        rms > 1e-4,
        "a hold on noisy sensors is not exact: rms {rms}"
    );
    // The estimate is close to, but not, the truth.
    let e = g.vehicle.estimate().position;
    let t = g.vehicle.world().truth().position;
    assert!((e - t).norm() < 0.5 && (e - t).norm() > 0.0);
}

#[test]
fn wind_leans_the_vehicle_into_it_and_the_hold_recovers() {
    let mut g = airborne(32.0);
    set(&mut g, "SIM_WIND_T", 1.0); // uniform with height: 8 m/s at 32 m
    set(&mut g, "SIM_WIND_DIR", 270.0); // from the west: air moving east
    set(&mut g, "SIM_WIND_SPD", 8.0);
    g.run(30.0);
    let lean = lean_deg(&g);
    println!("lean in 8 m/s: {lean:.2}°");
    assert!((5.0..=15.0).contains(&lean), "lean {lean}°");
    // Into the wind: the body's z axis (thrust) tilts towards the west (negative east).
    let up = g.vehicle.world().truth().attitude * nalgebra::Vector3::z();
    assert!(up.y > 0.0, "thrust points west: body z {up:?}");
    let (rms, max) = hold_error(&mut g, 20.0);
    assert!(max < 0.5, "hold in steady wind: rms {rms}, max {max}");
    // WIND reports it as ArduPilot does.
    g.run(1.1);
    let w = only!(g.take(), WIND).last().cloned().unwrap();
    assert!(
        (w.direction - 270.0).abs() < 1.0 && (w.speed - 8.0).abs() < 0.1,
        "{w:?}"
    );
}

#[test]
fn a_gps_loss_in_guided_lands_without_gps_and_disarms() {
    for name in ["SIM_GPS1_ENABLE", "SIM_GPS_DISABLE"] {
        let mut g = airborne(15.0);
        let value = if name == "SIM_GPS1_ENABLE" { 0.0 } else { 1.0 };
        set(&mut g, name, value);
        let mut seen = Vec::new();
        let t_land = run_collecting(&mut g, 20.0, &mut seen, |v| {
            v.autopilot().mode() == firedrone_sitl::vehicle::FlightMode::Land
        })
        .expect("EKF failsafe: LAND");
        println!("{name}: LAND {t_land:.1} s after the loss");
        assert!((3.0..=8.0).contains(&t_land), "{t_land}");
        assert!(seen.contains(&"EKF variance".to_string()), "{seen:?}");
        assert!(
            seen.contains(&"EKF Failsafe: changed to LAND Mode".to_string()),
            "{seen:?}"
        );
        // EKF_STATUS_REPORT says so: no absolute position, constant-position mode.
        g.run(0.6);
        let ekf = only!(g.take(), EKF_STATUS_REPORT).last().cloned().unwrap();
        assert_eq!(ekf.flags.bits() & 0x10, 0, "{:?}", ekf.flags);
        assert_ne!(ekf.flags.bits() & 0x80, 0, "{:?}", ekf.flags);
        let t_disarm = run_collecting(&mut g, 60.0, &mut seen, |v| !v.autopilot().is_armed())
            .expect("landed and disarmed");
        assert!(g.vehicle.is_landed());
        let drift = g.vehicle.world().truth().position.xy().norm();
        println!("{name}: disarmed {t_disarm:.1} s after LAND, {drift:.2} m from the start");
        assert!(drift < 10.0, "drifted {drift} m without GPS");
        // No GPS: GUIDED and arming in it are refused, with ArduCopter's reasons.
        let r = g.set_mode(4);
        assert_ne!(r, ACCEPTED);
        let reasons = texts(&mut g).join(" | ");
        assert!(reasons.contains("requires position"), "{reasons}");
        // The other name follows.
        let other = if name == "SIM_GPS1_ENABLE" {
            "SIM_GPS_DISABLE"
        } else {
            "SIM_GPS1_ENABLE"
        };
        let i = firedrone_sitl::params::index_of_mav_name(other).unwrap();
        assert_eq!(g.vehicle.params().value(i), 1.0 - value as f64);
    }
}

#[test]
fn arming_needs_a_3d_fix_and_sys_status_follows() {
    let mut g = Gcs::real_world();
    set(&mut g, "SIM_GPS1_ENABLE", 0.0);
    g.run(6.0); // past the dead reckoning: no position
    g.take();
    assert_eq!(g.set_mode(0), ACCEPTED); // STABILIZE needs no GPS
    g.set_mode(4);
    let msgs = g.take();
    assert!(
        Gcs::status_texts(&msgs)
            .iter()
            .any(|t| t.contains("requires position")),
        "GUIDED without GPS"
    );
    set(&mut g, "SIM_GPS1_ENABLE", 1.0);
    g.run(0.5);
    assert_eq!(g.set_mode(4), ACCEPTED);
    set(&mut g, "SIM_GPS1_ENABLE", 0.0);
    g.run(2.0);
    g.take();
    assert_ne!(g.arm(), ACCEPTED);
    let reasons = texts(&mut g).join(" | ");
    assert!(reasons.contains("PreArm: Need 3D Fix"), "{reasons}");
    g.run(1.1);
    let msgs = g.take();
    let sys = only!(&msgs, SYS_STATUS).last().cloned().unwrap();
    let gps = MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_GPS;
    assert!(sys.onboard_control_sensors_present.contains(gps));
    assert!(!sys.onboard_control_sensors_health.contains(gps));
    assert!(
        !sys.onboard_control_sensors_health
            .contains(MavSysStatusSensor::MAV_SYS_STATUS_PREARM_CHECK)
    );
    let raw = only!(&msgs, GPS_RAW_INT).last().cloned().unwrap();
    assert_eq!(raw.fix_type, GpsFixType::GPS_FIX_TYPE_NO_FIX);
    assert_eq!(raw.satellites_visible, 0);
}

#[test]
fn armed_in_guided_the_vehicle_idles_on_the_ground_until_the_take_off() {
    let mut g = Gcs::real_world();
    g.run(0.5);
    assert_eq!(g.set_mode(4), ACCEPTED);
    assert_eq!(g.arm(), ACCEPTED);
    g.run(3.0);
    assert!(g.vehicle.is_landed(), "sensor noise must not make it hop");
    let w = g.vehicle.world().plant().state().rotor_speed;
    let idle = g.vehicle.config().control.limits.omega_spin_armed;
    assert!(
        w.iter().all(|x| (x - idle).abs() < 1.0),
        "ground idle: {w:?}"
    );
    let r = g.command(
        MavCmd::MAV_CMD_NAV_TAKEOFF,
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 5.0],
    );
    assert_eq!(r, ACCEPTED, "{:?}", texts(&mut g));
    let t = g.run_until(20.0, |v| v.world().truth().position.z < -4.7);
    assert!(t.is_some(), "climbed to 5 m");
}

#[test]
fn a_gps_glitch_is_rejected_then_reset_to() {
    let mut g = airborne(10.0);
    // 0.0003° of latitude: 33 m north.
    set(&mut g, "SIM_GPS1_GLTCH_X", 0.0003);
    let mut seen = Vec::new();
    run_collecting(&mut g, 3.0, &mut seen, |_| false);
    assert!(
        seen.contains(&"GPS Glitch or Compass error".to_string()),
        "{seen:?}"
    );
    // While it is rejected the vehicle holds where it truly is.
    let truth = g.vehicle.world().truth().position;
    assert!(
        truth.xy().norm() < 0.5,
        "held through the glitch: {truth:?}"
    );
    run_collecting(&mut g, 10.0, &mut seen, |_| false);
    assert!(seen.contains(&"Glitch cleared".to_string()), "{seen:?}");
}

#[test]
fn a_weak_motor_still_holds_and_a_dead_one_crashes_and_disarms() {
    // ArduCopter output 1 (front-right) at 85 % of its thrust.
    let mut g = airborne(20.0);
    set(&mut g, "SIM_ENGINE_MUL", 0.85);
    set(&mut g, "SIM_ENGINE_FAIL", 1.0);
    g.run(5.0);
    let (rms, max) = hold_error(&mut g, 10.0);
    println!("motor 1 at 85 %: hold rms {rms:.3} m, max {max:.3} m");
    assert!(max < 1.0, "{max}");
    assert!(g.vehicle.autopilot().is_armed());

    // Dead: it comes down, the crash check disarms it, nothing is NaN.
    set(&mut g, "SIM_ENGINE_MUL", 0.0);
    let mut seen = Vec::new();
    let t = run_collecting(&mut g, 30.0, &mut seen, |v| !v.autopilot().is_armed());
    let msgs = g.take();
    println!("motor 1 dead: disarmed after {t:?} s; {seen:?}");
    assert!(t.is_some(), "disarmed: {seen:?}");
    assert!(seen.contains(&"Crash: Disarming".to_string()), "{seen:?}");
    let s = g.vehicle.world().truth();
    assert!(
        s.position
            .iter()
            .chain(s.velocity.iter())
            .all(|x| x.is_finite())
    );
    for m in only!(&msgs, ATTITUDE) {
        assert!(m.roll.is_finite() && m.pitch.is_finite() && m.yaw.is_finite());
    }
}

#[test]
fn a_motor_too_weak_to_hold_reports_a_potential_thrust_loss() {
    // Output 1 at 20 %: the others cannot make up for it while keeping the vehicle level.
    let mut g = airborne(20.0);
    set(&mut g, "SIM_ENGINE_MUL", 0.2);
    set(&mut g, "SIM_ENGINE_FAIL", 1.0);
    let mut seen = Vec::new();
    run_collecting(&mut g, 10.0, &mut seen, |_| false);
    assert!(
        seen.contains(&"Potential Thrust Loss (1)".to_string()),
        "{seen:?}"
    );
    let s = g.vehicle.world().truth();
    assert!(s.position.z > -19.0, "it came down: {}", s.position.z);
}

#[test]
fn inject_failure_gps_off_lands_and_ok_restores_the_fix() {
    let mut g = airborne(10.0);
    let r = g.command(
        MavCmd::MAV_CMD_INJECT_FAILURE,
        [4.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(r, ACCEPTED);
    let mut seen = Vec::new();
    run_collecting(&mut g, 20.0, &mut seen, |v| {
        v.autopilot().mode() == firedrone_sitl::vehicle::FlightMode::Land
    })
    .expect("LAND");
    assert!(
        seen.iter()
            .any(|t| t == "EKF Failsafe: changed to LAND Mode")
    );
    run_collecting(&mut g, 60.0, &mut seen, |v| !v.autopilot().is_armed()).expect("disarmed");
    let r = g.command(
        MavCmd::MAV_CMD_INJECT_FAILURE,
        [4.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(r, ACCEPTED);
    g.run(1.0);
    let raw = only!(g.take(), GPS_RAW_INT).last().cloned().unwrap();
    assert_eq!(raw.fix_type, GpsFixType::GPS_FIX_TYPE_3D_FIX);
}

#[test]
fn inject_failure_refuses_what_it_cannot_simulate() {
    let mut g = Gcs::real_world();
    g.run(0.5);
    for (p, result) in [
        ([5.0, 1.0, 0.0], MavResult::MAV_RESULT_UNSUPPORTED), // optical flow
        ([104.0, 1.0, 0.0], MavResult::MAV_RESULT_UNSUPPORTED), // RC signal
        ([4.0, 3.0, 0.0], MavResult::MAV_RESULT_UNSUPPORTED), // GPS GARBAGE
        ([101.0, 4.0, 1.0], MavResult::MAV_RESULT_UNSUPPORTED), // motor WRONG
        ([101.0, 1.0, 7.0], MavResult::MAV_RESULT_DENIED),    // no motor 7
        ([4.0, f32::NAN, 0.0], MavResult::MAV_RESULT_DENIED),
        ([4.0, 99.0, 0.0], MavResult::MAV_RESULT_UNSUPPORTED),
    ] {
        let r = g.command(
            MavCmd::MAV_CMD_INJECT_FAILURE,
            [p[0], p[1], p[2], 0.0, 0.0, 0.0, 0.0],
        );
        assert_eq!(r, result, "{p:?}");
        assert!(!texts(&mut g).is_empty(), "{p:?}: a reason");
    }
    assert!(!g.vehicle.injected_faults().any(), "nothing changed");
    // Battery OFF: the monitor goes quiet and SYS_STATUS says so; OK brings it back.
    g.command(
        MavCmd::MAV_CMD_INJECT_FAILURE,
        [100.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    g.run(1.1);
    let msgs = g.take();
    assert!(only!(&msgs, BATTERY_STATUS).is_empty());
    let sys = only!(&msgs, SYS_STATUS).last().cloned().unwrap();
    assert!(
        !sys.onboard_control_sensors_health
            .contains(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_BATTERY)
    );
    g.command(
        MavCmd::MAV_CMD_INJECT_FAILURE,
        [100.0, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    g.run(1.1);
    let b = only!(g.take(), BATTERY_STATUS).last().cloned().unwrap();
    assert!(
        b.voltages[0] < 20_000,
        "WRONG reads low: {} mV",
        b.voltages[0]
    );
}

#[test]
fn a_shove_pushes_and_the_hold_recovers() {
    let mut g = airborne(10.0);
    let start = g.vehicle.world().truth().position;
    set(&mut g, "SIM_SHOVE_X", 15.0);
    set(&mut g, "SIM_SHOVE_TIME", 500.0);
    g.run(1.0);
    let pushed = (g.vehicle.world().truth().position - start).xy().norm();
    assert!(pushed > 0.3, "pushed {pushed} m");
    let i = firedrone_sitl::params::index_of_mav_name("SIM_SHOVE_TIME").unwrap();
    assert_eq!(
        g.vehicle.params().value(i),
        0.0,
        "SIM_SHOVE_TIME returns to 0"
    );
    g.run(10.0);
    let back = (g.vehicle.world().truth().position - start).norm();
    assert!(back < 0.3, "back within {back} m");
}

#[test]
fn a_low_sim_batt_voltage_triggers_the_battery_failsafe() {
    let mut g = airborne(10.0);
    set(&mut g, "BATT_FS_LOW_ACT", 2.0); // RTL
    set(&mut g, "BATT_LOW_VOLT", 21.0);
    set(&mut g, "BATT_LOW_TIMER", 1.0);
    set(&mut g, "SIM_BATT_VOLTAGE", 20.5);
    let mut seen = Vec::new();
    run_collecting(&mut g, 5.0, &mut seen, |v| {
        v.autopilot().mode() == firedrone_sitl::vehicle::FlightMode::Rtl
            || v.autopilot().mode() == firedrone_sitl::vehicle::FlightMode::Land
    })
    .expect("battery failsafe");
    assert!(seen.iter().any(|t| t.contains("Battery")), "{seen:?}");
}

fn full_forward(g: &mut Gcs) {
    g.send(MavMessage::MANUAL_CONTROL(MANUAL_CONTROL_DATA {
        x: 1000,
        y: 0,
        z: 0,
        r: 0,
        buttons: 0,
        target: 1,
        ..Default::default()
    }));
}

#[test]
fn rc_failure_loses_the_sticks() {
    let mut g = Gcs::real_world();
    set(&mut g, "SIM_RC_FAIL", 1.0);
    g.run(1.0);
    full_forward(&mut g);
    assert!(
        g.vehicle.autopilot().current_sticks().is_none(),
        "no pulses: the sticks never arrive"
    );
    // With the radio back they do.
    set(&mut g, "SIM_RC_FAIL", 0.0);
    full_forward(&mut g);
    assert!(g.vehicle.autopilot().current_sticks().is_some());
}

#[test]
fn bad_world_values_are_refused_with_the_current_value_and_a_reason() {
    let mut g = Gcs::real_world();
    g.run(0.2);
    g.take();
    for (name, value) in [
        ("SIM_WIND_SPD", f32::NAN),
        ("SIM_WIND_SPD", -1.0),
        ("SIM_ENGINE_FAIL", 16.0),
        ("SIM_ENGINE_FAIL", 1.5),
        ("SIM_WIND_T", 3.0),
        ("AHRS_EKF_TYPE", 2.0),
        ("SIM_GPS1_HZ", 0.0),
    ] {
        let i = firedrone_sitl::params::index_of_mav_name(name).unwrap();
        let before = g.vehicle.params().value(i);
        g.send(MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: value,
            target_system: 1,
            target_component: 1,
            param_id: name.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        }));
        let msgs = g.take();
        let echoed = only!(&msgs, PARAM_VALUE);
        assert_eq!(echoed.len(), 1, "{name}");
        assert_eq!(
            echoed[0].param_value as f64, before,
            "{name}: the current value"
        );
        assert!(
            !Gcs::status_texts(&msgs).is_empty(),
            "{name} {value}: a reason"
        );
        assert_eq!(g.vehicle.params().value(i), before, "{name}: unchanged");
    }
}

#[test]
fn the_same_seed_gives_the_same_flight_and_another_seed_another() {
    let fly = |seed: f32| {
        let mut g = Gcs::real_world();
        set(&mut g, "SIM_SEED", seed);
        set(&mut g, "SIM_GPS1_NOISE", 0.5);
        set(&mut g, "SIM_WIND_SPD", 5.0);
        set(&mut g, "SIM_WIND_TURB", 1.0);
        let mut g2 = g;
        g2.run(2.0);
        g2.set_mode(4);
        g2.arm();
        g2.command(
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0],
        );
        g2.run(15.0);
        let s = g2.vehicle.world().truth();
        (s.position, s.attitude)
    };
    let a = fly(3.0);
    let b = fly(3.0);
    let c = fly(4.0);
    assert_eq!(a, b, "same seed, same bytes");
    assert_ne!(a.0, c.0, "another seed, another flight");
}

#[test]
fn what_the_soak_found_stays_fixed() {
    // A message interval long enough to overflow the schedule is refused.
    let mut g = Gcs::new();
    g.run(0.1);
    let r = g.command(
        MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
        [33.0, 1e20, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert_eq!(r, MavResult::MAV_RESULT_DENIED);
    g.run(0.5);
    assert!(
        !only!(g.take(), GLOBAL_POSITION_INT).is_empty(),
        "still streamed"
    );
    // A vanishing inertia set in flight loses the vehicle as a wreck, never as NaN.
    let mut g = Gcs::airborne(10.0);
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0FF8,
        [0.0, 100.0, -10.0],
        [0.0; 3],
        0.0,
    );
    g.run(1.0);
    set(&mut g, "FD_IXX", 1e-9);
    g.run(2.0);
    let s = g.vehicle.world().truth();
    assert!(
        s.position
            .iter()
            .chain(s.velocity.iter())
            .all(|x| x.is_finite())
    );
    for m in only!(g.take(), ATTITUDE) {
        assert!(m.roll.is_finite() && m.pitch.is_finite());
    }
}
