//! The binary as a child process, and free loopback ports, for the socket tests.
#![allow(dead_code)]

use std::net::UdpSocket;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use firedrone_sitl::mavlink::codec::split_datagram;
use firedrone_sitl::mavlink::dialect::*;

/// Whether `h` is the autopilot's HEARTBEAT (component 1), not the camera's (component 100,
/// MAV_AUTOPILOT_INVALID): a decoded message no longer says which component sent it.
pub fn from_autopilot(h: &HEARTBEAT_DATA) -> bool {
    h.autopilot == MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA
}

/// Kills the simulator when dropped, so a failing test leaves no process behind.
pub struct Sitl(pub Child);

impl Drop for Sitl {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A loopback port that was free a moment ago (for TCP; UDP ports come from the same range).
pub fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// `firedrone-sitl run` with the repository's parameters in the paper's world (no drag, the
/// true state: `params/paper-exact.toml`, so that holds are exact), state in `state`, output
/// discarded, no video; the caller adds the links and options.
pub fn run_command(state: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_firedrone-sitl"));
    c.arg("run")
        .arg("--base-params")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/params/firedrone.toml"
        ))
        .arg("--params")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/params/paper-exact.toml"
        ))
        .arg("--state-dir")
        .arg(state)
        // No live video unless a test asks (`--video udp:…` after this still adds it).
        .args(["--video", "none"])
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    c
}

/// Reads datagrams until `pred` accepts a message or `timeout` passes.
pub fn udp_wait(
    sock: &UdpSocket,
    timeout: Duration,
    mut pred: impl FnMut(&MavMessage) -> bool,
) -> bool {
    let end = Instant::now() + timeout;
    let mut buf = [0u8; 65_536];
    sock.set_read_timeout(Some(Duration::from_millis(20)))
        .unwrap();
    while Instant::now() < end {
        if let Ok(n) = sock.recv(&mut buf) {
            for f in split_datagram(&buf[..n]) {
                if f.message.as_ref().is_some_and(&mut pred) {
                    return true;
                }
            }
        }
    }
    false
}

/// The COMMAND_ACK ACCEPTED of a REQUEST_MESSAGE (a liveness probe).
pub fn is_version_ack(m: &MavMessage) -> bool {
    matches!(m, MavMessage::COMMAND_ACK(a) if a.command == MavCmd::MAV_CMD_REQUEST_MESSAGE
        && a.result == MavResult::MAV_RESULT_ACCEPTED)
}

/// The process's exit status, failing (and killing it) if it runs `seconds` longer.
pub fn exit_within(sitl: &mut Sitl, seconds: u64) -> std::process::ExitStatus {
    let end = Instant::now() + Duration::from_secs(seconds);
    loop {
        if let Some(status) = sitl.0.try_wait().unwrap() {
            return status;
        }
        assert!(Instant::now() < end, "still running after {seconds} s");
        std::thread::sleep(Duration::from_millis(50));
    }
}
