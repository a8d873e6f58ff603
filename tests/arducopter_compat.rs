//! What scripts written for ArduCopter rely on, in virtual time: the COMMAND_ACK comes before
//! the reply and the reason; ardupilotmega's messages (EKF_STATUS_REPORT, SIMSTATE, …) in
//! ArduCopter's stream groups; motors numbered in ArduCopter's QUAD/X order on the wire and in
//! the motor test; LNCH_ROUNDS loading the magazine on the ground.
#![allow(deprecated)]

#[macro_use]
mod common;

use common::gcs::Gcs;
use firedrone_sitl::frames::{arducopter_output_of_rotor, rotor_of_arducopter_output};
use firedrone_sitl::mavlink::dialect::*;
use mavlink::{Message, MessageData};

const ACCEPTED: MavResult = MavResult::MAV_RESULT_ACCEPTED;
const DENIED: MavResult = MavResult::MAV_RESULT_DENIED;

/// Sends a COMMAND_LONG and returns everything the vehicle sent back, in order.
fn replies_to(g: &mut Gcs, command: MavCmd, p: [f32; 7]) -> Vec<MavMessage> {
    g.take();
    let c = g.command_long(command, p);
    g.send(MavMessage::COMMAND_LONG(c));
    g.take()
}

fn position_of(msgs: &[MavMessage], pred: impl Fn(&MavMessage) -> bool) -> usize {
    msgs.iter()
        .position(pred)
        .unwrap_or_else(|| panic!("not found in {} replies", msgs.len()))
}

#[test]
fn the_ack_comes_before_the_requested_message() {
    let mut g = Gcs::new();
    g.run(0.2);
    for (command, p1, reply) in [
        (
            MavCmd::MAV_CMD_REQUEST_MESSAGE,
            148.0,
            AUTOPILOT_VERSION_DATA::ID,
        ),
        (
            MavCmd::MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
            1.0,
            AUTOPILOT_VERSION_DATA::ID,
        ),
        (
            MavCmd::MAV_CMD_REQUEST_MESSAGE,
            242.0,
            HOME_POSITION_DATA::ID,
        ),
        (
            MavCmd::MAV_CMD_REQUEST_MESSAGE,
            193.0,
            EKF_STATUS_REPORT_DATA::ID,
        ),
    ] {
        let msgs = replies_to(&mut g, command, [p1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(msgs.len(), 2, "{command:?} {p1}: {msgs:?}");
        let MavMessage::COMMAND_ACK(ack) = &msgs[0] else {
            panic!("{command:?} {p1}: first reply is {:?}", msgs[0]);
        };
        assert_eq!((ack.command, ack.result), (command, ACCEPTED));
        assert_eq!(msgs[1].message_id(), reply);
    }
}

#[test]
fn the_ack_comes_before_the_reason_for_a_refusal() {
    let mut g = Gcs::new();
    g.run(0.2);
    // Take-off while disarmed, an unknown mode: refusals a person caused keep their reasons.
    for (command, p) in [
        (
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 10.0],
        ),
        (
            MavCmd::MAV_CMD_DO_SET_MODE,
            [1.0, 99.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ),
    ] {
        let msgs = replies_to(&mut g, command, p);
        let ack = position_of(&msgs, |m| matches!(m, MavMessage::COMMAND_ACK(_)));
        let text = position_of(&msgs, |m| matches!(m, MavMessage::STATUSTEXT(_)));
        assert!(
            ack < text,
            "{command:?}: ACK at {ack}, STATUSTEXT at {text}"
        );
        assert_eq!(ack, 0, "{command:?}: {msgs:?}");
        let MavMessage::COMMAND_ACK(a) = &msgs[ack] else {
            unreachable!()
        };
        assert_ne!(a.result, ACCEPTED, "{command:?}");
    }
    // The SET_MODE message is acknowledged (as DO_SET_MODE) before its reason too.
    g.send(MavMessage::SET_MODE(SET_MODE_DATA {
        custom_mode: 77,
        target_system: 1,
        base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
    }));
    let msgs = g.take();
    assert!(matches!(&msgs[0], MavMessage::COMMAND_ACK(a) if a.result == DENIED));
    assert!(
        Gcs::status_texts(&msgs)
            .iter()
            .any(|t| t.contains("unknown mode 77"))
    );
}

/// STATUSTEXTs of severity WARNING or worse (EMERGENCY 0 … WARNING 4), as "severity: text".
fn warnings(msgs: &[MavMessage]) -> Vec<String> {
    msgs.iter()
        .filter_map(|m| match m {
            MavMessage::STATUSTEXT(s)
                if s.severity as u8 <= MavSeverity::MAV_SEVERITY_WARNING as u8 =>
            {
                let text = s.text.iter().take_while(|&&b| b != 0).map(|&b| b as char);
                Some(format!("{:?}: {}", s.severity, text.collect::<String>()))
            }
            _ => None,
        })
        .collect()
}

#[test]
fn qgroundcontrols_first_minute_brings_no_warning() {
    let mut g = Gcs::new();
    g.run(0.5);
    g.take();
    // The probes QGroundControl sends on every connect for messages this vehicle does not have
    // (COMPONENT_INFORMATION 395, COMPONENT_METADATA 397, and an unknown id): ArduCopter's
    // COMMAND_ACK FAILED, and no text. CAMERA_INFORMATION 259 asked of the autopilot: it is no
    // camera (component 100 is), UNSUPPORTED, no text.
    for (id, result) in [
        (395.0, MavResult::MAV_RESULT_FAILED),
        (397.0, MavResult::MAV_RESULT_FAILED),
        (259.0, MavResult::MAV_RESULT_UNSUPPORTED),
        (9999.0, MavResult::MAV_RESULT_FAILED),
    ] {
        let msgs = replies_to(
            &mut g,
            MavCmd::MAV_CMD_REQUEST_MESSAGE,
            [id, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        );
        let MavMessage::COMMAND_ACK(ack) = &msgs[0] else {
            panic!("REQUEST_MESSAGE {id}: first reply {:?}", msgs[0]);
        };
        assert_eq!(ack.result, result, "REQUEST_MESSAGE {id}");
        assert_eq!(msgs.len(), 1, "REQUEST_MESSAGE {id}: {msgs:?}");
        assert!(
            Gcs::status_texts(&msgs).is_empty(),
            "REQUEST_MESSAGE {id}: {msgs:?}"
        );
        let msgs = replies_to(
            &mut g,
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            [id, 1e6, 0.0, 0.0, 0.0, 0.0, 0.0],
        );
        let MavMessage::COMMAND_ACK(ack) = &msgs[0] else {
            panic!("SET_MESSAGE_INTERVAL {id}: first reply {:?}", msgs[0]);
        };
        assert_eq!(
            ack.result,
            MavResult::MAV_RESULT_FAILED,
            "SET_MESSAGE_INTERVAL {id}"
        );
        assert!(
            Gcs::status_texts(&msgs).is_empty(),
            "SET_MESSAGE_INTERVAL {id}"
        );
    }
    // QGroundControl's other camera probe of the autopilot (odd attempts): UNSUPPORTED too.
    let msgs = replies_to(
        &mut g,
        MavCmd::MAV_CMD_REQUEST_CAMERA_INFORMATION,
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    assert!(
        matches!(&msgs[..], [MavMessage::COMMAND_ACK(a)]
            if a.result == MavResult::MAV_RESULT_UNSUPPORTED),
        "{msgs:?}"
    );
    // The rest of its connection: version, parameters, mission, stream groups; then a minute
    // on the ground, idle.
    let mut heard = Vec::new();
    for (command, p1) in [
        (MavCmd::MAV_CMD_REQUEST_MESSAGE, 148.0),
        (MavCmd::MAV_CMD_REQUEST_PROTOCOL_VERSION, 1.0),
        (MavCmd::MAV_CMD_REQUEST_MESSAGE, 242.0),
    ] {
        heard.extend(replies_to(
            &mut g,
            command,
            [p1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ));
    }
    g.send(MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
        target_system: 1,
        target_component: 0,
    }));
    g.send(MavMessage::MISSION_REQUEST_LIST(
        MISSION_REQUEST_LIST_DATA {
            target_system: 1,
            target_component: 1,
            mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
        },
    ));
    g.send(MavMessage::REQUEST_DATA_STREAM(REQUEST_DATA_STREAM_DATA {
        req_message_rate: 4,
        target_system: 1,
        target_component: 1,
        req_stream_id: MavDataStream::MAV_DATA_STREAM_ALL,
        start_stop: 1,
    }));
    heard.extend(g.take());
    g.run(60.0);
    heard.extend(g.take());
    let params = heard
        .iter()
        .filter(|m| matches!(m, MavMessage::PARAM_VALUE(_)))
        .count();
    assert_eq!(params, g.vehicle.param_count(), "the parameters were sent");
    let heartbeats = heard
        .iter()
        .filter(|m| matches!(m, MavMessage::HEARTBEAT(_)))
        .count();
    assert!(
        (59..=62).contains(&heartbeats),
        "{heartbeats} heartbeats in a minute"
    );
    assert_eq!(warnings(&heard), Vec::<String>::new());
}

#[test]
fn ardupilotmega_messages_stream_in_arducopters_groups() {
    let mut g = Gcs::real_world();
    g.run(4.0);
    let msgs = g.take();
    let count = |id: u32| msgs.iter().filter(|m| m.message_id() == id).count();
    // 4 s at the default rates: EKF 2 Hz, SIMSTATE 4 Hz, the rest 1–2 Hz.
    for (id, min) in [
        (EKF_STATUS_REPORT_DATA::ID, 7),
        (AHRS_DATA::ID, 3),
        (AHRS2_DATA::ID, 3),
        (SIMSTATE_DATA::ID, 15),
        (VIBRATION_DATA::ID, 3),
        (POWER_STATUS_DATA::ID, 3),
        (NAV_CONTROLLER_OUTPUT_DATA::ID, 7),
        (WIND_DATA::ID, 3),
    ] {
        assert!(count(id) >= min, "message {id}: {} in 4 s", count(id));
    }
    // A healthy EKF3 with GPS, from the first report on (the vehicle boots ready to fly): the
    // flags DroneKit's is_armable and ekf_ok read.
    let ekfs = only!(&msgs, EKF_STATUS_REPORT);
    assert!(
        ekfs.iter().all(|e| e.flags.bits() == 0x33F),
        "{:?}",
        ekfs[0].flags
    );
    let ekf = ekfs.last().cloned().unwrap();
    assert_eq!(ekf.flags.bits(), 0x33F);
    for v in [
        ekf.velocity_variance,
        ekf.pos_horiz_variance,
        ekf.pos_vert_variance,
        ekf.compass_variance,
    ] {
        assert!((0.0..0.5).contains(&v), "test ratio {v}");
    }
    // SIMSTATE is the truth: on the ground, level, the accelerometer reads −g.
    let sim = only!(&msgs, SIMSTATE).last().cloned().unwrap();
    assert!((sim.zacc + 9.80665).abs() < 1e-4, "zacc {}", sim.zacc);
    assert_eq!(sim.lat, -353632610);
    assert!(sim.roll.abs() < 1e-6 && sim.pitch.abs() < 1e-6);

    // REQUEST_DATA_STREAM: EXTRA3 (12) at 5 Hz carries EKF_STATUS_REPORT, WIND, AHRS;
    // stopping EXTRA1 (10) stops SIMSTATE and AHRS2 with ATTITUDE.
    for (group, rate, start) in [
        (MavDataStream::MAV_DATA_STREAM_EXTRA3, 5u16, 1u8),
        (MavDataStream::MAV_DATA_STREAM_EXTRA1, 0, 0),
    ] {
        g.send(MavMessage::REQUEST_DATA_STREAM(REQUEST_DATA_STREAM_DATA {
            req_message_rate: rate,
            target_system: 1,
            target_component: 1,
            req_stream_id: group,
            start_stop: start,
        }));
    }
    g.run(0.1);
    g.take();
    g.run(2.0);
    let msgs = g.take();
    let count = |id: u32| msgs.iter().filter(|m| m.message_id() == id).count();
    for id in [EKF_STATUS_REPORT_DATA::ID, WIND_DATA::ID, AHRS_DATA::ID] {
        assert!((9..=11).contains(&count(id)), "{id} at 5 Hz: {}", count(id));
    }
    for id in [SIMSTATE_DATA::ID, AHRS2_DATA::ID, ATTITUDE_DATA::ID] {
        assert_eq!(count(id), 0, "{id} stopped with EXTRA1");
    }
}

#[test]
fn wind_reports_where_the_wind_comes_from() {
    let mut g = Gcs::new();
    // 6 m/s from the north-west, no time constant, uniform with height: WIND says where it
    // comes from, as ArduPilot does.
    for (name, value) in [
        ("SIM_WIND_T", 1.0),
        ("SIM_WIND_TC", 0.0),
        ("SIM_WIND_DIR", 315.0),
        ("SIM_WIND_SPD", 6.0),
    ] {
        assert!(g.set_param(name, value), "{name}");
    }
    g.run(1.1);
    let wind = only!(g.take(), WIND).last().cloned().unwrap();
    assert!((wind.direction - 315.0).abs() < 0.01, "{}", wind.direction);
    assert!((wind.speed - 6.0).abs() < 1e-4, "{}", wind.speed);
}

#[test]
fn motors_are_numbered_as_arducopter_numbers_them() {
    // QUAD/X: 1 front-right, 2 rear-left, 3 front-left, 4 rear-right.
    let g = Gcs::new();
    let motors = g.vehicle.config().airframe.motors;
    let expected_quadrant = [
        (1u8, (1.0, 1.0)),
        (2, (-1.0, -1.0)),
        (3, (1.0, -1.0)),
        (4, (-1.0, 1.0)),
    ];
    for (output, (fwd, right)) in expected_quadrant {
        let rotor = rotor_of_arducopter_output(output).unwrap();
        assert_eq!(arducopter_output_of_rotor(rotor), output);
        let p = motors[rotor].position_frd;
        assert!(
            p.x.signum() == fwd && p.y.signum() == right,
            "output {output} sits at {p:?}"
        );
    }
    assert_eq!(rotor_of_arducopter_output(5), None);
}

/// The SERVO_OUTPUT_RAW outputs 1–4 in the last message.
fn outputs(msgs: &[MavMessage]) -> [u16; 4] {
    let s = only!(msgs, SERVO_OUTPUT_RAW)
        .last()
        .cloned()
        .expect("SERVO_OUTPUT_RAW");
    [s.servo1_raw, s.servo2_raw, s.servo3_raw, s.servo4_raw]
}

#[test]
fn motor_test_spins_the_named_motor_on_the_ground() {
    let mut g = Gcs::new();
    g.run(0.5);
    // Motor A of ArduCopter's test sequence (front-right, output 1) at 30 % for 2 s.
    let msgs = replies_to(
        &mut g,
        MavCmd::MAV_CMD_DO_MOTOR_TEST,
        [1.0, 0.0, 30.0, 2.0, 0.0, 0.0, 0.0],
    );
    assert!(matches!(&msgs[0], MavMessage::COMMAND_ACK(a) if a.result == ACCEPTED));
    g.run(1.0);
    let msgs = g.take();
    assert!(Gcs::status_texts(&msgs).contains(&"starting motor test".to_string()));
    let pwm = outputs(&msgs);
    assert!((1280..=1300).contains(&pwm[0]), "output 1 at 30 %: {pwm:?}");
    assert_eq!(&pwm[1..], &[1000, 1000, 1000]);
    let w = g.vehicle.world().plant().state().rotor_speed;
    let wmax = g.vehicle.config().airframe.omega_max;
    assert!((w[0] / wmax - 0.3).abs() < 0.01, "front-right rotor {w:?}");
    assert!(w[1] == 0.0 && w[2] == 0.0 && w[3] == 0.0, "{w:?}");
    assert!(g.vehicle.is_landed(), "30 % of one motor does not lift it");
    // After the 2 s it stops by itself.
    g.run(1.5);
    let msgs = g.take();
    assert!(Gcs::status_texts(&msgs).contains(&"finished motor test".to_string()));
    assert_eq!(outputs(&msgs), [1000; 4]);

    // Sequence position B is the rear-right motor, output 4; by PWM, two motors in turn.
    let r = g.command(
        MavCmd::MAV_CMD_DO_MOTOR_TEST,
        [2.0, 1.0, 1500.0, 1.0, 2.0, 0.0, 0.0],
    );
    assert_eq!(r, ACCEPTED);
    g.run(0.6);
    let pwm = outputs(&g.take());
    assert!(
        (1490..=1500).contains(&pwm[3]) && pwm[..3] == [1000; 3],
        "B: {pwm:?}"
    );
    g.run(1.0);
    // Then C: rear-left, output 2.
    let pwm = outputs(&g.take());
    assert!(
        (1490..=1500).contains(&pwm[1]) && pwm[3] == 1000,
        "C: {pwm:?}"
    );
    g.run(1.0);
    assert_eq!(outputs(&g.take()), [1000; 4]);
}

#[test]
fn motor_test_is_refused_when_armed_or_in_flight_and_for_bad_values() {
    let mut g = Gcs::new();
    g.run(0.2);
    for (p, reason) in [
        ([5.0, 0.0, 10.0, 1.0], "no motor 5"),
        ([1.0, 0.0, 150.0, 1.0], "throttle 150"),
        ([1.0, 2.0, 10.0, 1.0], "throttle type 2"),
        ([1.0, 0.0, 10.0, 0.0], "timeout 0"),
        ([1.0, 0.0, f32::NAN, 1.0], "not a number"),
    ] {
        let msgs = replies_to(
            &mut g,
            MavCmd::MAV_CMD_DO_MOTOR_TEST,
            [p[0], p[1], p[2], p[3], 0.0, 0.0, 0.0],
        );
        assert!(matches!(&msgs[0], MavMessage::COMMAND_ACK(a) if a.result == DENIED));
        let texts = Gcs::status_texts(&msgs);
        assert!(
            texts.iter().any(|t| t.contains(reason)),
            "{reason}: {texts:?}"
        );
    }
    let mut g = Gcs::airborne(5.0);
    let msgs = replies_to(
        &mut g,
        MavCmd::MAV_CMD_DO_MOTOR_TEST,
        [1.0, 0.0, 10.0, 1.0, 0.0, 0.0, 0.0],
    );
    assert!(matches!(&msgs[0], MavMessage::COMMAND_ACK(a) if a.result == DENIED));
    assert!(Gcs::status_texts(&msgs).contains(&"Must be disarmed for motor test".to_string()));
    // In flight every output runs, in ArduCopter order; diagonal pairs share a spin direction.
    g.run(0.5);
    let pwm = outputs(&g.take());
    assert!(pwm.iter().all(|&p| p > 1100), "{pwm:?}");
}

fn rockets(msgs: &[MavMessage]) -> Option<i32> {
    only!(msgs, NAMED_VALUE_INT)
        .into_iter()
        .rev()
        .find(|n| n.name.to_str().unwrap_or("").trim_end_matches('\0') == "ROCKETS")
        .map(|n| n.value)
}

#[test]
fn lnch_rounds_loads_the_magazine_on_the_ground_only() {
    let mut g = Gcs::new();
    g.run(1.1);
    assert_eq!(rockets(&g.take()), Some(1));
    assert!(g.set_param("LNCH_ROUNDS", 2.0));
    g.run(0.1);
    let msgs = g.take();
    assert_eq!(rockets(&msgs), Some(2), "sent at once");
    assert!(
        Gcs::status_texts(&msgs).contains(&"Launcher: 2 rounds loaded".to_string()),
        "{:?}",
        Gcs::status_texts(&msgs)
    );
    assert_eq!(g.vehicle.autopilot().launcher().loaded(), 2);

    // In the air the change is refused with a reason and the value is sent back unchanged.
    let mut g = Gcs::airborne(5.0);
    g.send(MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: 3.0,
        target_system: 1,
        target_component: 1,
        param_id: "LNCH_ROUNDS".into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    }));
    let msgs = g.take();
    let values = only!(&msgs, PARAM_VALUE);
    assert_eq!(values.len(), 1);
    assert_eq!(values[0].param_value, 1.0);
    let texts = Gcs::status_texts(&msgs);
    assert!(
        texts.iter().any(|t| t.contains("land and disarm first")),
        "{texts:?}"
    );
    assert_eq!(g.vehicle.autopilot().launcher().loaded(), 1);
    // The same value again is no change and no refusal.
    g.send(MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: 1.0,
        target_system: 1,
        target_component: 1,
        param_id: "LNCH_ROUNDS".into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    }));
    assert!(Gcs::status_texts(&g.take()).is_empty());
}
