//! mavlink/: the pinned upstream definitions equal the mavlink crate's copies byte for byte;
//! the launcher's command ids (50000, 50001) and message id (50100) are free in every dialect
//! the mavlink crate ships (ardupilotmega included); the file declares what the vehicle handles.

use std::path::{Path, PathBuf};
use std::process::Command;

use firedrone_sitl::mavlink::dialect::{BUILD_TARGET, PINNED_DEFINITIONS};

/// The mavlink crate's own message definitions, found in its package through `cargo metadata`
/// (here, in a test, every package of the graph is in the cache; the build never asks).
fn upstream_definitions() -> PathBuf {
    let out = Command::new(env!("CARGO"))
        .args(["metadata", "--format-version", "1", "--offline"])
        .args(["--filter-platform", BUILD_TARGET])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let manifest = meta["packages"]
        .as_array()
        .and_then(|ps| ps.iter().find(|p| p["name"] == "mavlink"))
        .and_then(|p| p["manifest_path"].as_str())
        .expect("the mavlink package is a dependency");
    Path::new(manifest)
        .parent()
        .unwrap()
        .join("mavlink/message_definitions/v1.0")
}

fn xml_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    files.sort();
    files
}

fn shipped_dialects() -> Vec<PathBuf> {
    xml_files(&upstream_definitions())
}

#[test]
fn pinned_definitions_equal_the_mavlink_crates() {
    let upstream = upstream_definitions();
    let pinned = xml_files(Path::new(PINNED_DEFINITIONS));
    let names: Vec<String> = pinned
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    // ardupilotmega.xml and everything it includes, directly or not.
    for needed in [
        "ardupilotmega.xml",
        "common.xml",
        "standard.xml",
        "minimal.xml",
        "uAvionix.xml",
        "icarous.xml",
        "loweheiser.xml",
        "cubepilot.xml",
        "csAirLink.xml",
    ] {
        assert!(names.iter().any(|n| n == needed), "{needed} is not pinned");
    }
    for file in &pinned {
        let ours = std::fs::read(file).unwrap();
        let theirs_path = upstream.join(file.file_name().unwrap());
        let theirs = std::fs::read(&theirs_path)
            .unwrap_or_else(|e| panic!("{}: {e}", theirs_path.display()));
        assert!(
            ours == theirs,
            "{} differs from {} ({} vs {} bytes): copy it again from the mavlink crate",
            file.display(),
            theirs_path.display(),
            ours.len(),
            theirs.len()
        );
    }
    // And the pinned set is closed: every <include> of a pinned file is pinned.
    for file in &pinned {
        let text = std::fs::read_to_string(file).unwrap();
        for inc in text.split("<include>").skip(1) {
            let name = inc.split("</include>").next().unwrap().trim();
            assert!(
                names.iter().any(|n| n == name),
                "{} includes {name}, which is not pinned",
                file.display()
            );
        }
    }
}

/// The `value`s of MAV_CMD entries and the message ids in one XML file.
fn ids(xml: &str) -> (Vec<u32>, Vec<u32>) {
    let number_after = |s: &str, key: &str| -> Option<u32> {
        let i = s.find(key)? + key.len();
        s[i..].split('"').next()?.parse().ok()
    };
    let mut commands = Vec::new();
    if let Some(start) = xml.find("<enum name=\"MAV_CMD\">") {
        let block = &xml[start..start + xml[start..].find("</enum>").unwrap_or(xml.len() - start)];
        for entry in block.split("<entry").skip(1) {
            commands.extend(number_after(entry, "value=\""));
        }
    }
    let messages = xml
        .split("<message ")
        .skip(1)
        .filter_map(|m| number_after(m, "id=\""))
        .collect();
    (commands, messages)
}

#[test]
fn launcher_ids_are_free_in_every_shipped_dialect() {
    let files = shipped_dialects();
    assert!(files.len() >= 10, "found {} dialects", files.len());
    let mut checked_commands = 0;
    for f in &files {
        let (commands, messages) = ids(&std::fs::read_to_string(f).unwrap());
        checked_commands += commands.len();
        for id in [50000, 50001] {
            assert!(
                !commands.contains(&id),
                "{} defines MAV_CMD {id}",
                f.display()
            );
        }
        assert!(
            !messages.contains(&50100),
            "{} defines message 50100",
            f.display()
        );
    }
    assert!(
        checked_commands > 200,
        "only {checked_commands} MAV_CMD entries read: is the parser right?"
    );
    // The parser does find ids that are taken (common's NAV_TAKEOFF, HEARTBEAT).
    let common = files.iter().find(|f| f.ends_with("common.xml")).unwrap();
    let (commands, messages) = ids(&std::fs::read_to_string(common).unwrap());
    assert!(
        commands.contains(&22) && messages.contains(&30),
        "NAV_TAKEOFF and ATTITUDE are in common.xml"
    );
    assert!(
        commands.len() > 100 && messages.len() > 150,
        "{} commands, {} messages in common.xml",
        commands.len(),
        messages.len()
    );
}

#[test]
fn the_dialect_declares_what_the_vehicle_handles() {
    let xml = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("mavlink/firedrone.xml"),
    )
    .unwrap();
    assert!(xml.contains("<include>ardupilotmega.xml</include>"));
    assert!(xml.contains(r#"value="50000" name="MAV_CMD_DO_FIRE_ROCKET""#));
    assert!(xml.contains(r#"value="50001" name="MAV_CMD_DO_ARM_LAUNCHER""#));
    assert!(xml.contains(r#"<message id="50100" name="LAUNCHER_STATUS">"#));
    let (commands, messages) = ids(&xml);
    assert_eq!(
        commands,
        vec![
            firedrone_sitl::mavlink::dialect::MavCmd::MAV_CMD_DO_FIRE_ROCKET as u32,
            firedrone_sitl::mavlink::dialect::MavCmd::MAV_CMD_DO_ARM_LAUNCHER as u32
        ]
    );
    assert_eq!(messages, vec![50100]);
    // The generated bindings know them (as do, through common.xml, the standard messages).
    use firedrone_sitl::mavlink::dialect::{LAUNCHER_STATUS_DATA, MavCmd};
    use mavlink::MessageData;
    assert_eq!(MavCmd::MAV_CMD_DO_FIRE_ROCKET as u32, 50000);
    assert_eq!(MavCmd::MAV_CMD_DO_ARM_LAUNCHER as u32, 50001);
    assert_eq!(LAUNCHER_STATUS_DATA::ID, 50100);
    assert_eq!(MavCmd::MAV_CMD_NAV_TAKEOFF as u32, 22);
    // ardupilotmega's own messages are there too (DroneKit and MAVProxy read them).
    use firedrone_sitl::mavlink::dialect::{AHRS2_DATA, EKF_STATUS_REPORT_DATA, SIMSTATE_DATA};
    assert_eq!(EKF_STATUS_REPORT_DATA::ID, 193);
    assert_eq!(SIMSTATE_DATA::ID, 164);
    assert_eq!(AHRS2_DATA::ID, 178);
}
