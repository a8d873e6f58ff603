//! The camera component (100) on the wire, in virtual time: its frames carry its own id and
//! follow the vehicle's signing; QGroundControl's discovery and request schedule is answered
//! ACK first and brings no warning; a broadcast command gets one ACK, the autopilot's; our own
//! camera frames looped back are dropped.
#![allow(deprecated)]

#[macro_use]
mod common;

use common::gcs::Gcs;
use firedrone_sitl::mavlink::codec::{Frame, encode, split_datagram};
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::mavlink::{CAMERA_COMPONENT, CameraSetup, VideoStream};

const KEY: [u8; 32] = [7; 32];

fn with_camera() -> Gcs {
    let mut g = Gcs::new();
    g.core.set_camera(CameraSetup {
        streams: vec![VideoStream {
            id: 1,
            name: "Aiming".into(),
            uri: "udp://0.0.0.0:5600".into(),
            width: 640,
            height: 360,
            fps: 30.0,
            bitrate_bps: 2_000_000,
            hfov_deg: 70,
            thermal: false,
            running: true,
        }],
        video_capture: false,
    });
    g
}

/// Every frame the vehicle queued for the GCS's link since the last call, decoded.
fn frames(g: &mut Gcs) -> Vec<Frame> {
    let link = g.link;
    g.core
        .take_outgoing()
        .into_iter()
        .filter(|o| o.link == link)
        .flat_map(|o| split_datagram(&o.bytes))
        .collect()
}

/// `seconds` of simulated time, polled every 10 ms; the frames sent meanwhile.
fn run(g: &mut Gcs, seconds: f64) -> Vec<Frame> {
    let mut out = Vec::new();
    let steps = (seconds * 1e6) as u64 / g.vehicle.config().sim.step_us;
    for i in 0..steps {
        g.vehicle.step();
        if i % 10 == 0 {
            g.core.poll(&mut g.vehicle);
            out.extend(frames(g));
        }
    }
    out
}

/// A COMMAND_LONG from (`system`, `component`) to (1, `target`); the frames that answer.
fn ask_from(g: &mut Gcs, from: (u8, u8), target: u8, command: MavCmd, p: [f32; 7]) -> Vec<Frame> {
    let mut c = common::gcs::command_long(command, p);
    c.target_component = target;
    let bytes = encode(from.0, from.1, 0, &MavMessage::COMMAND_LONG(c));
    for frame in split_datagram(&bytes) {
        g.core.handle(g.link, &frame, &mut g.vehicle);
    }
    frames(g)
}

fn ask(g: &mut Gcs, target: u8, command: MavCmd, p1: f32, p2: f32) -> Vec<Frame> {
    ask_from(
        g,
        (255, 190),
        target,
        command,
        [p1, p2, 0.0, 0.0, 0.0, 0.0, 0.0],
    )
}

/// (component, message) of each frame.
fn messages(frames: &[Frame]) -> Vec<(u8, MavMessage)> {
    frames
        .iter()
        .filter_map(|f| Some((f.component_id, f.message.clone()?)))
        .collect()
}

/// The STATUSTEXTs of WARNING or worse.
fn warnings(msgs: &[(u8, MavMessage)]) -> Vec<String> {
    msgs.iter()
        .filter_map(|(_, m)| match m {
            MavMessage::STATUSTEXT(s)
                if s.severity as u8 <= MavSeverity::MAV_SEVERITY_WARNING as u8 =>
            {
                Some(String::from_utf8_lossy(&s.text[..]).into_owned())
            }
            _ => None,
        })
        .collect()
}

#[test]
fn the_cameras_heartbeat_is_its_own_once_a_second() {
    let mut g = with_camera();
    let msgs = messages(&run(&mut g, 10.0));
    let camera_beats: Vec<&HEARTBEAT_DATA> = msgs
        .iter()
        .filter_map(|(c, m)| match m {
            MavMessage::HEARTBEAT(h) if *c == CAMERA_COMPONENT => Some(h),
            _ => None,
        })
        .collect();
    assert!(
        (10..=11).contains(&camera_beats.len()),
        "{}",
        camera_beats.len()
    );
    assert!(
        camera_beats
            .iter()
            .all(|h| h.mavtype == MavType::MAV_TYPE_CAMERA
                && h.autopilot == MavAutopilot::MAV_AUTOPILOT_INVALID)
    );
    // The autopilot's still come from component 1, as ArduCopter's
    let autopilot_beats = msgs
        .iter()
        .filter(|(c, m)| {
            *c == 1
                && matches!(m, MavMessage::HEARTBEAT(h) if h.mavtype == MavType::MAV_TYPE_QUADROTOR)
        })
        .count();
    assert!((10..=11).contains(&autopilot_beats), "{autopilot_beats}");
}

#[test]
fn the_cameras_frames_follow_the_vehicles_signing() {
    let mut g = with_camera();
    let unsigned = run(&mut g, 1.5);
    assert!(unsigned.iter().any(|f| f.component_id == CAMERA_COMPONENT));
    assert!(
        unsigned.iter().all(|f| f.raw[2] & 1 == 0),
        "unsigned while unkeyed"
    );
    g.core.provision_key(KEY);
    g.core.set_wall_clock(1_797_292_800_000_000, 1);
    let signed = run(&mut g, 2.5);
    let camera: Vec<&Frame> = signed
        .iter()
        .filter(|f| f.component_id == CAMERA_COMPONENT)
        .collect();
    assert!(camera.len() >= 2, "{} camera frames", camera.len());
    assert!(
        camera
            .iter()
            .all(|f| common::gcs::signed_with(&f.raw, &KEY))
    );
    assert!(
        signed
            .iter()
            .all(|f| common::gcs::signed_with(&f.raw, &KEY))
    );
}

#[test]
fn qgroundcontrols_camera_schedule_is_answered_ack_first_without_a_warning() {
    let mut g = with_camera();
    let mut heard = messages(&run(&mut g, 1.0));
    // Discovery probes the autopilot too (both ways): it is no camera.
    for (command, p1) in [
        (MavCmd::MAV_CMD_REQUEST_MESSAGE, 259.0),
        (MavCmd::MAV_CMD_REQUEST_CAMERA_INFORMATION, 1.0),
    ] {
        let reply = messages(&ask(&mut g, 1, command, p1, 0.0));
        assert!(
            matches!(&reply[..], [(1, MavMessage::COMMAND_ACK(a))]
                if a.result == MavResult::MAV_RESULT_UNSUPPORTED),
            "{reply:?}"
        );
    }
    // The camera: information, then settings, streams, capture status and storage, each the
    // ACK then the message, from component 100.
    for (command, p1, p2, reply) in [
        (MavCmd::MAV_CMD_REQUEST_MESSAGE, 259.0, 0.0, 259),
        (MavCmd::MAV_CMD_REQUEST_CAMERA_INFORMATION, 1.0, 0.0, 259),
        (MavCmd::MAV_CMD_REQUEST_MESSAGE, 260.0, 0.0, 260),
        (MavCmd::MAV_CMD_REQUEST_CAMERA_SETTINGS, 1.0, 0.0, 260),
        (MavCmd::MAV_CMD_REQUEST_MESSAGE, 269.0, 0.0, 269),
        (MavCmd::MAV_CMD_REQUEST_MESSAGE, 269.0, 1.0, 269),
        (MavCmd::MAV_CMD_REQUEST_MESSAGE, 262.0, 0.0, 262),
        (MavCmd::MAV_CMD_REQUEST_CAMERA_CAPTURE_STATUS, 1.0, 0.0, 262),
        (MavCmd::MAV_CMD_REQUEST_MESSAGE, 261.0, 0.0, 261),
        (MavCmd::MAV_CMD_REQUEST_STORAGE_INFORMATION, 0.0, 0.0, 261),
    ] {
        let msgs = messages(&ask(&mut g, CAMERA_COMPONENT, command, p1, p2));
        assert_eq!(msgs.len(), 2, "{command:?} {p1}: {msgs:?}");
        let (100, MavMessage::COMMAND_ACK(ack)) = &msgs[0] else {
            panic!("{command:?} {p1}: first {:?}", msgs[0]);
        };
        assert_eq!(
            (ack.command, ack.result),
            (command, MavResult::MAV_RESULT_ACCEPTED)
        );
        assert_eq!((ack.target_system, ack.target_component), (255, 190));
        assert_eq!(msgs[1].0, CAMERA_COMPONENT);
        assert_eq!(mavlink::Message::message_id(&msgs[1].1), reply);
        heard.extend(msgs);
    }
    heard.extend(messages(&run(&mut g, 30.0)));
    assert_eq!(warnings(&heard), Vec::<String>::new());
}

#[test]
fn a_broadcast_command_gets_one_ack_the_autopilots() {
    let mut g = with_camera();
    run(&mut g, 0.5);
    let msgs = messages(&ask(&mut g, 0, MavCmd::MAV_CMD_REQUEST_MESSAGE, 148.0, 0.0));
    let acks: Vec<u8> = msgs
        .iter()
        .filter(|(_, m)| matches!(m, MavMessage::COMMAND_ACK(_)))
        .map(|(c, _)| *c)
        .collect();
    assert_eq!(acks, [1]);
}

#[test]
fn our_own_camera_frames_looped_back_are_dropped() {
    let mut g = with_camera();
    run(&mut g, 0.5);
    let p = [259.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let looped = ask_from(
        &mut g,
        (1, CAMERA_COMPONENT),
        CAMERA_COMPONENT,
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        p,
    );
    assert!(looped.is_empty(), "{:?}", messages(&looped));
    // From another system's camera, the same command is answered
    let other = ask_from(
        &mut g,
        (2, CAMERA_COMPONENT),
        CAMERA_COMPONENT,
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        p,
    );
    assert_eq!(messages(&other).len(), 2);
}

#[test]
fn without_a_camera_nothing_answers_component_100() {
    let mut g = Gcs::new();
    g.run(0.5);
    g.take();
    let msgs = ask(
        &mut g,
        CAMERA_COMPONENT,
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        259.0,
        0.0,
    );
    assert!(msgs.is_empty(), "{:?}", messages(&msgs));
}
