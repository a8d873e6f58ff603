use std::collections::BTreeMap;

use super::reader::line_time;
use super::records::{MIN_FRAME, STAMP_LEN};
use super::{TlogRecord, read};
use crate::debrief::{EventEntry, JournalLine, Shot};
use crate::mavlink::codec::encode;
use crate::mavlink::dialect::*;
use crate::mavlink::identity::arducopter_mode_number;
use crate::vehicle::FlightMode;
use crate::vehicle::{GeoPoint, LocalFrame};
use crate::vocab::{EventKind, ShotResult, TimelineKind};
use ::rand::{Rng, SeedableRng};
use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;

/// 2026-12-15T14:47:35.250Z.
const T0: u64 = 1_797_346_055_250_000;
const HOME: GeoPoint = GeoPoint {
    lat_deg: -35.363261,
    lon_deg: 149.16523,
    alt_m: 584.0,
};

/// A tlog being written: records at seconds after `T0`.
#[derive(Default)]
struct Log {
    bytes: Vec<u8>,
    seq: u8,
}

impl Log {
    fn at(&mut self, t_s: f64, sysid: u8, compid: u8, msg: MavMessage) -> &mut Self {
        let frame = encode(sysid, compid, self.seq, &msg);
        self.seq = self.seq.wrapping_add(1);
        self.raw(T0 + (t_s * 1e6).round() as u64, &frame)
    }
    fn vehicle(&mut self, t_s: f64, msg: MavMessage) -> &mut Self {
        self.at(t_s, 1, 1, msg)
    }
    fn gcs(&mut self, t_s: f64, msg: MavMessage) -> &mut Self {
        self.at(t_s, 255, 190, msg)
    }
    fn raw(&mut self, stamp: u64, frame: &[u8]) -> &mut Self {
        self.bytes.extend_from_slice(&stamp.to_be_bytes());
        self.bytes.extend_from_slice(frame);
        self
    }
}

fn heartbeat(mode: FlightMode, armed: bool) -> MavMessage {
    let mut base_mode = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        | MavModeFlag::MAV_MODE_FLAG_STABILIZE_ENABLED;
    if armed {
        base_mode |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
    }
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: arducopter_mode_number(mode),
        mavtype: MavType::MAV_TYPE_QUADROTOR,
        autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
        base_mode,
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

fn gcs_heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_GCS,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

fn e7(deg: f64) -> i32 {
    (deg * 1e7).round() as i32
}

/// GLOBAL_POSITION_INT `north`, `east` m from home and `up` m above it, moving at `v` (NED,
/// m/s), as the vehicle's telemetry writes it.
fn position(north: f64, east: f64, up: f64, v: [f64; 3]) -> MavMessage {
    let g = LocalFrame { origin: HOME }.to_geo(&Vector3::new(north, east, -up));
    let cm = |x: f64| (x * 100.0).round() as i16;
    MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms: 0,
        lat: e7(g.lat_deg),
        lon: e7(g.lon_deg),
        alt: (g.alt_m * 1000.0).round() as i32,
        relative_alt: (up * 1000.0).round() as i32,
        vx: cm(v[0]),
        vy: cm(v[1]),
        vz: cm(v[2]),
        hdg: 0,
    })
}

fn home_position() -> MavMessage {
    MavMessage::HOME_POSITION(HOME_POSITION_DATA {
        latitude: e7(HOME.lat_deg),
        longitude: e7(HOME.lon_deg),
        altitude: (HOME.alt_m * 1000.0) as i32,
        q: [1.0, 0.0, 0.0, 0.0],
        ..Default::default()
    })
}

fn attitude(roll_deg: f32, pitch_deg: f32) -> MavMessage {
    MavMessage::ATTITUDE(ATTITUDE_DATA {
        roll: roll_deg.to_radians(),
        pitch: pitch_deg.to_radians(),
        ..Default::default()
    })
}

fn text(s: &str) -> MavMessage {
    chunk(s, 0, 0)
}

fn chunk(s: &str, id: u16, chunk_seq: u8) -> MavMessage {
    MavMessage::STATUSTEXT(STATUSTEXT_DATA {
        severity: MavSeverity::MAV_SEVERITY_NOTICE,
        text: s.into(),
        id,
        chunk_seq,
    })
}

fn landed(on_ground: bool) -> MavMessage {
    MavMessage::EXTENDED_SYS_STATE(EXTENDED_SYS_STATE_DATA {
        vtol_state: MavVtolState::MAV_VTOL_STATE_UNDEFINED,
        landed_state: if on_ground {
            MavLandedState::MAV_LANDED_STATE_ON_GROUND
        } else {
            MavLandedState::MAV_LANDED_STATE_IN_AIR
        },
    })
}

fn param_set(name: &str, value: f32) -> MavMessage {
    MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: value,
        target_system: 1,
        target_component: 1,
        param_id: name.into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    })
}

fn fire_ack(result: MavResult) -> MavMessage {
    MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
        command: MavCmd::MAV_CMD_DO_FIRE_ROCKET,
        result,
        progress: 0,
        result_param2: 0,
        target_system: 255,
        target_component: 190,
    })
}

fn timeline(r: &TlogRecord) -> Vec<(f64, TimelineKind, String)> {
    r.lines
        .iter()
        .filter_map(|l| match l {
            JournalLine::Timeline(e) => Some((e.t_s, e.kind, e.text.clone())),
            _ => None,
        })
        .collect()
}

fn events(r: &TlogRecord) -> Vec<EventEntry> {
    r.lines
        .iter()
        .filter_map(|l| match l {
            JournalLine::Event(e) => Some(e.clone()),
            _ => None,
        })
        .collect()
}

fn shots(r: &TlogRecord) -> Vec<Shot> {
    r.lines
        .iter()
        .filter_map(|l| match l {
            JournalLine::Shot(s) => Some(s.clone()),
            _ => None,
        })
        .collect()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// A short flight: arm, take off, an instructor's wind, a refused fire, a shot at the wall,
/// a GCS failsafe, RTL, landing.
fn flight() -> Log {
    let mut log = Log::default();
    log.gcs(0.0, gcs_heartbeat())
        .vehicle(0.1, heartbeat(FlightMode::Stabilize, false))
        .vehicle(0.2, home_position())
        .vehicle(0.3, landed(true))
        .vehicle(0.5, position(0.0, 0.0, 0.0, [0.0; 3]))
        .vehicle(1.0, heartbeat(FlightMode::Guided, true))
        .vehicle(2.0, landed(false))
        .vehicle(3.0, attitude(3.0, 4.0))
        .vehicle(3.0, position(10.0, 5.0, 20.0, [0.3, 0.4, 0.0]))
        .gcs(4.0, param_set("SIM_WIND_SPD", 6.0))
        .gcs(4.2, param_set("SIM_WIND_SPD", 6.0)) // retransmitted
        .gcs(4.5, param_set("WPNAV_SPEED", 500.0)) // not the simulation
        .vehicle(5.0, text("Launcher armed"))
        .vehicle(6.0, fire_ack(MavResult::MAV_RESULT_DENIED))
        .vehicle(6.0, text("Fire: moving at 1.20 m/s (LNCH_MAX_SPD 0.50)"))
        .vehicle(7.0, text("Rocket 1 fired, 3 left"))
        .vehicle(
            7.0,
            text("Rocket 1: hit the wall 0.84 m from window centre"),
        )
        .vehicle(8.0, text("GCS Failsafe"))
        .vehicle(8.0, heartbeat(FlightMode::Rtl, true))
        .vehicle(9.0, landed(true))
        .vehicle(9.5, text("Launcher safe (landed)"))
        .vehicle(10.0, heartbeat(FlightMode::Rtl, false));
    log
}

#[test]
fn a_flight_becomes_timeline_events_shots_and_samples() {
    let r = read(&flight().bytes);
    assert_eq!(r.frames, 22);
    assert_eq!(r.skipped_bytes, 0);
    assert!(close(r.duration_s, 10.0, 1e-9));

    let JournalLine::Start(start) = &r.lines[0] else {
        panic!("no start line: {:?}", r.lines.first())
    };
    assert_eq!(start.start_unix_us, T0);
    assert_eq!(start.start_utc, "2026-12-15T14:47:35.250Z");
    assert_eq!(start.vehicle.sysid, 1);
    assert_eq!(start.vehicle.autopilot, "ArduCopter");
    assert_eq!(start.vehicle.software, "ArduCopter (quadrotor)");

    let got: Vec<(f64, TimelineKind, String)> = timeline(&r)
        .into_iter()
        .map(|(t, k, x)| ((t * 1e3).round() / 1e3, k, x))
        .collect();
    use TimelineKind::*;
    let want: Vec<(f64, TimelineKind, String)> = [
        (0.1, Mode, "STABILIZE"),
        (1.0, Mode, "GUIDED"),
        (1.0, Armed, "Armed"),
        (2.0, Airborne, "Took off"),
        (5.0, LauncherArmed, "Launcher armed"),
        (
            6.0,
            FireRefused,
            "Fire: moving at 1.20 m/s (LNCH_MAX_SPD 0.50)",
        ),
        (7.0, Fire, "Rocket 1 fired: hit_wall"),
        (8.0, Mode, "RTL"),
        (9.0, Landed, "Landed"),
        (9.5, LauncherSafe, "Launcher safe"),
        (10.0, Disarmed, "Disarmed"),
    ]
    .into_iter()
    .map(|(t, k, x)| (t, k, x.to_string()))
    .collect();
    assert_eq!(got, want);

    let ev = events(&r);
    assert_eq!(ev.len(), 2, "{ev:?}");
    assert_eq!(ev[0].kind, EventKind::InstructorLive);
    assert!(close(ev[0].t_s, 4.0, 1e-9));
    assert_eq!(ev[0].text, "SIM_WIND_SPD = 6");
    assert_eq!(
        ev[0].set,
        BTreeMap::from([("SIM_WIND_SPD".to_string(), 6.0)])
    );
    assert_eq!(ev[1].kind, EventKind::Failsafe);
    assert_eq!(ev[1].text, "GCS failsafe");
    assert!(close(ev[1].t_s, 8.0, 1e-9));
    assert!(ev[1].set.is_empty());

    let s = shots(&r);
    assert_eq!(s.len(), 1);
    let s = &s[0];
    assert_eq!((s.round, s.result), (1, ShotResult::HitWall));
    assert!(close(s.t_s, 7.0, 1e-9));
    assert_eq!(s.miss_m, Some(0.84));
    assert!(close(s.speed_mps, 0.5, 1e-9), "{}", s.speed_mps);
    let tilt = (3f64.to_radians().cos() * 4f64.to_radians().cos())
        .acos()
        .to_degrees();
    assert!(close(s.tilt_deg, tilt, 1e-4), "{} vs {tilt}", s.tilt_deg);
    assert_eq!((s.impact_right_m, s.impact_up_m), (None, None));
    assert_eq!(s.from_launch_point_m, None);

    assert_eq!(r.samples.len(), 2);
    let (a, b) = (r.samples[0], r.samples[1]);
    assert!(close(a.t_s, 0.5, 1e-9) && close(b.t_s, 3.0, 1e-9));
    for (got, want) in [(a.x_m, 0.0), (a.y_m, 0.0), (a.z_m, 0.0)] {
        assert!(close(got, want, 0.01), "{a:?}");
    }
    // 10 m north, 5 m east, 20 m up: the paper's frame is x north, y west, z up.
    for (got, want) in [(b.x_m, 10.0), (b.y_m, -5.0), (b.z_m, 20.0)] {
        assert!(close(got, want, 0.01), "{b:?}");
    }
    assert!(close(b.speed_mps, 0.5, 1e-9));
    assert!(close(b.tilt_deg, tilt, 1e-4));
}

#[test]
fn garbage_a_bad_crc_and_a_truncated_tail_are_skipped_and_counted() {
    let mut records = Vec::new();
    for (i, msg) in [
        heartbeat(FlightMode::Loiter, false),
        position(1.0, 0.0, 0.0, [0.0; 3]),
        position(2.0, 0.0, 0.0, [0.0; 3]),
        position(3.0, 0.0, 0.0, [0.0; 3]),
        position(4.0, 0.0, 0.0, [0.0; 3]),
        position(5.0, 0.0, 0.0, [0.0; 3]),
    ]
    .into_iter()
    .enumerate()
    {
        let mut log = Log::default();
        log.vehicle(i as f64, msg);
        records.push(log.bytes);
    }
    // Garbage with start markers and a plausible timestamp in it.
    let mut garbage = vec![0xFD, 0x09, 0x00, 0x00, 0x01, 0xFE, 0x05, 0x00];
    garbage.extend_from_slice(&T0.to_be_bytes());
    garbage.extend_from_slice(&[0xFD, 0x1C, 0x00, 0x00, 0x07, 0x01, 0x01, 0x21, 0x00]);
    garbage.extend_from_slice(&[0x42; 20]);
    let mut bad_crc = records[3].clone();
    let n = bad_crc.len();
    bad_crc[n - 5] ^= 0x10; // a payload byte
    let tail = &records[5][..15];

    let mut bytes = Vec::new();
    bytes.extend_from_slice(&records[0]);
    bytes.extend_from_slice(&records[1]);
    bytes.extend_from_slice(&garbage);
    bytes.extend_from_slice(&records[2]);
    bytes.extend_from_slice(&bad_crc);
    bytes.extend_from_slice(&records[4]);
    bytes.extend_from_slice(tail);

    let r = read(&bytes);
    assert_eq!(r.frames, 4);
    assert_eq!(
        r.skipped_bytes,
        (garbage.len() + bad_crc.len() + tail.len()) as u64
    );
    let xs: Vec<f64> = r
        .samples
        .iter()
        .map(|s| (s.x_m * 10.0).round() / 10.0)
        .collect();
    // No HOME_POSITION: horizontally from the first fix (1 m north).
    assert_eq!(xs, [0.0, 1.0, 3.0]);
    assert!(close(r.duration_s, 4.0, 1e-9));

    // Garbage before the first record too.
    let mut lead = vec![0x55; 13];
    lead.extend_from_slice(&records[0]);
    let r = read(&lead);
    assert_eq!((r.frames, r.skipped_bytes), (1, 13));
    assert!(read(&[]).lines.is_empty());
}

#[test]
fn timestamps_going_back_are_clamped_and_absurd_ones_ignored() {
    let s = 1_000_000u64;
    let stamps = [
        (T0, 0.0),
        (T0 + s, 1.0),
        (T0 + s / 2, 1.0), // half a second back: clamped
        (T0 + 2 * s, 2.0),
        (T0 + 3 * s, 3.0),
        (T0 - 100 * s, 3.0), // one corrupt stamp far back
        (T0 + 4 * s, 4.0),
        (u64::MAX, 4.0), // absurd
        (T0 + 5 * s, 5.0),
        (T0 + s, 5.0),             // the clock set back 4 s ...
        (T0 + s + s / 2, 5.5),     // ... and it stays back: time goes on from 5 s
        (T0 + 7200 * s, 5.5),      // one corrupt stamp 2 h ahead
        (T0 + s + 3 * s / 2, 6.5), // the next is where it should be
    ];
    let mut log = Log::default();
    let frame = encode(1, 1, 0, &position(0.0, 0.0, 0.0, [0.0; 3]));
    for (stamp, _) in stamps {
        log.raw(stamp, &frame);
    }
    let r = read(&log.bytes);
    assert_eq!(r.frames, stamps.len() as u64);
    let got: Vec<f64> = r.samples.iter().map(|x| x.t_s).collect();
    let want: Vec<f64> = stamps.iter().map(|(_, t)| *t).collect();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert!(close(*g, *w, 1e-9), "{got:?} vs {want:?}");
    }
    assert!(close(r.duration_s, 6.5, 1e-9));
}

#[test]
fn mavlink1_and_signed_mavlink2_frames_are_read() {
    use mavlink::MessageData;
    let mut signing = crate::mavlink::signing::Signing::default();
    signing.set_key([7; 32], 1);
    let mut signed = encode(1, 1, 0, &heartbeat(FlightMode::Loiter, true));
    signing.sign(&mut signed, 0, HEARTBEAT_DATA::EXTRA_CRC);
    assert_eq!(signed[2] & 1, 1);
    let mut v1 = mavlink::MAVLinkV1MessageRaw::new();
    v1.serialize_message(
        mavlink::MavHeader {
            system_id: 1,
            component_id: 1,
            sequence: 1,
        },
        &position(0.0, 0.0, 0.0, [1.0, 0.0, 0.0]),
    );
    assert_eq!(v1.raw_bytes()[0], 0xFE);
    let mut log = Log::default();
    log.raw(T0, &signed).raw(T0 + 500_000, v1.raw_bytes());
    let r = read(&log.bytes);
    assert_eq!((r.frames, r.skipped_bytes), (2, 0));
    let t = timeline(&r);
    assert_eq!(t[0].1, TimelineKind::Mode);
    assert_eq!(t[0].2, "LOITER");
    assert_eq!(t[1].1, TimelineKind::Armed);
    assert_eq!(r.samples.len(), 1);
    assert!(close(r.samples[0].speed_mps, 1.0, 1e-9));
}

#[test]
fn without_home_the_first_fix_is_the_origin_and_local_positions_fill_in() {
    let mut log = Log::default();
    log.vehicle(0.0, heartbeat(FlightMode::Loiter, false))
        .vehicle(1.0, position(2.0, 0.0, 1.5, [0.0; 3]))
        .vehicle(2.0, position(12.0, 5.0, 21.5, [0.0; 3]));
    let r = read(&log.bytes);
    let b = r.samples[1];
    for (got, want) in [(b.x_m, 10.0), (b.y_m, -5.0), (b.z_m, 21.5)] {
        assert!(close(got, want, 0.01), "{b:?}");
    }

    let mut log = Log::default();
    log.vehicle(0.0, heartbeat(FlightMode::Loiter, false))
        .vehicle(
            1.0,
            MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
                x: 3.0,
                y: 4.0,
                z: -10.0,
                vx: 3.0,
                vy: 4.0,
                ..Default::default()
            }),
        );
    let r = read(&log.bytes);
    let s = r.samples[0];
    assert_eq!((s.x_m, s.y_m, s.z_m, s.speed_mps), (3.0, -4.0, 10.0, 5.0));
}

#[test]
fn launcher_status_tells_of_a_launch_no_text_told() {
    let status = |last_launch_usec: u64, armed: u8, through_window: u8, miss: f32| {
        MavMessage::LAUNCHER_STATUS(LAUNCHER_STATUS_DATA {
            last_launch_usec,
            impact_x: 20.0,
            impact_y: 0.0,
            impact_z: -30.0,
            miss_distance: miss,
            rounds_loaded: 2,
            armed,
            through_window,
        })
    };
    let mut at_boot_2s = position(0.0, 0.0, 10.0, [0.2, 0.0, 0.0]);
    if let MavMessage::GLOBAL_POSITION_INT(p) = &mut at_boot_2s {
        p.time_boot_ms = 2000; // booted at log time 0
    }
    let mut log = Log::default();
    log.vehicle(0.0, heartbeat(FlightMode::Loiter, true))
        .vehicle(1.0, status(0, 1, 0, f32::NAN))
        .vehicle(2.0, at_boot_2s)
        .vehicle(3.0, status(2_500_000, 1, 1, 0.3))
        .vehicle(4.0, status(2_500_000, 0, 1, 0.3))
        // A launch the texts tell of: LAUNCHER_STATUS then adds nothing.
        .vehicle(5.0, text("Rocket 2 fired, 1 left"))
        .vehicle(5.0, text("Rocket 2: fell short (ground)"))
        .vehicle(5.0, text("Rocket 2: fell short (ground)")) // from a second link
        .vehicle(6.0, status(5_000_000, 0, 0, f32::NAN));
    let r = read(&log.bytes);
    let t: Vec<(f64, TimelineKind)> = timeline(&r)
        .into_iter()
        .skip(2) // mode, armed
        .map(|(t, k, _)| (t, k))
        .collect();
    let want = [
        (1.0, TimelineKind::LauncherArmed),
        (2.5, TimelineKind::Fire),
        (4.0, TimelineKind::LauncherSafe),
        (5.0, TimelineKind::Fire),
    ];
    assert_eq!(t.len(), want.len(), "{t:?}");
    for ((t, k), (wt, wk)) in t.iter().zip(want) {
        assert!(close(*t, wt, 1e-9) && *k == wk, "{t} {k} vs {wt} {wk}");
    }
    let s = shots(&r);
    assert_eq!(s.len(), 2);
    assert_eq!((s[0].round, s[0].result), (1, ShotResult::ThroughWindow));
    assert_eq!(s[0].miss_m, Some(0.3f32 as f64));
    assert!(close(s[0].speed_mps, 0.2, 1e-9));
    assert_eq!((s[1].round, s[1].result), (2, ShotResult::Short));
    assert_eq!(s[1].miss_m, None);
}

#[test]
fn injected_failures_chunked_texts_and_refusals_with_no_reason() {
    let inject = |confirmation: u8| {
        MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            param1: 4.0, // GPS
            param2: 1.0, // OFF
            command: MavCmd::MAV_CMD_INJECT_FAILURE,
            target_system: 1,
            target_component: 1,
            confirmation,
            ..Default::default()
        })
    };
    let long = "Fire: target 123.4 m, beyond LNCH_RNG_MAX 100.0 (and some more words)";
    let mut log = Log::default();
    log.vehicle(0.0, heartbeat(FlightMode::Loiter, true))
        .gcs(1.0, inject(0))
        .gcs(1.5, inject(1)) // retransmitted
        .vehicle(2.0, fire_ack(MavResult::MAV_RESULT_DENIED)) // no reason follows
        .vehicle(3.5, chunk(&long[..50], 9, 0))
        .vehicle(3.5, chunk(&long[50..], 9, 1))
        .vehicle(4.0, text("Battery 1 is low 10.50V used 1200 mAh"))
        .vehicle(4.0, text("Battery Failsafe"))
        .vehicle(5.0, text("EKF variance"));
    let r = read(&log.bytes);
    let ev = events(&r);
    let got: Vec<(EventKind, &str)> = ev.iter().map(|e| (e.kind, e.text.as_str())).collect();
    assert_eq!(
        got,
        [
            (EventKind::InstructorLive, "failures injected: gps off"),
            (EventKind::Failsafe, "Battery failsafe"),
            (EventKind::Failsafe, "EKF failsafe"),
        ]
    );
    let refusals: Vec<(f64, String)> = timeline(&r)
        .into_iter()
        .filter(|(_, k, _)| *k == TimelineKind::FireRefused)
        .map(|(t, _, x)| (t, x))
        .collect();
    assert_eq!(
        refusals,
        [
            (2.0, "Fire refused: DENIED".to_string()),
            (3.5, long.to_string())
        ]
    );
}

/// Checks what must hold for any input.
fn sane(bytes: &[u8], r: &TlogRecord) {
    assert!(r.skipped_bytes <= bytes.len() as u64);
    assert!(r.frames * (STAMP_LEN + MIN_FRAME) as u64 <= bytes.len() as u64);
    assert!(r.lines.len() as u64 <= 4 * r.frames + 1);
    assert!(r.samples.len() as u64 <= r.frames);
    assert!(r.duration_s.is_finite() && r.duration_s >= 0.0);
    let mut last = 0.0;
    for l in r.lines.iter().skip(1) {
        let t = line_time(l);
        assert!(t.is_finite() && t >= last && t <= r.duration_s, "{l:?}");
        last = t;
    }
    let mut last = 0.0;
    for s in &r.samples {
        for x in [s.t_s, s.x_m, s.y_m, s.z_m, s.speed_mps, s.tilt_deg] {
            assert!(x.is_finite(), "{s:?}");
        }
        assert!(s.t_s >= last);
        last = s.t_s;
    }
}

#[test]
fn random_and_mangled_bytes_never_panic() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x7106);
    let mut buf = vec![0u8; 600];
    for _ in 0..100_000 {
        let n = rng.random_range(0..buf.len());
        rng.fill(&mut buf[..n]);
        // Now and then a start marker behind a plausible timestamp, to get past the first gate.
        if n > 20 && rng.random_bool(0.3) {
            let at = rng.random_range(0..n - 9);
            buf[at..at + 8].copy_from_slice(&T0.to_be_bytes());
            buf[at + 8] = if rng.random_bool(0.5) { 0xFD } else { 0xFE };
        }
        sane(&buf[..n], &read(&buf[..n]));
    }
    // A real log, mangled: bytes changed, cut short, pieces repeated.
    let good = flight().bytes;
    let (mut frames, mut lines) = (0, 0);
    for _ in 0..5_000 {
        let mut b = good.clone();
        for _ in 0..rng.random_range(1..8) {
            let i = rng.random_range(0..b.len());
            b[i] = rng.random();
        }
        if rng.random_bool(0.3) {
            let (i, j) = (rng.random_range(0..b.len()), rng.random_range(0..b.len()));
            let piece = b[i.min(j)..i.max(j)].to_vec();
            let at = rng.random_range(0..b.len());
            b.splice(at..at, piece);
        }
        b.truncate(rng.random_range(0..=b.len()));
        let r = read(&b);
        sane(&b, &r);
        frames += r.frames;
        lines += r.lines.len();
    }
    // The mangled logs were still mostly read.
    assert!(
        frames > 5_000 * 5 && lines > 5_000 * 3,
        "{frames} frames, {lines} lines"
    );
}
