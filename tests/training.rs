//! Recorded training sessions, sans-IO: the shipped paper task flown through the MAVLink core
//! in virtual time with a recorder attached as the real loop attaches it; the journal, the
//! score and the debrief checked with numbers.
#![allow(deprecated)]

mod common;

use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::time::Duration;

use common::gcs::Gcs;
use firedrone_sitl::camera::{Renderer, Snapshot, is_fire_colour};
use firedrone_sitl::debrief::Debrief;
use firedrone_sitl::mavlink::dialect::*;
use firedrone_sitl::record::{self, EndReason, Recorder, TlogClock};
use firedrone_sitl::sim::camera_view;
use firedrone_sitl::training::TrainingTask;

const FIRE: u16 = 50000;
const ARM_LAUNCHER: u16 = 50001;
const ACCEPTED: u8 = 0;
const DENIED: u8 = 2;
const GUIDED: u32 = 4;
const LAND: u32 = 9;
/// The paper task's launch point, local NED (paper (0, 0, 32)).
const LAUNCH_POINT: [f32; 3] = [0.0, 0.0, -32.0];
/// Facing the window 3 m west.
const WEST: f32 = -std::f32::consts::FRAC_PI_2;
/// SET_POSITION_TARGET: position and yaw only.
const POSITION_AND_YAW: u16 = 0x09F8;

fn task(name: &str) -> TrainingTask {
    TrainingTask::load(&firedrone_sitl::builtin::training(name)).expect("shipped task loads")
}

fn recorded(dir: &Path, task: TrainingTask) -> Gcs {
    let mut g = Gcs::real_world();
    g.recorder = Some(
        Recorder::create(dir, Some(task), &mut g.vehicle, TlogClock::Simulated)
            .expect("recorder starts"),
    );
    g
}

/// Take off in GUIDED to `alt` m above home.
fn take_off(g: &mut Gcs, alt: f32) {
    g.run(1.0); // the GPS's first fix
    assert_eq!(g.set_mode(GUIDED), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(g.arm(), MavResult::MAV_RESULT_ACCEPTED);
    assert_eq!(
        g.command(
            MavCmd::MAV_CMD_NAV_TAKEOFF,
            [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, alt]
        ),
        MavResult::MAV_RESULT_ACCEPTED
    );
}

/// Take off and climb past `above` m.
fn climb_past(g: &mut Gcs, alt: f32, above: f64) {
    take_off(g, alt);
    assert!(
        g.run_until(60.0, |v| -v.estimate().position.z > above)
            .is_some(),
        "never above {above} m"
    );
}

/// To the launch point facing the window, and steady there after the crosswind rose.
fn to_the_launch_point(g: &mut Gcs) {
    assert!(
        g.run_until(60.0, |v| -v.estimate().position.z > 25.0)
            .is_some()
    );
    g.local_target(
        MavFrame::MAV_FRAME_LOCAL_NED,
        POSITION_AND_YAW,
        LAUNCH_POINT,
        [0.0; 3],
        WEST,
    );
    assert!(
        g.run_until(60.0, |v| {
            let e = v.estimate();
            (e.position - nalgebra::Vector3::new(0.0, 0.0, -32.0)).norm() < 0.3
                && e.velocity.norm() < 0.2
        })
        .is_some(),
        "never steady at the launch point: {:?}",
        g.position()
    );
    g.run(12.0); // the crosswind rises 5 s after arrival; let the hold settle in it
}

fn land_and_finish(g: &mut Gcs, dir: &Path) -> Debrief {
    assert_eq!(g.set_mode(LAND), MavResult::MAV_RESULT_ACCEPTED);
    finish_when_over(g, dir, 120.0, "once landed and disarmed")
}

/// Runs until the training session is over (within `timeout` s), then finishes the recording
/// as the loop does and reads its debrief.json.
fn finish_when_over(g: &mut Gcs, dir: &Path, timeout: f64, when: &str) -> Debrief {
    let mut t = 0.0;
    while !g.recorder.as_ref().unwrap().is_over() && t < timeout {
        g.run(0.1);
        t += 0.1;
    }
    assert!(
        g.recorder.as_ref().unwrap().is_over(),
        "the session ends {when} (armed {}, landed {})",
        g.vehicle.autopilot().is_armed(),
        g.vehicle.is_landed()
    );
    let page = g
        .recorder
        .take()
        .unwrap()
        .finish(&g.vehicle, EndReason::SessionOver)
        .expect("debrief written");
    assert_eq!(page, dir.join("debrief.html"));
    let json = std::fs::read_to_string(dir.join("debrief.json")).unwrap();
    serde_json::from_str(&json).expect("debrief.json parses as the documented schema")
}

fn fire(g: &mut Gcs) -> u8 {
    g.command_id(FIRE, [0.0; 7], 0)
}

fn arm_launcher(g: &mut Gcs) -> u8 {
    g.command_id(ARM_LAUNCHER, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], 0)
}

/// Take off, to the launch point, arm the launcher and fire: the camera's view as the round
/// left (before the step that flies it).
fn fire_by_the_book(g: &mut Gcs) -> Snapshot {
    take_off(g, 32.0);
    to_the_launch_point(g);
    assert_eq!(arm_launcher(g), ACCEPTED);
    g.run(1.0);
    assert_eq!(fire(g), ACCEPTED);
    camera_view::snapshot(&g.vehicle)
}

fn new_dir() -> (tempfile::TempDir, PathBuf) {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("session");
    (root, dir)
}

#[test]
fn the_paper_task_flown_by_the_book_scores_100_with_its_shot_and_wind_event() {
    let (_root, dir) = new_dir();
    let mut g = recorded(&dir, task("paper"));
    fire_by_the_book(&mut g);
    g.run(3.0);
    let d = land_and_finish(&mut g, &dir);

    let score = d.score.as_ref().expect("a training task is scored");
    assert_eq!(score.points, 100.0, "{:?}", score.deductions);
    assert!(d.violations.is_empty(), "{:?}", d.violations);
    assert_eq!(d.shots.len(), 1);
    let shot = &d.shots[0];
    assert_eq!(shot.result, "through_window");
    // Inside the 1.2 m × 1.0 m window, in a 3 m/s crosswind.
    assert!(shot.miss_m.unwrap() < 0.5, "miss {:?}", shot.miss_m);
    assert!(shot.speed_mps < 0.5 && shot.tilt_deg < 10.0, "{shot:?}");
    assert!(shot.from_launch_point_m.unwrap() < 0.5, "{shot:?}");
    let (right, up) = (shot.impact_right_m.unwrap(), shot.impact_up_m.unwrap());
    assert!((right.hypot(up) - shot.miss_m.unwrap()).abs() < 1e-6);
    // The scheduled crosswind, 5 s after the vehicle reached the launch point.
    let wind: Vec<_> = d.events.iter().filter(|e| e.kind == "instructor").collect();
    assert_eq!(wind.len(), 1, "{:?}", d.events);
    assert_eq!(wind[0].set.get("SIM_WIND_SPD"), Some(&3.0));
    assert!(wind[0].text.contains("crosswind"), "{}", wind[0].text);
    let reached = d
        .timeline
        .iter()
        .find(|e| e.kind == "fire")
        .map(|e| e.t_s)
        .unwrap();
    assert!(wind[0].t_s < reached, "the wind rose before the shot");
    // The timeline in order: mode, arming, take-off, launcher, fire, LAND, landing, disarm.
    let kinds: Vec<&str> = d.timeline.iter().map(|e| e.kind.word()).collect();
    for k in [
        "mode",
        "armed",
        "airborne",
        "launcher_armed",
        "fire",
        "landed",
        "disarmed",
    ] {
        assert!(kinds.contains(&k), "{k} missing from {kinds:?}");
    }
    assert!(d.timeline.windows(2).all(|w| w[0].t_s <= w[1].t_s));
    assert_eq!(d.session.end, "session_over");
    assert_eq!(d.session.task.as_ref().unwrap().name, "paper");
    assert!(d.session.duration_s > 30.0 && d.session.duration_s < 240.0);
    // flight.csv at 100 Hz of simulated time.
    let csv = std::fs::read_to_string(dir.join("flight.csv")).unwrap();
    let rows = csv.lines().count() - 1;
    let expected = (d.session.duration_s * 100.0) as usize;
    assert!(
        rows.abs_diff(expected) <= 2,
        "{rows} rows for {} s",
        d.session.duration_s
    );
    assert_eq!(
        csv.lines().next().unwrap(),
        firedrone_sitl::sim::COLUMNS.join(",")
    );

    // `firedrone-sitl debrief DIR` gives the same debrief from the files.
    let json_before = std::fs::read_to_string(dir.join("debrief.json")).unwrap();
    let rebuilt = record::rebuild(&dir).unwrap();
    assert_eq!(rebuilt, d);
    assert_eq!(
        std::fs::read_to_string(dir.join("debrief.json")).unwrap(),
        json_before
    );

    // A folder with the tlog alone (as from MAVProxy) gives what the telemetry gives.
    let alone = dir.with_file_name("tlog-only");
    std::fs::create_dir_all(&alone).unwrap();
    std::fs::copy(dir.join("flight.tlog"), alone.join("flight.tlog")).unwrap();
    let t = record::rebuild(&alone).unwrap();
    assert_eq!(t.session.sources, vec!["flight.tlog".to_string()]);
    assert!(t.score.is_none(), "no task in a tlog");
    assert_eq!(t.shots.len(), 1);
    assert_eq!(t.shots[0].result, "through_window");
    assert!((t.shots[0].miss_m.unwrap() - shot.miss_m.unwrap()).abs() < 0.01);
    let modes: Vec<&str> = t
        .timeline
        .iter()
        .filter(|e| e.kind == "mode")
        .map(|e| e.text.as_str())
        .collect();
    assert_eq!(
        modes,
        vec!["STABILIZE", "GUIDED", "LAND"],
        "{:?}",
        t.timeline
    );
    let journal_modes: Vec<&str> = d
        .timeline
        .iter()
        .filter(|e| e.kind == "mode")
        .map(|e| e.text.as_str())
        .collect();
    assert_eq!(modes, journal_modes, "the tlog and the journal agree");
    assert!((t.session.duration_s - d.session.duration_s).abs() < 1.0);
    assert!(alone.join("debrief.html").exists());
}

#[test]
fn a_recorded_launch_keeps_its_frame_and_the_debrief_page_embeds_it() {
    use base64::Engine as _;
    let (_root, dir) = new_dir();
    let mut g = recorded(&dir, task("paper"));
    let at_launch = fire_by_the_book(&mut g);
    g.run(0.5);
    // Written at the launch (by a thread of the recorder's), before the session ends.
    let frame = dir.join("launch-1.png");
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    while !frame.exists() && std::time::Instant::now() < deadline {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let png = std::fs::read(&frame).expect("launch-1.png written");
    assert!(!dir.join("launch-2.png").exists());
    let decoder = png::Decoder::new(std::io::Cursor::new(&png));
    let mut reader = decoder.read_info().expect("a valid PNG");
    let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut rgb).expect("its pixels decode");
    assert_eq!((info.width, info.height), (640, 360));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    // The window's centre, projected by the camera as it was at the launch, is on fire: most
    // of a 9 × 9 patch around it (the HUD's reticle may cross it).
    let camera = g.vehicle.config().camera;
    let renderer = Renderer::new(&g.vehicle.site().unwrap(), camera).unwrap();
    let centre = renderer
        .pinhole(&at_launch)
        .project(&g.vehicle.facade().unwrap().window_centre)
        .expect("the window in view");
    let pixel = |x: i64, y: i64| {
        let i = 3 * (y as usize * info.width as usize + x as usize);
        [rgb[i], rgb[i + 1], rgb[i + 2]]
    };
    let (cx, cy) = (centre.x as i64, centre.y as i64);
    assert!(
        (0..640).contains(&cx) && (0..360).contains(&cy),
        "{centre:?}"
    );
    let burning = (-4..=4)
        .flat_map(|dx| (-4..=4).map(move |dy| (cx + dx, cy + dy)))
        .filter(|&(x, y)| is_fire_colour(pixel(x, y)))
        .count();
    assert!(
        burning >= 60,
        "{burning} of 81 fire-coloured around {centre:?}"
    );

    let d = land_and_finish(&mut g, &dir);
    assert_eq!(d.shots.len(), 1);
    assert_eq!(d.shots[0].launch_frame.as_deref(), Some("launch-1.png"));
    let page = std::fs::read_to_string(dir.join("debrief.html")).unwrap();
    let uri = format!(
        "src=\"data:image/png;base64,{}\"",
        base64::engine::general_purpose::STANDARD.encode(&png)
    );
    assert_eq!(
        page.matches(&uri).count(),
        1,
        "shot 1's frame embedded once"
    );
    let figure = page
        .find("id=\"launch-frame-1\"")
        .expect("shot 1's frame figure");
    let shots = page.find("id=\"shots\"").unwrap();
    assert!(figure > shots && page[figure..].starts_with("id=\"launch-frame-1\"><img src=\"data:"));
    // A rebuild finds the same frame.
    assert_eq!(record::rebuild(&dir).unwrap(), d);
}

#[test]
fn a_session_that_breaks_two_rules_loses_their_points() {
    let (_root, dir) = new_dir();
    let mut g = recorded(&dir, task("paper"));
    // Rule 1: the launcher armed on the way up, 20 m below the launch point (20 points).
    climb_past(&mut g, 32.0, 10.0);
    assert_eq!(arm_launcher(&mut g), ACCEPTED);
    // Rule 2: fire while climbing: refused by the speed interlock (10 points).
    assert_eq!(fire(&mut g), DENIED);
    to_the_launch_point(&mut g);
    assert_eq!(fire(&mut g), ACCEPTED);
    g.run(3.0);
    let d = land_and_finish(&mut g, &dir);

    let score = d.score.as_ref().unwrap();
    assert_eq!(score.points, 70.0, "{:?}", score.deductions);
    let rules: Vec<(&str, u32, f64)> = score
        .deductions
        .iter()
        .map(|x| (x.rule.as_str(), x.count, x.points))
        .collect();
    assert_eq!(
        rules,
        vec![("launcher_armed_away", 1, 20.0), ("fire_refused", 1, 10.0)]
    );
    let away = d
        .violations
        .iter()
        .find(|v| v.rule == "launcher_armed_away")
        .unwrap();
    assert!(away.text.contains("from the launch point"), "{}", away.text);
    let refused = d
        .timeline
        .iter()
        .find(|e| e.kind == "fire_refused")
        .unwrap();
    assert!(refused.text.contains("LNCH_MAX_SPD"), "{}", refused.text);
    assert!(score.deductions[1].reason.contains("LNCH_MAX_SPD"));
    assert_eq!(d.shots.len(), 1);
    assert_eq!(d.shots[0].result, "through_window");
}

#[test]
fn the_instructors_live_sim_changes_are_events_and_the_sessions_own_are_not_repeated() {
    let (_root, dir) = new_dir();
    let mut g = recorded(&dir, task("paper-windy-gps-loss"));
    g.run(0.5);
    // Live, from a GCS: SIM_WIND_DIR (an instructor event), and a non-SIM parameter (not one).
    assert!(g.set_param("SIM_WIND_DIR", 90.0));
    assert!(g.set_param("WPNAV_SPEED", 400.0));
    assert!(g.set_param("SIM_GPS1_ENABLE", 1.0)); // unchanged: nothing to log
    g.run(0.5);
    g.recorder
        .take()
        .unwrap()
        .finish(&g.vehicle, EndReason::Signal)
        .unwrap();
    let d = record::rebuild(&dir).unwrap();
    let scheduled: Vec<_> = d.events.iter().filter(|e| e.kind == "instructor").collect();
    assert_eq!(
        scheduled.len(),
        1,
        "only the at_s = 0 event is due: {:?}",
        d.events
    );
    assert_eq!(scheduled[0].set.get("SIM_WIND_SPD"), Some(&6.0));
    let live: Vec<_> = d
        .events
        .iter()
        .filter(|e| e.kind == "instructor_live")
        .collect();
    assert_eq!(live.len(), 1, "{live:?}");
    assert_eq!(live[0].text, "SIM_WIND_DIR = 90");
    assert!((live[0].t_s - 0.5).abs() < 0.05, "{}", live[0].t_s);
    assert_eq!(d.session.end, "signal");
    // The session never flew: no shot, the not_fired rule is judged at the end.
    assert_eq!(d.score.as_ref().unwrap().points, 40.0);
}

#[test]
fn a_recording_never_overwrites_a_folder_that_has_anything_in_it() {
    let (_root, dir) = new_dir();
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("flight.tlog"), b"an earlier session").unwrap();
    let mut g = Gcs::real_world();
    let err = Recorder::create(&dir, None, &mut g.vehicle, TlogClock::Wall)
        .err()
        .expect("refused");
    assert!(
        err.contains("not empty") && err.contains("session"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(dir.join("flight.tlog")).unwrap(),
        b"an earlier session"
    );
    // An empty folder is fine.
    let empty = dir.with_file_name("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert!(Recorder::create(&empty, None, &mut g.vehicle, TlogClock::Wall).is_ok());
}

#[test]
fn the_tlog_holds_every_frame_both_ways_with_non_decreasing_stamps() {
    let (_root, dir) = new_dir();
    let mut g = recorded(&dir, task("paper"));
    g.run(1.0);
    assert_eq!(g.set_mode(GUIDED), MavResult::MAV_RESULT_ACCEPTED);
    g.run(1.0);
    let rec = g.recorder.take().unwrap();
    rec.finish(&g.vehicle, EndReason::Signal).unwrap();
    let bytes = std::fs::read(dir.join("flight.tlog")).unwrap();
    let (mut at, mut last, mut from_gcs, mut from_vehicle) = (0, 0u64, 0, 0);
    while at + 8 < bytes.len() {
        let stamp = u64::from_be_bytes(bytes[at..at + 8].try_into().unwrap());
        assert!(stamp >= last, "stamp {stamp} after {last}");
        last = stamp;
        let frames = firedrone_sitl::mavlink::codec::split_datagram(&bytes[at + 8..]);
        let f = frames.first().expect("a frame after every stamp");
        match f.system_id {
            255 => from_gcs += 1,
            1 => from_vehicle += 1,
            other => panic!("frame from system {other}"),
        }
        at += 8 + f.raw.len();
    }
    assert_eq!(at, bytes.len(), "the tlog ends on a frame");
    assert!(
        from_gcs >= 1 && from_vehicle > 20,
        "{from_gcs} in, {from_vehicle} out"
    );
    // Simulated clock: 2 s of session, stamps 2 s apart at most.
    let first = u64::from_be_bytes(bytes[..8].try_into().unwrap());
    assert!(
        last - first <= 2_000_000 && last - first > 1_800_000,
        "{}",
        last - first
    );
}

#[test]
fn the_binary_refuses_a_bad_training_file_naming_file_key_and_value_and_starts_nothing() {
    let root = tempfile::tempdir().unwrap();
    let bad = root.path().join("bad.toml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/params/training/paper.toml"
    ))
    .unwrap()
    .replace("penalty = 40", "penalty = 400");
    std::fs::write(&bad, text).unwrap();
    let dir = root.path().join("session");
    let out = common::sitl::run_command(root.path())
        .arg("--training")
        .arg(&bad)
        .arg("--record")
        .arg(&dir)
        .arg("--listen=tcp:127.0.0.1:0")
        .arg("--out=none")
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&bad.display().to_string())
            && err.contains("`rules[2].penalty` = 400")
            && err.contains("0–100"),
        "{err}"
    );
    assert!(!dir.exists(), "nothing starts: no session folder");
    // An unknown task name lists the shipped ones.
    let out = common::sitl::run_command(root.path())
        .args(["--training", "no-such-task", "--out=none"])
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("paper, paper-windy-gps-loss"), "{err}");
}

/// The binary recording into `root/session`, with a UDP client on its listening port.
fn recording_binary(extra: &[&str]) -> (tempfile::TempDir, PathBuf, common::sitl::Sitl, UdpSocket) {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("session");
    let port = common::sitl::free_port();
    let child = common::sitl::run_command(root.path())
        .args(extra)
        .arg("--record")
        .arg(&dir)
        .arg(format!("--listen=udp:127.0.0.1:{port}"))
        .arg("--out=none")
        .spawn()
        .unwrap();
    let client = UdpSocket::bind("127.0.0.1:0").unwrap();
    client.connect(("127.0.0.1", port)).unwrap();
    (root, dir, common::sitl::Sitl(child), client)
}

/// Sends `msg` until the vehicle answers with what `pred` accepts (the first may arrive
/// before it listens).
fn until_answered(client: &UdpSocket, msg: MavMessage, pred: impl Fn(&MavMessage) -> bool) -> bool {
    let frame = firedrone_sitl::mavlink::codec::encode(255, 190, 0, &msg);
    (0..40).any(|_| {
        let _ = client.send(&frame);
        common::sitl::udp_wait(client, Duration::from_millis(300), &pred)
    })
}

fn debrief_of(dir: &Path) -> Debrief {
    serde_json::from_str(&std::fs::read_to_string(dir.join("debrief.json")).unwrap()).unwrap()
}

#[test]
fn sigterm_ends_a_recorded_session_cleanly_with_its_debrief() {
    let (_root, dir, mut sitl, client) = recording_binary(&["--speedup=5"]);
    let hb = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        mavtype: MavType::MAV_TYPE_GCS,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        ..Default::default()
    });
    assert!(
        until_answered(&client, hb, |m| matches!(m, MavMessage::HEARTBEAT(_))),
        "the vehicle never answered"
    );
    std::thread::sleep(Duration::from_secs(1));
    // SIGTERM, as a service manager or `kill` sends it.
    let pid = sitl.0.id().to_string();
    assert!(
        std::process::Command::new("kill")
            .args(["-TERM", &pid])
            .status()
            .unwrap()
            .success()
    );
    let status = common::sitl::exit_within(&mut sitl, 30);
    assert!(status.success(), "a clean end exits 0: {status:?}");
    let d = debrief_of(&dir);
    assert_eq!(d.session.end, "signal");
    assert!(d.score.is_none(), "no task, no score");
    // At least a wall second at 5x: 5 simulated seconds (generous bounds for a loaded machine).
    assert!(
        d.session.duration_s > 3.0 && d.session.duration_s < 120.0,
        "{}",
        d.session.duration_s
    );
    let html = std::fs::read_to_string(dir.join("debrief.html")).unwrap();
    assert!(html.contains("id=\"score\"") && html.contains("not scored"));
    // Simulated-clock stamps at 5x, from the session's wall-clock start.
    let tlog = std::fs::read(dir.join("flight.tlog")).unwrap();
    let first = u64::from_be_bytes(tlog[..8].try_into().unwrap());
    assert!(first > 1_700_000_000_000_000, "µs since the Unix epoch");
}

#[test]
fn preflight_shutdown_ends_a_recorded_session_with_its_debrief() {
    let (_root, dir, mut sitl, client) = recording_binary(&["--training=paper", "--speedup=10"]);
    let shutdown = MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
        command: MavCmd::MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN,
        param1: 2.0,
        target_system: 1,
        target_component: 1,
        ..Default::default()
    });
    let accepted = until_answered(&client, shutdown, |m| {
        matches!(m, MavMessage::COMMAND_ACK(a)
            if a.command == MavCmd::MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN
            && a.result == MavResult::MAV_RESULT_ACCEPTED)
    });
    assert!(accepted, "no accepted COMMAND_ACK");
    let status = common::sitl::exit_within(&mut sitl, 30);
    assert!(status.success(), "{status:?}");
    let d = debrief_of(&dir);
    assert_eq!(d.session.end, "shutdown");
    // The task's rules are judged: never fired.
    let score = d.score.unwrap();
    assert_eq!(score.points, 40.0, "{:?}", score.deductions);
    assert_eq!(score.deductions[0].rule, "not_fired");
}

#[test]
fn a_crash_ends_the_session_and_costs_its_penalty_once() {
    let (_root, dir) = new_dir();
    let mut g = recorded(&dir, task("paper"));
    climb_past(&mut g, 20.0, 19.0);
    // The instructor kills a motor live: the vehicle comes down, wrecked, and is disarmed.
    assert!(g.set_param("SIM_ENGINE_MUL", 0.0)); // already its default: no event
    assert!(g.set_param("SIM_ENGINE_FAIL", 1.0));
    let d = finish_when_over(&mut g, &dir, 60.0, "after a crash");
    let crashes: Vec<_> = d.violations.iter().filter(|v| v.rule == "crash").collect();
    assert_eq!(crashes.len(), 1, "{:?}", d.violations);
    let crash_entries = d.timeline.iter().filter(|e| e.kind == "crash").count();
    assert_eq!(crash_entries, 1, "{:?}", d.timeline);
    assert_eq!(d.score.unwrap().points, 0.0, "crash 100 points");
    let live: Vec<&str> = d
        .events
        .iter()
        .filter(|e| e.kind == "instructor_live")
        .map(|e| e.text.as_str())
        .collect();
    assert_eq!(live, vec!["SIM_ENGINE_FAIL = 1"]);
}

#[test]
fn a_tasks_events_are_announced_to_the_gcs_but_never_persisted() {
    let (_root, dir) = new_dir();
    let mut g = recorded(&dir, task("paper-windy-gps-loss"));
    g.run(0.5);
    // The at_s = 0 event set SIM_WIND_SPD 6: every GCS hears it.
    let values: Vec<f32> = g
        .take()
        .into_iter()
        .filter_map(|m| match m {
            MavMessage::PARAM_VALUE(p) if p.param_id.to_str().unwrap() == "SIM_WIND_SPD" => {
                Some(p.param_value)
            }
            _ => None,
        })
        .collect();
    assert_eq!(values, vec![6.0]);
    assert_eq!(g.vehicle.config().wind.speed, 6.0, "in force");
    // Persisted as before the session: nothing new to write, the next run has no wind.
    assert_eq!(g.vehicle.take_param_overlay(), None);
    // A GCS that sets it makes it the vehicle's own.
    assert!(g.set_param("SIM_WIND_SPD", 6.0));
    let (_, overlay) = g.vehicle.take_param_overlay().unwrap();
    assert!(overlay.contains("speed_mps = 6"), "{overlay}");
}

#[test]
fn a_start_that_fails_leaves_no_session_folder() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("session");
    let busy = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = busy.local_addr().unwrap().port();
    let out = common::sitl::run_command(root.path())
        .args(["--training", "paper", "--out=none"])
        .arg(format!("--listen=tcp:127.0.0.1:{port}"))
        .arg("--record")
        .arg(&dir)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!("cannot listen on tcp:127.0.0.1:{port}")),
        "{err}"
    );
    assert!(!dir.exists(), "no folder from a start that failed");
}

#[test]
fn debrief_dir_takes_what_damaged_files_still_hold() {
    let (_root, dir) = new_dir();
    let mut g = recorded(&dir, task("paper"));
    take_off(&mut g, 10.0);
    g.run(5.0);
    g.recorder
        .take()
        .unwrap()
        .finish(&g.vehicle, EndReason::Signal)
        .unwrap();
    let whole = record::rebuild(&dir).unwrap();
    // A journal cut mid-line with bytes that are not UTF-8, as a crash or a bad disk leaves it.
    let journal = std::fs::read(dir.join("session.jsonl")).unwrap();
    let mut damaged = journal[..journal.len() - 20].to_vec();
    damaged.extend_from_slice(b"\xff\xfe{\"line\":");
    std::fs::write(dir.join("session.jsonl"), &damaged).unwrap();
    // And a flight.csv with its header only: the track comes from the tlog instead.
    std::fs::write(
        dir.join("flight.csv"),
        firedrone_sitl::sim::COLUMNS.join(",") + "\n",
    )
    .unwrap();
    let d = record::rebuild(&dir).unwrap();
    assert_eq!(d.session.end, "incomplete", "the end line was cut off");
    assert_eq!(d.timeline, whole.timeline, "every whole line is kept");
    assert_eq!(
        d.session.sources,
        vec!["session.jsonl".to_string(), "flight.tlog".to_string()]
    );
    let html = std::fs::read_to_string(dir.join("debrief.html")).unwrap();
    assert!(html.contains("id=\"track\""));
}
