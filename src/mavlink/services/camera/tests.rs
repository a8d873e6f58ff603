#![allow(deprecated)]

use super::capture::IN_FLIGHT;
use super::*;
use crate::builtin::Shipped;
use crate::mavlink::dialect::*;
use crate::mavlink::outbox::{Body, LinkId, Sent, To};
use crate::sim::scenario::Scenario;
use crate::vehicle::GeoPoint;

const GCS: Peer = Peer {
    link: LinkId(7),
    system: 255,
    component: 190,
};

fn vehicle() -> SimVehicle {
    let origin = GeoPoint {
        lat_deg: -35.0,
        lon_deg: 149.0,
        alt_m: 584.0,
    };
    let mut v = SimVehicle::new(
        vec![crate::builtin::DEFAULT_PARAMS.into()],
        None,
        origin,
        0.0,
    )
    .unwrap();
    let file = Shipped::Scenario.find("paper").unwrap();
    v.set_site(Scenario::load(&file).unwrap().site());
    v
}

fn aiming() -> VideoStream {
    VideoStream {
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
    }
}

fn thermal() -> VideoStream {
    VideoStream {
        id: 2,
        name: "Thermal".into(),
        uri: "5601".into(),
        thermal: true,
        ..aiming()
    }
}

fn camera(streams: Vec<VideoStream>, video_capture: bool) -> CameraService {
    let mut cam = CameraService::new(
        CameraSetup {
            streams,
            video_capture,
        },
        1_700_000_000_000_000,
    );
    cam.set_storage(Some(Storage {
        total_bytes: 100 << 30,
        available_bytes: 50 << 30,
    }));
    cam
}

/// A COMMAND_LONG `id` with params 1–3 to the camera; everything it queued.
fn ask(cam: &mut CameraService, v: &SimVehicle, id: MavCmd, p: [f32; 3]) -> Vec<Sent> {
    let cmd = Command {
        id: id as u16,
        p: [p[0], p[1], p[2], 0.0],
        x: 0.0,
        y: 0.0,
        z: 0.0,
        frame: None,
        confirmation: 0,
    };
    let mut out = Outbox::new(1, CAMERA_COMPONENT);
    cam.command(GCS, cmd, v, &mut out);
    out.into_items()
}

/// The ACK's result (it must come first, from the camera) and the messages after it.
fn acked(items: &[Sent]) -> (MavResult, Vec<MavMessage>, Vec<String>) {
    assert!(items.iter().all(|s| s.component == CAMERA_COMPONENT));
    let Body::CommandAck { result, target, .. } = &items[0].body else {
        panic!("first is not the ACK: {items:?}");
    };
    assert_eq!(*target, (255, 190));
    assert_eq!(items[0].to, To::Link(GCS.link));
    let mut msgs = Vec::new();
    let mut texts = Vec::new();
    for s in &items[1..] {
        match &s.body {
            Body::Message(m) => msgs.push(m.clone()),
            Body::Text(_, t) => texts.push(t.clone()),
            Body::CommandAck { .. } => panic!("two ACKs: {items:?}"),
        }
    }
    (*result, msgs, texts)
}

const ACCEPTED: MavResult = MavResult::MAV_RESULT_ACCEPTED;
const REQUEST: MavCmd = MavCmd::MAV_CMD_REQUEST_MESSAGE;

#[test]
fn camera_information_comes_after_the_ack_with_the_flags_it_has() {
    let v = vehicle();
    for (streams, capture, flags) in [
        (vec![aiming()], false, 2 | 256),
        (vec![], false, 2),
        (vec![aiming()], true, 1 | 2 | 4 | 8 | 256),
    ] {
        let mut cam = camera(streams, capture);
        for (command, p1) in [
            (REQUEST, 259.0),
            (MavCmd::MAV_CMD_REQUEST_CAMERA_INFORMATION, 1.0),
        ] {
            let (result, msgs, texts) = acked(&ask(&mut cam, &v, command, [p1, 0.0, 0.0]));
            assert_eq!((result, texts.len()), (ACCEPTED, 0));
            let [MavMessage::CAMERA_INFORMATION(info)] = &msgs[..] else {
                panic!("{msgs:?}");
            };
            assert_eq!(info.flags.bits(), flags);
            assert_eq!((info.resolution_h, info.resolution_v), (640, 360));
            assert_eq!(info.cam_definition_uri.to_str().unwrap(), "");
            assert!(info.vendor_name.starts_with(b"Firedrone"));
            // 1.92 mm wide behind 1.371 mm: 70° across
            let hfov = 2.0 * (info.sensor_size_h / 2.0 / info.focal_length).atan();
            assert!((hfov.to_degrees() - 70.0).abs() < 1e-3, "{hfov}");
        }
    }
}

#[test]
fn video_stream_information_one_per_stream_or_the_one_asked() {
    let v = vehicle();
    let mut cam = camera(vec![aiming(), thermal()], false);
    let (result, msgs, _) = acked(&ask(&mut cam, &v, REQUEST, [269.0, 0.0, 0.0]));
    assert_eq!(result, ACCEPTED);
    let infos: Vec<_> = msgs
        .iter()
        .map(|m| match m {
            MavMessage::VIDEO_STREAM_INFORMATION(i) => i.clone(),
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(infos.len(), 2);
    let a = &infos[0];
    assert_eq!((a.stream_id, a.count), (1, 2));
    assert_eq!(a.mavtype, VideoStreamType::VIDEO_STREAM_TYPE_RTPUDP);
    assert_eq!(a.encoding, VideoStreamEncoding::VIDEO_STREAM_ENCODING_H264);
    assert_eq!(a.uri.to_str().unwrap(), "udp://0.0.0.0:5600");
    assert_eq!(a.name.to_str().unwrap(), "Aiming");
    assert_eq!((a.resolution_h, a.resolution_v, a.hfov), (640, 360, 70));
    assert_eq!((a.framerate, a.bitrate), (30.0, 2_000_000));
    assert_eq!(a.flags.bits(), 1, "running, not thermal");
    assert_eq!(infos[1].flags.bits(), 1 | 2, "running, thermal");
    assert_eq!(infos[1].uri.to_str().unwrap(), "5601");
    // param2 2: the thermal one alone; the older command names it in param1
    for (command, p) in [
        (REQUEST, [269.0, 2.0, 0.0]),
        (
            MavCmd::MAV_CMD_REQUEST_VIDEO_STREAM_INFORMATION,
            [2.0, 0.0, 0.0],
        ),
    ] {
        let (_, msgs, _) = acked(&ask(&mut cam, &v, command, p));
        assert!(matches!(&msgs[..], [MavMessage::VIDEO_STREAM_INFORMATION(i)] if i.stream_id == 2));
    }
    let (_, msgs, _) = acked(&ask(&mut cam, &v, REQUEST, [270.0, 1.0, 0.0]));
    assert!(
        matches!(&msgs[..], [MavMessage::VIDEO_STREAM_STATUS(s)] if s.stream_id == 1 && s.flags.bits() == 1)
    );
}

#[test]
fn settings_capture_status_and_storage_answer_after_the_ack() {
    let v = vehicle();
    let mut cam = camera(vec![aiming()], false);
    let (_, msgs, _) = acked(&ask(&mut cam, &v, REQUEST, [260.0, 0.0, 0.0]));
    assert!(
        matches!(&msgs[..], [MavMessage::CAMERA_SETTINGS(s)] if s.mode_id == CameraMode::CAMERA_MODE_IMAGE)
    );
    let (_, msgs, _) = acked(&ask(&mut cam, &v, REQUEST, [262.0, 0.0, 0.0]));
    let [MavMessage::CAMERA_CAPTURE_STATUS(s)] = &msgs[..] else {
        panic!("{msgs:?}")
    };
    assert_eq!((s.image_status, s.video_status, s.image_count), (0, 0, 0));
    assert_eq!(s.available_capacity, 50.0 * 1024.0);
    let (_, msgs, _) = acked(&ask(&mut cam, &v, REQUEST, [261.0, 0.0, 0.0]));
    let [MavMessage::STORAGE_INFORMATION(s)] = &msgs[..] else {
        panic!("{msgs:?}")
    };
    assert_eq!(s.status, StorageStatus::STORAGE_STATUS_READY);
    assert_eq!((s.storage_count, s.storage_id), (1, 1));
    assert_eq!(
        (s.total_capacity, s.used_capacity, s.available_capacity),
        (102_400.0, 51_200.0, 51_200.0)
    );
}

#[test]
fn bad_requests_are_refused_with_a_reason() {
    let v = vehicle();
    let mut cam = camera(vec![aiming()], false);
    let denied = MavResult::MAV_RESULT_DENIED;
    let unsupported = MavResult::MAV_RESULT_UNSUPPORTED;
    for (command, p, result, reason) in [
        (REQUEST, [269.0, 5.0, 0.0], denied, "no video stream 5"),
        (REQUEST, [270.0, 9.0, 0.0], denied, "no video stream 9"),
        (REQUEST, [9999.0, 0.0, 0.0], unsupported, "no message 9999"),
        (REQUEST, [f32::NAN, 0.0, 0.0], denied, "not a number"),
        (REQUEST, [-3.0, 0.0, 0.0], denied, "is not one"),
        (REQUEST, [261.0, 4.0, 0.0], denied, "no storage 4"),
        (
            MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
            [0.0, 0.05, 5.0],
            denied,
            "interval 0.05",
        ),
        (
            MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
            [0.0, 7200.0, 0.0],
            denied,
            "interval 7200",
        ),
        (
            MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
            [0.0, 1.0, 2.5],
            denied,
            "count 2.5",
        ),
        (
            MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
            [0.0, 1.0, 1e9],
            denied,
            "count 1000000000",
        ),
        (
            MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
            [0.0, 1.0, -1.0],
            denied,
            "count -1",
        ),
        (
            MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
            [0.0, 0.0, 0.0],
            denied,
            "interval 0",
        ),
        (
            MavCmd::MAV_CMD_VIDEO_START_CAPTURE,
            [0.0, 0.0, 0.0],
            unsupported,
            "needs --video",
        ),
        (
            MavCmd::MAV_CMD_SET_CAMERA_MODE,
            [0.0, 1.0, 0.0],
            denied,
            "no mode 1",
        ),
    ] {
        let (got, _, texts) = acked(&ask(&mut cam, &v, command, p));
        assert_eq!(got, result, "{command:?} {p:?}");
        assert!(
            texts.len() == 1 && texts[0].contains(reason),
            "{command:?} {p:?}: {texts:?}"
        );
    }
    assert!(cam.take_requests().is_empty());
    // No storage: FAILED, and a capture status that says idle (QGroundControl's UI waits for it)
    cam.set_storage(None);
    let (got, msgs, texts) = acked(&ask(
        &mut cam,
        &v,
        MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
        [0.0, 0.0, 1.0],
    ));
    assert_eq!(got, MavResult::MAV_RESULT_FAILED);
    assert_eq!(texts, ["Photo: no storage for photos"]);
    assert!(matches!(&msgs[..], [MavMessage::CAMERA_CAPTURE_STATUS(s)] if s.image_status == 0));
    cam.set_storage(Some(Storage {
        total_bytes: 1 << 30,
        available_bytes: MIN_FREE_BYTES - 1,
    }));
    let (got, _, texts) = acked(&ask(
        &mut cam,
        &v,
        MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
        [0.0, 0.0, 1.0],
    ));
    assert_eq!(got, MavResult::MAV_RESULT_FAILED);
    assert!(texts[0].contains("storage full"), "{texts:?}");
}

/// The photo requests queued, by index.
fn photo_indices(cam: &mut CameraService) -> Vec<u32> {
    cam.take_requests()
        .into_iter()
        .map(|r| match r {
            CameraRequest::Photo(p) => p.index,
            other => panic!("{other:?}"),
        })
        .collect()
}

#[test]
fn a_single_photo_is_asked_of_the_edge_and_reported_when_written() {
    let mut v = vehicle();
    for _ in 0..400 {
        v.step();
    }
    let mut cam = camera(vec![aiming()], false);
    let (result, _, _) = acked(&ask(
        &mut cam,
        &v,
        MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
        [0.0, 0.0, 1.0],
    ));
    assert_eq!(result, ACCEPTED);
    let requests = cam.take_requests();
    let [CameraRequest::Photo(p)] = &requests[..] else {
        panic!("{requests:?}")
    };
    assert_eq!(p.index, 0);
    assert_eq!((p.camera.width_px, p.camera.height_px), (640, 360));
    assert_eq!(cam.capture.image_status(), 1, "being written");
    let mut out = Outbox::new(1, CAMERA_COMPONENT);
    cam.photo_done(0, Ok("file:///tmp/photos/photo-0001.png".into()), &mut out);
    let items = out.into_items();
    let [
        Sent {
            to: To::All,
            body: Body::Message(MavMessage::CAMERA_IMAGE_CAPTURED(c)),
            ..
        },
    ] = &items[..]
    else {
        panic!("{items:?}")
    };
    assert_eq!(
        (c.image_index, c.capture_result),
        (0, MavBool::MAV_BOOL_TRUE)
    );
    assert_eq!(
        c.file_url.to_str().unwrap(),
        "file:///tmp/photos/photo-0001.png"
    );
    let t = v.time().as_micros();
    assert_eq!(c.time_boot_ms as u64, t / 1000);
    assert_eq!(c.time_utc, 1_700_000_000_000_000 + t);
    assert_eq!((c.lat / 10_000_000, c.lon / 10_000_000), (-35, 149));
    let norm: f32 = c.q.iter().map(|x| x * x).sum();
    assert!((norm - 1.0).abs() < 1e-5, "{:?}", c.q);
    assert_eq!((cam.capture.image_status(), cam.capture.reported()), (0, 1));
    // A failed write: capture_result 0 and the reason; not counted
    acked(&ask(
        &mut cam,
        &v,
        MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
        [0.0, 0.0, 1.0],
    ));
    assert_eq!(photo_indices(&mut cam), [1]);
    let mut out = Outbox::new(1, CAMERA_COMPONENT);
    cam.photo_done(1, Err("disk on fire".into()), &mut out);
    let items = out.into_items();
    assert!(matches!(&items[0].body, Body::Text(_, t) if t == "Photo 1: disk on fire"));
    assert!(
        matches!(&items[1].body, Body::Message(MavMessage::CAMERA_IMAGE_CAPTURED(c)) if c.capture_result == MavBool::MAV_BOOL_FALSE && c.image_index == 1)
    );
    // counted all the same: image_count is the next index (MAVSDK asks for those it missed)
    assert_eq!(cam.capture.reported(), 2);
    let (_, msgs, _) = acked(&ask(&mut cam, &v, REQUEST, [263.0, 0.0, 0.0]));
    assert!(
        matches!(&msgs[..], [MavMessage::CAMERA_IMAGE_CAPTURED(c)] if c.image_index == 0 && c.capture_result == MavBool::MAV_BOOL_TRUE)
    );
    let (result, _, texts) = acked(&ask(&mut cam, &v, REQUEST, [263.0, 5.0, 0.0]));
    assert_eq!(result, MavResult::MAV_RESULT_DENIED);
    assert_eq!(texts, ["Camera: no photo 5 kept"]);
    // An index it never asked for is ignored
    let mut out = Outbox::new(1, CAMERA_COMPONENT);
    cam.photo_done(9, Ok("file:///x".into()), &mut out);
    assert!(out.into_items().is_empty());
}

/// Steps the vehicle `seconds` and polls the camera every 4 ms; the photos asked for, each
/// reported written at once.
fn fly(cam: &mut CameraService, v: &mut SimVehicle, seconds: f64) -> Vec<(u32, u64)> {
    let mut taken = Vec::new();
    let until = v.time().as_micros() + (seconds * 1e6) as u64;
    while v.time().as_micros() < until {
        for _ in 0..4 {
            v.step();
        }
        let mut out = Outbox::new(1, CAMERA_COMPONENT);
        cam.poll(v, 1, &mut out);
        for index in photo_indices(cam) {
            taken.push((index, v.time().as_micros()));
            cam.photo_done(index, Ok(format!("file:///p{index}.png")), &mut out);
        }
    }
    taken
}

#[test]
fn an_interval_takes_its_count_in_simulated_time_then_stops() {
    let mut v = vehicle();
    let mut cam = camera(vec![aiming()], false);
    let start = MavCmd::MAV_CMD_IMAGE_START_CAPTURE;
    let (result, _, _) = acked(&ask(&mut cam, &v, start, [0.0, 0.5, 4.0]));
    assert_eq!(result, ACCEPTED);
    assert_eq!(cam.capture.image_status(), 3, "interval, one being written");
    let first = photo_indices(&mut cam);
    assert_eq!(first, [0]);
    let mut out = Outbox::new(1, CAMERA_COMPONENT);
    cam.photo_done(0, Ok("file:///p0.png".into()), &mut out);
    let taken = fly(&mut cam, &mut v, 3.0);
    let times: Vec<u64> = taken.iter().map(|t| t.1).collect();
    assert_eq!(taken.iter().map(|t| t.0).collect::<Vec<_>>(), [1, 2, 3]);
    // every 0.5 s of simulated time (polled every 10 ms)
    for (n, t) in times.iter().enumerate() {
        let want = 500_000 * (n as u64 + 1);
        assert!((want..want + 10_000).contains(t), "photo {n} at {t} µs");
    }
    assert_eq!((cam.capture.image_status(), cam.capture.reported()), (0, 4));
    // A busy interval refuses a second start; STOP ends an unlimited one
    acked(&ask(&mut cam, &v, start, [0.0, 1.0, 0.0]));
    let (result, _, texts) = acked(&ask(&mut cam, &v, start, [0.0, 1.0, 1.0]));
    assert_eq!(
        result,
        MavResult::MAV_RESULT_TEMPORARILY_REJECTED,
        "{texts:?}"
    );
    assert_eq!(fly(&mut cam, &mut v, 2.05).len(), 1 + 2);
    acked(&ask(
        &mut cam,
        &v,
        MavCmd::MAV_CMD_IMAGE_STOP_CAPTURE,
        [0.0; 3],
    ));
    assert!(fly(&mut cam, &mut v, 3.0).is_empty());
    assert_eq!(cam.capture.image_status(), 0);
}

#[test]
fn photos_the_edge_has_not_written_are_bounded() {
    let mut v = vehicle();
    let mut cam = camera(vec![aiming()], false);
    acked(&ask(
        &mut cam,
        &v,
        MavCmd::MAV_CMD_IMAGE_START_CAPTURE,
        [0.0, 0.2, 0.0],
    ));
    // 4 s of 0.2 s photos, none reported written: only IN_FLIGHT are asked for
    let mut asked = cam.take_requests().len();
    for _ in 0..1000 {
        for _ in 0..4 {
            v.step();
        }
        let mut out = Outbox::new(1, CAMERA_COMPONENT);
        cam.poll(&v, 1, &mut out);
        asked += cam.take_requests().len();
    }
    assert_eq!(asked, IN_FLIGHT);
    assert_eq!(cam.capture.image_status(), 3);
}

#[test]
fn the_heartbeat_is_the_cameras_once_a_second() {
    let mut v = vehicle();
    let mut cam = camera(vec![aiming()], false);
    let mut beats = 0;
    while v.time().as_micros() < 10_000_000 {
        for _ in 0..4 {
            v.step();
        }
        let mut out = Outbox::new(1, CAMERA_COMPONENT);
        cam.poll(&v, 1, &mut out);
        for s in out.into_items() {
            let Body::Message(MavMessage::HEARTBEAT(h)) = s.body else {
                panic!("{s:?}")
            };
            assert_eq!((s.to, s.component), (To::All, CAMERA_COMPONENT));
            assert_eq!(h.mavtype, MavType::MAV_TYPE_CAMERA);
            assert_eq!(h.autopilot, MavAutopilot::MAV_AUTOPILOT_INVALID);
            beats += 1;
        }
    }
    // 10 s (the first at once)
    assert_eq!(beats, 10);
    // A rebooted vehicle's clock starts at zero again: the heartbeat goes on at once
    let mut rebooted = vehicle();
    rebooted.step();
    let mut out = Outbox::new(1, CAMERA_COMPONENT);
    cam.poll(&rebooted, 1, &mut out);
    assert_eq!(out.into_items().len(), 1);
}

#[test]
fn video_capture_with_a_sink_is_asked_of_the_edge() {
    let v = vehicle();
    let mut cam = camera(vec![aiming(), thermal()], true);
    let (result, _, _) = acked(&ask(
        &mut cam,
        &v,
        MavCmd::MAV_CMD_VIDEO_START_CAPTURE,
        [2.0, 0.0, 0.0],
    ));
    assert_eq!(result, ACCEPTED);
    let (result, _, _) = acked(&ask(
        &mut cam,
        &v,
        MavCmd::MAV_CMD_VIDEO_START_CAPTURE,
        [2.0, 0.0, 0.0],
    ));
    assert_eq!(result, MavResult::MAV_RESULT_TEMPORARILY_REJECTED);
    let (_, msgs, _) = acked(&ask(&mut cam, &v, REQUEST, [262.0, 0.0, 0.0]));
    assert!(matches!(&msgs[..], [MavMessage::CAMERA_CAPTURE_STATUS(s)] if s.video_status == 1));
    acked(&ask(
        &mut cam,
        &v,
        MavCmd::MAV_CMD_VIDEO_STOP_CAPTURE,
        [0.0; 3],
    ));
    let requests = cam.take_requests();
    assert!(matches!(
        &requests[..],
        [
            CameraRequest::StartVideo { stream_id: 2 },
            CameraRequest::StopVideo
        ]
    ));
    // A sink that failed: not recording, and the GCS hears why
    acked(&ask(
        &mut cam,
        &v,
        MavCmd::MAV_CMD_VIDEO_START_CAPTURE,
        [0.0, 0.0, 0.0],
    ));
    let mut out = Outbox::new(1, CAMERA_COMPONENT);
    cam.video_capture_failed("no encoder", &mut out);
    assert!(
        matches!(&out.into_items()[0].body, Body::Text(_, t) if t == "Video capture: no encoder")
    );
    let (_, msgs, _) = acked(&ask(&mut cam, &v, REQUEST, [262.0, 0.0, 0.0]));
    assert!(matches!(&msgs[..], [MavMessage::CAMERA_CAPTURE_STATUS(s)] if s.video_status == 0));
    let (result, _, _) = acked(&ask(
        &mut cam,
        &v,
        MavCmd::MAV_CMD_SET_CAMERA_MODE,
        [0.0, 1.0, 0.0],
    ));
    assert_eq!(result, ACCEPTED);
}
