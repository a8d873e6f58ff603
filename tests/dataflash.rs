//! DataFlash logs of flights flown through the library: the log read back by a reader of its
//! own (below: it knows only the FMT rows) and, with the pinned interop venv, by pymavlink's
//! DFReader and `mavlogdump.py` (tools/check-dataflash.py). Every message decodes, FMT and
//! FMTU cover all; ATT and GPS agree with the estimate and the receiver at the same times;
//! MODE rows are the mode changes; the LNCH row is the shot; LOG_DISARMED and LOG_BITMASK.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::gcs::HOME;
use firedrone_sitl::dataflash::{DataflashLogger, LogOptions};
use firedrone_sitl::params::Key;
use firedrone_sitl::sim::SimVehicle;
use firedrone_sitl::vehicle::FlightMode;
use nalgebra::Vector3;
use serde_json::{Value, json};

/// A value as a reader shows it: numbers scaled by their format (c ×0.01, L ×1e-7), text.
#[derive(Clone, Debug, PartialEq)]
enum Cell {
    Num(f64),
    Text(String),
}

impl Cell {
    fn num(&self) -> f64 {
        match self {
            Cell::Num(x) => *x,
            Cell::Text(t) => panic!("{t:?} is not a number"),
        }
    }
}

#[derive(Clone, Debug)]
struct Row {
    name: String,
    cells: BTreeMap<String, Cell>,
}

impl Row {
    fn get(&self, label: &str) -> f64 {
        self.cells
            .get(label)
            .unwrap_or_else(|| panic!("{} has no {label}", self.name))
            .num()
    }
    fn time_us(&self) -> u64 {
        self.get("TimeUS") as u64
    }
}

struct Format {
    name: String,
    len: usize,
    format: Vec<u8>,
    labels: Vec<String>,
}

fn cstr(b: &[u8]) -> String {
    let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
    String::from_utf8_lossy(&b[..end]).into_owned()
}

/// Decodes a whole log knowing only FMT's own layout; panics at the first byte that is not a
/// record of a type some earlier FMT row described.
fn decode(bytes: &[u8]) -> (Vec<Row>, BTreeMap<u8, Format>) {
    let mut formats = BTreeMap::new();
    formats.insert(
        128,
        Format {
            name: "FMT".into(),
            len: 89,
            format: b"BBnNZ".to_vec(),
            labels: "Type,Length,Name,Format,Columns"
                .split(',')
                .map(String::from)
                .collect(),
        },
    );
    let mut rows = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        assert_eq!(&bytes[at..at + 2], &[0xA3, 0x95], "sync at byte {at}");
        let id = bytes[at + 2];
        let f = formats
            .get(&id)
            .unwrap_or_else(|| panic!("type {id} at byte {at} before its FMT"));
        assert!(at + f.len <= bytes.len(), "a cut record at byte {at}");
        let mut cells = BTreeMap::new();
        let mut o = at + 3;
        for (c, label) in f.format.iter().zip(&f.labels) {
            let take = |n: usize| &bytes[o..o + n];
            let (cell, n) = match c {
                b'b' => (Cell::Num(take(1)[0] as i8 as f64), 1),
                b'B' | b'M' => (Cell::Num(take(1)[0] as f64), 1),
                b'h' | b'c' => {
                    let x = i16::from_le_bytes(take(2).try_into().unwrap()) as f64;
                    (Cell::Num(if *c == b'c' { x * 0.01 } else { x }), 2)
                }
                b'H' | b'C' => {
                    let x = u16::from_le_bytes(take(2).try_into().unwrap()) as f64;
                    (Cell::Num(if *c == b'C' { x * 0.01 } else { x }), 2)
                }
                b'i' | b'e' | b'L' => {
                    let x = i32::from_le_bytes(take(4).try_into().unwrap()) as f64;
                    let s = match c {
                        b'e' => 0.01,
                        b'L' => 1e-7,
                        _ => 1.0,
                    };
                    (Cell::Num(x * s), 4)
                }
                b'I' | b'E' => {
                    let x = u32::from_le_bytes(take(4).try_into().unwrap()) as f64;
                    (Cell::Num(if *c == b'E' { x * 0.01 } else { x }), 4)
                }
                b'f' => (
                    Cell::Num(f32::from_le_bytes(take(4).try_into().unwrap()) as f64),
                    4,
                ),
                b'd' => (
                    Cell::Num(f64::from_le_bytes(take(8).try_into().unwrap())),
                    8,
                ),
                b'q' => (
                    Cell::Num(i64::from_le_bytes(take(8).try_into().unwrap()) as f64),
                    8,
                ),
                b'Q' => (
                    Cell::Num(u64::from_le_bytes(take(8).try_into().unwrap()) as f64),
                    8,
                ),
                b'n' => (Cell::Text(cstr(take(4))), 4),
                b'N' => (Cell::Text(cstr(take(16))), 16),
                b'Z' => (Cell::Text(cstr(take(64))), 64),
                other => panic!("format char {}", *other as char),
            };
            cells.insert(label.clone(), cell);
            o += n;
        }
        assert_eq!(o - at, f.len, "{}: fields and Length disagree", f.name);
        at += f.len;
        let row = Row {
            name: f.name.clone(),
            cells,
        };
        if id == 128 {
            let text = |l: &str| match &row.cells[l] {
                Cell::Text(t) => t.clone(),
                Cell::Num(_) => unreachable!(),
            };
            formats.insert(
                row.get("Type") as u8,
                Format {
                    name: text("Name"),
                    len: row.get("Length") as usize,
                    format: text("Format").into_bytes(),
                    labels: text("Columns").split(',').map(String::from).collect(),
                },
            );
        }
        rows.push(row);
    }
    (rows, formats)
}

fn named<'a>(rows: &'a [Row], name: &str) -> Vec<&'a Row> {
    rows.iter().filter(|r| r.name == name).collect()
}

fn euler_deg(q: &nalgebra::UnitQuaternion<f64>) -> [f64; 3] {
    let (r, p, y) = q.euler_angles();
    [
        r.to_degrees(),
        p.to_degrees(),
        y.to_degrees().rem_euclid(360.0),
    ]
}

/// A flight through the library with its log, and what the simulation said at each step.
struct Flight {
    v: SimVehicle,
    log: DataflashLogger,
    bytes: Vec<u8>,
    /// Per step: the estimate's roll, pitch, heading (deg).
    attitude: BTreeMap<u64, [f64; 3]>,
    /// Each new GPS fix, at its arrival: latitude, longitude (deg), altitude (m).
    fixes: BTreeMap<u64, [f64; 3]>,
    /// Mode changes (the mode at the first step included).
    modes: Vec<(u64, FlightMode)>,
    armed_until: Option<u64>,
    steps: u64,
}

impl Flight {
    fn new(overrides: &[(Key, f64)]) -> Self {
        let files = vec![common::repo_path("params/firedrone.toml")];
        let mut v = SimVehicle::new(files, None, HOME, 0.0).unwrap();
        for &(key, value) in overrides {
            v.set_param(key.index(), value).unwrap();
        }
        v.set_facade(Some(common::window_north(3.0, 32.1)));
        let options = LogOptions {
            unix_epoch_us: Some(1_700_000_000_000_000),
        };
        Self {
            v,
            log: DataflashLogger::new(options),
            bytes: Vec::new(),
            attitude: BTreeMap::new(),
            fixes: BTreeMap::new(),
            modes: Vec::new(),
            armed_until: None,
            steps: 0,
        }
    }

    /// Steps as the live loop does: the physics, the logger, and every 10 ms a GCS taking the
    /// vehicle's texts.
    fn run(&mut self, seconds: f64) {
        let n = (seconds * 1e6) as u64 / self.v.config().sim.step_us;
        for _ in 0..n {
            let was_armed = self.v.autopilot().is_armed();
            let last_fix = self.v.world().sensors().last_fix().map(|f| f.measured_at);
            self.v.step();
            self.log.after_step(&self.v, &mut self.bytes).unwrap();
            let t = self.v.time().as_micros();
            self.attitude
                .insert(t, euler_deg(&self.v.estimate().attitude));
            if let Some(f) = self.v.world().sensors().last_fix()
                && Some(f.measured_at) != last_fix
            {
                let g = self.v.autopilot().frame().to_geo(&f.position);
                self.fixes.insert(t, [g.lat_deg, g.lon_deg, g.alt_m]);
            }
            let mode = self.v.autopilot().mode();
            if self.modes.last().is_none_or(|(_, m)| *m != mode) {
                self.modes.push((t, mode));
            }
            if was_armed && !self.v.autopilot().is_armed() {
                self.armed_until = Some(t);
            }
            self.steps += 1;
            if self.steps.is_multiple_of(10) {
                self.v.autopilot_mut().take_events();
            }
        }
    }

    fn run_until(&mut self, timeout: f64, pred: impl Fn(&SimVehicle) -> bool) {
        let mut t = 0.0;
        while !pred(&self.v) {
            assert!(t < timeout, "not reached in {timeout} s");
            self.run(0.1);
            t += 0.1;
        }
    }

    fn set_mode(&mut self, mode: FlightMode) {
        let (e, landed) = (self.v.estimate(), self.v.is_landed());
        self.v.autopilot_mut().set_mode(mode, &e, landed).unwrap();
    }

    /// GUIDED, armed, climbed to `alt` m and settled.
    fn take_off(&mut self, alt: f64) {
        self.set_mode(FlightMode::Guided);
        let landed = self.v.is_landed();
        self.v.autopilot_mut().arm(false, landed).unwrap();
        let e = self.v.estimate();
        self.v.autopilot_mut().takeoff(alt, &e, true).unwrap();
        self.run_until(60.0, |v| {
            (v.estimate().position.z + alt).abs() < 0.2 && v.estimate().velocity.norm() < 0.2
        });
        self.run(2.0);
    }

    fn finish(mut self) -> (Self, Vec<Row>, BTreeMap<u8, Format>) {
        self.log.finish(&mut self.bytes).unwrap();
        assert_eq!(
            self.log.dropped(),
            0,
            "records that did not match their format"
        );
        assert_eq!(self.log.bytes_written(), self.bytes.len() as u64);
        let (rows, formats) = decode(&self.bytes);
        (self, rows, formats)
    }
}

/// Where the checker writes (FIREDRONE_DATAFLASH_ARTEFACT_DIR, for tests/interop) or a temp dir.
fn artefact_dir() -> (PathBuf, Option<tempfile::TempDir>) {
    match std::env::var_os("FIREDRONE_DATAFLASH_ARTEFACT_DIR") {
        Some(d) => {
            std::fs::create_dir_all(&d).unwrap();
            (PathBuf::from(d), None)
        }
        None => {
            let t = tempfile::tempdir().unwrap();
            (t.path().to_path_buf(), Some(t))
        }
    }
}

/// A Python with pymavlink: FIREDRONE_INTEROP_PYTHON, or the pinned venv tools/interop-test
/// makes.
fn interop_python() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("FIREDRONE_INTEROP_PYTHON") {
        return Some(PathBuf::from(p));
    }
    let venv = common::repo_path("target/venv-interop/bin/python");
    venv.exists().then_some(venv)
}

/// pymavlink's DFReader and mavlogdump.py read `log` and find what `expect` says.
fn check_with_pymavlink(dir: &Path, bytes: &[u8], expect: &Value) {
    let log = dir.join("flight.bin");
    let expect_file = dir.join("expect.json");
    std::fs::write(&log, bytes).unwrap();
    std::fs::write(&expect_file, serde_json::to_string_pretty(expect).unwrap()).unwrap();
    let Some(python) = interop_python() else {
        eprintln!("no interop venv (tools/interop-test makes it): DFReader check not run here");
        return;
    };
    let out = std::process::Command::new(python)
        .arg(common::repo_path("tools/check-dataflash.py"))
        .arg(&log)
        .arg(&expect_file)
        .output()
        .expect("the checker runs");
    assert!(
        out.status.success(),
        "tools/check-dataflash.py failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn is_periodic(name: &str) -> bool {
    matches!(
        name,
        "ATT"
            | "ANG"
            | "RATE"
            | "CTUN"
            | "PSCN"
            | "PSCE"
            | "PSCD"
            | "GPS"
            | "IMU"
            | "BARO"
            | "MAG"
            | "RCIN"
            | "RCOU"
            | "BAT"
            | "XKF1"
            | "SIM"
    )
}

#[test]
fn a_flight_with_a_shot_logs_what_the_simulation_did() {
    let mut f = Flight::new(&[]);
    f.run(2.0);
    assert_eq!(f.bytes.len(), 0, "LOG_DISARMED 0: nothing while disarmed");
    assert!(!f.log.started());
    f.take_off(32.0);
    let landed = f.v.is_landed();
    f.v.autopilot_mut().arm_launcher(true, landed).unwrap();
    f.run(0.5);
    f.v.fire_rocket().unwrap();
    f.run(3.0);
    f.v.autopilot_mut()
        .goto(Vector3::new(-10.0, 5.0, -32.0), None, false)
        .unwrap();
    f.run(8.0);
    f.set_mode(FlightMode::Land);
    f.run_until(120.0, |v| !v.autopilot().is_armed());
    f.run(3.0);
    let (f, rows, formats) = f.finish();

    // Every record decoded (decode panics otherwise); FMT and FMTU describe every type used.
    let fmtu: Vec<u8> = named(&rows, "FMTU")
        .iter()
        .map(|r| r.get("FmtType") as u8)
        .collect();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for r in &rows {
        *counts.entry(r.name.clone()).or_default() += 1;
    }
    for (id, fmt) in &formats {
        assert!(fmtu.contains(id), "no FMTU for {}", fmt.name);
    }
    for name in [
        "PARM", "MSG", "MODE", "EV", "ATT", "RATE", "ANG", "CTUN", "PSCN", "PSCE", "PSCD", "GPS",
        "IMU", "BARO", "MAG", "RCIN", "RCOU", "BAT", "XKF1", "SIM", "LNCH", "ROCK",
    ] {
        assert!(
            counts.get(name).is_some_and(|&n| n > 0),
            "no {name}: {counts:?}"
        );
    }
    assert_eq!(
        counts["PARM"],
        f.v.param_count(),
        "PARM: every parameter once"
    );
    let bitmask = named(&rows, "PARM")
        .into_iter()
        .find(|r| r.cells["Name"] == Cell::Text("LOG_BITMASK".into()))
        .expect("LOG_BITMASK logged");
    assert_eq!(bitmask.get("Value"), 176_126.0);
    assert_eq!(bitmask.get("Default"), 176_126.0);

    // ATT: 10 Hz while armed; each row is the estimate at its time.
    let atts = named(&rows, "ATT");
    let armed_from = named(&rows, "PARM")[0].time_us();
    let disarmed_at = f.armed_until.expect("disarmed after landing");
    let armed_s = (disarmed_at - armed_from) as f64 * 1e-6;
    assert!(
        (atts.len() as f64 - 10.0 * armed_s).abs() <= 2.0,
        "{} ATT rows in {armed_s} s",
        atts.len()
    );
    for r in &atts {
        let [roll, pitch, yaw] = f.attitude[&r.time_us()];
        let d = |a: f64, b: f64| ((a - b + 180.0).rem_euclid(360.0) - 180.0).abs();
        assert!(d(r.get("Roll"), roll) < 1e-3, "{r:?} vs {roll}");
        assert!(d(r.get("Pitch"), pitch) < 1e-3, "{r:?} vs {pitch}");
        assert!(d(r.get("Yaw"), yaw) < 1e-3, "{r:?} vs {yaw}");
    }
    // GPS: a row for each fix while armed, the receiver's position at its arrival.
    let gps = named(&rows, "GPS");
    let fixes_armed = f.fixes.range(armed_from..=disarmed_at).count();
    assert!(
        gps.len().abs_diff(fixes_armed) <= 1,
        "{} GPS rows, {fixes_armed} fixes",
        gps.len()
    );
    for r in &gps {
        let [lat, lon, alt] = f.fixes[&r.time_us()];
        assert!((r.get("Lat") - lat).abs() < 1.5e-7, "{r:?}");
        assert!((r.get("Lng") - lon).abs() < 1.5e-7, "{r:?}");
        assert!((r.get("Alt") - alt).abs() < 0.006, "{r:?}");
        assert!(r.get("GWk") > 2000.0, "GPS time from the epoch given");
    }
    // MODE: GUIDED when the log starts, then LAND when it was entered.
    let modes: Vec<(u64, f64)> = named(&rows, "MODE")
        .iter()
        .map(|r| (r.time_us(), r.get("Mode")))
        .collect();
    let land_at = f
        .modes
        .iter()
        .find(|(_, m)| *m == FlightMode::Land)
        .unwrap()
        .0;
    assert_eq!(modes, vec![(armed_from, 4.0), (land_at, 9.0)]);
    let events: Vec<f64> = named(&rows, "EV").iter().map(|r| r.get("Id")).collect();
    assert_eq!(events.first(), Some(&10.0), "ARMED first: {events:?}");
    assert!(
        events.contains(&11.0) && events.contains(&28.0),
        "{events:?}"
    );

    // LNCH: the shot as the vehicle journaled it.
    let attempt = f.v.fire_journal().last().unwrap().clone();
    let round = attempt.result.unwrap();
    let impact = round.impact.unwrap();
    let lnch = named(&rows, "LNCH");
    assert_eq!(lnch.len(), 1);
    let l = lnch[0];
    assert_eq!(l.time_us(), attempt.time.as_micros());
    assert_eq!(
        (l.get("Rnd"), l.get("Out")),
        (1.0, 0.0),
        "round 1 through the window"
    );
    assert!(
        (l.get("Miss") - impact.miss_distance.unwrap()).abs() < 1e-5,
        "{l:?}"
    );
    assert!((l.get("M0") - l.get("M1") - 1.4).abs() < 1e-5, "{l:?}");
    assert!(l.get("Iy1") < l.get("Iy0"), "{l:?}");
    assert!((l.get("Tilt") - round.tilt.to_degrees()).abs() < 1e-4);
    assert!((l.get("Spd") - round.speed).abs() < 1e-6);
    // ROCK: the rocket's flight from the muzzle, every 20 ms, to the impact point.
    let rock = named(&rows, "ROCK");
    assert_eq!(rock[0].time_us(), attempt.time.as_micros());
    assert!((rock[0].get("PN") - round.shot.position.x).abs() < 1e-5);
    let last = rock.last().unwrap();
    assert!((last.get("PN") - impact.point.x).abs() < 1e-5, "{last:?}");
    assert!((last.get("PD") - impact.point.z).abs() < 1e-5, "{last:?}");
    let flight_us = (impact.time * 1e6).round() as u64;
    assert_eq!(last.time_us(), attempt.time.as_micros() + flight_us);

    // LOG_DISARMED 0: after the disarm only events, no periodic rows.
    for r in rows.iter().filter(|r| is_periodic(&r.name)) {
        assert!(
            r.time_us() <= disarmed_at,
            "{} at {} after the disarm",
            r.name,
            r.time_us()
        );
    }

    let step = |rows: Vec<&Row>, n: usize| -> Vec<Value> {
        rows.into_iter()
            .step_by(n)
            .map(|r| {
                json!({"TimeUS": r.time_us(), "Roll": f.attitude[&r.time_us()][0],
                   "Pitch": f.attitude[&r.time_us()][1], "Yaw": f.attitude[&r.time_us()][2]})
            })
            .collect()
    };
    let expect = json!({
        "counts": counts,
        "ATT": step(atts.clone(), 25),
        "GPS": gps.iter().map(|r| {
            let [lat, lon, alt] = f.fixes[&r.time_us()];
            json!({"TimeUS": r.time_us(), "Lat": lat, "Lng": lon, "Alt": alt})
        }).collect::<Vec<_>>(),
        "MODE": modes.iter().map(|(t, m)| json!({"TimeUS": t, "Mode": m})).collect::<Vec<_>>(),
        "LNCH": [{"TimeUS": attempt.time.as_micros(), "Rnd": 1, "Out": 0,
                  "Miss": impact.miss_distance.unwrap()}],
    });
    let (dir, _keep) = artefact_dir();
    check_with_pymavlink(&dir, &f.bytes, &expect);
}

/// A short hover with `bitmask`; the rows of each type per armed second.
fn hover_rates(overrides: &[(Key, f64)]) -> (BTreeMap<String, f64>, usize) {
    let mut f = Flight::new(overrides);
    f.run(2.0);
    f.take_off(5.0);
    let t0 = f.v.time().as_micros();
    f.run(5.0);
    let (f, rows, _) = f.finish();
    let mut rates = BTreeMap::new();
    for r in rows
        .iter()
        .filter(|r| is_periodic(&r.name) && r.time_us() > t0)
    {
        *rates.entry(r.name.clone()).or_default() += 0.2;
    }
    (rates, f.bytes.len())
}

#[test]
fn log_bitmask_bits_switch_their_messages_and_rates() {
    let (default, _) = hover_rates(&[]);
    let rate = |m: &BTreeMap<String, f64>, n: &str| m.get(n).copied().unwrap_or(0.0);
    for (name, hz) in [
        ("ATT", 10.0),
        ("RATE", 10.0),
        ("ANG", 10.0),
        ("CTUN", 10.0),
        ("PSCN", 10.0),
        ("BARO", 10.0),
        ("MAG", 10.0),
        ("RCOU", 10.0),
        ("BAT", 10.0),
        ("XKF1", 10.0),
        ("SIM", 10.0),
        ("IMU", 25.0),
        ("GPS", 5.0),
    ] {
        assert!(
            (rate(&default, name) - hz).abs() <= 0.4,
            "{name}: {default:?}"
        );
    }
    // Bit 0 (fast attitude) and 18 (fast IMU): the loop rate, 400 Hz; EKF rows at 25 Hz.
    let fast = 176_126.0 + 1.0 + f64::from(1u32 << 18);
    let (fast, _) = hover_rates(&[(Key::LOG_BITMASK, fast)]);
    for (name, hz) in [
        ("RATE", 400.0),
        ("ANG", 400.0),
        ("IMU", 400.0),
        ("XKF1", 25.0),
    ] {
        assert!((rate(&fast, name) - hz).abs() <= 0.6, "{name}: {fast:?}");
    }
    assert!(
        (rate(&fast, "ATT") - 10.0).abs() <= 0.4,
        "ATT stays at 10 Hz"
    );
    // Medium attitude, GPS, CTUN, NTUN, IMU, battery, RC out and compass off: their messages
    // go; ATT, EKF and SIM stay (ArduCopter writes them whatever the bits).
    let off = 2 + 4 + 16 + 32 + 128 + 512 + 1024 + 8192;
    let (less, _) = hover_rates(&[(Key::LOG_BITMASK, f64::from(176_126 - off))]);
    for name in [
        "RATE", "ANG", "GPS", "CTUN", "PSCN", "PSCE", "PSCD", "IMU", "BARO", "BAT", "RCOU", "MAG",
    ] {
        assert_eq!(rate(&less, name), 0.0, "{name} with its bit off: {less:?}");
    }
    for name in ["ATT", "XKF1", "SIM", "RCIN"] {
        assert!(rate(&less, name) > 9.0, "{name}: {less:?}");
    }
    // LOG_BITMASK 0: no log at all.
    let (_, bytes) = hover_rates(&[(Key::LOG_BITMASK, 0.0)]);
    assert_eq!(bytes, 0);
}

#[test]
fn log_disarmed_1_logs_on_the_ground_and_a_vehicle_that_never_arms_logs_nothing() {
    let mut never = Flight::new(&[]);
    never.run(5.0);
    let (never, rows, _) = never.finish();
    assert!(rows.is_empty() && never.bytes.is_empty() && !never.log.started());

    let mut ground = Flight::new(&[(Key::LOG_DISARMED, 1.0)]);
    ground.run(5.0);
    let (ground, rows, _) = ground.finish();
    assert!(ground.log.started() && !ground.log.logged_armed());
    let att = named(&rows, "ATT");
    assert!(
        (att.len() as f64 - 50.0).abs() <= 1.0,
        "{} ATT rows in 5 s",
        att.len()
    );
    assert_eq!(
        named(&rows, "MODE")[0].get("Mode"),
        0.0,
        "STABILIZE at the start"
    );
    assert!(named(&rows, "GPS").len() >= 20);
}

#[test]
fn the_same_flight_gives_the_same_bytes() {
    let fly = || {
        let mut f = Flight::new(&[]);
        f.run(1.0);
        f.take_off(3.0);
        f.finish().0.bytes
    };
    let (a, b) = (fly(), fly());
    assert!(!a.is_empty());
    assert_eq!(a, b);
}

/// A mission item at `north`, `east` m from home, `alt` m above it.
fn item(command: u16, north: f64, east: f64, alt: f32) -> firedrone_sitl::mavlink::WireItem {
    let g = firedrone_sitl::vehicle::LocalFrame { origin: HOME }
        .to_geo(&Vector3::new(north, east, 0.0));
    firedrone_sitl::mavlink::WireItem {
        command,
        frame: 3, // MAV_FRAME_GLOBAL_RELATIVE_ALT
        autocontinue: 1,
        params: [0.0; 4],
        x: (g.lat_deg * 1e7).round() as i32,
        y: (g.lon_deg * 1e7).round() as i32,
        z: alt,
    }
}

#[test]
fn cmd_rows_list_the_mission_then_each_item_auto_starts() {
    const WAYPOINT: u16 = 16;
    const LAND: u16 = 21;
    let items = vec![
        item(WAYPOINT, 0.0, 0.0, 0.0),
        item(WAYPOINT, 15.0, 0.0, 8.0),
        item(WAYPOINT, 15.0, 10.0, 8.0),
        item(LAND, 15.0, 10.0, 0.0),
    ];
    let mut f = Flight::new(&[]);
    let plan = firedrone_sitl::mavlink::mission_plan_of(&items).unwrap();
    f.v.autopilot_mut().set_mission(plan);
    f.log.set_mission(&items);
    f.run(2.0);
    f.take_off(8.0);
    f.set_mode(FlightMode::Auto);
    f.run_until(120.0, |v| !v.autopilot().is_armed());
    let (f, rows, _) = f.finish();
    let start = named(&rows, "PARM")[0].time_us();
    let cmds: Vec<(u64, f64, f64, f64)> = named(&rows, "CMD")
        .iter()
        .map(|r| (r.time_us(), r.get("CNum"), r.get("CId"), r.get("CTot")))
        .collect();
    // The whole mission when the log starts, then items 1, 2, 3 as AUTO starts them.
    let at_start: Vec<f64> = cmds.iter().filter(|c| c.0 == start).map(|c| c.1).collect();
    assert_eq!(at_start, vec![0.0, 1.0, 2.0, 3.0], "{cmds:?}");
    let started: Vec<(f64, f64)> = cmds
        .iter()
        .filter(|c| c.0 > start)
        .map(|c| (c.1, c.2))
        .collect();
    assert_eq!(
        started,
        vec![(1.0, 16.0), (2.0, 16.0), (3.0, 21.0)],
        "{cmds:?}"
    );
    assert!(cmds.iter().all(|c| c.3 == 4.0));
    let second = named(&rows, "CMD")[2];
    assert!((second.get("Lat") - f64::from(items[1].x) * 1e-7).abs() < 1.5e-7);
    assert!((second.get("Alt") - 8.0).abs() < 1e-6);
    // AUTO entered when the GCS asked; each CMD row after it while in AUTO.
    let auto_at = f
        .modes
        .iter()
        .find(|(_, m)| *m == FlightMode::Auto)
        .unwrap()
        .0;
    assert_eq!(cmds.iter().find(|c| c.0 > start).unwrap().0, auto_at);
}

#[test]
fn a_gps_glitch_is_an_err_row_and_its_end_another() {
    let mut f = Flight::new(&[]);
    f.run(2.0);
    f.take_off(5.0);
    let key = Key::SENSORS_GPS1_GLITCH_X_DEG;
    f.v.set_param(key.index(), 0.0005).unwrap();
    f.run(3.0);
    f.v.set_param(key.index(), 0.0).unwrap();
    f.run(8.0);
    let (_, rows, _) = f.finish();
    let errs: Vec<(f64, f64)> = named(&rows, "ERR")
        .iter()
        .map(|r| (r.get("Subsys"), r.get("ECode")))
        .collect();
    let gps: Vec<f64> = errs.iter().filter(|e| e.0 == 11.0).map(|e| e.1).collect();
    assert_eq!(gps.first(), Some(&2.0), "GPS_GLITCH: {errs:?}");
    assert_eq!(gps.last(), Some(&0.0), "resolved: {errs:?}");
    // The glitch's new value is logged when it changes.
    let parm: Vec<f64> = named(&rows, "PARM")
        .iter()
        .filter(|r| r.cells["Name"] == Cell::Text("SIM_GPS1_GLTCH_X".into()))
        .map(|r| r.get("Value"))
        .collect();
    assert_eq!(parm.len(), 3, "at the start, set, cleared: {parm:?}");
    assert!(
        (parm[1] - 0.0005).abs() < 1e-9 && parm[2] == 0.0,
        "{parm:?}"
    );
}
