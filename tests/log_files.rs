//! The running vehicle's DataFlash files (`log_files::VehicleLogs`), driven as the live loop
//! drives them: a log per boot from the first arming, in every folder; a download closes it and
//! the next arming starts log 2 with its own header; LOG_DISARMED 3 drops a log never armed in.

mod common;

use std::path::Path;

use common::gcs::HOME;
use firedrone_sitl::log_files::VehicleLogs;
use firedrone_sitl::mavlink::{LogRead, LogStore};
use firedrone_sitl::params::Key;
use firedrone_sitl::sim::SimVehicle;
use firedrone_sitl::vehicle::FlightMode;

/// A DataFlash file starts with the FMT row that describes FMT (id 128).
const FMT_START: [u8; 3] = [0xA3, 0x95, 0x80];

fn vehicle(overrides: &[(Key, f64)]) -> SimVehicle {
    let files = vec![common::repo_path("params/firedrone.toml")];
    let mut v = SimVehicle::new(files, None, HOME, 0.0).unwrap();
    for &(key, value) in overrides {
        v.set_param(key.index(), value).unwrap();
    }
    v
}

/// `seconds` of steps, a loop turn every 10 steps (nothing is downloading).
fn run(v: &mut SimVehicle, logs: &mut VehicleLogs, seconds: f64) {
    let n = (seconds * 1e6) as u64 / v.config().sim.step_us;
    for i in 0..n {
        v.step();
        logs.after_step(v);
        if i % 10 == 9 {
            v.autopilot_mut().take_events();
            logs.after_turn(v, &[], false);
        }
    }
}

fn arm(v: &mut SimVehicle) {
    let (e, landed) = (v.estimate(), v.is_landed());
    v.autopilot_mut()
        .set_mode(FlightMode::Guided, &e, landed)
        .unwrap();
    v.autopilot_mut().arm(false, landed).unwrap();
}

fn disarm(v: &mut SimVehicle) {
    let landed = v.is_landed();
    v.autopilot_mut().disarm(false, landed).unwrap();
}

/// Log `id` read through the log protocol's store, 90 bytes at a time.
fn download(store: &mut dyn LogStore, id: u16) -> Vec<u8> {
    let mut out = Vec::new();
    let mut buf = [0u8; 90];
    loop {
        match store.read(id, out.len() as u32, &mut buf) {
            LogRead::Bytes(0) => break,
            LogRead::Bytes(n) => out.extend_from_slice(&buf[..n]),
            other => panic!("{other:?}"),
        }
    }
    store.end_transfer();
    out
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

#[test]
fn logs_start_at_arming_in_every_folder_and_a_download_closes_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let (state, session) = (
        dir.path().join("state/logs"),
        dir.path().join("session/logs"),
    );
    let mut v = vehicle(&[]);
    let mut logs = VehicleLogs::new(vec![state.clone(), session.clone()], &v);
    run(&mut v, &mut logs, 2.0);
    // Nothing before the vehicle arms (LOG_DISARMED 0): no folder, no logs to list.
    assert!(!state.exists() && !session.exists());
    assert_eq!(logs.store().count(), 0);

    arm(&mut v);
    run(&mut v, &mut logs, 3.0);
    disarm(&mut v);
    run(&mut v, &mut logs, 1.0);
    assert_eq!(names(&state), ["00000001.BIN", "LASTLOG.TXT"]);
    assert_eq!(std::fs::read(state.join("LASTLOG.TXT")).unwrap(), b"1\r\n");
    let store = logs.store();
    assert_eq!(store.count(), 1);
    let listed = store.info(1).size;
    // 3 s armed at ArduCopter's rates (400 Hz IMU among them) is tens of kilobytes.
    assert!(listed > 20_000, "{listed} bytes");
    let fetched = download(store, 1);
    assert_eq!(fetched.len() as u32, listed);
    assert_eq!(&fetched[..3], FMT_START);
    // The download closed the log: the files are whole and stay as they were fetched.
    logs.after_turn(&v, &[], false);
    run(&mut v, &mut logs, 1.0);
    assert_eq!(std::fs::read(state.join("00000001.BIN")).unwrap(), fetched);
    assert_eq!(
        std::fs::read(session.join("00000001.BIN")).unwrap(),
        fetched
    );

    // The next arming starts log 2, with its own header, in both folders.
    arm(&mut v);
    run(&mut v, &mut logs, 1.0);
    logs.finish(&v);
    for folder in [&state, &session] {
        assert_eq!(
            names(folder),
            ["00000001.BIN", "00000002.BIN", "LASTLOG.TXT"]
        );
        assert_eq!(std::fs::read(folder.join("LASTLOG.TXT")).unwrap(), b"2\r\n");
        let second = std::fs::read(folder.join("00000002.BIN")).unwrap();
        assert_eq!(&second[..3], FMT_START);
        assert!(second.len() > 5_000, "{} bytes", second.len());
    }
    let store = logs.store();
    assert_eq!(store.count(), 2);
    assert_eq!(
        download(store, 2),
        std::fs::read(state.join("00000002.BIN")).unwrap()
    );
}

#[test]
fn a_reboot_starts_a_new_log_and_log_disarmed_3_drops_one_never_armed_in() {
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("logs");
    let mut v = vehicle(&[(Key::LOG_DISARMED, 3.0)]);
    let mut logs = VehicleLogs::new(vec![state.clone()], &v);
    // LOG_DISARMED 3 logs on the ground at once.
    run(&mut v, &mut logs, 1.0);
    assert_eq!(names(&state), ["00000001.BIN", "LASTLOG.TXT"]);
    // A reboot ends it; never armed in, it is deleted.
    let rebooted = v.rebooted().unwrap();
    logs.restart(&v, &rebooted);
    v = rebooted;
    assert_eq!(names(&state), ["LASTLOG.TXT"]);
    // The new boot's log takes the number again, and one armed in stays.
    run(&mut v, &mut logs, 1.0);
    arm(&mut v);
    run(&mut v, &mut logs, 1.0);
    logs.finish(&v);
    assert_eq!(names(&state), ["00000001.BIN", "LASTLOG.TXT"]);
    assert_eq!(logs.store().count(), 1);
}
