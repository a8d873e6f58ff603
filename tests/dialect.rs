//! mavlink/firedrone.xml: the launcher's command ids (50000, 50001) and message id (50100) are
//! free in every dialect the mavlink crate ships, and the file declares what the vehicle handles.

use std::path::PathBuf;

/// The mavlink crate's own message definitions (the dialect crate's build script found them).
fn shipped_dialects() -> Vec<PathBuf> {
    let dir = PathBuf::from(firedrone_sitl::mavlink::dialect::SHIPPED_DEFINITIONS);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "xml"))
        .collect();
    files.sort();
    files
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
    assert!(xml.contains("<include>common.xml</include>"));
    assert!(xml.contains(r#"value="50000" name="MAV_CMD_DO_FIRE_ROCKET""#));
    assert!(xml.contains(r#"value="50001" name="MAV_CMD_DO_ARM_LAUNCHER""#));
    assert!(xml.contains(r#"<message id="50100" name="LAUNCHER_STATUS">"#));
    let (commands, messages) = ids(&xml);
    assert_eq!(
        commands,
        vec![
            firedrone_sitl::mavlink::core::MAV_CMD_DO_FIRE_ROCKET as u32,
            firedrone_sitl::mavlink::core::MAV_CMD_DO_ARM_LAUNCHER as u32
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
}
