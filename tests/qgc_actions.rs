//! The QGroundControl MAVLink Actions file parses and names the launcher's command ids.

use std::path::PathBuf;

#[test]
fn qgc_actions_file_names_the_launcher_commands() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tools/qgc/firedrone-launcher.actions.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).expect("valid JSON");
    assert_eq!(json["fileType"], "MavlinkActions");
    assert_eq!(json["version"], 1);
    let actions = json["actions"].as_array().expect("actions");
    let find = |label: &str| {
        actions
            .iter()
            .find(|a| a["label"] == label)
            .unwrap_or_else(|| panic!("{label}"))
    };
    for (label, cmd, p1) in [
        ("Arm launcher", 50001, 1),
        ("Fire", 50000, 0),
        ("Launcher safe", 50001, 0),
    ] {
        let a = find(label);
        assert_eq!(a["mavCmd"], cmd, "{label}");
        assert_eq!(a["param1"], p1, "{label}");
        assert_eq!(a["compId"], 1, "{label}");
        assert!(
            a["description"]
                .as_str()
                .is_some_and(|d| d.contains(&cmd.to_string()))
        );
    }
    // The ids are the ones the vehicle handles.
    assert_eq!(
        firedrone_sitl::mavlink::dialect::MavCmd::MAV_CMD_DO_FIRE_ROCKET as u16,
        50000
    );
    assert_eq!(
        firedrone_sitl::mavlink::dialect::MavCmd::MAV_CMD_DO_ARM_LAUNCHER as u16,
        50001
    );
}
