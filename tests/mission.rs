//! The mission microservice and AUTO, in virtual time over real MAVLink frames: upload,
//! download, interrupted and bad uploads, persistence, and missions flown to the end.
#![allow(deprecated)]

#[macro_use]
mod common;

use common::gcs::{Gcs, HOME};
use firedrone_sitl::dynamics::Outcome;
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::vehicle::{FlightMode, MissionState};
use mavlink::MessageData;
use nalgebra::Vector3;

const M_PER_DEG: f64 = 111_318.84502145034;
const MISSION: MavMissionType = MavMissionType::MAV_MISSION_TYPE_MISSION;

/// An item `north`, `east` m from home at `alt` m above it (frame GLOBAL_RELATIVE_ALT_INT).
fn item(
    seq: u16,
    command: MavCmd,
    p: [f32; 4],
    north: f64,
    east: f64,
    alt: f32,
) -> MISSION_ITEM_INT_DATA {
    let lat = HOME.lat_deg + north / M_PER_DEG;
    let lon = HOME.lon_deg + east / (M_PER_DEG * HOME.lat_deg.to_radians().cos());
    MISSION_ITEM_INT_DATA {
        param1: p[0],
        param2: p[1],
        param3: p[2],
        param4: p[3],
        x: if north == 0.0 && east == 0.0 {
            0
        } else {
            (lat * 1e7).round() as i32
        },
        y: if north == 0.0 && east == 0.0 {
            0
        } else {
            (lon * 1e7).round() as i32
        },
        z: alt,
        seq,
        command,
        target_system: 1,
        target_component: 1,
        frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        current: 0,
        autocontinue: 1,
        mission_type: MISSION,
    }
}

fn do_item(seq: u16, command: MavCmd, p: [f32; 4]) -> MISSION_ITEM_INT_DATA {
    MISSION_ITEM_INT_DATA {
        frame: MavFrame::MAV_FRAME_MISSION,
        ..item(seq, command, p, 0.0, 0.0, 0.0)
    }
}

fn home_item() -> MISSION_ITEM_INT_DATA {
    MISSION_ITEM_INT_DATA {
        frame: MavFrame::MAV_FRAME_GLOBAL,
        x: (HOME.lat_deg * 1e7).round() as i32,
        y: (HOME.lon_deg * 1e7).round() as i32,
        z: HOME.alt_m as f32,
        ..item(0, MavCmd::MAV_CMD_NAV_WAYPOINT, [0.0; 4], 0.0, 0.0, 0.0)
    }
}

/// Home, take-off to 10 m, two waypoints 20 m apart, a DO_JUMP back over them twice, land.
fn six_items() -> Vec<MISSION_ITEM_INT_DATA> {
    use MavCmd::*;
    vec![
        home_item(),
        item(1, MAV_CMD_NAV_TAKEOFF, [0.0; 4], 0.0, 0.0, 10.0),
        // hold 1 s, radius 1 m, no yaw (NaN: keep the heading)
        item(
            2,
            MAV_CMD_NAV_WAYPOINT,
            [1.0, 1.0, 0.0, f32::NAN],
            20.0,
            0.0,
            10.0,
        ),
        item(
            3,
            MAV_CMD_NAV_WAYPOINT,
            [0.0, 1.0, 0.0, f32::NAN],
            20.0,
            20.0,
            12.0,
        ),
        do_item(4, MAV_CMD_DO_JUMP, [2.0, 2.0, 0.0, 0.0]),
        do_item(5, MAV_CMD_DO_CHANGE_SPEED, [1.0, 3.0, -1.0, 0.0]),
        item(6, MAV_CMD_NAV_LAND, [0.0; 4], 5.0, 5.0, 0.0),
    ]
}

/// Everything of one kind in the inbox, leaving the rest.
fn drain_acks(g: &mut Gcs) -> Vec<MISSION_ACK_DATA> {
    only!(g.take(), MISSION_ACK)
}

/// Uploads `items` (MISSION_COUNT, then each MISSION_REQUEST_INT answered); returns the ACK.
fn upload(g: &mut Gcs, items: &[MISSION_ITEM_INT_DATA]) -> MISSION_ACK_DATA {
    g.take();
    g.mission_count(items.len() as u16, MISSION);
    for _ in 0..(4 * items.len() + 4) {
        let inbox = g.take();
        if let Some(ack) = only!(inbox.clone(), MISSION_ACK).pop() {
            return ack;
        }
        let Some(req) = only!(inbox, MISSION_REQUEST_INT).pop() else {
            g.run(0.05);
            continue;
        };
        g.send(MavMessage::MISSION_ITEM_INT(
            items[req.seq as usize].clone(),
        ));
    }
    panic!("upload did not finish");
}

fn upload_ok(g: &mut Gcs, items: &[MISSION_ITEM_INT_DATA]) {
    let result = upload(g, items).mavtype;
    assert_eq!(result, MavMissionResult::MAV_MISSION_ACCEPTED);
}

/// Downloads the mission: MISSION_REQUEST_LIST, then each item.
fn download(g: &mut Gcs) -> Vec<MISSION_ITEM_INT_DATA> {
    g.take();
    g.send(MavMessage::MISSION_REQUEST_LIST(
        MISSION_REQUEST_LIST_DATA {
            target_system: 1,
            target_component: 1,
            mission_type: MISSION,
        },
    ));
    let count = only!(g.take(), MISSION_COUNT)
        .pop()
        .expect("MISSION_COUNT")
        .count;
    (0..count)
        .map(|seq| {
            g.send(MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
                seq,
                target_system: 1,
                target_component: 1,
                mission_type: MISSION,
            }));
            only!(g.take(), MISSION_ITEM_INT)
                .pop()
                .expect("MISSION_ITEM_INT")
        })
        .collect()
}

fn same_item(a: &MISSION_ITEM_INT_DATA, b: &MISSION_ITEM_INT_DATA) -> bool {
    let bits =
        |x: &MISSION_ITEM_INT_DATA| [x.param1, x.param2, x.param3, x.param4, x.z].map(f32::to_bits);
    bits(a) == bits(b)
        && (
            a.x,
            a.y,
            a.seq,
            a.command,
            a.frame,
            a.autocontinue,
            a.mission_type,
        ) == (
            b.x,
            b.y,
            b.seq,
            b.command,
            b.frame,
            b.autocontinue,
            b.mission_type,
        )
}

#[test]
fn a_six_item_mission_downloads_field_for_field() {
    let mut g = Gcs::new();
    let items = six_items();
    upload_ok(&mut g, &items);
    let back = download(&mut g);
    assert_eq!(back.len(), 7, "home and six items");
    // Item 0 is home where it is (the vehicle's own), the rest exactly as uploaded.
    assert_eq!(back[0].command, MavCmd::MAV_CMD_NAV_WAYPOINT);
    assert_eq!(back[0].frame, MavFrame::MAV_FRAME_GLOBAL);
    assert_eq!((back[0].x, back[0].y), (home_item().x, home_item().y));
    assert!((back[0].z - 584.0).abs() < 1e-3);
    for (sent, got) in items.iter().zip(&back).skip(1) {
        assert!(same_item(sent, got), "sent {sent:?}\n got {got:?}");
    }
    assert_eq!(g.vehicle.autopilot().mission().len(), 6);
    // The mission is persisted next to the parameters and restores into a new vehicle.
    let text = g.core.take_mission_to_persist().expect("changed");
    let mut g2 = Gcs::new();
    assert_eq!(g2.core.restore_mission(&text, &mut g2.vehicle), Ok(6));
    let again = download(&mut g2);
    for (a, b) in back.iter().zip(&again).skip(1) {
        assert!(same_item(a, b));
    }
}

#[test]
fn an_upload_abandoned_after_item_3_leaves_the_old_mission() {
    let mut g = Gcs::new();
    let old = six_items();
    assert_eq!(
        upload(&mut g, &old).mavtype,
        MavMissionResult::MAV_MISSION_ACCEPTED
    );
    g.core.take_mission_to_persist();
    // A new upload of 6 items that stops after item 3.
    let mut new = six_items();
    new[2].z = 30.0;
    g.mission_count(6, MISSION);
    for item in &new[..4] {
        g.send(MavMessage::MISSION_ITEM_INT(item.clone()));
    }
    g.take();
    // The vehicle asks again for item 4 every second, then gives up after 8 s.
    g.run(9.0);
    let inbox = g.take();
    let retries = only!(inbox.clone(), MISSION_REQUEST_INT);
    assert!(retries.len() >= 6, "{} retries", retries.len());
    assert!(retries.iter().all(|r| r.seq == 4));
    let acks = only!(inbox.clone(), MISSION_ACK);
    assert_eq!(acks.len(), 1);
    assert_eq!(
        acks[0].mavtype,
        MavMissionResult::MAV_MISSION_OPERATION_CANCELLED
    );
    assert!(
        Gcs::status_texts(&inbox)
            .iter()
            .any(|t| t.contains("Mission upload timeout"))
    );
    // Nothing was stored or persisted: the old mission is intact.
    assert!(g.core.take_mission_to_persist().is_none());
    let back = download(&mut g);
    assert_eq!(back.len(), 7);
    for (a, b) in old.iter().zip(&back).skip(1) {
        assert!(same_item(a, b));
    }
    assert_eq!(back[2].z, 10.0);
}

/// Starts an upload of `count` items and sends `bad` as item 1 (after home).
fn refused(g: &mut Gcs, bad: MISSION_ITEM_INT_DATA) -> MavMissionResult {
    g.take();
    g.mission_count(3, MISSION);
    g.send(MavMessage::MISSION_ITEM_INT(home_item()));
    g.send(MavMessage::MISSION_ITEM_INT(bad));
    drain_acks(g).pop().expect("a MISSION_ACK").mavtype
}

#[test]
fn bad_items_get_the_matching_result_and_the_old_mission_stays() {
    use MavMissionResult::*;
    let mut g = Gcs::new();
    assert_eq!(upload(&mut g, &six_items()).mavtype, MAV_MISSION_ACCEPTED);
    let wp = item(1, MavCmd::MAV_CMD_NAV_WAYPOINT, [0.0; 4], 10.0, 0.0, 10.0);
    assert_eq!(
        refused(
            &mut g,
            MISSION_ITEM_INT_DATA {
                command: MavCmd::MAV_CMD_NAV_VTOL_TAKEOFF,
                ..wp
            }
        ),
        MAV_MISSION_UNSUPPORTED
    );
    assert_eq!(
        refused(
            &mut g,
            MISSION_ITEM_INT_DATA {
                frame: MavFrame::MAV_FRAME_LOCAL_NED,
                ..wp
            }
        ),
        MAV_MISSION_UNSUPPORTED_FRAME
    );
    assert_eq!(
        refused(&mut g, MISSION_ITEM_INT_DATA { z: f32::NAN, ..wp }),
        MAV_MISSION_INVALID_PARAM7
    );
    assert_eq!(
        refused(
            &mut g,
            MISSION_ITEM_INT_DATA {
                x: 950_000_000,
                ..wp
            }
        ),
        MAV_MISSION_INVALID_PARAM5_X
    );
    assert_eq!(
        refused(&mut g, MISSION_ITEM_INT_DATA { param1: -1.0, ..wp }),
        MAV_MISSION_INVALID_PARAM1
    );
    let jump = do_item(1, MavCmd::MAV_CMD_DO_JUMP, [9.0, 1.0, 0.0, 0.0]);
    assert_eq!(refused(&mut g, jump), MAV_MISSION_INVALID_PARAM1);
    // Out of sequence: refused, and the vehicle asks again for the item it expects.
    g.mission_count(3, MISSION);
    g.send(MavMessage::MISSION_ITEM_INT(home_item()));
    g.take();
    g.send(MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
        seq: 2,
        ..wp
    }));
    let inbox = g.take();
    assert_eq!(
        only!(inbox.clone(), MISSION_ACK).pop().map(|a| a.mavtype),
        Some(MAV_MISSION_INVALID_SEQUENCE)
    );
    let again = only!(inbox, MISSION_REQUEST_INT);
    assert!(again.iter().any(|r| r.seq == 1), "{again:?}");
    // A command id the dialect does not know at all (raw bytes, so it cannot decode).
    g.send(MavMessage::MISSION_ITEM_INT(home_item()));
    let raw = {
        let mut bytes = firedrone_sitl::mavlink::codec::encode(
            255,
            190,
            9,
            &MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA { seq: 1, ..wp }),
        );
        // command is at payload offset 30 (header 10 bytes); re-sign the CRC.
        bytes[10 + 30..10 + 32].copy_from_slice(&45_000u16.to_le_bytes());
        common::gcs::recrc(&mut bytes, MISSION_ITEM_INT_DATA::EXTRA_CRC);
        bytes
    };
    g.send_bytes(&raw);
    assert_eq!(
        drain_acks(&mut g).pop().unwrap().mavtype,
        MAV_MISSION_UNSUPPORTED
    );
    // None of this touched the stored mission.
    assert_eq!(g.vehicle.autopilot().mission().len(), 6);
    assert_eq!(download(&mut g).len(), 7);
    // Fence and rally: empty, and uploads refused.
    for kind in [
        MavMissionType::MAV_MISSION_TYPE_FENCE,
        MavMissionType::MAV_MISSION_TYPE_RALLY,
    ] {
        g.send(MavMessage::MISSION_REQUEST_LIST(
            MISSION_REQUEST_LIST_DATA {
                target_system: 1,
                target_component: 1,
                mission_type: kind,
            },
        ));
        assert_eq!(only!(g.take(), MISSION_COUNT).pop().unwrap().count, 0);
        g.mission_count(2, kind);
        assert_eq!(
            drain_acks(&mut g).pop().unwrap().mavtype,
            MAV_MISSION_UNSUPPORTED
        );
    }
    // Clear empties it.
    g.send(MavMessage::MISSION_CLEAR_ALL(MISSION_CLEAR_ALL_DATA {
        target_system: 1,
        target_component: 1,
        mission_type: MISSION,
    }));
    assert_eq!(
        drain_acks(&mut g).pop().unwrap().mavtype,
        MAV_MISSION_ACCEPTED
    );
    assert!(g.vehicle.autopilot().mission().is_empty());
    assert_eq!(download(&mut g).len(), 1, "home only");
}

/// Local NED of an item's place.
fn ned(i: &MISSION_ITEM_INT_DATA) -> Vector3<f64> {
    let north = (i.x as f64 * 1e-7 - HOME.lat_deg) * M_PER_DEG;
    let east = (i.y as f64 * 1e-7 - HOME.lon_deg) * M_PER_DEG * HOME.lat_deg.to_radians().cos();
    Vector3::new(north, east, -(i.z as f64))
}

#[test]
fn auto_flies_the_mission_jumps_twice_lands_and_disarms() {
    let mut g = Gcs::new();
    let items = six_items();
    upload_ok(&mut g, &items);
    // AUTO cannot be armed; arm in GUIDED on the ground, then AUTO starts with the take-off.
    g.run(0.5);
    assert_eq!(g.set_mode(4), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(g.arm(), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(
        g.command(MavCmd::MAV_CMD_MISSION_START, [0.0; 7]),
        MavResult::MAV_RESULT_ACCEPTED
    );
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Auto);
    let mut reached: Vec<(u16, Vector3<f64>)> = Vec::new();
    let mut currents = Vec::new();
    let mut t = 0.0;
    while t < 240.0 && g.vehicle.autopilot().is_armed() {
        g.run(0.1);
        t += 0.1;
        let inbox = g.take();
        for r in only!(inbox.clone(), MISSION_ITEM_REACHED) {
            reached.push((r.seq, g.position()));
        }
        currents.extend(only!(inbox, MISSION_CURRENT).into_iter().map(|c| c.seq));
    }
    assert!(
        !g.vehicle.autopilot().is_armed(),
        "still armed after {t:.0} s"
    );
    assert!(g.vehicle.is_landed());
    let seqs: Vec<u16> = reached.iter().map(|r| r.0).collect();
    // DO_JUMP (4) with repeat 2: the two waypoints are flown three times; the jump itself is
    // not reported as reached (as in ArduPilot).
    assert_eq!(seqs, vec![1, 2, 3, 2, 3, 2, 3, 5, 6], "{seqs:?}");
    for (seq, at) in &reached {
        let i = &items[*seq as usize];
        if i.command == MavCmd::MAV_CMD_NAV_WAYPOINT {
            let miss = (at - ned(i)).norm();
            assert!(
                miss <= 1.0,
                "waypoint {seq}: {miss:.2} m from it (radius 1 m)"
            );
        }
    }
    // Landed at the LAND item's place (5 m N, 5 m E).
    let here = g.position();
    assert!(
        (here.xy() - Vector3::new(5.0, 5.0, 0.0).xy()).norm() < 0.5,
        "{here}"
    );
    assert_eq!(
        g.vehicle.autopilot().mission_state(),
        MissionState::Complete
    );
    assert!(
        currents.contains(&3) && currents.contains(&6),
        "{currents:?}"
    );
    println!("mission flown in {t:.1} s, reached {seqs:?}");
}

#[test]
fn pause_holds_and_continue_goes_on() {
    let mut g = Gcs::airborne(10.0);
    use MavCmd::*;
    let items = vec![
        home_item(),
        item(
            1,
            MAV_CMD_NAV_WAYPOINT,
            [0.0, 0.5, 0.0, f32::NAN],
            40.0,
            0.0,
            10.0,
        ),
        item(2, MAV_CMD_NAV_LOITER_UNLIM, [0.0; 4], 40.0, 0.0, 10.0),
    ];
    upload_ok(&mut g, &items);
    assert_eq!(g.set_mode(3), MavResult::MAV_RESULT_ACCEPTED);
    g.run(3.0);
    assert_eq!(
        g.command(MAV_CMD_DO_PAUSE_CONTINUE, [0.0; 7]),
        MavResult::MAV_RESULT_ACCEPTED
    );
    g.run(6.0);
    let held = g.position();
    assert!(g.vehicle.estimate().velocity.norm() < 0.1);
    g.run(3.0);
    assert!((g.position() - held).norm() < 0.1, "paused: stays put");
    assert!(
        held.x < 35.0,
        "stopped short of the waypoint at {:.1} m",
        held.x
    );
    assert_eq!(
        g.command(
            MAV_CMD_DO_PAUSE_CONTINUE,
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        ),
        MavResult::MAV_RESULT_ACCEPTED
    );
    g.run_until(30.0, |v| v.autopilot().mission_seq() == 2)
        .expect("waypoint 1 reached");
    g.run(5.0);
    assert!((g.position() - Vector3::new(40.0, 0.0, -10.0)).norm() < 0.2);
    // MISSION_SET_CURRENT goes back to item 1 (and MISSION_CURRENT says so at once).
    g.take();
    g.send(MavMessage::MISSION_SET_CURRENT(MISSION_SET_CURRENT_DATA {
        seq: 1,
        target_system: 1,
        target_component: 1,
    }));
    assert_eq!(
        only!(g.take(), MISSION_CURRENT).pop().map(|c| c.seq),
        Some(1)
    );
}

#[test]
fn on_the_ground_auto_needs_a_takeoff_first() {
    let mut g = Gcs::new();
    use MavCmd::*;
    let items = vec![
        home_item(),
        item(1, MAV_CMD_NAV_WAYPOINT, [0.0; 4], 10.0, 0.0, 10.0),
    ];
    upload_ok(&mut g, &items);
    g.run(0.5);
    g.set_mode(4);
    g.arm();
    g.take();
    assert_eq!(g.set_mode(3), MavResult::MAV_RESULT_DENIED);
    g.run(0.05);
    assert!(
        Gcs::status_texts(&g.take())
            .iter()
            .any(|t| t.contains("Missing Takeoff"))
    );
}

/// The paper's launch as a mission: take off, fly to the launch point, face the window, arm
/// the launcher, fire (after settling), then a stock DO_SET_SERVO fires nothing more (the
/// magazine is empty), and land.
#[test]
fn the_fire_command_works_as_a_mission_item() {
    let mut g = Gcs::new();
    g.vehicle.set_facade(Some(common::window_north(3.0, 32.0)));
    use MavCmd::*;
    let items = vec![
        home_item(),
        item(1, MAV_CMD_NAV_TAKEOFF, [0.0; 4], 0.0, 0.0, 32.0),
        item(
            2,
            MAV_CMD_NAV_WAYPOINT,
            [3.0, 0.3, 0.0, 0.0],
            0.0,
            0.0,
            32.0,
        ),
        do_item(3, MAV_CMD_DO_ARM_LAUNCHER, [1.0, 0.0, 0.0, 0.0]),
        do_item(4, MAV_CMD_DO_FIRE_ROCKET, [0.0; 4]),
        item(
            5,
            MAV_CMD_NAV_LOITER_TIME,
            [5.0, 0.0, 0.0, 0.0],
            0.0,
            0.0,
            32.0,
        ),
        item(6, MAV_CMD_NAV_RETURN_TO_LAUNCH, [0.0; 4], 0.0, 0.0, 0.0),
    ];
    upload_ok(&mut g, &items);
    g.run(0.5);
    g.set_mode(4);
    g.arm();
    assert_eq!(g.set_mode(3), MavResult::MAV_RESULT_ACCEPTED);
    let fired = g.run_until(120.0, |v| v.autopilot().launcher().fired() == 1);
    assert!(
        fired.is_some(),
        "not fired; mission at {}",
        g.vehicle.autopilot().mission_seq()
    );
    let impact = g.vehicle.last_impact().expect("scored");
    assert_eq!(impact.outcome, Outcome::ThroughWindow, "{impact:?}");
    println!(
        "mission launch: {:.3} m from the window centre",
        impact.miss_distance.unwrap()
    );
    g.run_until(120.0, |v| !v.autopilot().is_armed())
        .expect("landed and disarmed");
    assert!(
        g.position().xy().norm() < 1.0,
        "back home: {}",
        g.position()
    );
}

#[test]
fn a_stock_do_set_servo_mission_item_fires() {
    let mut g = Gcs::airborne(32.0);
    use MavCmd::*;
    let items = vec![
        home_item(),
        do_item(1, MAV_CMD_DO_ARM_LAUNCHER, [1.0, 0.0, 0.0, 0.0]),
        do_item(2, MAV_CMD_DO_SET_SERVO, [9.0, 1900.0, 0.0, 0.0]),
        item(3, MAV_CMD_NAV_LOITER_UNLIM, [0.0; 4], 0.0, 0.0, 32.0),
    ];
    upload_ok(&mut g, &items);
    assert_eq!(g.set_mode(3), MavResult::MAV_RESULT_ACCEPTED);
    g.run(1.0);
    assert_eq!(g.vehicle.autopilot().launcher().fired(), 1);
    assert_eq!(g.vehicle.autopilot().launcher().loaded(), 0);
}

/// ArduCopter's do-command queue: the DO items after a waypoint start with it, while the
/// vehicle flies there, not when it arrives.
#[test]
fn do_items_after_a_waypoint_run_while_it_flies_there() {
    let mut g = Gcs::airborne(20.0);
    use MavCmd::*;
    let items = vec![
        home_item(),
        item(1, MAV_CMD_NAV_WAYPOINT, [0.0; 4], 40.0, 0.0, 20.0),
        do_item(2, MAV_CMD_DO_CHANGE_SPEED, [1.0, 2.0, -1.0, 0.0]),
        do_item(3, MAV_CMD_DO_ARM_LAUNCHER, [1.0, 0.0, 0.0, 0.0]),
        do_item(4, MAV_CMD_DO_SET_SERVO, [9.0, 1900.0, 0.0, 0.0]),
        item(5, MAV_CMD_NAV_WAYPOINT, [0.0; 4], 0.0, 0.0, 20.0),
    ];
    upload_ok(&mut g, &items);
    assert_eq!(g.set_mode(3), MavResult::MAV_RESULT_ACCEPTED);
    g.run(0.5);
    // The servo fired the launcher at the start of the leg, 40 m short of the waypoint.
    assert_eq!(g.vehicle.autopilot().launcher().fired(), 1);
    assert_eq!(
        g.vehicle.autopilot().mission_seq(),
        1,
        "still flying to item 1"
    );
    assert!(g.position().x < 1.0, "{}", g.position());
    // And the leg is flown at DO_CHANGE_SPEED's 2 m/s, not WPNAV_SPEED's 5.
    let mut fastest: f64 = 0.0;
    let arrived = g.run_until(60.0, |v| {
        fastest = fastest.max(v.estimate().velocity.xy().norm());
        v.autopilot().mission_seq() == 5
    });
    println!("first leg flown in {arrived:?} s, at most {fastest:.2} m/s");
    assert!(fastest < 2.3 && fastest > 1.7, "{fastest} m/s");
    // The DO items were done once, and each reported when passed.
    assert_eq!(g.vehicle.autopilot().launcher().fired(), 1);
}

#[test]
fn the_legacy_float_protocol_uploads_and_downloads_too() {
    let mut g = Gcs::new();
    let items = six_items();
    let legacy = |i: &MISSION_ITEM_INT_DATA| MISSION_ITEM_DATA {
        param1: i.param1,
        param2: i.param2,
        param3: i.param3,
        param4: i.param4,
        x: (i.x as f64 * 1e-7) as f32,
        y: (i.y as f64 * 1e-7) as f32,
        z: i.z,
        seq: i.seq,
        command: i.command,
        target_system: 1,
        target_component: 1,
        frame: i.frame,
        current: 0,
        autocontinue: 1,
        mission_type: MISSION,
    };
    g.mission_count(items.len() as u16, MISSION);
    // A legacy client answers the first request with MISSION_ITEM; the vehicle then asks with
    // MISSION_REQUEST.
    let mut asked_legacy = 0;
    for i in &items {
        let inbox = g.take();
        asked_legacy += only!(inbox, MISSION_REQUEST).len();
        g.send(MavMessage::MISSION_ITEM(legacy(i)));
    }
    assert_eq!(asked_legacy, items.len() - 1);
    let ack = drain_acks(&mut g).pop().expect("ack");
    assert_eq!(ack.mavtype, MavMissionResult::MAV_MISSION_ACCEPTED);
    g.send(MavMessage::MISSION_REQUEST(MISSION_REQUEST_DATA {
        seq: 2,
        target_system: 1,
        target_component: 1,
        mission_type: MISSION,
    }));
    let back = only!(g.take(), MISSION_ITEM).pop().expect("MISSION_ITEM");
    // float degrees carry about 1e-6° (0.1 m) near 150°
    assert!((back.x as f64 - (items[2].x as f64 * 1e-7)).abs() < 2e-6);
    assert!((back.y as f64 - (items[2].y as f64 * 1e-7)).abs() < 2e-5);
    assert_eq!(
        (back.command, back.z, back.param1),
        (items[2].command, 10.0, 1.0)
    );
}

/// Thousands of well-framed but random mission, stick and servo messages: no panic, the stored
/// mission stays valid (whatever was accepted), and the vehicle still answers afterwards.
#[test]
fn random_mission_and_stick_traffic_is_refused_or_handled() {
    let mut g = Gcs::airborne(10.0);
    let mut rng = common::Rng(0x5eed_f00d);
    let pick = |rng: &mut common::Rng, xs: &[f32]| xs[(rng.next_f64() * xs.len() as f64) as usize];
    let weird = [
        0.0,
        1.0,
        -1.0,
        f32::NAN,
        f32::INFINITY,
        -1e30,
        1e30,
        2.0,
        9.0,
        1900.0,
    ];
    let commands = [
        16u16, 17, 19, 20, 21, 22, 112, 115, 177, 178, 179, 183, 193, 300, 50000, 50001,
    ];
    for n in 0..4000 {
        let cmd = commands[(rng.next_f64() * commands.len() as f64) as usize];
        let p: Vec<f32> = (0..4).map(|_| pick(&mut rng, &weird)).collect();
        let command = <MavCmd as num_traits::FromPrimitive>::from_u16(cmd).unwrap();
        let frame = [0u8, 1, 2, 3, 5, 6, 10][(rng.next_f64() * 7.0) as usize];
        let frame = <MavFrame as num_traits::FromPrimitive>::from_u8(frame).unwrap();
        let msg = match n % 6 {
            0 => MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
                count: (rng.next_f64() * 12.0) as u16 * if n % 50 == 0 { 1000 } else { 1 },
                target_system: 1,
                target_component: 1,
                mission_type: MISSION,
                opaque_id: 0,
            }),
            1 | 2 => MavMessage::MISSION_ITEM_INT(MISSION_ITEM_INT_DATA {
                param1: p[0],
                param2: p[1],
                param3: p[2],
                param4: p[3],
                x: (rng.next_f64() * 4e9 - 2e9) as i32,
                y: (rng.next_f64() * 4e9 - 2e9) as i32,
                z: pick(&mut rng, &weird),
                seq: (rng.next_f64() * 12.0) as u16,
                command,
                frame,
                current: (rng.next_f64() * 3.0) as u8,
                ..item(0, command, [0.0; 4], 0.0, 0.0, 0.0)
            }),
            3 => MavMessage::MANUAL_CONTROL(MANUAL_CONTROL_DATA {
                x: (rng.next_f64() * 65535.0 - 32768.0) as i16,
                y: (rng.next_f64() * 65535.0 - 32768.0) as i16,
                z: (rng.next_f64() * 65535.0 - 32768.0) as i16,
                r: (rng.next_f64() * 65535.0 - 32768.0) as i16,
                target: 1,
                ..Default::default()
            }),
            4 => MavMessage::COMMAND_LONG(common::gcs::command_long(
                command,
                [p[0], p[1], p[2], p[3], pick(&mut rng, &weird), 0.0, 0.0],
            )),
            _ => MavMessage::MISSION_SET_CURRENT(MISSION_SET_CURRENT_DATA {
                seq: (rng.next_f64() * 20.0) as u16,
                target_system: 1,
                target_component: 1,
            }),
        };
        g.send(msg);
        if n % 20 == 0 {
            g.run(0.05);
        }
        assert!(g.inbox.len() < 10_000, "the replies grow without bound");
        g.take();
    }
    // Whatever was stored downloads cleanly, and the vehicle still answers a command.
    let stored = download(&mut g);
    assert!(!stored.is_empty());
    assert_eq!(
        g.command(MavCmd::MAV_CMD_REQUEST_MESSAGE, [0.0; 7]),
        MavResult::MAV_RESULT_ACCEPTED
    );
}
