//! The vehicle's start as a newcomer meets it, through the binary: the banner on stdout (plain
//! text in a pipe, logs on stderr without colour codes), what a state folder gave back and a
//! stored signing key said loudly, `--wipe` forgetting the key, a parameter that cannot be
//! saved told to the GCS, a training session's end that leaves the vehicle running, and option
//! errors that name the option and the field.

mod common;

use std::io::{BufRead, BufReader, Read};
use std::net::UdpSocket;
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use common::gcs::Gcs;
use common::sitl::{Sitl, exit_within, free_port, is_version_ack, run_command, udp_wait};
use firedrone_sitl::mavlink::codec::{encode, split_datagram};
use firedrone_sitl::mavlink::dialect::*;

/// The binary started with stdout (and stderr) piped, its stdout lines arriving on a channel.
struct Started {
    sitl: Sitl,
    stdout: mpsc::Receiver<String>,
    stderr: Option<std::thread::JoinHandle<String>>,
}

fn start(mut command: Command) -> Started {
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary starts");
    let out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let (tx, stdout) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(out).lines() {
            let Ok(line) = line else { break };
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    // Drained as it comes, so that a chatty log never blocks the vehicle.
    let stderr = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = err.read_to_string(&mut text);
        text
    });
    Started {
        sitl: Sitl(child),
        stdout,
        stderr: Some(stderr),
    }
}

impl Started {
    /// Stdout lines up to and including the first that `last` accepts.
    fn lines_until(&self, timeout_s: u64, last: impl Fn(&str) -> bool) -> Vec<String> {
        let end = Instant::now() + Duration::from_secs(timeout_s);
        let mut lines = Vec::new();
        loop {
            let left = end.saturating_duration_since(Instant::now());
            match self.stdout.recv_timeout(left) {
                Ok(line) => {
                    let done = last(&line);
                    lines.push(line);
                    if done {
                        return lines;
                    }
                }
                Err(_) => panic!("no such line within {timeout_s} s; stdout so far: {lines:#?}"),
            }
        }
    }

    /// The banner: stdout up to its `speedup` line.
    fn banner(&self) -> Vec<String> {
        self.lines_until(60, |l| l.starts_with("speedup "))
    }

    /// Ends the process with SIGTERM; its exit status and all it wrote on stderr.
    fn terminate(mut self) -> (std::process::ExitStatus, String) {
        let pid = self.sitl.0.id().to_string();
        assert!(
            Command::new("kill")
                .args(["-TERM", &pid])
                .status()
                .unwrap()
                .success()
        );
        let status = exit_within(&mut self.sitl, 30);
        let stderr = self.stderr.take().unwrap().join().unwrap();
        (status, stderr)
    }
}

fn version_line() -> String {
    format!(
        "firedrone-sitl {}: ArduCopter-compatible MAVLink 2 vehicle, system id 1",
        env!("CARGO_PKG_VERSION")
    )
}

/// The port of the banner's `MAVLink listens on udp:127.0.0.1:PORT` line.
fn udp_listen_port(banner: &[String]) -> u16 {
    let line = banner
        .iter()
        .find(|l| l.starts_with("MAVLink listens on udp:127.0.0.1:"))
        .unwrap_or_else(|| panic!("no UDP listen line: {banner:#?}"));
    let port = line.rsplit(':').next().unwrap();
    port.parse().unwrap_or_else(|_| panic!("{line}"))
}

/// A UDP client of the vehicle's listening port.
fn client(port: u16) -> UdpSocket {
    let c = UdpSocket::bind("127.0.0.1:0").unwrap();
    c.connect(("127.0.0.1", port)).unwrap();
    c
}

fn command(command: MavCmd, p: [f32; 7]) -> MavMessage {
    MavMessage::COMMAND_LONG(common::gcs::command_long(command, p))
}

/// Sends `msg` (unsigned) until the vehicle answers with what `pred` accepts, for up to
/// `seconds`.
fn until_answered(
    c: &UdpSocket,
    msg: &MavMessage,
    seconds: u64,
    pred: impl Fn(&MavMessage) -> bool,
) -> bool {
    let frame = encode(255, 190, 0, msg);
    let end = Instant::now() + Duration::from_secs(seconds);
    while Instant::now() < end {
        let _ = c.send(&frame);
        if udp_wait(c, Duration::from_millis(300), &pred) {
            return true;
        }
    }
    false
}

fn accepted(cmd: MavCmd) -> impl Fn(&MavMessage) -> bool {
    move |m| {
        matches!(m, MavMessage::COMMAND_ACK(a)
            if a.command == cmd && a.result == MavResult::MAV_RESULT_ACCEPTED)
    }
}

fn version_request() -> MavMessage {
    command(
        MavCmd::MAV_CMD_REQUEST_MESSAGE,
        [
            148.0, /* AUTOPILOT_VERSION */
            0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ],
    )
}

#[test]
fn a_start_prints_its_banner_on_stdout_as_plain_text_and_logs_without_colour() {
    let state = tempfile::tempdir().unwrap();
    let out_port = free_port();
    let mut cmd = run_command(state.path());
    cmd.args(["--listen=udp:127.0.0.1:0", "--wipe"])
        .arg(format!("--out=udp:127.0.0.1:{out_port}"))
        .env("RUST_LOG", "info")
        .env_remove("NO_COLOR");
    let started = start(cmd);
    let banner = started.banner();
    assert_eq!(banner[0], version_line());
    assert_eq!(
        banner[1],
        format!("MAVLink sends to   udp:127.0.0.1:{out_port}")
    );
    // Port 0 is shown as the port the system chose: the one a GCS connects to.
    let port = udp_listen_port(&banner);
    assert_ne!(port, 0);
    assert_eq!(
        banner[2],
        format!("MAVLink listens on udp:127.0.0.1:{port}")
    );
    assert_eq!(
        banner[3],
        format!(
            "state folder       {} (wiped by --wipe: nothing restored)",
            state.path().display()
        )
    );
    assert!(banner[4].starts_with("home               -35.363261, 149.16523, 584 m"));
    assert_eq!(banner[6], "speedup            1 (real time)");
    assert!(banner.iter().all(|l| !l.contains(SIGNING)), "{banner:#?}");
    // The vehicle the banner describes answers on the port it names.
    assert!(until_answered(
        &client(port),
        &version_request(),
        20,
        is_version_ack
    ));
    for line in &banner {
        assert!(!line.contains('\x1b'), "a colour code on stdout: {line:?}");
    }
    let (status, stderr) = started.terminate();
    assert!(status.success(), "{status:?}");
    assert!(stderr.contains("listening on udp:127.0.0.1:"), "{stderr}");
    assert!(
        !stderr.contains('\x1b'),
        "a colour code in a redirected log: {stderr}"
    );
}

const SIGNING: &str = "SIGNING ACTIVE";

#[test]
fn restored_parameters_and_a_stored_key_are_said_and_wipe_forgets_the_key() {
    let state = tempfile::tempdir().unwrap();
    // What an earlier session left: `param set LNCH_ROUNDS 2`, a live SIM_WIND_SPD 7.
    let params = state.path().join("params.toml");
    std::fs::write(
        &params,
        "[launcher]\nrounds = 2.0\n\n[wind]\nspeed_mps = 7.0\n",
    )
    .unwrap();
    let key = state.path().join("crew-key.txt");
    std::fs::write(&key, "a passphrase for the crew\n").unwrap();
    let stored_key = state.path().join("signing.toml");
    let run = |extra: &[&str]| {
        let mut cmd = run_command(state.path());
        cmd.args(["--listen=udp:127.0.0.1:0", "--out=none"])
            .args(extra);
        start(cmd)
    };

    // 1. A key given: said, and stored for later runs.
    let first = run(&["--signing-key", key.to_str().unwrap()]);
    let banner = first.banner();
    let listed = [
        "  parameters       2 differ from the defaults (params.toml):",
        // In the registry's order (the parameter table's).
        "    SIM_WIND_SPD = 7",
        "    LNCH_ROUNDS = 2",
    ];
    assert_eq!(
        banner[2],
        format!(
            "state folder       {} (restored: --wipe forgets it)",
            state.path().display()
        )
    );
    assert_eq!(banner[3..6], listed, "{banner:#?}");
    assert_eq!(
        banner[6],
        format!(
            "SIGNING ACTIVE: unsigned commands are dropped (key from --signing-key {}; --wipe or \
             a zero key turns it off)",
            key.display()
        )
    );
    let end = Instant::now() + Duration::from_secs(20);
    while !stored_key.exists() {
        assert!(Instant::now() < end, "the key was never stored");
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(first.terminate().0.success());

    // 2. A plain start in that folder: the stored key is in force, and the banner says so.
    let second = run(&[]);
    let banner = second.banner();
    assert_eq!(banner[3..6], listed, "{banner:#?}");
    assert_eq!(banner[6], "  signing key      signing.toml");
    assert_eq!(
        banner[7],
        format!(
            "SIGNING ACTIVE: unsigned commands are dropped (key from {}, stored by an earlier \
             run; --wipe or a zero key turns it off)",
            stored_key.display()
        )
    );
    assert_eq!(banner.iter().filter(|l| l.contains(SIGNING)).count(), 1);
    let port = udp_listen_port(&banner);
    assert!(
        !until_answered(&client(port), &version_request(), 2, is_version_ack),
        "an unsigned command was answered by a keyed vehicle"
    );
    assert!(second.terminate().0.success());

    // 3. --wipe forgets the parameters, the mission and the key: unsigned commands work again.
    let third = run(&["--wipe"]);
    let banner = third.banner();
    assert_eq!(
        banner[2],
        format!(
            "state folder       {} (wiped by --wipe: nothing restored)",
            state.path().display()
        )
    );
    assert!(banner[3].starts_with("home "), "{banner:#?}");
    assert!(banner.iter().all(|l| !l.contains(SIGNING)), "{banner:#?}");
    assert!(!stored_key.exists());
    let port = udp_listen_port(&banner);
    assert!(until_answered(
        &client(port),
        &version_request(),
        20,
        is_version_ack
    ));
    assert!(third.terminate().0.success());
    assert!(
        key.exists(),
        "the key file given is the user's, never wiped"
    );
}

/// Flies the paper task's session to its end (take off to 3 m, land) through the binary;
/// returns the process, its client and the session folder's STATUSTEXT at the end.
fn fly_a_session(extra: &[&str]) -> (tempfile::TempDir, Started, UdpSocket, String) {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("session");
    let mut cmd = run_command(&root.path().join("state"));
    cmd.args(["--training=paper", "--speedup=20"])
        .args(["--listen=udp:127.0.0.1:0", "--out=none", "--wipe"])
        .arg("--record")
        .arg(&dir)
        .args(extra);
    let started = start(cmd);
    let banner = started.lines_until(60, |l| l.starts_with("recording "));
    let c = client(udp_listen_port(&banner));
    let position_at_10_hz = command(
        MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
        [
            33.0, /* GLOBAL_POSITION_INT */
            100_000.0, 0., 0., 0., 0., 0.,
        ],
    );
    assert!(until_answered(
        &c,
        &position_at_10_hz,
        20,
        accepted(MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL)
    ));
    let guided = command(MavCmd::MAV_CMD_DO_SET_MODE, [1.0, 4.0, 0., 0., 0., 0., 0.]);
    assert!(until_answered(
        &c,
        &guided,
        20,
        accepted(MavCmd::MAV_CMD_DO_SET_MODE)
    ));
    // Armable once the GPS has its fix.
    let arm = command(
        MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        [1.0, 0., 0., 0., 0., 0., 0.],
    );
    assert!(
        until_answered(&c, &arm, 30, accepted(MavCmd::MAV_CMD_COMPONENT_ARM_DISARM)),
        "never armed"
    );
    let takeoff = command(MavCmd::MAV_CMD_NAV_TAKEOFF, [0., 0., 0., 0., 0., 0., 3.0]);
    assert!(until_answered(
        &c,
        &takeoff,
        10,
        accepted(MavCmd::MAV_CMD_NAV_TAKEOFF)
    ));
    assert!(
        udp_wait(&c, Duration::from_secs(30), |m| {
            matches!(m, MavMessage::GLOBAL_POSITION_INT(p) if p.relative_alt > 2_000)
        }),
        "never above 2 m"
    );
    let land = command(MavCmd::MAV_CMD_DO_SET_MODE, [1.0, 9.0, 0., 0., 0., 0., 0.]);
    assert!(until_answered(
        &c,
        &land,
        10,
        accepted(MavCmd::MAV_CMD_DO_SET_MODE)
    ));
    // Landed and disarmed: the session is over.
    let over = statustext_within(&c, 60, |t| t.starts_with("Training session over"))
        .expect("the session never ended");
    (root, started, c, over)
}

/// The first STATUSTEXT (chunks joined) that `pred` accepts within `seconds`.
fn statustext_within(c: &UdpSocket, seconds: u64, pred: impl Fn(&str) -> bool) -> Option<String> {
    let end = Instant::now() + Duration::from_secs(seconds);
    let mut texts = Vec::new();
    let mut buf = [0u8; 65_536];
    c.set_read_timeout(Some(Duration::from_millis(50))).unwrap();
    while Instant::now() < end {
        if let Ok(n) = c.recv(&mut buf) {
            texts.extend(
                split_datagram(&buf[..n])
                    .into_iter()
                    .filter_map(|f| f.message)
                    .filter(|m| matches!(m, MavMessage::STATUSTEXT(_))),
            );
            if let Some(t) = Gcs::status_texts(&texts).into_iter().find(|t| pred(t)) {
                return Some(t);
            }
        }
    }
    None
}

#[test]
fn a_training_sessions_end_writes_the_debrief_and_leaves_the_vehicle_running() {
    let (root, started, c, over) = fly_a_session(&[]);
    let dir = std::path::absolute(root.path().join("session")).unwrap();
    assert_eq!(
        over,
        format!("Training session over: debrief in {}", dir.display())
    );
    assert!(dir.join("debrief.json").exists() && dir.join("debrief.html").exists());
    let console = started.lines_until(10, |l| l.starts_with("The vehicle keeps running"));
    assert_eq!(
        console[console.len() - 2],
        format!(
            "Training session over (session_over): debrief {}",
            dir.join("debrief.html").display()
        )
    );
    assert_eq!(
        console[console.len() - 1],
        "The vehicle keeps running, disarmed and no longer recorded: Ctrl-C to exit \
         (--exit-at-end exits when the session is over)"
    );
    // Still there for the GCS, seconds later, and disarmed.
    std::thread::sleep(Duration::from_secs(2));
    assert!(until_answered(&c, &version_request(), 10, is_version_ack));
    assert!(udp_wait(&c, Duration::from_secs(5), |m| {
        matches!(m, MavMessage::HEARTBEAT(h)
            if common::sitl::from_autopilot(h) && !h.base_mode.contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED))
    }));
    let written = std::fs::read(dir.join("debrief.json")).unwrap();
    let (status, _) = started.terminate();
    assert!(status.success(), "{status:?}");
    // Ctrl-C after the session leaves its debrief as it was.
    assert_eq!(std::fs::read(dir.join("debrief.json")).unwrap(), written);
}

#[test]
fn exit_at_end_exits_when_the_training_session_is_over() {
    let (root, mut started, _c, over) = fly_a_session(&["--exit-at-end"]);
    assert!(
        over.starts_with("Training session over: debrief in "),
        "{over}"
    );
    let status = exit_within(&mut started.sitl, 30);
    assert!(status.success(), "{status:?}");
    assert!(root.path().join("session/debrief.json").exists());
}

/// `firedrone-sitl ARGS` refused before anything starts: exit 2 and its stderr.
fn refused(args: &[&str]) -> String {
    let state = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"))
        .args(args)
        .arg("--state-dir")
        .arg(state.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    assert!(out.stdout.is_empty(), "no banner for a refused start");
    assert!(
        std::fs::read_dir(state.path()).unwrap().next().is_none(),
        "a refused start writes nothing"
    );
    String::from_utf8(out.stderr).unwrap()
}

#[test]
fn an_option_error_names_the_option_the_field_and_the_range() {
    let e = refused(&["--instance", "6000"]);
    assert!(
        e.contains("'6000' for '--instance <N>': must be 0–253 (system id = instance + 1"),
        "{e}"
    );
    let e = refused(&["--speedup", "-1"]);
    assert!(
        e.contains("'-1' for '--speedup <F|max>': -1 is not above 0: a speedup is a factor"),
        "{e}"
    );
    let e = refused(&["--home", "95,0,0,0"]);
    assert!(
        e.contains("--home 95,0,0,0: the latitude 95 must be -90–90 (degrees, north positive)"),
        "{e}"
    );
    let e = refused(&["--home=-35,149,584,400"]);
    assert!(
        e.contains(
            "--home -35,149,584,400: the heading 400 must be 0–360 (degrees clockwise from north)"
        ),
        "{e}"
    );
}

/// Every message the vehicle sends `c` until `done` accepts what came, sending `msg` every
/// 300 ms meanwhile; None if `seconds` pass first.
fn heard_while_sending(
    c: &UdpSocket,
    msg: &MavMessage,
    seconds: u64,
    done: impl Fn(&[MavMessage]) -> bool,
) -> Option<Vec<MavMessage>> {
    let frame = encode(255, 190, 0, msg);
    let end = Instant::now() + Duration::from_secs(seconds);
    let mut heard = Vec::new();
    let mut buf = [0u8; 65_536];
    c.set_read_timeout(Some(Duration::from_millis(20))).unwrap();
    let mut next_send = Instant::now();
    while Instant::now() < end {
        if Instant::now() >= next_send {
            let _ = c.send(&frame);
            next_send = Instant::now() + Duration::from_millis(300);
        }
        if let Ok(n) = c.recv(&mut buf) {
            heard.extend(
                split_datagram(&buf[..n])
                    .into_iter()
                    .filter_map(|f| f.message),
            );
            if done(&heard) {
                return Some(heard);
            }
        }
    }
    None
}

#[test]
fn a_parameter_that_cannot_be_saved_applies_and_the_gcs_is_told_why() {
    let root = tempfile::tempdir().unwrap();
    // A state "folder" that is a file: nothing can be saved under it.
    let blocked = root.path().join("not-a-folder");
    std::fs::write(&blocked, "").unwrap();
    let mut cmd = run_command(&blocked);
    // --speedup is this run's: it leaves nothing to save, so nothing to warn of at the start.
    cmd.args(["--listen=udp:127.0.0.1:0", "--out=none", "--speedup=2"]);
    let started = start(cmd);
    let c = client(udp_listen_port(&started.banner()));
    let wind = MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: 3.0,
        target_system: 1,
        target_component: 1,
        param_id: "SIM_WIND_SPD".into(),
        param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
    });
    let not_saved = |t: &str| t.starts_with("Not saved (parameters; in force until restart): ");
    let heard = heard_while_sending(&c, &wind, 20, |heard| {
        Gcs::status_texts(heard).iter().any(|t| not_saved(t))
    })
    .expect("no STATUSTEXT about the failed save");
    // Echoed at its new value: in force all the same.
    assert!(heard.iter().any(|m| matches!(m, MavMessage::PARAM_VALUE(p)
        if p.param_id.to_str().unwrap() == "SIM_WIND_SPD" && p.param_value == 3.0)));
    let texts = Gcs::status_texts(&heard);
    let told: Vec<&String> = texts.iter().filter(|t| not_saved(t)).collect();
    assert_eq!(told.len(), 1, "{texts:?}");
    assert!(
        told[0].contains("not-a-folder/params.toml: "),
        "names the file and the reason: {}",
        told[0]
    );
    assert!(started.terminate().0.success());
}
