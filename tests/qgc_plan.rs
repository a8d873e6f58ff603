//! tools/qgc/paper-launch.plan, a QGroundControl Plan file made only of stock items, flies the
//! paper's launch: the DO_SET_SERVO on the launcher's output fires once the operator has armed
//! the launcher (with the Actions file's "Arm launcher").
#![allow(deprecated)]

#[macro_use]
mod common;

use common::gcs::{Gcs, HOME};
use firedrone_sitl::dynamics::{Facade, Outcome};
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::vehicle::FlightMode;
use nalgebra::Vector3;

/// The plan's items as MISSION_ITEM_INTs, home first (QGroundControl uploads them so).
fn plan_items() -> Vec<MISSION_ITEM_INT_DATA> {
    use num_traits::FromPrimitive;
    let path =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tools/qgc/paper-launch.plan");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).expect("JSON");
    assert_eq!(json["fileType"], "Plan");
    assert_eq!(json["mission"]["firmwareType"], 3, "ArduPilot");
    let home = &json["mission"]["plannedHomePosition"];
    assert_eq!(home[0].as_f64(), Some(HOME.lat_deg));
    assert_eq!(home[1].as_f64(), Some(HOME.lon_deg));
    let mut out = vec![MISSION_ITEM_INT_DATA {
        x: (HOME.lat_deg * 1e7).round() as i32,
        y: (HOME.lon_deg * 1e7).round() as i32,
        z: HOME.alt_m as f32,
        command: MavCmd::MAV_CMD_NAV_WAYPOINT,
        frame: MavFrame::MAV_FRAME_GLOBAL,
        target_system: 1,
        target_component: 1,
        autocontinue: 1,
        ..Default::default()
    }];
    for (seq, item) in json["mission"]["items"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        // null params are NaN ("leave as is"), as QGroundControl sends them.
        let p: Vec<f64> = item["params"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap_or(f64::NAN))
            .collect();
        let command = MavCmd::from_u64(item["command"].as_u64().unwrap()).expect("a stock command");
        out.push(MISSION_ITEM_INT_DATA {
            param1: p[0] as f32,
            param2: p[1] as f32,
            param3: p[2] as f32,
            param4: p[3] as f32,
            x: (p[4] * 1e7).round() as i32,
            y: (p[5] * 1e7).round() as i32,
            z: p[6] as f32,
            seq: seq as u16 + 1,
            command,
            target_system: 1,
            target_component: 1,
            frame: MavFrame::from_u64(item["frame"].as_u64().unwrap()).unwrap(),
            current: 0,
            autocontinue: 1,
            mission_type: MavMissionType::MAV_MISSION_TYPE_MISSION,
        });
    }
    out
}

#[test]
fn the_qgc_plan_of_stock_items_fires_through_the_window() {
    let items = plan_items();
    assert!(
        items
            .iter()
            .any(|i| i.command == MavCmd::MAV_CMD_DO_SET_SERVO)
    );
    let mut g = Gcs::new();
    // The paper's building: the window 3 m west of the launch point 32 m above home.
    g.vehicle.set_facade(Some(Facade {
        point: Vector3::new(0.0, -3.0, 0.0),
        normal: Vector3::new(0.0, 1.0, 0.0),
        window_centre: Vector3::new(0.0, -3.0, -32.0),
        window_width: 1.2,
        window_height: 1.0,
    }));
    g.mission_count(items.len() as u16, MavMissionType::MAV_MISSION_TYPE_MISSION);
    for i in &items {
        g.send(MavMessage::MISSION_ITEM_INT(i.clone()));
    }
    let ack = only!(g.take(), MISSION_ACK).pop().expect("ack");
    assert_eq!(ack.mavtype, MavMissionResult::MAV_MISSION_ACCEPTED);
    g.run(0.5);
    g.set_mode(4);
    g.arm();
    assert_eq!(g.set_mode(3), MavResult::MAV_RESULT_ACCEPTED);
    // The operator arms the launcher once airborne (the Actions file's "Arm launcher").
    g.run_until(30.0, |v| v.estimate().position.z < -5.0)
        .expect("climbing");
    assert_eq!(
        g.command_id(50001, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], 0),
        0,
        "launcher armed"
    );
    g.run_until(150.0, |v| v.autopilot().launcher().fired() == 1)
        .expect("the DO_SET_SERVO item fired");
    let impact = g.vehicle.last_impact().expect("scored");
    assert_eq!(impact.outcome, Outcome::ThroughWindow, "{impact:?}");
    println!(
        "QGC plan launch: {:.3} m from the window centre",
        impact.miss_distance.unwrap()
    );
    g.run_until(150.0, |v| !v.autopilot().is_armed())
        .expect("RTL landed and disarmed");
    // The RTL item flew home within AUTO; the mission is over.
    assert_eq!(g.vehicle.autopilot().mode(), FlightMode::Auto);
    assert_eq!(
        g.vehicle.autopilot().mission_state(),
        firedrone_sitl::vehicle::MissionState::Complete
    );
    assert!(g.position().xy().norm() < 1.0);
}
