//! Failsafes over MAVLink with ArduCopter's parameters: GCS heartbeat loss, battery low, the
//! geofence. Each is triggered, and the resulting mode and the landing are checked.
#![allow(deprecated)]

#[macro_use]
mod common;

use common::gcs::Gcs;
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::vehicle::FlightMode;
use nalgebra::Vector3;

fn set_param(g: &mut Gcs, name: &str, value: f32) {
    assert!(g.set_param(name, value), "{name} = {value} not accepted");
    g.take();
}

fn gcs_heartbeat(g: &mut Gcs) {
    g.send(MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_GCS,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    }));
}

/// Runs `seconds` with a GCS heartbeat every second.
fn run_with_heartbeats(g: &mut Gcs, seconds: f64) {
    for _ in 0..seconds.round() as usize {
        gcs_heartbeat(g);
        g.run(1.0);
    }
}

fn texts(g: &mut Gcs) -> Vec<String> {
    Gcs::status_texts(&g.take())
}

/// The last HEARTBEAT's system_status in the inbox (which is emptied).
fn system_status(g: &mut Gcs) -> MavState {
    only!(g.take(), HEARTBEAT)
        .pop()
        .expect("a heartbeat")
        .system_status
}

#[test]
fn gcs_loss_is_ignored_by_default() {
    let mut g = Gcs::airborne(10.0);
    run_with_heartbeats(&mut g, 3.0);
    g.run(10.0);
    assert_eq!(
        g.vehicle.autopilot().mode(),
        FlightMode::Guided,
        "FS_GCS_ENABLE 0"
    );
}

#[test]
fn gcs_loss_returns_home_and_lands_and_a_regained_link_keeps_rtl() {
    let mut g = Gcs::airborne(10.0);
    set_param(&mut g, "FS_GCS_ENABLE", 1.0);
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DF8,
        [20.0, 0.0, -10.0],
        [0.0; 3],
        0.0,
    );
    run_with_heartbeats(&mut g, 10.0);
    assert!((g.position() - Vector3::new(20.0, 0.0, -10.0)).norm() < 0.5);
    gcs_heartbeat(&mut g);
    g.take();
    // Silence: after FS_GCS_TIMEOUT (5 s) it returns.
    g.run(4.5);
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Guided);
    g.run(1.0);
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Rtl);
    assert!(texts(&mut g).iter().any(|t| t == "GCS Failsafe"));
    g.run(1.1);
    assert_eq!(system_status(&mut g), MavState::MAV_STATE_CRITICAL);
    // The link comes back: the failsafe clears, RTL stays.
    gcs_heartbeat(&mut g);
    g.run(1.1);
    assert!(texts(&mut g).iter().any(|t| t == "GCS Failsafe Cleared"));
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Rtl);
    g.run_until(120.0, |v| !v.autopilot().is_armed())
        .expect("landed and disarmed");
    assert!(
        g.position().xy().norm() < 1.0,
        "landed home: {}",
        g.position()
    );
}

#[test]
fn gcs_loss_can_land_instead() {
    let mut g = Gcs::airborne(10.0);
    set_param(&mut g, "FS_GCS_ENABLE", 5.0);
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DF8,
        [15.0, 5.0, -10.0],
        [0.0; 3],
        0.0,
    );
    run_with_heartbeats(&mut g, 8.0);
    g.run(6.0);
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Land);
    g.run_until(60.0, |v| !v.autopilot().is_armed())
        .expect("landed and disarmed");
    assert!((g.position().xy() - Vector3::new(15.0, 5.0, 0.0).xy()).norm() < 0.5);
}

#[test]
fn battery_low_returns_home_and_lands() {
    let mut g = Gcs::airborne(10.0);
    // Low when 50 mAh more of the 16,000 mAh pack are used (a few seconds of hover).
    let used0 = g.vehicle.battery().consumed_mah;
    set_param(
        &mut g,
        "BATT_LOW_MAH",
        (16_000.0 - used0 - 50.0).round() as f32,
    );
    set_param(&mut g, "BATT_FS_LOW_ACT", 2.0);
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DF8,
        [10.0, 10.0, -10.0],
        [0.0; 3],
        0.0,
    );
    let t = g
        .run_until(120.0, |v| v.autopilot().mode() == FlightMode::Rtl)
        .expect("battery failsafe");
    let used = g.vehicle.battery().consumed_mah - used0;
    println!("battery failsafe after {t:.1} s, {used:.1} mAh more used");
    assert!((49.0..52.0).contains(&used), "{used} mAh");
    let said = texts(&mut g);
    assert!(
        said.iter().any(|t| t.starts_with("Battery 1 is low")),
        "{said:?}"
    );
    assert!(said.iter().any(|t| t == "Battery Failsafe"), "{said:?}");
    g.run_until(120.0, |v| !v.autopilot().is_armed())
        .expect("landed and disarmed");
    assert!(g.position().xy().norm() < 1.0);
}

#[test]
fn battery_voltage_low_for_its_timer_lands() {
    let mut g = Gcs::airborne(10.0);
    // 25.2 V full: below 25.19 V after a few mAh; it must stay low for BATT_LOW_TIMER (10 s).
    set_param(&mut g, "BATT_LOW_VOLT", 25.19);
    set_param(&mut g, "BATT_FS_LOW_ACT", 1.0);
    let low_from = g
        .run_until(120.0, |v| v.battery().voltage_v < 25.19)
        .expect("voltage falls");
    let t = g
        .run_until(30.0, |v| v.autopilot().mode() == FlightMode::Land)
        .expect("battery failsafe");
    println!("voltage low at {low_from:.1} s, LAND {t:.1} s later");
    assert!((9.8..=10.3).contains(&t), "BATT_LOW_TIMER: {t}");
    g.run_until(60.0, |v| !v.autopilot().is_armed())
        .expect("landed and disarmed");
}

#[test]
fn the_fence_refuses_targets_outside_and_a_breach_returns_home() {
    let mut g = Gcs::airborne(10.0);
    set_param(&mut g, "FENCE_ENABLE", 1.0);
    set_param(&mut g, "FENCE_RADIUS", 30.0);
    set_param(&mut g, "FENCE_ALT_MAX", 20.0);
    // Outside (within FENCE_MARGIN 2 m of the 30 m circle): refused with a reason.
    g.take();
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DF8,
        [29.0, 0.0, -10.0],
        [0.0; 3],
        0.0,
    );
    assert!(
        texts(&mut g)
            .iter()
            .any(|t| t.contains("outside the fence")),
        "refused"
    );
    assert!(matches!(
        g.vehicle.autopilot().guided_target(),
        firedrone_sitl::vehicle::GuidedTarget::Position { position, .. } if position.x.abs() < 1.0
    ));
    // Too high: refused too.
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DF8,
        [0.0, 0.0, -19.0],
        [0.0; 3],
        0.0,
    );
    assert!(texts(&mut g).iter().any(|t| t.contains("above the fence")));
    // A velocity command carries it through the circle: breach, RTL, home, landed.
    for _ in 0..100 {
        if g.vehicle.autopilot().mode() != FlightMode::Guided {
            break;
        }
        g.local_target(
            MavFrame::MAV_FRAME_LOCAL_NED,
            0x0DC7,
            [0.0; 3],
            [5.0, 0.0, 0.0],
            0.0,
        );
        g.run(0.2);
    }
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Rtl);
    let x = g.position().x;
    assert!((30.0..34.0).contains(&x), "breached at {x:.1} m");
    assert!(texts(&mut g).iter().any(|t| t == "Circle fence breached"));
    g.run_until(120.0, |v| !v.autopilot().is_armed())
        .expect("landed and disarmed");
    assert!(g.position().xy().norm() < 1.0);
}

#[test]
fn battery_critical_lands_even_after_low_returned() {
    let mut g = Gcs::airborne(10.0);
    let used0 = g.vehicle.battery().consumed_mah;
    // Low 20 mAh from now (RTL), critical 60 mAh from now (LAND).
    set_param(
        &mut g,
        "BATT_LOW_MAH",
        (16_000.0 - used0 - 20.0).round() as f32,
    );
    set_param(&mut g, "BATT_FS_LOW_ACT", 2.0);
    set_param(
        &mut g,
        "BATT_CRT_MAH",
        (16_000.0 - used0 - 60.0).round() as f32,
    );
    set_param(&mut g, "BATT_FS_CRT_ACT", 1.0);
    g.run_until(60.0, |v| v.autopilot().mode() == FlightMode::Rtl)
        .expect("low: RTL");
    g.run_until(60.0, |v| v.autopilot().mode() == FlightMode::Land)
        .expect("critical: LAND");
    let said = texts(&mut g);
    assert!(
        said.iter().any(|t| t.starts_with("Battery 1 is critical")),
        "{said:?}"
    );
    g.run_until(60.0, |v| !v.autopilot().is_armed())
        .expect("landed and disarmed");
}
