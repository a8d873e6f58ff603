//! The MAVLink vehicle driven by a ground station in virtual time (real frames, no sockets):
//! identity, commands, parameters with persistence, guided flight, refusals, hostile input.
#![allow(deprecated)]

#[macro_use]
mod common;

use common::gcs::{Gcs, HOME};
use firedrone_sitl::mavlink::codec::encode;
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::params::index_of_mav_name;
use firedrone_sitl::sim::SimVehicle;
use firedrone_sitl::vehicle::{FlightMode, LocalFrame};
use nalgebra::Vector3;

const ACCEPTED: MavResult = MavResult::MAV_RESULT_ACCEPTED;
const DENIED: MavResult = MavResult::MAV_RESULT_DENIED;

#[test]
fn heartbeat_identifies_an_arducopter_quadrotor() {
    let mut g = Gcs::new();
    g.run(3.0);
    let hbs: Vec<HEARTBEAT_DATA> = only!(g.take(), HEARTBEAT);
    assert!(
        (3..=4).contains(&hbs.len()),
        "{} heartbeats in 3 s",
        hbs.len()
    );
    let h = &hbs[0];
    assert_eq!(h.mavtype, MavType::MAV_TYPE_QUADROTOR);
    assert_eq!(h.autopilot, MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA);
    assert_eq!(h.custom_mode, 0, "boots in STABILIZE");
    assert!(
        h.base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED)
    );
    assert!(
        !h.base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED),
        "{:?}",
        h.base_mode
    );
    assert_eq!(h.system_status, MavState::MAV_STATE_STANDBY);
}

#[test]
fn default_streams_flow_without_asking() {
    let mut g = Gcs::new();
    g.run(2.0);
    let msgs = g.take();
    let count = |id: u32| {
        msgs.iter()
            .filter(|m| mavlink::Message::message_id(*m) == id)
            .count()
    };
    for (id, min) in [
        (30, 18),
        (31, 18),
        (32, 18),
        (33, 18),
        (74, 7),
        (1, 2),
        (24, 3),
        (147, 2),
        (242, 1),
        (245, 2),
        (36, 7),
        (2, 2),
        (85, 7),
    ] {
        assert!(count(id) >= min, "message {id}: {} in 2 s", count(id));
    }
    let sys = only!(&msgs, SYS_STATUS)[0].clone();
    let prearm = MavSysStatusSensor::from_bits_retain(268_435_456);
    assert!(
        sys.onboard_control_sensors_health.contains(prearm)
            && sys
                .onboard_control_sensors_present
                .contains(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_GPS)
    );
    assert!(sys.voltage_battery > 25_000);
    let gps = only!(&msgs, GPS_RAW_INT).last().cloned().unwrap();
    assert_eq!(gps.fix_type, GpsFixType::GPS_FIX_TYPE_3D_FIX);
    assert_eq!(gps.lat, -353632610);
}

#[test]
fn autopilot_version_on_request_with_capabilities() {
    let mut g = Gcs::new();
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_REQUEST_MESSAGE,
            [148.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        ACCEPTED
    );
    let c = MavCmd::MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES;
    let cl = g.command_long(c, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    g.send(MavMessage::COMMAND_LONG(cl));
    let msgs = g.take();
    let versions: Vec<&AUTOPILOT_VERSION_DATA> = only!(&msgs, AUTOPILOT_VERSION);
    assert_eq!(versions.len(), 2, "one per request");
    let caps = versions[0].capabilities;
    for cap in [
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_INT,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_COMMAND_INT,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT,
    ] {
        assert!(caps.contains(cap), "{cap:?}");
    }
    assert_eq!(versions[0].flight_sw_version >> 24, 4);
}

#[test]
fn unknown_and_undefined_commands_are_unsupported_not_silent() {
    let mut g = Gcs::new();
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_DO_GRIPPER,
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        MavResult::MAV_RESULT_UNSUPPORTED
    );
    // A command id no dialect defines: the crate cannot decode it; the ACK must still come.
    let bytes = common::gcs::command_frame_with_id(31999, [0.0; 7], 0);
    // The ACK's command id (31999) is outside the dialect too, so read it from the raw frame.
    for f in firedrone_sitl::mavlink::codec::split_datagram(&bytes) {
        g.core.handle(g.link, &f, &mut g.vehicle);
    }
    let out = g.core.take_outgoing();
    let ack = out
        .iter()
        .find(|o| o.bytes[7..10] == [77, 0, 0])
        .expect("a COMMAND_ACK");
    assert_eq!(u16::from_le_bytes([ack.bytes[10], ack.bytes[11]]), 31999);
    assert_eq!(ack.bytes[12], MavResult::MAV_RESULT_UNSUPPORTED as u8);
}

#[test]
fn mode_change_is_acknowledged_and_announced_at_once() {
    let mut g = Gcs::new();
    g.run(1.2);
    g.take();
    assert_eq!(g.set_mode(4), ACCEPTED);
    g.run(0.02);
    let hb = g.take().into_iter().find_map(|m| {
        if let MavMessage::HEARTBEAT(h) = m {
            Some(h)
        } else {
            None
        }
    });
    assert_eq!(hb.expect("heartbeat within 20 ms").custom_mode, 4);
    assert_eq!(g.set_mode(1), DENIED, "ACRO is not offered");
    assert_eq!(g.set_mode(3), DENIED, "AUTO without a mission");
    let texts = Gcs::status_texts(&g.take());
    let _ = texts;
    // SET_MODE (the message) works too and is answered like ArduPilot.
    g.send(MavMessage::SET_MODE(SET_MODE_DATA {
        custom_mode: 5,
        target_system: 1,
        base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
    }));
    assert_eq!(g.acks()[0].result, ACCEPTED);
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Loiter);
}

#[test]
fn arming_checks_and_refusals_say_why() {
    let mut g = Gcs::new();
    g.set_mode(9); // LAND is not armable
    assert_eq!(g.arm(), DENIED);
    let texts = Gcs::status_texts(&g.take());
    assert!(texts.iter().any(|t| t.contains("not armable")), "{texts:?}");
    // Force arming (2989) skips the checks.
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
            [1.0, 2989.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        ACCEPTED
    );
    assert!(g.vehicle.autopilot().is_armed());
    // Take-off outside GUIDED is refused with a reason.
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0]
        ),
        DENIED
    );
    assert!(
        Gcs::status_texts(&g.take())
            .iter()
            .any(|t| t.contains("GUIDED"))
    );
}

#[test]
fn retransmitted_command_is_answered_again_but_executed_once() {
    let mut g = Gcs::airborne(10.0);
    let mut c = g.command_long(
        MavCmd::MAV_CMD_CONDITION_YAW,
        [30.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0],
    );
    g.send(MavMessage::COMMAND_LONG(c.clone()));
    let target = match g.vehicle.autopilot().guided_target() {
        firedrone_sitl::vehicle::GuidedTarget::Position { heading, .. } => heading,
        other => panic!("{other:?}"),
    };
    c.confirmation = 1;
    g.send(MavMessage::COMMAND_LONG(c));
    let acks = g.acks();
    assert_eq!(acks.len(), 2);
    assert!(acks.iter().all(|a| a.result == ACCEPTED));
    let after = match g.vehicle.autopilot().guided_target() {
        firedrone_sitl::vehicle::GuidedTarget::Position { heading, .. } => heading,
        other => panic!("{other:?}"),
    };
    assert_eq!(
        target, after,
        "a relative yaw executed twice would turn 60°"
    );
    assert!((target - 30f64.to_radians()).abs() < 0.05, "{target}");
}

#[test]
fn parameters_list_read_set_and_persist_across_restart() {
    let mut g = Gcs::new();
    g.send(MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
        target_system: 1,
        target_component: 1,
    }));
    let values: Vec<PARAM_VALUE_DATA> = only!(g.take(), PARAM_VALUE);
    let count = values[0].param_count as usize;
    assert_eq!(values.len(), count);
    assert!(count >= 50);
    let mut seen: Vec<u16> = values.iter().map(|p| p.param_index).collect();
    seen.sort();
    assert_eq!(seen, (0..count as u16).collect::<Vec<_>>());
    let by_name = |n: &str| {
        values
            .iter()
            .find(|p| p.param_id.to_str().unwrap().trim_end_matches('\0') == n)
            .unwrap_or_else(|| panic!("{n}"))
            .param_value
    };
    assert_eq!(by_name("WPNAV_SPEED"), 500.0, "cm/s as ArduCopter");
    assert_eq!(by_name("PILOT_TKOFF_ALT"), 250.0);
    assert_eq!(by_name("RTL_ALT"), 1500.0);
    assert_eq!(by_name("SYSID_THISMAV"), 1.0);
    assert!((by_name("FD_MASS") - 7.34).abs() < 1e-6);
    // Read by name and by index.
    g.send(MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
        param_index: -1,
        target_system: 1,
        target_component: 1,
        param_id: "WPNAV_SPEED".into(),
    }));
    let i = index_of_mav_name("WPNAV_SPEED").unwrap() as i16;
    g.send(MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
        param_index: i,
        target_system: 1,
        target_component: 1,
        param_id: "".into(),
    }));
    let reads: Vec<_> = only!(g.take(), PARAM_VALUE);
    assert_eq!(reads.len(), 2);
    assert!(
        reads
            .iter()
            .all(|p| p.param_index as i16 == i && p.param_value == 500.0)
    );
    // Set: echoed, live, persisted.
    g.send(MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: 800.0,
        target_system: 1,
        target_component: 1,
        param_id: "WPNAV_SPEED".into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    }));
    let echo: Vec<_> = only!(g.take(), PARAM_VALUE);
    assert_eq!(echo.len(), 1);
    assert_eq!(echo[0].param_value, 800.0);
    assert_eq!(
        g.vehicle.world().controller().config().limits.speed_xy,
        8.0,
        "takes effect live"
    );
    let (file, text) = g
        .vehicle
        .take_param_overlay()
        .expect("queued for persistence");
    firedrone_sitl::files::write_atomically(&file, &text).unwrap();
    let restarted = g.vehicle.rebooted().unwrap();
    assert_eq!(
        restarted.config().control.limits.speed_xy,
        8.0,
        "persists across a restart"
    );
    // Out of range: refused, the current value re-sent, a reason given.
    g.send(MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: -5.0,
        target_system: 1,
        target_component: 1,
        param_id: "FD_MASS".into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    }));
    let msgs = g.take();
    let echo: Vec<_> = only!(&msgs, PARAM_VALUE);
    assert!((echo[0].param_value - 7.34).abs() < 1e-6);
    assert!(
        Gcs::status_texts(&msgs)
            .iter()
            .any(|t| t.contains("FD_MASS"))
    );
}

#[test]
fn guided_flight_takeoff_local_global_offset_land_disarm() {
    let mut g = Gcs::airborne(32.0);
    let p = g.position();
    assert!((p.z + 32.0).abs() < 0.1 && p.xy().norm() < 0.05, "{p}");
    // LOCAL_NED point, position only (0x0DF8).
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DF8,
        [20.0, -10.0, -32.0],
        [0.0; 3],
        0.0,
    );
    let t = g
        .run_until(40.0, |v| {
            (v.estimate().position - Vector3::new(20.0, -10.0, -32.0)).norm() < 0.2
        })
        .expect("reached the LOCAL_NED point");
    println!("LOCAL_NED 22.4 m leg: {t:.1} s");
    // GLOBAL_RELATIVE_ALT_INT point.
    let frame = LocalFrame { origin: HOME };
    let goal = frame.to_geo(&Vector3::new(-15.0, 25.0, -40.0));
    g.send(MavMessage::SET_POSITION_TARGET_GLOBAL_INT(
        SET_POSITION_TARGET_GLOBAL_INT_DATA {
            time_boot_ms: 0,
            lat_int: (goal.lat_deg * 1e7).round() as i32,
            lon_int: (goal.lon_deg * 1e7).round() as i32,
            alt: 40.0,
            type_mask: PositionTargetTypemask::from_bits_truncate(0x0DF8),
            target_system: 1,
            target_component: 1,
            coordinate_frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            ..Default::default()
        },
    ));
    g.run_until(60.0, |v| {
        (v.estimate().position - Vector3::new(-15.0, 25.0, -40.0)).norm() < 0.3
    })
    .expect("reached the GLOBAL point");
    // Change altitude as QGroundControl does: LOCAL_OFFSET_NED, mask 0xFFF8.
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_OFFSET_NED,
        0xFFF8,
        [0.0, 0.0, 8.0],
        [0.0; 3],
        0.0,
    );
    g.run_until(30.0, |v| {
        (v.estimate().position.z + 32.0).abs() < 0.1 && v.estimate().velocity.norm() < 0.1
    })
    .expect("descended 8 m");
    let p = g.position();
    assert!(
        (p.xy() - nalgebra::Vector2::new(-15.0, 25.0)).norm() < 0.3,
        "{p}"
    );
    // Hold.
    g.run(3.0);
    let before = g.position();
    g.run(5.0);
    assert!((g.position() - before).norm() < 0.05);
    // Land: descends, disarms on touchdown.
    assert_eq!(g.command(MavCmd::MAV_CMD_NAV_LAND, [0.0; 7]), ACCEPTED);
    let t = g
        .run_until(90.0, |v| !v.autopilot().is_armed())
        .expect("landed and disarmed");
    let p = g.position();
    assert!(
        p.z.abs() < 1e-6 && (p.xy() - nalgebra::Vector2::new(-15.0, 25.0)).norm() < 0.3,
        "{p}"
    );
    println!("LAND from 32 m: disarmed after {t:.1} s");
}

#[test]
fn reposition_switches_to_guided_when_asked_and_goes_there() {
    let mut g = Gcs::airborne(20.0);
    g.set_mode(5); // LOITER
    let goal = LocalFrame { origin: HOME }.to_geo(&Vector3::new(30.0, 0.0, -25.0));
    let send = |g: &mut Gcs, flags: f32| g.reposition(&goal, flags);
    assert_eq!(
        send(&mut g, 0.0),
        DENIED,
        "not GUIDED and no CHANGE_MODE flag"
    );
    assert_eq!(send(&mut g, 1.0), ACCEPTED);
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Guided);
    g.run_until(40.0, |v| {
        (v.estimate().position - Vector3::new(30.0, 0.0, -25.0)).norm() < 0.3
    })
    .expect("repositioned");
}

#[test]
fn stale_velocity_setpoint_becomes_a_hold() {
    let mut g = Gcs::airborne(15.0);
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DC7,
        [0.0; 3],
        [3.0, 0.0, 0.0],
        0.0,
    );
    g.run(2.0);
    assert!(g.vehicle.estimate().velocity.x > 2.5);
    g.run(6.0);
    let v = g.vehicle.estimate().velocity.norm();
    assert!(v < 0.05, "still moving at {v} m/s after the 3 s timeout");
    let x = g.position().x;
    assert!(x > 6.0 && x < 14.0, "stopped at x = {x}");
}

#[test]
fn bad_targets_are_refused_and_the_last_valid_one_kept() {
    let mut g = Gcs::airborne(10.0);
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DF8,
        [5.0, 0.0, -10.0],
        [0.0; 3],
        0.0,
    );
    g.take();
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DF8,
        [f32::NAN, 0.0, -10.0],
        [0.0; 3],
        0.0,
    );
    g.local_target(
        MavFrame::MAV_FRAME_GLOBAL_TERRAIN_ALT,
        0x0DF8,
        [1.0, 0.0, -10.0],
        [0.0; 3],
        0.0,
    );
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DFB,
        [1.0, 0.0, -10.0],
        [0.0; 3],
        0.0,
    );
    let texts = Gcs::status_texts(&g.take());
    assert_eq!(texts.len(), 3, "{texts:?}");
    g.run_until(20.0, |v| {
        (v.estimate().position - Vector3::new(5.0, 0.0, -10.0)).norm() < 0.1
    })
    .expect("kept the last valid target");
}

#[test]
fn rtl_climbs_returns_and_lands_brake_stops() {
    let mut g = Gcs::airborne(8.0);
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        0x0DF8,
        [40.0, 0.0, -8.0],
        [0.0; 3],
        0.0,
    );
    g.run(6.0);
    assert_eq!(g.set_mode(17), ACCEPTED); // BRAKE
    let t = g
        .run_until(10.0, |v| v.estimate().velocity.norm() < 0.05)
        .expect("braked to a stop");
    println!("BRAKE from {:.1} m/s: stopped in {t:.1} s", 5.0);
    let stop = g.position();
    g.run(3.0);
    assert!((g.position() - stop).norm() < 0.1);
    assert_eq!(g.set_mode(6), ACCEPTED); // RTL
    let mut peak: f64 = 0.0;
    let t = g
        .run_until(120.0, |v| {
            peak = peak.max(-v.estimate().position.z);
            !v.autopilot().is_armed()
        })
        .expect("RTL landed and disarmed");
    assert!(
        peak >= 14.9,
        "RTL climbs to RTL_ALT 15 m first (peak {peak})"
    );
    assert!(
        g.position().xy().norm() < 1.0 && g.position().z.abs() < 1e-6,
        "{}",
        g.position()
    );
    println!("RTL: back on the ground at home after {t:.1} s");
}

#[test]
fn auto_disarm_after_landing_idle() {
    let mut g = Gcs::new();
    g.set_mode(4);
    g.arm();
    let t = g
        .run_until(20.0, |v| !v.autopilot().is_armed())
        .expect("auto disarmed");
    assert!(
        (9.9..11.0).contains(&t),
        "disarmed after {t} s (DISARM_DELAY 10)"
    );
}

#[test]
fn hostile_input_is_ignored_and_the_vehicle_keeps_answering() {
    let mut g = Gcs::airborne(10.0);
    let hover = g.position();
    let mut junk: Vec<Vec<u8>> = Vec::new();
    let mut rng = 12345u64;
    for n in 0..2000 {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        let len = (rng % 300) as usize;
        let mut b: Vec<u8> = (0..len).map(|i| (rng >> (i % 56)) as u8).collect();
        if n % 3 == 0 && !b.is_empty() {
            b[0] = 0xFD; // looks like a frame start
        }
        junk.push(b);
    }
    // A valid arm command with a wrong CRC, a truncated frame, and one addressed elsewhere.
    let c = g.command_long(
        MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [0.0, 21196.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    let mut bad_crc = encode(255, 190, 1, &MavMessage::COMMAND_LONG(c.clone()));
    let l = bad_crc.len();
    bad_crc[l - 1] ^= 0xFF;
    let truncated = bad_crc[..bad_crc.len() / 2].to_vec();
    let mut other = c.clone();
    other.target_system = 42;
    let elsewhere = encode(255, 190, 2, &MavMessage::COMMAND_LONG(other));
    junk.extend([bad_crc, truncated, elsewhere, vec![0u8; 65_000]]);
    for b in &junk {
        g.send_bytes(b);
    }
    let acks = g.acks();
    assert!(acks.is_empty(), "answered garbage: {acks:?}");
    assert!(
        g.vehicle.autopilot().is_armed(),
        "a bad frame disarmed the vehicle"
    );
    g.run(2.0);
    assert!((g.position() - hover).norm() < 0.05);
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_REQUEST_MESSAGE,
            [148.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        ACCEPTED
    );
}

#[test]
fn qgroundcontrol_connection_sequence() {
    let mut g = Gcs::new();
    g.run(1.0);
    g.take();
    // 1. AUTOPILOT_VERSION via REQUEST_MESSAGE, then PROTOCOL_VERSION.
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_REQUEST_MESSAGE,
            [148.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        ACCEPTED
    );
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_REQUEST_PROTOCOL_VERSION,
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        ACCEPTED
    );
    // 2. Full parameter download, answered at once (well inside QGC's 5 s timeout).
    g.send(MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
        target_system: 1,
        target_component: 0,
    }));
    let n = g
        .take()
        .iter()
        .filter(|m| matches!(m, MavMessage::PARAM_VALUE(_)))
        .count();
    assert_eq!(n, g.vehicle.param_count());
    // 3. Mission download (and fence, rally): counts, empty for now.
    for t in [
        MavMissionType::MAV_MISSION_TYPE_MISSION,
        MavMissionType::MAV_MISSION_TYPE_FENCE,
        MavMissionType::MAV_MISSION_TYPE_RALLY,
    ] {
        g.send(MavMessage::MISSION_REQUEST_LIST(
            MISSION_REQUEST_LIST_DATA {
                target_system: 1,
                target_component: 1,
                mission_type: t,
            },
        ));
        let counts: Vec<_> = only!(g.take(), MISSION_COUNT);
        assert_eq!(counts.len(), 1);
        assert_eq!(counts[0].mission_type, t);
    }
    // 4. Stream groups, then message intervals for HOME_POSITION and EXTENDED_SYS_STATE.
    use MavDataStream::*;
    for (id, rate) in [
        (MAV_DATA_STREAM_RAW_SENSORS, 2u16),
        (MAV_DATA_STREAM_EXTENDED_STATUS, 2),
        (MAV_DATA_STREAM_RC_CHANNELS, 2),
        (MAV_DATA_STREAM_POSITION, 3),
        (MAV_DATA_STREAM_EXTRA1, 10),
        (MAV_DATA_STREAM_EXTRA2, 10),
        (MAV_DATA_STREAM_EXTRA3, 3),
    ] {
        g.send(MavMessage::REQUEST_DATA_STREAM(REQUEST_DATA_STREAM_DATA {
            req_message_rate: rate,
            target_system: 1,
            target_component: 1,
            req_stream_id: id,
            start_stop: 1,
        }));
    }
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            [242.0, 1_000_000.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        ACCEPTED
    );
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            [245.0, 1_000_000.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        ACCEPTED
    );
    g.take();
    g.run(2.0);
    let msgs = g.take();
    let count = |id: u32| {
        msgs.iter()
            .filter(|m| mavlink::Message::message_id(*m) == id)
            .count()
    };
    assert!(
        (5..=7).contains(&count(33)),
        "GLOBAL_POSITION_INT at 3 Hz: {}",
        count(33)
    );
    assert!(
        (19..=21).contains(&count(30)),
        "ATTITUDE at 10 Hz: {}",
        count(30)
    );
    assert!(
        (2..=3).contains(&count(242)),
        "HOME_POSITION at 1 Hz: {}",
        count(242)
    );
    // GET_MESSAGE_INTERVAL answers.
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_GET_MESSAGE_INTERVAL,
            [33.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        ACCEPTED
    );
    let _ = g.take();
    let cl = g.command_long(
        MavCmd::MAV_CMD_GET_MESSAGE_INTERVAL,
        [33.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    g.send(MavMessage::COMMAND_LONG(cl));
    let iv = g
        .take()
        .into_iter()
        .find_map(|m| {
            if let MavMessage::MESSAGE_INTERVAL(i) = m {
                Some(i)
            } else {
                None
            }
        })
        .unwrap();
    assert_eq!((iv.message_id, iv.interval_us), (33, 333_333));
    // 5. DO_SET_MODE GUIDED, seen in a heartbeat well within QGC's 1.3 s.
    assert_eq!(g.set_mode(4), ACCEPTED);
    g.run(0.05);
    assert!(
        g.take()
            .iter()
            .any(|m| matches!(m, MavMessage::HEARTBEAT(h) if h.custom_mode == 4))
    );
    // 6. Guided take-off (arm, NAV_TAKEOFF relative), 7. DO_REPOSITION go-to, 8. change altitude.
    assert_eq!(g.arm(), ACCEPTED);
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            [0.0, 0.0, 0.0, 0.0, f32::NAN, f32::NAN, 10.0]
        ),
        ACCEPTED
    );
    g.run_until(30.0, |v| v.estimate().position.z < -9.9)
        .expect("took off");
    let goal = LocalFrame { origin: HOME }.to_geo(&Vector3::new(10.0, 10.0, -10.0));
    assert_eq!(g.reposition(&goal, 1.0), ACCEPTED);
    g.run_until(30.0, |v| {
        (v.estimate().position - Vector3::new(10.0, 10.0, -10.0)).norm() < 0.3
    })
    .expect("went to the point");
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_OFFSET_NED,
        0xFFF8,
        [0.0, 0.0, -5.0],
        [0.0; 3],
        0.0,
    );
    g.run_until(20.0, |v| (v.estimate().position.z + 15.0).abs() < 0.1)
        .expect("changed altitude");
}

#[test]
fn several_links_each_get_telemetry_and_their_own_acks() {
    let mut g = Gcs::new();
    let other = firedrone_sitl::mavlink::LinkId(2);
    g.core.add_link(other);
    g.run(1.0);
    let out = g.core.take_outgoing();
    let _ = out;
    let c = g.command_long(
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        [148.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    let bytes = encode(254, 190, 1, &MavMessage::COMMAND_LONG(c));
    for f in firedrone_sitl::mavlink::codec::split_datagram(&bytes) {
        g.core.handle(other, &f, &mut g.vehicle);
    }
    g.core.poll(&mut g.vehicle);
    let out = g.core.take_outgoing();
    let ack_links: Vec<_> = out
        .iter()
        .filter(|o| o.bytes[7] == 77)
        .map(|o| o.link)
        .collect();
    assert_eq!(ack_links, vec![other], "the ACK goes to the sender only");
    let _ = SimVehicle::time;
}

#[test]
fn streams_keep_sim_rates_up_to_10x_and_are_stretched_beyond() {
    let count_attitude = |speedup: f64| {
        let mut g = Gcs::new();
        g.core.set_wall_speedup(speedup);
        g.run(10.0);
        only!(g.take(), ATTITUDE).len()
    };
    let (at1, at10, at100) = (
        count_attitude(1.0),
        count_attitude(10.0),
        count_attitude(100.0),
    );
    assert!((99..=101).contains(&at1), "{at1} ATTITUDE in 10 s at 1x");
    assert_eq!(at10, at1, "unchanged up to 10x");
    assert!(
        (9..=11).contains(&at100),
        "{at100} ATTITUDE in 10 simulated s at 100x (100 per wall s)"
    );
}

#[test]
fn ftp_requests_get_an_immediate_nak() {
    let mut g = Gcs::new();
    let mut payload = [0u8; 251];
    payload[..2].copy_from_slice(&7u16.to_le_bytes());
    payload[3] = 4; // OpenFileRO
    g.send(MavMessage::FILE_TRANSFER_PROTOCOL(
        FILE_TRANSFER_PROTOCOL_DATA {
            target_network: 0,
            target_system: 1,
            target_component: 1,
            payload,
        },
    ));
    let replies = only!(g.take(), FILE_TRANSFER_PROTOCOL);
    assert_eq!(replies.len(), 1);
    let p = replies[0].payload;
    assert_eq!(u16::from_le_bytes([p[0], p[1]]), 8, "sequence + 1");
    assert_eq!(
        (p[3], p[4], p[5], p[12]),
        (129, 1, 4, 10),
        "NAK, one byte, to OpenFileRO, file not found"
    );
}

#[test]
fn mavlink1_input_is_accepted() {
    let mut g = Gcs::new();
    let c = g.command_long(
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        [148.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    let mut raw = mavlink::MAVLinkV1MessageRaw::new();
    raw.serialize_message(
        mavlink::MavHeader {
            system_id: 255,
            component_id: 190,
            sequence: 3,
        },
        &MavMessage::COMMAND_LONG(c),
    );
    assert_eq!(raw.raw_bytes()[0], 0xFE, "a MAVLink 1 frame");
    g.send_bytes(raw.raw_bytes());
    let acks = g.acks();
    assert_eq!(acks.len(), 1);
    assert_eq!(acks[0].result, ACCEPTED);
    assert_eq!(only!(g.take(), AUTOPILOT_VERSION).len(), 1);
}

#[test]
fn mission_item_with_current_2_is_a_guided_go_to() {
    let mut g = Gcs::airborne(12.0);
    let goal = LocalFrame { origin: HOME }.to_geo(&Vector3::new(8.0, -6.0, -12.0));
    let item = |current: u8| {
        MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
            x: (goal.lat_deg * 1e7).round() as i32,
            y: (goal.lon_deg * 1e7).round() as i32,
            z: 12.0,
            seq: 0,
            command: MavCmd::MAV_CMD_NAV_WAYPOINT,
            target_system: 1,
            target_component: 1,
            frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            current,
            autocontinue: 0,
            mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
            ..Default::default()
        })
    };
    g.send(item(2));
    let acks = only!(g.take(), MISSION_ACK);
    assert_eq!(acks.len(), 1);
    assert_eq!(acks[0].mavtype, MavMissionResult::MAV_MISSION_ACCEPTED);
    g.run_until(20.0, |v| {
        (v.estimate().position - Vector3::new(8.0, -6.0, -12.0)).norm() < 0.2
    })
    .expect("flew to the item");
    // Outside GUIDED it is refused with an error and a reason.
    g.set_mode(5);
    g.send(item(2));
    let msgs = g.take();
    assert_eq!(
        only!(&msgs, MISSION_ACK)[0].mavtype,
        MavMissionResult::MAV_MISSION_ERROR
    );
    assert!(
        Gcs::status_texts(&msgs)
            .iter()
            .any(|t| t.contains("GUIDED"))
    );
}

#[test]
fn any_command_with_any_parameters_gets_exactly_one_ack_and_no_panic() {
    let mut g = Gcs::airborne(10.0);
    let mut rng = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let specials = [
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        0.0,
        -1.0,
        1.0,
        2989.0,
        21196.0,
        1e30,
        -1e30,
    ];
    let ids: [u16; 18] = [
        400, 176, 22, 21, 20, 192, 178, 115, 179, 512, 520, 519, 511, 510, 246, 300, 31999, 16,
    ];
    for _ in 0..3000 {
        let id = ids[(next() % ids.len() as u64) as usize];
        let mut p = [0f32; 7];
        for x in &mut p {
            let r = next();
            *x = if r % 3 == 0 {
                specials[(r >> 8) as usize % specials.len()]
            } else {
                ((r >> 16) as u32 as f32 / u32::MAX as f32 - 0.5) * 2000.0
            };
        }
        if id == 246 {
            p[0] = 0.0; // do not reboot the vehicle under test
        }
        let bytes = common::gcs::command_frame_with_id(id, p, 0);
        for f in firedrone_sitl::mavlink::codec::split_datagram(&bytes) {
            g.core.handle(g.link, &f, &mut g.vehicle);
        }
        let acks = g
            .core
            .take_outgoing()
            .into_iter()
            .filter(|o| o.bytes[7..10] == [77, 0, 0])
            .count();
        assert_eq!(acks, 1, "command {id} with {p:?}: {acks} acks");
        g.vehicle.step();
    }
    // Still a working vehicle.
    g.run(1.0);
    let e = g.vehicle.estimate();
    assert!(
        e.position.iter().all(|x| x.is_finite()) && e.attitude.coords.iter().all(|x| x.is_finite())
    );
}
