//! `firedrone-sitl physics` over a real UDP socket, as ArduCopter drives it: the test-side
//! ArduPilot (tests/common/ardupilot.rs, written from SIM_JSON.cpp) sends 16- and 32-channel
//! servo packets to the binary and reads its replies as ArduPilot's parser does. Checked: the
//! replies' fields and numbers (timestamps, the start point, heading, the rangefinder, the
//! specific force in a hover), a re-sent frame, garbage and a second sender left unanswered,
//! a restarted ArduPilot on a new port starting the world again, a launch on outputs 9 and 10
//! printed and written to shots.jsonl, and the recorded session (journal, flight.csv,
//! debrief) after SIGTERM.

#[allow(dead_code)]
#[path = "common/ardupilot.rs"]
mod ardupilot;
mod common;

use std::net::{SocketAddr, UdpSocket};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use ardupilot::{ArduPilot, State};
use common::repo_path;
use common::sitl::Sitl;
use firedrone_sitl::ardupilot_json::esc_pwm;

/// A reply comes back well within this on a loaded machine; silence past it means none.
const REPLY_WAIT: Duration = Duration::from_secs(5);
/// How long the test waits to be sure nothing is answered.
const NO_REPLY_WAIT: Duration = Duration::from_millis(300);

/// A loopback UDP port that was free a moment ago.
fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// An ArduPilot on a socket of its own, as `arducopter --model JSON:127.0.0.1` has.
struct Client {
    ap: ArduPilot,
    socket: UdpSocket,
    physics: SocketAddr,
    /// The last reply's bytes.
    last: Vec<u8>,
}

impl Client {
    fn new(physics: SocketAddr) -> Self {
        let socket = UdpSocket::bind("127.0.0.1:0").unwrap();
        Client {
            ap: ArduPilot::new(),
            socket,
            physics,
            last: Vec::new(),
        }
    }

    /// The next datagram from the physics within `wait`, or None.
    fn reply_within(&self, wait: Duration) -> Option<Vec<u8>> {
        self.socket.set_read_timeout(Some(wait)).unwrap();
        let mut buf = [0u8; 4096];
        match self.socket.recv_from(&mut buf) {
            Ok((n, from)) => {
                assert_eq!(from, self.physics, "replies come from the port we sent to");
                Some(buf[..n].to_vec())
            }
            Err(_) => None,
        }
    }

    /// One frame: the packet sent, its reply read as ArduPilot reads it (the frame counts).
    fn exchange(&mut self) -> State {
        self.socket
            .send_to(&self.ap.packet(), self.physics)
            .unwrap();
        let reply = self
            .reply_within(REPLY_WAIT)
            .unwrap_or_else(|| panic!("no reply to frame {}", self.ap.frame_count));
        let state = self
            .ap
            .receive(&reply)
            .unwrap_or_else(|| panic!("reply not accepted: {}", String::from_utf8_lossy(&reply)));
        self.last = reply;
        state
    }

    /// `bytes` sent; asserts no datagram comes back.
    fn unanswered(&self, bytes: &[u8], what: &str) {
        self.socket.send_to(bytes, self.physics).unwrap();
        assert_eq!(
            self.reply_within(NO_REPLY_WAIT),
            None,
            "{what} was answered"
        );
    }
}

/// A site whose start is the launch point, 32 m up, facing the window 3 m to the west (paper
/// frame: x north, y west, z up; yaw 90° faces +y), so a shot fired at once is scored.
fn write_scenario(dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("hover-at-window.toml");
    let text = format!(
        "name = \"hover-at-window\"\n\
         params = [\"{}\"]\n\
         max_duration_s = 60.0\n\
         start = {{ x_m = 0.0, y_m = 0.0, z_m = 32.0, yaw_deg = 90.0 }}\n\
         launch_point = {{ x_m = 0.0, y_m = 0.0, z_m = 32.0 }}\n\
         target = {{ x_m = 0.0, y_m = 3.0, z_m = 32.0 }}\n\
         window = {{ width_m = 1.2, height_m = 1.0 }}\n\
         steps = []\n",
        repo_path("params/firedrone.toml").display()
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// The hover PWM of the paper's vehicle (the parameters the binary was started with).
fn hover_pwm() -> u16 {
    let c = common::published();
    let omega_h = c.airframe.hover_omega(c.environment.gravity);
    esc_pwm(omega_h / c.airframe.omega_max).round() as u16
}

fn timestamp_us(s: &State) -> u64 {
    (s.timestamp_s * 1e6).round() as u64
}

fn json_lines(path: &std::path::Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn arducopter_over_udp_flies_fires_and_restarts() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write_scenario(dir.path());
    let session = dir.path().join("session");
    let stderr_path = dir.path().join("stderr.txt");
    let port = free_udp_port();
    let physics: SocketAddr = ([127, 0, 0, 1], port).into();
    let mut command = Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"));
    command
        .arg("physics")
        .arg("--listen")
        .arg(format!("udp:{physics}"))
        .arg("--base-params")
        .arg(repo_path("params/firedrone.toml"))
        .arg("--params")
        .arg(repo_path("params/paper-exact.toml"))
        .arg("--scenario")
        .arg(&scenario)
        .arg("--record")
        .arg(&session)
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&stderr_path).unwrap());
    let mut sitl = Sitl(command.spawn().unwrap());
    // Packets sent before the port is bound are lost: wait for the binary to say it listens.
    let end = Instant::now() + Duration::from_secs(60);
    while !std::fs::read_to_string(&stderr_path)
        .unwrap()
        .contains("listening on udp:")
    {
        assert!(sitl.0.try_wait().unwrap().is_none(), "physics exited");
        assert!(Instant::now() < end, "physics never listened");
        std::thread::sleep(Duration::from_millis(20));
    }

    // Frame 0, disarmed (every output 1000 µs): the start point, facing the window.
    let mut ap = Client::new(physics);
    let first = ap.exchange();
    assert_eq!(timestamp_us(&first), 2500, "1/400 s per frame");
    let [n, e, d] = first.position;
    assert!(
        n.abs() < 1e-3 && e.abs() < 1e-3 && (d + 32.0).abs() < 1e-3,
        "{:?}",
        first.position
    );
    assert!(
        (first.yaw() + std::f64::consts::FRAC_PI_2).abs() < 1e-6,
        "heading west"
    );
    let range = first.rng_1.expect("rng_1 sent");
    assert!((range - 3.0).abs() < 0.01, "the facade 3 m ahead: {range}");

    // Hover PWM on the four motors: timestamps advance by exactly 1/400 s a frame and, once
    // the rotors have spun up, the IMU feels the thrust holding the weight.
    ap.ap.pwm[..4].fill(hover_pwm());
    let mut state = first;
    for _ in 0..199 {
        let before = timestamp_us(&state);
        state = ap.exchange();
        assert_eq!(timestamp_us(&state) - before, 2500);
    }
    assert_eq!(timestamp_us(&state), 200 * 2500);
    assert!(
        (state.accel_body[2] + 9.81).abs() < 0.3,
        "specific force in a hover: {:?}",
        state.accel_body
    );
    // The rotors start stopped (a start in the air is the test's shortcut): it sinks about
    // 0.2 m while they spin up, then holds.
    assert!(
        (state.position[2] + 32.0).abs() < 0.5,
        "{:?}",
        state.position
    );

    // A re-sent frame (same count): the same bytes again, the world not stepped.
    let repeated = ap.last.clone();
    ap.ap.frame_count -= 1;
    let again = ap.exchange();
    assert_eq!(ap.last, repeated);
    assert_eq!(timestamp_us(&again), timestamp_us(&state));

    // Garbage, a short packet and a wrong magic are ignored, never answered.
    ap.unanswered(b"hello, physics", "text");
    ap.unanswered(&ap.ap.packet()[..39], "a cut packet");
    let mut wrong_magic = ap.ap.packet();
    wrong_magic[0] ^= 0xff;
    ap.unanswered(&wrong_magic, "a wrong magic");

    // The 32-channel packet (SERVO_32_ENABLE) is served the same way.
    ap.ap.channels = 32;
    let wide = ap.exchange();
    assert_eq!(timestamp_us(&wide), 201 * 2500);

    // Launcher: output 9 arms, a rising edge on output 10 fires.
    ap.ap.pwm[8] = 1900;
    let armed = ap.exchange();
    ap.ap.pwm[9] = 1900;
    let fire_frame = ap.ap.frame_count;
    let fired = ap.exchange();
    let after = ap.exchange();
    let gyro = |s: &State| {
        s.gyro
            .iter()
            .map(|g| f64::from(*g).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    println!(
        "gyro |ω| armed {:.5}, firing {:.5}, after {:.5} rad/s",
        gyro(&armed),
        gyro(&fired),
        gyro(&after)
    );
    assert!(
        gyro(&after) > gyro(&armed) + 1e-3,
        "the recoil shows in the gyro"
    );

    // A second ArduPilot on another port is ignored while the first is served …
    let mut second = Client::new(physics);
    second.ap.pwm[..4].fill(hover_pwm());
    second.unanswered(&second.ap.packet(), "a second sender");
    // … and, once the first has been silent, served: its frame 0 is a restart.
    std::thread::sleep(Duration::from_millis(700));
    let restarted = second.exchange();
    assert_eq!(
        timestamp_us(&restarted),
        2500,
        "the world's clock starts again"
    );
    assert!(
        (restarted.position[2] + 32.0).abs() < 1e-3,
        "{:?}",
        restarted.position
    );

    // SIGTERM: a clean end, the session written.
    let pid = sitl.0.id().to_string();
    let killed = Command::new("kill").args(["-TERM", &pid]).status().unwrap();
    assert!(killed.success());
    let end = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(s) = sitl.0.try_wait().unwrap() {
            break s;
        }
        assert!(Instant::now() < end, "physics did not stop on SIGTERM");
        std::thread::sleep(Duration::from_millis(50));
    };
    let stderr = std::fs::read_to_string(&stderr_path).unwrap();
    println!("{stderr}");
    assert!(status.success(), "{status}: {stderr}");

    // The shot: printed, and one line in shots.jsonl.
    let printed = stderr
        .lines()
        .find(|l| l.starts_with("shot at"))
        .expect("the shot is printed");
    assert!(
        printed.contains(&format!("(frame {fire_frame})")),
        "{printed}"
    );
    assert!(printed.contains("through the window"), "{printed}");
    let shots = json_lines(&session.join("shots.jsonl"));
    assert_eq!(shots.len(), 1, "{shots:?}");
    let shot = &shots[0];
    assert_eq!(shot["round"], 1);
    assert_eq!(shot["frame"], fire_frame);
    assert_eq!(shot["result"], "through_window");
    // Fired 0.2 m below the launch point (the spin-up sink): low in the window, 1 m high.
    let miss = shot["miss_m"].as_f64().unwrap();
    assert!((0.3..0.5).contains(&miss), "{shot}");
    assert!(shot["impact_up_m"].as_f64().unwrap() < -0.3, "{shot}");
    let from_launch_point = shot["from_launch_point_m"].as_f64().unwrap();
    assert!((0.1..0.3).contains(&from_launch_point), "{shot}");
    let down = shot["position_ned_m"][2].as_f64().unwrap();
    assert!((down + 32.0 - from_launch_point).abs() < 1e-6, "{shot}");
    // The world's time of the shot is the session's (no restart before it): the start of the
    // frame that fired (the round leaves before the world steps that frame).
    assert_eq!(shot["world_t_s"], shot["t_s"]);
    let fired_at = shot["t_s"].as_f64().unwrap();
    assert!(
        (fired_at - f64::from(fire_frame) * 0.0025).abs() < 1e-9,
        "{shot}"
    );

    // What the loop counted: 204 frames and the restart's, one re-sent, three malformed, the
    // second sender's one packet ignored.
    let stopped = stderr
        .lines()
        .find(|l| l.starts_with("stopped:"))
        .expect("the closing line");
    assert!(stopped.starts_with("stopped: 205 frames"), "{stopped}");
    for count in [
        "1 re-sent",
        "1 restarts",
        "3 malformed",
        "1 from other senders",
    ] {
        assert!(stopped.contains(count), "{count}: {stopped}");
    }

    // The recorded session: the journal with the shot and the restart, flight.csv, debrief.
    let journal = json_lines(&session.join("session.jsonl"));
    let kinds: Vec<String> = journal
        .iter()
        .filter_map(|l| l.get("kind").and_then(|k| k.as_str()).map(String::from))
        .collect();
    assert!(kinds.iter().any(|k| k == "restart"), "{journal:?}");
    assert!(kinds.iter().any(|k| k == "fire"), "{journal:?}");
    let csv = std::fs::read_to_string(session.join("flight.csv")).unwrap();
    // A row every 10 ms of the session's 0.5125 + 0.0025 s: 52 rows and the header.
    let rows = csv.lines().count() - 1;
    assert!((50..=53).contains(&rows), "{rows} rows");
    let debrief: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(session.join("debrief.json")).unwrap())
            .unwrap();
    assert_eq!(debrief["shots"][0]["result"], "through_window", "{debrief}");
    assert!(session.join("debrief.html").is_file());
}
